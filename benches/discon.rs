//! Per-call cost of DISCON, measured through the exported symbol with an in-process host.
//! Prints time per call for each configuration and its ratio to the ideal-actuator baseline
//! run in the same process (the baseline is the NREL controller alone). Run with
//! `cargo bench --bench discon`. Not a test: nothing is asserted.

use std::time::Instant;

use hydropitch::ffi::host::Host;

fn config(dir: &std::path::Path, tag: &str, json: &str) -> String {
    let p = dir.join(format!("{tag}.json"));
    std::fs::write(&p, json).unwrap();
    p.display().to_string()
}

/// Median over `reps` runs of the time per call (µs) of `calls` steady-state calls.
fn per_call_us(cfg: &str, name: &str, calls: usize, reps: usize) -> f64 {
    let mut times = Vec::new();
    for _ in 0..reps {
        let mut h = Host::new(cfg, name).unwrap();
        h.set(3, 0.0125);
        let run = |k: usize, h: &mut Host| {
            let t = k as f32 * 0.0125;
            let p = if k == 0 {
                [0.12; 3]
            } else {
                [h.get(42), h.get(43), h.get(44)]
            };
            h.set(1, if k == 0 { 0.0 } else { 1.0 });
            h.set(2, t);
            h.set(4, p[0]);
            h.set(33, p[1]);
            h.set(34, p[2]);
            h.set(20, 122.9 + 4.0 * (0.25 * t).sin() + 0.5 * (7.5 * t).sin());
            let (fail, m) = h.call();
            assert!(fail >= 0, "{m}");
        };
        run(0, &mut h);
        let t0 = Instant::now();
        for k in 1..=calls {
            run(k, &mut h);
        }
        times.push(t0.elapsed().as_secs_f64() * 1e6 / calls as f64);
        h.set(1, -1.0);
        h.call();
    }
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    times[times.len() / 2]
}

fn main() {
    let dir = std::env::temp_dir().join(format!("hydropitch-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let log = dir.join("bench.out");
    let cases = [
        ("ideal actuator (baseline)", r#"{"actuator": {"model": "ideal"}, "log": {"enabled": false}}"#.to_string()),
        ("hydraulic, log off", r#"{"log": {"enabled": false}}"#.to_string()),
        ("hydraulic, detector off, log off", r#"{"detector": {"enabled": false}, "log": {"enabled": false}}"#.to_string()),
        ("hydraulic, log on", format!(r#"{{"log": {{"path": "{}"}}}}"#, log.display())),
        ("hydraulic, VEF-M3 + VSL- faults, log off", r#"{"faults": [{"blade": 3, "preset": "VEF-M3", "t_on_s": 1}, {"blade": 2, "preset": "VSL-", "t_on_s": 20}], "log": {"enabled": false}}"#.to_string()),
        ("hydraulic, substep 0.25 ms, log off", r#"{"actuator": {"hydraulic": {"substep_max_s": 0.00025}}, "log": {"enabled": false}}"#.to_string()),
    ];
    let calls = 8000;
    println!("DISCON per-call cost, {calls} calls of 12.5 ms, median of 5 runs");
    let mut base = None;
    let mut us_of = Vec::new();
    for (i, (label, json)) in cases.iter().enumerate() {
        let cfg = config(&dir, &format!("c{i}"), json);
        let us = per_call_us(&cfg, &format!("bench-{i}"), calls, 5);
        let b = *base.get_or_insert(us);
        println!("{label:<44} {us:>9.2} µs/call   x{:.1} baseline", us / b);
        us_of.push(us);
    }
    // The fault detector (on by default) against the same hydraulic run without it.
    println!(
        "detector cost: x{:.3} of the hydraulic call without it (target <= 1.20)",
        us_of[1] / us_of[2]
    );
}
