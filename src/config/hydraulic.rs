//! The `actuator.hydraulic` object of the parameter file: user-facing keys (bar, degrees,
//! the unit in each key name), their validation with errors naming the dotted key, and the
//! resolution to SI [`HydraulicParams`]: the plant of the chosen preset with every override
//! applied and checked, then the spool PI gains (given, or tuned on that plant by
//! [`tune()`]).

use serde::{Deserialize, Serialize};

use crate::model::actuator::params::{
    PlantParams, Preset, SpoolPi, ATOL_DEFAULT, KP_LIMIT, PA_PER_BAR, RTOL_DEFAULT, STEP_FLOOR_S,
    STEP_MAX_DEFAULT_S, STEP_MAX_LIMIT_S, SUBSTEP_DEFAULT_S, SUBSTEP_MAX_LIMIT_S, TI_MAX_S,
    TI_MIN_S, TOL_FLOOR,
};
use crate::model::actuator::{tune, HydraulicParams, IntegratorKind, PiError, TuneReport};
use crate::util::error::ConfigError;

/// [`tune()`] of `p` for `error`, computed once per process for each plant: a campaign
/// resolves the same plant for every case and for the matrix's check of each fault, and one
/// tuning is ≈ 0.24 G instructions (`docs/design/performance.md` §10). The key is the plant's `Debug`
/// text, which spells every `f64` field in the shortest form that reads back to the same bits
/// (so two plants share an entry only when every field is identical); the last
/// [`TUNE_CACHE_LEN`] plants are kept.
pub fn tuned(p: &PlantParams, error: PiError) -> TuneReport {
    use std::sync::Mutex;
    static CACHE: Mutex<Vec<(String, TuneReport)>> = Mutex::new(Vec::new());
    let key = format!("{error:?} {p:?}");
    let lock = || CACHE.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, r)) = lock().iter().find(|(k, _)| *k == key) {
        return r.clone();
    }
    let r = tune(p, error);
    let mut c = lock();
    if c.len() >= TUNE_CACHE_LEN {
        c.remove(0);
    }
    c.push((key, r.clone()));
    r
}

/// Plants whose tuning [`tuned`] keeps.
pub const TUNE_CACHE_LEN: usize = 8;

/// User-facing hydraulic configuration (the `actuator.hydraulic` object of the JSON file).
/// Every physical key is optional and overrides the preset; the unit is in the key name.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HydraulicConfig {
    pub preset: Preset,
    /// Largest sub-step (s), 0 < h ≤ 0.0008, of the fixed-step integrator.
    pub substep_max_s: f64,
    /// `"bs32-adaptive"` (the default) or `"rk4-fixed"` (the reference).
    pub integrator: IntegratorKind,
    /// Relative tolerance of the adaptive integrator, 0 ≤ rtol ≤ 0.01.
    pub rtol: Option<f64>,
    /// Absolute tolerance of the adaptive integrator in units of each state's scale,
    /// 0 < atol ≤ 0.01.
    pub atol: Option<f64>,
    /// Largest step of the adaptive integrator (s), 0 < h ≤ 0.1.
    pub step_max_s: Option<f64>,
    /// Conditional integration in the spool PI (off: the paper's behaviour).
    pub anti_windup: bool,
    /// Override of the PI error definition (`"piston_m"` | `"pitch_rad"`).
    pub pi_error: Option<PiError>,
    pub p_s_bar: Option<f64>,
    pub p_r_bar: Option<f64>,
    pub relief_bar: Option<f64>,
    pub p_min_bar: Option<f64>,
    pub bore_m: Option<f64>,
    pub rod_m: Option<f64>,
    pub v_a0_m3: Option<f64>,
    pub v_b0_m3: Option<f64>,
    pub k_q_m2_per_s_per_sqrt_bar: Option<f64>,
    pub sqrt_reg_bar: Option<f64>,
    pub k_u_m_per_v: Option<f64>,
    pub omega_vs_radps: Option<f64>,
    pub zeta_vs: Option<f64>,
    pub x_vs_max_m: Option<f64>,
    pub u_max_v: Option<f64>,
    pub e_eff_bar: Option<f64>,
    pub j_bp_kgm2: Option<f64>,
    pub b_bp_nms_per_rad: Option<f64>,
    pub rod_length_m: Option<f64>,
    pub torque_arm_m: Option<f64>,
    pub pin_center_m: Option<f64>,
    pub alpha0_rad: Option<f64>,
    pub beta_min_deg: Option<f64>,
    pub beta_max_deg: Option<f64>,
    /// Proportional gain (V/m) with `pi_error = "piston_m"`; with `ti_s` skips Ziegler–Nichols.
    pub kp_v_per_m: Option<f64>,
    /// Proportional gain (V/rad) with `pi_error = "pitch_rad"`; with `ti_s` skips Ziegler–Nichols.
    pub kp_v_per_rad: Option<f64>,
    /// Integral time (s).
    pub ti_s: Option<f64>,
}

