//! Integrators for piecewise-smooth ODE systems with discrete modes: y' = f(mode, y), with
//! guard functions g_i(mode, y) that are ≥ 0 while the mode is valid. A step whose trial end
//! makes an active guard negative is cut at the crossing (Illinois regula falsi on the step
//! length, [`events::locate`]), the system switches mode and projects the state
//! ([`System::transition`]), and the rest of the interval is integrated in the new mode.
//!
//! Owns step sizes, stage buffers (fixed arrays on the stack), counters ([`Stats`]) and its
//! errors ([`Error`]). Knows no physics: the derivative, the guards and the mode logic come
//! from the [`System`]. Never allocates.
//!
//! Two steppers share the event logic: [`fixed`] (classical RK4 on equal sub-steps aligned with
//! the interval, the reference) and [`adaptive`] (an embedded Runge–Kutta pair with error
//! control). [`Method`] selects one; [`Stepper`] carries the per-trajectory memory (next step
//! size, counters).

pub mod adaptive;
pub mod events;
pub mod fixed;

use serde::{Deserialize, Serialize};

/// A piecewise-smooth system of `N` states with discrete modes and guard functions.
pub trait System<const N: usize> {
    /// The discrete state, constant within a step.
    type Mode: Copy;
    /// Number of guard functions (indices 0..GUARDS), at most 64.
    const GUARDS: usize;

    /// The guards that can be active for this system's inputs, a sub-range of 0..GUARDS; the
    /// event search visits only these. A guard outside it must be `None` in every mode (a
    /// system whose inputs switch a group of events off says so once here instead of in
    /// every guard call).
    #[inline(always)]
    fn guards(&self) -> core::ops::Range<usize> {
        0..Self::GUARDS
    }

    /// y' in `mode` at `y`.
    fn deriv(&self, mode: &Self::Mode, y: &[f64; N]) -> [f64; N];

    /// Guard `i` in `mode` at `y`: ≥ 0 while the mode is valid, `None` when guard `i` is not
    /// active in this mode.
    fn guard(&self, mode: &Self::Mode, i: usize, y: &[f64; N]) -> Option<f64>;

    /// The guards of [`System::guards`] that are active in `mode` and negative at `y`, as a
    /// bit set (bit i: `guard(mode, i, y)` is `Some(g)` with g < 0; a NaN guard is not
    /// negative). The event search and [`events::make_consistent`] ask this first and evaluate
    /// single guards only for the set bits, which are rare: a system whose guards share work
    /// (one PI output for several guards, the mode tests) overrides it with straight-line
    /// code, which must give exactly this set. At most 64 guards.
    #[inline]
    fn negative_guards(&self, mode: &Self::Mode, y: &[f64; N]) -> u64 {
        let mut neg = 0u64;
        for i in self.guards() {
            if self.guard(mode, i, y).is_some_and(|g| g < 0.0) {
                neg |= 1 << i;
            }
        }
        neg
    }

    /// Guard `i` has crossed zero at `y`: switch the mode and project the state onto the new
    /// constraint.
    fn transition(&self, mode: &mut Self::Mode, i: usize, y: &mut [f64; N]);

    /// Keep the state inside hard bounds after every accepted step (round-off, clamps).
    fn project(&self, _mode: &Self::Mode, _y: &mut [f64; N]) {}

    /// Called before the guards are checked for consistency (see
    /// [`events::make_consistent`]): set up mode fields that depend on the state or input
    /// rather than on a guard sign.
    fn prepare(&self, _mode: &mut Self::Mode, _y: &mut [f64; N]) {}

    /// Natural magnitude of each component, for the adaptive error norm: the absolute
    /// tolerance of component j is `atol · scale[j]`.
    fn scale(&self) -> [f64; N] {
        [1.0; N]
    }

    /// Factor on the relative tolerance of each component, for the adaptive error norm: the
    /// relative tolerance of component j is `rtol · rtol_factor[j]` (1 for every component
    /// unless a system says otherwise).
    fn rtol_factor(&self) -> [f64; N] {
        [1.0; N]
    }
}

/// Which stepper the configuration names (`actuator.hydraulic.integrator`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Kind {
    /// Fixed-step classical RK4, the reference.
    #[serde(rename = "rk4-fixed")]
    Rk4Fixed,
    /// Bogacki–Shampine 3(2) with error control, the default (docs/design/performance.md §3).
    #[default]
    #[serde(rename = "bs32-adaptive")]
    Bs32Adaptive,
}

