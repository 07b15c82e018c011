//! The hydraulic blade-pitch actuator of Cho et al. 2020 (§2.3–2.4): valve spool (eq 1),
//! orifice flows (eq 2–4), chamber pressures (eqs 5–6), piston force (eq 7), geometry and
//! force factor (eqs 8–9), pitch dynamics (eq 10), PI spool-position control (eq 11), the
//! fixed-step integrator with events, and the linearised tuning (eqs 12–16, Ziegler–Nichols).
//!
//! Owns actuator parameters and per-blade state; knows nothing of avrSWAP or files. The model,
//! integrator and bank see a fault only as a [`ValveCondition`] for the current interval;
//! [`HydraulicPlant`] (in [`plant`]) is the one place that turns a fault schedule into those
//! conditions and keeps the e_IEBP windows.

pub mod bank;
pub mod integrate;
pub mod model;
pub mod params;
pub mod plant;
pub mod snapshot;
pub mod step;
pub mod tune;

pub use bank::{substeps_for, BladeState, HydraulicBank};
pub use model::{null_pressures, Mode, PiTrim, StepInput};
pub use params::{
    HydraulicParams, IntegratorKind, PiError, PlantParams, Preset, SpoolPi, PA_PER_BAR,
};
pub use plant::HydraulicPlant;
pub use snapshot::BladeSnapshot;
pub use step::{full_spool_rate_radps, step_metrics, StepMetrics, StepSample};
pub use tune::{tune, TuneReport, TuneRow};

/// The valve condition the faults produce and the actuator applies (defined with the faults).
pub use crate::model::faults::{SpoolLock, ValveCondition};
