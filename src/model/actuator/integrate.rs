//! One blade's actuator as an [`integrate::System`]: the right-hand side from `model`, the
//! event guards of the mode changes (the spool PI's ±u_max saturation and its conditional
//! integration, spool stiction, spool hard stops, orifice branch at x_vs = 0, pitch end
//! stops), their transitions with the state projected onto the
//! constraint, and the hard bounds kept after each step. The stepping itself (fixed RK4 or
//! the adaptive pair, event location) is [`crate::model::integrate`]'s.
//!
//! Owns no state and does not allocate. Mode semantics and the right-hand side come from
//! `model`.

use super::model::{
    self, Mode, StepInput, IX_BETA, IX_OMEGA, IX_PA, IX_PB, IX_V, IX_X, IX_Z, N, Y,
};
use super::params::{HydraulicParams, PiError};
use crate::model::integrate::{self, fixed, Stats};

/// Event kinds; each has a guard function that is ≥ 0 while the current mode is valid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Ev {
    PiSaturates,
    PiDesaturates,
    PiFreezes,
    PiThaws,
    SlideStops,
    StuckBreaks,
    SpoolHitsHi,
    SpoolHitsLo,
    SpoolLeavesLimit,
    Branch,
    PitchHitsLo,
    PitchHitsHi,
    PitchLeavesStop,
}

/// Number of the PI's events, the first entries of [`EVENTS`].
const PI_EVENTS: usize = 4;

/// The PI's events come first: the stiction guards' spool drive depends on its saturation, so
/// [`integrate::events::make_consistent`] settles it before them.
const EVENTS: [Ev; 13] = [
    Ev::PiSaturates,
    Ev::PiDesaturates,
    Ev::PiFreezes,
    Ev::PiThaws,
    Ev::SlideStops,
    Ev::StuckBreaks,
    Ev::SpoolHitsHi,
    Ev::SpoolHitsLo,
    Ev::SpoolLeavesLimit,
    Ev::Branch,
    Ev::PitchHitsLo,
    Ev::PitchHitsHi,
    Ev::PitchLeavesStop,
];

/// The PI's four guards at `y` in `mode` (`None` where inactive; all `None` without
/// [`StepInput::pi_modes`]), from one evaluation of its error and output: the one place their
/// formulas are written, for [`guard`] and for the shared evaluation of
/// [`integrate::System::negative_guards`].
#[inline(always)]
fn pi_guards(p: &HydraulicParams, inp: &StepInput, mode: &Mode, y: &Y) -> [Option<f64>; PI_EVENTS] {
    if !inp.pi_modes {
        return [None; PI_EVENTS];
    }
    let (e, u) = model::pi_error_and_output(p, inp, y);
    let lim = mode.pi_limit;
    let s = f64::from(lim);
    [
        // Eq 11's ±u_max clamp: u_max − |u| ≥ 0 within the limits, s·u − u_max ≥ 0 at limit s.
        (lim == 0).then_some(p.u_max_v - u.abs()),
        (lim != 0).then_some(s * u - p.u_max_v),
        // Conditional integration at limit s: integrating while s·e ≤ 0, held while s·e ≥ 0.
        (lim != 0 && p.pi.anti_windup && !mode.pi_frozen).then_some(-s * e),
        mode.pi_frozen.then_some(s * e),
    ]
}

// An event's index in EVENTS is its discriminant (the guard index and bit of each event).
const _: () = {
    let mut i = 0;
    while i < EVENTS.len() {
        assert!(EVENTS[i] as usize == i);
        i += 1;
    }
};

