//! Campaigns on the built-in engine: the issue's small matrix run locally, an interrupted run
//! (killed halfway) resumed to the same summary without redoing finished cases, and the
//! paper's qualitative findings (§4.3.1, Figure 14) with the numbers measured here.

#[path = "common/campaign.rs"]
mod cc;

use std::time::{Duration, Instant, SystemTime};

use cc::*;

fn finished_cases(out: &std::path::Path) -> Vec<(String, SystemTime)> {
    let mut v = Vec::new();
    if let Ok(rd) = std::fs::read_dir(out.join("cases")) {
        for e in rd.flatten() {
            let r = e.path().join("result.json");
            if let Ok(m) = std::fs::metadata(&r) {
                v.push((
                    e.file_name().to_string_lossy().into_owned(),
                    m.modified().unwrap(),
                ));
            }
        }
    }
    v.sort();
    v
}

#[test]
fn small_matrix_runs_and_an_interrupted_run_resumes_to_the_same_summary() {
    let d = tmp("resume");
    let m = write_matrix(&d, SMALL_MATRIX);
    // Uninterrupted reference run on two workers.
    let a = d.join("a");
    let t = run_local(&m, &a, 2);
    assert!(
        t.contains("12 cases: 12 run now, 0 finished earlier"),
        "{t}"
    );
    let csv = Csv::read(&a.join("summary.csv"));
    assert_eq!(csv.rows.len(), 12);
    for c in [
        "case",
        "wind_mps",
        "fault",
        "seed",
        "e_iebp",
        "nrms_RotSpeed",
        "nrms_GenPwr",
        "nrms_RotThrust",
    ] {
        assert!(
            csv.head.iter().any(|h| h == c),
            "column {c} missing: {:?}",
            csv.head
        );
    }
    // Fault-free cases normalise to exactly 1; every case's .outb (the default layout) is in
    // the folder.
    assert_eq!(csv.get("lc1-14mps-none-s1", "nrms_GenPwr"), 1.0);
    for r in &csv.rows {
        let dir = a.join("cases").join(&r[0]);
        assert!(dir.join(format!("{}.outb", r[0])).is_file(), "{}", r[0]);
    }
    for f in [
        "summary.md",
        "summary_by_fault.csv",
        "fig10-e_iebp.svg",
        "fig14-nrms-rotor.svg",
    ] {
        assert!(a.join(f).is_file(), "{f}");
    }

    // The same campaign on one worker, killed once some cases are finished.
    let b = d.join("b");
    let mut child = std::process::Command::new(exe())
        .args(["campaign", "run", "--jobs", "1", "--matrix"])
        .arg(&m)
        .arg("--out")
        .arg(&b)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Kill it while a case is running: at least 5 finished and one more case folder started
    // (without result.json), so the kill lands mid-case however loaded the machine is.
    let started = |b: &std::path::Path| {
        std::fs::read_dir(b.join("cases"))
            .map(|r| r.count())
            .unwrap_or(0)
    };
    let t0 = Instant::now();
    while finished_cases(&b).len() < 5 || started(&b) <= finished_cases(&b).len() {
        assert!(t0.elapsed() < Duration::from_secs(600), "no progress");
        assert!(
            child.try_wait().unwrap().is_none(),
            "finished before it was killed"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = finished_cases(&b);
    assert!(before.len() >= 5 && before.len() < 12, "{before:?}");
    // The case it was running is unfinished: a folder without result.json.
    let folders = std::fs::read_dir(b.join("cases")).unwrap().count();
    assert!(
        folders > before.len(),
        "{folders} folders, {} finished",
        before.len()
    );
    assert!(!b.join("summary.csv").exists());

    let t = run_local(&m, &b, 2);
    let want = format!(
        "12 cases: {} run now, {} finished earlier (skipped), 0 failed",
        12 - before.len(),
        before.len()
    );
    assert!(t.contains(&want), "{t}");
    // Finished cases were not redone: their records are untouched.
    let after = finished_cases(&b);
    for (id, mtime) in &before {
        let (_, m2) = after.iter().find(|x| &x.0 == id).unwrap();
        assert_eq!(mtime, m2, "{id} was redone");
    }
    let sa = std::fs::read_to_string(a.join("summary.csv")).unwrap();
    let sb = std::fs::read_to_string(b.join("summary.csv")).unwrap();
    assert_eq!(sa, sb);
    assert_eq!(
        std::fs::read_to_string(a.join("summary_by_fault.csv")).unwrap(),
        std::fs::read_to_string(b.join("summary_by_fault.csv")).unwrap()
    );
    // A third run skips everything.
    let t = run_local(&m, &b, 2);
    assert!(
        t.contains("12 cases: 0 run now, 12 finished earlier (skipped)"),
        "{t}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// The paper's Figure 14 findings that a rotor model can show, at LC3 (17 m/s, class C):
/// VSL+ (blade 3 runs to feather) loses power; VEF-M3, VWV-M3 and VCS change rotor-speed and
/// power NRMS by little. One seed, 300 s, fault at 100 s.
#[test]
fn papers_findings_on_the_builtin_rotor() {
    let d = tmp("findings");
    let m = write_matrix(
        &d,
        r#"{"load_cases": [{"wind_mps": 17}], "faults": ["none", "VSL+", "VEF-M3", "VWV-M3", "VCS"],
            "seeds": [1], "duration_s": 300, "t_fault_s": 100}"#,
    );
    let out = d.join("c");
    run_local(&m, &out, 2);
    let csv = Csv::read(&out.join("summary.csv"));
    let g = |f: &str, c: &str| csv.get(&format!("lc1-17mps-{f}-s1"), c);
    let mut report = String::new();
    for f in ["VSL+", "VEF-M3", "VWV-M3", "VCS"] {
        report += &format!(
            "{f}: nrms_RotSpeed {:.4} nrms_GenPwr {:.4} nrms_RotThrust {:.4} e_iebp {:.4}\n",
            g(f, "nrms_RotSpeed"),
            g(f, "nrms_GenPwr"),
            g(f, "nrms_RotThrust"),
            g(f, "e_iebp")
        );
    }
    println!("{report}");
    // VSL+: power lost (the paper: the generator produces no power).
    assert!(g("VSL+", "nrms_GenPwr") < 0.8, "{report}");
    // The detector's outcome in the summary (docs/guide/campaigns.md, "Detection"): a seized spool
    // on blade 3 alarmed there within 8 calls (the alarm row is at most 0.0375 s late with
    // rows every 0.05 s), VCS and VEF on the right blade with the right class; nothing on
    // the fault-free run or on the healthy blades.
    let det = |f: &str, c: &str| g(f, c);
    for f in ["none", "VSL+", "VEF-M3", "VWV-M3", "VCS"] {
        report += &format!(
            "{f}: det_blades {} det_false_alarm {} det_max_stat {}\n",
            det(f, "det_blades"),
            det(f, "det_false_alarm"),
            det(f, "det_max_stat")
        );
    }
    assert_eq!(det("none", "det_blades"), 0.0, "{report}");
    for f in ["none", "VSL+", "VEF-M3", "VWV-M3", "VCS"] {
        assert_eq!(det(f, "det_false_alarm"), 0.0, "{f}\n{report}");
        assert!(det(f, "det_max_stat") < 0.5, "{f}\n{report}");
    }
    assert!(
        det("VSL+", "det_delay_s") <= 0.1 + 0.0375 + 1e-9,
        "{report}"
    );
    assert!(
        (det("VSL+", "det_est_xvs_m") - 0.005).abs() < 1e-4,
        "{report}"
    );
    for (f, class) in [("VSL+", 2.0), ("VEF-M3", 1.0), ("VCS", 8.0)] {
        assert_eq!(det(f, "det_blades"), 3.0, "{f}\n{report}");
        assert_eq!(det(f, "det_class"), class, "{f}\n{report}");
    }
    // VEF, VWV, VCS: rotor speed and power within 3 % of fault-free.
    for f in ["VEF-M3", "VWV-M3", "VCS"] {
        for c in ["nrms_RotSpeed", "nrms_GenPwr"] {
            assert!((g(f, c) - 1.0).abs() < 0.03, "{f} {c}\n{report}");
        }
        // ...while the faulty blade does track worse than fault-free.
        assert!(g(f, "e_iebp") > g("none", "e_iebp"), "{f}\n{report}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// Isolation in the closed loop holds for faults on blades 1 and 2 too: a seized spool on
/// blade 1 and a short circuit on blade 2 (14 m/s, class C, seed 1, onset 100 s) are each
/// alarmed on that blade only, with the right class; every call is a row.
#[test]
fn isolation_on_blades_one_and_two_in_the_closed_loop() {
    let d = tmp("isolation");
    let m = write_matrix(
        &d,
        r#"{"load_cases": [{"wind_mps": 14}], "seeds": [1], "duration_s": 115, "t_fault_s": 100,
            "builtin_dt_out_s": 0.0125,
            "faults": [{"name": "b1-VSL-", "preset": "VSL-", "blade": 1},
                       {"name": "b2-VCS", "preset": "VCS", "blade": 2}]}"#,
    );
    let out = d.join("c");
    run_local(&m, &out, 2);
    let csv = Csv::read(&out.join("summary.csv"));
    let g = |f: &str, c: &str| csv.get(&format!("lc1-14mps-{f}-s1"), c);
    let report: String = ["b1-VSL-", "b2-VCS"]
        .iter()
        .map(|f| {
            format!(
                "{f}: blades {} class {} delay {} s false {}\n",
                g(f, "det_blades"),
                g(f, "det_class"),
                g(f, "det_delay_s"),
                g(f, "det_false_alarm")
            )
        })
        .collect();
    println!("{report}");
    assert_eq!(g("b1-VSL-", "det_blades"), 1.0, "{report}");
    assert_eq!(g("b1-VSL-", "det_class"), 2.0, "{report}");
    assert!(g("b1-VSL-", "det_delay_s") <= 0.1, "{report}");
    assert!(
        (g("b1-VSL-", "det_est_xvs_m") + 0.005).abs() < 1e-4,
        "{report}"
    );
    assert_eq!(g("b2-VCS", "det_blades"), 2.0, "{report}");
    assert_eq!(g("b2-VCS", "det_class"), 8.0, "{report}");
    for f in ["b1-VSL-", "b2-VCS"] {
        assert_eq!(g(f, "det_false_alarm"), 0.0, "{f}\n{report}");
    }
    let _ = std::fs::remove_dir_all(&d);
}
