//! The right-hand side of one blade's actuator ODE: valve spool (eq 1, 17), orifice flows
//! (eq 2a/2b, signed regularised root), chamber pressures (eqs 5–6), piston force and moment
//! (eqs 7–9), pitch dynamics (eq 10) and the PI spool controller (eq 11), for a fixed set of
//! discrete [`Mode`]s (spool stuck / at a limit, blade at an end stop, flow branch).
//!
//! Owns pure functions of (parameters, per-step inputs, mode, state). It must not change modes,
//! step time or allocate: event handling lives in `integrate`.

use super::params::{AngleAnchor, HydraulicParams, Linkage, PiError, PlantParams, XpBound};

/// Index of each component in the state vector.
pub const IX_X: usize = 0;
pub const IX_V: usize = 1;
pub const IX_PA: usize = 2;
pub const IX_PB: usize = 3;
pub const IX_BETA: usize = 4;
pub const IX_OMEGA: usize = 5;
pub const IX_Z: usize = 6;
/// State length: x_vs, v_vs, p_A, p_B, β, β̇, ∫e.
pub const N: usize = 7;
pub type Y = [f64; N];

/// Inputs held constant over one interval (after the fault schedule has been applied).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInput {
    pub beta_cmd_rad: f64,
    /// x_p(β_C) (m), eq 8, computed once per interval by [`StepInput::new`] for the PI error.
    pub x_p_cmd_m: f64,
    pub m_a_nm: f64,
    /// Coulomb friction as a spool acceleration (m/s²).
    pub friction_mps2: f64,
    /// Voltage gain in force (m/V).
    pub k_u_m_per_v: f64,
    pub voltage_short: bool,
    /// Seized spool at this position (m).
    pub locked_at_m: Option<f64>,
    /// sin/cos of eq 8's angle near the blade's pitch in this interval ([`deriv`] takes
    /// x_p(β) and dx_p/dβ from it); at β_C unless [`StepInput::anchored_at`] moves it.
    pub anchor: AngleAnchor,
    /// The spool PI's fault-tolerant adjustment of this blade (neutral unless a reaction set it).
    pub trim: PiTrim,
    /// The PI's ±u_max saturation and conditional integration are located modes
    /// ([`Mode::pi_limit`], [`Mode::pi_frozen`]: the adaptive stepper, whose steps would
    /// otherwise straddle them) rather than evaluated pointwise from the state at every
    /// derivative evaluation (`false`, the fixed-step reference, which keeps its results bit
    /// for bit). The same equations either way.
    pub pi_modes: bool,
}

/// A fault-tolerant adjustment of one blade's spool PI (eq 11), set by the detector's reactions
/// (`docs/design/detector.md` §8) and neutral by default. The PI sends
/// u = gain · (u_PI + c · tanh((k_u u_PI − x_vs) / band)), c = friction / (ω_vs² k_u),
/// with u_PI = k_p (e + ∫e / T_i) and k_u, ω_vs the valve's design values: `gain` rescales the
/// loop for a valve whose voltage gain is wrong (VWV), the second term is a Coulomb-friction
/// compensation (VEF) pushing the spool toward where the healthy valve would put it. Neutral
/// (gain 1, friction 0) it is the PI of eq 11 bit for bit. `probe_v` is the detector's
/// excitation (`docs/design/detector.md` §9): a known voltage held over the interval and added after
/// the trim, before the saturation; 0 (the default) leaves the PI's output untouched.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PiTrim {
    /// Factor on the PI output (–).
    pub gain: f64,
    /// Friction compensated, as a spool acceleration (m/s²); 0: none.
    pub friction_mps2: f64,
    /// Width of the compensation's smooth sign (m), > 0.
    pub band_m: f64,
    /// Excitation voltage added over this interval (V); 0: none.
    #[serde(default)]
    pub probe_v: f64,
}

impl Default for PiTrim {
    fn default() -> Self {
        PiTrim::NEUTRAL
    }
}

