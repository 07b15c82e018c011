//! The per-turbine log under the conditions that lose data: a full disk, a host that dies
//! without the final call, two turbines pointed at one file.

mod common;
use common::*;

use std::path::Path;

fn cfg_with_log(tag: &str, log: &Path) -> String {
    config_file(
        tag,
        &format!(r#"{{"log": {{"path": "{}"}}}}"#, log.display()),
    )
    .to_str()
    .unwrap()
    .to_string()
}

fn scratch(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("hydropitch-logio-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// /dev/full is a device, so it is refused as no log at all (a FIFO would block the open);
/// a full disk under a regular file is the write-failure path (`src/log.rs` tests).
#[test]
fn a_log_on_a_full_device_fails_the_first_call_with_a_message() {
    let cfg = cfg_with_log("devfull", Path::new("/dev/full"));
    let mut h = Host::new("devfull", &cfg, true);
    let fail = h.call(0, 0.0, 0.0125, 122.9, [0.1; 3]);
    let m = h.message();
    assert_eq!(fail, -1, "{m}");
    assert!(
        m.contains("/dev/full") && m.contains("not a regular file"),
        "{m}"
    );
}

/// Runs `n` calls of a hydraulic turbine without the final call; returns the host.
fn run_without_final_call(name: &str, cfg: &str, n: usize) -> Host {
    let mut h = Host::new(name, cfg, true);
    let mut p = [0.1f32; 3];
    for k in 0..n {
        let t = k as f32 * 0.0125;
        let fail = h.call(
            if k == 0 { 0 } else { 1 },
            t,
            0.0125,
            122.9 + (0.3 * t).sin(),
            p,
        );
        assert!(fail >= 0, "{}", h.message());
        p = h.pitch_demands();
    }
    h
}

#[test]
fn a_host_that_never_makes_the_final_call_loses_at_most_a_second_of_whole_rows() {
    let dir = scratch("nofinal");
    let log = dir.join("t.out");
    let cfg = cfg_with_log("nofinal", &log);
    let n = 1000; // to t = 12.4875 s
    let mut h = run_without_final_call("nofinal", &cfg, n);
    // The host "dies" here: read the file as it is on disk.
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(text.ends_with('\n'), "the log ends in a cut row");
    let last = text.lines().last().unwrap();
    let t_last: f64 = last.split('\t').next().unwrap().parse().unwrap();
    let cols = last.split('\t').count();
    let header_cols = text
        .lines()
        .find(|l| l.starts_with("Time"))
        .unwrap()
        .split('\t')
        .count();
    assert_eq!(cols, header_cols, "last row incomplete: {last}");
    let t_end = (n - 1) as f64 * 0.0125;
    assert!(
        t_end - t_last <= 1.0,
        "rows lost from {t_last} s to {t_end} s"
    );
    h.set(1, -1.0);
    h.raw_call();
}

#[test]
fn two_live_turbines_given_one_log_path_are_refused() {
    let dir = scratch("shared");
    let log = dir.join("shared.out");
    let cfg = cfg_with_log("shared", &log);
    let mut a = Host::new("farm-t1.SrvD", &cfg, true);
    assert_eq!(
        a.call(0, 0.0, 0.0125, 122.9, [0.1; 3]),
        0,
        "{}",
        a.message()
    );
    a.call(1, 0.0125, 0.0125, 122.9, a.pitch_demands());
    // The same file through another spelling of its path.
    let other = format!(
        "{}/../{}/shared.out",
        dir.display(),
        dir.file_name().unwrap().to_str().unwrap()
    );
    let cfg2 = cfg_with_log("shared2", Path::new(&other));
    let mut b = Host::new("farm-t2.SrvD", &cfg2, true);
    let fail = b.call(0, 0.0, 0.0125, 122.9, [0.1; 3]);
    let m = b.message();
    assert_eq!(fail, -1, "{m}");
    assert!(
        m.contains("shared.out") && m.contains("farm-t1.SrvD") && m.contains("log.path"),
        "{m}"
    );
    // a's log was not truncated by b: its rows are still there after a's final call.
    a.set(1, -1.0);
    assert_eq!(a.raw_call(), 0, "{}", a.message());
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(
        text.lines().filter(|l| l.starts_with("0.0125")).count() == 1,
        "{text}"
    );
    // Once a is released the path is free.
    assert_eq!(
        b.call(0, 0.0, 0.0125, 122.9, [0.1; 3]),
        0,
        "{}",
        b.message()
    );
    // Re-initialising the same turbine (status 0 again) keeps its own log.
    assert_eq!(
        b.call(0, 0.0, 0.0125, 122.9, [0.1; 3]),
        0,
        "{}",
        b.message()
    );
    b.set(1, -1.0);
    b.raw_call();
}

/// A real 64-KiB tmpfs when this runs as root and may mount (CI does); otherwise it says so.
/// The simulated version (a writer that fills up) is `log::tests`.
#[cfg(target_os = "linux")]
#[test]
fn a_log_on_a_tiny_tmpfs_reports_the_full_disk() {
    let dir = scratch("tmpfs");
    let mnt = dir.join("mnt");
    std::fs::create_dir_all(&mnt).unwrap();
    let ok = std::process::Command::new("mount")
        .args([
            "-t",
            "tmpfs",
            "-o",
            "size=64k",
            "hydropitch-test",
            mnt.to_str().unwrap(),
        ])
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        eprintln!(
            "skipped: cannot mount a tmpfs here (not root?); log::tests covers a filling disk"
        );
        return;
    }
    struct Unmount(std::path::PathBuf);
    impl Drop for Unmount {
        fn drop(&mut self) {
            let _ = std::process::Command::new("umount").arg(&self.0).status();
        }
    }
    let _u = Unmount(mnt.clone());
    let log = mnt.join("t.out");
    let cfg = cfg_with_log("tmpfs", &log);
    let mut h = Host::new("tmpfs", &cfg, true);
    let mut p = [0.1f32; 3];
    let mut failed_at = None;
    for k in 0..8000 {
        let t = k as f32 * 0.0125;
        let fail = h.call(if k == 0 { 0 } else { 1 }, t, 0.0125, 122.9, p);
        if fail < 0 {
            let m = h.message();
            assert!(m.contains("t.out") && m.contains("No space left"), "{m}");
            failed_at = Some(t);
            break;
        }
        p = h.pitch_demands();
    }
    let t = failed_at.expect("8000 calls on a 64-KiB disk and no error");
    // What reached the disk ends in a whole row, at most a second before the error.
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(
        text.ends_with('\n'),
        "the full disk was left with a cut row"
    );
    let last = text.lines().last().unwrap();
    let t_last: f32 = last.split('\t').next().unwrap().parse().unwrap();
    eprintln!(
        "tmpfs 64 KiB: error at t = {t} s, file ends at t = {t_last} s ({} bytes)",
        text.len()
    );
    assert!(t - t_last <= 1.0 + 0.0125);
    // Every later call fails too, and so does the final one.
    assert_eq!(h.call(1, t + 0.0125, 0.0125, 122.9, p), -1);
    h.set(1, -1.0);
    assert_eq!(h.raw_call(), -1, "{}", h.message());
}
