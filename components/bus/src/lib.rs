//! tma-bus
