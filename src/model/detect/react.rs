//! Reactions (fault-tolerant control) to what the detector reports (`docs/design/detector.md` §8).
//! Each is switched on in `detector.reactions`; all are off by default, and then nothing here
//! changes a demand or a voltage.
//!
//! A reaction acts only on the detector's report — the blade, the class of its latched alarm
//! and the magnitude estimate ([`super::Detector`]) — never on the injected fault list:
//! - **VWV, `vwv_rescale_pi`**: that blade's spool PI output is multiplied by k_u / k̂_u (the
//!   design voltage gain over the estimated one, at most `vwv_max_gain_ratio`), so that the
//!   spool again moves k_u·u for the voltage u the healthy loop would send.
//! - **VEF, `vef_compensate_friction`**: a Coulomb-friction compensation on that blade: the
//!   voltage F̂/(ω_vs² k_u)·tanh((k_u u_PI − x_vs)/band) is added to the PI output, with
//!   F̂ = `vef_friction_fraction` × the estimated friction, so that the solenoid's drive
//!   overcomes the friction whenever the spool is more than about a band away from where the
//!   healthy valve would be.
//! - **VSL, `vsl_shutdown`; VCS, `vcs_shutdown`**: a controlled shutdown. From the alarm on,
//!   every blade's command rises toward feather (β_max) at `shutdown_pitch_rate_deg_per_s`
//!   (the stuck blade cannot follow; the healthy ones do), and the generator torque demand is
//!   limited by a ceiling that starts at the torque demanded at the alarm and falls at
//!   `shutdown_torque_rate_nm_per_s` while the generator runs at or below rated speed (above
//!   it the ceiling holds). The ceiling never goes below the region-2 law k·ω_g² at the
//!   current speed: a stuck blade may keep driving the rotor, and the generator keeps braking
//!   it as in region 2 (the baseline law takes the torque to zero below cut-in speed). The
//!   baseline controller keeps running; the demand is the smaller of its torque and the
//!   ceiling. Latched for the rest of the run.
//!
//! Fixed-size state, no allocation; the state is part of the session's checkpoint.

use serde::{Deserialize, Serialize};

use super::{Detector, FaultClassBits};
use crate::model::actuator::{HydraulicPlant, PiTrim};
use crate::util::error::ConfigError;

/// `detector.reactions`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReactionConfig {
    /// VWV: rescale that blade's spool PI by the estimated gain ratio.
    pub vwv_rescale_pi: bool,
    /// Largest factor applied to the PI output (k_u / k̂_u is clamped to [1, this]).
    pub vwv_max_gain_ratio: f64,
    /// VEF: compensate the estimated Coulomb friction with a voltage.
    pub vef_compensate_friction: bool,
    /// Fraction of the estimated friction that is compensated.
    pub vef_friction_fraction: f64,
    /// Width of the compensation's smooth sign (m).
    pub vef_band_m: f64,
    /// VSL on a blade: controlled shutdown.
    pub vsl_shutdown: bool,
    /// VCS on a blade: controlled shutdown.
    pub vcs_shutdown: bool,
    /// Rate at which the shutdown moves every blade's command toward feather (deg/s).
    pub shutdown_pitch_rate_deg_per_s: f64,
    /// Rate at which the shutdown's torque ceiling falls at or below rated speed (N·m/s).
    pub shutdown_torque_rate_nm_per_s: f64,
}

impl Default for ReactionConfig {
    fn default() -> Self {
        ReactionConfig {
            vwv_rescale_pi: false,
            vwv_max_gain_ratio: 10.0,
            vef_compensate_friction: false,
            vef_friction_fraction: 1.0,
            vef_band_m: 4.0e-4,
            vsl_shutdown: false,
            vcs_shutdown: false,
            shutdown_pitch_rate_deg_per_s: 4.0,
            shutdown_torque_rate_nm_per_s: 2000.0,
        }
    }
}