/// Guard of event `ev` in `mode` at `y`; `None` when the event is not active in this mode.
/// Inlined so that a guard asked for by a constant event folds to its few operations.
#[inline(always)]
fn guard(p: &HydraulicParams, inp: &StepInput, mode: &Mode, ev: Ev, y: &Y) -> Option<f64> {
    let locked = inp.locked_at_m.is_some();
    let fc = inp.friction_mps2;
    let spool_free = !locked && mode.spool_limit == 0 && !mode.spool_stuck;
    match ev {
        Ev::PiSaturates | Ev::PiDesaturates | Ev::PiFreezes | Ev::PiThaws => {
            pi_guards(p, inp, mode, y)[ev as usize]
        }
        Ev::SlideStops => (spool_free && fc > 0.0).then(|| y[IX_V] * f64::from(mode.slide)),
        Ev::StuckBreaks => (!locked && mode.spool_stuck && mode.spool_limit == 0)
            .then(|| fc - model::spool_drive(p, inp, mode, y).abs()),
        Ev::SpoolHitsHi => spool_free.then(|| p.x_vs_max_m - y[IX_X]),
        Ev::SpoolHitsLo => spool_free.then(|| y[IX_X] + p.x_vs_max_m),
        Ev::SpoolLeavesLimit => (!locked && mode.spool_limit != 0)
            .then(|| fc + f64::from(mode.spool_limit) * model::spool_drive(p, inp, mode, y)),
        Ev::Branch => (!locked).then(|| y[IX_X] * f64::from(mode.branch)),
        Ev::PitchHitsLo => (mode.pitch_stop == 0).then(|| y[IX_BETA] - p.beta_min_rad),
        Ev::PitchHitsHi => (mode.pitch_stop == 0).then(|| p.beta_max_rad - y[IX_BETA]),
        Ev::PitchLeavesStop => (mode.pitch_stop != 0)
            .then(|| f64::from(mode.pitch_stop) * model::net_moment_nm(p, inp, y)),
    }
}

/// The active guards negative at `y` as a bit set over [`EVENTS`]' indices: every guard
/// once, the PI's four from one PI evaluation, skipped where a bound puts the PI output far
/// within its limits, the others from [`guard`] (test `negative_guards_are_exactly_the_single_guards_below_zero`
/// holds the two to the same set).
#[inline]
fn negative_guards(
    p: &HydraulicParams,
    inp: &StepInput,
    pi_bound: &model::PiBound,
    mode: &Mode,
    y: &Y,
) -> u64 {
    let bit = |ev: Ev, negative: bool| u64::from(negative) << (ev as u32);
    let mut neg = 0u64;
    // Within the limits (the PI's only guard then is u_max − |u|) and far from them, the
    // bound settles the sign without evaluating x_p(β).
    if inp.pi_modes
        && !(mode.pi_limit == 0 && !mode.pi_frozen && pi_bound.surely_within_limits(p, inp, y))
    {
        let below = |g: Option<f64>| g.is_some_and(|g| g < 0.0);
        let [g0, g1, g2, g3] = pi_guards(p, inp, mode, y);
        neg |= bit(Ev::PiSaturates, below(g0))
            | bit(Ev::PiDesaturates, below(g1))
            | bit(Ev::PiFreezes, below(g2))
            | bit(Ev::PiThaws, below(g3));
    }
    // The other guards from `guard` itself (one place for their formulas): each asked for a
    // constant event, so the inlined `match` folds to that guard's few operations, and the
    // shared mode tests are computed once.
    let below = |ev: Ev| bit(ev, guard(p, inp, mode, ev, y).is_some_and(|g| g < 0.0));
    neg |= below(Ev::SlideStops)
        | below(Ev::StuckBreaks)
        | below(Ev::SpoolHitsHi)
        | below(Ev::SpoolHitsLo)
        | below(Ev::SpoolLeavesLimit)
        | below(Ev::Branch)
        | below(Ev::PitchHitsLo)
        | below(Ev::PitchHitsHi)
        | below(Ev::PitchLeavesStop);
    neg
}

fn sgn(x: f64, fallback: i8) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        fallback
    }
}

