//! Online detection and isolation of valve faults from sensor signals only (issue 11;
//! `docs/design/detector.md` derives and documents it).
//!
//! - [`reading`]: the detector's input, [`BladeReading`]: β_C, the valve voltage sent, and the
//!   sensor readings β, x_vs (LVDT), p_A, p_B — nothing else, by construction.
//! - [`sensors`]: the physical sensors (configurable, seeded noise and bias) that turn the
//!   actuator's true state into readings. The only part of this module that sees the plant.
//! - [`spool`]: the nominal healthy valve spool (eq 1) driven by the voltage sent.
//! - [`blade`]: per blade, the spool residual, a CUSUM on it, isolation of the class from the
//!   residual signature and magnitude estimates.
//!
//! - [`excite`]: the active excitation (off by default): a known square-wave probe voltage
//!   added to each valve's voltage, so that the spool shows whether it can follow.
//! - [`react`]: the reactions (fault-tolerant control) to the detector's report, each
//!   switched on in `detector.reactions`, all off by default.
//!
//! The detector monitors: by itself it never changes a demand; only a reaction switched on in
//! the configuration does. Fixed-size state, no allocation per call.

use serde::{Deserialize, Serialize};

pub mod blade;
mod draw;
pub mod excite;
mod lanes;
pub mod react;
pub mod reading;
pub mod sensors;
pub mod spool;

#[cfg(test)]
mod tests;

pub use blade::{Alarm, BladeDetector, Estimates};
pub use excite::{Excitation, ExcitationConfig};
pub use react::{ReactionConfig, ReactionRow, Reactions, Shutdown};
pub use reading::BladeReading;
pub use sensors::{Monitor, SensorConfig, Sensors};
pub use spool::{SpoolStep, ValveDesign};

/// Fault-class bits, the same as the log's `Fault<b>`: 1 VEF, 2 VSL, 4 VWV, 8 VCS.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FaultClassBits(pub u32);

impl FaultClassBits {
    pub const NONE: FaultClassBits = FaultClassBits(0);
    pub const VEF: FaultClassBits = FaultClassBits(1);
    pub const VSL: FaultClassBits = FaultClassBits(2);
    pub const VWV: FaultClassBits = FaultClassBits(4);
    pub const VCS: FaultClassBits = FaultClassBits(8);
    /// The abbreviation of a single class ("VEF", …), "none" for 0, "mixed" otherwise.
    pub fn name(self) -> &'static str {
        match self.0 {
            0 => "none",
            1 => "VEF",
            2 => "VSL",
            4 => "VWV",
            8 => "VCS",
            _ => "mixed",
        }
    }
}

/// The `detector` object of the parameter file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DetectorConfig {
    /// Run the detector (monitoring: it reports, it does not act).
    pub enabled: bool,
    /// Seed of the sensor noise and bias draws.
    pub seed: u64,
    pub sensors: SensorConfig,
    /// CUSUM drift κ in residual standard deviations.
    pub cusum_drift_sigma: f64,
    /// CUSUM threshold h in residual standard deviations.
    pub threshold_sigma: f64,
    /// Threshold of the likelihood-ratio CUSUMs on the spool gain (nats).
    pub gain_threshold_nats: f64,
    /// Floor of the residual standard deviation: the nominal model's own error with a
    /// noise-free LVDT (m).
    pub model_error_m: f64,
    /// Longest wait for the isolation to separate the classes after the threshold is crossed
    /// before the best-fitting class is reported (s).
    pub max_wait_s: f64,
    /// avrSWAP record (1-based) that receives the state each call: Σ_b FaultClass_b · 16^(b−1)
    /// (0 = no alarm). None: not written.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub swap_record: Option<usize>,
    /// Reactions to the detector's report (fault-tolerant control); all off by default.
    pub reactions: ReactionConfig,
    /// The active excitation of the valves (a known probe voltage); off by default.
    pub excitation: ExcitationConfig,
}

impl Default for DetectorConfig {
    fn default() -> Self {
        DetectorConfig {
            enabled: true,
            seed: 1,
            sensors: SensorConfig::default(),
            cusum_drift_sigma: 3.0,
            threshold_sigma: 10.0,
            gain_threshold_nats: 20.0,
            model_error_m: 5.0e-5,
            max_wait_s: 10.0,
            swap_record: None,
            reactions: ReactionConfig::default(),
            excitation: ExcitationConfig::default(),
        }
    }
}

/// Serde default of a bound not stored: none.
fn unbounded_m() -> f64 {
    f64::INFINITY
}

/// Resolved numbers the per-blade detector uses (SI).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Residual standard deviation σ_r (m).
    pub sigma_m: f64,
    /// CUSUM drift and threshold (units of σ_r).
    pub drift: f64,
    pub threshold: f64,
    /// Threshold of the gain likelihood-ratio CUSUMs (nats).
    pub gain_threshold: f64,
    /// LVDT auto-zero gain per healthy sample.
    pub bias_gain: f64,
    /// Bound of the LVDT bias (m): the auto-zero's estimate stays within ±this (0 for ideal
    /// sensors).
    #[serde(default = "unbounded_m")]
    pub bias_bound_m: f64,
    /// Fewest samples in a window before isolation.
    pub min_samples: u32,
    pub max_wait_s: f64,
    /// Largest friction counted as VEF (m/s²): the solenoid's full drive ω²·k_u·u_max; a
    /// spool that withstands more is seized (VSL) or unpowered (VCS).
    pub friction_max_mps2: f64,
    /// Smallest gain ratio k_u,WV/k_u reported as VWV; below it the valve is as good as
    /// unpowered and the class is VCS.
    pub vwv_min_ratio: f64,
    /// The excitation is on (`detector.excitation.enabled`): the isolation may use the full
    /// drive its isolation amplitude applies (docs/design/detector.md §9).
    #[serde(default)]
    pub excited: bool,
}

