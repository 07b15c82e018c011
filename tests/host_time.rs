//! Time as hosts send it: float32 (record 2). Long runs where float32 can no longer resolve the
//! communication interval, repeated times, negative and huge start times. In every case the
//! demands stay finite and the controller keeps controlling.

mod common;
use common::*;

fn ideal(tag: &str) -> String {
    config_file(
        tag,
        r#"{"actuator": {"model": "ideal"}, "log": {"enabled": false}}"#,
    )
    .to_str()
    .unwrap()
    .to_string()
}

/// A run of `n` calls starting at host time `t0_s` (f64), sent as float32 as OpenFAST does,
/// generator speed a slow sine around rated, measured pitch = the previous demand.
/// Returns (torque, pitch1) per call.
fn run(tag: &str, cfg: &str, t0_s: f64, dt_s: f64, n: usize) -> Vec<(f32, f32)> {
    let mut h = Host::new(tag, cfg, true);
    let mut out = Vec::with_capacity(n);
    let mut p = [0.05f32; 3];
    for k in 0..n {
        let t_rel = k as f64 * dt_s;
        let t = (t0_s + t_rel) as f32;
        let speed = 122.9 + 6.0 * (0.7 * t_rel).sin();
        let fail = h.call(if k == 0 { 0 } else { 1 }, t, dt_s as f32, speed as f32, p);
        assert!(fail >= 0, "{tag} call {k} (t = {t}): {}", h.message());
        let q = h.get(47);
        assert!(
            q.is_finite() && q > 0.0,
            "{tag} call {k} (t = {t}): torque {q}"
        );
        p = h.pitch_demands();
        for v in p {
            assert!(
                v.is_finite() && (0.0..=1.6).contains(&v),
                "{tag} call {k}: pitch {v}"
            );
        }
        out.push((q, p[0]));
    }
    h.call(-1, 0.0, dt_s as f32, 0.0, p);
    out
}

/// Starting at a late time must not change what the controller does: compare with the same
/// run started at t = 0.
fn assert_shift_invariant(tag: &str, t0_s: f64, dt_s: f64) {
    let cfg = ideal(tag);
    let n = 4000;
    let a = run(&format!("{tag}-at0"), &cfg, 0.0, dt_s, n);
    let b = run(&format!("{tag}-late"), &cfg, t0_s, dt_s, n);
    let mut max_dq = 0.0f32;
    let mut max_dp = 0.0f32;
    for ((qa, pa), (qb, pb)) in a.iter().zip(&b) {
        max_dq = max_dq.max((qa - qb).abs());
        max_dp = max_dp.max((pa - pb).abs());
    }
    eprintln!("{tag}: t0 = {t0_s} s, DT = {dt_s} s: max |dTorque| = {max_dq} N·m, max |dPitch| = {max_dp} rad");
    assert!(
        max_dq < 1.0 && max_dp < 1e-4,
        "{tag}: {max_dq} N·m, {max_dp} rad"
    );
}

#[test]
fn float32_time_that_stops_advancing_at_12p5_ms_from_262144_s() {
    // float32 spacing at 2^18 s is 1/32 s > 12.5 ms: the host's time stalls every other call.
    assert_shift_invariant("stall-12p5ms", 262_144.0, 0.0125);
}

#[test]
fn float32_time_that_stops_advancing_at_5_ms_from_65536_s() {
    assert_shift_invariant("stall-5ms", 65_536.0, 0.005);
}

#[test]
fn float32_time_that_stops_advancing_at_1p25_ms_from_16384_s() {
    assert_shift_invariant("stall-1p25ms", 16_384.0, 0.00125);
}

#[test]
fn a_repeated_time_holds_the_demands_and_stays_finite() {
    let cfg = ideal("repeat");
    // From about 10 486 s on, NREL's float32 slack in the update gate alone exceeds PC_DT.
    for t0 in [10.0f32, 20_000.0] {
        let mut h = Host::new(&format!("repeat-{t0}"), &cfg, true);
        assert!(
            h.call(0, t0, 0.0125, 122.9, [0.05; 3]) >= 0,
            "{}",
            h.message()
        );
        let mut p = h.pitch_demands();
        for k in 1..200 {
            let t = t0 + k as f32 * 0.0125;
            assert!(h.call(1, t, 0.0125, 125.0, p) >= 0, "{}", h.message());
            p = h.pitch_demands();
            let q = h.get(47);
            // The same time again: nothing has elapsed, nothing may change.
            assert_eq!(h.call(1, t, 0.0125, 125.0, p), 0, "{}", h.message());
            assert!(
                h.get(47).is_finite(),
                "torque {} at repeated t = {t}",
                h.get(47)
            );
            assert_eq!(h.get(47), q, "a repeated time moved the torque");
            assert_eq!(h.pitch_demands(), p, "a repeated time moved the pitch");
        }
    }
}

#[test]
fn status_0_at_a_huge_time_is_refused_with_a_message_not_nan() {
    let cfg = ideal("huge");
    let mut h = Host::new("huge", &cfg, true);
    let fail = h.call(0, 1.0e16, 0.0125, 122.9, [0.05; 3]);
    let m = h.message();
    assert_eq!(fail, -1, "{m}");
    assert!(m.contains("record 2 (time)") && m.contains("1e16"), "{m}");
    // Nothing non-finite was written.
    for r in [42, 43, 44, 47] {
        assert!(h.get(r).is_finite());
    }
}

#[test]
fn a_negative_start_time_runs_the_first_controller_update() {
    for (tag, json) in [
        (
            "neg-ideal",
            r#"{"actuator": {"model": "ideal"}, "log": {"enabled": false}}"#,
        ),
        ("neg-hydraulic", r#"{"log": {"enabled": false}}"#),
    ] {
        let cfg = config_file(tag, json);
        let cfg = cfg.to_str().unwrap();
        // Reference: the same call at t = 0.
        let mut r = Host::new(&format!("{tag}-ref"), cfg, true);
        assert_eq!(
            r.call(0, 0.0, 0.0125, 122.9, [0.05; 3]),
            0,
            "{}",
            r.message()
        );
        let mut h = Host::new(tag, cfg, true);
        assert_eq!(
            h.call(0, -5.0, 0.0125, 122.9, [0.05; 3]),
            0,
            "{}",
            h.message()
        );
        assert!(
            h.get(47) > 40_000.0,
            "{tag}: torque {} at a negative start time",
            h.get(47)
        );
        assert_eq!(h.get(47), r.get(47), "{tag}");
        assert_eq!(h.pitch_demands(), r.pitch_demands(), "{tag}");
        // A measured pitch of 3.0 rad (inside ±2π, so accepted) must not come back as the
        // demand: the first update clamps the command to 0…90°.
        let mut h = Host::new(&format!("{tag}-3rad"), cfg, true);
        let fail = h.call(0, -5.0, 0.0125, 122.9, [3.0; 3]);
        if fail >= 0 {
            for v in h.pitch_demands() {
                assert!(
                    (0.0..=std::f32::consts::FRAC_PI_2 + 1e-6).contains(&v),
                    "{tag}: pitch demand {v}"
                );
            }
        } else {
            assert!(h.message().contains("pitch"), "{}", h.message());
        }
        for hh in [&mut r, &mut h] {
            hh.call(-1, 0.0, 0.0125, 0.0, [0.0; 3]);
        }
    }
}
