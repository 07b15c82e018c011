//! Physics checks of the coupled floating model (each a few seconds at most).

use super::*;
use std::sync::Arc;

const DT: f64 = 0.0125;

fn parked(initial: Vec<(usize, f64)>) -> Floating {
    let spec = FloatingSpec {
        sea: None,
        parked: true,
        initial,
    };
    Floating::new(
        Arc::new(FloatingModel::oc3()),
        &spec,
        10.0,
        &Start {
            rotor_speed_radps: 0.0,
            wind_mps: 0.0,
            pitch_rad: [std::f64::consts::FRAC_PI_2; 3],
            gen_torque_nm: 0.0,
            t0_s: 0.0,
        },
    )
    .unwrap()
}

/// Simulate a parked free decay and return the DOF's history (every step).
fn decay(dof: usize, x0: f64, duration_s: f64) -> (Vec<f64>, f64) {
    let mut f = parked(vec![]);
    let eq = f.q[dof];
    f.q[dof] = eq + x0;
    let wind = Wind::Steady(0.0);
    let n = (duration_s / DT).round() as usize;
    let mut v = Vec::with_capacity(n);
    for _ in 0..n {
        f.advance(DT, &wind, [std::f64::consts::FRAC_PI_2; 3], 0.0)
            .unwrap();
        v.push(f.q[dof] - eq);
    }
    (v, eq)
}

/// Mean period between downward zero crossings (linear interpolation in time).
fn zero_crossing_period_s(v: &[f64]) -> f64 {
    let mut t = Vec::new();
    for i in 1..v.len() {
        if v[i - 1] > 0.0 && v[i] <= 0.0 {
            t.push((i as f64 - v[i] / (v[i] - v[i - 1])) * DT);
        }
    }
    assert!(t.len() >= 2, "fewer than two crossings");
    (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64
}

#[test]
fn free_decay_periods_match_openfast() {
    // OpenFAST v5 with the OC3 deck (still water, no wind, one initial displacement at a time):
    // surge 125.1 s, heave 30.84 s, pitch 29.82 s, yaw 8.24 s (docs/simulator.md).
    for (name, dof, x0, dur, want) in [
        ("surge", SURGE, 10.0, 520.0, 125.1),
        ("heave", HEAVE, 2.0, 160.0, 30.84),
        ("pitch", PITCH, 5f64.to_radians(), 160.0, 29.82),
        ("yaw", YAW, 5f64.to_radians(), 60.0, 8.24),
    ] {
        let (v, _) = decay(dof, x0, dur);
        let p = zero_crossing_period_s(&v);
        println!("{name}: {p:.2} s (OpenFAST {want} s)");
        assert!((p - want).abs() < 0.05 * want, "{name}: {p} s vs {want} s");
    }
}

#[test]
fn heave_decay_follows_the_linear_damping_ratio() {
    // Heave has only linear damping here (the additional 1.3e5 N/(m/s); drag acts across the
    // spar): the free oscillation's energy falls by exp(−2ζω_n t), so successive peaks fall
    // by exp(−2πζ/√(1−ζ²)) with ζ = B / (2 √(K M)), K the hydrostatic plus mooring heave
    // stiffness (the mooring's by finite differences of the catenaries), M the structure's and
    // the keel's added mass.
    let m = FloatingModel::oc3();
    let mut moor = Mooring::oc3();
    let fz = |moor: &mut Mooring, z: f64| -> f64 {
        moor.loads(&[[0.0, 0.0, z]; 3])
            .unwrap()
            .force_n
            .iter()
            .map(|f| f[2])
            .sum()
    };
    let k_moor = -(fz(&mut moor, 0.05) - fz(&mut moor, -0.05)) / 0.1;
    let k = m.stiffness[HEAVE][HEAVE] + k_moor;
    let zeta = hydro::ADD_B_LIN[2] / (2.0 * (k * m.mass[HEAVE][HEAVE]).sqrt());
    let want = (-2.0 * std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
    let (v, _) = decay(HEAVE, 2.0, 100.0);
    let peaks: Vec<f64> = (1..v.len() - 1)
        .filter(|&i| v[i] > v[i - 1] && v[i] >= v[i + 1] && v[i] > 0.0)
        .map(|i| v[i])
        .collect();
    let ratio = (peaks[2] / peaks[0]).sqrt();
    println!("zeta {zeta:.4}: peak ratio {ratio:.4}, linear theory {want:.4}");
    assert!((ratio - want).abs() < 0.02 * want, "{ratio} vs {want}");
}

#[test]
fn zero_wind_still_water_equilibrium_balances_and_stays() {
    let mut f = parked(vec![]);
    let q0 = f.q;
    let m = &f.model;
    // Vertical balance: buoyancy = weight + the lines' vertical pull (the OC3 design's 80.7 MN).
    let w = m.structure.total_mass_kg() * G_MPS2;
    let b = m.hydrostatics.buoyancy_n();
    let v: f64 = f.mooring.last.iter().map(|l| l.1).sum();
    println!("buoyancy {b:.4e} N, weight {w:.4e} N, lines {v:.4e} N; q_eq {q0:?}");
    assert!((b - w - v).abs() < 0.001 * b);
    // The RNA's CM lies 0.28 m upwind of the tower axis: a small static pitch and surge.
    assert!(q0[HEAVE].abs() < 0.1 && q0[SURGE].abs() < 0.1 && q0[SWAY].abs() < 1e-6);
    assert!(q0[PITCH].abs() < 0.1f64.to_radians() && q0[ROLL].abs() < 1e-9 && q0[YAW].abs() < 1e-9);
    let wind = Wind::Steady(0.0);
    for _ in 0..4800 {
        f.advance(DT, &wind, [std::f64::consts::FRAC_PI_2; 3], 0.0)
            .unwrap();
    }
    for (i, (a, b)) in f.q.iter().zip(q0).enumerate() {
        assert!((a - b).abs() < 1e-5, "dof {i}: {} vs {}", a, b);
    }
}

#[test]
fn rk4_step_is_converged() {
    // A surge-pitch decay at DT and DT/2: the platform pitch after 60 s agrees to 0.1 %.
    let run = |dt: f64| {
        let mut f = parked(vec![(PITCH, 5f64.to_radians()), (SURGE, 10.0)]);
        let wind = Wind::Steady(0.0);
        for _ in 0..(60.0 / dt).round() as usize {
            f.advance(dt, &wind, [std::f64::consts::FRAC_PI_2; 3], 0.0)
                .unwrap();
        }
        (f.q[PITCH], f.q[TWR_FA])
    };
    let (a, ta) = run(DT);
    let (b, tb) = run(DT / 2.0);
    assert!((a - b).abs() < 1e-3 * 5f64.to_radians(), "{a} vs {b}");
    assert!((ta - tb).abs() < 1e-3 * ta.abs().max(1e-3), "{ta} vs {tb}");
}
