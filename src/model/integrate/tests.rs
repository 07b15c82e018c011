//! The steppers on problems with known answers, without the actuator.

use super::*;

/// y' = −λy.
struct Decay {
    lambda: f64,
}

impl System<1> for Decay {
    type Mode = ();
    const GUARDS: usize = 0;
    fn deriv(&self, _: &(), y: &[f64; 1]) -> [f64; 1] {
        [-self.lambda * y[0]]
    }
    fn guard(&self, _: &(), _: usize, _: &[f64; 1]) -> Option<f64> {
        None
    }
    fn transition(&self, _: &mut (), _: usize, _: &mut [f64; 1]) {}
}

/// y' = −y from y = 1 until y falls to `level` (guard y − level ≥ 0), then y' = +1: the
/// crossing is at t* = ln(1/level), and y(t) = level + (t − t*) after it. State 1 is the
/// clock (t' = 1), used to read the crossing time off the transition.
struct DecayThenRamp {
    level: f64,
    crossed_at: std::cell::Cell<f64>,
}

impl System<2> for DecayThenRamp {
    type Mode = bool; // true once ramping
    const GUARDS: usize = 1;
    fn deriv(&self, ramp: &bool, y: &[f64; 2]) -> [f64; 2] {
        [if *ramp { 1.0 } else { -y[0] }, 1.0]
    }
    fn guard(&self, ramp: &bool, _: usize, y: &[f64; 2]) -> Option<f64> {
        (!*ramp).then(|| y[0] - self.level)
    }
    fn transition(&self, ramp: &mut bool, _: usize, y: &mut [f64; 2]) {
        *ramp = true;
        self.crossed_at.set(y[1]);
    }
}

fn run_decay(method: Method, t_end: f64, calls: u32) -> (f64, Stats) {
    let sys = Decay { lambda: 1.0 };
    let mut st = Stepper::new(method);
    let mut y = [1.0];
    for _ in 0..calls {
        st.advance(&sys, &mut (), &mut y, t_end / f64::from(calls), |_| {})
            .unwrap();
    }
    (y[0], st.stats)
}

#[test]
fn rk4_fixed_converges_at_fourth_order_on_exponential_decay() {
    let exact = (-1.0f64).exp();
    let err = |h: f64| (run_decay(Method::Rk4Fixed { h_max_s: h }, 1.0, 1).0 - exact).abs();
    let (e1, e2, e3) = (err(0.1), err(0.05), err(0.025));
    let (o1, o2) = ((e1 / e2).log2(), (e2 / e3).log2());
    assert!(
        (o1 - 4.0).abs() < 0.1 && (o2 - 4.0).abs() < 0.1,
        "orders {o1} {o2}"
    );
    // RK4's local error of e^(−h) is h⁵/120; over 10 steps ≈ 10·h⁵/120·e^(−1)…
    assert!(e1 < 1e-6 && e1 > 1e-8, "{e1}");
}

#[test]
fn bs32_error_follows_the_tolerance_on_exponential_decay() {
    let exact = (-2.0f64).exp();
    let mut prev: Option<(f64, u64)> = None;
    for tol in [1e-4, 1e-6, 1e-8] {
        let m = Method::Bs32 {
            rtol: tol,
            atol: tol,
            h_max_s: 1.0,
        };
        let (y, s) = run_decay(m, 2.0, 4);
        let e = (y - exact).abs();
        // Error per unit time of the order of the tolerance (local extrapolation: the
        // propagated third-order solution is better than the estimate).
        assert!(e < 10.0 * tol, "tol {tol}: error {e}");
        assert_eq!(s.rhs_evals, 4 + 3 * (s.steps + s.rejected));
        if let Some((pe, ps)) = prev {
            // 100× tighter: error smaller, steps up by about 100^(1/3) ≈ 4.6.
            assert!(e < pe);
            let r = s.steps as f64 / ps as f64;
            assert!((2.5..9.0).contains(&r), "step ratio {r}");
        }
        prev = Some((e, s.steps));
    }
}

