//! Checkpoint (status −8) and restart (status −9) as OpenFAST does them: the restart runs in a
//! fresh process (this test binary, re-executed), whose first call is −9 with no status 0
//! before it. The continuation must be bit-identical to the uninterrupted run, the log must
//! read as the uninterrupted run's, bad files must give aviFAIL = −1 and a message, and many
//! checkpoints must leak no file handle.

mod common;
use common::*;

use std::ffi::CString;
use std::path::{Path, PathBuf};

const DT: f32 = 0.0125;
/// 100 s of calls; the checkpoint after the call at t = 50 s.
const N: usize = 8001;
const K_CHECKPOINT: usize = 4000;

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hydropitch-ckpt-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Record receiving the fault detector's state (Σ_b FaultClass_b·16^(b−1)), compared with the
/// demands: the detector (on by default) must restart where it stood too.
const DETECTOR_RECORD: usize = 140;

/// A hydraulic turbine with a fault active across the checkpoint (blade 1's spool held
/// 20–70 s) and another from 30 s on (excessive friction on blade 3), M_A from records, the
/// fault detector on (its default) with its state in [`DETECTOR_RECORD`], and the actuator's
/// `integrator` (the adaptive one carries its next step size across the checkpoint).
/// `reactions`: the `detector.reactions` object (`{}`: none).
fn config(dir: &Path, log: &Path, integrator: &str, reactions: &str) -> PathBuf {
    let p = dir.join("hydropitch.json");
    std::fs::write(
        &p,
        format!(
            r#"{{"faults": [{{"blade": 1, "kind": "VSL", "spool_m": "hold", "t_on_s": 20, "t_off_s": 70}},
                           {{"blade": 3, "preset": "VEF-M2", "t_on_s": 30}}],
               "aero_moment": {{"source": "records", "records": [130, 131, 132]}},
               "actuator": {{"hydraulic": {{"integrator": "{}"}}}},
               "detector": {{"swap_record": {}, "reactions": {}}},
               "log": {{"path": "{}"}}}}"#,
            integrator,
            DETECTOR_RECORD,
            reactions,
            log.display()
        ),
    )
    .unwrap();
    p
}

fn set_infile(h: &mut Host, path: &str) {
    h.infile = CString::new(path).unwrap();
    h.set(50, (path.len() + 1) as f32);
}

/// One status-1 call at step k with the host echoing the previous demands; returns the bits
/// of records 42–44, 47 and the detector's record.
fn step(h: &mut Host, k: usize, p: [f32; 3]) -> [u32; 5] {
    let t = k as f32 * DT;
    let speed = 122.9 + 4.0 * (0.37 * t).sin() + 2.0 * (1.3 * t).cos();
    for (i, r) in [130, 131, 132].into_iter().enumerate() {
        h.set(r, -2.0e4 - 5.0e3 * (0.2 * t + i as f32).sin());
    }
    let fail = h.call(if k == 0 { 0 } else { 1 }, t, DT, speed, p);
    assert!(fail >= 0, "call {k}: {}", h.message());
    [
        h.get(42),
        h.get(43),
        h.get(44),
        h.get(47),
        h.get(DETECTOR_RECORD),
    ]
    .map(f32::to_bits)
}

fn demands(bits: [u32; 5]) -> [f32; 3] {
    [bits[0], bits[1], bits[2]].map(f32::from_bits)
}