impl ReactionConfig {
    /// Whether any reaction is switched on (the log then carries the reaction channels).
    #[inline]
    pub fn any(&self) -> bool {
        self.vwv_rescale_pi
            || self.vef_compensate_friction
            || self.vsl_shutdown
            || self.vcs_shutdown
    }

    /// Check values; errors name the key (`detector.reactions.<key>`) and the value.
    pub fn check(&self) -> Result<(), ConfigError> {
        let bad = |k: &str, v: f64, why: &'static str| {
            Err(ConfigError::new(format!("detector.reactions.{k}"), v, why))
        };
        let r = self.vwv_max_gain_ratio;
        if !(r.is_finite() && (1.0..=100.0).contains(&r)) {
            return bad("vwv_max_gain_ratio", r, "must be within 1 ... 100");
        }
        let f = self.vef_friction_fraction;
        if !(f.is_finite() && f > 0.0 && f <= 2.0) {
            return bad("vef_friction_fraction", f, "must be > 0 and <= 2");
        }
        let b = self.vef_band_m;
        if !(b.is_finite() && b > 0.0 && b <= 0.02) {
            return bad(
                "vef_band_m",
                b,
                "must be > 0 and <= 0.02 (the spool's stroke)",
            );
        }
        let p = self.shutdown_pitch_rate_deg_per_s;
        if !(p.is_finite() && p > 0.0 && p <= 8.0) {
            return bad(
                "shutdown_pitch_rate_deg_per_s",
                p,
                "must be > 0 and <= 8 (the baseline controller's pitch rate limit)",
            );
        }
        let t = self.shutdown_torque_rate_nm_per_s;
        if !(t.is_finite() && t > 0.0 && t <= 15_000.0) {
            return bad(
                "shutdown_torque_rate_nm_per_s",
                t,
                "must be > 0 and <= 15000 (the baseline controller's torque rate limit)",
            );
        }
        Ok(())
    }

    fn shutdown_on(&self, c: FaultClassBits) -> bool {
        (c == FaultClassBits::VSL && self.vsl_shutdown)
            || (c == FaultClassBits::VCS && self.vcs_shutdown)
    }
}

/// A controlled shutdown in progress.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Shutdown {
    /// Blade (0–2) whose alarm started it, and that alarm's class.
    pub blade: usize,
    pub class: FaultClassBits,
    /// Time of the alarm (s).
    pub t_start_s: f64,
    /// The shutdown's pitch command of each blade (rad).
    pub pitch_cmd_rad: [f64; 3],
    /// Torque ceiling (N·m, high-speed shaft); `None` until the first demand after the alarm.
    pub torque_ceiling_nm: Option<f64>,
}

/// What the reactions are doing (the log's reaction channels, per blade).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReactionRow {
    /// Factor on the PI output (1: none).
    pub pi_gain: f64,
    /// Friction compensated (m/s²; 0: none).
    pub friction_mps2: f64,
    /// 1 on the blade whose alarm started a shutdown, else 0.
    pub shutdown: u32,
}

/// The reactions of one turbine.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Reactions {
    pub shutdown: Option<Shutdown>,
}

