//! One turbine: the session (read → faults → actuate → control → write, in a stated order)
//! and its status −8/−9 checkpoint file. Safe Rust; the C boundary (`ffi`) owns the
//! instance registry and calls in.

pub mod checkpoint;
pub mod session;
