//! Convergence of e_IEBP with the integrator's tolerance and step, on many pitch commands:
//! the sweep that finds the commands on which a fault preset's e_IEBP depends on the
//! integrator, the sensitivity of a run to a tiny change of its state at the fault onset, and
//! the convergence table of docs/design/numerics.md.
//!
//! The commands are of the kind of `fixtures/hydraulic/cmd_500s.csv.gz`: 500 s on the 12.5-ms
//! grid, made by `harness::synth` (the generator of `hydropitch track --synthetic`) with
//! band-limited noise, β_C = 12.5° ± 2° (0.05–0.2 Hz, seed s) and M_A = −20 ± 10 kN·m
//! (0.05–0.5 Hz, seed 1000 + s), each held over its 12.5-ms call. `fixture` is the fixture
//! itself (`--no-fixture` leaves it out); `--out-file F` adds the blade-3 pitch command
//! `BlPitchC3` of a `hydropitch simulate` output (`simulate.out`) with a constant M_A
//! (`--out-m-a-nm`, default −20 000 N·m, the value to give the simulation too).
//!
//! Each run is one blade (the faulty blade 3 of `track`: the blades of a stand-alone run are
//! independent, so the other two are not simulated; a first run checks that this gives
//! `harness::track`'s blade-3 e_IEBP bit for bit), the fault from 100 s (`--t-on`), e_IEBP from
//! the onset to the end.
//!
//! ```text
//! cargo bench --bench convergence -- sweep [--seeds 1-24] [--preset VEF-M3]
//! cargo bench --bench convergence -- table [--seeds 1-24] [--out-file F ...]
//! cargo bench --bench convergence -- chaos --seeds 18 [--eps 1e-12] [--eps-x 0]
//! cargo bench --bench convergence -- ensemble --seeds 18 --eps-x 1e-7
//! cargo bench --bench convergence -- diff --seeds 15 --settings bs32:1e-3,rk4:1e-4
//! ```
//!
//! `sweep`: e_IEBP for bs32-adaptive at rtol 1e-3 … 1e-6 (atol = rtol/100) and rk4-fixed at
//! 0.5, 0.1 and 0.02 ms per command, the spread of the settings relative to the last, the
//! worst commands. `table`: every preset (fault-free, VEF-M1…M3, VSL±, VWV-M1…M3, VCS) on
//! every command: per preset the mean e_IEBP and RMS pitch error of the last setting, each
//! setting's largest relative e_IEBP difference from it over the commands, and each
//! setting's mean over the commands against the last one's; then every value. `chaos`: each
//! setting with the pitch moved by ±ε at the onset (and the spool position by ±ε_x), e_IEBP
//! and how far the runs move apart by 50-s window. `ensemble`: each setting with the spool
//! position moved at the onset by k·ε_x, k = −5 … 5. `diff`: the first two settings, where
//! their pitch first parts (`DIFF_CSV=F` writes both runs per call). `--settings` takes
//! `bs32:RTOL` (atol = rtol/100), `bs32:RTOL:ATOL[:STEP_MAX_S]` or `rk4:H_S`, the reference
//! last; `--window T0:T1` keeps that part of each command, re-timed from 0. Two threads.
//! Nothing is asserted.

use hydropitch::config::HydraulicConfig;
use hydropitch::model::actuator::{BladeState, HydraulicParams, IntegratorKind};
use hydropitch::model::faults::{FaultEntry, FaultSet};
use hydropitch::tools::harness::synth::SynthSpec;
use hydropitch::tools::harness::{read_commands, CommandRow};

/// Fault onset and start of the e_IEBP window (s); `--t-on` changes it.
static T_ON: std::sync::OnceLock<f64> = std::sync::OnceLock::new();

fn t_on_s() -> f64 {
    *T_ON.get_or_init(|| 100.0)
}

thread_local! {
    /// A change of the spool position at the onset (m), `--eps-x` (chaos only).
    static EPS_X_M: std::cell::Cell<f64> = const { std::cell::Cell::new(0.0) };
}
/// The faulty blade (0-based): blade 3.
const BLADE: usize = 2;

