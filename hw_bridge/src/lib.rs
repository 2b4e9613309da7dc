//! tma-hw-bridge