impl PiTrim {
    /// Gain 1, no friction compensation.
    pub const NEUTRAL: PiTrim = PiTrim {
        gain: 1.0,
        friction_mps2: 0.0,
        band_m: 1.0,
        probe_v: 0.0,
    };

    /// The voltage sent for the PI output `u_pi_v` with the spool at `x_vs_m` (V, before
    /// saturation).
    #[inline]
    pub fn apply(&self, p: &PlantParams, u_pi_v: f64, x_vs_m: f64) -> f64 {
        let u = self.apply_trim(p, u_pi_v, x_vs_m);
        if self.probe_v != 0.0 {
            u + self.probe_v
        } else {
            u
        }
    }

    /// An upper bound of |[`Self::apply`]| (V) for |u_PI| ≤ `u_pi_bound_v`, whatever x_vs:
    /// |gain|·(bound + c) + |probe| (the compensation's smooth sign is within ±1).
    #[inline]
    pub fn output_bound_v(&self, p: &PlantParams, u_pi_bound_v: f64) -> f64 {
        self.output_bound(p).at_v(u_pi_bound_v)
    }

    /// The parts of [`Self::output_bound_v`] that do not depend on the bound of |u_PI|.
    #[inline]
    pub fn output_bound(&self, p: &PlantParams) -> TrimBound {
        let c = if self.friction_mps2 > 0.0 {
            let w2 = p.omega_vs_radps * p.omega_vs_radps;
            (self.friction_mps2 / (w2 * p.k_u_m_per_v)).abs()
        } else {
            0.0
        };
        TrimBound {
            gain_abs: self.gain.abs(),
            c_v: c,
            probe_abs_v: self.probe_v.abs(),
        }
    }

    #[inline]
    fn apply_trim(&self, p: &PlantParams, u_pi_v: f64, x_vs_m: f64) -> f64 {
        if self.friction_mps2 > 0.0 {
            let w2 = p.omega_vs_radps * p.omega_vs_radps;
            let c = self.friction_mps2 / (w2 * p.k_u_m_per_v);
            let s = ((p.k_u_m_per_v * u_pi_v - x_vs_m) / self.band_m).tanh();
            self.gain * (u_pi_v + c * s)
        } else {
            self.gain * u_pi_v
        }
    }
}

impl StepInput {
    /// Inputs for one interval (x_p(β_C) filled in from `beta_cmd_rad`), the angle anchor at
    /// β_C.
    pub fn new(
        p: &PlantParams,
        beta_cmd_rad: f64,
        m_a_nm: f64,
        friction_mps2: f64,
        k_u_m_per_v: f64,
        voltage_short: bool,
        locked_at_m: Option<f64>,
    ) -> Self {
        Self::anchored_new(
            p,
            beta_cmd_rad,
            m_a_nm,
            friction_mps2,
            k_u_m_per_v,
            voltage_short,
            locked_at_m,
            beta_cmd_rad,
        )
    }

    /// [`Self::new`] with the angle anchor at `anchor_beta_rad` (the blade's pitch at the start
    /// of the interval, so that every evaluation in it is within the anchor's span): one
    /// anchor, where `new(..).anchored_at(..)` computes two.
    #[allow(clippy::too_many_arguments)]
    pub fn anchored_new(
        p: &PlantParams,
        beta_cmd_rad: f64,
        m_a_nm: f64,
        friction_mps2: f64,
        k_u_m_per_v: f64,
        voltage_short: bool,
        locked_at_m: Option<f64>,
        anchor_beta_rad: f64,
    ) -> Self {
        StepInput {
            beta_cmd_rad,
            x_p_cmd_m: p.x_p_m(beta_cmd_rad),
            m_a_nm,
            friction_mps2,
            k_u_m_per_v,
            voltage_short,
            locked_at_m,
            anchor: AngleAnchor::new(p, anchor_beta_rad),
            trim: PiTrim::NEUTRAL,
            pi_modes: false,
        }
    }