impl Reactions {
    /// After the detector's update at `time_s`: set each blade's PI trim from its latched
    /// alarm and estimate, and start a shutdown on a VSL or VCS alarm. Returns, per blade, the
    /// reaction started on this call (for the host's message). The caller calls it only when
    /// a reaction is switched on (`ReactionConfig::any`); with every reaction off, the
    /// default, nothing here would act.
    #[inline(never)]
    pub fn after_detection(
        &mut self,
        cfg: &ReactionConfig,
        det: &Detector,
        plant: &mut HydraulicPlant,
        time_s: f64,
        command_rad: [f64; 3],
    ) -> [Option<&'static str>; 3] {
        let mut started = [None; 3];
        let k_u = plant.params.k_u_m_per_v;
        let friction_max = det.settings.friction_max_mps2;
        for (b, d) in det.blades.iter().enumerate() {
            let Some(a) = d.alarm else { continue };
            let blade = &mut plant.bank.blades[b];
            // The excitation's probe (if on) is not a reaction.
            let neutral = blade.trim.gain == PiTrim::NEUTRAL.gain
                && blade.trim.friction_mps2 == PiTrim::NEUTRAL.friction_mps2;
            if a.class == FaultClassBits::VWV && cfg.vwv_rescale_pi {
                let est = d.estimates.k_u_m_per_v;
                if est > 0.0 && est.is_finite() {
                    blade.trim.gain = (k_u / est).clamp(1.0, cfg.vwv_max_gain_ratio);
                    if neutral {
                        started[b] = Some("spool PI rescaled");
                    }
                }
            } else if a.class == FaultClassBits::VEF && cfg.vef_compensate_friction {
                let est = d.estimates.friction_mps2;
                if est > 0.0 && est.is_finite() {
                    blade.trim.friction_mps2 = (cfg.vef_friction_fraction * est).min(friction_max);
                    blade.trim.band_m = cfg.vef_band_m;
                    if neutral {
                        started[b] = Some("friction compensation");
                    }
                }
            } else if cfg.shutdown_on(a.class) && self.shutdown.is_none() {
                self.shutdown = Some(Shutdown {
                    blade: b,
                    class: a.class,
                    t_start_s: time_s,
                    pitch_cmd_rad: command_rad,
                    torque_ceiling_nm: None,
                });
                started[b] = Some("controlled shutdown");
            }
        }
        started
    }

    /// The shutdown's demands for this call (`dt_s` since the previous one) in place of the
    /// baseline controller's: every blade's command moves toward `beta_max_rad` at the
    /// configured rate; the torque is the smaller of the baseline's and the falling ceiling,
    /// the ceiling held at or above `floor_nm` (the region-2 law at the current speed).
    /// Without a shutdown the demands are left as they are.
    #[allow(clippy::too_many_arguments)]
    pub fn shape_demands(
        &mut self,
        cfg: &ReactionConfig,
        dt_s: f64,
        gen_speed_radps: f64,
        rated_gen_speed_radps: f64,
        floor_nm: f64,
        beta_max_rad: f64,
        pitch_rad: &mut [f64; 3],
        gen_torque_nm: &mut f64,
    ) {
        let Some(s) = self.shutdown.as_mut() else {
            return;
        };
        let dt = if dt_s.is_finite() { dt_s.max(0.0) } else { 0.0 };
        let step = cfg.shutdown_pitch_rate_deg_per_s.to_radians() * dt;
        for (c, out) in s.pitch_cmd_rad.iter_mut().zip(pitch_rad.iter_mut()) {
            *c = (*c + step).min(beta_max_rad.max(*c));
            *out = *c;
        }
        let ceiling = match s.torque_ceiling_nm {
            None => gen_torque_nm.max(0.0),
            Some(c) if gen_speed_radps <= rated_gen_speed_radps => {
                (c - cfg.shutdown_torque_rate_nm_per_s * dt).max(0.0)
            }
            Some(c) => c,
        };
        s.torque_ceiling_nm = Some(ceiling);
        let floor = if floor_nm.is_finite() {
            floor_nm.max(0.0)
        } else {
            0.0
        };
        *gen_torque_nm = gen_torque_nm.min(ceiling.max(floor));
    }

    /// The log's reaction values per blade.
    pub fn rows(&self, plant: &HydraulicPlant) -> [ReactionRow; 3] {
        let mut r = [ReactionRow::default(); 3];
        for (b, row) in r.iter_mut().enumerate() {
            let t = plant.bank.blades[b].trim;
            *row = ReactionRow {
                pi_gain: t.gain,
                friction_mps2: t.friction_mps2,
                shutdown: u32::from(self.shutdown.is_some_and(|s| s.blade == b)),
            };
        }
        r
    }
}