/// Switch the mode for event `ev` and project the state onto the new constraint.
fn transition(p: &HydraulicParams, inp: &StepInput, mode: &mut Mode, ev: Ev, y: &mut Y) {
    match ev {
        Ev::PiSaturates => {
            let (e, u) = model::pi_error_and_output(p, inp, y);
            mode.pi_limit = sgn(u, 1);
            mode.pi_frozen = p.pi.anti_windup && e * u > 0.0;
        }
        Ev::PiDesaturates => {
            mode.pi_limit = 0;
            mode.pi_frozen = false;
        }
        Ev::PiFreezes => mode.pi_frozen = true,
        Ev::PiThaws => mode.pi_frozen = false,
        Ev::SlideStops => {
            y[IX_V] = 0.0;
            let d = model::spool_drive(p, inp, mode, y);
            if d.abs() <= inp.friction_mps2 {
                mode.spool_stuck = true;
            } else {
                mode.slide = sgn(d, mode.slide);
            }
        }
        Ev::StuckBreaks => {
            mode.spool_stuck = false;
            y[IX_V] = 0.0;
            mode.slide = sgn(model::spool_drive(p, inp, mode, y), mode.slide);
        }
        Ev::SpoolHitsHi | Ev::SpoolHitsLo => {
            let s: i8 = if ev == Ev::SpoolHitsHi { 1 } else { -1 };
            y[IX_X] = f64::from(s) * p.x_vs_max_m;
            y[IX_V] = 0.0;
            mode.spool_limit = s;
            mode.spool_stuck = false;
        }
        Ev::SpoolLeavesLimit => {
            let s = mode.spool_limit;
            mode.spool_limit = 0;
            y[IX_V] = 0.0;
            mode.slide = -s;
            mode.spool_stuck = false;
        }
        Ev::Branch => {
            mode.branch = -mode.branch;
        }
        Ev::PitchHitsLo | Ev::PitchHitsHi => {
            let s: i8 = if ev == Ev::PitchHitsHi { 1 } else { -1 };
            y[IX_BETA] = if s > 0 {
                p.beta_max_rad
            } else {
                p.beta_min_rad
            };
            y[IX_OMEGA] = 0.0;
            mode.pitch_stop = s;
        }
        Ev::PitchLeavesStop => {
            mode.pitch_stop = 0;
        }
    }
}

/// Keep the state inside its hard bounds after a step (guards against round-off and the
/// derivative-limited pressures overshooting within a step).
fn project(p: &HydraulicParams, inp: &StepInput, mode: &Mode, y: &mut Y) {
    y[IX_PA] = y[IX_PA].clamp(p.p_min_pa, p.relief_pa);
    y[IX_PB] = y[IX_PB].clamp(p.p_min_pa, p.relief_pa);
    if let Some(x) = inp.locked_at_m {
        y[IX_X] = x;
        y[IX_V] = 0.0;
    } else {
        y[IX_X] = y[IX_X].clamp(-p.x_vs_max_m, p.x_vs_max_m);
        if mode.spool_limit != 0 || mode.spool_stuck {
            y[IX_V] = 0.0;
        }
    }
    y[IX_BETA] = y[IX_BETA].clamp(p.beta_min_rad, p.beta_max_rad);
    if mode.pitch_stop != 0 {
        y[IX_OMEGA] = 0.0;
    }
}

/// One blade over one interval: parameters and the inputs held over it.
#[derive(Clone, Copy, Debug)]
pub struct Blade<'a> {
    pub p: &'a HydraulicParams,
    pub inp: &'a StepInput,
    /// The PI bound's interval constants, from `p` and `inp` ([`Blade::new`]).
    pi_bound: model::PiBound,
    /// The derivative's parameter products, from `p`.
    k: model::DerivConsts,
}

impl<'a> Blade<'a> {
    /// The blade with parameters `p` over an interval with input `inp`.
    #[inline]
    pub fn new(p: &'a HydraulicParams, inp: &'a StepInput) -> Self {
        Blade {
            p,
            inp,
            pi_bound: model::PiBound::new(p, inp),
            k: model::DerivConsts::new(p),
        }
    }
}

