//! Once a turbine is initialised, a DISCON step must not touch the heap: a counting global
//! allocator in this test binary counts every allocation made during steady-state calls on
//! the calling thread (the test runner's own threads may allocate at any time).

mod common;
use common::*;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static COUNT: AtomicUsize = AtomicUsize::new(0);
thread_local! {
    /// Counting is on for this thread only.
    static ARMED: Cell<bool> = const { Cell::new(false) };
}

fn armed() -> bool {
    ARMED.try_with(Cell::get).unwrap_or(false)
}

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if armed() {
            COUNT.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        if armed() {
            COUNT.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations in steady-state calls that return aviFAIL = 0, and the number of calls that
/// returned a message (aviFAIL = 1: a one-off event such as a detector alarm, whose message
/// string may allocate).
fn steady_state_allocations(tag: &str, json: &str) -> (usize, usize) {
    let cfg = config_file(tag, json);
    let mut h = Host::new(&format!("noalloc-{tag}"), cfg.to_str().unwrap(), true);
    let mut total = 0;
    let mut warned = 0;
    for k in 0..2000 {
        let t = k as f32 * 0.0125;
        let p = if k == 0 { [0.12; 3] } else { h.pitch_demands() };
        h.set(1, if k == 0 { 0.0 } else { 1.0 });
        h.set(2, t);
        h.set(3, 0.0125);
        h.set(4, p[0]);
        h.set(33, p[1]);
        h.set(34, p[2]);
        h.set(20, 122.9 + 3.0 * (0.4 * t).sin());
        for r in [130, 131, 132] {
            h.set(r, -20000.0);
        }
        let armed = k >= 10;
        COUNT.store(0, Ordering::SeqCst);
        ARMED.with(|a| a.set(armed));
        let fail = h.raw_call();
        ARMED.with(|a| a.set(false));
        assert!(fail >= 0, "{}", h.message());
        if armed && fail == 0 {
            total += COUNT.load(Ordering::SeqCst);
        }
        if armed && fail == 1 {
            warned += 1;
        }
    }
    (total, warned)
}

#[test]
fn a_step_does_not_allocate() {
    // One test function so that no other test allocates while the counter is armed.
    let dir = std::env::temp_dir().join(format!("hydropitch-noalloc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let log = dir.join("x.out");
    let react_log = dir.join("react.out");
    let cases = [
        ("ideal", r#"{"actuator": {"model": "ideal"}, "log": {"enabled": false}}"#.to_string()),
        (
            "hydraulic-faults",
            r#"{"faults": [{"blade": 3, "preset": "VEF-M2", "t_on_s": 5}, {"blade": 1, "kind": "VSL", "spool_m": "hold", "t_on_s": 10, "t_off_s": 12}], "aero_moment": {"source": "records", "records": [130, 131, 132]}, "log": {"enabled": false}}"#.to_string(),
        ),
        ("hydraulic-log", format!(r#"{{"log": {{"path": "{}"}}}}"#, log.display())),
        // The fixed-step reference too (the cases above use the adaptive default).
        (
            "hydraulic-rk4-faults",
            r#"{"actuator": {"hydraulic": {"integrator": "rk4-fixed"}}, "faults": [{"blade": 3, "preset": "VEF-M2", "t_on_s": 5}, {"blade": 2, "preset": "VSL-", "t_on_s": 8}], "log": {"enabled": false}}"#.to_string(),
        ),
        // The detector's reactions acting (friction compensation on blade 3, the shutdown
        // that blade 2's seized spool starts), logged with their channels: checked below.
        (
            "hydraulic-reactions-faults",
            format!(
                r#"{{"faults": [{{"blade": 3, "preset": "VEF-M2", "t_on_s": 5}}, {{"blade": 2, "preset": "VSL-", "t_on_s": 8}}], "detector": {{"reactions": {{"vef_compensate_friction": true, "vsl_shutdown": true}}}}, "log": {{"path": "{}"}}}}"#,
                react_log.display()
            ),
        ),
    ];
    for (tag, json) in cases {
        let (n, warned) = steady_state_allocations(tag, &json);
        assert_eq!(n, 0, "{tag}: {n} allocations in 1990 steady-state calls");
        // Only the detector's alarms (one per faulty blade) return a message here.
        let expected = if tag.ends_with("faults") { 2 } else { 0 };
        assert_eq!(warned, expected, "{tag}: {warned} calls with aviFAIL = 1");
    }
    // The reactions were acting during the counted calls: on the last row blade 3's friction
    // is compensated and blade 2's alarm has started the shutdown.
    let text = std::fs::read_to_string(&react_log).unwrap();
    let names: Vec<&str> = text
        .lines()
        .find(|l| l.starts_with("Time"))
        .unwrap()
        .split('\t')
        .collect();
    let last: Vec<&str> = text.lines().last().unwrap().split('\t').collect();
    let v = |n: &str| -> f64 {
        last[names.iter().position(|c| *c == n).unwrap()]
            .parse()
            .unwrap()
    };
    assert!(
        v("RctFc3") > 0.0 && v("RctStop2") == 1.0,
        "reactions not active"
    );
}
