//! Inputs that used to hang, panic or be silently misread, driven through `DISCON` as a host
//! drives it: each must now be refused (aviFAIL = -1, a message naming the record or the file,
//! key and value) without changing the turbine's state, or be accepted with a bounded cost.

mod common;
use common::*;

const DT: f32 = 0.0125;

/// One step of a steady host at call k (time k·DT, rated speed, the demanded pitch fed back).
fn step(h: &mut Host, k: u32) -> (i32, [u32; 4]) {
    let p = h.pitch_demands();
    let fail = h.call(1, k as f32 * DT, DT, 122.9 + 0.01 * k as f32, p);
    (
        fail,
        [h.get(42).to_bits(), h.get(43).to_bits(), h.get(44).to_bits(), h.get(47).to_bits()],
    )
}

fn started(tag: &str, json: &str) -> Host {
    let cfg = config_file(tag, json);
    let mut h = Host::new(tag, cfg.to_str().unwrap(), true);
    let fail = h.call(0, 0.0, DT, 122.9, [0.1; 3]);
    assert_eq!(fail, 0, "{}", h.message());
    h
}

/// Only exactly 0, 1, -1, -8 and -9 are statuses. A fractional one (which Fortran's NINT would
/// round to a valid one) is refused naming record 1 and the value, and changes nothing: the run
/// then continues bit for bit as the run that never saw it.
#[test]
fn fractional_status_is_refused_and_changes_no_state() {
    let json = r#"{"log": {"enabled": false}, "faults": [{"blade": 3, "preset": "VEF-M2", "t_on_s": 0.2}]}"#;
    let mut a = started("status-a", json);
    let reference: Vec<_> = (1..=80).map(|k| step(&mut a, k)).collect();
    let mut b = started("status-b", json);
    let chk = std::env::temp_dir().join(format!("hydropitch-status-{}.chkp", std::process::id()));
    let _ = std::fs::remove_file(&chk);
    for k in 1..=40 {
        assert_eq!(step(&mut b, k), reference[k as usize - 1]);
    }
    for bad in [0.4f32, 1e-30, -1e-30, -0.6, -1.4, -7.9, -8.4, -9.3, 0.5, 0.9, 1.4, 1.0000001, 2.0, -0.0001] {
        let before = b.swap.clone();
        b.0.infile = std::ffi::CString::new(chk.to_str().unwrap()).unwrap();
        b.set(1, bad);
        let (fail, msg) = b.0.call();
        assert_eq!(fail, -1, "status {bad:?}: {msg}");
        let shown = if bad.fract() == 0.0 { format!("= {bad}") } else { format!("= {bad:?}") };
        assert!(msg.contains("record 1 (status)") && msg.contains(&shown), "status {bad:?}: {msg}");
        assert!(!chk.exists(), "status {bad:?} wrote a checkpoint");
        let changed: Vec<usize> = (0..before.len())
            .filter(|&i| i != 0 && before[i].to_bits() != b.swap[i].to_bits())
            .collect();
        assert!(changed.is_empty(), "status {bad:?} wrote records {changed:?}");
    }
    for k in 41..=80 {
        assert_eq!(step(&mut b, k), reference[k as usize - 1], "call {k}");
    }
}

/// Records 61 (number of blades) and 10 (pitch actuator type) are exact too: 3.4 blades or
/// actuator type 0.3 is refused naming the record, not rounded.
#[test]
fn fractional_blade_count_and_actuator_type_are_refused() {
    let mut h = started("records-61-10", r#"{"log": {"enabled": false}, "actuator": {"model": "ideal"}}"#);
    for (r, v) in [(61usize, 3.4f32), (61, 2.6), (10, 0.3), (10, -0.2)] {
        let keep = h.get(r);
        h.set(r, v);
        let (fail, _) = step(&mut h, 1);
        assert_eq!(fail, -1, "record {r} = {v}: {}", h.message());
        assert!(h.message().contains(&format!("record {r} ")), "{}", h.message());
        h.set(r, keep);
    }
    assert_eq!(step(&mut h, 1).0, 0, "{}", h.message());
}

/// A top-level JSON array is not a configuration: it used to be read by position
/// (`[{"variant":"nrel-5mw"},{"model":"ideal"}]` ran nrel-5mw with the ideal actuator).
#[test]
fn a_json_array_as_the_config_is_refused_naming_file_and_value() {
    let cfg = config_file("array", r#"[{"variant":"nrel-5mw"},{"model":"ideal"}]"#);
    let mut h = Host::new("array", cfg.to_str().unwrap(), true);
    let fail = h.call(0, 0.0, DT, 122.9, [0.1; 3]);
    let m = h.message();
    assert_eq!(fail, -1, "{m}");
    assert!(m.contains(cfg.to_str().unwrap()) && m.contains("JSON object") && m.contains(r#"[{"variant":"nrel-5mw"}"#), "{m}");
}
