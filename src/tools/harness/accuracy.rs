//! Accuracy and cost of an integrator setting against a fine fixed-step reference: the
//! numbers of the accuracy–cost table in docs/design/performance.md (printed by
//! `cargo bench --bench accuracy`) and of the test that holds the default to its claims
//! (`tests/integrator_accuracy.rs`).
//!
//! Two experiments on the stand-alone actuators ([`track`](super::track::track), the DLL's plant type):
//! - a tracking run: [`tracking_commands`], a deterministic band-limited command (sum of five
//!   sines, 0.05–0.47 Hz, mean 10°, σ ≈ 0.9°) with M_A = −20 ± 10 kN·m on the 12.5-ms grid;
//! - the fault presets: every named preset on blade 3 from `t_on_s` over a command series
//!   (the Table 7 experiment), plus the fault-free case.
//!
//! Errors are the largest differences at the call-interval samples over all three blades:
//! |Δβ| (rad), |Δp_A|, |Δp_B| (Pa); e_IEBP is compared per case on the faulty blade.

use crate::model::actuator::HydraulicParams;
use crate::model::faults::FaultSet;
use crate::model::integrate::Stats;

use super::io::CommandRow;
use super::track::{track_with_stats, TrackRow};

/// The fixed step of the reference (s).
pub const REFERENCE_STEP_S: f64 = 0.00005;

/// The deterministic tracking command of `duration_s` on a `dt_s` grid.
pub fn tracking_commands(duration_s: f64, dt_s: f64) -> Vec<CommandRow> {
    let comps = [
        (0.05, 0.9, 0.3),
        (0.11, 0.7, 1.1),
        (0.19, 0.5, 2.0),
        (0.31, 0.35, 0.4),
        (0.47, 0.25, 5.0),
    ];
    let n = (duration_s / dt_s).round() as usize;
    (0..=n)
        .map(|i| {
            let t = i as f64 * dt_s;
            let s: f64 = comps
                .iter()
                .map(|(f, a, ph)| a * (2.0 * std::f64::consts::PI * f * t + ph).sin())
                .sum();
            CommandRow {
                t_s: t,
                beta_cmd_rad: (10.0 + s).to_radians(),
                m_a_nm: -2.0e4 + 1.0e4 * (0.3 * t).sin(),
            }
        })
        .collect()
}

/// One run: samples, e_IEBP per blade, integrator counters summed over the blades, and the
/// thread CPU time it took.
#[derive(Clone, Debug)]
pub struct Run {
    pub rows: Vec<TrackRow>,
    pub e_iebp_rad2s: [f64; 3],
    pub stats: Stats,
    pub cpu_s: f64,
}

/// Run `cmds` with `faults` (e_IEBP from `iebp_from_s`); `clock` (s) times it (the bench
/// passes the thread's CPU clock, which on a shared machine does not count the time the
/// thread waits for a core).
pub fn run(
    params: &HydraulicParams,
    faults: FaultSet,
    iebp_from_s: Option<f64>,
    cmds: &[CommandRow],
    clock: fn() -> f64,
) -> Run {
    let t0 = clock();
    let (rows, e_iebp_rad2s, stats) =
        track_with_stats(Box::new(params.clone()), faults, iebp_from_s, cmds);
    Run {
        rows,
        e_iebp_rad2s,
        stats,
        cpu_s: clock() - t0,
    }
}

/// Largest |Δβ| (rad) and |Δp| (Pa) between two runs over all samples and blades.
pub fn max_errors(a: &Run, b: &Run) -> (f64, f64) {
    let (mut db, mut dp) = (0.0f64, 0.0f64);
    for (x, y) in a.rows.iter().zip(&b.rows) {
        for k in 0..3 {
            db = db.max((x.blades[k].beta_rad - y.blades[k].beta_rad).abs());
            dp = dp
                .max((x.blades[k].p_a_pa - y.blades[k].p_a_pa).abs())
                .max((x.blades[k].p_b_pa - y.blades[k].p_b_pa).abs());
        }
    }
    (db, dp)
}

/// The fault cases of the preset experiment: fault-free, then every named preset on
/// `blade` (1–3) from `t_on_s` (the Table 7 cases, [`super::presets::fault_cases`]).
pub fn preset_cases(params: &HydraulicParams, blade: i64, t_on_s: f64) -> Vec<(String, FaultSet)> {
    super::presets::fault_cases(params, blade, t_on_s).expect("named presets are valid")
}

/// A setting compared with the reference on one experiment.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// Largest |Δβ| (rad) and |Δp| (Pa) over the runs.
    pub max_pitch_err_rad: f64,
    pub max_pressure_err_pa: f64,
    /// Per case: name and relative e_IEBP difference on the faulty blade (tracking: blade 1).
    pub iebp_rel_err: Vec<(String, f64)>,
    /// Right-hand-side evaluations per call interval (all three blades), mean over the runs.
    pub rhs_per_call: f64,
    /// Rejected adaptive steps and located events per call interval.
    pub rejected_per_call: f64,
    pub events_per_call: f64,
    /// Thread CPU time per call interval (ns), plant only (not through the C ABI).
    pub ns_per_call: f64,
}

/// Compare `candidate` runs with `reference` runs of the same cases (`blade` is 0-based).
pub fn compare(reference: &[Run], candidate: &[Run], names: &[String], blade: usize) -> Comparison {
    let mut c = Comparison {
        max_pitch_err_rad: 0.0,
        max_pressure_err_pa: 0.0,
        iebp_rel_err: Vec::new(),
        rhs_per_call: 0.0,
        rejected_per_call: 0.0,
        events_per_call: 0.0,
        ns_per_call: 0.0,
    };
    let mut calls = 0.0;
    let mut wall = 0.0;
    let mut s = Stats::default();
    for ((r, x), name) in reference.iter().zip(candidate).zip(names) {
        let (db, dp) = max_errors(r, x);
        c.max_pitch_err_rad = c.max_pitch_err_rad.max(db);
        c.max_pressure_err_pa = c.max_pressure_err_pa.max(dp);
        let (er, ex) = (r.e_iebp_rad2s[blade], x.e_iebp_rad2s[blade]);
        c.iebp_rel_err
            .push((name.clone(), (ex - er).abs() / er.abs().max(1e-300)));
        calls += (x.rows.len() - 1) as f64;
        wall += x.cpu_s;
        s.add(&x.stats);
    }
    c.rhs_per_call = s.rhs_evals as f64 / calls;
    c.rejected_per_call = s.rejected as f64 / calls;
    c.events_per_call = s.events as f64 / calls;
    c.ns_per_call = wall * 1e9 / calls;
    c
}
