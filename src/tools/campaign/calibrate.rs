//! `hydropitch calibrate`: the paper's way of choosing fault magnitudes (Cho et al. 2020 §4,
//! Figure 10). A sweep of each scalar fault magnitude (VEF friction, VWV gain, VSL position)
//! over a log-spaced range, per load case and seed, gives e_IEBP (eq 22) over a window after
//! TF; the calibrated presets `<KIND>-C<i>` are the magnitudes where the mean over load cases
//! and seeds reaches each target, found by Illinois regula falsi on (ln magnitude,
//! ln e_IEBP) inside the bracket the sweep gives, each refinement a new set of cases.
//!
//! Every evaluation is a set of ordinary campaign cases run by [`super::runner`] on the
//! built-in engine in `DIR/cases/<id>/`: parallel (`--jobs`) and resumable (finished cases are
//! skipped, so a rerun of the same command costs nothing and a stopped one continues). Owns no
//! physics: the cases are the DLL's own code path.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use super::abs;
use super::engine::{Engine, EngineKind};
use super::matrix::{FaultItem, Matrix, MatrixFile, Seeds};
use super::runner;
use crate::model::faults::FaultKind;

/// The paper's absolute severity targets for M1, M2, M3 (rad²·s; §4, Figure 10).
pub const PAPER_TARGETS_RAD2S: [f64; 3] = [0.006, 0.018, 0.03];
/// The paper's fault-free e_IEBP (rad²·s; Table 7).
pub const PAPER_FAULT_FREE_RAD2S: f64 = 0.001432;
/// The paper's targets over its fault-free value (0.006/0.001432 … rounded as in §4).
pub const PAPER_RATIOS: [f64; 3] = [4.2, 12.6, 21.0];

/// A bracketing root search's result.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Root {
    /// The best point found (smallest |g|).
    pub x: f64,
    pub g: f64,
    /// Function evaluations made by the search (the bracket's two not counted).
    pub evaluations: usize,
    /// The final bracket.
    pub bracket: (f64, f64),
    /// |g| ≤ tol_g or the bracket narrower than tol_x.
    pub converged: bool,
}

/// Illinois regula falsi for g(x) = 0 on a bracket `a`, `b` (points with their g, of opposite
/// signs or one of them zero). Stops when |g| ≤ `tol_g`, the bracket is narrower than `tol_x`
/// or after `max_eval` evaluations; `g` may fail (its error is returned).
pub fn illinois<E>(
    mut g: impl FnMut(f64) -> Result<f64, E>,
    a: (f64, f64),
    b: (f64, f64),
    tol_g: f64,
    tol_x: f64,
    max_eval: usize,
) -> Result<Root, E> {
    let ((mut a, mut ga), (mut b, mut gb)) = (a, b);
    let mut best = if ga.abs() <= gb.abs() {
        (a, ga)
    } else {
        (b, gb)
    };
    let mut n = 0;
    let done = |best: (f64, f64), a: f64, b: f64| best.1.abs() <= tol_g || (b - a).abs() <= tol_x;
    assert!(ga * gb <= 0.0, "illinois: no sign change on the bracket");
    while !done(best, a, b) && n < max_eval {
        let c = b - gb * (b - a) / (gb - ga);
        let gc = g(c)?;
        n += 1;
        if gc.abs() < best.1.abs() {
            best = (c, gc);
        }
        if gc * gb < 0.0 {
            (a, ga) = (b, gb);
        } else {
            // The retained end stays: halve its value (Illinois), so it cannot stall.
            ga *= 0.5;
        }
        (b, gb) = (c, gc);
    }
    Ok(Root {
        x: best.0,
        g: best.1,
        evaluations: n,
        bracket: (a.min(b), a.max(b)),
        converged: done(best, a, b),
    })
}

/// The config key of a kind's scalar magnitude, and +1 when a larger magnitude is the more
/// severe fault (friction, spool opening), −1 when a smaller one is (the voltage gain).
pub fn magnitude_key(kind: FaultKind) -> Option<(&'static str, f64)> {
    match kind {
        FaultKind::Vef => Some(("friction_mps2", 1.0)),
        FaultKind::Vwv => Some(("k_u_m_per_v", -1.0)),
        FaultKind::Vsl => Some(("spool_m", 1.0)),
        FaultKind::Vcs => None,
    }
}

/// One swept magnitude axis: `points` log-spaced magnitudes from `lo` to `hi`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    pub kind: FaultKind,
    pub lo: f64,
    pub hi: f64,
    pub points: usize,
}

impl Axis {
    /// The default ranges on the default actuator: VEF up to just below the solenoid's maximum
    /// drive (397.6 m/s²), VWV from a fifteenth of the healthy gain 0.002 m/V upwards (below it
    /// the blade barely moves and e_IEBP stops growing), VSL openings 0.1–5 mm.
    pub fn default_for(kind: FaultKind) -> Option<Axis> {
        let (lo, hi) = match kind {
            FaultKind::Vef => (10.0, 390.0),
            FaultKind::Vwv => (3.0e-5, 2.0e-3),
            FaultKind::Vsl => (1.0e-4, 5.0e-3),
            FaultKind::Vcs => return None,
        };
        Some(Axis {
            kind,
            lo,
            hi,
            points: 10,
        })
    }
    pub fn magnitudes(&self) -> Vec<f64> {
        let n = self.points.max(2);
        (0..n)
            .map(|i| {
                let t = i as f64 / (n - 1) as f64;
                round_sig((self.lo.ln() + t * (self.hi / self.lo).ln()).exp())
            })
            .collect()
    }
}