    /// The same inputs with the angle anchor at `beta_rad` (the blade's pitch at the start of
    /// the interval, so that every evaluation in it is within the anchor's span).
    pub fn anchored_at(mut self, p: &PlantParams, beta_rad: f64) -> Self {
        self.anchor = AngleAnchor::new(p, beta_rad);
        self
    }
}

/// PI error e (eq 11) from x_p(β) already at hand; the same value as
/// [`HydraulicParams::pi_error_of`] bit for bit.
#[inline]
fn pi_error(p: &HydraulicParams, inp: &StepInput, beta_rad: f64, x_p_m: f64) -> f64 {
    match p.pi.error {
        PiError::PistonM => x_p_m - inp.x_p_cmd_m,
        PiError::PitchRad => inp.beta_cmd_rad - beta_rad,
    }
}

/// Discrete modes of one blade, constant within an RK4 step.
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Mode {
    /// Spool held by static friction (VEF stiction).
    pub spool_stuck: bool,
    /// Direction of sliding friction: friction acts as −F_C·slide (±1).
    pub slide: i8,
    /// Spool against its hard stop: +1 at +x_max, −1 at −x_max, 0 free.
    pub spool_limit: i8,
    /// Blade at an end stop: −1 at β_min, +1 at β_max, 0 free.
    pub pitch_stop: i8,
    /// Orifice branch of eq 2: +1 uses eq 2a (x_vs > 0), −1 eq 2b.
    pub branch: i8,
    /// The spool PI's output at its ±u_max saturation (eq 11's clamp as a mode): +1 at +u_max,
    /// −1 at −u_max, 0 within the limits. Within a step the voltage follows the mode (the
    /// unsaturated output is continued past the limit, the saturated one stays at it), so
    /// every step sees a smooth right-hand side and the crossing is a located event.
    #[serde(default)]
    pub pi_limit: i8,
    /// Conditional integration (`anti_windup`): ∫e held while the PI is saturated with the
    /// error pushing it further (pi_limit·e > 0); a located event like [`Mode::pi_limit`].
    #[serde(default)]
    pub pi_frozen: bool,
}

impl Mode {
    /// Bring the PI modes in line with PI error `e` and unsaturated output `u_unsat_v` where
    /// they contradict them: the saturation side of eq 11's clamp (|u| > u_max), and the
    /// conditional integration's switch (held iff saturated, `anti_windup` and e·u > 0).
    /// On a boundary (|u| = u_max, e = 0), where both modes give the same derivative, the
    /// mode is kept, so that a transition just applied at a located crossing stands.
    #[inline]
    pub fn settle_pi(&mut self, p: &HydraulicParams, e: f64, u_unsat_v: f64) {
        let s = f64::from(self.pi_limit);
        if self.pi_limit == 0 {
            if u_unsat_v.abs() > p.u_max_v {
                self.pi_limit = if u_unsat_v > 0.0 { 1 } else { -1 };
                self.pi_frozen = p.pi.anti_windup && e * u_unsat_v > 0.0;
                return;
            }
        } else if s * u_unsat_v < p.u_max_v {
            self.pi_limit = 0;
        }
        let se = f64::from(self.pi_limit) * e;
        if self.pi_limit == 0 || !p.pi.anti_windup || (self.pi_frozen && se < 0.0) {
            self.pi_frozen = false;
        } else if !self.pi_frozen && se > 0.0 {
            self.pi_frozen = true;
        }
    }

    /// The PI output after the saturation (V): as this mode holds it with
    /// [`StepInput::pi_modes`], else eq 11's clamp of `u_unsat_v`.
    #[inline]
    pub fn pi_saturated_v(&self, p: &HydraulicParams, inp: &StepInput, u_unsat_v: f64) -> f64 {
        if !inp.pi_modes {
            u_unsat_v.clamp(-p.u_max_v, p.u_max_v)
        } else if self.pi_limit == 0 {
            u_unsat_v
        } else {
            f64::from(self.pi_limit) * p.u_max_v
        }
    }

