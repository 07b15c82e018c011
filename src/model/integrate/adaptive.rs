//! Bogacki–Shampine 3(2) with error control and located events.
//!
//! The pair (Bogacki & Shampine, Appl. Math. Lett. 2(4), 1989, 321–325; the method behind
//! MATLAB's `ode23`): three new stages per step with the last stage evaluated at the new
//! point (first-same-as-last, so an accepted step's k4 is the next step's k1), a third-order
//! solution propagated (local extrapolation) and a second-order one for the error estimate.
//! Chosen over Dormand–Prince 5(4) because the step size here is bounded by stability as much
//! as by accuracy (a pressure mode near −3000 s⁻¹ against an end stop), so the cheaper step
//! wins; docs/design/performance.md has the measurements.
//!
//! Error test: max_j |y₁ − ŷ₁|_j / (atol·scale_j + rtol·max(|y₀_j|, |y₁_j|)) ≤ 1, scale from
//! [`System::scale`]. New step h·min(5, max(0.2, 0.9·err^(−1/3))). The last step of an interval
//! is clipped to end on the interval boundary. Each interval begins after an input change, so
//! the first step of the next interval tries what this interval's first step proposed.
//! Events: an accepted step whose end makes an active guard negative is cut at the crossing
//! located on the same BS32 step of length τ (two new stages per locator iteration), as the
//! fixed stepper does on RK4.

use super::events::{earliest_crossing, make_consistent};
use super::{all_finite, Error, Piece, Stats, System, MAX_EVENTS_PER_STEP};

/// Error-control parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Control {
    pub rtol: f64,
    pub atol: f64,
    /// Largest step (s).
    pub h_max_s: f64,
}

/// Smallest step (s): below it a step is accepted even if the error test fails (counted in
/// [`Stats::forced_min_steps`]) so that a pathological right-hand side cannot stall a call.
pub const H_MIN_S: f64 = 1e-8;

/// The smallest step is also at least the interval over this many (but never above the
/// largest step): however tight the tolerances or stiff the system, one interval takes at most
/// this many accepted steps (or interval / h_max when h_max is smaller). Each rejected trial
/// shrinks the step by at least 10 % and an accepted one grows it at most 5-fold, so there are
/// at most ln 5 / ln(1/0.9) ≈ 15.3 rejections per accepted step, plus ln(h_max/h_min)/ln(1/0.9)
/// at the start: the cost of an interval is bounded whatever the configuration
/// (`docs/configuration.md`, "Cost per call"). With the default tolerances the smallest step
/// taken is ≈ 4 % of a 12.5-ms interval, 180 times this floor, so the floor is never met.
pub const MAX_STEPS_PER_INTERVAL: f64 = 4096.0;

const A21: f64 = 0.5;
const A32: f64 = 0.75;
const B1: f64 = 2.0 / 9.0;
const B2: f64 = 1.0 / 3.0;
const B3: f64 = 4.0 / 9.0;
/// b − b̂ (third- minus second-order weights; b̂ = 7/24, 1/4, 1/3, 1/8).
const E1: f64 = 2.0 / 9.0 - 7.0 / 24.0;
const E2: f64 = 1.0 / 3.0 - 1.0 / 4.0;
const E3: f64 = 4.0 / 9.0 - 1.0 / 3.0;
const E4: f64 = -1.0 / 8.0;

/// x^(−1/3) for finite x > 0 to about 1e-7 relative: a bit-level first guess and three
/// Newton steps on y⁻³ = x. The step-size factor needs a few digits, not libm's cbrt
/// (which was 5 % of an adaptive call).
#[inline]
fn inv_cbrt(x: f64) -> f64 {
    // Exponent divided by −3 around the bias: the guess is within a factor of about 1.3.
    let bits = x.to_bits();
    let mut y = f64::from_bits(0x553E_F0FF_289D_D796u64.wrapping_sub(bits / 3));
    for _ in 0..3 {
        y *= (4.0 - x * y * y * y) / 3.0;
    }
    y
}

/// The third-order end point of a step of length h from y with k1 = f(y) given (two stage
/// evaluations).
#[inline]
fn end_point<S: System<N>, const N: usize>(
    sys: &S,
    mode: &S::Mode,
    y: &[f64; N],
    k1: &[f64; N],
    h: f64,
) -> ([f64; N], [f64; N], [f64; N]) {
    let mut t = [0.0; N];
    for i in 0..N {
        t[i] = y[i] + h * A21 * k1[i];
    }
    let k2 = sys.deriv(mode, &t);
    for i in 0..N {
        t[i] = y[i] + h * A32 * k2[i];
    }
    let k3 = sys.deriv(mode, &t);
    let mut y1 = [0.0; N];
    for i in 0..N {
        y1[i] = y[i] + h * (B1 * k1[i] + B2 * k2[i] + B3 * k3[i]);
    }
    (y1, k2, k3)
}