/// Four significant digits: every evaluated magnitude is exactly what its case id says.
pub fn round_sig(x: f64) -> f64 {
    format!("{x:.3e}").parse().unwrap_or(x)
}

/// Severity targets: absolute (rad²·s) or ratios to the model's own fault-free mean.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Targets {
    Absolute(Vec<f64>),
    Relative(Vec<f64>),
}

/// Everything a calibration needs.
#[derive(Clone, Debug)]
pub struct Options {
    /// Load cases, blade, base DLL config and built-in engine options (its `faults`,
    /// `seeds`, `t_fault_s` and `duration_s` are set here).
    pub base: MatrixFile,
    pub t_fault_s: f64,
    pub window_s: f64,
    pub seeds: Vec<u64>,
    /// Seeds not used in calibration on which the presets are re-run (empty: none).
    pub validate_seeds: Vec<u64>,
    pub axes: Vec<Axis>,
    pub targets: Targets,
    /// Stop refining when the mean is within this relative distance of its target.
    pub tol_rel: f64,
    /// At most this many refinement evaluations per target.
    pub max_eval: usize,
    pub jobs: usize,
}

/// e_IEBP of one case.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    pub load_case: usize,
    pub wind_mps: f64,
    pub seed: u64,
    pub e_iebp_rad2s: f64,
}

/// The samples of one magnitude (or of the fault-free runs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// `None`: fault-free.
    pub kind: Option<FaultKind>,
    pub magnitude: f64,
    pub samples: Vec<Sample>,
}

impl Point {
    /// Mean over load cases and seeds.
    pub fn mean(&self) -> f64 {
        self.samples.iter().map(|s| s.e_iebp_rad2s).sum::<f64>() / self.samples.len() as f64
    }
    /// Per load case (in order): (load case, wind, mean, min, max) over seeds.
    pub fn per_load_case(&self) -> Vec<(usize, f64, f64, f64, f64)> {
        let mut lcs: Vec<usize> = self.samples.iter().map(|s| s.load_case).collect();
        lcs.dedup();
        lcs.iter()
            .map(|&lc| {
                let v: Vec<&Sample> = self.samples.iter().filter(|s| s.load_case == lc).collect();
                let e = v.iter().map(|s| s.e_iebp_rad2s);
                let mean = e.clone().sum::<f64>() / v.len() as f64;
                let min = e.clone().fold(f64::INFINITY, f64::min);
                let max = e.fold(f64::NEG_INFINITY, f64::max);
                (lc, v[0].wind_mps, mean, min, max)
            })
            .collect()
    }
}

/// One calibrated preset.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Preset {
    pub name: String,
    pub kind: FaultKind,
    pub magnitude: f64,
    pub target_rad2s: f64,
    /// Mean e_IEBP at `magnitude` on the calibration seeds.
    pub mean_rad2s: f64,
    pub root: Root,
    /// Mean on the validation seeds and its relative deviation from the target.
    pub validation_mean_rad2s: Option<f64>,
    pub validation_rel_err: Option<f64>,
}

/// A target the sweep does not bracket for a kind.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Unbracketed {
    pub kind: FaultKind,
    pub target_rad2s: f64,
    pub sweep_min_rad2s: f64,
    pub sweep_max_rad2s: f64,
}

/// `DIR/calibration.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    pub command: String,
    pub t_fault_s: f64,
    pub window_s: f64,
    pub blade: i64,
    pub seeds: Vec<u64>,
    pub validate_seeds: Vec<u64>,
    pub targets: Targets,
    pub targets_rad2s: Vec<f64>,
    pub fault_free: Point,
    pub sweep: Vec<Point>,
    /// Every refinement evaluation, in order.
    pub refinements: Vec<Point>,
    pub presets: Vec<Preset>,
    pub unbracketed: Vec<Unbracketed>,
}

/// Runs sets of cases in one campaign folder.
pub struct Study<'a> {
    pub opts: &'a Options,
    pub out: PathBuf,
    engine: Box<dyn Engine>,
}

