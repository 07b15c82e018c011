//! Actuator parameters in SI: the plant's [`PlantParams`] (valve, cylinder, pitch dynamics,
//! the cylinder geometry of eq 8–9) with the two presets, the spool PI's [`SpoolPi`] (eq 11),
//! and [`HydraulicParams`], a plant with its tuned PI: it can only be built with gains.
//!
//! Owns only parameter values and pure geometry functions of them. It must not hold state,
//! integrate anything, or read files. The user-facing keys and their validation live in
//! `config::HydraulicConfig`; the PI gains come from `tune()`, which takes
//! plant parameters and returns gains.

use serde::{Deserialize, Serialize};

pub use crate::model::integrate::Kind as IntegratorKind;

/// One bar in pascal.
pub const PA_PER_BAR: f64 = 1.0e5;

/// Largest admissible sub-step (s). With the blade stalled against an end stop and the valve
/// open, the stiffest pressure mode of the default set is ≈ −3000 s⁻¹; explicit RK4 is stable
/// for |λ·h| ≤ 2.78, i.e. h ≤ 0.93 ms. 0.8 ms leaves a margin.
pub const SUBSTEP_MAX_LIMIT_S: f64 = 0.0008;

/// Default sub-step (s): 25 equal sub-steps per 12.5-ms call.
pub const SUBSTEP_DEFAULT_S: f64 = 0.0005;

/// Defaults of the adaptive integrator (`integrator = "bs32-adaptive"`), chosen from the
/// accuracy–cost table in docs/design/performance.md §2 (the loosest setting there that meets the
/// tracking bounds, 1e-6 rad and 0.01 bar, and keeps every fault preset's e_IEBP within 1 %
/// of the 0.05-ms reference; 3e-3 / 3e-5 misses the pressure bound): relative tolerance,
/// absolute tolerance (in units of each state's natural scale, see
/// `actuator::integrate::Blade`), largest step (s).
pub const RTOL_DEFAULT: f64 = 1e-3;
pub const ATOL_DEFAULT: f64 = 1e-5;
pub const STEP_MAX_DEFAULT_S: f64 = 0.0125;

/// Upper bound of `step_max_s` (s).
pub const STEP_MAX_LIMIT_S: f64 = 0.1;

/// Lower bound of `substep_max_s` and `step_max_s` (s): a call interval of Δt then takes at
/// most Δt / 1e-5 steps (1 250 at 12.5 ms; 10⁵ per simulated second), 50 times finer than
/// the 0.5-ms default sub-step and 2 times finer than the finest reference used
/// (`docs/performance.md`). Smaller values only cost time (1e-8 took 1.9 s a call).
pub const STEP_FLOOR_S: f64 = 1e-5;

/// Lower bound of `atol` and of a non-zero `rtol`: 1e-10 of each state's scale is below what
/// float64 arithmetic on the states resolves over a step (a pressure of 250 bar to 1e-10 is
/// 2.5 mPa), so tighter tolerances cannot be met and only drive the step to its floor (atol
/// 1e-300 with rtol 0 took 2.45 s a call).
pub const TOL_FLOOR: f64 = 1e-10;

/// Largest spool PI gain accepted, in V/m (`piston_m`) or V/rad (`pitch_rad`): 10⁶, about
/// 1 000 times the default plant's critical gain (986 V/m; 139 V/rad with `paper-gains`).
/// The valve voltage saturates at u_max = 10 V for a 10-µm piston error already.
pub const KP_LIMIT: f64 = 1.0e6;

/// Range of the spool PI's integral time T_i (s): from 1 ms (a fifth of the spool's own time
/// constant 1/ω_vs = 7.1 ms) to 10⁶ s (practically no integral action). Within it, and with
/// k_p in (0, 10⁶], the integral state's scale T_i·u_max/k_p stays within [1e-8, 1e8]·u_max
/// and the PI output finite (k_p 1e300 with T_i 1e-300 made it NaN).
pub const TI_MIN_S: f64 = 1.0e-3;
pub const TI_MAX_S: f64 = 1.0e6;