impl integrate::System<N> for Blade<'_> {
    type Mode = Mode;
    const GUARDS: usize = EVENTS.len();

    #[inline]
    fn deriv(&self, mode: &Mode, y: &Y) -> Y {
        model::deriv_with(self.p, self.inp, &self.k, mode, y)
    }

    /// Without [`StepInput::pi_modes`] (the fixed step) the PI's four events, which come
    /// first in the event table, are never active: the search starts after them.
    #[inline(always)]
    fn guards(&self) -> core::ops::Range<usize> {
        if self.inp.pi_modes {
            0..EVENTS.len()
        } else {
            PI_EVENTS..EVENTS.len()
        }
    }

    #[inline(always)]
    fn guard(&self, mode: &Mode, i: usize, y: &Y) -> Option<f64> {
        guard(self.p, self.inp, mode, EVENTS[i], y)
    }

    #[inline]
    fn negative_guards(&self, mode: &Mode, y: &Y) -> u64 {
        negative_guards(self.p, self.inp, &self.pi_bound, mode, y)
    }

    fn transition(&self, mode: &mut Mode, i: usize, y: &mut Y) {
        transition(self.p, self.inp, mode, EVENTS[i], y)
    }

    #[inline]
    fn project(&self, mode: &Mode, y: &mut Y) {
        project(self.p, self.inp, mode, y)
    }

    fn prepare(&self, mode: &mut Mode, y: &mut Y) {
        prepare(self.p, self.inp, &self.pi_bound, mode, y)
    }

    /// 1 for every component, but under spool friction 0 for the spool velocity: its error is
    /// then measured against the stick–slip hop velocity of [`spool_velocity_scale_mps`]
    /// alone. Where a relative part rtol·|v_vs| stood beside it, it was the larger one in
    /// every hop (at the defaults 1e-3 · 0.1 m/s against 1e-5 · 0.19 m/s), so the hop scale
    /// did not act, and the error in where a hop ends, hence in the stuck opening that
    /// follows, put e_IEBP on another branch of the stick–slip hunting
    /// (`docs/design/numerics.md`). Without friction every factor is 1, the weights as
    /// before bit for bit; and so with a hop scale of 0 (no PI gain), which would leave the
    /// velocity no weight at all.
    fn rtol_factor(&self) -> Y {
        let mut f = [1.0; N];
        if self.inp.friction_mps2 > 0.0 && spool_velocity_scale_mps(self.p, self.inp) > 0.0 {
            f[IX_V] = 0.0;
        }
        f
    }

    /// x_vs,max; the spool velocity of [`spool_velocity_scale_mps`]; p_S; p_S; 1 rad;
    /// 1 rad/s; the PI integral that alone drives the voltage to its limit, T_i·u_max/k_p.
    fn scale(&self) -> Y {
        let p = self.p;
        let mut s = [0.0; N];
        s[IX_X] = p.x_vs_max_m;
        s[IX_V] = spool_velocity_scale_mps(p, self.inp);
        s[IX_PA] = p.p_s_pa;
        s[IX_PB] = p.p_s_pa;
        s[IX_BETA] = 1.0;
        s[IX_OMEGA] = 1.0;
        s[IX_Z] = if p.pi.kp > 0.0 {
            p.pi.ti_s * p.u_max_v / p.pi.kp
        } else {
            1.0
        };
        s
    }
}

/// Rate at which the spool PI moves the spool through the closed loop (1/s): a spool
/// displacement x_vs drives the piston at ẋ_p = K·x_vs, K = k_q·√((p_S − p_R)/2)/A_A (the
/// small-signal flow gain of [`super::tune::null_flow_gains`] at mid pressures, per cap-side
/// area), the PI error then moves at ė = (∂e/∂x_p)·ẋ_p and the voltage at u̇ ≈ k_p·ė, which
/// moves the spool's equilibrium k_u·u at λ = k_u·k_p·|∂e/∂x_p|·K times x_vs.
/// ∂e/∂x_p is 1 for the piston-metre error and 1/(dx_p/dβ) for the pitch-radian one.
pub fn loop_rate_per_s(p: &HydraulicParams, inp: &StepInput) -> f64 {
    let mid_pa = 0.5 * (p.p_s_pa + p.p_r_pa);
    let k = super::tune::null_flow_gains(p, mid_pa, mid_pa).1.max(0.0) / p.a_a_m2;
    let de_dxp = match p.pi.error {
        PiError::PistonM => 1.0,
        PiError::PitchRad => {
            1.0 / p
                .x_p_and_slope_near_m(inp.beta_cmd_rad, &inp.anchor)
                .1
                .abs()
        }
    };
    inp.k_u_m_per_v.abs() * p.pi.kp * de_dxp * k
}

/// Absolute-tolerance scale of the spool velocity (m/s), the velocity below which its
/// error no longer matters.
///
/// Without spool friction the fastest spool motion is its own oscillation at ω_vs over the
/// stroke: ω_vs·x_vs,max. With Coulomb friction F_C (VEF) the spool moves in stick–slip
/// hops far slower than that, and how accurately a hop's velocity is followed decides where
/// it stops and sticks, hence the flow (and pitch) over the whole stuck phase that follows.
/// A stuck spool breaks free when its drive ω_vs²(k_u·u − x_vs) reaches ±F_C; static and
/// kinetic friction being equal, it starts from zero net force and creeps after its sliding
/// equilibrium k_u·u ∓ F_C/ω_vs², i.e. with the PI voltage, at v ≈ k_u·u̇; from one reversal
/// to the next k_u·u crosses the dead band 2F_C/ω_vs². The voltage moves at the loop's rate
/// λ ([`loop_rate_per_s`]), so a hop's velocity is λ·2F_C/ω_vs² (capped by the frictionless
/// scale). docs/design/performance.md §2 compares it with the hops of the fine reference.
pub fn spool_velocity_scale_mps(p: &HydraulicParams, inp: &StepInput) -> f64 {
    let full_stroke = p.omega_vs_radps * p.x_vs_max_m;
    if inp.friction_mps2 > 0.0 {
        let band_m = 2.0 * inp.friction_mps2 / (p.omega_vs_radps * p.omega_vs_radps);
        (loop_rate_per_s(p, inp) * band_m).min(full_stroke)
    } else {
        full_stroke
    }
}