#[derive(Clone, Copy, Debug)]
enum Setting {
    Bs32 {
        rtol: f64,
    },
    /// rtol and atol apart.
    Bs32Tol {
        rtol: f64,
        atol: f64,
        h_max_s: f64,
    },
    Rk4 {
        h_s: f64,
    },
}

impl Setting {
    fn name(&self) -> String {
        match self {
            Setting::Bs32 { rtol } => format!("bs32 {rtol:.0e}"),
            Setting::Bs32Tol {
                rtol,
                atol,
                h_max_s,
            } => format!("bs32 {rtol:.0e}/{atol:.0e}/{h_max_s:.0e}"),
            Setting::Rk4 { h_s } => format!("rk4 {} ms", h_s * 1e3),
        }
    }

    fn params(&self) -> HydraulicParams {
        let mut p = HydraulicConfig::default().resolve("convergence").unwrap();
        match *self {
            Setting::Bs32 { rtol } => {
                p.integrator = IntegratorKind::Bs32Adaptive;
                p.rtol = rtol;
                p.atol = rtol / 100.0;
            }
            Setting::Bs32Tol {
                rtol,
                atol,
                h_max_s,
            } => {
                p.integrator = IntegratorKind::Bs32Adaptive;
                p.rtol = rtol;
                p.atol = atol;
                p.step_max_s = h_max_s;
            }
            Setting::Rk4 { h_s } => {
                p.integrator = IntegratorKind::Rk4Fixed;
                p.substep_max_s = h_s;
            }
        }
        p
    }
}

/// The settings of the study, the finest fixed step last (the reference).
const SETTINGS: [Setting; 7] = [
    Setting::Bs32 { rtol: 1e-3 },
    Setting::Bs32 { rtol: 1e-4 },
    Setting::Bs32 { rtol: 1e-5 },
    Setting::Bs32 { rtol: 1e-6 },
    Setting::Rk4 { h_s: 5e-4 },
    Setting::Rk4 { h_s: 1e-4 },
    Setting::Rk4 { h_s: 2e-5 },
];

/// A command series with its name.
struct Command {
    name: String,
    rows: Vec<CommandRow>,
}

fn synthetic(seed: u64) -> Command {
    let spec = format!(
        r#"{{"duration_s": 500, "dt_s": 0.0125,
            "pitch_rad": {{"mean": {}, "noise": {{"std": {}, "f_lo_hz": 0.05, "f_hi_hz": 0.2, "seed": {seed}}}}},
            "m_a_nm": {{"mean": -20000, "noise": {{"std": 10000, "f_lo_hz": 0.05, "f_hi_hz": 0.5, "seed": {}}}}}}}"#,
        12.5f64.to_radians(),
        2.0f64.to_radians(),
        1000 + seed
    );
    let s = SynthSpec::load(&spec).unwrap().generate();
    let rows = (0..s.time_s.len())
        .map(|k| CommandRow {
            t_s: s.time_s[k],
            beta_cmd_rad: s.pitch_rad[k],
            m_a_nm: s.m_a_nm[BLADE][k],
        })
        .collect();
    Command {
        name: format!("seed {seed}"),
        rows,
    }
}

fn fixture() -> Command {
    let p =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/hydraulic/cmd_500s.csv.gz");
    Command {
        name: "fixture".into(),
        rows: read_commands(&p).unwrap(),
    }
}

/// `BlPitchC3` (deg) against `Time` (s) of an OpenFAST-layout text output (channel names on
/// line 7, units on line 8), with a constant M_A.
fn out_file(path: &str, m_a_nm: f64) -> Command {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let lines: Vec<&str> = text.lines().collect();
    let names: Vec<&str> = lines[6].split('\t').map(str::trim).collect();
    let col = |n: &str| {
        names
            .iter()
            .position(|c| *c == n)
            .unwrap_or_else(|| panic!("{path}: no channel {n}"))
    };
    let (ct, cb) = (col("Time"), col("BlPitchC3"));
    let rows = lines[8..]
        .iter()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split('\t').map(|x| x.trim().parse().unwrap()).collect();
            CommandRow {
                t_s: v[ct],
                beta_cmd_rad: v[cb].to_radians(),
                m_a_nm,
            }
        })
        .collect();
    Command {
        name: path.rsplit('/').nth(1).unwrap_or(path).to_string(),
        rows,
    }
}