impl Default for HydraulicConfig {
    fn default() -> Self {
        HydraulicConfig {
            preset: Preset::Default,
            substep_max_s: SUBSTEP_DEFAULT_S,
            integrator: IntegratorKind::default(),
            rtol: None,
            atol: None,
            step_max_s: None,
            anti_windup: false,
            pi_error: None,
            p_s_bar: None,
            p_r_bar: None,
            relief_bar: None,
            p_min_bar: None,
            bore_m: None,
            rod_m: None,
            v_a0_m3: None,
            v_b0_m3: None,
            k_q_m2_per_s_per_sqrt_bar: None,
            sqrt_reg_bar: None,
            k_u_m_per_v: None,
            omega_vs_radps: None,
            zeta_vs: None,
            x_vs_max_m: None,
            u_max_v: None,
            e_eff_bar: None,
            j_bp_kgm2: None,
            b_bp_nms_per_rad: None,
            rod_length_m: None,
            torque_arm_m: None,
            pin_center_m: None,
            alpha0_rad: None,
            beta_min_deg: None,
            beta_max_deg: None,
            kp_v_per_m: None,
            kp_v_per_rad: None,
            ti_s: None,
        }
    }
}

/// A number as a user writes it: `1e-300`, not its 300 decimals (f64's `Display`); values
/// between 1e-4 and 1e16 as `Display` shows them (`250`, `0.0125`).
struct Shown(f64);

impl std::fmt::Display for Shown {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0;
        if x != 0.0 && x.is_finite() && (x.abs() < 1e-4 || x.abs() >= 1e16) {
            write!(f, "{x:e}")
        } else {
            write!(f, "{x}")
        }
    }
}

struct Checker<'a> {
    prefix: &'a str,
}

impl Checker<'_> {
    fn err(&self, key: &str, value: impl std::fmt::Display, reason: &str) -> ConfigError {
        let k = if self.prefix.is_empty() {
            key.to_string()
        } else {
            format!("{}.{}", self.prefix, key)
        };
        ConfigError::new(k, value, reason)
    }

    /// A finite value within [lo, hi] (open at `lo` if `open_lo`).
    fn range(
        &self,
        key: &str,
        v: Option<f64>,
        default: f64,
        lo: f64,
        hi: f64,
        open_lo: bool,
    ) -> Result<f64, ConfigError> {
        let Some(x) = v else { return Ok(default) };
        if !x.is_finite() {
            return Err(self.err(key, x, "must be a finite number"));
        }
        let below = if open_lo { x <= lo } else { x < lo };
        if below || x > hi {
            let (lo, hi) = (Shown(lo), Shown(hi));
            let reason = if open_lo {
                format!("must be > {lo} and ≤ {hi}")
            } else {
                format!("must be within [{lo}, {hi}]")
            };
            return Err(self.err(key, Shown(x), &reason));
        }
        Ok(x)
    }
}

