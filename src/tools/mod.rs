//! The tools around the library, behind the default cargo feature `tools` (the DLL builds
//! without them and without their dependencies: clap, plotters, indicatif, flate2):
//! - [`harness`]: closed-loop simulation, replay, step and track runs through the C boundary;
//! - [`campaign`]: case matrices, engines (built-in, OpenFAST, TurbSim), runner, summary,
//!   figures, SLURM;
//! - [`plot`]: SVG plots;
//! - [`analysis`]: post-processing of runs.

pub mod analysis;
pub mod campaign;
pub mod harness;
pub mod plot;
