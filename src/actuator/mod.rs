//! The hydraulic blade-pitch actuator of Cho et al. 2020 (§2.3–2.4): valve spool (eq 1),
//! orifice flows (eq 2–4), chamber pressures (eqs 5–6), piston force (eq 7), geometry and
//! force factor (eqs 8–9), pitch dynamics (eq 10), PI spool-position control (eq 11), the
//! fixed-step integrator with events, and the linearised tuning (eqs 12–16, Ziegler–Nichols).
//!
//! Owns actuator parameters and per-blade state; knows nothing of avrSWAP, files or fault
//! schedules: a fault reaches it only as a [`ValveCondition`] for the current interval.
//! CONTRACT (filled in by the actuator work): the public items below must keep these names
//! and signatures; internals and further items are free.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;

/// How the spool is seized (VSL, eq 19).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub enum SpoolLock {
    /// Healthy: the spool moves by eq 1.
    #[default]
    Free,
    /// Seized at this spool position (m, within ±x_vs,max).
    At(f64),
    /// Seized wherever it is when the lock begins.
    Hold,
}

/// What the valve of one blade is doing over the current interval. `Default` is healthy.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct ValveCondition {
    /// Coulomb friction on the spool as an acceleration (m/s², VEF eqs 17–18); 0 = healthy.
    pub friction_mps2: f64,
    /// Seized spool (VSL).
    pub spool_lock: SpoolLock,
    /// Replaced voltage gain k_u (m/V, VWV eq 20); `None` = healthy.
    pub k_u_m_per_v: Option<f64>,
    /// Solenoid short circuit: valve voltage forced to 0 (VCS eq 21).
    pub voltage_short: bool,
}

/// User-facing hydraulic configuration (the `actuator.hydraulic` object of the JSON file).
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HydraulicConfig {}

impl HydraulicConfig {
    /// Validate and resolve to SI parameters (including the PI gains). `key_prefix` is the
    /// dotted path of this object, used in error keys (e.g. `actuator.hydraulic`).
    pub fn resolve(&self, key_prefix: &str) -> Result<HydraulicParams, ConfigError> {
        let _ = key_prefix;
        unimplemented!("actuator work in progress")
    }
}

/// Resolved SI parameters of one actuator (all three blades share them).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HydraulicParams {
    pub x_vs_max_m: f64,
    pub omega_vs_radps: f64,
    pub k_u_m_per_v: f64,
    pub u_max_v: f64,
}

impl HydraulicParams {
    /// Piston position x_p(β) (m), eq 8.
    pub fn x_p_m(&self, beta_rad: f64) -> f64 {
        let _ = beta_rad;
        unimplemented!()
    }
}

/// State of one blade's actuator (SI).
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct BladeState {
    pub x_vs_m: f64,
    pub v_vs_mps: f64,
    pub p_a_pa: f64,
    pub p_b_pa: f64,
    pub beta_rad: f64,
    pub beta_dot_radps: f64,
    /// Valve voltage u_vs at the end of the last interval (V), after faults.
    pub u_v: f64,
    /// ∫(β − β_C)² dt since reset (rad²·s), for e_IEBP (eq 22).
    pub sq_err_integral_rad2s: f64,
}

/// The three blade actuators of one turbine.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct HydraulicBank {
    pub blades: [BladeState; 3],
}

impl HydraulicBank {
    /// Blades at rest at `beta0_rad`, pressures balancing `m_a_nm`, PI integrators set so the
    /// spool is at rest.
    pub fn new(p: &HydraulicParams, beta0_rad: [f64; 3], m_a_nm: [f64; 3]) -> Self {
        let _ = (p, beta0_rad, m_a_nm);
        unimplemented!()
    }

    /// Advance all three blades by `dt_s` with the command, aerodynamic moment and valve
    /// condition held over the interval. Sub-steps of at most the configured size, equal,
    /// aligned to the interval. Must not allocate.
    pub fn advance(
        &mut self,
        p: &HydraulicParams,
        dt_s: f64,
        beta_cmd_rad: [f64; 3],
        m_a_nm: [f64; 3],
        valve: &[ValveCondition; 3],
    ) {
        let _ = (p, dt_s, beta_cmd_rad, m_a_nm, valve);
        unimplemented!()
    }

    pub fn pitch_rad(&self) -> [f64; 3] {
        [
            self.blades[0].beta_rad,
            self.blades[1].beta_rad,
            self.blades[2].beta_rad,
        ]
    }
}