impl<'a> Study<'a> {
    pub fn new(opts: &'a Options, out: &Path) -> Result<Study<'a>, String> {
        let engine =
            runner::engine_for(EngineKind::Builtin, &opts.base).map_err(|e| e.to_string())?;
        Ok(Study {
            opts,
            out: abs(out),
            engine,
        })
    }

    fn name(kind: Option<FaultKind>, magnitude: f64) -> String {
        match kind {
            None => "none".into(),
            Some(k) => format!("{}_{magnitude}", k.name()),
        }
    }

    /// The matrix of these magnitudes on every load case and these seeds.
    pub fn matrix(
        &self,
        items: &[(Option<FaultKind>, f64)],
        seeds: &[u64],
    ) -> Result<Matrix, String> {
        let mut spec = self.opts.base.clone();
        spec.t_fault_s = self.opts.t_fault_s;
        spec.duration_s = self.opts.t_fault_s + self.opts.window_s;
        spec.seeds = Seeds::List(seeds.to_vec());
        spec.builtin_dt_out_s = spec.builtin_dt_out_s.or(Some(0.5));
        spec.faults = items
            .iter()
            .map(|&(kind, mag)| match kind {
                None => Ok(FaultItem::Name("none".into())),
                Some(k) => {
                    let (key, _) = magnitude_key(k)
                        .ok_or_else(|| format!("{} has no scalar magnitude", k.name()))?;
                    let mut o = serde_json::Map::new();
                    o.insert("name".into(), Study::name(kind, mag).into());
                    o.insert("kind".into(), k.name().into());
                    o.insert(key.into(), mag.into());
                    Ok(FaultItem::One(o))
                }
            })
            .collect::<Result<_, String>>()?;
        let text = serde_json::to_string(&spec).expect("matrix serialises");
        Matrix::from_json(&text, &self.out.join("(calibration matrix)")).map_err(|e| e.to_string())
    }

    /// Run (or find finished) every case of these magnitudes × load cases × seeds.
    pub fn evaluate(
        &self,
        items: &[(Option<FaultKind>, f64)],
        seeds: &[u64],
    ) -> Result<Vec<Point>, String> {
        let m = self.matrix(items, seeds)?;
        let r = runner::run_all(self.engine.as_ref(), &m.cases, &self.out, self.opts.jobs);
        if !r.failed.is_empty() {
            let ids: Vec<&str> = r.failed.iter().map(|f| f.0.as_str()).collect();
            return Err(format!(
                "{} case(s) failed: {} (rerun the command to retry them)",
                ids.len(),
                ids.join(", ")
            ));
        }
        let mut points: Vec<Point> = items
            .iter()
            .map(|&(kind, magnitude)| Point {
                kind,
                magnitude,
                samples: vec![],
            })
            .collect();
        for c in &m.cases {
            let res = runner::finished(&self.out, c, self.engine.name())
                .ok_or_else(|| format!("case {}: not finished after its run", c.id))?;
            let e = res.metrics.e_iebp_rad2s[(c.blade - 1) as usize]
                .ok_or_else(|| format!("case {}: no e_IEBP", c.id))?;
            let i = items
                .iter()
                .position(|&(k, mag)| Study::name(k, mag) == c.fault)
                .ok_or_else(|| format!("case {}: fault {} not asked for", c.id, c.fault))?;
            points[i].samples.push(Sample {
                load_case: c.load_case,
                wind_mps: c.wind_mps,
                seed: c.seed,
                e_iebp_rad2s: e,
            });
        }
        Ok(points)
    }
}

/// The adjacent sweep points, in order of severity, between which the mean first reaches
/// `target` (the less severe one below it, the next at or above it).
pub fn bracket(points: &[&Point], kind: FaultKind, target: f64) -> Option<(usize, usize)> {
    let dir = magnitude_key(kind)?.1;
    let mut idx: Vec<usize> = (0..points.len()).collect();
    idx.sort_by(|&i, &j| (dir * points[i].magnitude).total_cmp(&(dir * points[j].magnitude)));
    idx.windows(2)
        .find(|w| points[w[0]].mean() < target && points[w[1]].mean() >= target)
        .map(|w| (w[0], w[1]))
}

/// The sweep, the calibration of every bracketed target and the validation.
pub fn calibrate(opts: &Options, out: &Path, command: &str) -> Result<Calibration, String> {
    let study = Study::new(opts, out)?;
    let mut items: Vec<(Option<FaultKind>, f64)> = vec![(None, 0.0)];
    for a in &opts.axes {
        items.extend(a.magnitudes().into_iter().map(|m| (Some(a.kind), m)));
    }
    let mut points = study.evaluate(&items, &opts.seeds)?;
    let fault_free = points.remove(0);
    let sweep = points;
    let targets_rad2s: Vec<f64> = match &opts.targets {
        Targets::Absolute(t) => t.clone(),
        Targets::Relative(r) => r.iter().map(|r| r * fault_free.mean()).collect(),
    };
    let mut presets = Vec::new();
    let mut unbracketed = Vec::new();
    let mut refinements = Vec::new();
    for a in &opts.axes {
        let pts: Vec<&Point> = sweep.iter().filter(|p| p.kind == Some(a.kind)).collect();
        for (ti, &target) in targets_rad2s.iter().enumerate() {
            let Some((i, j)) = bracket(&pts, a.kind, target) else {
                let means = pts.iter().map(|p| p.mean());
                unbracketed.push(Unbracketed {
                    kind: a.kind,
                    target_rad2s: target,
                    sweep_min_rad2s: means.clone().fold(f64::INFINITY, f64::min),
                    sweep_max_rad2s: means.fold(f64::NEG_INFINITY, f64::max),
                });
                continue;
            };
            let g = |p: &Point| (p.mean() / target).ln();
            let mut tried: Vec<Point> = vec![pts[i].clone(), pts[j].clone()];
            let root = illinois(
                |x| {
                    let m = round_sig(x.exp());
                    if let Some(p) = tried.iter().find(|p| p.magnitude == m) {
                        return Ok(g(p));
                    }
                    let p = study.evaluate(&[(Some(a.kind), m)], &opts.seeds)?.remove(0);
                    let v = g(&p);
                    refinements.push(p.clone());
                    tried.push(p);
                    Ok::<f64, String>(v)
                },
                (pts[i].magnitude.ln(), g(pts[i])),
                (pts[j].magnitude.ln(), g(pts[j])),
                (1.0 + opts.tol_rel).ln(),
                1e-4,
                opts.max_eval,
            )?;
            let m = round_sig(root.x.exp());
            let p = tried
                .iter()
                .find(|p| p.magnitude == m)
                .expect("the best point was evaluated");
            presets.push(Preset {
                name: format!("{}-C{}", a.kind.name(), ti + 1),
                kind: a.kind,
                magnitude: m,
                target_rad2s: target,
                mean_rad2s: p.mean(),
                root,
                validation_mean_rad2s: None,
                validation_rel_err: None,
            });
        }
    }
    if !opts.validate_seeds.is_empty() && !presets.is_empty() {
        let items: Vec<_> = presets
            .iter()
            .map(|p| (Some(p.kind), p.magnitude))
            .collect();
        let v = study.evaluate(&items, &opts.validate_seeds)?;
        for (p, v) in presets.iter_mut().zip(v) {
            p.validation_mean_rad2s = Some(v.mean());
            p.validation_rel_err = Some(v.mean() / p.target_rad2s - 1.0);
        }
    }
    Ok(Calibration {
        command: command.to_string(),
        t_fault_s: opts.t_fault_s,
        window_s: opts.window_s,
        blade: opts.base.blade,
        seeds: opts.seeds.clone(),
        validate_seeds: opts.validate_seeds.clone(),
        targets: opts.targets.clone(),
        targets_rad2s,
        fault_free,
        sweep,
        refinements,
        presets,
        unbracketed,
    })
}

impl Calibration {
    /// `fault_presets.json`: a config file holding only the calibrated presets, to merge into
    /// (or pass as) the DLL config of the actuator they were calibrated on.
    pub fn fault_presets_json(&self) -> String {
        let list: Vec<serde_json::Value> = self
            .presets
            .iter()
            .map(|p| {
                let key = magnitude_key(p.kind)
                    .expect("calibrated kinds are scalar")
                    .0;
                let mut o = serde_json::Map::new();
                o.insert("name".into(), p.name.clone().into());
                o.insert("kind".into(), p.kind.name().into());
                o.insert(key.into(), p.magnitude.into());
                serde_json::Value::Object(o)
            })
            .collect();
        serde_json::to_string_pretty(&serde_json::json!({ "fault_presets": list }))
            .expect("serialises")
    }