    /// ∫e held (conditional integration): as this mode holds it with [`StepInput::pi_modes`],
    /// else from the state (|u| > u_max and e·u > 0, with `anti_windup`).
    #[inline]
    pub fn pi_held(&self, p: &HydraulicParams, inp: &StepInput, e: f64, u_unsat_v: f64) -> bool {
        if inp.pi_modes {
            self.pi_frozen
        } else {
            p.pi.anti_windup && u_unsat_v.abs() > p.u_max_v && e * u_unsat_v > 0.0
        }
    }
}

/// Signed square root sign(Δ)·√|Δ|, replaced below |Δ| < δ by the odd cubic
/// (5/4)·Δ/√δ − Δ³/(4 δ^{5/2}), which matches value and slope at |Δ| = δ and is finite-sloped
/// at 0. A reversed pressure drop gives reversed flow (no check-valve behaviour, no NaN).
#[inline]
pub fn sroot(dp: f64, delta: f64) -> f64 {
    let a = dp.abs();
    if a >= delta {
        dp.signum() * a.sqrt()
    } else {
        let sd = delta.sqrt();
        1.25 * dp / sd - dp * dp * dp / (4.0 * delta * delta * sd)
    }
}

/// Orifice flows (q_A, q_B) into the chambers (m³/s), eq 2a (branch > 0) / 2b.
#[inline]
pub fn flows(p: &HydraulicParams, branch: i8, x_vs_m: f64, p_a_pa: f64, p_b_pa: f64) -> (f64, f64) {
    let kq = p.k_q_m2_per_s_per_sqrt_pa;
    let d = p.sqrt_reg_pa;
    if branch >= 0 {
        (
            -kq * x_vs_m * sroot(p_a_pa - p.p_r_pa, d),
            kq * x_vs_m * sroot(p.p_s_pa - p_b_pa, d),
        )
    } else {
        (
            -kq * x_vs_m * sroot(p.p_s_pa - p_a_pa, d),
            kq * x_vs_m * sroot(p_b_pa - p.p_r_pa, d),
        )
    }
}

/// PI output before and after the ±u_max saturation (V).
#[inline]
pub fn pi_voltage(p: &HydraulicParams, inp: &StepInput, y: &Y) -> (f64, f64, f64) {
    let x_p = match p.pi.error {
        PiError::PistonM => p.x_p_m(y[IX_BETA]),
        PiError::PitchRad => 0.0,
    };
    pi_voltage_with(p, inp, y, x_p)
}

#[inline]
fn pi_voltage_with(p: &HydraulicParams, inp: &StepInput, y: &Y, x_p_m: f64) -> (f64, f64, f64) {
    let e = pi_error(p, inp, y[IX_BETA], x_p_m);
    let u = inp
        .trim
        .apply(p, p.pi.kp * (e + y[IX_Z] / p.pi.ti_s), y[IX_X]);
    (e, u, u.clamp(-p.u_max_v, p.u_max_v))
}

/// PI error e and unsaturated output u (V) at `y`, with x_p(β) from the interval's angle
/// anchor as [`deriv`] takes it (the PI guards and modes use the same values as the
/// derivative).
#[inline]
pub fn pi_error_and_output(p: &HydraulicParams, inp: &StepInput, y: &Y) -> (f64, f64) {
    let x_p = match p.pi.error {
        PiError::PistonM => p.x_p_and_slope_near_m(y[IX_BETA], &inp.anchor).0,
        PiError::PitchRad => 0.0,
    };
    let (e, u, _) = pi_voltage_with(p, inp, y, x_p);
    (e, u)
}