/// Which parameter set the defaults come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// Table 3 k_q, piston-position error in metres (eq 11 as printed), gains by
    /// Ziegler–Nichols on this plant.
    #[default]
    Default,
    /// k_q raised so that the critical gain is the paper's 139.2 V/rad with the error in pitch
    /// radians.
    PaperGains,
}

impl Preset {
    /// The PI error the preset's gains are defined on.
    pub fn pi_error(self) -> PiError {
        match self {
            Preset::Default => PiError::PistonM,
            Preset::PaperGains => PiError::PitchRad,
        }
    }
}

/// The error fed to the spool PI (eq 11).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PiError {
    /// e = x_p(β) − x_p(β_C) in metres (eq 11); k_p in V/m.
    PistonM,
    /// e = β_C − β in radians; k_p in V/rad.
    PitchRad,
}

impl PiError {
    /// The PI error e for actual pitch β and command β_C (metres or radians, eq 11).
    #[inline]
    pub fn of(self, p: &PlantParams, beta_rad: f64, beta_cmd_rad: f64) -> f64 {
        match self {
            PiError::PistonM => p.x_p_m(beta_rad) - p.x_p_m(beta_cmd_rad),
            PiError::PitchRad => beta_cmd_rad - beta_rad,
        }
    }

    /// de/dβ at fixed command (m/rad or 1).
    pub fn slope(self, p: &PlantParams, beta_rad: f64) -> f64 {
        match self {
            PiError::PistonM => p.dx_p_dbeta_m(beta_rad),
            PiError::PitchRad => -1.0,
        }
    }

    /// Unit of k_p for this error.
    pub fn gain_unit(self) -> &'static str {
        match self {
            PiError::PistonM => "V/m",
            PiError::PitchRad => "V/rad",
        }
    }
}

/// k_q of Table 3 (m²/s/√bar): q (m³/s) = k_q · x_vs (m) · √(Δp (bar)).
pub const K_Q_TABLE3_M2_PER_S_PER_SQRT_BAR: f64 = 0.0233;

/// k_q of the paper-gains preset (m²/s/√bar). The loop gain of the linearised plant is
/// proportional to k_q while T_c does not depend on it, so the critical gain scales as 1/k_q:
/// k_q = 0.0233 · k_crit(0.0233, rad) / 139.2, rounded to three figures (see
/// docs/design/actuator-model.md for the number this project computes).
pub const K_Q_PAPER_GAINS_M2_PER_S_PER_SQRT_BAR: f64 = 0.0640;

/// The plant of one actuator in SI (all three blades share it): what the linearised tuning
/// needs, and no controller gains.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlantParams {
    /// Supply pressure p_S (Pa), §2.3.1: 250 bar.
    pub p_s_pa: f64,
    /// Return pressure p_R (Pa), assumed 2 bar back-pressure.
    pub p_r_pa: f64,
    /// Chamber relief pressure (Pa), assumed 300 bar.
    pub relief_pa: f64,
    /// Anti-cavitation floor of the chamber pressures (Pa gauge), assumed 0.
    pub p_min_pa: f64,
    /// Piston bore and rod diameters (m), ISO 3320 pair 200/125 mm.
    pub bore_m: f64,
    pub rod_m: f64,
    /// Piston areas (m²): A_A = π D²/4 (cap side), A_B = π (D² − d²)/4 (rod side).
    pub a_a_m2: f64,
    pub a_b_m2: f64,
    /// Dead volumes (m³) of eq 6.
    pub v_a0_m3: f64,
    pub v_b0_m3: f64,
    /// Valve flow gain in SI: q (m³/s) = k_q · x_vs (m) · √(Δp (Pa)).
    pub k_q_m2_per_s_per_sqrt_pa: f64,
    /// Half-width δ of the regularised signed square root (Pa).
    pub sqrt_reg_pa: f64,
    /// Valve (eq 1, Table 3).
    pub k_u_m_per_v: f64,
    pub omega_vs_radps: f64,
    pub zeta_vs: f64,
    pub x_vs_max_m: f64,
    pub u_max_v: f64,
    /// Effective bulk modulus (Pa), Table 4: 18 000 bar.
    pub e_eff_pa: f64,
    /// Pitch inertia and viscous damping (Table 4).
    pub j_bp_kgm2: f64,
    pub b_bp_nms_per_rad: f64,
    /// Geometry of eq 8 (Table 4): rod length l_p, torque arm r_p, pin-to-centre L_p, α_0.
    pub rod_length_m: f64,
    pub torque_arm_m: f64,
    pub pin_center_m: f64,
    pub alpha0_rad: f64,
    /// Pitch end stops (rad).
    pub beta_min_rad: f64,
    pub beta_max_rad: f64,
    /// Largest sub-step (s) of the fixed-step integrator.
    pub substep_max_s: f64,
    /// The integrator and the adaptive one's tolerances and largest step (s).
    pub integrator: IntegratorKind,
    pub rtol: f64,
    pub atol: f64,
    pub step_max_s: f64,
}