    /// The library's table `src/model/faults/calibrated.rs`.
    pub fn rust_table(&self) -> String {
        let mut s = String::new();
        let targets: Vec<String> = self.targets_rad2s.iter().map(|t| format!("{t}")).collect();
        writeln!(s, "//! Calibrated fault presets: the magnitudes at which this model's mean e_IEBP (eq 22, blade {},", self.blade).unwrap();
        writeln!(s, "//! {} s after TF = {} s, over the load cases and seeds {:?} on the built-in engine) reaches", self.window_s, self.t_fault_s, self.seeds).unwrap();
        writeln!(s, "//! the severity targets {} rad²·s (Cho et al. 2020 §4, Figure 10). Data only, no logic.", targets.join(", ")).unwrap();
        writeln!(s, "//!").unwrap();
        writeln!(
            s,
            "//! GENERATED by `hydropitch calibrate` — do not edit. Regenerate with:"
        )
        .unwrap();
        writeln!(s, "//! `{}`", self.command).unwrap();
        writeln!(
            s,
            "//! (docs/design/faults.md §4: provenance, and the validation on other seeds)."
        )
        .unwrap();
        writeln!(s).unwrap();
        writeln!(s, "use super::FaultKind;").unwrap();
        writeln!(s).unwrap();
        writeln!(s, "/// (name, kind, magnitude: friction in m/s² for VEF, voltage gain in m/V for VWV, spool").unwrap();
        writeln!(s, "/// position in m for VSL).").unwrap();
        writeln!(s, "pub const CALIBRATED: &[(&str, FaultKind, f64)] = &[").unwrap();
        for p in &self.presets {
            let kind = match p.kind {
                FaultKind::Vef => "Vef",
                FaultKind::Vwv => "Vwv",
                FaultKind::Vsl => "Vsl",
                FaultKind::Vcs => "Vcs",
            };
            writeln!(
                s,
                "    (\"{}\", FaultKind::{kind}, {:e}),",
                p.name, p.magnitude
            )
            .unwrap();
        }
        writeln!(s, "];").unwrap();
        s
    }

    /// `sweep.csv`: one row per case of the sweep and the refinements.
    pub fn csv(&self) -> String {
        let mut s = String::from("stage,kind,magnitude,load_case,wind_mps,seed,e_iebp\n");
        let stages = [
            ("fault-free", std::slice::from_ref(&self.fault_free)),
            ("sweep", &self.sweep[..]),
            ("refine", &self.refinements[..]),
        ];
        for (stage, pts) in stages {
            for p in pts {
                for x in &p.samples {
                    writeln!(
                        s,
                        "{stage},{},{},{},{},{},{}",
                        p.kind.map(|k| k.name()).unwrap_or("none"),
                        p.magnitude,
                        x.load_case,
                        x.wind_mps,
                        x.seed,
                        x.e_iebp_rad2s
                    )
                    .unwrap();
                }
            }
        }
        s
    }

