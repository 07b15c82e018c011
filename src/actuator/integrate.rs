//! Fixed-step classical RK4 for one blade, with event location for the mode changes (spool
//! stiction, spool hard stops, orifice branch at x_vs = 0, pitch end stops): a trial step that
//! crosses an event surface is cut at the crossing (Illinois regula falsi on the step length),
//! the mode is switched with the state projected onto the constraint, and the rest of the
//! sub-step is integrated in the new mode.
//!
//! Owns only the stepping of a state vector; no allocation, no parameters or fault logic of
//! its own. Mode semantics and the right-hand side come from `model`.

use super::model::{self, Mode, StepInput, IX_BETA, IX_OMEGA, IX_PA, IX_PB, IX_V, IX_X, N, Y};
use super::params::HydraulicParams;

/// One classical RK4 step of length h in a fixed mode.
#[inline]
pub fn rk4(p: &HydraulicParams, inp: &StepInput, mode: &Mode, y: &Y, h: f64) -> Y {
    let k1 = model::deriv(p, inp, mode, y);
    let mut t = [0.0; N];
    for i in 0..N {
        t[i] = y[i] + 0.5 * h * k1[i];
    }
    let k2 = model::deriv(p, inp, mode, &t);
    for i in 0..N {
        t[i] = y[i] + 0.5 * h * k2[i];
    }
    let k3 = model::deriv(p, inp, mode, &t);
    for i in 0..N {
        t[i] = y[i] + h * k3[i];
    }
    let k4 = model::deriv(p, inp, mode, &t);
    let mut out = [0.0; N];
    for i in 0..N {
        out[i] = y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}

/// Event kinds; each has a guard function that is ≥ 0 while the current mode is valid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Ev {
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

const EVENTS: [Ev; 9] = [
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

/// Guard of event `ev` in `mode` at `y`; `None` when the event is not active in this mode.
fn guard(p: &HydraulicParams, inp: &StepInput, mode: &Mode, ev: Ev, y: &Y) -> Option<f64> {
    let locked = inp.locked_at_m.is_some();
    let fc = inp.friction_mps2;
    let spool_free = !locked && mode.spool_limit == 0 && !mode.spool_stuck;
    match ev {
        Ev::SlideStops => (spool_free && fc > 0.0).then(|| y[IX_V] * f64::from(mode.slide)),
        Ev::StuckBreaks => (!locked && mode.spool_stuck && mode.spool_limit == 0)
            .then(|| fc - model::spool_drive(p, inp, y).abs()),
        Ev::SpoolHitsHi => spool_free.then(|| p.x_vs_max_m - y[IX_X]),
        Ev::SpoolHitsLo => spool_free.then(|| y[IX_X] + p.x_vs_max_m),
        Ev::SpoolLeavesLimit => (!locked && mode.spool_limit != 0)
            .then(|| fc + f64::from(mode.spool_limit) * model::spool_drive(p, inp, y)),
        Ev::Branch => (!locked).then(|| y[IX_X] * f64::from(mode.branch)),
        Ev::PitchHitsLo => (mode.pitch_stop == 0).then(|| y[IX_BETA] - p.beta_min_rad),
        Ev::PitchHitsHi => (mode.pitch_stop == 0).then(|| p.beta_max_rad - y[IX_BETA]),
        Ev::PitchLeavesStop => (mode.pitch_stop != 0)
            .then(|| f64::from(mode.pitch_stop) * model::net_moment_nm(p, inp, y)),
    }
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
        Ev::SlideStops => {
            y[IX_V] = 0.0;
            let d = model::spool_drive(p, inp, y);
            if d.abs() <= inp.friction_mps2 {
                mode.spool_stuck = true;
            } else {
                mode.slide = sgn(d, mode.slide);
            }
        }
        Ev::StuckBreaks => {
            mode.spool_stuck = false;
            y[IX_V] = 0.0;
            mode.slide = sgn(model::spool_drive(p, inp, y), mode.slide);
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

/// Bring the mode in line with the state before stepping (after an input change, e.g. a new
/// command or fault onset, a guard may already be negative): apply those transitions at once.
pub fn make_consistent(p: &HydraulicParams, inp: &StepInput, mode: &mut Mode, y: &mut Y) {
    if inp.friction_mps2 <= 0.0 {
        mode.spool_stuck = false;
    }
    if mode.slide == 0 {
        mode.slide = sgn(y[IX_V], 1);
    }
    if mode.branch == 0 {
        mode.branch = sgn(y[IX_X], 1);
    }
    // A spool at rest whose drive does not exceed static friction is stuck (stiction).
    if inp.friction_mps2 > 0.0
        && inp.locked_at_m.is_none()
        && mode.spool_limit == 0
        && !mode.spool_stuck
        && y[IX_V] == 0.0
        && model::spool_drive(p, inp, y).abs() <= inp.friction_mps2
    {
        mode.spool_stuck = true;
    }
    for _ in 0..8 {
        let mut changed = false;
        for &ev in EVENTS.iter() {
            if let Some(g) = guard(p, inp, mode, ev, y) {
                if g < 0.0 {
                    transition(p, inp, mode, ev, y);
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
}

/// Advance one sub-step of length h with event location. Returns the number of events.
pub fn substep(p: &HydraulicParams, inp: &StepInput, mode: &mut Mode, y: &mut Y, h: f64) -> u32 {
    let mut remaining = h;
    let mut events = 0u32;
    make_consistent(p, inp, mode, y);
    while remaining > 0.0 {
        let trial = rk4(p, inp, mode, y, remaining);
        // Earliest crossing among the triggered guards.
        let mut best: Option<(f64, Ev)> = None;
        if events < 16 {
            for &ev in EVENTS.iter() {
                let Some(g0) = guard(p, inp, mode, ev, y) else {
                    continue;
                };
                let Some(g1) = guard(p, inp, mode, ev, &trial) else {
                    continue;
                };
                if g0 >= 0.0 && g1 < 0.0 {
                    let tau = locate(p, inp, mode, ev, y, remaining, g0, g1);
                    if best.is_none_or(|(t, _)| tau < t) {
                        best = Some((tau, ev));
                    }
                }
            }
        }
        match best {
            None => {
                *y = trial;
                project(p, inp, mode, y);
                remaining = 0.0;
            }
            Some((tau, ev)) => {
                if tau > 0.0 {
                    *y = rk4(p, inp, mode, y, tau);
                }
                transition(p, inp, mode, ev, y);
                project(p, inp, mode, y);
                make_consistent(p, inp, mode, y);
                remaining -= tau;
                events += 1;
                if remaining <= 1e-12 * h {
                    remaining = 0.0;
                }
            }
        }
    }
    events
}

/// Step length τ ∈ [0, h] at which the guard of `ev` crosses zero (Illinois regula falsi on
/// g(RK4(y, τ))). Returns the bracket end on the violated side, so the transition is applied
/// at or just past the surface.
#[allow(clippy::too_many_arguments)]
fn locate(
    p: &HydraulicParams,
    inp: &StepInput,
    mode: &Mode,
    ev: Ev,
    y: &Y,
    h: f64,
    g0: f64,
    g1: f64,
) -> f64 {
    let (mut a, mut ga, mut b, mut gb) = (0.0, g0, h, g1);
    let mut side = 0i8;
    for _ in 0..40 {
        if b - a <= 1e-9 * h {
            break;
        }
        let t = if ga - gb != 0.0 {
            b - gb * (b - a) / (gb - ga)
        } else {
            0.5 * (a + b)
        };
        let t = t.clamp(a + 1e-3 * (b - a), b - 1e-3 * (b - a));
        let gt = guard(p, inp, mode, ev, &rk4(p, inp, mode, y, t)).unwrap_or(0.0);
        if gt >= 0.0 {
            a = t;
            ga = gt;
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        } else {
            b = t;
            gb = gt;
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        }
        if gt.abs() == 0.0 {
            break;
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actuator::model::IX_Z;
    use crate::actuator::HydraulicConfig;

    fn inp(beta_cmd_rad: f64) -> StepInput {
        StepInput {
            beta_cmd_rad,
            m_a_nm: 0.0,
            friction_mps2: 0.0,
            k_u_m_per_v: 0.002,
            voltage_short: false,
            locked_at_m: None,
        }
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
}