/// Mode fields that follow from the state and input rather than from a guard sign: the PI's
/// saturation and conditional integration where the state contradicts them (so the stiction
/// check below sees the voltage the step will use); friction gone → not stuck; unset slide/branch signs from v and x; under friction
/// the slide sign of a moving spool from its velocity; a spool at rest whose drive does
/// not exceed static friction is stuck (stiction).
fn prepare(
    p: &HydraulicParams,
    inp: &StepInput,
    pi_bound: &model::PiBound,
    mode: &mut Mode,
    y: &mut Y,
) {
    if inp.pi_modes {
        // Within the limits and far from them settle_pi keeps the mode as it is.
        if mode.pi_limit != 0 || mode.pi_frozen || !pi_bound.surely_within_limits(p, inp, y) {
            let (e, u) = model::pi_error_and_output(p, inp, y);
            mode.settle_pi(p, e, u);
        }
    } else {
        (mode.pi_limit, mode.pi_frozen) = (0, false);
    }
    if inp.friction_mps2 <= 0.0 {
        mode.spool_stuck = false;
    }
    if mode.slide == 0 {
        mode.slide = sgn(y[IX_V], 1);
    }
    // A sliding spool's friction opposes its velocity. Within a friction fault the guard
    // v·slide ≥ 0 keeps them in line; at its onset (or a restored state) the slide sign left
    // from the frictionless phase may not be, and the slide-stops transition would then stop
    // a moving spool at once (a jump of v_vs to 0) instead of braking it.
    if inp.friction_mps2 > 0.0
        && inp.locked_at_m.is_none()
        && mode.spool_limit == 0
        && !mode.spool_stuck
        && y[IX_V] != 0.0
    {
        mode.slide = sgn(y[IX_V], mode.slide);
    }
    if mode.branch == 0 {
        mode.branch = sgn(y[IX_X], 1);
    }
    if inp.friction_mps2 > 0.0
        && inp.locked_at_m.is_none()
        && mode.spool_limit == 0
        && !mode.spool_stuck
        && y[IX_V] == 0.0
        && model::spool_drive(p, inp, mode, y).abs() <= inp.friction_mps2
    {
        mode.spool_stuck = true;
    }
}

/// Bring the mode in line with the state before stepping (after an input change, e.g. a new
/// command or fault onset, a guard may already be negative): apply those transitions at once.
pub fn make_consistent(p: &HydraulicParams, inp: &StepInput, mode: &mut Mode, y: &mut Y) {
    integrate::events::make_consistent(&Blade::new(p, inp), mode, y);
}