impl DetectorConfig {
    /// Check values; errors name the key (`detector.<key>`) and the value.
    pub fn check(&self) -> Result<(), crate::util::error::ConfigError> {
        use crate::util::error::ConfigError;
        let pos = |k: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ConfigError::new(
                    format!("detector.{k}"),
                    v,
                    "must be finite and > 0",
                ))
            }
        };
        pos("cusum_drift_sigma", self.cusum_drift_sigma)?;
        pos("threshold_sigma", self.threshold_sigma)?;
        pos("gain_threshold_nats", self.gain_threshold_nats)?;
        pos("model_error_m", self.model_error_m)?;
        pos("max_wait_s", self.max_wait_s)?;
        self.reactions.check()?;
        if self.excitation.enabled && !self.enabled {
            return Err(ConfigError::new(
                "detector.enabled",
                false,
                "detector.excitation is switched on: the probe serves the detector, so the detector must run",
            ));
        }
        if self.reactions.any() && !self.enabled {
            return Err(ConfigError::new(
                "detector.enabled",
                false,
                "a reaction in detector.reactions is switched on: reactions act on the detector's report, so the detector must run",
            ));
        }
        self.sensors.check()
    }

    pub fn settings(&self, v: &ValveDesign) -> Settings {
        let noise = if self.sensors.noise {
            self.sensors.spool_noise_m
        } else {
            0.0
        };
        Settings {
            sigma_m: (noise * noise + self.model_error_m * self.model_error_m).sqrt(),
            drift: self.cusum_drift_sigma,
            threshold: self.threshold_sigma,
            gain_threshold: self.gain_threshold_nats,
            bias_gain: 1.0e-3,
            bias_bound_m: if self.sensors.noise {
                self.sensors.spool_bias_m.abs()
            } else {
                0.0
            },
            min_samples: 3,
            max_wait_s: self.max_wait_s,
            vwv_min_ratio: 0.05,
            excited: self.excitation.enabled,
            friction_max_mps2: v.omega_vs_radps * v.omega_vs_radps * v.k_u_m_per_v * v.u_max_v,
        }
    }
}

/// The three blades' detectors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Detector {
    pub settings: Settings,
    pub valve: ValveDesign,
    /// The discretisations of the last few interval lengths, most recent at `steps[last]`.
    /// Hosts pass the time as float32 (record 2), so the interval measured between two calls
    /// alternates between a few values one float32 ulp apart; keeping them avoids redoing the
    /// 4 × 256-step discretisation on every call (it was more than half of a call's cost).
    steps: [SpoolStep; STEP_CACHE],
    last: usize,
    pub blades: [BladeDetector; 3],
}

/// Interval lengths remembered by [`Detector`].
const STEP_CACHE: usize = 4;

impl Detector {
    pub fn new(cfg: &DetectorConfig, valve: ValveDesign, dt_s: f64) -> Self {
        Detector {
            settings: cfg.settings(&valve),
            valve,
            steps: [SpoolStep::new(&valve, dt_s); STEP_CACHE],
            last: 0,
            blades: [BladeDetector::new(); 3],
        }
    }

    /// Σ_b FaultClass_b · 16^(b−1): 0 = no alarm; blade 3 VSL = 2·256 = 512.
    pub fn state_code(&self) -> u32 {
        self.blades
            .iter()
            .enumerate()
            .map(|(b, d)| d.alarm.map_or(0, |a| a.class.0) << (4 * b))
            .sum()
    }

    /// One call: `dt_s` since the previous reading. Returns the blades that alarmed on this
    /// call (index 0–2) with their alarms.
    pub fn update(
        &mut self,
        time_s: f64,
        dt_s: f64,
        readings: &[BladeReading; 3],
    ) -> [Option<Alarm>; 3] {
        let mut out = [None; 3];
        // 0 < dt < ∞: positive (NaN fails) and finite (dt − dt is +0 only for a finite dt),
        // in two floating-point comparisons.
        #[allow(clippy::eq_op)] // dt − dt is the point, as said.
        if !(dt_s > 0.0 && dt_s - dt_s == 0.0) {
            return out;
        }
        let tol = 1e-9 * dt_s.max(1e-3);
        let near = |s: &SpoolStep| (dt_s - s.dt_s).abs() <= tol;
        if !near(&self.steps[self.last]) {
            match self.steps.iter().position(near) {
                Some(i) => self.last = i,
                None => {
                    self.last = (self.last + 1) % STEP_CACHE;
                    self.steps[self.last] = SpoolStep::new(&self.valve, dt_s);
                }
            }
        }
        let step = &self.steps[self.last];
        let s = &self.settings;
        let inv_var = 1.0 / (s.sigma_m * s.sigma_m);
        // One quick test of the three readings instead of each one's `is_finite` (where it
        // says no, each reading is tested).
        let finite = BladeReading::all_finite_quick(readings);
        for b in 0..3 {
            out[b] = self.blades[b].update_scaled(
                s,
                &self.valve,
                step,
                time_s,
                &readings[b],
                inv_var,
                finite,
            );
        }
        out
    }
}