fn faults(p: &HydraulicParams, preset: &str) -> FaultSet {
    if preset == "fault-free" {
        return FaultSet::default();
    }
    let e = FaultEntry {
        blade: BLADE as i64 + 1,
        kind: None,
        preset: Some(preset.to_string()),
        t_on_s: t_on_s(),
        t_off_s: None,
        friction_mps2: None,
        spool_m: None,
        k_u_m_per_v: None,
    };
    FaultSet::from_entries(&[e], &hydropitch::config::fault_limits(p)).unwrap()
}

/// One blade's run.
struct BladeRun {
    e_iebp_rad2s: f64,
    /// RMS of β − β_C over the window (rad).
    rms_err_rad: f64,
    /// β at every call (rad).
    beta_rad: Vec<f64>,
    /// The integrator's counters.
    stats: hydropitch::model::integrate::Stats,
    /// Per call: spool position (m), velocity (m/s), stuck, valve voltage (V), limit.
    spool: Vec<(f64, f64, bool, f64, i8, i8)>,
}

/// Blade 3 of `harness::track` over `cmds` with `faults`, its pitch moved by `eps_rad` at the
/// onset (a change of the state before it dies out in the fault-free loop):
/// the plant's segments (fault events and the window start on interval edges) for one blade.
fn run_blade(
    p: &HydraulicParams,
    faults: &FaultSet,
    cmds: &[CommandRow],
    eps_rad: f64,
) -> BladeRun {
    let c0 = cmds[0];
    let mut b = BladeState::at_rest(p, c0.beta_cmd_rad, c0.m_a_nm);
    let mut t = c0.t_s;
    let mut base = (t >= t_on_s()).then_some(0.0);
    let mut beta = Vec::with_capacity(cmds.len());
    beta.push(b.beta_rad);
    let mut spool = Vec::with_capacity(cmds.len());
    spool.push((
        b.x_vs_m,
        b.v_vs_mps,
        b.mode.spool_stuck,
        b.u_v,
        b.mode.spool_limit,
        b.mode.pi_limit,
    ));
    for w in cmds.windows(2) {
        let (held, next) = (w[0], w[1]);
        while t < next.t_s {
            let mut seg_end = faults.next_event_in(t, next.t_s).unwrap_or(next.t_s);
            if t_on_s() > t && t_on_s() < seg_end {
                seg_end = t_on_s();
            }
            let (cond, _) = faults.conditions_at(t);
            b.advance(p, seg_end - t, held.beta_cmd_rad, held.m_a_nm, &cond[BLADE]);
            t = seg_end;
            if base.is_none() && t >= t_on_s() {
                base = Some(b.sq_err_integral_rad2s);
                b.beta_rad += eps_rad;
                b.x_vs_m += EPS_X_M.with(|e| e.get());
            }
        }
        beta.push(b.beta_rad);
        spool.push((
            b.x_vs_m,
            b.v_vs_mps,
            b.mode.spool_stuck,
            b.u_v,
            b.mode.spool_limit,
            b.mode.pi_limit,
        ));
    }
    let e = b.sq_err_integral_rad2s - base.unwrap_or(0.0);
    let span = cmds.last().unwrap().t_s - t_on_s();
    BladeRun {
        e_iebp_rad2s: e,
        rms_err_rad: (e / span).sqrt(),
        beta_rad: beta,
        stats: b.stats,
        spool,
    }
}

/// The first run checked against `harness::track`'s blade 3.
fn self_check(cmds: &[CommandRow]) {
    let s = Setting::Bs32 { rtol: 1e-3 };
    let p = s.params();
    let f = faults(&p, "VEF-M3");
    let one = run_blade(&p, &f, cmds, 0.0).e_iebp_rad2s;
    let (_, e) = hydropitch::tools::harness::track(Box::new(p), f, Some(t_on_s()), cmds);
    assert_eq!(
        one.to_bits(),
        e[BLADE].to_bits(),
        "{one} against track's {}",
        e[BLADE]
    );
}

