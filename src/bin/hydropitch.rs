//! The hydropitch command-line harness. (in progress)
fn main() {}
