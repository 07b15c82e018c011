//! The DTU-style entry points (`init_regulation` / `update_regulation`, HAWC2 and QBlade): the
//! documented array layout, the same turbine as through DISCON, and a repeated time that
//! advances nothing.
//!
//! One test function: the DTU state is per process (per loaded library), so the cases run in
//! sequence.

mod common;
use common::*;

use hydropitch::ffi::dtu::{init_regulation, update_regulation};

fn init(k: f64) -> f64 {
    let a1 = [k];
    let mut a2 = [99.0];
    // SAFETY: arrays of the documented sizes.
    unsafe { init_regulation(a1.as_ptr(), a2.as_mut_ptr()) };
    a2[0]
}

fn update(t: f64, speed: f64, pitch: [f64; 3], m_a: f64) -> [f64; 5] {
    let a1 = [t, speed, pitch[0], pitch[1], pitch[2], m_a, m_a, m_a];
    let mut a2 = [f64::NAN; 5];
    // SAFETY: arrays of the documented sizes.
    unsafe { update_regulation(a1.as_ptr(), a2.as_mut_ptr()) };
    a2
}

fn speed(t: f64) -> f64 {
    122.9 + 4.0 * (0.37 * t).sin()
}

#[test]
fn dtu_entry_points_drive_the_same_turbine_as_discon_and_hold_on_a_repeated_time() {
    let json = r#"{"faults": [{"blade": 2, "preset": "VEF-M2", "t_on_s": 2}],
                   "aero_moment": {"source": "records", "records": [130, 131, 132]},
                   "log": {"enabled": false}}"#;
    let cfg = config_file("dtu", json);
    std::env::set_var("HYDROPITCH_CONFIG_7", &cfg);
    assert_eq!(init(7.0), 0.0);
    // The same run through DISCON, with the same (float32-exact) inputs.
    let mut h = Host::new("dtu-reference", cfg.to_str().unwrap(), true);
    let dt = 0.0125f32;
    let mut p_dtu = [0.1f32 as f64; 3];
    let mut p_discon = [0.1f32; 3];
    let m_a = -2.0e4f32;
    let mut alarms = 0;
    for k in 0..800 {
        let t = k as f32 * dt;
        let w = speed(t as f64) as f32;
        for r in [130, 131, 132] {
            h.set(r, m_a);
        }
        let fail = h.call(if k == 0 { 0 } else { 1 }, t, dt, w, p_discon);
        assert!(fail >= 0, "{}", h.message());
        if fail == 1 {
            // The fault detector (on by default) names the fault it found: a warning.
            alarms += 1;
        }
        p_discon = h.pitch_demands();
        let out = update(t as f64, w as f64, p_dtu, m_a as f64);
        assert_eq!(
            out[4],
            fail as f64,
            "status at call {k} (DISCON: {})",
            h.message()
        );
        // DISCON returns float32 records; the DTU path returns the f64 values behind them.
        assert_eq!(out[0] as f32, h.get(47), "torque at call {k}");
        for b in 0..3 {
            assert_eq!(out[1 + b] as f32, p_discon[b], "pitch {b} at call {k}");
        }
        p_dtu = [out[1], out[2], out[3]];
        // HAWC2 may call again at the same time with other values: nothing may change.
        if k % 7 == 3 {
            let again = update(t as f64, w as f64 + 30.0, [0.5; 3], 0.0);
            assert_eq!(
                again[..4],
                out[..4],
                "a repeated time changed the outputs at call {k}"
            );
            // A warning of the first call is not given again.
            assert_eq!(again[4], 0.0, "status of a repeated time at call {k}");
        }
    }
    // The detector's warning came once, on the same call through both entry points.
    assert_eq!(alarms, 1);
    // The fault on blade 2 acted: its pitch differs from blade 1's.
    assert!((p_dtu[1] - p_dtu[0]).abs() > 1e-4, "{p_dtu:?}");

    // Errors: a non-finite input and an out-of-range speed give status -1 and keep the last
    // outputs; the turbine goes on afterwards.
    let t = 800.0 * 0.0125;
    let bad = update(t, f64::NAN, p_dtu, -2.0e4);
    assert_eq!(bad[4], -1.0);
    assert_eq!(&bad[..4], &[bad[0], p_dtu[0], p_dtu[1], p_dtu[2]][..]);
    let bad = update(t, 1200.0 * 97.0, p_dtu, -2.0e4);
    assert_eq!(bad[4], -1.0);
    let ok = update(t, speed(t), p_dtu, -2.0e4);
    assert_eq!(ok[4], 0.0);
    assert!(ok.iter().all(|v| v.is_finite()));

    // A bad turbine number and a bad parameter file are refused.
    assert_eq!(init(0.5), -1.0);
    std::env::set_var("HYDROPITCH_CONFIG_8", "/nonexistent/hp.json");
    assert_eq!(init(8.0), -1.0);
    // A null array is survived.
    // SAFETY: null pointers are part of the contract (nothing happens).
    unsafe {
        init_regulation(std::ptr::null(), std::ptr::null_mut());
        update_regulation(std::ptr::null(), std::ptr::null_mut());
    }
    h.call(-1, 0.0, dt, 0.0, [0.0; 3]);
}
