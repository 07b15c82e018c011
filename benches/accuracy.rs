//! The accuracy–cost table of docs/design/performance.md: each integrator setting against the
//! 0.05-ms fixed-step RK4 reference on a 600-s tracking run and on every fault preset (blade 3
//! from 100 s over fixtures/hydraulic/cmd_500s.csv.gz), with the e_IEBP of every preset.
//! Run with `cargo bench --bench accuracy` (add `-- tracking` for the tracking run only; any
//! numbers after `--`, e.g. `-- 1e-3 1e-4`, restrict the adaptive settings to those rtol, and
//! `no-fixed` leaves out the fixed steps other than the reference). `-- probe` runs the
//! tracking command with the detector's square-wave probe of each amplitude added to every
//! valve voltage instead (docs/design/detector.md §9: what the probe costs the simulated plant).
//! Not a test: nothing is asserted here (tests/integrator_accuracy.rs holds the default to
//! its claims on a shorter run).

use hydropitch::config::HydraulicConfig;
use hydropitch::model::actuator::{BladeSnapshot, HydraulicParams, HydraulicPlant, IntegratorKind};
use hydropitch::model::faults::FaultSet;
use hydropitch::model::integrate::Stats;
use hydropitch::tools::harness::accuracy::{self, Run, REFERENCE_STEP_S};
use hydropitch::tools::harness::{read_commands, CommandRow};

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

fn fixed(h: f64) -> HydraulicParams {
    let mut p = HydraulicConfig::default().resolve("bench").unwrap();
    p.integrator = IntegratorKind::Rk4Fixed;
    p.substep_max_s = h;
    p
}

fn adaptive(rtol: f64, atol: f64) -> HydraulicParams {
    let mut p = HydraulicConfig::default().resolve("bench").unwrap();
    p.integrator = IntegratorKind::Bs32Adaptive;
    p.rtol = rtol;
    p.atol = atol;
    p
}

/// All cases of one experiment, two at a time (the machine has two cores).
fn runs(
    p: &HydraulicParams,
    cases: &[(String, FaultSet, Option<f64>)],
    cmds: &[CommandRow],
) -> Vec<Run> {
    let mut out = Vec::with_capacity(cases.len());
    for pair in cases.chunks(2) {
        let r: Vec<Run> = std::thread::scope(|s| {
            let hs: Vec<_> = pair
                .iter()
                .map(|(_, f, from)| {
                    s.spawn(move || accuracy::run(p, f.clone(), *from, cmds, thread_cpu_s))
                })
                .collect();
            hs.into_iter().map(|h| h.join().unwrap()).collect()
        });
        out.extend(r);
    }
    out
}

/// The tracking command with the detector's probe of `amplitude_v` on every valve: blade b
/// gets +A over the interval after command k if ⌊(k + b)/H⌋ is even, else −A
/// (`detect::excite`, H = `hold_calls`). Rows at every command, and the integrator's counters
/// over the calls after the first 10 s (summed over the blades).
fn probe_run(
    p: &HydraulicParams,
    cmds: &[CommandRow],
    amplitude_v: f64,
    hold: usize,
) -> (Vec<[BladeSnapshot; 3]>, Stats, f64) {
    let c0 = cmds[0];
    let mut plant = HydraulicPlant::new(
        Box::new(p.clone()),
        FaultSet::default(),
        None,
        c0.t_s,
        [c0.beta_cmd_rad; 3],
        [c0.m_a_nm; 3],
    );
    let mut rows = Vec::with_capacity(cmds.len());
    rows.push(plant.snapshot([c0.m_a_nm; 3]));
    let warm = cmds
        .iter()
        .position(|c| c.t_s >= c0.t_s + 10.0)
        .unwrap_or(0);
    let mut at_warm = Stats::default();
    for (k, w) in cmds.windows(2).enumerate() {
        if k == warm {
            for b in &plant.bank.blades {
                at_warm.add(&b.stats);
            }
        }
        for (b, blade) in plant.bank.blades.iter_mut().enumerate() {
            let even = ((k + b) / hold) % 2 == 0;
            blade.trim.probe_v = if even { amplitude_v } else { -amplitude_v };
        }
        plant.advance_to(w[1].t_s, [w[0].beta_cmd_rad; 3], [w[0].m_a_nm; 3]);
        rows.push(plant.snapshot([w[0].m_a_nm; 3]));
    }
    let mut s = Stats::default();
    for b in &plant.bank.blades {
        s.add(&b.stats);
    }
    let d = Stats {
        steps: s.steps - at_warm.steps,
        rejected: s.rejected - at_warm.rejected,
        rhs_evals: s.rhs_evals - at_warm.rhs_evals,
        events: s.events - at_warm.events,
        locate_iters: s.locate_iters - at_warm.locate_iters,
        event_cap_hits: s.event_cap_hits - at_warm.event_cap_hits,
        forced_min_steps: s.forced_min_steps - at_warm.forced_min_steps,
    };
    let blade_calls = 3.0 * (cmds.len() - 1 - warm) as f64;
    (rows, d, blade_calls)
}

