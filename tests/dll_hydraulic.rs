//! The DLL with the hydraulic actuators behind the baseline controller: the pitch it returns
//! lags the ideal-actuator demands by a measured amount, the host-pitch check warns once, the
//! log is written in the OpenFAST layout, and M_A comes from the configured source.

mod common;
use common::*;

use hydropitch::tools::analysis;
use hydropitch::tools::harness::{self, Feedback};

fn tmpdir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("hydropitch-dllh-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn hydraulic_pitch_follows_ideal_demands_with_a_short_lag() {
    let dir = tmpdir("lag");
    let trace = harness::builtin_trace();
    let ideal = config_file(
        "lag-ideal",
        r#"{"actuator": {"model": "ideal"}, "log": {"enabled": false}}"#,
    );
    let hyd = config_file(
        "lag-hyd",
        r#"{"actuator": {"model": "hydraulic"}, "log": {"enabled": false}}"#,
    );
    let a = harness::replay(
        &trace,
        ideal.to_str().unwrap(),
        dir.join("i").to_str().unwrap(),
        0.0125,
        Feedback::Echo,
    )
    .unwrap();
    let b = harness::replay(
        &trace,
        hyd.to_str().unwrap(),
        dir.join("h").to_str().unwrap(),
        0.0125,
        Feedback::Echo,
    )
    .unwrap();
    assert_eq!(a.rows.len(), 48001);
    assert!(
        b.rows.iter().all(|r| r.avi_fail == 0),
        "no warning: the host echoes the actuator's angle"
    );
    let pa: Vec<f64> = a.rows.iter().map(|r| r.pitch_rad[0]).collect();
    let pb: Vec<f64> = b.rows.iter().map(|r| r.pitch_rad[0]).collect();
    let lag = analysis::lag_s(&pa, &pb, 0.0125, 2.0);
    let rms = analysis::rms_diff(&pa, &pb);
    eprintln!(
        "hydraulic vs ideal through DISCON: lag {:.1} ms, RMS {:.4} deg",
        lag * 1e3,
        rms.to_degrees()
    );
    // At least the one-interval delay of the call order (12.5 ms); at most a few closed-loop
    // time constants of the spool PI (T_i = 0.25 s, crossover near 1/T_c ≈ 3 Hz): 100 ms.
    assert!((0.0125..=0.1).contains(&lag), "lag {lag} s");
    // The actuator follows: RMS well below the controller's own pitch excursion (σ ≈ 1°).
    assert!(rms.to_degrees() < 0.2, "RMS {} deg", rms.to_degrees());
    // The controller still regulates: torque stays at the OC3 constant in region 3.
    let tq = b
        .rows
        .iter()
        .skip(100)
        .map(|r| r.gen_torque_nm)
        .fold(0.0, f64::max);
    assert!((tq - 43093.5).abs() < 1.0, "torque {tq}");
}

#[test]
fn host_pitch_that_disagrees_with_the_actuator_warns_once() {
    let cfg = config_file(
        "warn",
        r#"{"actuator": {"model": "hydraulic", "host_pitch_tolerance_deg": 0.5}, "log": {"enabled": false}}"#,
    );
    let mut h = Host::new("dllh-warn", cfg.to_str().unwrap(), true);
    assert_eq!(
        h.call(0, 0.0, 0.0125, 122.9, [0.1; 3]),
        0,
        "{}",
        h.message()
    );
    let mut warnings = 0;
    for k in 1..200 {
        let t = k as f32 * 0.0125;
        // A host with its own pitch actuator: blade 2 reports 2° more than we returned.
        let mut p = h.pitch_demands();
        p[1] += 2f32.to_radians();
        let fail = h.call(1, t, 0.0125, 122.9, p);
        assert!(fail >= 0, "{}", h.message());
        if fail == 1 {
            warnings += 1;
            let m = h.message();
            assert!(
                m.contains("blade 2") && m.contains("host_pitch_tolerance_deg"),
                "{m}"
            );
        }
    }
    assert_eq!(warnings, 1);
}