/// Advance over `dt_s`. `h_next` carries the first step to try between intervals: the step
/// the error estimate of this interval's first step proposes for it (0: start at
/// min(h_max, dt)/16).
#[allow(clippy::too_many_arguments)]
pub fn advance<S: System<N>, const N: usize>(
    sys: &S,
    mode: &mut S::Mode,
    y: &mut [f64; N],
    dt_s: f64,
    ctl: &Control,
    h_next: &mut f64,
    stats: &mut Stats,
    mut on_piece: impl FnMut(Piece<'_, N>),
) -> Result<(), Error> {
    // The absolute part of every weight of the error norm, once per interval (the same
    // products as at every step).
    let scale = sys.scale();
    let mut atol_w = [0.0; N];
    for i in 0..N {
        atol_w[i] = ctl.atol * scale[i];
    }
    // rtol · 1 is rtol bit for bit: components without a factor keep their weights.
    let factor = sys.rtol_factor();
    let mut rtol_w = [0.0; N];
    for i in 0..N {
        rtol_w[i] = ctl.rtol * factor[i];
    }
    let h_max = ctl.h_max_s.min(dt_s);
    // Never above h_max_s, so every clamp below has min ≤ max.
    let h_min = H_MIN_S.max(dt_s / MAX_STEPS_PER_INTERVAL).min(ctl.h_max_s);
    let mut h_try = if *h_next > 0.0 {
        h_next.min(ctl.h_max_s)
    } else {
        h_max / 16.0
    }
    .max(h_min);
    let mut t = 0.0;
    let mut chained_events = 0u32;
    // Every interval starts after an input change (a new command), so the step that suits
    // the start of this one is the best first try for the next, rather than the proposal
    // left at the smooth end of this one.
    let mut h_first: Option<f64> = None;
    make_consistent(sys, mode, y);
    let mut k1 = sys.deriv(mode, y);
    stats.rhs_evals += 1;
    loop {
        let remaining = dt_s - t;
        if remaining <= 1e-12 * dt_s {
            break;
        }
        // Land on the interval end without leaving a sliver.
        let h = if remaining <= h_try {
            remaining
        } else if remaining < 2.0 * h_try {
            0.5 * remaining
        } else {
            h_try
        };
        let (y1, k2, k3) = end_point(sys, mode, y, &k1, h);
        let k4 = sys.deriv(mode, &y1);
        stats.rhs_evals += 3;
        let mut err: f64 = 0.0;
        for i in 0..N {
            let e = h * (E1 * k1[i] + E2 * k2[i] + E3 * k3[i] + E4 * k4[i]);
            let w = atol_w[i] + rtol_w[i] * y[i].abs().max(y1[i].abs());
            // `err = err.max(r)` without its NaN handling, the same value: `err` starts at
            // +0 and is never NaN, a NaN r is skipped by both, and the only other difference
            // could be the sign of a zero `err`, which nothing below can see (it is only
            // compared with 0 and 1).
            let r = e.abs() / w;
            if r > err {
                err = r;
            }
        }
        if !err.is_finite() && all_finite(&y1) {
            // e.g. 0/0 with zero weights: treat as a failed test.
            err = f64::INFINITY;
        }
        if err > 1.0 && h > h_min {
            stats.rejected += 1;
            let fac = if err.is_finite() {
                (0.9 * inv_cbrt(err)).max(0.2)
            } else {
                0.2
            };
            h_try = (h * fac).max(h_min);
            continue;
        }
        if err > 1.0 {
            stats.forced_min_steps += 1;
        }
        if !all_finite(&y1) {
            return Err(Error::NonFinite { t_s: t });
        }
        stats.steps += 1;
        let y0 = *y;
        let best = if chained_events < MAX_EVENTS_PER_STEP {
            let before = stats.locate_iters;
            let m = *mode;
            let b = earliest_crossing(sys, &m, &y0, &y1, h, stats, |tau| {
                end_point(sys, &m, &y0, &k1, tau).0
            });
            stats.rhs_evals += 2 * (stats.locate_iters - before);
            b
        } else {
            stats.event_cap_hits += 1;
            None
        };
        let fac = if err > 0.0 {
            (0.9 * inv_cbrt(err)).clamp(0.2, 5.0)
        } else {
            5.0
        };
        if h_first.is_none() {
            h_first = Some((h * fac).clamp(h_min, ctl.h_max_s));
        }
        match best {
            None => {
                *y = y1;
                sys.project(mode, y);
                let clipped = h < h_try;
                h_try =
                    if clipped { h_try.max(h * fac) } else { h * fac }.clamp(h_min, ctl.h_max_s);
                t += h;
                on_piece(Piece {
                    h_s: h,
                    y0: &y0,
                    y1: y,
                });
                chained_events = 0;
                // First same as last, unless the projection moved the state.
                k1 = if *y == y1 {
                    k4
                } else {
                    stats.rhs_evals += 1;
                    sys.deriv(mode, y)
                };
            }
            Some((tau, ev)) => {
                if tau > 0.0 {
                    *y = end_point(sys, mode, &y0, &k1, tau).0;
                    stats.rhs_evals += 2;
                }
                sys.transition(mode, ev, y);
                sys.project(mode, y);
                make_consistent(sys, mode, y);
                stats.events += 1;
                chained_events += 1;
                t += tau;
                on_piece(Piece {
                    h_s: tau,
                    y0: &y0,
                    y1: y,
                });
                k1 = sys.deriv(mode, y);
                stats.rhs_evals += 1;
                // The step to the event was accurate; keep the proposal.
                h_try = h_try.clamp(h_min, ctl.h_max_s);
            }
        }
    }
    *h_next = h_first.unwrap_or(h_try);
    Ok(())
}

#[cfg(test)]
mod inv_cbrt_tests {
    use super::inv_cbrt;

    #[test]
    fn inverse_cube_root_is_accurate_over_the_error_ratios_met() {
        let mut x = 1e-30;
        while x < 1e30 {
            let r = inv_cbrt(x) * x.cbrt();
            assert!((r - 1.0).abs() < 1e-6, "x = {x:e}: {r}");
            x *= 1.37;
        }
    }
}