    /// The report printed and written as `calibration.md`.
    pub fn report(&self) -> String {
        let mut s = String::new();
        writeln!(
            s,
            "# Fault-magnitude calibration\n\nCommand: `{}`\n",
            self.command
        )
        .unwrap();
        writeln!(
            s,
            "e_IEBP (eq 22) of blade {} from TF = {} s over {} s; calibration seeds {:?}, validation seeds {:?}; fault-free mean {:.6} rad²·s (paper: {PAPER_FAULT_FREE_RAD2S}).\n",
            self.blade, self.t_fault_s, self.window_s, self.seeds, self.validate_seeds, self.fault_free.mean()
        )
        .unwrap();
        writeln!(s, "| preset | magnitude | target (rad²·s) | mean, calibration seeds | evaluations | mean, validation seeds | deviation |").unwrap();
        writeln!(s, "|---|---|---|---|---|---|---|").unwrap();
        for p in &self.presets {
            let unit = match p.kind {
                FaultKind::Vef => "m/s²",
                FaultKind::Vwv => "m/V",
                _ => "m",
            };
            writeln!(
                s,
                "| {} | {} {unit} | {} | {:.6} | {}{} | {} | {} |",
                p.name,
                p.magnitude,
                p.target_rad2s,
                p.mean_rad2s,
                p.root.evaluations,
                if p.root.converged {
                    ""
                } else {
                    " (not converged)"
                },
                p.validation_mean_rad2s
                    .map(|v| format!("{v:.6}"))
                    .unwrap_or("-".into()),
                p.validation_rel_err
                    .map(|v| format!("{:+.1} %", 100.0 * v))
                    .unwrap_or("-".into()),
            )
            .unwrap();
        }
        for u in &self.unbracketed {
            writeln!(
                s,
                "\n{} target {} rad²·s: not bracketed by the sweep (its means span {:.3e}–{:.3e}); widen its --range.",
                u.kind.name(), u.target_rad2s, u.sweep_min_rad2s, u.sweep_max_rad2s
            )
            .unwrap();
        }
        s
    }

    /// Figure 10 as the paper draws it, one panel per kind: mean e_IEBP over seeds against
    /// the magnitude, one curve per load case with the range over seeds as bars, the mean over
    /// load cases in black, the targets and the fault-free mean as horizontal lines, the
    /// calibrated presets as circles. Log–log.
    pub fn figure(&self, path: &Path) -> Result<(), crate::tools::plot::PlotError> {
        use crate::tools::plot::{legend, PlotError, COLOURS};
        let err = |e: &dyn std::fmt::Display| PlotError {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let kinds: Vec<FaultKind> = {
            let mut k: Vec<FaultKind> = self.sweep.iter().filter_map(|p| p.kind).collect();
            k.dedup();
            k
        };
        let root =
            SVGBackend::new(path, (900, 420 * kinds.len().max(1) as u32 + 40)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let root = root
            .titled(
                &format!(
                    "e_IEBP vs fault magnitude ({} s after TF = {} s), cf. Figure 10",
                    self.window_s, self.t_fault_s
                ),
                ("sans-serif", 20),
            )
            .map_err(|e| err(&e))?;
        let areas = root.split_evenly((kinds.len().max(1), 1));
        for (area, &kind) in areas.iter().zip(&kinds) {
            let mut pts: Vec<&Point> = self
                .sweep
                .iter()
                .chain(&self.refinements)
                .filter(|p| p.kind == Some(kind))
                .collect();
            pts.sort_by(|a, b| a.magnitude.total_cmp(&b.magnitude));
            let sweep_only: Vec<&Point> = pts
                .iter()
                .copied()
                .filter(|p| self.sweep.contains(*p))
                .collect();
            let pos = |v: f64| v.is_finite() && v > 0.0;
            let ys = pts
                .iter()
                .flat_map(|p| p.samples.iter().map(|s| s.e_iebp_rad2s))
                .chain(self.targets_rad2s.iter().copied())
                .chain([self.fault_free.mean()])
                .filter(|&v| pos(v));
            let (y0, y1) = ys.fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
            let (x0, x1) = (
                pts.first().map(|p| p.magnitude).unwrap_or(1.0),
                pts.last().map(|p| p.magnitude).unwrap_or(10.0),
            );
            let (key, _) = magnitude_key(kind).expect("scalar kind");
            let mut chart = ChartBuilder::on(area)
                .margin(10)
                .caption(kind.name(), ("sans-serif", 18))
                .x_label_area_size(40)
                .y_label_area_size(80)
                .build_cartesian_2d(
                    (x0 / 1.1..x1 * 1.1).log_scale(),
                    (y0 / 2.0..y1 * 2.0).log_scale(),
                )
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_desc(key)
                .y_desc("e_IEBP (rad^2 s)")
                .max_light_lines(2)
                .x_labels(8)
                .x_label_formatter(&|v| format!("{v:.2e}"))
                .y_label_formatter(&|v| format!("{v:.0e}"))
                .draw()
                .map_err(|e| err(&e))?;
            // One curve per load case (sweep points), bars over seeds.
            let lcs: Vec<(usize, f64)> = sweep_only
                .first()
                .map(|p| p.per_load_case().iter().map(|r| (r.0, r.1)).collect())
                .unwrap_or_default();
            for (li, &(lc, wind)) in lcs.iter().enumerate() {
                let c = COLOURS[li % COLOURS.len()];
                let rows: Vec<(f64, f64, f64, f64)> = sweep_only
                    .iter()
                    .filter_map(|p| {
                        p.per_load_case()
                            .into_iter()
                            .find(|r| r.0 == lc)
                            .map(|r| (p.magnitude, r.2, r.3, r.4))
                    })
                    .filter(|r| pos(r.1))
                    .collect();
                chart
                    .draw_series(LineSeries::new(
                        rows.iter().map(|r| (r.0, r.1)),
                        c.stroke_width(2),
                    ))
                    .map_err(|e| err(&e))?
                    .label(format!("LC{lc} ({wind} m/s)"))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                    });
                chart
                    .draw_series(
                        rows.iter().filter(|r| pos(r.2)).map(|r| {
                            PathElement::new(vec![(r.0, r.2), (r.0, r.3)], c.stroke_width(1))
                        }),
                    )
                    .map_err(|e| err(&e))?;
            }
            // The mean over load cases and seeds, every evaluated point.
            chart
                .draw_series(LineSeries::new(
                    pts.iter()
                        .map(|p| (p.magnitude, p.mean()))
                        .filter(|p| pos(p.1)),
                    BLACK.stroke_width(3),
                ))
                .map_err(|e| err(&e))?
                .label("mean over load cases")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(3))
                });
            let red = RGBColor(200, 0, 0);
            for (i, &t) in self.targets_rad2s.iter().enumerate() {
                let s = chart
                    .draw_series(LineSeries::new(
                        [(x0 / 1.1, t), (x1 * 1.1, t)],
                        red.stroke_width(1),
                    ))
                    .map_err(|e| err(&e))?;
                if i == 0 {
                    s.label("targets").legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], red.stroke_width(1))
                    });
                }
            }
            let grey = RGBColor(150, 150, 150);
            let ff = self.fault_free.mean();
            if pos(ff) {
                chart
                    .draw_series(LineSeries::new(
                        [(x0 / 1.1, ff), (x1 * 1.1, ff)],
                        grey.stroke_width(1),
                    ))
                    .map_err(|e| err(&e))?
                    .label("fault-free mean")
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], grey.stroke_width(1))
                    });
            }
            chart
                .draw_series(
                    self.presets
                        .iter()
                        .filter(|p| p.kind == kind && pos(p.mean_rad2s))
                        .map(|p| Circle::new((p.magnitude, p.mean_rad2s), 5, BLACK.filled())),
                )
                .map_err(|e| err(&e))?
                .label("calibrated presets")
                .legend(|(x, y)| Circle::new((x + 9, y), 4, BLACK.filled()));
            legend(&mut chart).map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))?;
        Ok(())
    }
}

