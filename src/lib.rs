//! # hydropitch
//!
//! The NREL 5-MW baseline controller (OC3-Hywind gains) and three hydraulic blade-pitch
//! actuators with injectable valve faults (Cho et al., Wind Energy 2020;23:370–390), packaged
//! as a Bladed-style `DISCON` library that OpenFAST's ServoDyn, SIMA and other hosts load.
//!
//! ## Layers
//! - [`ffi`]: the only module that touches raw pointers: `DISCON` itself, the panic boundary,
//!   C strings and the per-turbine instance registry (keyed by `avcOUTNAME`).
//! - [`swap`]: the avrSWAP record table and a typed view that reads measurements and writes
//!   demands, converting at the edge (float32 records ↔ f64 SI values).
//! - [`session`]: one turbine: read → faults → actuate → control → write, in a stated order.
//! - [`config`]: the JSON parameter file (serde, unknown keys rejected) → validated parameters.
//! - [`controller`]: the NREL baseline blocks; each owns its state.
//! - [`actuator`]: the hydraulic model: parameters, derivative, integrator, PI spool control,
//!   linearised tuning, the three-blade bank.
//! - [`faults`]: valve-fault specs, presets and their effect at time t, as pure functions.
//! - [`log`]: the per-turbine OpenFAST-style `.out` log.
//! - [`checkpoint`]: the status −8/−9 checkpoint file of one turbine.
//! - [`clock`]: simulation time in f64 from the host's float32 time record.
//!
//! Every quantity inside is SI and f64 (Pa, m, rad, s); degrees and bar appear only in
//! configuration keys that say so (`_deg`, `_bar`) and in plots.
#![deny(unsafe_code)]

pub mod actuator;
pub mod analysis;
pub mod campaign;
pub mod checkpoint;
pub mod clock;
pub mod config;
pub mod controller;
pub mod detect;
pub mod error;
pub mod faults;
pub mod ffi;
pub mod harness;
pub mod integrate;
pub mod log;
pub mod numfmt;
pub mod outfile;
pub mod plot;
pub mod session;
pub mod sim;
pub mod swap;

/// Library version, as reported in the first-call message and in log headers.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
