//! The NREL 5-MW baseline controller (Jonkman et al. 2009, NREL/TP-500-38060) with the
//! OC3-Hywind changes (Jonkman 2010, NREL/TP-500-47535): generator-speed filter, five-region
//! torque law, gain-scheduled PI collective pitch with integral saturation, rate and angle
//! limits, update-interval gating and first-call initialisation.
//!
//! Owns only controller state; knows nothing of avrSWAP, files or the actuator.
//! CONTRACT (filled in by the controller work): the public items below must keep these names
//! and signatures; internals are free.

use serde::{Deserialize, Serialize};

/// Which gain set and region-3 torque law.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Variant {
    /// Detuned gains (ωn = 0.2 rad/s), constant torque above rated (default; the paper's).
    #[default]
    #[serde(rename = "oc3-hywind")]
    Oc3Hywind,
    /// Onshore gains (ωn = 0.6 rad/s), constant power above rated.
    #[serde(rename = "nrel-5mw")]
    Nrel5mw,
}

/// Where the per-blade pitch-rate limit starts from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum RateLimitFrom {
    /// From the previous command (current OpenFAST regression copy). Default.
    #[default]
    #[serde(rename = "command")]
    Command,
    /// From the measured pitch (FAST v7 exactly).
    #[serde(rename = "measured")]
    Measured,
}

/// What the controller reads each call (SI).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Measurements {
    /// Simulation time (s). Arrives as float32 from the host; passed here exactly.
    pub time_s: f64,
    /// Measured high-speed-shaft generator speed (rad/s).
    pub gen_speed_radps: f64,
    /// Measured pitch of blades 1–3 (rad).
    pub pitch_rad: [f64; 3],
}

/// What the controller demands each call (SI).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Demands {
    /// Pitch command β_C of blades 1–3 (rad).
    pub pitch_rad: [f64; 3],
    /// Generator torque demand (N·m, high-speed shaft).
    pub gen_torque_nm: f64,
}

/// One baseline controller instance; all its state is in this plain struct.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BaselineController {
    pub variant: Variant,
    pub rate_limit_from: RateLimitFrom,
}

impl BaselineController {
    pub fn new(variant: Variant, rate_limit_from: RateLimitFrom) -> Self {
        BaselineController { variant, rate_limit_from }
    }

    /// Status-0 call: initialise from the measurements and run the first update, exactly as
    /// NREL's code does (ElapTime = PC_DT on this call). Re-initialises fully when called again.
    pub fn initialise(&mut self, m: &Measurements) -> Demands {
        let _ = m;
        unimplemented!("controller work in progress")
    }

    /// Status ≥ 1 call.
    pub fn step(&mut self, m: &Measurements) -> Demands {
        let _ = m;
        unimplemented!("controller work in progress")
    }
}
