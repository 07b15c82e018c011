//! Event handling shared by the steppers: bringing the mode in line with the state, and
//! locating a guard crossing within a step.

use super::{Stats, System};

/// Passes of [`make_consistent`] over the guards before it gives up (a cycle of transitions).
const CONSISTENCY_PASSES: usize = 8;

/// Bring the mode in line with the state before stepping (after an input change, e.g. a new
/// command or fault onset, a guard may already be negative): [`System::prepare`], then apply
/// the transition of every active negative guard, repeated until none is negative (at most
/// 8 passes).
pub fn make_consistent<S: System<N>, const N: usize>(
    sys: &S,
    mode: &mut S::Mode,
    y: &mut [f64; N],
) {
    sys.prepare(mode, y);
    for _ in 0..CONSISTENCY_PASSES {
        // Usually nothing is negative: one pass of the shared guard evaluation settles it
        // (the same answer as the loop below finding nothing to switch).
        if sys.negative_guards(mode, y) == 0 {
            break;
        }
        let mut changed = false;
        for i in sys.guards() {
            if let Some(g) = sys.guard(mode, i, y) {
                if g < 0.0 {
                    sys.transition(mode, i, y);
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
}

/// Earliest crossing over a trial step of length `h` from `y0` to `y1`, among the guards
/// active in `mode` that are ≥ 0 at `y0` and < 0 at `y1`: `(τ, guard)`. `trial(τ)` must give
/// the end state of the same step method over a step of length τ from `y0`; it is called
/// by the locator only.
pub fn earliest_crossing<S: System<N>, const N: usize>(
    sys: &S,
    mode: &S::Mode,
    y0: &[f64; N],
    y1: &[f64; N],
    h: f64,
    stats: &mut Stats,
    mut trial: impl FnMut(f64) -> [f64; N],
) -> Option<(f64, usize)> {
    let mut best: Option<(f64, usize)> = None;
    // The end first, all guards at once: a guard still ≥ 0 there needs no value at the start.
    // Ascending order, as the ties below are broken in favour of the lower index.
    let mut neg = sys.negative_guards(mode, y1);
    while neg != 0 {
        let i = neg.trailing_zeros() as usize;
        neg &= neg - 1;
        let Some(g1) = sys.guard(mode, i, y1) else {
            continue;
        };
        if g1 >= 0.0 || g1.is_nan() {
            continue;
        }
        let Some(g0) = sys.guard(mode, i, y0) else {
            continue;
        };
        if g0 >= 0.0 {
            let (tau, iters) = locate(h, g0, g1, |t| sys.guard(mode, i, &trial(t)));
            stats.locate_iters += u64::from(iters);
            if best.is_none_or(|(t, _)| tau < t) {
                best = Some((tau, i));
            }
        }
    }
    best
}

/// Step length τ ∈ (0, h] at which a guard crosses zero, given g(0) = `g0` ≥ 0 and
/// g(h) = `g1` < 0, where `g(τ)` evaluates the guard at the end of a step of length τ
/// (`None` counts as 0). Illinois regula falsi, stopped when the bracket is below 1e-9·h
/// or after 40 iterations. Returns the bracket end on the violated side (g < 0 there), or the
/// point where g is exactly 0 if an iterate hits it, so the transition is applied at or just
/// past the surface; and the number of guard evaluations.
pub fn locate(h: f64, g0: f64, g1: f64, mut g: impl FnMut(f64) -> Option<f64>) -> (f64, u32) {
    let (mut a, mut ga, mut b, mut gb) = (0.0, g0, h, g1);
    let mut side = 0i8;
    let mut iters = 0u32;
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
        let gt = g(t).unwrap_or(0.0);
        iters += 1;
        if gt == 0.0 {
            // On the surface (a guard linear in τ is hit at the first iteration): this is the
            // crossing, not the end b on the violated side, which may still be the whole step.
            return (t, iters);
        }
        if gt > 0.0 {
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
    }
    (b, iters)
}