/// Which stepper, with its parameters (validated by the configuration).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Method {
    /// Classical RK4 on n = ⌈dt/h_max⌉ equal sub-steps per interval.
    Rk4Fixed { h_max_s: f64 },
    /// Bogacki–Shampine 3(2) with error control (see [`adaptive`]).
    Bs32 { rtol: f64, atol: f64, h_max_s: f64 },
}

/// Largest number of events handled within one fixed sub-step or one adaptive interval
/// before further guard crossings are ignored for the rest of it (Zeno protection); counted
/// in [`Stats::event_cap_hits`].
pub const MAX_EVENTS_PER_STEP: u32 = 16;

/// Counters of one trajectory (cumulative).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Stats {
    /// Accepted steps (fixed: sub-step pieces; adaptive: accepted trial steps).
    pub steps: u64,
    /// Rejected adaptive trial steps (error too large).
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Located events (mode transitions at a crossing).
    pub events: u64,
    /// Regula-falsi iterations spent locating them.
    pub locate_iters: u64,
    /// Times the event cap [`MAX_EVENTS_PER_STEP`] was reached.
    pub event_cap_hits: u64,
    /// Adaptive steps accepted at the minimum step size although the error test failed.
    pub forced_min_steps: u64,
}

impl Stats {
    /// Add another trajectory's counters.
    pub fn add(&mut self, o: &Stats) {
        self.steps += o.steps;
        self.rejected += o.rejected;
        self.rhs_evals += o.rhs_evals;
        self.events += o.events;
        self.locate_iters += o.locate_iters;
        self.event_cap_hits += o.event_cap_hits;
        self.forced_min_steps += o.forced_min_steps;
    }
}

/// What an integrator can report.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Error {
    /// The state became non-finite; the state is left at the last finite value.
    NonFinite { t_s: f64 },
    /// The interval is not a finite positive length.
    BadInterval { dt_s: f64 },
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Error::NonFinite { t_s } => {
                write!(
                    f,
                    "integrator: state became non-finite {t_s} s into the interval"
                )
            }
            Error::BadInterval { dt_s } => write!(f, "integrator: bad interval length {dt_s} s"),
        }
    }
}

impl std::error::Error for Error {}

/// One accepted piece of the trajectory, for quadratures carried outside the state.
#[derive(Clone, Copy, Debug)]
pub struct Piece<'a, const N: usize> {
    /// Length (s).
    pub h_s: f64,
    /// State at its start and end (after projection).
    pub y0: &'a [f64; N],
    pub y1: &'a [f64; N],
}

/// Per-trajectory memory of a stepper: the method, the adaptive step-size proposal carried
/// between intervals, and the counters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stepper {
    pub method: Method,
    /// Next adaptive step size to try (s); 0 = choose from the derivative.
    pub h_next_s: f64,
    pub stats: Stats,
}

impl Stepper {
    pub fn new(method: Method) -> Self {
        Stepper {
            method,
            h_next_s: 0.0,
            stats: Stats::default(),
        }
    }

    /// Advance `y` (in `mode`) over an interval of `dt_s`. `on_piece` is called for each
    /// accepted piece: each fixed sub-step (not split at events) or each adaptive step
    /// piece. Returns `Err` if the state turned non-finite (left at its last finite value).
    pub fn advance<S: System<N>, const N: usize>(
        &mut self,
        sys: &S,
        mode: &mut S::Mode,
        y: &mut [f64; N],
        dt_s: f64,
        on_piece: impl FnMut(Piece<'_, N>),
    ) -> Result<(), Error> {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(Error::BadInterval { dt_s });
        }
        match self.method {
            Method::Rk4Fixed { h_max_s } => {
                let n = fixed::substeps_for(h_max_s, dt_s);
                fixed::advance(sys, mode, y, dt_s, n, &mut self.stats, on_piece)
            }
            Method::Bs32 {
                rtol,
                atol,
                h_max_s,
            } => {
                let ctl = adaptive::Control {
                    rtol,
                    atol,
                    h_max_s,
                };
                adaptive::advance(
                    sys,
                    mode,
                    y,
                    dt_s,
                    &ctl,
                    &mut self.h_next_s,
                    &mut self.stats,
                    on_piece,
                )
            }
        }
    }
}

#[inline]
pub(crate) fn all_finite<const N: usize>(y: &[f64; N]) -> bool {
    y.iter().all(|v| v.is_finite())
}

#[cfg(test)]
mod tests;