/// Advance one fixed RK4 sub-step of length h with event location. Returns the number of
/// events.
pub fn substep(p: &HydraulicParams, inp: &StepInput, mode: &mut Mode, y: &mut Y, h: f64) -> u32 {
    fixed::substep(&Blade::new(p, inp), mode, y, h, &mut Stats::default())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::HydraulicConfig;
    use crate::model::actuator::model::PiTrim;

    fn inp(beta_cmd_rad: f64) -> StepInput {
        let p = HydraulicConfig::default().resolve("a").unwrap();
        StepInput::new(&p, beta_cmd_rad, 0.0, 0.0, 0.002, false, None)
    }

    #[test]
    fn the_guards_skipped_without_pi_modes_are_the_pi_events_and_never_active() {
        use integrate::System;
        let p = HydraulicConfig::default().resolve("a").unwrap();
        let mut y = [0.0; N];
        y[IX_PA] = 90e5;
        y[IX_PB] = 148e5;
        y[IX_BETA] = 0.2;
        assert_eq!(
            &EVENTS[..PI_EVENTS],
            &[
                Ev::PiSaturates,
                Ev::PiDesaturates,
                Ev::PiFreezes,
                Ev::PiThaws
            ]
        );
        for cmd in [0.2, 0.6, -0.4] {
            let mut i = inp(cmd);
            let modes = [
                Mode::default(),
                Mode {
                    pi_limit: 1,
                    pi_frozen: true,
                    ..Mode::default()
                },
                Mode {
                    pi_limit: -1,
                    ..Mode::default()
                },
            ];
            for mode in modes {
                i.pi_modes = false;
                let b = Blade::new(&p, &i);
                assert_eq!(b.guards(), PI_EVENTS..EVENTS.len());
                for (k, ev) in EVENTS.iter().enumerate().take(PI_EVENTS) {
                    assert_eq!(b.guard(&mode, k, &y), None, "event {ev:?}");
                }
                i.pi_modes = true;
                let b = Blade::new(&p, &i);
                assert_eq!(b.guards(), 0..EVENTS.len());
            }
        }
    }

    /// The shared evaluation of the guards marks exactly the guards that are active and
    /// negative one by one, over states near every guard's surface, every combination of the
    /// mode fields, with and without the PI modes, friction, a seized spool, a short, PI trims
    /// and anti-windup; and the PI's cheap bound is never wrong.
    #[test]
    fn negative_guards_are_exactly_the_single_guards_below_zero() {
        use integrate::System;
        let mut cfg = HydraulicConfig::default();
        let mut checked = 0u64;
        let mut marked = 0u64;
        let mut surely = 0u64;
        for anti_windup in [false, true] {
            cfg.anti_windup = anti_windup;
            let p = cfg.resolve("a").unwrap();
            // A small deterministic generator (xorshift) for the states.
            let mut r = 0x9E37_79B9_7F4A_7C15u64;
            let mut next = move || {
                r ^= r << 13;
                r ^= r >> 7;
                r ^= r << 17;
                (r >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
            };
            for case in 0..4000 {
                let friction = if case % 3 == 0 { 0.0 } else { 200.0 };
                let locked = (case % 7 == 0).then_some(1e-4);
                let mut i = StepInput::new(
                    &p,
                    0.3 + 0.3 * next(),
                    -3e4 * next(),
                    friction,
                    p.k_u_m_per_v * (1.0 + 0.2 * next()),
                    case % 11 == 0,
                    locked,
                );
                i.pi_modes = case % 2 == 0;
                if case % 4 == 1 {
                    i.trim = PiTrim {
                        gain: 1.0 + 0.3 * next(),
                        friction_mps2: if case % 8 == 1 { 150.0 } else { 0.0 },
                        band_m: 1e-5,
                        probe_v: if case % 16 == 1 { next().signum() } else { 0.0 },
                    };
                }
                let mut y = [0.0; N];
                y[IX_X] = p.x_vs_max_m * 1.05 * next();
                y[IX_V] = 0.05 * next();
                y[IX_PA] = p.p_s_pa * (0.5 + 0.5 * next());
                y[IX_PB] = p.p_s_pa * (0.5 + 0.5 * next());
                y[IX_BETA] = if case % 5 == 0 {
                    p.beta_min_rad + 1e-3 * next()
                } else {
                    0.3 + 0.3 * next()
                };
                y[IX_OMEGA] = 0.1 * next();
                y[IX_Z] = 2.0 * p.pi.ti_s * p.u_max_v / p.pi.kp * next();
                // The anchor at the interval's start, the state up to 0.03 rad from it.
                let i = i.anchored_at(&p, y[IX_BETA] + 0.03 * next());
                if model::pi_output_surely_within_limits(&p, &i, &y) {
                    let (_, u) = model::pi_error_and_output(&p, &i, &y);
                    assert!(u.abs() < p.u_max_v, "{u} {y:?} {i:?}");
                    surely += 1;
                }
                let b = Blade::new(&p, &i);
                for bits in 0..(1u32 << 9) {
                    let mode = Mode {
                        spool_stuck: bits & 1 != 0,
                        slide: if bits & 2 != 0 { 1 } else { -1 },
                        spool_limit: [0, 1, -1][(bits >> 2) as usize % 3],
                        pitch_stop: [0, 0, -1, 1][(bits >> 4) as usize & 3],
                        branch: if bits & 64 != 0 { 1 } else { -1 },
                        pi_limit: [0, 1, -1, 0][(bits >> 7) as usize & 3],
                        pi_frozen: bits & 128 != 0,
                    };
                    let mut want = 0u64;
                    for k in b.guards() {
                        if b.guard(&mode, k, &y).is_some_and(|g| g < 0.0) {
                            want |= 1 << k;
                        }
                    }
                    assert_eq!(b.negative_guards(&mode, &y), want, "{mode:?} {y:?} {i:?}");
                    checked += 1;
                    marked += u64::from(want != 0);
                }
            }
        }
        // The states reach both sides of the surfaces, and the PI's bound settles some of
        // them (most of these states are near or beyond a PI limit).
        assert!(
            marked > checked / 10 && marked < checked,
            "{marked} of {checked}"
        );
        assert!(surely > 40 && surely < 8000, "{surely} of 8000");
    }

    #[test]
    fn spool_hard_stop_is_located_and_holds_while_pushed_outward() {
        let p = HydraulicConfig::default().resolve("a").unwrap();
        let mut y = [0.0; N];
        y[IX_PA] = 90e5;
        y[IX_PB] = 148e5;
        y[IX_BETA] = 0.2;
        let i = inp(0.6); // far above: voltage saturated at +10 V
        let mut mode = Mode {
            slide: 1,
            branch: 1,
            ..Mode::default()
        };
        for _ in 0..200 {
            substep(&p, &i, &mut mode, &mut y, 5e-4);
            assert!(y[IX_X] <= p.x_vs_max_m);
        }
        assert_eq!(mode.spool_limit, 1);
        assert_eq!((y[IX_X], y[IX_V]), (p.x_vs_max_m, 0.0));
        assert!(y[IX_Z] > 0.0 || p.pi_error_of(0.2, 0.6) < 0.0);
    }

    #[test]
    fn pitch_stop_contact_is_exact_and_velocity_zeroed() {
        let p = HydraulicConfig::default().resolve("a").unwrap();
        let mut y = [0.0; N];
        y[IX_PA] = 90e5;
        y[IX_PB] = 148e5;
        y[IX_BETA] = 0.01;
        let i = inp(-0.2);
        let mut mode = Mode {
            slide: 1,
            branch: 1,
            ..Mode::default()
        };
        for _ in 0..2000 {
            substep(&p, &i, &mut mode, &mut y, 5e-4);
            assert!(y[IX_BETA] >= p.beta_min_rad);
        }
        assert_eq!(mode.pitch_stop, -1);
        assert_eq!((y[IX_BETA], y[IX_OMEGA]), (p.beta_min_rad, 0.0));
    }

    /// A blade held at its lower end stop (a load moment far beyond what the piston can lift)
    /// keeps the PI error e constant, so ∫e grows as z₀ + e·t and u = k_p(e + z/T_i) reaches
    /// +u_max at the known t* = (T_i(u_max/k_p − e) − z₀)/e. With conditional integration the
    /// integral then stops at exactly z* = T_i(u_max/k_p − e): a straddled switch would leave
    /// it up to e·h past z* (h the step). Both steppers with the PI modes on
    /// ([`StepInput::pi_modes`]), t* off their sub-step grid.
    #[test]
    fn pi_saturation_and_integrator_freeze_are_located_at_the_known_time() {
        use crate::model::integrate::{Method, Stepper, System};
        let cfg = HydraulicConfig {
            anti_windup: true,
            ..HydraulicConfig::default()
        };
        let p = cfg.resolve("a").unwrap();
        let beta_cmd = p.beta_min_rad + 0.1;
        let mut i = StepInput::new(&p, beta_cmd, -1.0e8, 0.0, p.k_u_m_per_v, false, None)
            .anchored_at(&p, p.beta_min_rad);
        i.pi_modes = true;
        let blade = Blade::new(&p, &i);
        let mut y0 = [0.0; N];
        (y0[IX_PA], y0[IX_PB]) = (p.p_s_pa / 2.0, p.p_s_pa / 2.0);
        y0[IX_BETA] = p.beta_min_rad;
        let (e, _) = model::pi_error_and_output(&p, &i, &y0);
        assert!(e > 0.0, "{e}");
        let z_star = p.pi.ti_s * (p.u_max_v / p.pi.kp - e);
        let dt = 0.0125;
        let t_star = 0.0171;
        y0[IX_Z] = z_star - e * t_star;
        for method in [
            Method::Rk4Fixed { h_max_s: 5e-4 },
            Method::Bs32 {
                rtol: 1e-3,
                atol: 1e-5,
                h_max_s: dt,
            },
        ] {
            let mut y = y0;
            let mut mode = Mode {
                slide: 1,
                branch: 1,
                pitch_stop: -1,
                ..Mode::default()
            };
            let mut st = Stepper::new(method);
            // Before the crossing: integrating, within the limits.
            st.advance(&blade, &mut mode, &mut y, dt, |_| {}).unwrap();
            assert_eq!((mode.pi_limit, mode.pi_frozen), (0, false), "{method:?}");
            let z1 = z_star - e * (t_star - dt);
            assert!((y[IX_Z] - z1).abs() <= 1e-12 * z1.abs(), "{method:?}");
            for _ in 0..3 {
                st.advance(&blade, &mut mode, &mut y, dt, |_| {}).unwrap();
            }
            assert_eq!(mode.pitch_stop, -1, "{method:?}: the blade left the stop");
            assert_eq!((mode.pi_limit, mode.pi_frozen), (1, true), "{method:?}");
            // Held at z*: the crossing located to the locator's 1e-9 of the step.
            let err = (y[IX_Z] - z_star).abs();
            assert!(
                err <= 1e-9 * e * dt,
                "{method:?}: |z − z*| = {err:e}, e·dt = {:e}",
                e * dt
            );
            let (_, u) = model::pi_error_and_output(&p, &i, &y);
            assert!(
                (u - p.u_max_v).abs() <= 1e-9 * p.u_max_v,
                "{method:?}: u = {u}"
            );
            assert!(st.stats.events >= 1 && st.stats.locate_iters >= 1);
            assert_eq!(blade.guard(&mode, 1, &y).map(|g| g >= -1e-9), Some(true));
        }
    }

    /// Desaturation at a known time: without conditional integration and with the blade held
    /// as above, ∫e rises as z₀ + e·t from below −T_i(u_max/k_p + e), so the PI sits at −u_max
    /// and leaves it at the known t* where z = −T_i(u_max/k_p + e). The adaptive step is cut
    /// there (a piece ends at t*); ∫e stays linear in both modes.
    #[test]
    fn pi_desaturation_is_located_at_the_known_time() {
        use crate::model::integrate::{Method, Stepper};
        let p = HydraulicConfig::default().resolve("a").unwrap();
        assert!(!p.pi.anti_windup);
        let mut i = StepInput::new(
            &p,
            p.beta_min_rad + 0.1,
            -1.0e8,
            0.0,
            p.k_u_m_per_v,
            false,
            None,
        )
        .anchored_at(&p, p.beta_min_rad);
        i.pi_modes = true;
        let mut y0 = [0.0; N];
        (y0[IX_PA], y0[IX_PB]) = (p.p_s_pa / 2.0, p.p_s_pa / 2.0);
        y0[IX_BETA] = p.beta_min_rad;
        let (e, _) = model::pi_error_and_output(&p, &i, &y0);
        assert!(e > 0.0, "{e}");
        let z_off = -p.pi.ti_s * (p.u_max_v / p.pi.kp + e);
        let (t_star, dt) = (0.0093, 0.0125);
        y0[IX_Z] = z_off - e * t_star;
        for method in [
            Method::Rk4Fixed { h_max_s: 5e-4 },
            Method::Bs32 {
                rtol: 1e-3,
                atol: 1e-5,
                h_max_s: dt,
            },
        ] {
            let mut y = y0;
            let mut mode = Mode {
                slide: 1,
                branch: 1,
                pitch_stop: -1,
                ..Mode::default()
            };
            let mut st = Stepper::new(method);
            let mut t = 0.0;
            let mut piece_ends = Vec::new();
            st.advance(&Blade::new(&p, &i), &mut mode, &mut y, dt, |pc| {
                t += pc.h_s;
                piece_ends.push(t);
            })
            .unwrap();
            assert_eq!((mode.pi_limit, mode.pitch_stop), (0, -1), "{method:?}");
            assert!(st.stats.events >= 1, "{method:?}: {:?}", st.stats);
            if let Method::Bs32 { .. } = method {
                let near = piece_ends
                    .iter()
                    .map(|&te| (te - t_star).abs())
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    near <= 1e-9 * dt,
                    "{method:?}: no piece ends at t* ({near:e} s off)"
                );
            }
            let z = z_off + e * (dt - t_star);
            assert!((y[IX_Z] - z).abs() <= 1e-12 * z.abs(), "{method:?}");
        }
    }
}
