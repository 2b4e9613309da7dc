//! tma-cell
