//! Per-call cost of DISCON through the exported C symbol with an in-process host, steady
//! above rated after a warm-up: (a) ideal actuator, (b) hydraulic default (the adaptive
//! pair), (c) (b) with logging, (d) (b) with VEF-M3 on blade 3 and VSL− on blade 2 active,
//! (g) (d) with logging (no two blades print alike, so no group of cells is copied: the log's
//! cost without that shortcut), (n) (c) with the log written to `/dev/null` (the rows'
//! formatting without the file system's part), (f) (b) with the fault detector off, (x) (b) with the detector's active excitation, and the
//! fixed-step reference (r) with its (s), (t) as (c), (d); at DT = 12.5 ms and 5 ms; and the
//! ratios b/a, c/b, n/b, (c − n)/b, g/d, d/b, b/r, b/f, x/f, all measured in this one process. Times are the
//! thread's CPU time (on a shared machine wall time also counts the waits for a core), median
//! of 15 interleaved rounds (and their minimum), and each ratio also within each round (its
//! median and quartiles over the rounds). Run with `cargo bench --bench discon`. Not a
//! test: nothing is asserted.
//!
//! Then the file system's part of a logged call alone (writing 625-byte rows in blocks to a new
//! file, allocated write by write or reserved ahead as the log does), and the default
//! `hydropitch simulate` (600 s) and a 3600-s one, as a fault campaign case of one hour would
//! run it: wall and CPU time, simulated seconds per wall second.
//!
//! `cargo bench --bench discon -- profile CASE [DT]` (CASE = a … g, n, x, r, s, t) runs one case only,
//! for `valgrind --tool=callgrind --toggle-collect='*steady*'` (docs/design/performance.md): the
//! steady calls only, 4000 of them.

use hydropitch::ffi::host::Host;

/// CPU time of the calling thread (s).
fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid timespec for the call to write.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Simulated time before timing starts (s): the faults of (d) are on from 1 s and 20 s.
const WARM_UP_S: f64 = 30.0;

fn config(dir: &std::path::Path, tag: &str, json: &str) -> String {
    let p = dir.join(format!("{tag}.json"));
    std::fs::write(&p, json).unwrap();
    p.display().to_string()
}

/// One call at step k of interval dt: the host echoes the returned pitch (as OpenFAST does)
/// and sends a generator speed above rated with slow and fast variation.
fn call(h: &mut Host, k: usize, dt: f64) {
    let t = (k as f64 * dt) as f32;
    let p = if k == 0 {
        [0.12; 3]
    } else {
        [h.get(42), h.get(43), h.get(44)]
    };
    h.set(1, if k == 0 { 0.0 } else { 1.0 });
    h.set(2, t);
    h.set(3, dt as f32);
    h.set(4, p[0]);
    h.set(33, p[1]);
    h.set(34, p[2]);
    h.set(20, 122.9 + 4.0 * (0.25 * t).sin() + 0.5 * (7.5 * t).sin());
    let (fail, m) = h.call();
    assert!(fail >= 0, "{m}");
}

/// The timed calls k0..=k1 (a separate symbol for `callgrind --toggle-collect=*steady*`).
#[inline(never)]
fn steady(h: &mut Host, k0: usize, k1: usize, dt: f64) {
    for k in k0..=k1 {
        call(h, k, dt);
    }
}

/// CPU ns per call of `calls` steady calls after the warm-up, one run (a fresh host).
fn per_call_ns(cfg: &str, name: &str, dt: f64, calls: usize) -> f64 {
    let warm = (WARM_UP_S / dt).round() as usize;
    let mut h = Host::new(cfg, name).unwrap();
    for k in 0..=warm {
        call(&mut h, k, dt);
    }
    let t0 = thread_cpu_s();
    steady(&mut h, warm + 1, warm + calls, dt);
    let ns = (thread_cpu_s() - t0) * 1e9 / calls as f64;
    h.set(1, -1.0);
    h.call();
    ns
}

