//! The library behind the `tma` command line, so tests drive the same code.
#![warn(missing_docs)]

pub mod launch;
pub mod pipeline;
pub mod pipeline_report;
