//! Valve faults at actuator level (Table 5): VSL (eq 19), VCS (eq 21), VEF with stiction
//! (eqs 17–18), VWV (eq 20).

use hydropitch::config::HydraulicConfig;
use hydropitch::model::actuator::*;

const CALL_S: f64 = 0.0125;

fn params() -> HydraulicParams {
    HydraulicConfig::default().resolve("a").unwrap()
}

fn all(v: ValveCondition) -> [ValveCondition; 3] {
    [v; 3]
}

fn cmd(t: f64) -> f64 {
    (20.0
        + 2.0 * (2.0 * std::f64::consts::PI * 0.1 * t).sin()
        + 0.7 * (2.0 * std::f64::consts::PI * 0.27 * t).sin())
    .to_radians()
}

#[test]
fn spool_stuck_positive_runs_blade_to_feather_and_negative_to_fine_pitch() {
    let p = params();
    for (x, stop, pressurised_b) in [(0.01, p.beta_max_rad, true), (-0.01, p.beta_min_rad, false)] {
        let mut bank = HydraulicBank::new(&p, [20f64.to_radians(); 3], [-2.0e4; 3]);
        let v = all(ValveCondition {
            spool_lock: SpoolLock::At(x),
            ..Default::default()
        });
        for i in 0..(20.0 / CALL_S) as usize {
            bank.advance(&p, CALL_S, [cmd(i as f64 * CALL_S); 3], [-2.0e4; 3], &v);
            let s = &bank.blades[0];
            assert_eq!(s.x_vs_m, x);
            assert!(s.p_a_pa >= p.p_min_pa && s.p_a_pa <= p.relief_pa);
            assert!(s.p_b_pa >= p.p_min_pa && s.p_b_pa <= p.relief_pa);
        }
        let s = &bank.blades[0];
        assert_eq!(s.beta_rad, stop);
        assert_eq!(s.beta_dot_radps, 0.0);
        // Stalled with the valve open: the supplied chamber reaches p_S, the other p_R.
        let (sup, ret) = if pressurised_b {
            (s.p_b_pa, s.p_a_pa)
        } else {
            (s.p_a_pa, s.p_b_pa)
        };
        assert!(
            (sup - p.p_s_pa).abs() < 0.5e5 && (ret - p.p_r_pa).abs() < 0.5e5,
            "{sup} {ret}"
        );
    }
}

#[test]
fn spool_hold_latches_onset_position_and_releases_without_jump() {
    let p = params();
    let mut bank = HydraulicBank::new(&p, [20f64.to_radians(); 3], [0.0; 3]);
    let healthy = all(ValveCondition::default());
    let mut t = 0.0;
    while t < 3.0 {
        bank.advance(&p, CALL_S, [cmd(t); 3], [0.0; 3], &healthy);
        t += CALL_S;
    }
    let x0 = bank.blades[0].x_vs_m;
    assert!(x0 != 0.0);
    let hold = all(ValveCondition {
        spool_lock: SpoolLock::Hold,
        ..Default::default()
    });
    for _ in 0..40 {
        bank.advance(&p, CALL_S, [cmd(t); 3], [0.0; 3], &hold);
        t += CALL_S;
        assert_eq!(bank.blades[0].x_vs_m, x0);
        assert_eq!(bank.blades[0].lock_latch_m, Some(x0));
    }
    let before = bank.blades[0].clone();
    bank.advance(&p, 1e-5, [cmd(t); 3], [0.0; 3], &healthy);
    let after = &bank.blades[0];
    assert_eq!(after.lock_latch_m, None);
    // Released from rest: the spool moves only by ½·a·dt² in 10 µs.
    assert!((after.x_vs_m - before.x_vs_m).abs() < 1e-6);
    assert!((after.beta_rad - before.beta_rad).abs() < 1e-6);
}

#[test]
fn voltage_short_centres_spool_and_blade_stays_put() {
    let p = params();
    let mut bank = HydraulicBank::new(&p, [20f64.to_radians(); 3], [-2.0e4; 3]);
    let mut t = 0.0;
    while t < 3.0 {
        bank.advance(
            &p,
            CALL_S,
            [cmd(t); 3],
            [-2.0e4; 3],
            &all(ValveCondition::default()),
        );
        t += CALL_S;
    }
    let beta_onset = bank.blades[0].beta_rad;
    let z_onset = bank.blades[0].pi_integral;
    let short = all(ValveCondition {
        voltage_short: true,
        ..Default::default()
    });
    // 1/(ζ_vs ω_vs) ≈ 9.6 ms: ten time constants is 0.1 s.
    for _ in 0..8 {
        bank.advance(&p, CALL_S, [cmd(t); 3], [-2.0e4; 3], &short);
        t += CALL_S;
    }
    assert!(
        bank.blades[0].x_vs_m.abs() < 1e-5,
        "{}",
        bank.blades[0].x_vs_m
    );
    assert_eq!(bank.blades[0].u_v, 0.0);
    for _ in 0..400 {
        bank.advance(&p, CALL_S, [cmd(t); 3], [-2.0e4; 3], &short);
        t += CALL_S;
    }
    // A closed valve holds the blade: only the oil volume that flowed while the spool was
    // centring, and the compressibility, move it.
    assert!((bank.blades[0].beta_rad - beta_onset).abs() < 0.2f64.to_radians());
    // The PI keeps integrating under the fault.
    assert!(bank.blades[0].pi_integral != z_onset);
}

