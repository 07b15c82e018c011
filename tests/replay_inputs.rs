//! Replay of a recorded OpenFAST `.out` (fixtures/openfast-out/above_rated_20s.out), per-blade
//! M_A through the DLL's "records" source, synthetic inputs for replay and track, and the
//! errors of bad inputs. Each test prints what it measured.

use std::path::{Path, PathBuf};
use std::process::Command;

use hydropitch::output::outfile::OutFile;
use hydropitch::tools::harness::{self, Feedback, MomentInput};

const FIXTURE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/fixtures/openfast-out/above_rated_20s.out"
);

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hydropitch-replayin-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hydropitch"))
}

#[test]
fn recorded_out_replays_like_the_csv_it_was_made_from() {
    let f = OutFile::read(Path::new(FIXTURE)).unwrap();
    let (trace, m) = harness::trace_from_out(&f, "fixture").unwrap();
    assert_eq!(trace.len(), 1601);
    assert!(m.is_some());
    let csv = harness::builtin_trace();
    let d = tmp("rec");
    let cfg = d.join("ideal.json");
    std::fs::write(
        &cfg,
        r#"{"actuator": {"model": "ideal"}, "log": {"enabled": false}}"#,
    )
    .unwrap();
    let cfg = cfg.to_str().unwrap();
    let a = harness::replay(
        &trace,
        cfg,
        d.join("a").to_str().unwrap(),
        0.0125,
        Feedback::Trace,
    )
    .unwrap();
    let b = harness::replay(
        &csv[..trace.len()],
        cfg,
        d.join("b").to_str().unwrap(),
        0.0125,
        Feedback::Trace,
    )
    .unwrap();
    let mut worst_p = 0.0f64;
    let mut worst_q = 0.0f64;
    for (x, y) in a.rows.iter().zip(&b.rows) {
        for k in 0..3 {
            worst_p = worst_p.max((x.pitch_rad[k] - y.pitch_rad[k]).abs());
        }
        worst_q = worst_q.max((x.gen_torque_nm - y.gen_torque_nm).abs());
    }
    println!(
        "replay of the .out (rpm, deg) vs the CSV (rad/s, rad): max pitch-demand difference {worst_p:.3e} rad, torque {worst_q:.3e} N·m over {} calls",
        a.rows.len()
    );
    // The unit round trip changes the float32 records by at most an ulp or so.
    assert!(worst_p < 1e-6 && worst_q < 1.0);
    // The inputs differ only by that round trip.
    for (x, y) in trace.iter().zip(&csv) {
        assert!((x.gen_speed_radps - y.gen_speed_radps).abs() < 1e-6 * y.gen_speed_radps);
        assert!((x.pitch_rad[2] - y.pitch_rad[2]).abs() < 1e-8);
        assert!((x.wind_mps - y.wind_mps).abs() < 1e-6);
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn root_mzc_reaches_the_dll_as_m_a_with_the_stated_sign() {
    let f = OutFile::read(Path::new(FIXTURE)).unwrap();
    let (trace, m) = harness::trace_from_out(&f, "fixture").unwrap();
    let m = m.unwrap();
    let d = tmp("ma");
    let log = d.join("log.out");
    let cfg = d.join("rec.json");
    std::fs::write(
        &cfg,
        format!(
            r#"{{"aero_moment": {{"source": "records", "records": [130, 131, 132], "scale": 1000}}, "log": {{"path": "{}"}}}}"#,
            log.display()
        ),
    )
    .unwrap();
    harness::replay_with_moments(
        &trace,
        Some(MomentInput {
            m_a_nm: &m,
            records: [130, 131, 132],
            scale: 1000.0,
        }),
        cfg.to_str().unwrap(),
        d.join("t").to_str().unwrap(),
        0.0125,
        Feedback::Echo,
    )
    .unwrap();
    let l = OutFile::read(&log).unwrap();
    let rz = f.need("RootMzc2", "fixture").unwrap();
    let ma = l.need("MA2", "log").unwrap();
    let mut worst = 0.0f64;
    for (row_in, row_log) in f.rows.iter().zip(&l.rows) {
        worst = worst.max((row_log[ma] + row_in[rz]).abs());
    }
    println!(
        "log MA2 (kN-m) + RootMzc2 (kN-m): max |sum| {worst:.2e} over {} rows (M_A = -RootMzc)",
        l.rows.len()
    );
    assert_eq!(l.rows.len(), f.rows.len());
    assert!(worst < 1e-4);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_missing_channel_is_named() {
    let text = std::fs::read_to_string(FIXTURE)
        .unwrap()
        .replace("BldPitch2", "BldPitchX");
    let f = OutFile::parse(&text, "x.out").unwrap();
    let e = harness::trace_from_out(&f, "x.out")
        .unwrap_err()
        .to_string();
    assert!(e.contains("`BldPitch2`") && e.contains("x.out"), "{e}");
    let text = std::fs::read_to_string(FIXTURE)
        .unwrap()
        .replace("GenSpeed", "GenSpd");
    let e = harness::trace_from_out(&OutFile::parse(&text, "y.out").unwrap(), "y.out")
        .unwrap_err()
        .to_string();
    assert!(e.contains("`GenSpeed` (or `RotSpeed`)"), "{e}");
    let text = std::fs::read_to_string(FIXTURE)
        .unwrap()
        .replacen("(rpm)", "(Hz)", 1);
    let e = harness::trace_from_out(&OutFile::parse(&text, "z.out").unwrap(), "z.out")
        .unwrap_err()
        .to_string();
    assert!(e.contains("GenSpeed") && e.contains("(Hz)"), "{e}");
    // From the command line: a clear message, exit 1, no backtrace.
    let d = tmp("miss");
    let bad = d.join("bad.out");
    std::fs::write(
        &bad,
        std::fs::read_to_string(FIXTURE)
            .unwrap()
            .replace("BldPitch3", "Pitch3"),
    )
    .unwrap();
    let o = bin()
        .args([
            "replay",
            "--input",
            bad.to_str().unwrap(),
            "--out",
            d.join("r.csv").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    println!(
        "replay of a .out without BldPitch3 -> exit {:?}: {}",
        o.status.code(),
        err.trim()
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(
        err.contains("`BldPitch3`") && !err.contains("panicked"),
        "{err}"
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn replay_cli_takes_an_out_and_csv_moment_columns() {
    let d = tmp("cli");
    let out = d.join("r.csv");
    let o = bin()
        .args([
            "replay",
            "--input",
            FIXTURE,
            "--out",
            out.to_str().unwrap(),
            "--plot",
            d.join("r.svg").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let so = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{so}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        so.contains("per-blade M_A") && so.contains("1601 calls"),
        "{so}"
    );
    assert!(d.join("r.records.json").exists() && d.join("r.svg").exists());
    let svg = std::fs::read_to_string(d.join("r.svg")).unwrap();
    assert!(
        svg.contains("spool blade 1") && svg.contains("pressure blade 1"),
        "rich plot from the log"
    );
    // CSV with only two of the three M_A columns: an error naming the columns.
    let csv = d.join("partial.csv");
    std::fs::write(&csv, "time_s,genspeed_radps,pitch1_rad,pitch2_rad,pitch3_rad,m_a1_nm,m_a2_nm\n0,122,0.1,0.1,0.1,1,2\n0.0125,122,0.1,0.1,0.1,1,2\n").unwrap();
    let o = bin()
        .args([
            "replay",
            "--input",
            csv.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("m_a3_nm"), "{err}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn synthetic_inputs_feed_replay_and_track() {
    let d = tmp("synth");
    let spec = r#"{"duration_s": 20, "gen_speed_radps": {"mean": 122.9, "sines": [{"amplitude": 6, "period_s": 10}], "noise": {"std": 0.5, "f_lo_hz": 0.1, "f_hi_hz": 1, "seed": 2}}, "pitch_rad": {"mean": 0.2}, "m_a_nm": [{"mean": -20000}, {"mean": -20000}, {"mean": -20000, "steps": [{"t_s": 10, "delta": 30000}]}]}"#;
    let out = d.join("s.csv");
    let o = bin()
        .args([
            "replay",
            "--synthetic",
            spec,
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let so = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{so}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(so.contains("1601 calls"), "{so}");
    let log = OutFile::read(&d.join("s.hydropitch.out")).unwrap();
    let ma3 = log.column(log.need("MA3", "log").unwrap());
    let ma1 = log.column(log.need("MA1", "log").unwrap());
    println!(
        "synthetic replay: MA3 {} -> {} kN-m at the 10-s step, MA1 stays {}",
        ma3[700], ma3[1500], ma1[1500]
    );
    assert_eq!((ma3[700], ma3[1500], ma1[1500]), (-20.0, 10.0, -20.0));
    // Track: the same spec; pitch_rad is the command.
    let tr = d.join("t.csv");
    let o = bin()
        .args(["track", "--synthetic", spec, "--out", tr.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = harness::Table::read(&tr).unwrap();
    let b1 = t.column("beta1").unwrap();
    println!(
        "synthetic track: beta1 at 20 s {:.5} rad (command 0.2)",
        b1.last().unwrap()
    );
    assert!((b1.last().unwrap() - 0.2).abs() < 1e-3);
    // Bad specs: named key, exit 1.
    let o = bin()
        .args([
            "track",
            "--synthetic",
            r#"{"duration_s": 0}"#,
            "--out",
            tr.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("duration_s"), "{err}");
    let o = bin()
        .args([
            "replay",
            "--synthetic",
            "{}",
            "--input",
            FIXTURE,
            "--out",
            tr.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "--input and --synthetic exclude each other"
    );
    std::fs::remove_dir_all(&d).ok();
}
