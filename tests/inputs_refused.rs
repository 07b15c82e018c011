//! Inputs that used to hang, panic or be silently misread, driven through `DISCON` as a host
//! drives it: each must now be refused (aviFAIL = -1, a message naming the record or the file,
//! key and value) without changing the turbine's state, or be accepted with a bounded cost.

mod common;
use common::*;

const DT: f32 = 0.0125;

/// Held by the tests that change or depend on the working folder (one process, one folder).
static CWD: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// One step of a steady host at call k (time k·DT, rated speed, the demanded pitch fed back).
fn step(h: &mut Host, k: u32) -> (i32, [u32; 4]) {
    let p = h.pitch_demands();
    let fail = h.call(1, k as f32 * DT, DT, 122.9 + 0.01 * k as f32, p);
    (
        fail,
        [
            h.get(42).to_bits(),
            h.get(43).to_bits(),
            h.get(44).to_bits(),
            h.get(47).to_bits(),
        ],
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
    for bad in [
        0.4f32, 1e-30, -1e-30, -0.6, -1.4, -7.9, -8.4, -9.3, 0.5, 0.9, 1.4, 1.0000001, 2.0, -0.0001,
    ] {
        let before = b.swap.clone();
        b.0.infile = std::ffi::CString::new(chk.to_str().unwrap()).unwrap();
        b.set(1, bad);
        let (fail, msg) = b.0.call();
        assert_eq!(fail, -1, "status {bad:?}: {msg}");
        let shown = if bad.fract() == 0.0 {
            format!("= {bad}")
        } else {
            format!("= {bad:?}")
        };
        assert!(
            msg.contains("record 1 (status)") && msg.contains(&shown),
            "status {bad:?}: {msg}"
        );
        assert!(!chk.exists(), "status {bad:?} wrote a checkpoint");
        let changed: Vec<usize> = (0..before.len())
            .filter(|&i| i != 0 && before[i].to_bits() != b.swap[i].to_bits())
            .collect();
        assert!(
            changed.is_empty(),
            "status {bad:?} wrote records {changed:?}"
        );
    }
    for k in 41..=80 {
        assert_eq!(step(&mut b, k), reference[k as usize - 1], "call {k}");
    }
}

/// Records 61 (number of blades) and 10 (pitch actuator type) are exact too: 3.4 blades or
/// actuator type 0.3 is refused naming the record, not rounded.
#[test]
fn fractional_blade_count_and_actuator_type_are_refused() {
    let mut h = started(
        "records-61-10",
        r#"{"log": {"enabled": false}, "actuator": {"model": "ideal"}}"#,
    );
    for (r, v) in [(61usize, 3.4f32), (61, 2.6), (10, 0.3), (10, -0.2)] {
        let keep = h.get(r);
        h.set(r, v);
        let (fail, _) = step(&mut h, 1);
        assert_eq!(fail, -1, "record {r} = {v}: {}", h.message());
        assert!(
            h.message().contains(&format!("record {r} ")),
            "{}",
            h.message()
        );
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
    assert!(
        m.contains(cfg.to_str().unwrap())
            && m.contains("JSON object")
            && m.contains(r#"[{"variant":"nrel-5mw"}"#),
        "{m}"
    );
}

/// Values that were in range but hung a call (seconds per call), failed every call, or made
/// the spool PI non-finite are refused at status 0, naming the key and the value; the call
/// returns at once, without a backtrace on stderr (this test's stderr is the DLL's).
#[test]
fn in_range_values_that_hung_or_failed_are_refused_at_status_0() {
    for (tag, json, key, value) in [
        (
            "atol",
            r#"{"actuator":{"hydraulic":{"atol":1e-300,"rtol":0}}}"#,
            "actuator.hydraulic.atol",
            "1e-300",
        ),
        (
            "rtol",
            r#"{"actuator":{"hydraulic":{"rtol":1e-300}}}"#,
            "actuator.hydraulic.rtol",
            "1e-300",
        ),
        (
            "substep",
            r#"{"actuator":{"hydraulic":{"integrator":"rk4-fixed","substep_max_s":1e-12}}}"#,
            "actuator.hydraulic.substep_max_s",
            "1e-12",
        ),
        (
            "stepmax8",
            r#"{"actuator":{"hydraulic":{"step_max_s":1e-8}}}"#,
            "actuator.hydraulic.step_max_s",
            "1e-8",
        ),
        (
            "stepmax9",
            r#"{"actuator":{"hydraulic":{"step_max_s":1e-9}}}"#,
            "actuator.hydraulic.step_max_s",
            "1e-9",
        ),
        (
            "kp",
            r#"{"actuator":{"hydraulic":{"kp_v_per_m":1e300,"ti_s":0.25}}}"#,
            "actuator.hydraulic.kp_v_per_m",
            "1e300",
        ),
        (
            "ti",
            r#"{"actuator":{"hydraulic":{"kp_v_per_m":400,"ti_s":1e-300}}}"#,
            "actuator.hydraulic.ti_s",
            "1e-300",
        ),
    ] {
        let cfg = config_file(&format!("hang-{tag}"), json);
        let mut h = Host::new(&format!("hang-{tag}"), cfg.to_str().unwrap(), true);
        let t0 = std::time::Instant::now();
        let fail = h.call(0, 0.0, DT, 122.9, [0.1; 3]);
        let m = h.message();
        assert_eq!(fail, -1, "{json}: {m}");
        assert!(
            m.contains(key) && m.contains(value) && m.contains(cfg.to_str().unwrap()),
            "{json}: {m}"
        );
        // Not a timing assertion on the model: a refusal must not run the model at all.
        assert!(
            t0.elapsed().as_secs_f64() < 5.0,
            "{json}: {:?}",
            t0.elapsed()
        );
    }
}

/// At the accepted extremes (the floors of the tolerances and steps, the largest gain with the
/// shortest integral time) a stick–slip fault run stays within the documented cost bound per
/// call, counted in integrator steps (not timed), and gives finite angles within the end stops.
#[test]
fn accepted_extremes_have_a_bounded_cost_per_call_and_physical_results() {
    use hydropitch::model::actuator::HydraulicPlant;
    let faults = r#""faults": [{"blade": 3, "preset": "VEF-M3", "t_on_s": 1}, {"blade": 2, "preset": "VSL-", "t_on_s": 2}]"#;
    // Per blade and interval: at most 4096 accepted adaptive steps (Δt/4096 floor), or
    // Δt/1e-5 = 1250 (the step floor), each +2 for the landing on the interval's end; at most
    // ln 5/ln(1/0.9) < 16 rejections per accepted step plus ln(h_max/h_min)/ln(1/0.9) < 100.
    for (hyd, steps_max) in [
        (r#""atol":1e-10,"rtol":0"#, 4096),
        (r#""atol":1e-10,"rtol":1e-10"#, 4096),
        (r#""step_max_s":1e-5"#, 1250),
        (r#""integrator":"rk4-fixed","substep_max_s":1e-5"#, 1250),
        (r#""kp_v_per_m":1e6,"ti_s":1e-3"#, 4096),
        (
            r#""integrator":"rk4-fixed","kp_v_per_m":1e6,"ti_s":1e-3"#,
            25,
        ),
    ] {
        let json = format!(r#"{{"actuator":{{"hydraulic":{{{hyd}}}}}, {faults}}}"#);
        let (p, f) = hydraulic_setup(&json);
        let (lo, hi) = (p.beta_min_rad, p.beta_max_rad);
        let mut plant = HydraulicPlant::new(p, f, None, 0.0, [0.2; 3], [-2e4; 3]);
        let (mut worst, mut worst_rej) = (0u64, 0u64);
        for k in 1..=400u32 {
            let t = k as f64 * 0.0125;
            // A pitch command swinging 0.1–0.5 rad at 0.5 Hz.
            let cmd = 0.3 + 0.2 * (std::f64::consts::PI * t).sin();
            let count = |pl: &HydraulicPlant| -> Vec<(u64, u64)> {
                pl.bank
                    .blades
                    .iter()
                    .map(|b| (b.stats.steps, b.stats.rejected))
                    .collect()
            };
            let before = count(&plant);
            plant.advance_to(t, [cmd; 3], [-2e4; 3]);
            for (a, b) in count(&plant).iter().zip(&before) {
                worst = worst.max(a.0 - b.0);
                worst_rej = worst_rej.max(a.1 - b.1);
            }
            for b in plant.bank.pitch_rad() {
                assert!(
                    b.is_finite() && b >= lo - 1e-9 && b <= hi + 1e-9,
                    "{hyd}: β = {b} at {t} s"
                );
            }
        }
        eprintln!("{hyd}: at most {worst} steps and {worst_rej} rejections on a blade in one call");
        assert!(worst <= steps_max + 2, "{hyd}: {worst} steps in one call");
        assert!(
            worst_rej <= 16 * worst + 100,
            "{hyd}: {worst_rej} rejections in one call"
        );
    }
}

/// Runs `f` on a thread and fails the test if it does not return within `secs` (a call that
/// hangs on a FIFO must fail the test, not hang it).
fn within<T: Send + 'static>(secs: u64, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(std::time::Duration::from_secs(secs))
        .expect("the call hung")
}

/// A FIFO (or any existing file that is not a regular file) as `log.path` is refused at
/// status 0 at once; opening it for writing used to block the host's first call forever.
#[test]
fn a_fifo_as_the_log_is_refused_without_blocking() {
    let dir = config_file("fifo-log", "{}")
        .parent()
        .unwrap()
        .to_path_buf();
    let fifo = dir.join("log.fifo");
    let _ = std::fs::remove_file(&fifo);
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
    let cfg = config_file(
        "fifo-log",
        &format!(
            r#"{{"log": {{"path": "{}"}}, "actuator": {{"model": "ideal"}}}}"#,
            fifo.display()
        ),
    );
    let (fail, m) = within(20, move || {
        let mut h = Host::new("fifo-log", cfg.to_str().unwrap(), true);
        let fail = h.call(0, 0.0, DT, 122.9, [0.1; 3]);
        (fail, h.message())
    });
    assert_eq!(fail, -1, "{m}");
    assert!(
        m.contains(fifo.to_str().unwrap()) && m.contains("not a regular file"),
        "{m}"
    );
}

/// `log.path` naming the parameter file itself, however spelt (absolute, relative with `..`,
/// through a symbolic link), is refused: it used to truncate the configuration.
#[test]
fn the_config_file_as_the_log_is_refused_however_spelt() {
    let _cwd = CWD.lock().unwrap_or_else(|e| e.into_inner());
    let json =
        |p: &str| format!(r#"{{"actuator": {{"model": "ideal"}}, "log": {{"path": "{p}"}}}}"#);
    let cfg = config_file("log-is-config", "{}");
    let dir = cfg.parent().unwrap().to_path_buf();
    let link = dir.join("link.json");
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink(&cfg, &link).unwrap();
    let sub = dir.join("sub");
    std::fs::create_dir_all(&sub).unwrap();
    let cwd = std::env::current_dir().unwrap();
    let rel = |p: &std::path::Path| -> String {
        // A relative spelling from the working directory, through `sub/..`.
        let mut up = String::new();
        for _ in cwd.components().skip(1) {
            up.push_str("../");
        }
        format!(
            "{up}{}/sub/../{}",
            p.parent().unwrap().strip_prefix("/").unwrap().display(),
            p.file_name().unwrap().to_str().unwrap()
        )
    };
    for spelt in [
        cfg.display().to_string(),
        link.display().to_string(),
        rel(&cfg),
    ] {
        let text = json(&spelt);
        std::fs::write(&cfg, &text).unwrap();
        let mut h = Host::new("log-is-config", cfg.to_str().unwrap(), true);
        let fail = h.call(0, 0.0, DT, 122.9, [0.1; 3]);
        let m = h.message();
        assert_eq!(fail, -1, "{spelt}: {m}");
        assert!(
            m.contains("log.path") && m.contains("parameter file"),
            "{m}"
        );
        assert_eq!(
            std::fs::read_to_string(&cfg).unwrap(),
            text,
            "{spelt}: the config was overwritten"
        );
    }
}

/// A log deleted during the run is noticed at the next write-out (each simulated second)
/// and reported: aviFAIL = -1 naming the file, on that call and every later one; it used to
/// lose every later row with aviFAIL = 0.
#[test]
fn a_log_deleted_during_the_run_is_reported() {
    let dir = config_file("deleted-log", "{}")
        .parent()
        .unwrap()
        .to_path_buf();
    let log = dir.join("deleted.out");
    let cfg = config_file(
        "deleted-log",
        &format!(
            r#"{{"log": {{"path": "{}"}}, "actuator": {{"model": "ideal"}}}}"#,
            log.display()
        ),
    );
    let mut h = Host::new("deleted-log", cfg.to_str().unwrap(), true);
    assert_eq!(h.call(0, 0.0, DT, 122.9, [0.1; 3]), 0, "{}", h.message());
    for k in 1..=200 {
        assert_eq!(step(&mut h, k).0, 0, "{}", h.message());
    }
    std::fs::remove_file(&log).unwrap();
    let mut first = None;
    for k in 201..=400 {
        let (fail, _) = step(&mut h, k);
        if fail == -1 && first.is_none() {
            first = Some(k);
            let m = h.message();
            assert!(
                m.contains(log.to_str().unwrap()) && m.contains("deleted"),
                "{m}"
            );
        }
        if first.is_some() {
            assert_eq!(
                fail,
                -1,
                "call {k} after the loss was reported: {}",
                h.message()
            );
        }
    }
    let k = first.expect("the deleted log was never reported");
    // Noticed within one write-out interval (1 s of simulated time = 80 calls) and a call.
    assert!(k <= 200 + 81, "first reported at call {k}");
    h.call(-1, 0.0, DT, 122.9, [0.1; 3]);
}

/// Write a checkpoint of a hydraulic turbine after 100 steps; returns its text.
fn a_checkpoint(name: &str, file: &std::path::Path) -> String {
    let mut h = started(name, r#"{"log": {"enabled": false}}"#);
    for k in 1..=100 {
        assert_eq!(step(&mut h, k).0, 0, "{}", h.message());
    }
    h.0.infile = std::ffi::CString::new(file.to_str().unwrap()).unwrap();
    h.set(1, -8.0);
    let (fail, m) = h.0.call();
    assert_eq!(fail, 0, "{m}");
    h.set(1, -1.0);
    h.0.call();
    std::fs::read_to_string(file).unwrap()
}

fn restart(name: &str, file: &std::path::Path) -> (i32, String) {
    let mut h = Host::new(name, file.to_str().unwrap(), true);
    h.set(1, -9.0);
    h.0.call()
}

/// The digest stored in a checkpoint, recomputed after an edit (a forger's or a tool's
/// re-save): then only the value checks stand between the edit and the restart.
fn resealed(text: &str) -> String {
    let mut v: serde_json::Value = serde_json::from_str(text).unwrap();
    v.as_object_mut().unwrap().remove("integrity");
    let bytes = serde_json::to_vec(&v).unwrap();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    v.as_object_mut()
        .unwrap()
        .insert("integrity".into(), format!("{h:016x}").into());
    serde_json::to_string(&v).unwrap()
}

/// Damaged values in a checkpoint are refused on -9, naming the field, whether the file's
/// digest was kept (the edit is detected as such) or recomputed (the value is out of bounds);
/// a checkpoint of another turbine is refused naming both. All were restored before.
#[test]
fn damaged_checkpoint_values_are_refused_naming_the_field() {
    let dir = config_file("chk-damage", "{}")
        .parent()
        .unwrap()
        .to_path_buf();
    let good = dir.join("good.chkp");
    let text = a_checkpoint("chk-src", &good);
    assert_eq!(
        restart("chk-src", &good).0,
        0,
        "the untouched checkpoint restarts"
    );
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let edit = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut w = v.clone();
        f(&mut w);
        serde_json::to_string(&w).unwrap()
    };
    let hyd = |w: &mut serde_json::Value| -> serde_json::Value {
        w["session"]["plant"]["Hydraulic"].clone()
    };
    let _ = hyd;
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "angle",
            edit(&|w| {
                w["session"]["plant"]["Hydraulic"]["bank"]["blades"][0]["beta_rad"] = 1e300.into()
            }),
            "beta_rad",
        ),
        (
            "kp",
            edit(&|w| w["session"]["plant"]["Hydraulic"]["params"]["pi"]["kp"] = 1e308.into()),
            "kp",
        ),
        (
            "p_s",
            edit(&|w| {
                w["session"]["plant"]["Hydraulic"]["params"]["plant"]["p_s_pa"] = (-2.5e7).into()
            }),
            "p_s_pa",
        ),
        (
            "chamber",
            edit(&|w| {
                w["session"]["plant"]["Hydraulic"]["bank"]["blades"][1]["p_a_pa"] = (-1e12).into()
            }),
            "p_a_pa",
        ),
        (
            "step",
            edit(&|w| {
                w["session"]["plant"]["Hydraulic"]["params"]["plant"]["step_max_s"] = 1e-12.into()
            }),
            "step_max_s",
        ),
        (
            "unknown",
            edit(&|w| {
                w.as_object_mut().unwrap().insert("extra".into(), 1.into());
            }),
            "extra",
        ),
    ];
    for (tag, damaged, field) in &cases {
        let f = dir.join(format!("{tag}.chkp"));
        // As edited: the digest no longer matches.
        std::fs::write(&f, damaged).unwrap();
        let (fail, m) = restart("chk-src", &f);
        assert_eq!(fail, -1, "{tag}: {m}");
        assert!(
            m.contains(f.to_str().unwrap()) && m.contains("integrity"),
            "{tag}: {m}"
        );
        // Resealed: the value itself is refused, by name.
        std::fs::write(&f, resealed(damaged)).unwrap();
        let (fail, m) = restart("chk-src", &f);
        assert_eq!(fail, -1, "{tag} resealed: {m}");
        assert!(
            m.contains(f.to_str().unwrap()) && m.contains(field),
            "{tag} resealed: {m}"
        );
    }
    let (fail, m) = restart("another-turbine", &good);
    assert_eq!(fail, -1, "{m}");
    assert!(
        m.contains("chk-src") && m.contains("another-turbine"),
        "{m}"
    );
}

fn cli(args: &[&str], cwd: &std::path::Path) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_hydropitch"))
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap()
}

/// `simulate --duration-s 1e9` aborted with a failed 2^38-byte allocation (rc 134): a
/// duration whose series cannot be held is a usage error (exit 2) naming the bound. Options
/// that exclude each other (`--wind-file` with `--turbulence C`) and an out-of-range
/// `--wind-mps` are usage errors too: exit 2, as `docs/harness.md` says, not 1.
#[test]
fn cli_usage_errors_exit_2_and_huge_durations_are_refused() {
    let dir = config_file("cli-usage", "{}")
        .parent()
        .unwrap()
        .to_path_buf();
    let wind = dir.join("wind.csv");
    std::fs::write(&wind, "time_s,wind_mps\n0,12\n10,12\n").unwrap();
    for (args, needle) in [
        (
            vec!["simulate", "--duration-s", "1e9", "--out", "o1"],
            "--duration-s",
        ),
        (
            vec![
                "simulate",
                "--wind-file",
                wind.to_str().unwrap(),
                "--turbulence",
                "C",
                "--duration-s",
                "5",
                "--out",
                "o2",
            ],
            "--wind-file",
        ),
        (
            vec![
                "simulate",
                "--wind-mps",
                "30",
                "--duration-s",
                "5",
                "--out",
                "o3",
            ],
            "cut-out",
        ),
    ] {
        let o = cli(&args, &dir);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(
            e.contains(needle) && !e.contains("panicked") && !e.contains("memory allocation"),
            "{args:?}: {e}"
        );
    }
}

/// A campaign case must be an operating case of the turbine: `wind_mps` 1000 (which
/// "finished" with 168 302 kW) and 30 (above cut-out 25) are refused as `simulate` refuses
/// them, naming the key and value (bad input: exit 2), and nothing is run.
#[test]
fn campaign_winds_outside_cut_in_to_cut_out_are_refused() {
    let dir = config_file("campaign-wind", "{}")
        .parent()
        .unwrap()
        .to_path_buf();
    for v in ["1000", "30", "2"] {
        let m = dir.join(format!("m{v}.json"));
        std::fs::write(&m, format!(r#"{{"load_cases": [{{"wind_mps": {v}}}], "seeds": [1], "duration_s": 20, "t_fault_s": 10, "faults": ["none"]}}"#)).unwrap();
        let out = dir.join(format!("out{v}"));
        let o = cli(
            &[
                "campaign",
                "run",
                "--matrix",
                m.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--jobs",
                "1",
            ],
            &dir,
        );
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "wind {v}: {e}");
        assert!(
            e.contains("load_cases[0].wind_mps") && e.contains(v) && e.contains("cut-out"),
            "wind {v}: {e}"
        );
        assert!(
            !out.join("summary.csv").exists(),
            "wind {v}: a summary was written"
        );
    }
}

/// A host that changes its working folder during the run does not make a log with a
/// relative path look deleted: the file is identified by its canonical path at opening.
#[test]
fn a_relative_log_survives_a_change_of_working_folder() {
    let _cwd = CWD.lock().unwrap_or_else(|e| e.into_inner());
    let dir = config_file("cwd-log", "{}").parent().unwrap().to_path_buf();
    let cfg = config_file(
        "cwd-log",
        r#"{"log": {"path": "rel-cwd.out"}, "actuator": {"model": "ideal"}}"#,
    );
    let old = std::env::current_dir().unwrap();
    std::env::set_current_dir(&dir).unwrap();
    let mut h = Host::new("cwd-log", cfg.to_str().unwrap(), true);
    let fail = h.call(0, 0.0, DT, 122.9, [0.1; 3]);
    std::env::set_current_dir(old).unwrap();
    assert_eq!(fail, 0, "{}", h.message());
    for k in 1..=200 {
        assert_eq!(step(&mut h, k).0, 0, "call {k}: {}", h.message());
    }
    assert_eq!(h.call(-1, 2.5, DT, 122.9, [0.1; 3]), 0, "{}", h.message());
    assert!(
        std::fs::read_to_string(dir.join("rel-cwd.out"))
            .unwrap()
            .lines()
            .count()
            > 200
    );
}