/// Whether the PI's unsaturated output is certainly within ±u_max at `y`, from a bound that
/// does not evaluate x_p(β) ([`AngleAnchor::x_p_bound_m`], [`PiTrim::output_bound_v`]):
/// `true` only where [`pi_error_and_output`]'s |u| < u_max. Relative margin 1e-9 above the
/// roundings of the exact evaluation. [`PiBound`] gives the same answer with the parts fixed
/// over an interval taken once.
#[inline]
pub fn pi_output_surely_within_limits(p: &HydraulicParams, inp: &StepInput, y: &Y) -> bool {
    PiBound::new(p, inp).surely_within_limits(p, inp, y)
}

/// [`PiTrim::output_bound_v`] with its parts that do not depend on the bound of |u_PI|
/// taken once ([`PiTrim::output_bound`]); [`Self::at_v`] gives the same value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrimBound {
    gain_abs: f64,
    c_v: f64,
    probe_abs_v: f64,
}

impl TrimBound {
    /// The bound of |[`PiTrim::apply`]| (V) for |u_PI| ≤ `u_pi_bound_v`, the operations of
    /// [`PiTrim::output_bound_v`] in its order.
    #[inline]
    pub fn at_v(&self, u_pi_bound_v: f64) -> f64 {
        self.gain_abs * (u_pi_bound_v + self.c_v) + self.probe_abs_v
    }
}

/// The bound of [`pi_output_surely_within_limits`] for one interval's input: the parts that
/// depend only on the parameters and the input (the anchor's x_p(β_0) against x_p(β_C), the
/// trim's gain, compensation and probe) computed once, so that each of the interval's many
/// guard checks (`integrate::Blade`) does only the state-dependent operations, the
/// same ones in the same order: the same answer bit for bit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PiBound {
    /// For the piston-metre error; unused for the pitch-radian one.
    x_p: XpBound,
    trim: TrimBound,
}

impl PiBound {
    #[inline]
    pub fn new(p: &HydraulicParams, inp: &StepInput) -> Self {
        PiBound {
            x_p: inp.anchor.x_p_bound(p, inp.x_p_cmd_m),
            trim: inp.trim.output_bound(p),
        }
    }

    /// [`pi_output_surely_within_limits`] at `y` for the `p` and `inp` this bound was made
    /// from.
    #[inline]
    pub fn surely_within_limits(&self, p: &HydraulicParams, inp: &StepInput, y: &Y) -> bool {
        let e_bound = match p.pi.error {
            PiError::PistonM => self.x_p.at_m(y[IX_BETA]),
            PiError::PitchRad => (inp.beta_cmd_rad - y[IX_BETA]).abs(),
        };
        let u_pi = (p.pi.kp * (e_bound + (y[IX_Z] / p.pi.ti_s).abs())).abs();
        let bound = self.trim.at_v(u_pi) * (1.0 + 1e-9);
        bound < p.u_max_v
    }
}

/// Voltage reaching the solenoid (V): the saturated PI output, or 0 under a short (eq 21).
#[inline]
pub fn valve_voltage(p: &HydraulicParams, inp: &StepInput, y: &Y) -> f64 {
    if inp.voltage_short {
        0.0
    } else {
        pi_voltage(p, inp, y).2
    }
}

/// [`valve_voltage`] with the piston position x_p(β) given (m): the same value when `x_p_m` is
/// `p.x_p_m(y[IX_BETA])` (and ignored with the pitch-angle PI error, as [`pi_voltage`] does).
#[inline]
pub fn valve_voltage_at(p: &HydraulicParams, inp: &StepInput, y: &Y, x_p_m: f64) -> f64 {
    if inp.voltage_short {
        0.0
    } else {
        let x_p = match p.pi.error {
            PiError::PistonM => x_p_m,
            PiError::PitchRad => 0.0,
        };
        pi_voltage_with(p, inp, y, x_p).2
    }
}