impl PlantParams {
    /// The plant of a preset, before any configured override.
    pub fn preset(preset: Preset) -> Self {
        let bore_m = 0.200;
        let rod_m = 0.125;
        let k_q_bar = match preset {
            Preset::Default => K_Q_TABLE3_M2_PER_S_PER_SQRT_BAR,
            Preset::PaperGains => K_Q_PAPER_GAINS_M2_PER_S_PER_SQRT_BAR,
        };
        PlantParams {
            p_s_pa: 250.0 * PA_PER_BAR, // §2.3.1
            p_r_pa: 2.0 * PA_PER_BAR,   // assumed
            relief_pa: 300.0 * PA_PER_BAR,
            p_min_pa: 0.0,
            bore_m,
            rod_m,
            a_a_m2: std::f64::consts::PI * bore_m * bore_m / 4.0,
            a_b_m2: std::f64::consts::PI * (bore_m * bore_m - rod_m * rod_m) / 4.0,
            v_a0_m3: 1.00e-3, // ζ_p(90°) = 0.2 (eq 14), docs/design/actuator-model.md
            v_b0_m3: 0.81e-3, // T_c = 0.3012 s at β = 0°, docs/design/actuator-model.md
            k_q_m2_per_s_per_sqrt_pa: k_q_bar / PA_PER_BAR.sqrt(),
            sqrt_reg_pa: 0.1 * PA_PER_BAR,
            k_u_m_per_v: 0.002,              // Table 3
            omega_vs_radps: 141.0,           // Table 3
            zeta_vs: 0.74,                   // Table 3
            x_vs_max_m: 0.02,                // Table 3
            u_max_v: 10.0,                   // Table 3
            e_eff_pa: 18_000.0 * PA_PER_BAR, // Table 4
            j_bp_kgm2: 28_600.0,             // Table 4
            b_bp_nms_per_rad: 8.545e5,       // Table 4
            rod_length_m: 2.0,               // Table 4
            torque_arm_m: 1.0,               // Table 4
            pin_center_m: 1.7,               // Table 4
            alpha0_rad: 2.5128,              // Table 4
            beta_min_rad: 0.0,
            beta_max_rad: 90f64.to_radians(),
            substep_max_s: SUBSTEP_DEFAULT_S,
            integrator: IntegratorKind::default(),
            rtol: RTOL_DEFAULT,
            atol: ATOL_DEFAULT,
            step_max_s: STEP_MAX_DEFAULT_S,
        }
    }

    /// Recompute the areas from bore and rod.
    pub fn set_bore_rod(&mut self, bore_m: f64, rod_m: f64) {
        self.bore_m = bore_m;
        self.rod_m = rod_m;
        self.a_a_m2 = std::f64::consts::PI * bore_m * bore_m / 4.0;
        self.a_b_m2 = std::f64::consts::PI * (bore_m * bore_m - rod_m * rod_m) / 4.0;
    }