/// Run `jobs` on two threads, results in the order of the jobs.
fn parallel<J: Sync, R: Send>(jobs: &[J], f: impl Fn(&J) -> R + Sync) -> Vec<R> {
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut out: Vec<(usize, R)> = std::thread::scope(|s| {
        let hs: Vec<_> = (0..2)
            .map(|_| {
                s.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        if i >= jobs.len() {
                            break;
                        }
                        mine.push((i, f(&jobs[i])));
                    }
                    mine
                })
            })
            .collect();
        hs.into_iter().flat_map(|h| h.join().unwrap()).collect()
    });
    out.sort_by_key(|(i, _)| *i);
    out.into_iter().map(|(_, r)| r).collect()
}

struct Args {
    mode: String,
    seeds: Vec<u64>,
    presets: Vec<String>,
    eps: f64,
    eps_x: f64,
    out_files: Vec<String>,
    out_m_a_nm: f64,
    fixture: bool,
    settings: Vec<Setting>,
    /// Only this part of each command (s), re-timed to start at 0.
    window: Option<(f64, f64)>,
}

fn parse_seeds(s: &str) -> Vec<u64> {
    s.split(',')
        .flat_map(|part| match part.split_once('-') {
            Some((a, b)) => (a.parse().unwrap()..=b.parse().unwrap()).collect::<Vec<u64>>(),
            None => vec![part.parse().unwrap()],
        })
        .collect()
}

fn args() -> Args {
    let mut a = Args {
        mode: "sweep".into(),
        seeds: (1..=24).collect(),
        presets: Vec::new(),
        eps: 1e-12,
        eps_x: 0.0,
        out_files: Vec::new(),
        out_m_a_nm: -20_000.0,
        fixture: true,
        settings: SETTINGS.to_vec(),
        window: None,
    };
    let v: Vec<String> = std::env::args()
        .skip(1)
        .filter(|s| s != "--bench")
        .collect();
    let mut i = 0;
    while i < v.len() {
        let val = || v.get(i + 1).cloned().unwrap_or_default();
        match v[i].as_str() {
            "sweep" | "chaos" | "table" | "diff" | "ensemble" => a.mode = v[i].clone(),
            "--seeds" => {
                a.seeds = if val() == "none" {
                    Vec::new()
                } else {
                    parse_seeds(&val())
                };
                i += 1;
            }
            "--preset" => {
                a.presets.push(val());
                i += 1;
            }
            "--eps" => {
                a.eps = val().parse().unwrap();
                i += 1;
            }
            "--eps-x" => {
                a.eps_x = val().parse().unwrap();
                i += 1;
            }
            "--t-on" => {
                T_ON.set(val().parse().unwrap()).unwrap();
                i += 1;
            }
            "--window" => {
                let (a0, a1) = val()
                    .split_once(':')
                    .map(|(x, y)| (x.parse().unwrap(), y.parse().unwrap()))
                    .unwrap();
                a.window = Some((a0, a1));
                i += 1;
            }
            "--out-file" => {
                a.out_files.push(val());
                i += 1;
            }
            "--out-m-a-nm" => {
                a.out_m_a_nm = val().parse().unwrap();
                i += 1;
            }
            "--no-fixture" => a.fixture = false,
            "--settings" => {
                // e.g. "bs32:1e-3,rk4:2e-5"
                a.settings = val()
                    .split(',')
                    .map(|s| match s.split_once(':') {
                        Some(("bs32", r)) => match r.split_once(':') {
                            Some((r, t)) => {
                                let (t, h) = t.split_once(':').unwrap_or((t, "0.0125"));
                                Setting::Bs32Tol {
                                    rtol: r.parse().unwrap(),
                                    atol: t.parse().unwrap(),
                                    h_max_s: h.parse().unwrap(),
                                }
                            }
                            None => Setting::Bs32 {
                                rtol: r.parse().unwrap(),
                            },
                        },
                        Some(("rk4", h)) => Setting::Rk4 {
                            h_s: h.parse().unwrap(),
                        },
                        _ => panic!("setting {s}: bs32:RTOL or rk4:H_S"),
                    })
                    .collect();
                i += 1;
            }
            other => panic!("unknown argument {other}"),
        }
        i += 1;
    }
    a
}