/// Solenoid-and-spring drive of the spool at v = 0, ω²(k_u·u − x_vs) (m/s²), eq 1, with the
/// PI's saturation as `mode` holds it (the same value as the clamp when the mode is
/// consistent with `y`).
#[inline]
pub fn spool_drive(p: &HydraulicParams, inp: &StepInput, mode: &Mode, y: &Y) -> f64 {
    let w = p.omega_vs_radps;
    let u = if inp.voltage_short {
        0.0
    } else {
        mode.pi_saturated_v(p, inp, pi_voltage(p, inp, y).1)
    };
    w * w * (inp.k_u_m_per_v * u - y[IX_X])
}

/// Piston force F = p_A A_A − p_B A_B (N), eq 7.
#[inline]
pub fn piston_force_n(p: &HydraulicParams, p_a_pa: f64, p_b_pa: f64) -> f64 {
    p_a_pa * p.a_a_m2 - p_b_pa * p.a_b_m2
}

/// Net moment on the blade without damping, M_T + M_A (N·m), eqs 9–10.
#[inline]
pub fn net_moment_nm(p: &HydraulicParams, inp: &StepInput, y: &Y) -> f64 {
    piston_force_n(p, y[IX_PA], y[IX_PB]) * p.dx_p_dbeta_m(y[IX_BETA]) + inp.m_a_nm
}

/// The state derivative for fixed modes.
#[inline]
pub fn deriv(p: &HydraulicParams, inp: &StepInput, mode: &Mode, y: &Y) -> Y {
    deriv_with(p, inp, &DerivConsts::new(p), mode, y)
}

/// Products of parameters that every [`deriv`] evaluation needs (the linkage's, ω_vs² and
/// 2ζ_vs·ω_vs), taken once for a caller that evaluates it many times with the same
/// parameters (an interval's steps, `integrate::Blade`): [`deriv_with`] with them is
/// [`deriv`] bit for bit, the same operations in the same order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DerivConsts {
    linkage: Linkage,
    /// ω_vs² (1/s²).
    w2: f64,
    /// 2ζ_vs·ω_vs (1/s).
    damp: f64,
}

impl DerivConsts {
    #[inline]
    pub fn new(p: &HydraulicParams) -> Self {
        let w = p.omega_vs_radps;
        DerivConsts {
            linkage: Linkage::new(p),
            w2: w * w,
            damp: 2.0 * p.zeta_vs * w,
        }
    }
}

/// [`deriv`] with its parameter products from `k`, made by [`DerivConsts::new`] from the
/// same `p`.
#[inline]
pub fn deriv_with(p: &HydraulicParams, inp: &StepInput, k: &DerivConsts, mode: &Mode, y: &Y) -> Y {
    let mut dy = [0.0; N];
    let beta = y[IX_BETA];
    // One root for x_p, dx_p/dβ and the PI error; sine and cosine from the interval's anchor.
    let (xp, dxdb) = k.linkage.x_p_and_slope_near_m(beta, &inp.anchor);
    let (e, u_unsat, _) = pi_voltage_with(p, inp, y, xp);
    // Saturation and conditional integration: pointwise, or as the mode holds them
    // (consistent with the state at every step start, switched at located crossings).
    let u = if inp.voltage_short {
        0.0
    } else {
        mode.pi_saturated_v(p, inp, u_unsat)
    };

    // Spool (eq 1 / eq 17 with stiction), hard stop at ±x_max, or seized (eq 19).
    let spool_free = inp.locked_at_m.is_none() && mode.spool_limit == 0 && !mode.spool_stuck;
    if spool_free {
        // ω²(k_u·u − x_vs) − 2ζω·v_vs.
        let mut a = k.w2 * (inp.k_u_m_per_v * u - y[IX_X]) - k.damp * y[IX_V];
        if inp.friction_mps2 > 0.0 {
            a -= inp.friction_mps2 * f64::from(mode.slide);
        }
        dy[IX_X] = y[IX_V];
        dy[IX_V] = a;
    }

    // Pitch (eq 10), or held by an end stop.
    let xp_dot = if mode.pitch_stop == 0 {
        let m = piston_force_n(p, y[IX_PA], y[IX_PB]) * dxdb + inp.m_a_nm;
        dy[IX_BETA] = y[IX_OMEGA];
        dy[IX_OMEGA] = (m - p.b_bp_nms_per_rad * y[IX_OMEGA]) / p.j_bp_kgm2;
        dxdb * y[IX_OMEGA]
    } else {
        0.0
    };

    // Chambers (eqs 5–6) with relief and anti-cavitation as limits.
    let (qa, qb) = flows(p, mode.branch, y[IX_X], y[IX_PA], y[IX_PB]);
    let (va, vb) = p.volumes_m3(xp);
    let mut dpa = p.e_eff_pa / va * (qa - p.a_a_m2 * xp_dot);
    let mut dpb = p.e_eff_pa / vb * (qb + p.a_b_m2 * xp_dot);
    if (y[IX_PA] >= p.relief_pa && dpa > 0.0) || (y[IX_PA] <= p.p_min_pa && dpa < 0.0) {
        dpa = 0.0;
    }
    if (y[IX_PB] >= p.relief_pa && dpb > 0.0) || (y[IX_PB] <= p.p_min_pa && dpb < 0.0) {
        dpb = 0.0;
    }
    dy[IX_PA] = dpa;
    dy[IX_PB] = dpb;

    // PI integrator (eq 11), optional conditional integration.
    dy[IX_Z] = if mode.pi_held(p, inp, e, u_unsat) {
        0.0
    } else {
        e
    };
    dy
}