    /// Piston position x_p(β) (m), eq 8.
    pub fn x_p_m(&self, beta_rad: f64) -> f64 {
        self.geom_root(beta_rad) - self.rod_length_m / 2.0
    }

    #[inline]
    fn geom_root(&self, beta_rad: f64) -> f64 {
        let (l, r) = (self.pin_center_m, self.torque_arm_m);
        (l * l + r * r - 2.0 * l * r * (self.alpha0_rad - beta_rad).cos()).sqrt()
    }

    /// (x_p(β), dx_p/dβ) together (m, m/rad), eqs 8–9, sharing the root and the angle: the
    /// same values as [`Self::x_p_m`] and [`Self::dx_p_dbeta_m`] bit for bit.
    #[inline]
    pub fn x_p_and_slope_m(&self, beta_rad: f64) -> (f64, f64) {
        let root = self.geom_root(beta_rad);
        let (l, r) = (self.pin_center_m, self.torque_arm_m);
        (
            root - self.rod_length_m / 2.0,
            -l * r * (self.alpha0_rad - beta_rad).sin() / root,
        )
    }

    /// [`Self::x_p_and_slope_m`] with sin and cos of α_0 − β taken from `anchor` (an angle
    /// near β whose sine and cosine are known) by the angle-addition formulas: no libm call
    /// per derivative evaluation. Within [`AngleAnchor::SPAN_RAD`] of the anchor the values
    /// agree with [`Self::x_p_and_slope_m`] to a few ulp (tested); farther away it is
    /// [`Self::x_p_and_slope_m`].
    #[inline]
    pub fn x_p_and_slope_near_m(&self, beta_rad: f64, anchor: &AngleAnchor) -> (f64, f64) {
        Linkage::new(self).x_p_and_slope_near_m(beta_rad, anchor)
    }

    /// dx_p/dβ (m/rad) = r_p·g(β) (eq 9); negative over 0…90° with Table 4.
    pub fn dx_p_dbeta_m(&self, beta_rad: f64) -> f64 {
        let (l, r) = (self.pin_center_m, self.torque_arm_m);
        -l * r * (self.alpha0_rad - beta_rad).sin() / self.geom_root(beta_rad)
    }

    /// d²x_p/dβ² (m/rad²).
    pub fn d2x_p_dbeta2_m(&self, beta_rad: f64) -> f64 {
        let (l, r) = (self.pin_center_m, self.torque_arm_m);
        let s = self.geom_root(beta_rad);
        let c = (self.alpha0_rad - beta_rad).cos();
        let a = self.dx_p_dbeta_m(beta_rad);
        (l * r * c - a * a) / s
    }

    /// Force factor g(β) = (1/r_p) dx_p/dβ (eq 9, dimensionless).
    pub fn g(&self, beta_rad: f64) -> f64 {
        self.dx_p_dbeta_m(beta_rad) / self.torque_arm_m
    }

    /// Chamber volumes (m³) at piston position x_p (eq 6).
    pub fn volumes_m3(&self, x_p_m: f64) -> (f64, f64) {
        (
            self.v_a0_m3 + self.a_a_m2 * x_p_m,
            self.v_b0_m3 + self.a_b_m2 * (self.rod_length_m - x_p_m),
        )
    }
}

