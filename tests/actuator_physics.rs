//! Physical behaviour of the healthy actuator that can be checked by hand: static balance,
//! sign conventions, and the full-spool pitch rate of the steady orifice/damping balance.

use hydropitch::config::HydraulicConfig;
use hydropitch::model::actuator::*;

const CALL_S: f64 = 0.0125;

fn params() -> HydraulicParams {
    HydraulicConfig::default().resolve("a").unwrap()
}

fn locked(x: f64) -> [ValveCondition; 3] {
    [ValveCondition {
        spool_lock: SpoolLock::At(x),
        ..Default::default()
    }; 3]
}

#[test]
fn initial_state_is_at_static_balance_and_stays_at_rest() {
    let p = params();
    for (beta_deg, ma) in [(0.5f64, -3.0e4), (30.0, 2.0e4), (80.0, -5.0e4)] {
        let b0 = beta_deg.to_radians();
        let mut bank = HydraulicBank::new(&p, [b0; 3], [ma; 3]);
        let s = &bank.blades[0];
        assert!((s.hydraulic_moment_nm(&p) + ma).abs() < 1e-6 * ma.abs());
        assert!(
            s.p_a_pa > p.p_r_pa
                && s.p_a_pa < p.p_s_pa
                && s.p_b_pa > p.p_r_pa
                && s.p_b_pa < p.p_s_pa
        );
        for _ in 0..80 {
            bank.advance(
                &p,
                CALL_S,
                [b0; 3],
                [ma; 3],
                &[ValveCondition::default(); 3],
            );
        }
        assert!((bank.blades[0].beta_rad - b0).abs() < 1e-9, "{beta_deg}");
    }
}

#[test]
fn held_blade_settles_where_hydraulic_moment_balances_aerodynamic_moment() {
    let p = params();
    let b0 = 30f64.to_radians();
    for ma in [-4.0e4, 4.0e4] {
        let mut bank = HydraulicBank::new(&p, [b0; 3], [0.0; 3]);
        for _ in 0..(8.0 / CALL_S) as usize {
            bank.advance(
                &p,
                CALL_S,
                [b0; 3],
                [ma; 3],
                &[ValveCondition::default(); 3],
            );
        }
        let s = &bank.blades[0];
        // eq 10 at rest: F·r_p·g(β) + M_A = 0; the PI integral returns β to the command.
        let residual = s.piston_force_n(&p) * p.torque_arm_m * p.g(s.beta_rad) + ma;
        assert!(residual.abs() < 0.01 * ma.abs(), "residual {residual}");
        assert!(s.beta_dot_radps.abs() < 1e-4);
        assert!((s.beta_rad - b0).abs() < 0.01f64.to_radians());
    }
}

#[test]
fn positive_spool_drives_pitch_up_and_negative_down() {
    // x_vs > 0: supply to B (rod side), A to return (eq 2a): F < 0, dx_p/dβ < 0, M_T > 0.
    let p = params();
    let b0 = 45f64.to_radians();
    for x in [0.004, -0.004] {
        let mut bank = HydraulicBank::new(&p, [b0; 3], [0.0; 3]);
        let mut prev = b0;
        for _ in 0..40 {
            bank.advance(&p, CALL_S, [b0; 3], [0.0; 3], &locked(x));
            let b = bank.blades[0].beta_rad;
            assert!((b - prev) * x >= 0.0);
            prev = b;
        }
        let s = &bank.blades[0];
        assert!(s.beta_dot_radps * x > 0.0);
        assert!(s.piston_force_n(&p) * x < 0.0);
        assert!(s.hydraulic_moment_nm(&p) * x > 0.0);
    }
}

#[test]
fn geometry_slope_is_negative_over_the_pitch_range() {
    let p = params();
    for i in 0..=90 {
        assert!(p.dx_p_dbeta_m((i as f64).to_radians()) < 0.0);
    }
    // eq 8 with Table 4: x_p(0°) ≈ 1.577 m, x_p(90°) ≈ 0.375 m (1.2-m stroke inside l_p = 2 m).
    assert!((p.x_p_m(0.0) - 1.577).abs() < 1e-3);
    assert!((p.x_p_m(90f64.to_radians()) - 0.375).abs() < 1e-3);
}

/// Rate when the blade first passes `at`, spool locked at ±x_max.
fn simulated_rate(p: &HydraulicParams, from: f64, at: f64, dir: i8, ma: f64) -> (f64, f64) {
    let mut bank = HydraulicBank::new(p, [from; 3], [ma; 3]);
    let x = f64::from(dir) * p.x_vs_max_m;
    for _ in 0..2000 {
        bank.advance(p, CALL_S / 4.0, [from; 3], [ma; 3], &locked(x));
        let s = &bank.blades[0];
        if (s.beta_rad - at) * f64::from(dir) >= 0.0 {
            return (s.beta_rad, s.beta_dot_radps);
        }
    }
    panic!("never reached");
}

#[test]
fn full_spool_rate_matches_steady_orifice_balance() {
    // Closed form (step.rs): both orifices at x_max, q_A = A_A ẋ_p, q_B = −A_B ẋ_p, and
    // F·dx_p/dβ − B β̇ + M_A = 0. The simulation starts 4° away, several hydraulic time
    // constants (1/(ζ_p ω_p) ≈ 0.07 s), so it is quasi-steady: 2 % tolerance.
    let p = params();
    for ma in [0.0, -2.0e4] {
        for (from, dir) in [(1.0f64, 1i8), (9.0, -1)] {
            let (b, rate) = simulated_rate(&p, from.to_radians(), 5f64.to_radians(), dir, ma);
            let expect = full_spool_rate_radps(&p, b, ma, dir);
            assert!(
                (rate - expect).abs() < 0.02 * expect.abs(),
                "dir {dir} ma {ma}: {} vs {} deg/s",
                rate.to_degrees(),
                expect.to_degrees()
            );
        }
    }
    // Faster down than up: the cap side (A) is filled from supply with the larger area.
    let up = full_spool_rate_radps(&p, 0.0, 0.0, 1);
    let down = full_spool_rate_radps(&p, 0.0, 0.0, -1);
    assert!(up > 0.0 && down < 0.0 && down.abs() > up);
    // The paper's baseline controller limits the command rate to 8°/s: the actuator must be
    // at least as fast over the range.
    for i in 0..=18 {
        let b = (5.0 * i as f64).to_radians();
        assert!(full_spool_rate_radps(&p, b, 0.0, 1).to_degrees() >= 8.0);
    }
}

#[test]
fn substeps_are_equal_and_cover_the_interval() {
    let p = params();
    assert_eq!(substeps_for(&p, 0.0125), 25);
    assert_eq!(substeps_for(&p, 0.0126), 26);
    assert_eq!(substeps_for(&p, 1e-6), 1);
}