fn commands(a: &Args) -> Vec<Command> {
    let mut c: Vec<Command> = Vec::new();
    if a.fixture {
        c.push(fixture());
    }
    c.extend(a.seeds.iter().map(|&s| synthetic(s)));
    c.extend(a.out_files.iter().map(|f| out_file(f, a.out_m_a_nm)));
    if let Some((t0, t1)) = a.window {
        for cmd in &mut c {
            cmd.rows
                .retain(|r| r.t_s >= t0 - 1e-9 && r.t_s <= t1 + 1e-9);
            for r in &mut cmd.rows {
                r.t_s -= t0;
            }
            cmd.name = format!("{} [{t0}, {t1}]", cmd.name);
        }
    }
    c
}

const ALL_PRESETS: [&str; 11] = [
    "fault-free",
    "VEF-M1",
    "VEF-M2",
    "VEF-M3",
    "VSL+",
    "VSL-",
    "VWV-M1",
    "VWV-M2",
    "VWV-M3",
    "VCS",
    "",
];

fn presets(a: &Args, default: &[&str]) -> Vec<String> {
    if a.presets.is_empty() {
        default
            .iter()
            .filter(|s| !s.is_empty())
            .map(|s| s.to_string())
            .collect()
    } else {
        a.presets.clone()
    }
}

/// Per command, per preset, per setting: e_IEBP and RMS error.
fn study(a: &Args, cmds: &[Command], presets: &[String]) -> Vec<Vec<Vec<BladeRun>>> {
    let mut jobs = Vec::new();
    for c in 0..cmds.len() {
        for pr in 0..presets.len() {
            for s in 0..a.settings.len() {
                jobs.push((c, pr, s));
            }
        }
    }
    // The slowest (finest fixed step) first, so that the two threads finish together.
    let cost = |s: &Setting| match s {
        Setting::Rk4 { h_s } => 1.0 / h_s,
        Setting::Bs32 { rtol } => 300.0 * rtol.powf(-1.0 / 3.0),
        Setting::Bs32Tol { atol, .. } => 300.0 * (100.0 * atol).powf(-1.0 / 3.0),
    };
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by(|&i, &j| cost(&a.settings[jobs[j].2]).total_cmp(&cost(&a.settings[jobs[i].2])));
    let sorted: Vec<(usize, usize, usize)> = order.iter().map(|&i| jobs[i]).collect();
    let runs = parallel(&sorted, |&(c, pr, s)| {
        let p = a.settings[s].params();
        let f = faults(&p, &presets[pr]);
        run_blade(&p, &f, &cmds[c].rows, 0.0)
    });
    let mut out: Vec<Vec<Vec<Option<BladeRun>>>> = (0..cmds.len())
        .map(|_| {
            (0..presets.len())
                .map(|_| (0..a.settings.len()).map(|_| None).collect())
                .collect()
        })
        .collect();
    for (&(c, pr, s), r) in sorted.iter().zip(runs) {
        out[c][pr][s] = Some(r);
    }
    out.into_iter()
        .map(|v| {
            v.into_iter()
                .map(|w| w.into_iter().map(Option::unwrap).collect())
                .collect()
        })
        .collect()
}

fn rel(x: f64, r: f64) -> f64 {
    (x - r) / r.abs().max(1e-300)
}

