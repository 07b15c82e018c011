//! `hydropitch simulate` and the replay inputs of issue 7 from the command line: the contract
//! (flags, files written, OpenFAST layout) and every bad input ending with a clear message and
//! a non-zero exit, never a backtrace.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hydropitch"))
}

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hydropitch-clisim-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Run and expect failure: returns stderr, which must carry `needle` and no panic trace.
fn fails(args: &[&str], needle: &str) -> String {
    let o = bin()
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "{args:?} succeeded");
    assert!(
        err.contains(needle),
        "{args:?}: stderr lacks {needle:?}:\n{err}"
    );
    for bad in ["panicked", "stack backtrace", "RUST_BACKTRACE"] {
        assert!(!err.contains(bad), "{args:?}: {bad} in stderr:\n{err}");
    }
    println!(
        "{args:?} -> exit {:?}: {}",
        o.status.code(),
        err.lines().next().unwrap_or("")
    );
    err
}

#[test]
fn simulate_writes_an_openfast_out_a_plot_and_a_summary() {
    let d = tmp("ok");
    let o = bin()
        .args([
            "simulate",
            "--turbulence",
            "none",
            "--wind-mps",
            "17",
            "--duration-s",
            "20",
            "--out",
        ])
        .arg(&d)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for k in [
        "rotor speed",
        "electrical power",
        "pitch blade 3",
        "e_IEBP",
        "wall time",
    ] {
        assert!(out.contains(k), "summary lacks {k}: {out}");
    }
    // Not a terminal: no progress bar drawn.
    assert!(!out.contains('\u{1b}'), "escape codes in piped stdout");
    let text = std::fs::read_to_string(d.join("simulate.out")).unwrap();
    assert!(text.is_ascii());
    let lines: Vec<&str> = text.lines().collect();
    let names: Vec<&str> = lines[6].split('\t').collect();
    let units: Vec<&str> = lines[7].split('\t').collect();
    for (n, u) in [
        ("Time", "(s)"),
        ("Wind1VelX", "(m/s)"),
        ("RotSpeed", "(rpm)"),
        ("GenSpeed", "(rpm)"),
        ("GenTq", "(kN-m)"),
        ("GenPwr", "(kW)"),
        ("RotThrust", "(kN)"),
        ("BldPitch1", "(deg)"),
        ("BlPitchC3", "(deg)"),
        ("Xvs3", "(mm)"),
        ("PA3", "(bar)"),
    ] {
        let j = names
            .iter()
            .position(|x| *x == n)
            .unwrap_or_else(|| panic!("no channel {n}"));
        assert_eq!(units[j], u, "{n}");
    }
    assert_eq!(
        lines.len() - 8,
        1601,
        "one row per 12.5-ms call over 20 s plus t = 0"
    );
    assert!(d.join("simulate.svg").exists());
    assert!(d.join("simulate.hydropitch.out").exists());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bad_simulate_inputs_end_with_a_message_and_a_non_zero_exit() {
    let d = tmp("bad");
    let out = d.join("o");
    let o = out.to_str().unwrap();
    fails(&["simulate", "--bogus", "1", "--out", o], "--bogus");
    fails(&["simulate", "--turbulence", "D", "--out", o], "'D'");
    fails(
        &["simulate", "--wind-mps", "fast", "--out", o],
        "not a finite number",
    );
    fails(
        &["simulate", "--duration-s", "-5", "--out", o],
        "must be above zero",
    );
    fails(
        &["simulate", "--wind-mps", "2", "--out", o],
        "below the cut-in",
    );
    fails(
        &[
            "simulate",
            "--wind-mps",
            "26",
            "--turbulence",
            "none",
            "--out",
            o,
        ],
        "above the cut-out",
    );
    fails(
        &["simulate", "--config", "/nonexistent/hp.json", "--out", o],
        "/nonexistent/hp.json",
    );
    fails(
        &["simulate", "--wind-file", "/nonexistent/w.csv", "--out", o],
        "/nonexistent/w.csv",
    );
    let w = d.join("w.csv");
    std::fs::write(&w, "time_s,wind_mps\n0,12\n1,x\n").unwrap();
    let e = fails(
        &["simulate", "--wind-file", w.to_str().unwrap(), "--out", o],
        "line 3",
    );
    assert!(e.contains("wind_mps"), "{e}");
    std::fs::write(&w, "time_s,wind_mps\n0,2\n10,2.5\n").unwrap();
    fails(
        &["simulate", "--wind-file", w.to_str().unwrap(), "--out", o],
        "below the cut-in",
    );
    std::fs::write(&w, "time_s,speed\n0,12\n10,12\n").unwrap();
    fails(
        &["simulate", "--wind-file", w.to_str().unwrap(), "--out", o],
        "wind_mps",
    );
    std::fs::write(&w, "time_s,wind_mps\n0,12\n10,12\n").unwrap();
    fails(
        &[
            "simulate",
            "--wind-file",
            w.to_str().unwrap(),
            "--turbulence",
            "C",
            "--out",
            o,
        ],
        "--wind-file",
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_wind_file_drives_the_simulation() {
    let d = tmp("wfile");
    let w = d.join("w.csv");
    // A step from 8 to 14 m/s at 10 s: region 2 then region 3.
    std::fs::write(&w, "time_s,wind_mps\n0,8\n10,8\n10.0125,14\n40,14\n").unwrap();
    let o = bin()
        .args([
            "simulate",
            "--wind-file",
            w.to_str().unwrap(),
            "--duration-s",
            "40",
            "--out",
        ])
        .arg(&d)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(d.join("simulate.out")).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(8)
        .map(|l| l.split('\t').map(|v| v.parse().unwrap()).collect())
        .collect();
    let (w0, p0) = (rows[400][1], rows[400][9]);
    let (w1, p1) = (rows.last().unwrap()[1], rows.last().unwrap()[9]);
    println!(
        "wind file: t = 5 s wind {w0} m/s pitch {p0:.2}°; t = 40 s wind {w1} m/s pitch {p1:.2}°"
    );
    assert_eq!((w0, w1), (8.0, 14.0));
    assert!(
        p0 < 0.01 && p1 > 3.0,
        "region 2 at 0°, then pitching in region 3"
    );
    let _ = Path::new("");
    std::fs::remove_dir_all(&d).ok();
}