/// The restarted half, run by the child process: −9, then steps K_CHECKPOINT+1 … N−1.
/// Prints one line of output bits per call.
#[test]
#[ignore = "run by restart_in_a_fresh_process_continues_bit_identically as a child process"]
fn restart_child() {
    let Ok(chkp) = std::env::var("HYDROPITCH_TEST_CHECKPOINT") else {
        panic!("run only by restart_in_a_fresh_process_continues_bit_identically");
    };
    let cfg = std::env::var("HYDROPITCH_TEST_CONFIG").unwrap();
    let p: Vec<f32> = std::env::var("HYDROPITCH_TEST_PITCH")
        .unwrap()
        .split(',')
        .map(|s| f32::from_bits(s.parse().unwrap()))
        .collect();
    let name = std::env::var("HYDROPITCH_TEST_TURBINE").unwrap();
    let mut h = Host::new(&name, &cfg, true);
    set_infile(&mut h, &chkp);
    h.set(1, -9.0);
    let fail = h.raw_call();
    assert_eq!(fail, 0, "restart: {}", h.message());
    set_infile(&mut h, &cfg);
    let mut p = [p[0], p[1], p[2]];
    for k in K_CHECKPOINT + 1..N {
        let b = step(&mut h, k, p);
        println!("OUT {k} {} {} {} {} {}", b[0], b[1], b[2], b[3], b[4]);
        p = demands(b);
    }
    h.set(1, -1.0);
    assert_eq!(h.raw_call(), 0, "{}", h.message());
}

#[test]
fn restart_in_a_fresh_process_continues_bit_identically() {
    restart_case("rk4-fixed", "{}");
}

#[test]
fn restart_with_the_adaptive_integrator_continues_bit_identically() {
    restart_case("bs32-adaptive", "{}");
}

/// The detector's reactions active across the checkpoint: blade 3's friction compensation
/// (its VEF alarm comes at about 31 s) and the controlled shutdown that blade 1's held spool
/// starts at about 20 s (shutdown pitch command and torque ceiling in the checkpoint).
#[test]
fn restart_with_reactions_active_continues_bit_identically() {
    let log = restart_case(
        "rk4-fixed",
        r#"{"vef_compensate_friction": true, "vsl_shutdown": true, "vcs_shutdown": true}"#,
    );
    let text = std::fs::read_to_string(log).unwrap();
    let body = &text[text.find("\nTime").unwrap() + 1..];
    let names: Vec<&str> = body.lines().next().unwrap().split('\t').collect();
    let col = |n: &str| {
        names
            .iter()
            .position(|c| *c == n)
            .unwrap_or_else(|| panic!("no {n}"))
    };
    // The row at the checkpoint (t = 50 s): both reactions already acting.
    let row: Vec<f64> = body
        .lines()
        .find(|l| l.starts_with("50.000000"))
        .unwrap()
        .split('\t')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(row[col("RctFc3")] > 0.0, "no friction compensation at 50 s");
    assert_eq!(row[col("RctStop1")], 1.0, "no shutdown at 50 s");
    assert!(
        row[col("BlPitchC1")] > 30.0,
        "shutdown command at 50 s: {}",
        row[col("BlPitchC1")]
    );
}