fn sweep(a: &Args) {
    let cmds = commands(a);
    let presets = presets(a, &["VEF-M3"]);
    let res = study(a, &cmds, &presets);
    let last = a.settings.len() - 1;
    for (pi, pr) in presets.iter().enumerate() {
        println!(
            "\n{pr} on blade 3 from {} s: e_IEBP of blade 3 (rad²·s) from the onset to the end",
            t_on_s()
        );
        print!("{:<10}", "command");
        for s in &a.settings {
            print!(" {:>11}", s.name());
        }
        println!(" {:>9}", "spread");
        let mut spread: Vec<(f64, usize)> = Vec::new();
        for (ci, c) in cmds.iter().enumerate() {
            let r = &res[ci][pi];
            let reference = r[last].e_iebp_rad2s;
            let (lo, hi) = r
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                    (lo.min(x.e_iebp_rad2s), hi.max(x.e_iebp_rad2s))
                });
            let sp = (hi - lo) / reference.abs().max(1e-300);
            spread.push((sp, ci));
            print!("{:<10}", c.name);
            for x in r {
                print!(" {:>11.6}", x.e_iebp_rad2s);
            }
            println!(" {:>8.2}%", 100.0 * sp);
        }
        spread.sort_by(|x, y| y.0.total_cmp(&x.0));
        println!(
            "worst (spread of the settings relative to {}):",
            a.settings[last].name()
        );
        for (sp, ci) in spread.iter().take(5) {
            println!("  {:<10} {:.2}%", cmds[*ci].name, 100.0 * sp);
        }
        // Each setting's largest deviation from the reference over the commands.
        println!(
            "largest |Δe_IEBP| / e_IEBP against {} over the commands:",
            a.settings[last].name()
        );
        for (si, s) in a.settings.iter().enumerate() {
            let w = (0..cmds.len())
                .map(|ci| rel(res[ci][pi][si].e_iebp_rad2s, res[ci][pi][last].e_iebp_rad2s).abs())
                .fold(0.0, f64::max);
            println!("  {:<12} {:.3}%", s.name(), 100.0 * w);
        }
    }
}

fn chaos(a: &Args) {
    let cmds = commands(a);
    let presets = presets(a, &["VEF-M3"]);
    let settings: Vec<Setting> = a.settings.clone();
    for pr in &presets {
        for c in &cmds {
            let jobs: Vec<(Setting, f64)> = settings
                .iter()
                .flat_map(|&s| [(s, 0.0), (s, a.eps), (s, -a.eps)])
                .collect();
            let ex = a.eps_x;
            let runs = parallel(&jobs, |&(s, eps)| {
                EPS_X_M.with(|e| e.set(if eps == 0.0 { 0.0 } else { ex * eps.signum() }));
                let p = s.params();
                let f = faults(&p, pr);
                run_blade(&p, &f, &c.rows, eps)
            });
            println!(
                "\n{pr}, {}: pitch moved by ±{:e} rad at the onset; e_IEBP (rad²·s) and the largest |Δβ| (rad) between the moved and the unmoved run by 50-s window",
                c.name, a.eps
            );
            for (k, s) in settings.iter().enumerate() {
                let (r0, rp, rm) = (&runs[3 * k], &runs[3 * k + 1], &runs[3 * k + 2]);
                println!(
                    "  {:<12} e_IEBP {:.6} / {:.6} / {:.6} (rel. {:+.2e}, {:+.2e})",
                    s.name(),
                    r0.e_iebp_rad2s,
                    rp.e_iebp_rad2s,
                    rm.e_iebp_rad2s,
                    rel(rp.e_iebp_rad2s, r0.e_iebp_rad2s),
                    rel(rm.e_iebp_rad2s, r0.e_iebp_rad2s)
                );
                let per = 4000; // 50 s of 12.5-ms calls
                let w: Vec<String> = r0
                    .beta_rad
                    .chunks(per)
                    .zip(rp.beta_rad.chunks(per))
                    .map(|(x, y)| {
                        let d = x
                            .iter()
                            .zip(y)
                            .map(|(a, b)| (a - b).abs())
                            .fold(0.0, f64::max);
                        format!("{d:.0e}")
                    })
                    .collect();
                println!("    |Δβ| by 50 s: {}", w.join(" "));
                let st = &r0.stats;
                println!(
                    "    steps {} rejected {} rhs {} events {} locate {} cap hits {} forced {}",
                    st.steps,
                    st.rejected,
                    st.rhs_evals,
                    st.events,
                    st.locate_iters,
                    st.event_cap_hits,
                    st.forced_min_steps
                );
            }
        }
    }
}

