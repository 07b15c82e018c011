//! The leaf layer: what every other layer may use and which uses nothing of ours. The
//! configuration error type, the serde helper for non-finite f64 values, and the only
//! system calls outside the C boundary (`sys`).

pub mod error;
pub(crate) mod nonfinite;
pub mod out_format;
pub(crate) mod sys;
