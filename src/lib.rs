//! # hydropitch
//!
//! The NREL 5-MW baseline controller (OC3-Hywind gains) and three hydraulic blade-pitch
//! actuators with injectable valve faults (Cho et al., Wind Energy 2020;23:370–390), packaged
//! as a Bladed-style `DISCON` library that OpenFAST's ServoDyn, SIMA and other hosts load.
//!
//! ## Layers
//! Folders from low to high; a module uses only the folders below its own (checked by
//! `tests/layers.rs`, which also rejects any circle between the modules of one folder):
//! 1. [`util`]: the configuration error, a serde helper, the only system calls outside `ffi`.
//! 2. [`model`]: integrators, faults, the hydraulic actuator and plant, the baseline
//!    controller, the detector, the built-in turbine; and [`swap`]: the avrSWAP record table,
//!    its typed view and the host clock. Neither uses the other.
//! 3. [`config`]: the JSON parameter file (serde, unknown keys rejected) → validated
//!    parameters and limits; and [`output`]: the `.out` format, the log, number formatting.
//! 4. [`turbine`]: one turbine's session (read → faults → actuate → control → write) and its
//!    checkpoint.
//! 5. [`ffi`]: the C boundary, the only module that touches raw pointers: `DISCON` itself,
//!    the DTU entry points, the panic boundary, C strings and the instance registry.
//! 6. `tools` (default feature `tools`): harness, campaign, plots, analysis; the `hydropitch`
//!    binary. `cargo build --release --lib --no-default-features` builds the DLL without them.
//!
//! Every quantity inside is SI and f64 (Pa, m, rad, s); degrees and bar appear only in
//! configuration keys that say so (`_deg`, `_bar`) and in plots.
#![deny(unsafe_code)]

pub mod config;
pub mod ffi;
pub mod model;
pub mod output;
pub mod swap;
#[cfg(feature = "tools")]
pub mod tools;
pub mod turbine;
pub mod util;

/// Library version, as reported in the first-call message and in log headers.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