fn table(a: &Args) {
    let cmds = commands(a);
    let presets = presets(a, &ALL_PRESETS);
    let res = study(a, &cmds, &presets);
    let last = a.settings.len() - 1;
    println!(
        "\nEvery preset on blade 3 from {} s, {} commands ({}); reference {}",
        t_on_s(),
        cmds.len(),
        cmds.iter()
            .map(|c| c.name.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        a.settings[last].name()
    );
    println!("Per preset: mean e_IEBP (rad²·s) and RMS pitch error (deg) of the reference over the commands, then each setting's largest |Δe_IEBP|/e_IEBP over the commands");
    print!("{:<11} {:>11} {:>9}", "preset", "e_IEBP", "RMS deg");
    for s in &a.settings[..last] {
        print!(" {:>11}", s.name());
    }
    println!();
    for (pi, pr) in presets.iter().enumerate() {
        let n = cmds.len() as f64;
        let mean_e = (0..cmds.len())
            .map(|ci| res[ci][pi][last].e_iebp_rad2s)
            .sum::<f64>()
            / n;
        let mean_rms = (0..cmds.len())
            .map(|ci| res[ci][pi][last].rms_err_rad)
            .sum::<f64>()
            / n;
        print!("{:<11} {:>11.6} {:>9.4}", pr, mean_e, mean_rms.to_degrees());
        for si in 0..last {
            let w = (0..cmds.len())
                .map(|ci| rel(res[ci][pi][si].e_iebp_rad2s, res[ci][pi][last].e_iebp_rad2s).abs())
                .fold(0.0, f64::max);
            print!(" {:>10.3}%", 100.0 * w);
        }
        println!();
    }
    println!("\nPer preset: each setting's mean e_IEBP over the commands (rad²·s), and its relative difference from the reference's mean");
    print!("{:<11}", "preset");
    for s in &a.settings {
        print!(" {:>20}", s.name());
    }
    println!();
    for (pi, pr) in presets.iter().enumerate() {
        let n = cmds.len() as f64;
        let mean = |si: usize| {
            (0..cmds.len())
                .map(|ci| res[ci][pi][si].e_iebp_rad2s)
                .sum::<f64>()
                / n
        };
        print!("{:<11}", pr);
        for si in 0..a.settings.len() {
            print!(
                " {:>11.6} {:>+7.3}%",
                mean(si),
                100.0 * rel(mean(si), mean(last))
            );
        }
        println!();
    }
    println!("\nPer command and preset: e_IEBP (rad²·s) for each setting");
    for (ci, c) in cmds.iter().enumerate() {
        for (pi, pr) in presets.iter().enumerate() {
            print!("{:<10} {:<11}", c.name, pr);
            for r in &res[ci][pi] {
                print!(" {:>12.6e}", r.e_iebp_rad2s);
            }
            println!();
        }
    }
}

/// `diff`: the first two settings on each command, the calls around where their pitch first
/// differs by more than 1e-4 rad.
fn diff(a: &Args) {
    let cmds = commands(a);
    let presets = presets(a, &["VEF-M3"]);
    for pr in &presets {
        for c in &cmds {
            let jobs = [a.settings[0], a.settings[1]];
            let r = parallel(&jobs, |s| {
                let p = s.params();
                run_blade(&p, &faults(&p, pr), &c.rows, 0.0)
            });
            let k0 = (0..r[0].beta_rad.len())
                .find(|&k| (r[0].beta_rad[k] - r[1].beta_rad[k]).abs() > 1e-4);
            println!(
                "\n{pr}, {}: {} against {}, e_IEBP {:.6} / {:.6}",
                c.name,
                jobs[0].name(),
                jobs[1].name(),
                r[0].e_iebp_rad2s,
                r[1].e_iebp_rad2s
            );
            for (j, x) in r.iter().enumerate() {
                let big: Vec<usize> = (0..x.beta_rad.len())
                    .filter(|&k| {
                        (x.beta_rad[k] - c.rows[k.saturating_sub(1)].beta_cmd_rad).abs() > 0.05
                    })
                    .collect();
                if let (Some(f), Some(l)) = (big.first(), big.last()) {
                    println!(
                        "{}: |β − β_C| > 0.05 rad on {} calls, {} … {} s",
                        jobs[j].name(),
                        big.len(),
                        c.rows[*f].t_s,
                        c.rows[*l].t_s
                    );
                }
            }
            if let Ok(f) = std::env::var("DIFF_CSV") {
                use std::io::Write;
                let mut w = std::io::BufWriter::new(std::fs::File::create(f).unwrap());
                writeln!(w, "t,cmd,b0,b1,x0,x1,v0,v1,s0,s1,u0,u1").unwrap();
                for k in 0..c.rows.len() {
                    let (x0, v0, s0, u0, _, _) = r[0].spool[k];
                    let (x1, v1, s1, u1, _, _) = r[1].spool[k];
                    writeln!(
                        w,
                        "{},{},{},{},{},{},{},{},{},{},{},{}",
                        c.rows[k].t_s,
                        c.rows[k.saturating_sub(1)].beta_cmd_rad,
                        r[0].beta_rad[k],
                        r[1].beta_rad[k],
                        x0,
                        x1,
                        v0,
                        v1,
                        s0 as u8,
                        s1 as u8,
                        u0,
                        u1
                    )
                    .unwrap();
                }
            }
            let Some(k0) = k0 else { continue };
            let k1 = (0..=k0)
                .rev()
                .find(|&k| (r[0].beta_rad[k] - r[1].beta_rad[k]).abs() < 1e-7)
                .unwrap_or(0);
            println!(
                "first |Δβ| > 1e-4 rad at t = {} s; last < 1e-7 rad at {} s",
                c.rows[k0].t_s, c.rows[k1].t_s
            );
            for k in k1.saturating_sub(8)..(k0 + 8).min(c.rows.len()) {
                let (x0, v0, s0, u0, l0, q0) = r[0].spool[k];
                let (x1, v1, s1, u1, l1, q1) = r[1].spool[k];
                println!(
                    "{:>9.4} cmd {:>8.5} β {:>10.7} {:>10.7} x {:>+.6e} {:>+.6e} v {:>+.3e} {:>+.3e} stuck {} {} u {:>+8.4} {:>+8.4} lim {l0} {l1} pi {q0} {q1}",
                    c.rows[k].t_s, c.rows[k].beta_cmd_rad, r[0].beta_rad[k], r[1].beta_rad[k], x0, x1, v0, v1, s0 as u8, s1 as u8, u0, u1
                );
            }
        }
    }
}

/// `ensemble`: each setting with the spool position moved at the onset by k·ε_x,
/// k = −5 … 5 (`--eps-x`): e_IEBP for each, their mean and standard deviation.
fn ensemble(a: &Args) {
    let cmds = commands(a);
    let presets = presets(a, &["VEF-M3"]);
    let ks: Vec<i32> = (-5..=5).collect();
    for pr in &presets {
        for c in &cmds {
            println!("\n{pr}, {}: spool position moved at the onset by k·{:e} m, k = −5 … 5; e_IEBP (rad²·s)", c.name, a.eps_x);
            for s in &a.settings {
                let runs = parallel(&ks, |&k| {
                    EPS_X_M.with(|e| e.set(f64::from(k) * a.eps_x));
                    let p = s.params();
                    run_blade(&p, &faults(&p, pr), &c.rows, 0.0).e_iebp_rad2s
                });
                let n = runs.len() as f64;
                let mean = runs.iter().sum::<f64>() / n;
                let sd = (runs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
                let v: Vec<String> = runs.iter().map(|x| format!("{x:.4}")).collect();
                println!(
                    "  {:<14} mean {mean:.4} sd {sd:.4}: {}",
                    s.name(),
                    v.join(" ")
                );
            }
        }
    }
}

fn main() {
    let a = args();
    if a.mode != "chaos" {
        self_check(&fixture().rows[..16001]);
    }
    match a.mode.as_str() {
        "sweep" => sweep(&a),
        "chaos" => chaos(&a),
        "table" => table(&a),
        "diff" => diff(&a),
        "ensemble" => ensemble(&a),
        _ => unreachable!(),
    }
}
