//! Faults through the exported `DISCON`: NREL's above-rated trace (built in) replayed with
//! OpenFAST-style echo feedback and the hydraulic actuator, and a bad fault spec at status 0.

mod common;

use hydropitch::tools::harness::{builtin_trace, replay, Feedback};

/// The per-turbine log: channel row starting with `Time`, a units row, tab-separated rows.
fn read_log(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let i = lines.iter().position(|l| l.starts_with("Time")).unwrap();
    let names: Vec<String> = lines[i].split('\t').map(|s| s.trim().to_string()).collect();
    assert!(lines[i + 1].trim_start().starts_with('('), "units row");
    let rows = lines[i + 2..]
        .iter()
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split('\t').map(|v| v.trim().parse().unwrap()).collect())
        .collect();
    (names, rows)
}

#[test]
fn stuck_negative_spool_on_blade_three_sends_it_to_fine_pitch_through_discon() {
    // Onset at 400 s, not 100 s: in this open-loop replay (generator speed from the trace,
    // pitch echoed) the controller holds all blades at the 0° stop from ≈ 50 s to ≈ 340 s, so a
    // run to fine pitch could not be seen before then. At 400 s the blades are at ≈ 2.8° and
    // the command rises to ≈ 11.6° by 575 s.
    const T_ON: f64 = 400.0;
    let trace = builtin_trace();
    let dir = std::env::temp_dir().join(format!("hydropitch-faults-discon-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let log = dir.join("x.out");
    let cfg = common::config_file(
        "faults-vsl",
        &format!(
            r#"{{"faults": [{{"blade": 3, "preset": "VSL-", "t_on_s": {T_ON}}}], "log": {{"path": {:?}}}}}"#,
            log.to_str().unwrap()
        ),
    );
    let free_cfg = common::config_file("faults-free", r#"{"log": {"enabled": false}}"#);
    let dt = 0.0125;
    let faulty = replay(&trace, cfg.to_str().unwrap(), "vsl", dt, Feedback::Echo).unwrap();
    let free = replay(
        &trace,
        free_cfg.to_str().unwrap(),
        "free",
        dt,
        Feedback::Echo,
    )
    .unwrap();
    assert_eq!(faulty.rows.len(), trace.len());
    // The detector (on by default) raises one alarm: aviFAIL = 1 on one call within 0.1 s of
    // the onset, with a message naming blade 3, VSL and the time; every other call is clean.
    let flagged: Vec<usize> = (0..faulty.rows.len())
        .filter(|&i| faulty.rows[i].avi_fail != 0)
        .collect();
    assert_eq!(flagged.len(), 1, "{:?}", faulty.messages);
    let alarm = &faulty.rows[flagged[0]];
    assert_eq!(alarm.avi_fail, 1);
    assert!(
        alarm.time_s >= T_ON && alarm.time_s <= T_ON + 0.1,
        "alarm at {}",
        alarm.time_s
    );
    let msg = &faulty
        .messages
        .iter()
        .find(|m| m.0 == flagged[0])
        .unwrap()
        .2;
    assert!(
        msg.contains("fault detected: blade 3 VSL at t = 400."),
        "{msg}"
    );
    assert!(free.rows.iter().all(|r| r.avi_fail == 0));

    // Record 44 (blade 3's pitch as returned to the host) runs to the 0° stop after the onset;
    // the stuck opening's steady rate toward fine pitch is ≈ 3.7°/s (see
    // faults_runaway_and_short.rs), so from ≈ 2.8° it must be at 0° exactly within 5 s.
    let at = |t: f64| faulty.rows.iter().position(|r| r.time_s >= t).unwrap();
    assert!(faulty.rows[at(T_ON)].pitch_rad[2] > 1f64.to_radians());
    for r in &faulty.rows[at(T_ON + 5.0)..] {
        assert_eq!(r.pitch_rad[2], 0.0, "blade 3 at t = {}", r.time_s);
    }
    // Before the onset and on blades 1–2 throughout: the same as the fault-free run (the
    // blades are separate actuators and the controller's collective command, with the rate
    // limit from the previous command, does not read blade 3's pitch). f32 records.
    for (a, b) in faulty.rows.iter().zip(&free.rows) {
        let blades = if a.time_s < T_ON { 3 } else { 2 };
        for k in 0..blades {
            assert!(
                (a.pitch_rad[k] - b.pitch_rad[k]).abs() <= 1e-6,
                "blade {} at t = {}: {} vs fault-free {}",
                k + 1,
                a.time_s,
                a.pitch_rad[k],
                b.pitch_rad[k]
            );
        }
    }

    let (names, rows) = read_log(&log);
    let c = |n: &str| names.iter().position(|x| x == n).unwrap();
    let (ct, cf3, cb3, cbc3, cb1, cbc1) = (
        c("Time"),
        c("Fault3"),
        c("BldPitch3"),
        c("BlPitchC3"),
        c("BldPitch1"),
        c("BlPitchC1"),
    );
    assert_eq!(rows.len(), trace.len());
    let mut lag1 = 0.0f64;
    for r in &rows {
        let t = r[ct];
        // The detector's channels: no alarm before the onset, VSL (bit 2) on blade 3 after
        // the alarm, with the seized position estimated; blades 1–2 stay clear.
        let alarmed = t >= alarm.time_s - 1e-6;
        assert_eq!(
            r[c("Alarm3")],
            if alarmed { 1.0 } else { 0.0 },
            "Alarm3 at {t}"
        );
        assert_eq!(r[c("FaultClass3")], if alarmed { 2.0 } else { 0.0 });
        assert_eq!(r[c("Alarm1")] + r[c("Alarm2")], 0.0);
        if alarmed {
            assert!(
                (r[c("EstXvs3")] + 5.0).abs() < 0.3,
                "EstXvs3 = {}",
                r[c("EstXvs3")]
            );
        }
        if t <= T_ON {
            assert_eq!(r[cf3], 0.0, "Fault3 at {t}");
        } else {
            assert_eq!(r[cf3], 2.0, "Fault3 at {t}");
            assert_eq!(r[c("Fault1")], 0.0);
        }
        if t >= T_ON + 5.0 {
            assert_eq!(r[cb3], 0.0, "BldPitch3 at {t}");
            // The controller still asks for pitch: the blade does not follow.
            lag1 = lag1.max((r[cb1] - r[cbc1]).abs());
        }
    }
    let ask = rows.last().unwrap()[cbc3];
    eprintln!(
        "VSL- through DISCON: final BlPitchC3 = {ask:.3}°, BldPitch3 = 0; max |BldPitch1 − BlPitchC1| after onset + 5 s = {lag1:.4}° (log channels in deg)"
    );
    assert!(ask > 1.0);
    // Blade 1 tracks its command (one-interval delay plus actuator lag) to well under a degree.
    assert!(lag1 < 1.0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_fault_spec_fails_initialisation_naming_file_key_and_value() {
    let cfg = common::config_file(
        "faults-bad",
        r#"{"faults": [{"blade": 3, "preset": "VCS", "t_on_s": 1},
                       {"blade": 2, "kind": "VEF", "friction_mps2": 500, "t_on_s": 100}],
            "log": {"enabled": false}}"#,
    );
    let name = cfg.to_str().unwrap();
    let mut host = common::Host::new("bad", name, true);
    let fail = host.call(0, 0.0, 0.0125, 120.0, [0.1; 3]);
    let msg = host.message();
    assert_eq!(fail, -1, "{msg}");
    assert!(msg.contains(name), "file not named: {msg}");
    assert!(
        msg.contains("faults[1].friction_mps2"),
        "key not named: {msg}"
    );
    assert!(msg.contains("500"), "value not named: {msg}");
}
