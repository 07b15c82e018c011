//! Fixed-step classical RK4 with located events: each interval is split into n equal
//! sub-steps; a sub-step whose trial end crosses a guard is cut at the crossing, the mode
//! switched, and the rest of the sub-step integrated in the new mode. The reference method
//! (`"integrator": "rk4-fixed"`).

use super::events::{earliest_crossing, make_consistent};
use super::{all_finite, Error, Piece, Stats, System, MAX_EVENTS_PER_STEP};

/// Number of equal sub-steps for an interval: ⌈dt / h_max⌉ (at least 1, at most 10⁷).
pub fn substeps_for(h_max_s: f64, dt_s: f64) -> u32 {
    let n = (dt_s / h_max_s * (1.0 - 1e-12)).ceil();
    if n.is_finite() && n >= 1.0 {
        n.min(1.0e7) as u32
    } else {
        1
    }
}

/// One classical RK4 step of length h in a fixed mode.
#[inline]
pub fn rk4<S: System<N>, const N: usize>(
    sys: &S,
    mode: &S::Mode,
    y: &[f64; N],
    h: f64,
) -> [f64; N] {
    let k1 = sys.deriv(mode, y);
    let mut t = [0.0; N];
    for i in 0..N {
        t[i] = y[i] + 0.5 * h * k1[i];
    }
    let k2 = sys.deriv(mode, &t);
    for i in 0..N {
        t[i] = y[i] + 0.5 * h * k2[i];
    }
    let k3 = sys.deriv(mode, &t);
    for i in 0..N {
        t[i] = y[i] + h * k3[i];
    }
    let k4 = sys.deriv(mode, &t);
    let mut out = [0.0; N];
    for i in 0..N {
        out[i] = y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}

/// Advance one sub-step of length h with event location. Returns the number of events.
pub fn substep<S: System<N>, const N: usize>(
    sys: &S,
    mode: &mut S::Mode,
    y: &mut [f64; N],
    h: f64,
    stats: &mut Stats,
) -> u32 {
    let mut remaining = h;
    let mut events = 0u32;
    make_consistent(sys, mode, y);
    while remaining > 0.0 {
        let trial = rk4(sys, mode, y, remaining);
        stats.rhs_evals += 4;
        let best = if events < MAX_EVENTS_PER_STEP {
            let before = stats.locate_iters;
            let m = *mode;
            let y0 = *y;
            let best = earliest_crossing(sys, &m, &y0, &trial, remaining, stats, |t| {
                rk4(sys, &m, &y0, t)
            });
            stats.rhs_evals += 4 * (stats.locate_iters - before);
            best
        } else {
            stats.event_cap_hits += 1;
            None
        };
        stats.steps += 1;
        match best {
            None => {
                *y = trial;
                sys.project(mode, y);
                remaining = 0.0;
            }
            Some((tau, ev)) => {
                if tau > 0.0 {
                    *y = rk4(sys, mode, y, tau);
                    stats.rhs_evals += 4;
                }
                sys.transition(mode, ev, y);
                sys.project(mode, y);
                make_consistent(sys, mode, y);
                remaining -= tau;
                events += 1;
                if remaining <= 1e-12 * h {
                    remaining = 0.0;
                }
            }
        }
    }
    stats.events += u64::from(events);
    events
}

/// Advance over `dt_s` in `n` equal sub-steps; `on_piece` sees each sub-step.
pub fn advance<S: System<N>, const N: usize>(
    sys: &S,
    mode: &mut S::Mode,
    y: &mut [f64; N],
    dt_s: f64,
    n: u32,
    stats: &mut Stats,
    mut on_piece: impl FnMut(Piece<'_, N>),
) -> Result<(), Error> {
    let h = dt_s / f64::from(n);
    for k in 0..n {
        let y0 = *y;
        substep(sys, mode, y, h, stats);
        if !all_finite(y) {
            *y = y0;
            return Err(Error::NonFinite {
                t_s: f64::from(k) * h,
            });
        }
        on_piece(Piece {
            h_s: h,
            y0: &y0,
            y1: y,
        });
    }
    Ok(())
}