#[test]
fn friction_holds_spool_until_drive_exceeds_it() {
    // A small command step: the PI voltage (and the solenoid drive ω²k_u u) ramps up through
    // the integrator; the spool must stay exactly at rest while |drive| ≤ F_C.
    let p = params();
    let fc = 260.0;
    let b0 = 20f64.to_radians();
    let mut bank = HydraulicBank::new(&p, [b0; 3], [0.0; 3]);
    let v = all(ValveCondition {
        friction_mps2: fc,
        ..Default::default()
    });
    let w2k = p.omega_vs_radps.powi(2) * p.k_u_m_per_v;
    let mut moved_at = None;
    for i in 0..2400 {
        bank.advance(&p, CALL_S, [b0 + 0.05f64.to_radians(); 3], [0.0; 3], &v);
        let s = &bank.blades[0];
        let drive = w2k * s.u_v;
        if s.x_vs_m != 0.0 {
            moved_at.get_or_insert(i);
        } else {
            assert_eq!(s.beta_rad, b0);
        }
        if moved_at.is_none() {
            assert!(
                drive.abs() <= fc * 1.01 + w2k * p.pi.kp * 1e-4,
                "drive {drive} with spool at rest"
            );
        }
    }
    let i = moved_at.expect("the integrator must eventually break the spool free");
    assert!(i > 0);
    assert!(bank.blades[0].beta_rad > b0);
}

#[test]
fn friction_slows_tracking_and_more_friction_slows_it_more() {
    let p = params();
    let run = |fc: f64| {
        let mut bank = HydraulicBank::new(&p, [20f64.to_radians(); 3], [0.0; 3]);
        let v = all(ValveCondition {
            friction_mps2: fc,
            ..Default::default()
        });
        for i in 0..(40.0 / CALL_S) as usize {
            bank.advance(&p, CALL_S, [cmd(i as f64 * CALL_S); 3], [0.0; 3], &v);
        }
        bank.blades[0].sq_err_integral_rad2s
    };
    let (e0, e1, e3) = (run(0.0), run(45.0), run(260.0));
    assert!(e0 < e1 && e1 < e3, "{e0} {e1} {e3}");
}

#[test]
fn reduced_voltage_gain_slows_tracking() {
    let p = params();
    let run = |ku: Option<f64>| {
        let mut bank = HydraulicBank::new(&p, [20f64.to_radians(); 3], [0.0; 3]);
        let v = all(ValveCondition {
            k_u_m_per_v: ku,
            ..Default::default()
        });
        for i in 0..(40.0 / CALL_S) as usize {
            bank.advance(&p, CALL_S, [cmd(i as f64 * CALL_S); 3], [0.0; 3], &v);
        }
        bank.blades[0].sq_err_integral_rad2s
    };
    let (e0, e1, e3) = (run(None), run(Some(0.0005)), run(Some(0.00023)));
    assert!(e0 < e1 && e1 < e3, "{e0} {e1} {e3}");
    // With k_u·u_max = 2.3 mm < x_max the spool can open at most 2.3 mm: the blade can go no
    // faster (in the steady state) than the orifice/damping balance at that opening (step.rs closed form with
    // x_max replaced), and much slower than healthy.
    let mut bank = HydraulicBank::new(&p, [20f64.to_radians(); 3], [0.0; 3]);
    let v = all(ValveCondition {
        k_u_m_per_v: Some(0.00023),
        ..Default::default()
    });
    let mut t = 0.0;
    while bank.blades[0].beta_rad < 29f64.to_radians() && t < 60.0 {
        bank.advance(&p, CALL_S, [30f64.to_radians(); 3], [0.0; 3], &v);
        t += CALL_S;
    }
    let mut reduced = p.clone();
    reduced.x_vs_max_m = 0.00023 * p.u_max_v;
    let bound: f64 = (0..90)
        .map(|i| {
            0.1f64.to_radians()
                / full_spool_rate_radps(&reduced, (20.05 + 0.1 * i as f64).to_radians(), 0.0, 1)
        })
        .sum();
    // 10 % margin: the start from the null pressures is a transient, not steady flow.
    assert!(t >= 0.9 * bound, "{t} s vs bound {bound} s");
    let healthy_time = 9f64.to_radians() / full_spool_rate_radps(&p, 25f64.to_radians(), 0.0, 1);
    assert!(t > 3.0 * healthy_time, "{t} vs {healthy_time}");
}