#[test]
fn bs32_takes_longer_steps_on_slower_dynamics() {
    let run = |lambda: f64| {
        let sys = Decay { lambda };
        let mut st = Stepper::new(Method::Bs32 {
            rtol: 1e-6,
            atol: 0.0,
            h_max_s: 10.0,
        });
        let mut y = [1.0];
        st.advance(&sys, &mut (), &mut y, 1.0, |_| {}).unwrap();
        st.stats.steps
    };
    // Relative error control only: the step scales as 1/λ (between 50× and 5× for λ 1 → 50,
    // allowing for the start-up).
    let (slow, fast) = (run(1.0), run(50.0));
    assert!(
        slow * 5 < fast && fast < slow * 50,
        "{slow} vs {fast} steps"
    );
}

#[test]
fn locator_finds_a_known_root() {
    // g(τ) = cos τ − 1/2 on [0, 2]: root π/3.
    let (tau, iters) = locate(2.0, 0.5, 2f64.cos() - 0.5, |t| Some(t.cos() - 0.5));
    assert!((tau - std::f64::consts::FRAC_PI_3).abs() < 2e-9, "{tau}");
    assert!(
        tau.cos() - 0.5 <= 0.0,
        "returned end must be on the violated side"
    );
    assert!(iters < 20, "{iters} iterations");
}

use events::locate;

#[test]
fn locator_returns_an_exact_hit_of_a_linear_guard() {
    // g(τ) = 1 − 4τ on [0, 1]: regula falsi lands on τ = 1/4 at its first iterate, g = 0
    // there exactly; that is the crossing (not the end of the step).
    let (tau, iters) = locate(1.0, 1.0, -3.0, |t| Some(1.0 - 4.0 * t));
    assert_eq!((tau, iters), (0.25, 1));
}

/// A conditional integrator, the shape of the spool PI's anti-windup switch: y' = c while
/// y < level (guard level − y ≥ 0), then held (y' = 0). The guard is linear in time, so
/// the locator's first iterate hits it exactly; the crossing is t* = level / c and y stays
/// at `level` exactly after it. State 1 is the clock.
struct Freeze {
    c: f64,
    level: f64,
}

impl System<2> for Freeze {
    type Mode = bool; // true once held
    const GUARDS: usize = 1;
    fn deriv(&self, held: &bool, _: &[f64; 2]) -> [f64; 2] {
        [if *held { 0.0 } else { self.c }, 1.0]
    }
    fn guard(&self, held: &bool, _: usize, y: &[f64; 2]) -> Option<f64> {
        (!*held).then(|| self.level - y[0])
    }
    fn transition(&self, held: &mut bool, _: usize, _: &mut [f64; 2]) {
        *held = true;
    }
}

#[test]
fn a_freeze_switch_is_located_at_its_known_time_by_both_steppers() {
    let sys = Freeze {
        c: 0.37,
        level: 0.37 * 0.0171,
    };
    for method in [
        Method::Rk4Fixed { h_max_s: 5e-4 },
        Method::Bs32 {
            rtol: 1e-3,
            atol: 1e-5,
            h_max_s: 0.0125,
        },
    ] {
        let mut st = Stepper::new(method);
        let (mut y, mut held, mut t) = ([0.0, 0.0], false, 0.0);
        let mut ends = Vec::new();
        for _ in 0..4 {
            st.advance(&sys, &mut held, &mut y, 0.0125, |p| {
                t += p.h_s;
                ends.push(t);
            })
            .unwrap();
        }
        assert!(held, "{method:?}");
        assert!(
            (y[0] - sys.level).abs() <= 1e-15,
            "{method:?}: {} vs {}",
            y[0],
            sys.level
        );
        assert_eq!(st.stats.events, 1, "{method:?}");
        if let Method::Bs32 { .. } = method {
            let near = ends.iter().map(|&e| (e - 0.0171).abs()).fold(1.0, f64::min);
            assert!(near <= 1e-12, "{method:?}: no piece ends at t* ({near:e})");
        }
    }
}