#[test]
fn log_has_the_openfast_layout_and_is_flushed_on_the_final_call() {
    let dir = tmpdir("log");
    let cfg = config_file(
        "log",
        r#"{"faults": [{"blade": 2, "preset": "VCS", "t_on_s": 1.0}]}"#,
    );
    let name = dir.join("turbine.SrvD");
    let mut h = Host::new(name.to_str().unwrap(), cfg.to_str().unwrap(), true);
    let n = 161;
    for k in 0..n {
        let status = if k == 0 { 0 } else { 1 };
        let p = if k == 0 { [0.1; 3] } else { h.pitch_demands() };
        assert!(
            h.call(status, k as f32 * 0.0125, 0.0125, 124.0, p) >= 0,
            "{}",
            h.message()
        );
    }
    assert!(h.call(-1, 2.0, 0.0125, 124.0, h.pitch_demands()) == 0);
    let text = std::fs::read_to_string(dir.join("turbine.SrvD.hydropitch.out")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    // OpenFAST's layout: channel names on line 7, units on line 8, ASCII only.
    assert!(text.is_ascii());
    // Settings are named as the config file spells them (the defaults here).
    assert_eq!(
        lines[2],
        " controller: oc3-hywind, pitch rate limit from command; actuator: hydraulic"
    );
    let i = 6;
    assert!(lines[i].starts_with("Time\t"), "line 7: {}", lines[i]);
    let names: Vec<&str> = lines[i].split('\t').collect();
    let units: Vec<&str> = lines[i + 1].split('\t').collect();
    assert_eq!(names.len(), units.len());
    assert!(units.iter().all(|u| u.starts_with('(') && u.ends_with(')')));
    for c in [
        "Time",
        "GenSpeed",
        "GenTq",
        "BlPitchC1",
        "BldPitch1",
        "BetaDot2",
        "Xvs3",
        "U1",
        "PA2",
        "PB3",
        "Xp1",
        "MA2",
        "Fault2",
        "EIEBP3",
    ] {
        assert!(names.contains(&c), "missing channel {c}");
    }
    let rows: Vec<Vec<f64>> = lines[i + 2..]
        .iter()
        .map(|l| l.split('\t').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), n, "one row per call, all flushed");
    let col = |c: &str| names.iter().position(|n| *n == c).unwrap();
    // The fault column says which fault is active on each blade at each row.
    for r in &rows {
        let expect = if r[col("Time")] >= 1.0 + 0.0125 - 1e-6 {
            8.0
        } else {
            0.0
        };
        assert_eq!(r[col("Fault2")], expect, "t = {}", r[col("Time")]);
        assert_eq!(r[col("Fault1")], 0.0);
    }
    // Under VCS the voltage is zero.
    assert_eq!(rows.last().unwrap()[col("U2")], 0.0);
    // Logged pitch is what the DLL returned.
    let last = rows.last().unwrap();
    // Logged pitch is in degrees (OpenFAST's unit), the record in radians.
    assert_eq!(units[col("BldPitch1")], "(deg)");
    assert_eq!(units[col("GenSpeed")], "(rpm)");
    assert_eq!(units[col("PA2")], "(bar)");
    // One unit per quantity: the spool in mm, e_IEBP in rad²·s (as stdout and summary.csv).
    assert_eq!(units[col("Xvs3")], "(mm)");
    assert_eq!(units[col("EIEBP3")], "(rad^2-s)");
    assert!((last[col("BldPitch1")].to_radians() as f32 - h.get(42)).abs() < 1e-6);
    assert!((last[col("GenSpeed")] - 124.0 * 30.0 / std::f64::consts::PI).abs() < 1e-3);
}

#[test]
fn log_can_be_turned_off() {
    let dir = tmpdir("nolog");
    let cfg = config_file("nolog", r#"{"log": {"enabled": false}}"#);
    let name = dir.join("quiet.SrvD");
    let mut h = Host::new(name.to_str().unwrap(), cfg.to_str().unwrap(), true);
    assert_eq!(h.call(0, 0.0, 0.0125, 122.9, [0.1; 3]), 0);
    assert_eq!(h.call(-1, 0.0, 0.0125, 122.9, [0.1; 3]), 0);
    assert!(!dir.join("quiet.SrvD.hydropitch.out").exists());
}

#[test]
fn aero_moment_from_records_equals_the_same_constant_and_rejects_nan() {
    let run = |tag: &str, json: &str, fill: Option<f32>| -> Vec<f32> {
        let cfg = config_file(tag, json);
        let mut h = Host::new(&format!("dllh-ma-{tag}"), cfg.to_str().unwrap(), true);
        let mut out = Vec::new();
        for k in 0..400 {
            if let Some(m) = fill {
                for r in [130, 131, 132] {
                    h.set(r, m);
                }
            }
            let p = if k == 0 { [0.15; 3] } else { h.pitch_demands() };
            let fail = h.call(
                if k == 0 { 0 } else { 1 },
                k as f32 * 0.0125,
                0.0125,
                126.0,
                p,
            );
            assert_eq!(fail, 0, "{tag}: {}", h.message());
            out.extend_from_slice(&h.pitch_demands());
        }
        out
    };
    let rec = run(
        "rec",
        r#"{"aero_moment": {"source": "records", "records": [130, 131, 132]}, "log": {"enabled": false}}"#,
        Some(-40000.0),
    );
    let cst = run(
        "cst",
        r#"{"aero_moment": {"source": "constant", "m_a_nm": -40000}, "log": {"enabled": false}}"#,
        None,
    );
    let zero = run("zero", r#"{"log": {"enabled": false}}"#, None);
    assert_eq!(rec, cst);
    assert_ne!(rec, zero, "M_A must reach the actuator");

    let cfg = config_file(
        "ma-nan",
        r#"{"aero_moment": {"source": "records", "records": [130, 131, 132]}, "log": {"enabled": false}}"#,
    );
    let mut h = Host::new("dllh-ma-nan", cfg.to_str().unwrap(), true);
    assert_eq!(h.call(0, 0.0, 0.0125, 122.9, [0.1; 3]), 0);
    h.set(131, f32::NAN);
    assert_eq!(h.call(1, 0.0125, 0.0125, 122.9, [0.1; 3]), -1);
    assert!(h.message().contains("record 131"), "{}", h.message());
    h.set(131, 1.0e9);
    assert_eq!(h.call(1, 0.0125, 0.0125, 122.9, [0.1; 3]), -1);
    assert!(
        h.message().contains("record 131") && h.message().contains("1e8"),
        "{}",
        h.message()
    );
}