/// `hydropitch calibrate`.
#[derive(clap::Args, Debug, Clone)]
pub struct CalibrateArgs {
    /// The study folder: `cases/<id>/` per case, calibration.json, calibration.md, sweep.csv,
    /// fault_presets.json, fig10-calibration.svg.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// A campaign matrix whose load cases, blade, base config and built-in engine options are
    /// used (default: the paper's four load cases of Table 6, blade 3); its faults, seeds,
    /// t_fault_s and duration_s are replaced by this command's.
    #[arg(long, value_name = "F.json")]
    pub matrix: Option<PathBuf>,
    /// Fault kinds to sweep (those with a scalar magnitude: VEF, VWV, VSL).
    #[arg(long, value_delimiter = ',', default_value = "VEF,VWV")]
    pub kinds: Vec<String>,
    /// A kind's magnitude range, `KIND=LO:HI` (repeatable; defaults VEF=10:390, VWV=3e-5:2e-3,
    /// VSL=1e-4:5e-3).
    #[arg(long = "range", value_name = "KIND=LO:HI")]
    pub ranges: Vec<String>,
    /// Log-spaced magnitudes per kind in the sweep.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(2..))]
    pub points: u32,
    /// Calibration seeds.
    #[arg(long, value_delimiter = ',', default_value = "1,2,3")]
    pub seeds: Vec<u64>,
    /// Seeds not used in calibration on which the presets are re-run (`none`: skip).
    #[arg(long, value_delimiter = ',', default_value = "4,5")]
    pub validate_seeds: Vec<String>,
    /// Fault time TF (s): onset and start of the e_IEBP window.
    #[arg(long, default_value_t = 100.0)]
    pub t_fault_s: f64,
    /// Length of the e_IEBP window after TF (s); each case runs TF + window.
    #[arg(long, default_value_t = 400.0)]
    pub window_s: f64,
    /// Targets for C1, C2, …: absolute e_IEBP (rad²·s; default the paper's 0.006, 0.018,
    /// 0.03) or, with --relative, ratios to the model's fault-free mean (default 4.2, 12.6, 21).
    #[arg(long, value_delimiter = ',')]
    pub targets: Vec<f64>,
    /// Read --targets as ratios to this model's own fault-free mean e_IEBP.
    #[arg(long)]
    pub relative: bool,
    /// Refine until the mean is within this relative distance of its target.
    #[arg(long, default_value_t = 0.02)]
    pub tol: f64,
    /// At most this many refinement evaluations per target.
    #[arg(long, default_value_t = 12)]
    pub max_eval: usize,
    /// Worker threads (default: all cores).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub jobs: Option<u32>,
    /// Also write the presets as the library's Rust table (src/model/faults/calibrated.rs).
    #[arg(long, value_name = "FILE.rs")]
    pub write_table: Option<PathBuf>,
}

