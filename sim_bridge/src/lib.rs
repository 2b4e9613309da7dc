//! tma-sim-bridge