/// Thread CPU ns per 625-byte row of writing `rows` rows at a time to a new file in `dir`
/// (32 000 rows, 20 MB: the length of 160 s of log at DT 5 ms), best of 7: the file system's part of
/// a logged call alone, with the blocks allocated write by write or `reserve`d 1 MiB at a time
/// ahead (fallocate with FALLOC_FL_KEEP_SIZE, as `log::Sink::reserve` does; Linux).
fn write_ns_per_row(dir: &std::path::Path, rows: usize, reserve: bool) -> f64 {
    use std::io::Write;
    const ROW: usize = 625;
    let block = vec![b'1'; rows * ROW];
    let path = dir.join("write-floor.out");
    let mut best = f64::INFINITY;
    for _ in 0..7 {
        let mut f = std::fs::File::create(&path).unwrap();
        let (mut written, mut reserved) = (0u64, 0u64);
        let t0 = thread_cpu_s();
        for _ in 0..32_000 / rows {
            let end = written + block.len() as u64;
            if reserve && end > reserved {
                let to = (end / (1 << 20) + 1) << 20;
                #[cfg(target_os = "linux")]
                {
                    use std::os::fd::AsRawFd;
                    // SAFETY: fallocate on this open file's descriptor; no memory is passed.
                    unsafe {
                        libc::fallocate(
                            f.as_raw_fd(),
                            libc::FALLOC_FL_KEEP_SIZE,
                            reserved as libc::off_t,
                            (to - reserved) as libc::off_t,
                        )
                    };
                }
                reserved = to;
            }
            f.write_all(&block).unwrap();
            written = end;
        }
        let ns = (thread_cpu_s() - t0) * 1e9 / (32_000 / rows * rows) as f64;
        best = best.min(ns);
    }
    let _ = std::fs::remove_file(&path);
    best
}

/// The file system's part alone ([`write_ns_per_row`]): the log's former writes (60 kB,
/// allocated write by write) and its writes of one simulated second at DT 12.5 ms and 5 ms
/// (80 and 200 rows), reserved ahead as the log does now.
fn file_system_part(dir: &std::path::Path) {
    println!("the file system alone: thread CPU ns per 625-byte row written to a new file in {} (32 000 rows, best of 7):", dir.display());
    for (rows, reserve, what) in [
        (98, false, "60-kB writes, blocks allocated write by write (the log before docs/design/performance.md §16)"),
        (80, true, "1 simulated second at DT 12.5 ms a write (50 kB), reserved ahead (the log now)"),
        (200, false, "1 simulated second at DT 5 ms a write (125 kB), blocks allocated write by write"),
        (200, true, "1 simulated second at DT 5 ms a write (125 kB), reserved ahead (the log now)"),
    ] {
        println!("  {:>4.0} ns  {rows:>3} rows a write: {what}", write_ns_per_row(dir, rows, reserve));
    }
}

/// Median and minimum of `v` (non-empty).
fn median_min(v: &mut [f64]) -> (f64, f64) {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    (v[v.len() / 2], v[0])
}

/// CPU time (user + system) of the finished children of this process (s).
fn children_cpu_s() -> f64 {
    // SAFETY: rusage is plain integers, for which all-zero bytes are a valid value.
    let mut ru: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: `ru` is a valid rusage for the call to write.
    unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut ru) };
    let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    tv(ru.ru_utime) + tv(ru.ru_stime)
}

/// Wall and CPU seconds of `hydropitch simulate --duration-s T` (default everything else),
/// run in `dir` so that its outputs and the DLL's log land there.
fn simulate_run(dir: &std::path::Path, duration_s: f64) -> (f64, f64) {
    let c0 = children_cpu_s();
    let t0 = std::time::Instant::now();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_hydropitch"))
        .args([
            "simulate",
            "--duration-s",
            &duration_s.to_string(),
            "--out",
            "sim",
        ])
        .current_dir(dir)
        .output()
        .expect("run hydropitch simulate");
    let wall = t0.elapsed().as_secs_f64();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    (wall, children_cpu_s() - c0)
}