fn kind_of(s: &str) -> Result<FaultKind, String> {
    let k: FaultKind = serde_json::from_value(serde_json::Value::String(s.trim().to_string()))
        .map_err(|_| format!("`{s}`: not a fault kind (VEF, VWV, VSL)"))?;
    if magnitude_key(k).is_none() {
        return Err(format!("`{s}`: has no scalar magnitude to sweep"));
    }
    Ok(k)
}

/// The options of a command line (`base` from the matrix file when given).
pub fn options(a: &CalibrateArgs) -> Result<Options, String> {
    let base = match &a.matrix {
        Some(p) => Matrix::load(p).map_err(|e| e.to_string())?.spec,
        None => MatrixFile::default(),
    };
    let mut axes = Vec::new();
    for k in &a.kinds {
        let mut ax = Axis::default_for(kind_of(k)?).expect("scalar kind");
        ax.points = a.points as usize;
        axes.push(ax);
    }
    for r in &a.ranges {
        let bad = || format!("--range {r}: expected KIND=LO:HI with 0 < LO < HI");
        let (k, lh) = r.split_once('=').ok_or_else(bad)?;
        let (lo, hi) = lh.split_once(':').ok_or_else(bad)?;
        let (lo, hi): (f64, f64) = (
            lo.trim().parse().map_err(|_| bad())?,
            hi.trim().parse().map_err(|_| bad())?,
        );
        if !(lo > 0.0 && hi > lo && hi.is_finite()) {
            return Err(bad());
        }
        let kind = kind_of(k)?;
        let ax = axes
            .iter_mut()
            .find(|x| x.kind == kind)
            .ok_or_else(|| format!("--range {r}: {} is not in --kinds", kind.name()))?;
        (ax.lo, ax.hi) = (lo, hi);
    }
    let validate_seeds = if a.validate_seeds.iter().any(|s| s == "none") {
        vec![]
    } else {
        a.validate_seeds
            .iter()
            .map(|s| {
                s.trim()
                    .parse::<u64>()
                    .map_err(|_| format!("--validate-seeds: `{s}` is not a seed"))
            })
            .collect::<Result<Vec<_>, _>>()?
    };
    if let Some(s) = validate_seeds.iter().find(|s| a.seeds.contains(s)) {
        return Err(format!(
            "--validate-seeds: seed {s} is also a calibration seed"
        ));
    }
    if !(a.t_fault_s.is_finite()
        && a.t_fault_s >= 0.0
        && a.window_s.is_finite()
        && a.window_s > 0.0)
    {
        return Err("--t-fault-s must be >= 0 and --window-s > 0".into());
    }
    let targets = match (a.relative, a.targets.is_empty()) {
        (false, true) => Targets::Absolute(PAPER_TARGETS_RAD2S.to_vec()),
        (false, false) => Targets::Absolute(a.targets.clone()),
        (true, true) => Targets::Relative(PAPER_RATIOS.to_vec()),
        (true, false) => Targets::Relative(a.targets.clone()),
    };
    let t = match &targets {
        Targets::Absolute(t) | Targets::Relative(t) => t,
    };
    if t.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        return Err("--targets must be finite and > 0".into());
    }
    if !(a.tol > 0.0 && a.tol < 1.0) {
        return Err("--tol must lie in (0, 1)".into());
    }
    Ok(Options {
        base,
        t_fault_s: a.t_fault_s,
        window_s: a.window_s,
        seeds: a.seeds.clone(),
        validate_seeds,
        axes,
        targets,
        tol_rel: a.tol,
        max_eval: a.max_eval,
        jobs: a.jobs.map(|j| j as usize).unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        }),
    })
}

fn write(path: &Path, text: &str) -> Result<(), String> {
    runner::write_atomic(path, text).map_err(|e| e.to_string())
}