/// The pressures (p_A, p_B) at which the piston force balances `m_a_nm` at `beta_rad`
/// (F·dx_p/dβ + M_A = 0) and a small symmetric spool oscillation about null adds no net oil
/// to the chambers: (√(p_S−p_A) − √(p_A−p_R))/A_A + (√(p_S−p_B) − √(p_B−p_R))/A_B = 0.
/// With M_A = 0 and A_A = A_B this is the classical p_A = p_B = (p_S + p_R)/2.
pub fn null_pressures(p: &PlantParams, beta_rad: f64, m_a_nm: f64) -> (f64, f64) {
    let f0 = -m_a_nm / p.dx_p_dbeta_m(beta_rad);
    let d = p.sqrt_reg_pa;
    let pa_of = |pb: f64| (f0 + pb * p.a_b_m2) / p.a_a_m2;
    let h = |pb: f64| {
        let pa = pa_of(pb);
        (sroot(p.p_s_pa - pa, d) - sroot(pa - p.p_r_pa, d)) / p.a_a_m2
            + (sroot(p.p_s_pa - pb, d) - sroot(pb - p.p_r_pa, d)) / p.a_b_m2
    };
    // h decreases monotonically in p_B; bracket wide and bisect.
    let (mut lo, mut hi) = (
        p.p_min_pa - p.p_s_pa,
        2.0 * p.relief_pa + f0.abs() / p.a_b_m2,
    );
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        let before = (lo, hi);
        if h(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        // Once the bracket stops changing it stays put (the step is a function of it):
        // the remaining iterations would give the same bits.
        if (lo, hi) == before {
            break;
        }
    }
    let pb = (0.5 * (lo + hi)).clamp(p.p_min_pa, p.relief_pa);
    let pa = pa_of(pb).clamp(p.p_min_pa, p.relief_pa);
    (pa, pb)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::HydraulicConfig;

    #[test]
    fn signed_root_is_odd_smooth_and_exact_outside_the_band() {
        let d = 1.0e4;
        for &x in &[2.0e4, 1.0e5, 2.5e7] {
            assert!((sroot(x, d) - x.sqrt()).abs() < 1e-12 * x.sqrt());
            assert_eq!(sroot(-x, d), -sroot(x, d));
        }
        // Value and slope continuous at |Δp| = δ, finite slope at 0, monotone.
        let eps = 1e-6 * d;
        let cubic_at_delta = 1.25 * d / d.sqrt() - d * d * d / (4.0 * d * d * d.sqrt());
        assert!((cubic_at_delta - d.sqrt()).abs() < 1e-12 * d.sqrt());
        assert!((sroot(d - eps, d) - sroot(d + eps, d)).abs() < 2.1 * eps * 0.5 / d.sqrt());
        let slope = |x: f64| (sroot(x + eps, d) - sroot(x - eps, d)) / (2.0 * eps);
        assert!((slope(d) - 0.5 / d.sqrt()).abs() < 1e-3 / d.sqrt());
        let mut prev = sroot(-2.0 * d, d);
        for i in -199..=200 {
            let v = sroot(i as f64 * 0.01 * d, d);
            assert!(v > prev && v.is_finite());
            prev = v;
        }
    }

    #[test]
    fn anchored_geometry_agrees_with_libm_to_a_few_ulp() {
        let p = HydraulicConfig::default().resolve("a").unwrap();
        let ulp = |a: f64, b: f64| (a - b).abs() / (f64::EPSILON * a.abs().max(b.abs()));
        let (mut worst_x, mut worst_s) = (0.0f64, 0.0f64);
        for i in 0..=90 {
            let b0 = (i as f64).to_radians();
            let a = AngleAnchor::new(&p, b0);
            for j in -200..=200 {
                let b = b0 + j as f64 * 1e-4 + 3.3e-7;
                let (x, s) = p.x_p_and_slope_m(b);
                let (xa, sa) = p.x_p_and_slope_near_m(b, &a);
                // x_p = root − l_p/2: in ulp of the root it is computed from.
                worst_x = worst_x.max(ulp(x + p.rod_length_m / 2.0, xa + p.rod_length_m / 2.0));
                worst_s = worst_s.max(ulp(s, sa));
            }
            // Outside the span: libm itself, the same bits.
            let far = b0 + 1.5 * AngleAnchor::SPAN_RAD;
            assert_eq!(p.x_p_and_slope_m(far), p.x_p_and_slope_near_m(far, &a));
            // At the anchor itself: the same bits.
            assert_eq!(p.x_p_and_slope_m(b0), p.x_p_and_slope_near_m(b0, &a));
        }
        assert!(worst_x <= 4.0 && worst_s <= 4.0, "{worst_x} {worst_s} ulp");
    }

    #[test]
    fn reversed_pressure_drop_reverses_flow_instead_of_nan() {
        let p = HydraulicConfig::default().resolve("a").unwrap();
        // Chamber A below return with the spool positive: oil flows from return into A.
        let (qa, qb) = flows(&p, 1, 0.01, 0.5 * p.p_r_pa, 0.5 * p.p_s_pa);
        assert!(qa > 0.0 && qb > 0.0 && qa.is_finite());
    }

    #[test]
    fn null_pressures_balance_the_moment_and_lie_between_return_and_supply() {
        let p = HydraulicConfig::default().resolve("a").unwrap();
        for (b, ma) in [(0.0, 0.0), (0.5, -4.0e4), (1.2, 3.0e4)] {
            let (pa, pb) = null_pressures(&p, b, ma);
            assert!(
                (piston_force_n(&p, pa, pb) * p.dx_p_dbeta_m(b) + ma).abs()
                    < 1e-6 * (1.0 + ma.abs())
            );
            assert!(pa > p.p_r_pa && pa < p.p_s_pa && pb > p.p_r_pa && pb < p.p_s_pa);
        }
        // Symmetric cylinder without load: both chambers at (p_S + p_R)/2.
        let mut q = p.clone();
        q.a_b_m2 = q.a_a_m2;
        let (pa, pb) = null_pressures(&q, 0.3, 0.0);
        let mid = 0.5 * (q.p_s_pa + q.p_r_pa);
        assert!((pa - mid).abs() < 1.0 && (pb - mid).abs() < 1.0);
    }
}
