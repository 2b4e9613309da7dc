//! Tests of the generated types against LCM's own implementations (C and
//! Java from `lcm-gen`), and property tests of the Rust codec.

mod alloc;
mod c_harness;
mod cross;
mod fingerprints;
mod harness;
mod props;