/// Run the command: exit 0 when every target was calibrated, 1 when a case failed or a target
/// was not bracketed, 2 for bad input.
pub fn run(a: CalibrateArgs) -> ExitCode {
    let opts = match options(&a) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let command = format!(
        "hydropitch {}",
        std::env::args().skip(1).collect::<Vec<_>>().join(" ")
    );
    let r = (|| -> Result<Calibration, String> {
        std::fs::create_dir_all(&a.out)
            .map_err(|e| format!("cannot create '{}': {e}", a.out.display()))?;
        let c = calibrate(&opts, &a.out, &command)?;
        write(
            &a.out.join("calibration.json"),
            &serde_json::to_string_pretty(&c).expect("serialises"),
        )?;
        write(&a.out.join("calibration.md"), &c.report())?;
        write(&a.out.join("sweep.csv"), &c.csv())?;
        write(&a.out.join("fault_presets.json"), &c.fault_presets_json())?;
        c.figure(&a.out.join("fig10-calibration.svg"))
            .map_err(|e| e.to_string())?;
        if let Some(t) = &a.write_table {
            write(t, &c.rust_table())?;
        }
        Ok(c)
    })();
    match r {
        Ok(c) => {
            print!("{}", c.report());
            println!(
                "written: {} (calibration.json, calibration.md, sweep.csv, fault_presets.json, fig10-calibration.svg){}",
                a.out.display(),
                a.write_table
                    .as_ref()
                    .map(|t| format!(", {}", t.display()))
                    .unwrap_or_default()
            );
            if c.unbracketed.is_empty() {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn illinois_finds_the_root_of_a_monotone_function() {
        // x³ − 2 on [0, 3]: root 2^(1/3).
        let mut calls = 0;
        let r = illinois(
            |x: f64| {
                calls += 1;
                Ok::<f64, ()>(x.powi(3) - 2.0)
            },
            (0.0, -2.0),
            (3.0, 25.0),
            1e-12,
            1e-14,
            100,
        )
        .unwrap();
        assert!(r.converged);
        assert!((r.x - 2f64.cbrt()).abs() < 1e-10, "{r:?}");
        assert_eq!(r.evaluations, calls);
        // Illinois converges superlinearly; plain regula falsi needs far more here.
        assert!(calls < 20, "{calls}");
        // A decreasing function (like e_IEBP against the VWV gain) works the same.
        let r = illinois(
            |x: f64| Ok::<f64, ()>((-x).exp() - 0.5),
            (0.0, 0.5),
            (5.0, (-5f64).exp() - 0.5),
            1e-12,
            1e-14,
            100,
        )
        .unwrap();
        assert!((r.x - 2f64.ln()).abs() < 1e-10, "{r:?}");
        assert!(r.bracket.0 <= r.x && r.x <= r.bracket.1);
    }

    /// One load case, one seed, 60 s after the fault: e_IEBP grows with the friction, the
    /// sweep brackets a target between its ends, the search lands on it, and a rerun in the
    /// same folder reuses every finished case.
    #[test]
    fn a_tiny_calibration_is_monotone_and_brackets_its_root() {
        let base = Matrix::from_json(
            r#"{"load_cases": [{"wind_mps": 17}], "builtin_dt_out_s": 1}"#,
            Path::new("m.json"),
        )
        .unwrap()
        .spec;
        let axis = Axis {
            kind: FaultKind::Vef,
            lo: 20.0,
            hi: 300.0,
            points: 4,
        };
        let mut opts = Options {
            base,
            t_fault_s: 20.0,
            window_s: 60.0,
            seeds: vec![1],
            validate_seeds: vec![],
            axes: vec![axis],
            targets: Targets::Absolute(vec![]),
            tol_rel: 0.05,
            max_eval: 12,
            jobs: 2,
        };
        let out = std::env::temp_dir().join(format!("hp-calibrate-{}", std::process::id()));
        let study = Study::new(&opts, &out).unwrap();
        let items: Vec<_> = axis
            .magnitudes()
            .into_iter()
            .map(|m| (Some(FaultKind::Vef), m))
            .collect();
        let means: Vec<f64> = study
            .evaluate(&items, &[1])
            .unwrap()
            .iter()
            .map(|p| p.mean())
            .collect();
        assert!(
            means.windows(2).all(|w| w[0] < w[1]),
            "not monotone: {means:?}"
        );
        let target = (means[0] * means[3]).sqrt();
        opts.targets = Targets::Absolute(vec![target]);
        let c = calibrate(&opts, &out, "test").unwrap();
        assert!(c.unbracketed.is_empty());
        let p = &c.presets[0];
        assert_eq!(p.name, "VEF-C1");
        assert!(p.root.converged, "{p:?}");
        assert!((p.mean_rad2s / target - 1.0).abs() <= 0.05, "{p:?}");
        let (lo, hi) = (p.root.bracket.0.exp(), p.root.bracket.1.exp());
        assert!(
            lo * 0.999 <= p.magnitude && p.magnitude <= hi * 1.001,
            "{p:?}"
        );
        // The sweep's cases were reused: the sweep holds the same means.
        let again: Vec<f64> = c.sweep.iter().map(|p| p.mean()).collect();
        assert_eq!(again, means);
        // The presets file is a config the DLL accepts, with the preset usable by name.
        let mut cfg: serde_json::Value = serde_json::from_str(&c.fault_presets_json()).unwrap();
        cfg["faults"] = serde_json::json!([{"blade": 3, "preset": "VEF-C1", "t_on_s": 20}]);
        let r = crate::config::Config::from_json(&cfg.to_string(), Path::new("p.json"))
            .unwrap()
            .resolve(Path::new("p.json"))
            .unwrap();
        assert_eq!(r.faults.faults.len(), 1);
        let _ = std::fs::remove_dir_all(&out);
    }

    #[test]
    fn illinois_stops_at_its_budget_and_says_so() {
        let r = illinois(
            |x: f64| Ok::<f64, ()>(x - 0.3),
            (0.0, -0.3),
            (1.0, 0.7),
            0.0,
            0.0,
            1,
        )
        .unwrap();
        // Linear: one secant step lands on the root exactly.
        assert!((r.x - 0.3).abs() < 1e-15);
        let r = illinois(
            |x: f64| Ok::<f64, ()>(x.powi(9) - 0.5),
            (0.0, -0.5),
            (1.0, 0.5),
            1e-15,
            0.0,
            2,
        )
        .unwrap();
        assert_eq!(r.evaluations, 2);
        assert!(!r.converged);
    }

    #[test]
    fn sweep_magnitudes_are_log_spaced_and_rounded() {
        let a = Axis {
            kind: FaultKind::Vwv,
            lo: 1e-4,
            hi: 1e-2,
            points: 3,
        };
        assert_eq!(a.magnitudes(), vec![1e-4, 1e-3, 1e-2]);
        assert_eq!(round_sig(123.456_78), 123.5);
    }
}