/// `-- probe`: per blade and call, the default integrator's steps, rejected steps, derivative
/// evaluations, located events and locator iterations with the probe at each amplitude, and
/// its largest pitch and pressure errors against the 0.05-ms RK4 reference with the same probe.
fn probe_table() {
    let base = HydraulicConfig::default().resolve("bench").unwrap();
    let cmds = accuracy::tracking_commands(600.0, 0.0125);
    let reference = fixed(REFERENCE_STEP_S);
    println!("The detector's probe (H = 2 calls, 20 Hz at DT 12.5 ms) on the 600-s tracking command, default integrator; per blade and call after 10 s; errors against RK4 at {} ms with the same probe", REFERENCE_STEP_S * 1e3);
    println!(
        "{:>6} {:>7} {:>7} {:>7} {:>7} {:>7} | {:>10} {:>10}",
        "A (V)", "steps", "rej", "rhs", "events", "locate", "max dβ rad", "max dp Pa"
    );
    let amps = [0.0, 0.05, 0.25, 0.5, 1.0];
    let results: Vec<_> = std::thread::scope(|s| {
        let hs: Vec<_> = amps
            .iter()
            .map(|&a| {
                let (base, reference, cmds) = (&base, &reference, &cmds);
                s.spawn(move || {
                    let (rows, st, n) = probe_run(base, cmds, a, 2);
                    let (rrows, _, _) = probe_run(reference, cmds, a, 2);
                    (a, rows, st, n, rrows)
                })
            })
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (a, rows, st, n, rrows) in results {
        let (mut db, mut dp) = (0.0f64, 0.0f64);
        for (x, y) in rows.iter().zip(&rrows) {
            for k in 0..3 {
                db = db.max((x[k].beta_rad - y[k].beta_rad).abs());
                dp = dp
                    .max((x[k].p_a_pa - y[k].p_a_pa).abs())
                    .max((x[k].p_b_pa - y[k].p_b_pa).abs());
            }
        }
        println!(
            "{:>6.2} {:>7.2} {:>7.3} {:>7.2} {:>7.3} {:>7.3} | {:>10.2e} {:>10.0}",
            a,
            st.steps as f64 / n,
            st.rejected as f64 / n,
            st.rhs_evals as f64 / n,
            st.events as f64 / n,
            st.locate_iters as f64 / n,
            db,
            dp
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "probe") {
        probe_table();
        return;
    }
    let tracking_only = args.iter().any(|a| a == "tracking");
    let no_fixed = args.iter().any(|a| a == "no-fixed");
    let only_rtol: Vec<f64> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let base = HydraulicConfig::default().resolve("bench").unwrap();
    let track_cmds = accuracy::tracking_commands(600.0, 0.0125);
    let fixture =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/hydraulic/cmd_500s.csv.gz");
    let preset_cmds = read_commands(&fixture).unwrap();
    let track_case = vec![("tracking".to_string(), FaultSet::default(), None)];
    let preset_cases: Vec<(String, FaultSet, Option<f64>)> =
        accuracy::preset_cases(&base, 3, 100.0)
            .into_iter()
            .map(|(n, f)| (n, f, Some(100.0)))
            .collect();
    let names =
        |c: &[(String, FaultSet, Option<f64>)]| c.iter().map(|x| x.0.clone()).collect::<Vec<_>>();

    let reference = fixed(REFERENCE_STEP_S);
    let ref_track = runs(&reference, &track_case, &track_cmds);
    let ref_presets = if tracking_only {
        Vec::new()
    } else {
        runs(&reference, &preset_cases, &preset_cmds)
    };

    let default_kind = base.integrator;
    let mut settings: Vec<(String, HydraulicParams)> = Vec::new();
    for h in [0.0001, 0.0002, 0.0004, 0.0005, 0.0008] {
        if !no_fixed {
            settings.push((format!("rk4-fixed h = {:.1} ms", h * 1e3), fixed(h)));
        }
    }
    for (rtol, atol) in [
        (1e-2, 1e-4),
        (3e-3, 3e-5),
        (1e-3, 1e-5),
        (1e-4, 1e-6),
        (1e-5, 1e-7),
        (1e-6, 1e-8),
    ] {
        if !only_rtol.is_empty() && !only_rtol.contains(&rtol) {
            continue;
        }
        settings.push((
            format!("bs32-adaptive rtol {rtol:.0e} atol {atol:.0e}"),
            adaptive(rtol, atol),
        ));
    }
    let mark = |p: &HydraulicParams| {
        let same = p.integrator == default_kind
            && match default_kind {
                IntegratorKind::Rk4Fixed => p.substep_max_s == base.substep_max_s,
                IntegratorKind::Bs32Adaptive => p.rtol == base.rtol && p.atol == base.atol,
            };
        if same {
            " (default)"
        } else {
            ""
        }
    };

    println!("Accuracy and cost against fixed RK4 at {} ms (release build, plant only, 3 blades per call, ns = thread CPU time)", REFERENCE_STEP_S * 1e3);
    println!("tracking: 600 s sum-of-sines command; presets: fault-free + 9 presets on blade 3 from 100 s, cmd_500s");
    println!();
    println!(
        "{:<44} {:>8} {:>8} {:>7} | {:>9} {:>9} | {:>9} {:>9} {:>9} {:>8}",
        "setting",
        "ns/call",
        "rhs/call",
        "rej/call",
        "trk dβ rad",
        "trk dp Pa",
        "pre dβ rad",
        "pre dp Pa",
        "max Δe_IEBP",
        "rhs/call"
    );
    let mut per_preset: Vec<(String, Vec<(String, f64)>)> = Vec::new();
    for (label, p) in &settings {
        let t = runs(p, &track_case, &track_cmds);
        let ct = accuracy::compare(&ref_track, &t, &names(&track_case), 0);
        let (pre_db, pre_dp, pre_e, pre_rhs) = if tracking_only {
            (f64::NAN, f64::NAN, f64::NAN, f64::NAN)
        } else {
            let r = runs(p, &preset_cases, &preset_cmds);
            let c = accuracy::compare(&ref_presets, &r, &names(&preset_cases), 2);
            let worst = c.iebp_rel_err.iter().map(|x| x.1).fold(0.0, f64::max);
            per_preset.push((format!("{label}{}", mark(p)), c.iebp_rel_err.clone()));
            (
                c.max_pitch_err_rad,
                c.max_pressure_err_pa,
                worst,
                c.rhs_per_call,
            )
        };
        println!("{:<44} {:>8.0} {:>8.1} {:>7.2} | {:>9.1e} {:>9.2e} | {:>9.1e} {:>9.2e} {:>8.2e} {:>8.1}",
            format!("{label}{}", mark(p)), ct.ns_per_call, ct.rhs_per_call, ct.rejected_per_call,
            ct.max_pitch_err_rad, ct.max_pressure_err_pa, pre_db, pre_dp, pre_e, pre_rhs);
    }
    if tracking_only {
        return;
    }
    println!();
    println!("e_IEBP (eq 22) on blade 3 from 100 s, rad²·s: reference, and relative difference of each setting");
    print!("{:<12} {:>12}", "case", "reference");
    for (i, _) in per_preset.iter().enumerate() {
        print!(" {:>8}", format!("#{}", i + 1));
    }
    println!();
    for (k, r) in ref_presets.iter().enumerate() {
        print!("{:<12} {:>12.6e}", preset_cases[k].0, r.e_iebp_rad2s[2]);
        for (_, rel) in &per_preset {
            print!(" {:>8.1e}", rel[k].1);
        }
        println!();
    }
    for (i, (label, _)) in per_preset.iter().enumerate() {
        println!("#{}: {label}", i + 1);
    }
}