/// The detector's excitation on across the checkpoint: the probe's call count and each
/// blade's probe voltage (in its PI trim) carry over, so the restarted run goes on bit for bit.
#[test]
fn restart_with_the_excitation_on_continues_bit_identically() {
    // (`restart_case` puts its second argument after `"reactions": `.)
    let log = restart_case("rk4-fixed", r#"{}, "excitation": {"enabled": true}"#);
    let text = std::fs::read_to_string(log).unwrap();
    let body = &text[text.find("\nTime").unwrap() + 1..];
    let names: Vec<&str> = body.lines().next().unwrap().split('\t').collect();
    let u = names.iter().position(|c| *c == "U2").unwrap();
    // The probe is on: blade 2's voltage swings by about ±1 V call to call around 50 s.
    let volts: Vec<f64> = body
        .lines()
        .skip(2)
        .filter(|l| l.starts_with("49.9") || l.starts_with("50.0"))
        .map(|l| l.split('\t').nth(u).unwrap().trim().parse().unwrap())
        .collect();
    let swing = volts.iter().cloned().fold(f64::MIN, f64::max)
        - volts.iter().cloned().fold(f64::MAX, f64::min);
    assert!(swing > 1.5, "blade 2's voltage around 50 s: {volts:?}");
}

/// Runs the case; returns the uninterrupted run's log.
fn restart_case(integrator: &str, reactions: &str) -> PathBuf {
    let tag = if reactions == "{}" {
        integrator.to_string()
    } else if reactions.contains("excitation") {
        format!("{integrator}-excite")
    } else {
        format!("{integrator}-react")
    };
    let integrator_tag = tag.as_str();
    let dir = scratch(&format!("restart-{integrator_tag}"));
    let (log_a, log_b) = (dir.join("a.out"), dir.join("b.out"));
    let (cfg_a, cfg_b) = (
        config(
            &scratch(&format!("restart-a-{integrator_tag}")),
            &log_a,
            integrator,
            reactions,
        ),
        config(
            &scratch(&format!("restart-b-{integrator_tag}")),
            &log_b,
            integrator,
            reactions,
        ),
    );
    // A: uninterrupted.
    let mut a = Host::new(
        &format!("ckpt-a-{integrator_tag}.SrvD"),
        cfg_a.to_str().unwrap(),
        true,
    );
    let mut p = [0.1f32; 3];
    let mut out_a = Vec::new();
    for k in 0..N {
        let b = step(&mut a, k, p);
        out_a.push(b);
        p = demands(b);
    }
    a.set(1, -1.0);
    assert_eq!(a.raw_call(), 0);
    // The detector raised its alarms before the checkpoint (blade 1 from the held spool,
    // blade 3 VEF = 1·256): latched state that the restart must carry over.
    let code = |k: usize| f32::from_bits(out_a[k][4]);
    assert_eq!(code(0), 0.0);
    assert!(
        code(K_CHECKPOINT) >= 256.0 && code(K_CHECKPOINT) % 16.0 != 0.0,
        "detector state at 50 s: {}",
        code(K_CHECKPOINT)
    );
    // B: to t = 50 s, checkpoint, and this process is done with it.
    let mut b = Host::new(
        &format!("ckpt-b-{integrator_tag}.SrvD"),
        cfg_b.to_str().unwrap(),
        true,
    );
    let mut p = [0.1f32; 3];
    for (k, want) in out_a.iter().enumerate().take(K_CHECKPOINT + 1) {
        let got = step(&mut b, k, p);
        assert_eq!(&got, want);
        p = demands(got);
    }
    let chkp = dir.join("case.4000.dll.chkp");
    set_infile(&mut b, chkp.to_str().unwrap());
    b.set(1, -8.0);
    assert_eq!(b.raw_call(), 0, "checkpoint: {}", b.message());
    assert!(chkp.exists());
    // The rest in a fresh process.
    let exe = std::env::current_exe().unwrap();
    let run = std::process::Command::new(exe)
        .args([
            "--exact",
            "restart_child",
            "--include-ignored",
            "--nocapture",
            "--test-threads=1",
        ])
        .env("HYDROPITCH_TEST_CHECKPOINT", &chkp)
        .env("HYDROPITCH_TEST_CONFIG", &cfg_b)
        // The same turbine (a checkpoint of another is refused).
        .env(
            "HYDROPITCH_TEST_TURBINE",
            format!("ckpt-b-{integrator_tag}.SrvD"),
        )
        .env(
            "HYDROPITCH_TEST_PITCH",
            p.map(|v| v.to_bits().to_string()).join(","),
        )
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "child failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let mut n = 0;
    // (libtest may print "test restart_child ... " in front of the first line.)
    for line in stdout
        .lines()
        .filter_map(|l| l.find("OUT ").map(|i| &l[i + 4..]))
    {
        let v: Vec<u64> = line.split(' ').map(|s| s.parse().unwrap()).collect();
        let k = v[0] as usize;
        let got = [
            v[1] as u32,
            v[2] as u32,
            v[3] as u32,
            v[4] as u32,
            v[5] as u32,
        ];
        assert_eq!(
            got,
            out_a[k],
            "call {k} (t = {} s) differs after the restart",
            k as f32 * DT
        );
        n += 1;
    }
    assert_eq!(n, N - K_CHECKPOINT - 1, "the child made too few calls");
    // The log of B (written by two processes) reads as A's from the channel-name line on (the
    // header above it names the turbine and its config file).
    let (ta, tb) = (
        std::fs::read_to_string(&log_a).unwrap(),
        std::fs::read_to_string(&log_b).unwrap(),
    );
    let body = |t: &str| t[t.find("\nTime").expect("a channel-name line")..].to_string();
    // The detector's channels (residual, CUSUM statistic, estimates) are part of what is
    // compared.
    for c in ["ResXvs1", "DetStat1", "EstFc3"] {
        assert!(
            body(&ta)
                .lines()
                .nth(1)
                .unwrap()
                .split('\t')
                .any(|n| n == c),
            "no {c} in the log"
        );
    }
    assert!(
        body(&ta) == body(&tb),
        "the restarted log differs from the uninterrupted one"
    );
    assert!(
        ta.lines().last().unwrap().starts_with("100.000000"),
        "{}",
        ta.lines().last().unwrap()
    );
    // The parent's instance of B is simply abandoned, as a dead process's would be.
    log_a
}

/// Restart turbine `bad-source` (the one that wrote the good checkpoint: a checkpoint of
/// another turbine is refused) from `file`.
fn restart_from(tag: &str, file: &Path) -> (i32, String) {
    let cfg = config_file(tag, "{}");
    let mut h = Host::new("bad-source", cfg.to_str().unwrap(), true);
    set_infile(&mut h, file.to_str().unwrap());
    h.set(1, -9.0);
    let fail = h.raw_call();
    (fail, h.message())
}

#[test]
fn bad_checkpoint_files_give_a_message_not_a_crash() {
    let dir = scratch("bad");
    // A good one to damage.
    let cfg = config_file("bad-good", r#"{"log": {"enabled": false}}"#);
    let mut h = Host::new("bad-source", cfg.to_str().unwrap(), true);
    let mut p = [0.1f32; 3];
    for k in 0..100 {
        p = demands(step(&mut h, k, p));
    }
    let good = dir.join("good.chkp");
    set_infile(&mut h, good.to_str().unwrap());
    h.set(1, -8.0);
    assert_eq!(h.raw_call(), 0, "{}", h.message());
    let text = std::fs::read_to_string(&good).unwrap();
    let version = hydropitch::turbine::checkpoint::VERSION;
    assert!(
        text.starts_with(&format!(
            r#"{{"format":"hydropitch-checkpoint","version":{version},"#
        )),
        "{}",
        &text[..80]
    );
    let (fail, m) = restart_from("good", &good);
    assert_eq!(fail, 0, "{m}");

    let missing = dir.join("missing.chkp");
    let (fail, m) = restart_from("missing", &missing);
    assert_eq!(fail, -1);
    assert!(
        m.contains("missing.chkp") && m.contains("cannot read"),
        "{m}"
    );

    let truncated = dir.join("truncated.chkp");
    std::fs::write(&truncated, &text[..text.len() / 2]).unwrap();
    let (fail, m) = restart_from("truncated", &truncated);
    assert_eq!(fail, -1);
    assert!(
        m.contains("truncated.chkp") && m.contains("truncated"),
        "{m}"
    );

    let garbage = dir.join("garbage.chkp");
    std::fs::write(&garbage, b"\x00\x13 not a checkpoint \xff").unwrap();
    let (fail, m) = restart_from("garbage", &garbage);
    assert_eq!(fail, -1);
    assert!(
        m.contains("garbage.chkp") && m.contains("not a readable hydropitch checkpoint"),
        "{m}"
    );

    let other = dir.join("other-version.chkp");
    let older = version - 1;
    std::fs::write(
        &other,
        text.replacen(
            &format!(r#""version":{version},"#),
            &format!(r#""version":{older},"#),
            1,
        ),
    )
    .unwrap();
    let (fail, m) = restart_from("other", &other);
    assert_eq!(fail, -1);
    assert!(
        m.contains("other-version.chkp")
            && m.contains(&format!("version {older}"))
            && m.contains(&format!("reads version {version}")),
        "{m}"
    );

    let wrong_shape = dir.join("wrong-shape.chkp");
    std::fs::write(&wrong_shape, format!(r#"{{"format":"hydropitch-checkpoint","version":{version},"library":"0","turbine":"x","log":null,"session":{{"x":1}}}}"#)).unwrap();
    let (fail, m) = restart_from("shape", &wrong_shape);
    assert_eq!(fail, -1);
    assert!(m.contains("wrong-shape.chkp"), "{m}");

    // A checkpoint that cannot be written, and one for a turbine that does not exist.
    set_infile(&mut h, dir.join("no/such/dir/x.chkp").to_str().unwrap());
    h.set(1, -8.0);
    assert_eq!(h.raw_call(), -1);
    assert!(h.message().contains("cannot write"), "{}", h.message());
    // Never renamed over a FIFO (as it would be over a device such as /dev/null: not tested on
    // the real one, a failure would replace it for the whole machine) or a folder.
    let fifo = dir.join("not-a-file.fifo");
    let _ = std::fs::remove_file(&fifo);
    let c = CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    for not_file in [fifo.to_str().unwrap(), dir.to_str().unwrap()] {
        set_infile(&mut h, not_file);
        h.set(1, -8.0);
        assert_eq!(h.raw_call(), -1, "{not_file}");
        assert!(
            h.message().contains("not a regular file"),
            "{}",
            h.message()
        );
    }
    {
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    }
    // Status -8 naming the parameter file (a sloppy host) does not destroy it, and a failed
    // -9 leaves the live turbine running.
    let before = std::fs::read_to_string(&cfg).unwrap();
    set_infile(&mut h, cfg.to_str().unwrap());
    h.set(1, -8.0);
    assert_eq!(h.raw_call(), -1);
    assert!(
        h.message().contains("not a hydropitch checkpoint"),
        "{}",
        h.message()
    );
    h.set(1, -9.0);
    assert_eq!(h.raw_call(), -1);
    assert_eq!(std::fs::read_to_string(&cfg).unwrap(), before);
    let p = demands(step(&mut h, 100, p));
    assert!(p.iter().all(|v| v.is_finite()));
    let mut ghost = Host::new("never-started", good.to_str().unwrap(), true);
    ghost.set(1, -8.0);
    assert_eq!(ghost.raw_call(), -1);
    assert!(
        ghost.message().contains("no controller instance"),
        "{}",
        ghost.message()
    );
    h.set(1, -1.0);
    h.raw_call();
}

/// Open file descriptors of this process on files under `dir` (other tests of this binary
/// run in parallel and open their own files and pipes).
#[cfg(target_os = "linux")]
fn open_fds(dir: &Path) -> usize {
    std::fs::read_dir("/proc/self/fd")
        .unwrap()
        .filter_map(|e| std::fs::read_link(e.ok()?.path()).ok())
        .filter(|p| p.starts_with(dir))
        .count()
}

#[cfg(target_os = "linux")]
#[test]
fn ten_thousand_checkpoints_leak_no_file_handle() {
    let dir = scratch("leak");
    let log = dir.join("leak.out");
    let cfg = config(&dir, &log, "rk4-fixed", "{}");
    let mut h = Host::new("leak.SrvD", cfg.to_str().unwrap(), true);
    let mut p = [0.1f32; 3];
    for k in 0..10 {
        p = demands(step(&mut h, k, p));
    }
    let before = open_fds(&dir);
    assert_eq!(
        before,
        1,
        "the live turbine's log is the one file open under {}",
        dir.display()
    );
    let chkp = dir.join("leak.chkp");
    let t = std::time::Instant::now();
    for k in 0..10_000 {
        set_infile(&mut h, chkp.to_str().unwrap());
        h.set(1, -8.0);
        assert_eq!(h.raw_call(), 0, "{}", h.message());
        if k % 1000 == 0 {
            // Restarting from it (another instance) opens and closes files too.
            let mut r = Host::new(&format!("leak-restore-{k}"), chkp.to_str().unwrap(), true);
            r.set(1, -9.0);
            // The restored turbine would share the log: refused, and nothing leaks either.
            assert_eq!(r.raw_call(), -1, "{}", r.message());
        }
    }
    eprintln!("10 000 checkpoints in {:.2} s", t.elapsed().as_secs_f64());
    assert_eq!(open_fds(&dir), before, "file handles leaked");
    h.set(1, -1.0);
    assert_eq!(h.raw_call(), 0);
}
