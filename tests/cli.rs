//! The command-line contract: the commands, flags and CSV columns that the issues name and
//! other tools rely on.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hydropitch"))
}

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hydropitch-cli-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run_ok(c: &mut Command) -> String {
    let o = c.output().unwrap();
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{:?} failed: {}{}",
        c,
        out,
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

fn header(path: &std::path::Path) -> Vec<String> {
    let t = std::fs::read_to_string(path).unwrap();
    t.lines()
        .next()
        .unwrap()
        .split(',')
        .map(String::from)
        .collect()
}

const TRACK_COLUMNS: [&str; 16] = [
    "t", "beta1", "beta2", "beta3", "x_vs1", "x_vs2", "x_vs3", "u1", "u2", "u3", "p_A1", "p_A2",
    "p_A3", "p_B1", "p_B2", "p_B3",
];

#[test]
fn tune_prints_the_table_and_the_gains() {
    let out = run_ok(bin().arg("tune"));
    for w in [
        "omega_p",
        "zeta_p",
        "k_crit",
        "T_c",
        "k_p = 0.45 k_crit",
        "T_i = T_c/1.2",
        "90.00",
    ] {
        assert!(out.contains(w), "missing `{w}` in:\n{out}");
    }
}

#[test]
fn step_writes_the_contract_columns_and_reaches_the_target() {
    let d = tmp("step");
    let csv = d.join("step.csv");
    let out = run_ok(
        bin()
            .args(["step", "--to-deg", "15", "--from-deg", "0", "--out"])
            .arg(&csv)
            .arg("--plot")
            .arg(d.join("s.svg")),
    );
    assert!(
        out.contains("overshoot") && out.contains("rise time"),
        "{out}"
    );
    assert_eq!(&header(&csv)[..16], &TRACK_COLUMNS);
    let text = std::fs::read_to_string(&csv).unwrap();
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(
        (last[1].to_degrees() - 15.0).abs() < 0.1,
        "final pitch {}°",
        last[1].to_degrees()
    );
    assert!(std::fs::read_to_string(d.join("s.svg"))
        .unwrap()
        .starts_with("<svg"));
}

#[test]
fn track_reads_t_beta_cmd_m_a_and_prints_e_iebp() {
    let d = tmp("track");
    let cmd = d.join("cmd.csv");
    let mut s = String::from("t,beta_cmd,M_A\n");
    for k in 0..=400 {
        let t = k as f64 * 0.0125;
        s.push_str(&format!(
            "{t},{},{}\n",
            0.2 + 0.02 * (1.3 * t).sin(),
            -20000.0
        ));
    }
    std::fs::write(&cmd, s).unwrap();
    let cfg = d.join("f.json");
    std::fs::write(
        &cfg,
        r#"{"faults": [{"blade": 2, "preset": "VCS", "t_on_s": 1}]}"#,
    )
    .unwrap();
    let csv = d.join("out.csv");
    let out = run_ok(
        bin()
            .args(["track", "--command"])
            .arg(&cmd)
            .arg("--config")
            .arg(&cfg)
            .arg("--out")
            .arg(&csv),
    );
    assert!(out.contains("e_IEBP") && out.contains("blade 2"), "{out}");
    let h = header(&csv);
    assert_eq!(&h[..16], &TRACK_COLUMNS);
    assert!(h.contains(&"fault2".to_string()) && h.contains(&"e_iebp3".to_string()));
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 402);
}

#[test]
fn main_job_runs_on_built_in_defaults() {
    let d = tmp("run");
    let out = run_ok(bin().args(["run", "--out-dir"]).arg(&d));
    assert!(out.contains("lag") && out.contains("48001 calls"), "{out}");
    for f in ["run.csv", "run-ideal.csv", "run.svg", "run.hydropitch.out"] {
        assert!(d.join(f).exists(), "{f} missing");
    }
}