impl HydraulicConfig {
    /// Validate and resolve to SI parameters: the plant first, then the PI gains (given, or
    /// tuned on that plant). `key_prefix` is the dotted path of this object, used in error
    /// keys (e.g. `actuator.hydraulic`).
    pub fn resolve(&self, key_prefix: &str) -> Result<HydraulicParams, ConfigError> {
        let c = Checker { prefix: key_prefix };
        let mut p = PlantParams::preset(self.preset);
        let pi_error = self.pi_error.unwrap_or(self.preset.pi_error());
        let bar = PA_PER_BAR;

        p.substep_max_s = c.range(
            "substep_max_s",
            Some(self.substep_max_s),
            0.0,
            STEP_FLOOR_S,
            SUBSTEP_MAX_LIMIT_S,
            false,
        )?;
        p.integrator = self.integrator;
        p.rtol = c.range("rtol", self.rtol, RTOL_DEFAULT, 0.0, 0.01, false)?;
        if p.rtol != 0.0 && p.rtol < TOL_FLOOR {
            return Err(c.err(
                "rtol",
                Shown(p.rtol),
                &format!("must be 0 or within [{TOL_FLOOR:e}, 0.01]: a tighter tolerance cannot be met in float64 and only drives the step to its floor"),
            ));
        }
        p.atol = c.range("atol", self.atol, ATOL_DEFAULT, TOL_FLOOR, 0.01, false)?;
        p.step_max_s = c.range(
            "step_max_s",
            self.step_max_s,
            STEP_MAX_DEFAULT_S,
            STEP_FLOOR_S,
            STEP_MAX_LIMIT_S,
            false,
        )?;
        p.p_s_pa = c.range("p_s_bar", self.p_s_bar, p.p_s_pa / bar, 0.0, 1000.0, true)? * bar;
        p.p_r_pa = c.range("p_r_bar", self.p_r_bar, p.p_r_pa / bar, 0.0, 1000.0, false)? * bar;
        p.relief_pa = c.range(
            "relief_bar",
            self.relief_bar,
            p.relief_pa / bar,
            0.0,
            2000.0,
            true,
        )? * bar;
        p.p_min_pa = c.range(
            "p_min_bar",
            self.p_min_bar,
            p.p_min_pa / bar,
            -1.0,
            1000.0,
            false,
        )? * bar;
        if p.p_r_pa >= p.p_s_pa {
            return Err(c.err("p_r_bar", p.p_r_pa / bar, "must be below p_s_bar"));
        }
        if p.relief_pa <= p.p_s_pa {
            return Err(c.err("relief_bar", p.relief_pa / bar, "must be above p_s_bar"));
        }
        if p.p_min_pa > p.p_r_pa {
            return Err(c.err("p_min_bar", p.p_min_pa / bar, "must not exceed p_r_bar"));
        }
        let bore = c.range("bore_m", self.bore_m, p.bore_m, 0.0, 2.0, true)?;
        let rod = c.range("rod_m", self.rod_m, p.rod_m, 0.0, 2.0, true)?;
        if rod >= bore {
            return Err(c.err("rod_m", rod, "must be smaller than bore_m"));
        }
        p.set_bore_rod(bore, rod);
        p.v_a0_m3 = c.range("v_a0_m3", self.v_a0_m3, p.v_a0_m3, 0.0, 10.0, true)?;
        p.v_b0_m3 = c.range("v_b0_m3", self.v_b0_m3, p.v_b0_m3, 0.0, 10.0, true)?;
        let kq_bar = c.range(
            "k_q_m2_per_s_per_sqrt_bar",
            self.k_q_m2_per_s_per_sqrt_bar,
            p.k_q_m2_per_s_per_sqrt_pa * bar.sqrt(),
            0.0,
            100.0,
            true,
        )?;
        p.k_q_m2_per_s_per_sqrt_pa = kq_bar / bar.sqrt();
        p.sqrt_reg_pa = c.range(
            "sqrt_reg_bar",
            self.sqrt_reg_bar,
            p.sqrt_reg_pa / bar,
            0.0,
            10.0,
            true,
        )? * bar;
        p.k_u_m_per_v = c.range(
            "k_u_m_per_v",
            self.k_u_m_per_v,
            p.k_u_m_per_v,
            0.0,
            1.0,
            true,
        )?;
        p.omega_vs_radps = c.range(
            "omega_vs_radps",
            self.omega_vs_radps,
            p.omega_vs_radps,
            0.0,
            1.0e4,
            true,
        )?;
        p.zeta_vs = c.range("zeta_vs", self.zeta_vs, p.zeta_vs, 0.0, 10.0, true)?;
        p.x_vs_max_m = c.range("x_vs_max_m", self.x_vs_max_m, p.x_vs_max_m, 0.0, 1.0, true)?;
        p.u_max_v = c.range("u_max_v", self.u_max_v, p.u_max_v, 0.0, 1000.0, true)?;
        p.e_eff_pa = c.range(
            "e_eff_bar",
            self.e_eff_bar,
            p.e_eff_pa / bar,
            0.0,
            1.0e5,
            true,
        )? * bar;
        p.j_bp_kgm2 = c.range("j_bp_kgm2", self.j_bp_kgm2, p.j_bp_kgm2, 0.0, 1.0e8, true)?;
        p.b_bp_nms_per_rad = c.range(
            "b_bp_nms_per_rad",
            self.b_bp_nms_per_rad,
            p.b_bp_nms_per_rad,
            0.0,
            1.0e10,
            false,
        )?;
        p.rod_length_m = c.range(
            "rod_length_m",
            self.rod_length_m,
            p.rod_length_m,
            0.0,
            100.0,
            true,
        )?;
        p.torque_arm_m = c.range(
            "torque_arm_m",
            self.torque_arm_m,
            p.torque_arm_m,
            0.0,
            100.0,
            true,
        )?;
        p.pin_center_m = c.range(
            "pin_center_m",
            self.pin_center_m,
            p.pin_center_m,
            0.0,
            100.0,
            true,
        )?;
        p.alpha0_rad = c.range(
            "alpha0_rad",
            self.alpha0_rad,
            p.alpha0_rad,
            0.0,
            std::f64::consts::PI,
            true,
        )?;
        let bmin = c.range(
            "beta_min_deg",
            self.beta_min_deg,
            p.beta_min_rad.to_degrees(),
            -45.0,
            135.0,
            false,
        )?;
        let bmax = c.range(
            "beta_max_deg",
            self.beta_max_deg,
            p.beta_max_rad.to_degrees(),
            -45.0,
            135.0,
            false,
        )?;
        if bmax <= bmin {
            return Err(c.err("beta_max_deg", bmax, "must exceed beta_min_deg"));
        }
        p.beta_min_rad = bmin.to_radians();
        p.beta_max_rad = bmax.to_radians();
        // Geometry must be monotone (dx_p/dβ ≠ 0) and keep the piston inside its stroke.
        for &b in &[p.beta_min_rad, p.beta_max_rad] {
            let ang = p.alpha0_rad - b;
            if ang <= 0.0 || ang >= std::f64::consts::PI {
                return Err(c.err(
                    "alpha0_rad",
                    p.alpha0_rad,
                    "α0 − β must stay within (0, π) over the pitch range (eq 8 monotone)",
                ));
            }
            let xp = p.x_p_m(b);
            if !(0.0..=p.rod_length_m).contains(&xp) {
                return Err(c.err(
                    "rod_length_m",
                    p.rod_length_m,
                    "piston x_p(β) leaves [0, l_p] over the pitch range",
                ));
            }
        }
        // The gain's unit follows the error definition: only the matching key is accepted.
        let (kp_key, kp_given, other_key, other_given) = match pi_error {
            PiError::PistonM => (
                "kp_v_per_m",
                self.kp_v_per_m,
                "kp_v_per_rad",
                self.kp_v_per_rad,
            ),
            PiError::PitchRad => (
                "kp_v_per_rad",
                self.kp_v_per_rad,
                "kp_v_per_m",
                self.kp_v_per_m,
            ),
        };
        if let Some(v) = other_given {
            return Err(c.err(
                other_key,
                v,
                &format!(
                    "this gain's unit does not match the PI error in use ({}); give `{kp_key}`",
                    pi_error.gain_unit()
                ),
            ));
        }
        let kp = c
            .range(kp_key, kp_given, 0.0, 0.0, KP_LIMIT, true)
            .map(|v| kp_given.map(|_| v))?;
        let ti = c
            .range("ti_s", self.ti_s, 0.0, TI_MIN_S, TI_MAX_S, false)
            .map(|v| self.ti_s.map(|_| v))?;
        let (kp, ti_s) = match (kp, ti) {
            (Some(kp), Some(ti)) => (kp, ti),
            _ => {
                let rep = tuned(&p, pi_error);
                if !(rep.k_crit.is_finite() && rep.k_crit > 0.0) {
                    return Err(c.err(
                        kp_key,
                        "none",
                        "Ziegler–Nichols tuning found no finite critical gain; give the gain and ti_s",
                    ));
                }
                (kp.unwrap_or(rep.kp), ti.unwrap_or(rep.ti_s))
            }
        };
        Ok(HydraulicParams {
            plant: p,
            pi: SpoolPi {
                error: pi_error,
                kp,
                ti_s,
                anti_windup: self.anti_windup,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_kept_tuning_is_that_of_the_very_same_plant() {
        let p = PlantParams::preset(Preset::Default);
        let e = Preset::Default.pi_error();
        let fresh = tune(&p, e);
        // Computed, then found: both the tuning of this plant.
        assert_eq!(tuned(&p, e), fresh);
        assert_eq!(tuned(&p, e), fresh);
        // A plant one ulp away in one field is another plant with its own tuning, and the
        // other PI error another entry.
        let mut q = p.clone();
        q.k_u_m_per_v = f64::from_bits(q.k_u_m_per_v.to_bits() + 1);
        assert_eq!(tuned(&q, e), tune(&q, e));
        q.p_s_pa *= 1.2;
        let tq = tune(&q, e);
        assert_ne!(tq.kp, fresh.kp);
        assert_eq!(tuned(&q, e), tq);
        let other = match e {
            PiError::PistonM => PiError::PitchRad,
            PiError::PitchRad => PiError::PistonM,
        };
        assert_eq!(tuned(&p, other), tune(&p, other));
        assert_eq!(tuned(&p, e), fresh);
        // Resolving the default configuration gives the gains of a fresh tuning.
        let d = HydraulicConfig::default().resolve("a").unwrap();
        assert_eq!((d.pi.kp, d.pi.ti_s), (fresh.kp, fresh.ti_s));
    }

    #[test]
    fn integrator_keys_are_read_and_checked() {
        let c: HydraulicConfig = serde_json::from_str(
            r#"{"integrator":"bs32-adaptive","rtol":1e-4,"atol":1e-6,"step_max_s":0.005}"#,
        )
        .unwrap();
        let p = c.resolve("a").unwrap();
        assert_eq!(p.integrator, IntegratorKind::Bs32Adaptive);
        assert_eq!((p.rtol, p.atol, p.step_max_s), (1e-4, 1e-6, 0.005));
        let d = HydraulicConfig::default().resolve("a").unwrap();
        // The adaptive pair by default (docs/design/performance.md §3); the fixed step on request.
        assert_eq!(d.integrator, IntegratorKind::Bs32Adaptive);
        let f: HydraulicConfig = serde_json::from_str(r#"{"integrator":"rk4-fixed"}"#).unwrap();
        assert_eq!(f.resolve("a").unwrap().integrator, IntegratorKind::Rk4Fixed);
        assert_eq!((d.rtol, d.atol), (RTOL_DEFAULT, ATOL_DEFAULT));
        assert!(serde_json::from_str::<HydraulicConfig>(r#"{"integrator":"rk45"}"#).is_err());
        for (json, key) in [
            (r#"{"rtol":-1e-6}"#, "rtol"),
            (r#"{"rtol":0.5}"#, "rtol"),
            (r#"{"atol":0}"#, "atol"),
            (r#"{"step_max_s":0}"#, "step_max_s"),
            (r#"{"step_max_s":1.0}"#, "step_max_s"),
        ] {
            let c: HydraulicConfig = serde_json::from_str(json).unwrap();
            let e = c.resolve("actuator.hydraulic").unwrap_err();
            assert_eq!(e.key, format!("actuator.hydraulic.{key}"), "{e}");
        }
    }

    #[test]
    fn default_config_resolves_to_table_values_in_si() {
        let p = HydraulicConfig::default().resolve("a").unwrap();
        assert_eq!(p.p_s_pa, 250.0e5);
        assert!((p.k_q_m2_per_s_per_sqrt_pa - 7.368e-5).abs() < 1e-8);
        assert!((p.a_a_m2 - 314.16e-4).abs() < 1e-6 && (p.a_b_m2 - 191.44e-4).abs() < 1e-6);
        assert_eq!(p.pi.error, PiError::PistonM);
        assert!(!p.pi.anti_windup);
        assert!(p.pi.kp > 0.0 && p.pi.ti_s > 0.0);
    }

    #[test]
    fn bad_values_are_reported_with_the_dotted_key() {
        let bad = [
            HydraulicConfig {
                substep_max_s: 0.0,
                ..Default::default()
            },
            HydraulicConfig {
                substep_max_s: 0.01,
                ..Default::default()
            },
            HydraulicConfig {
                p_s_bar: Some(f64::NAN),
                ..Default::default()
            },
            HydraulicConfig {
                p_r_bar: Some(300.0),
                ..Default::default()
            },
            HydraulicConfig {
                relief_bar: Some(200.0),
                ..Default::default()
            },
            HydraulicConfig {
                rod_m: Some(0.3),
                ..Default::default()
            },
            HydraulicConfig {
                beta_max_deg: Some(-5.0),
                ..Default::default()
            },
            HydraulicConfig {
                zeta_vs: Some(-1.0),
                ..Default::default()
            },
            HydraulicConfig {
                kp_v_per_m: Some(0.0),
                ..Default::default()
            },
            HydraulicConfig {
                kp_v_per_rad: Some(60.0),
                ..Default::default()
            },
        ];
        let keys = [
            "substep_max_s",
            "substep_max_s",
            "p_s_bar",
            "p_r_bar",
            "relief_bar",
            "rod_m",
            "beta_max_deg",
            "zeta_vs",
            "kp_v_per_m",
            "kp_v_per_rad",
        ];
        for (c, k) in bad.iter().zip(keys) {
            let e = c.resolve("actuator.hydraulic").unwrap_err();
            assert_eq!(e.key, format!("actuator.hydraulic.{k}"), "{e}");
        }
    }

    #[test]
    fn json_keys_are_checked_and_units_converted() {
        let c: HydraulicConfig = serde_json::from_str(
            r#"{"preset":"paper-gains","p_s_bar":200,"beta_max_deg":85,"anti_windup":true}"#,
        )
        .unwrap();
        let p = c.resolve("a").unwrap();
        assert_eq!(p.p_s_pa, 200.0e5);
        assert!((p.beta_max_rad - 85f64.to_radians()).abs() < 1e-15);
        assert_eq!(p.pi.error, PiError::PitchRad);
        assert!(serde_json::from_str::<HydraulicConfig>(r#"{"p_s_pa":2e7}"#).is_err());
        assert!(serde_json::from_str::<HydraulicConfig>(r#"{"preset":"paper"}"#).is_err());
    }
}