fn main() {
    let dir = std::env::temp_dir().join(format!("hydropitch-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let log = dir.join("bench.out");
    // The hydraulic default is the adaptive pair at its default tolerances (docs/design/performance.md
    // §3); (r), (s), (t) are the fixed-step reference as (b), (c), (d).
    let fixed = r#""actuator": {"hydraulic": {"integrator": "rk4-fixed"}}"#;
    let vef_vsl = r#""faults": [{"blade": 3, "preset": "VEF-M3", "t_on_s": 1}, {"blade": 2, "preset": "VSL-", "t_on_s": 20}]"#;
    let cases = [
        ("a", "ideal actuator", r#"{"actuator": {"model": "ideal"}, "log": {"enabled": false}}"#.to_string()),
        ("b", "hydraulic default (bs32-adaptive 1e-3/1e-5), log off", r#"{"log": {"enabled": false}}"#.to_string()),
        ("c", "(b) with logging", format!(r#"{{"log": {{"path": "{}"}}}}"#, log.display())),
        ("d", "(b) with VEF-M3 + VSL- active", format!(r#"{{{vef_vsl}, "log": {{"enabled": false}}}}"#)),
        ("g", "(d) with logging (no two blades alike)", format!(r#"{{{vef_vsl}, "log": {{"path": "{}"}}}}"#, dir.join("bench-g.out").display())),
        ("n", "(c) into /dev/null (formatting, no file)", r#"{"log": {"path": "/dev/null"}}"#.to_string()),
        ("f", "(b) with the fault detector off", r#"{"detector": {"enabled": false}, "log": {"enabled": false}}"#.to_string()),
        ("x", "(b) with the detector's excitation on", r#"{"detector": {"excitation": {"enabled": true}}, "log": {"enabled": false}}"#.to_string()),
        ("e", "(b) at rtol 1e-4, atol 1e-6", r#"{"actuator": {"hydraulic": {"rtol": 1e-4, "atol": 1e-6}}, "log": {"enabled": false}}"#.to_string()),
        ("r", "rk4-fixed 0.5 ms (the reference), log off", format!(r#"{{{fixed}, "log": {{"enabled": false}}}}"#)),
        ("s", "(r) with logging", format!(r#"{{{fixed}, "log": {{"path": "{}"}}}}"#, log.display())),
        ("t", "(r) with VEF-M3 + VSL- active", format!(r#"{{{fixed}, {vef_vsl}, "log": {{"enabled": false}}}}"#)),
    ];
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Some(i) = args.iter().position(|a| a == "profile") {
        let which = args.get(i + 1).map(String::as_str).unwrap_or("b");
        let dt: f64 = args
            .get(i + 2)
            .and_then(|s| s.parse().ok())
            .unwrap_or(0.0125);
        let (_, label, json) = cases
            .iter()
            .find(|c| c.0 == which)
            .expect("case a-g, n, x, r, s, t");
        let cfg = config(&dir, "profile", json);
        let ns = per_call_ns(&cfg, "profile", dt, 4000);
        println!("profile {which} ({label}), DT {dt} s: {ns:.0} ns/call");
        return;
    }
    let calls = 8000;
    let reps = 15;
    println!("DISCON per-call cost through the C ABI: thread CPU ns per call, {calls} steady calls after {WARM_UP_S} s;");
    println!("{reps} rounds, each running every case once in turn (a slow spell of the shared machine hits all cases");
    println!("alike); median and minimum over the rounds; the ratios from the medians, then from the minima, then");
    println!("the median and quartiles over the rounds of each round's own ratio");
    for dt in [0.0125, 0.005] {
        println!();
        println!("DT = {} ms", dt * 1e3);
        let cfgs: Vec<String> = cases
            .iter()
            .enumerate()
            .map(|(i, (_, _, json))| config(&dir, &format!("c{i}"), json))
            .collect();
        let mut runs = vec![Vec::new(); cases.len()];
        for r in 0..reps {
            for (i, cfg) in cfgs.iter().enumerate() {
                runs[i].push(per_call_ns(cfg, &format!("bench-{i}-{r}"), dt, calls));
            }
        }
        // Each round's values in case order, before the sort of `median_min`.
        let by_round: std::collections::HashMap<&str, Vec<f64>> = cases
            .iter()
            .zip(&runs)
            .map(|(c, v)| (c.0, v.clone()))
            .collect();
        let mut med = std::collections::HashMap::new();
        let mut min = std::collections::HashMap::new();
        for ((tag, label, _), v) in cases.iter().zip(runs.iter_mut()) {
            let (m, lo) = median_min(v);
            med.insert(*tag, m);
            min.insert(*tag, lo);
            println!("({tag}) {label:<46} {m:>9.0} ns/call median, {lo:>9.0} min");
        }
        for (what, ns) in [("medians", &med), ("minima", &min)] {
            println!(
                "ratios of the {what}: b/a = {:.2}   c/b = {:.2} (formatting n/b = {:.2}, the file (c-n)/b = {:.2})   g/d = {:.2}   d/b = {:.2}   e/b = {:.2}   b/r = {:.3}   r/a = {:.2}   s/r = {:.2}   t/r = {:.2}   detector b/f = {:.3}, with its excitation x/f = {:.3}",
                ns["b"] / ns["a"],
                ns["c"] / ns["b"],
                ns["n"] / ns["b"],
                (ns["c"] - ns["n"]) / ns["b"],
                ns["g"] / ns["d"],
                ns["d"] / ns["b"],
                ns["e"] / ns["b"],
                ns["b"] / ns["r"],
                ns["r"] / ns["a"],
                ns["s"] / ns["r"],
                ns["t"] / ns["r"],
                ns["b"] / ns["f"],
                ns["x"] / ns["f"]
            );
        }
        // The ratio of two cases within each round (run well within a second of each other),
        // then its median and quartiles over the rounds: a slow spell of the machine longer
        // than a round, which moves each case's own median, cancels in it.
        let paired = |num: &[f64], den: &str| {
            let mut q: Vec<f64> = num.iter().zip(&by_round[den]).map(|(n, d)| n / d).collect();
            q.sort_by(|a, b| a.partial_cmp(b).unwrap());
            let at = |f: f64| q[((q.len() - 1) as f64 * f).round() as usize];
            format!("{:.3} [{:.3}, {:.3}]", at(0.5), at(0.25), at(0.75))
        };
        let file: Vec<f64> = by_round["c"]
            .iter()
            .zip(&by_round["n"])
            .map(|(c, n)| c - n)
            .collect();
        println!(
            "ratios within each round, median [quartiles]: c/b = {} (formatting n/b = {}, the file (c-n)/b = {})   g/d = {}   d/b = {}   detector b/f = {}, x/f = {}",
            paired(&by_round["c"], "b"),
            paired(&by_round["n"], "b"),
            paired(&file, "b"),
            paired(&by_round["g"], "d"),
            paired(&by_round["d"], "b"),
            paired(&by_round["b"], "f"),
            paired(&by_round["x"], "f"),
        );
        println!("targets (issue 10, 11): (b) <= 5000 ns, (a) <= 1000 ns, c/b and g/d <= 1.30, d/b <= 2.00, b/f and x/f <= 1.20");
    }
    println!();
    file_system_part(&dir);
    println!();
    println!("`hydropitch simulate` (release binary, default config: load case 3, 17 m/s, class C, seed 1), end to end incl. turbulence, .out, plot and log:");
    for duration_s in [600.0, 3600.0] {
        let (wall, cpu) = simulate_run(&dir, duration_s);
        println!(
            "  {duration_s:>6.0} s simulated: {wall:.2} s wall, {cpu:.2} s CPU -> {:.0} simulated s per wall s ({:.0} per CPU s)",
            duration_s / wall,
            duration_s / cpu
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