#[test]
fn bad_usage_fails_with_a_message() {
    let o = bin()
        .args(["step", "--to-deg", "fifteen", "--out", "x.csv"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--to-deg"));
    let o = bin().args(["track", "--comand", "x.csv"]).output().unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("'--comand'"));
    let o = bin()
        .args(["tune", "--config", "/no/such.json"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("/no/such.json"));
}

#[test]
fn every_command_has_its_own_help() {
    for (cmd, flags) in [
        ("run", &["--config", "--out"][..]),
        (
            "replay",
            &[
                "--input",
                "--config",
                "--feedback",
                "--dt-s",
                "--out",
                "--plot",
            ][..],
        ),
        ("tune", &["--config"][..]),
        (
            "step",
            &[
                "--to-deg",
                "--from-deg",
                "--config",
                "--duration-s",
                "--sample-s",
                "--m-a-nm",
                "--out",
                "--plot",
            ][..],
        ),
        (
            "track",
            &["--command", "--config", "--iebp-from-s", "--out", "--plot"][..],
        ),
        (
            "faults",
            &["--command", "--config", "--blade", "--t-on-s"][..],
        ),
    ] {
        let out = run_ok(bin().args([cmd, "--help"]));
        assert!(out.contains(&format!("hydropitch {cmd}")), "{out}");
        for f in flags {
            assert!(out.contains(f), "`{cmd} --help` does not name {f}:\n{out}");
        }
    }
    let out = run_ok(bin().arg("help"));
    for cmd in ["run", "replay", "tune", "step", "track", "faults"] {
        assert!(out.contains(cmd), "{out}");
    }
}

/// A usage error: non-zero exit, the message on stderr naming `needle`, nothing on stdout,
/// no panic or backtrace.
fn usage_fails(args: &[&str], needle: &str) {
    let o = bin().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{args:?} succeeded");
    assert!(
        err.contains(needle),
        "{args:?}: `{needle}` not in stderr:\n{err}"
    );
    assert!(o.stdout.is_empty(), "{args:?} printed to stdout");
    assert!(
        !err.contains("panicked") && !err.contains("backtrace"),
        "{err}"
    );
}

#[test]
fn a_repeated_flag_is_an_error_not_an_override() {
    usage_fails(
        &["tune", "--config", "/no/such.json", "--config", ""],
        "--config",
    );
    usage_fails(
        &["step", "--to-deg", "5", "--to-deg", "10", "--out", "x.csv"],
        "--to-deg",
    );
}

#[test]
fn values_are_typed_and_checked_before_anything_runs() {
    usage_fails(&["faults", "--command", "x.csv", "--blade", "4"], "--blade");
    usage_fails(
        &["faults", "--command", "x.csv", "--blade", "2.5"],
        "--blade",
    );
    usage_fails(&["step", "--to-deg", "nan", "--out", "x.csv"], "--to-deg");
    usage_fails(
        &["step", "--to-deg", "5", "--sample-s", "0", "--out", "x.csv"],
        "--sample-s",
    );
    usage_fails(
        &[
            "replay",
            "--input",
            "x.csv",
            "--out",
            "y.csv",
            "--feedback",
            "both",
        ],
        "--feedback",
    );
    usage_fails(&["step", "--out", "x.csv"], "--to-deg");
    usage_fails(&["launch"], "launch");
}

/// The exit status and stderr of a run.
fn status_and_stderr(args: &[&str]) -> (Option<i32>, String) {
    let o = bin().args(args).output().unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn usage_errors_exit_2_and_failures_exit_1_with_one_prefix() {
    let dir = tmp("exit");
    let m = dir.join("m.json");
    std::fs::write(&m, "{}").unwrap();
    let m = m.to_str().unwrap();
    let d = dir.to_str().unwrap();
    let x = dir.join("x.csv");
    let x = x.to_str().unwrap();
    for args in [
        &[][..],
        &["track", "--comand", "x.csv"][..],
        &["step", "--to-deg", "fifteen", "--out", x][..],
        &["campaign", "run", "--matrix", m][..],
        &[
            "campaign", "collect", "--matrix", m, "--out", d, "--jobs", "2",
        ][..],
        &["campaign", "plan", "--matrix", m, "--slurm"][..],
        &["campaign", "run-case", "--matrix", m, "--out", d][..],
        // Checked after parsing, still usage errors.
        &[
            "step",
            "--to-deg",
            "5",
            "--out",
            x,
            "--sample-s",
            "2",
            "--duration-s",
            "1",
        ][..],
        &[
            "simulate",
            "--wind-file",
            x,
            "--turbulence",
            "B",
            "--out",
            d,
        ][..],
    ] {
        let (code, err) = status_and_stderr(args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(
            err.starts_with("error: ") || (args.is_empty() && err.contains("Usage:")),
            "{args:?}: {err}"
        );
    }
    // A failure while running: exit 1, the same prefix.
    let (code, err) = status_and_stderr(&["tune", "--config", "/no/such.json"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.starts_with("error: ") && err.contains("/no/such.json"),
        "{err}"
    );
    // `run --out-dir` is still accepted (it reaches the config, which fails to load).
    let (code, err) = status_and_stderr(&["run", "--out-dir", d, "--config", "/no/such.json"]);
    assert_eq!(code, Some(1), "{err}");
    let help = run_ok(bin().args(["run", "--help"]));
    assert!(
        help.contains("--out <DIR>") && !help.contains("--out-dir"),
        "{help}"
    );
}

#[test]
fn the_cli_reference_shows_every_help_verbatim() {
    let doc = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/reference/cli.md"),
    )
    .unwrap();
    for cmd in [
        "",
        "simulate",
        "run",
        "replay",
        "tune",
        "step",
        "track",
        "faults",
        "campaign",
        "campaign plan",
        "campaign run",
        "campaign collect",
        "campaign run-case",
        "log-outb",
    ] {
        let mut args: Vec<&str> = cmd.split_whitespace().collect();
        args.push("--help");
        let help = run_ok(bin().args(&args));
        let block = format!("```text\n{help}```");
        assert!(
            doc.contains(&block),
            "docs/reference/cli.md lacks the current `hydropitch {cmd} --help`:\n{help}"
        );
    }
}