/// The angle θ_0 = α_0 − β_0 of eqs 8–9 at a reference pitch β_0 with its sine and cosine,
/// from which sin θ and cos θ near it follow by the angle-addition formulas with short
/// series for sin δ and cos δ − 1 (δ = θ − θ_0): a dozen multiply-adds instead of a libm
/// `sincos` (21 % of a derivative evaluation's cost). Over one controller interval a blade
/// turns by a few mrad, so one anchor at the interval's start serves every evaluation in it.
///
/// Accuracy: the series' truncation errors are below δ⁹/9! ≈ 1.4·10⁻²¹ for |δ| ≤
/// [`Self::SPAN_RAD`]; the sums add about one rounding to the anchor's own (correctly rounded
/// to within libm's bound), so sin θ and cos θ are within a few ulp (≈ 10⁻¹⁶) of libm's: a
/// rounding-level difference, far below every accuracy bound of the integrators (tested
/// against libm in `model`'s tests).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AngleAnchor {
    theta_rad: f64,
    sin: f64,
    cos: f64,
    /// β_0 and x_p(β_0) (eq 8), for bounds on x_p near the anchor ([`Self::x_p_bound_m`]).
    beta_rad: f64,
    x_p_m: f64,
}

/// The products of the linkage's lengths (eqs 8–9) that [`PlantParams::x_p_and_slope_near_m`]
/// needs, taken once for a caller that evaluates it many times with the same parameters (an
/// interval's derivative evaluations): [`Self::x_p_and_slope_near_m`] is that function, the
/// same operations in the same order, bit for bit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Linkage {
    alpha0_rad: f64,
    /// l² + r².
    l2_r2_m2: f64,
    /// 2·l·r.
    two_lr_m2: f64,
    /// −l·r.
    neg_lr_m2: f64,
    /// L/2.
    half_rod_m: f64,
}

impl Linkage {
    #[inline]
    pub fn new(p: &PlantParams) -> Self {
        let (l, r) = (p.pin_center_m, p.torque_arm_m);
        Linkage {
            alpha0_rad: p.alpha0_rad,
            l2_r2_m2: l * l + r * r,
            two_lr_m2: 2.0 * l * r,
            neg_lr_m2: -l * r,
            half_rod_m: p.rod_length_m / 2.0,
        }
    }

    /// x_p(β) (m) and dx_p/dβ (m/rad) with sin θ, cos θ from `anchor`
    /// ([`PlantParams::x_p_and_slope_near_m`]).
    #[inline]
    pub fn x_p_and_slope_near_m(&self, beta_rad: f64, anchor: &AngleAnchor) -> (f64, f64) {
        let (s, c) = anchor.sin_cos(self.alpha0_rad - beta_rad);
        let root = (self.l2_r2_m2 - self.two_lr_m2 * c).sqrt();
        (root - self.half_rod_m, self.neg_lr_m2 * s / root)
    }
}

/// [`AngleAnchor::x_p_bound_m`] with its β-independent parts taken once
/// ([`AngleAnchor::x_p_bound`]); [`Self::at_m`] gives the same value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct XpBound {
    offset_m: f64,
    beta_rad: f64,
    slope_m: f64,
    pad_m: f64,
}

impl XpBound {
    /// The bound of |x_p(β) − x_ref| (m) at `beta_rad`, the operations of
    /// [`AngleAnchor::x_p_bound_m`] in its order.
    #[inline]
    pub fn at_m(&self, beta_rad: f64) -> f64 {
        (self.offset_m + self.slope_m * (beta_rad - self.beta_rad).abs()) * (1.0 + 1e-9)
            + self.pad_m
    }
}

impl AngleAnchor {
    /// Largest |θ − θ_0| served by the series (rad); farther angles call libm.
    pub const SPAN_RAD: f64 = 0.02;

    /// Anchor at pitch `beta_rad` for the geometry of `p`.
    pub fn new(p: &PlantParams, beta_rad: f64) -> Self {
        let theta_rad = p.alpha0_rad - beta_rad;
        let (sin, cos) = theta_rad.sin_cos();
        let (l, r) = (p.pin_center_m, p.torque_arm_m);
        AngleAnchor {
            theta_rad,
            sin,
            cos,
            beta_rad,
            x_p_m: (l * l + r * r - 2.0 * l * r * cos).sqrt() - p.rod_length_m / 2.0,
        }
    }