fn crossing_run(method: Method, dt: f64, calls: u32) -> (f64, f64, f64, Stats) {
    let sys = DecayThenRamp {
        level: 0.25,
        crossed_at: std::cell::Cell::new(f64::NAN),
    };
    let mut st = Stepper::new(method);
    let mut y = [1.0, 0.0];
    let mut ramp = false;
    let mut pieces_t = 0.0;
    for _ in 0..calls {
        st.advance(&sys, &mut ramp, &mut y, dt, |p| pieces_t += p.h_s)
            .unwrap();
    }
    assert!(ramp);
    assert!((pieces_t - dt * f64::from(calls)).abs() < 1e-12);
    (sys.crossed_at.get(), y[0], y[1], st.stats)
}

#[test]
fn guard_crossing_is_located_at_the_known_time_by_both_steppers() {
    let t_star = 4f64.ln(); // e^(−t) = 1/4
    let t_end = 2.0;
    let exact_end = 0.25 + (t_end - t_star);
    for method in [
        Method::Rk4Fixed { h_max_s: 0.01 },
        Method::Bs32 {
            rtol: 1e-9,
            atol: 1e-9,
            h_max_s: 0.05,
        },
    ] {
        let (tc, y_end, clock, s) = crossing_run(method, 0.0125, 160);
        assert!((clock - t_end).abs() < 1e-12);
        assert_eq!(s.events, 1, "{method:?}");
        // The crossing time is found to the locator tolerance plus the method's error in y.
        assert!(
            (tc - t_star).abs() < 1e-8,
            "{method:?}: t* {tc} vs {t_star}"
        );
        assert!(
            (y_end - exact_end).abs() < 1e-8,
            "{method:?}: {y_end} vs {exact_end}"
        );
    }
}

#[test]
fn coarse_fixed_steps_still_locate_the_crossing_inside_a_step() {
    // One sub-step of 0.5 s around t* ≈ 1.386: the event is located inside the step, not at
    // its end; what is left of t* error is RK4's own over that step.
    let (tc, _, _, s) = crossing_run(Method::Rk4Fixed { h_max_s: 0.5 }, 0.5, 4);
    assert_eq!(s.events, 1);
    assert!((tc - 4f64.ln()).abs() < 2e-3, "{tc}");
    assert!(s.locate_iters > 0);
}

#[test]
fn a_bad_interval_is_an_error_and_leaves_the_state() {
    let mut st = Stepper::new(Method::Rk4Fixed { h_max_s: 0.1 });
    let mut y = [1.0];
    for dt in [0.0, -1.0, f64::NAN] {
        assert!(matches!(
            st.advance(&Decay { lambda: 1.0 }, &mut (), &mut y, dt, |_| {}),
            Err(Error::BadInterval { .. })
        ));
    }
    assert_eq!(y, [1.0]);
}

#[test]
fn a_non_finite_state_is_reported_not_propagated() {
    // y' = y² blows up at t = 1 from y = 1.
    struct Blow;
    impl System<1> for Blow {
        type Mode = ();
        const GUARDS: usize = 0;
        fn deriv(&self, _: &(), y: &[f64; 1]) -> [f64; 1] {
            [y[0] * y[0] * 1e300]
        }
        fn guard(&self, _: &(), _: usize, _: &[f64; 1]) -> Option<f64> {
            None
        }
        fn transition(&self, _: &mut (), _: usize, _: &mut [f64; 1]) {}
    }
    let mut st = Stepper::new(Method::Rk4Fixed { h_max_s: 0.1 });
    let mut y = [1.0];
    let r = st.advance(&Blow, &mut (), &mut y, 1.0, |_| {});
    assert!(matches!(r, Err(Error::NonFinite { .. })), "{r:?}");
    assert!(y[0].is_finite());
}