    /// An upper bound of |x_p(β) − x_ref| (m) without evaluating x_p(β): x_p(β_0) from the
    /// anchor plus the largest slope times |β − β_0|. |dx_p/dβ| = l·r·|sin θ|/√(l² + r² −
    /// 2lr·cos θ) ≤ min(l, r), since l² + r² − 2lr·cos θ − l²·sin²θ = (l·cos θ − r)² ≥ 0 (and
    /// symmetrically in l, r). Valid for every β, with a margin far above the roundings of the
    /// x_p the derivative computes; for cheap rejections of guards far from their surface.
    #[inline]
    pub fn x_p_bound_m(&self, p: &PlantParams, beta_rad: f64, x_ref_m: f64) -> f64 {
        self.x_p_bound(p, x_ref_m).at_m(beta_rad)
    }

    /// The parts of [`Self::x_p_bound_m`] that do not depend on β, for a caller that asks
    /// for the bound at many β with one anchor and one x_ref (an interval's steps).
    #[inline]
    pub fn x_p_bound(&self, p: &PlantParams, x_ref_m: f64) -> XpBound {
        XpBound {
            offset_m: (self.x_p_m - x_ref_m).abs(),
            beta_rad: self.beta_rad,
            slope_m: p.pin_center_m.min(p.torque_arm_m),
            pad_m: 1e-12 * p.rod_length_m,
        }
    }

    /// (sin θ, cos θ).
    #[inline]
    pub fn sin_cos(&self, theta_rad: f64) -> (f64, f64) {
        let d = theta_rad - self.theta_rad;
        if d.abs() > Self::SPAN_RAD {
            return theta_rad.sin_cos();
        }
        let d2 = d * d;
        // sin δ to δ⁷, cos δ − 1 to δ⁸ (Horner, alternating Taylor series).
        let sd =
            d * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0) * (1.0 - d2 * (1.0 / 42.0))));
        let cm1 = -0.5
            * d2
            * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0) * (1.0 - d2 * (1.0 / 56.0))));
        (
            self.sin + (self.sin * cm1 + self.cos * sd),
            self.cos + (self.cos * cm1 - self.sin * sd),
        )
    }
}

/// The spool PI of eq 11: the error it closes on and its gains.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpoolPi {
    pub error: PiError,
    /// Proportional gain k_p (V/m or V/rad, by `error`), > 0.
    pub kp: f64,
    /// Integral time T_i (s), > 0.
    pub ti_s: f64,
    /// Conditional integration (off: the paper's behaviour).
    pub anti_windup: bool,
}

/// One actuator ready to run: its plant and its spool PI. Dereferences to the plant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HydraulicParams {
    pub plant: PlantParams,
    pub pi: SpoolPi,
}

impl std::ops::Deref for HydraulicParams {
    type Target = PlantParams;
    fn deref(&self) -> &PlantParams {
        &self.plant
    }
}

impl std::ops::DerefMut for HydraulicParams {
    fn deref_mut(&mut self) -> &mut PlantParams {
        &mut self.plant
    }
}

impl HydraulicParams {
    /// PI error e for actual pitch β and command β_C (metres or radians, eq 11).
    #[inline]
    pub fn pi_error_of(&self, beta_rad: f64, beta_cmd_rad: f64) -> f64 {
        self.pi.error.of(&self.plant, beta_rad, beta_cmd_rad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn force_factor_is_derivative_of_piston_position() {
        let p = PlantParams::preset(Preset::Default);
        for i in 0..=9 {
            let b = (10.0 * i as f64).to_radians();
            let h = 1e-6;
            let fd = (p.x_p_m(b + h) - p.x_p_m(b - h)) / (2.0 * h);
            assert!((fd - p.dx_p_dbeta_m(b)).abs() < 1e-8);
            let fd2 = (p.dx_p_dbeta_m(b + h) - p.dx_p_dbeta_m(b - h)) / (2.0 * h);
            assert!((fd2 - p.d2x_p_dbeta2_m(b)).abs() < 1e-6);
        }
        assert!((p.g(90f64.to_radians()) + 1.0).abs() < 1e-3);
    }
}
