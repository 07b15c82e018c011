//! The campaign's results: `summary.csv` (one row per finished case), `summary_by_fault.csv`
//! (per load case and fault, mean and spread over seeds), `summary.md` (both, readable) and the
//! figures. Only checked cases enter; unfinished or failed ones are listed, never guessed.
//!
//! Metrics (Cho et al. 2020 §4.2–4.3): e_IEBP of the faulty blade from TF (eq 22); NRMS, the
//! RMS after TF divided by the fault-free case of the same load case and seed (eq 23); the
//! blade-root imbalance of eq 24, (mean over blades of the fault-free RMS − RMS of the faulty
//! blade) / that mean, per root-moment axis, when the engine gives blade-root moments; the
//! normalised expected maximum NEM = mean over seeds of the per-run maxima of |x| after TF,
//! divided by the same mean of the fault-free runs. Spread = sample standard deviation over
//! seeds (n − 1), empty for one seed.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use super::error::CampaignError;
use super::matrix::{fmt_num, Matrix};
use super::metrics::RESPONSE_CHANNELS;
use super::runner::{finished, write_atomic, CaseResult};

/// Channels whose NRMS is a column of `summary.csv` when any case has them, in this order:
/// the response channels before the blade-root moments (rotor, platform, tower base), whose
/// imbalance is eq 24's ([`ROOT_AXES`]) instead.
pub const NRMS_CHANNELS: &[&str] = RESPONSE_CHANNELS.split_at(9).0;

/// Blade-root axes of eq 24: channel stem and the paper's name.
pub const ROOT_AXES: &[(&str, &str)] = &[
    ("RootMzc", "torsion"),
    ("RootMyc", "flap"),
    ("RootMxc", "edge"),
];

/// A value as text: 6 significant digits, shortest form; empty for `None`.
pub fn num(x: Option<f64>) -> String {
    match x {
        Some(v) if v.is_finite() => {
            let r: f64 = format!("{v:.5e}").parse().expect("own format parses");
            format!("{r}")
        }
        _ => String::new(),
    }
}

/// A value for reading (`summary.md`): [`SIG_DIGITS`] significant digits, in exponent form
/// below 10⁻³ and from 10⁵ on (`4.466e-8`, `1.235e5`), whole numbers (counts, codes, seeds)
/// as they are; empty for `None`.
pub fn sig(x: Option<f64>) -> String {
    match x {
        Some(v) if v.is_finite() => {
            let a = v.abs();
            if v.fract() == 0.0 && a < 1e5 {
                format!("{v}")
            } else if !(1e-3..1e5).contains(&a) {
                format!("{v:.prec$e}", prec = SIG_DIGITS - 1)
            } else {
                // Digits after the point for SIG_DIGITS in all, from the rounded magnitude.
                let mag = a.log10().floor() as i32;
                let dec = (SIG_DIGITS as i32 - 1 - mag).max(0) as usize;
                let t = format!("{v:.dec$}");
                let r: f64 = t.parse().unwrap_or(v);
                if r.abs() >= 10f64.powi(mag + 1) && dec > 0 {
                    format!("{v:.prec$}", prec = dec - 1)
                } else {
                    t
                }
            }
        }
        _ => String::new(),
    }
}

/// Significant digits of the numbers in `summary.md`.
pub const SIG_DIGITS: usize = 4;

/// The sidecar of `summary.csv` with its column names, then their units (one row each, the
/// layout pCrunch and openfast-io users read: names then units; `-` for codes, counts and
/// ratios).
pub const UNITS_FILE: &str = "summary.units.csv";

/// One row of `summary.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub result: CaseResult,
    /// Column name → value, in column order.
    pub values: Vec<(String, Option<f64>)>,
}

impl Row {
    pub fn get(&self, col: &str) -> Option<f64> {
        self.values.iter().find(|v| v.0 == col).and_then(|v| v.1)
    }
}

/// Everything `collect` found.
#[derive(Debug)]
pub struct Summary {
    pub rows: Vec<Row>,
    /// Columns after the fixed ones (`case`, `load_case`, `wind_mps`, `turbulence`, `fault`,
    /// `blade`, `seed`).
    pub columns: Vec<String>,
    /// Cases of the matrix with no checked result.
    pub missing: Vec<String>,
    /// Faulty cases whose fault-free reference is missing (their normalised values are empty).
    pub no_reference: Vec<String>,
}

fn rms_of(r: &CaseResult, ch: &str) -> Option<f64> {
    r.metrics.rms.get(ch).copied()
}

/// Gather the checked results of the matrix's cases under `out` and form the metrics.
pub fn collect(m: &Matrix, out: &Path, engine: &str) -> Summary {
    let mut results = Vec::new();
    let mut missing = Vec::new();
    for c in &m.cases {
        match finished(out, c, engine) {
            Some(r) => results.push(r),
            None => missing.push(c.id.clone()),
        }
    }
    let has = |ch: &str| results.iter().any(|r| r.metrics.rms.contains_key(ch));
    let nrms: Vec<&str> = NRMS_CHANNELS.iter().copied().filter(|c| has(c)).collect();
    let axes: Vec<(&str, &str)> = ROOT_AXES
        .iter()
        .copied()
        .filter(|(s, _)| (1..=3).all(|b| has(&format!("{s}{b}"))))
        .collect();
    let maxima: Vec<&str> = RESPONSE_CHANNELS
        .iter()
        .copied()
        .filter(|c| nrms.contains(c))
        .collect();
    let mut columns = vec!["e_iebp".to_string()];
    columns.extend(nrms.iter().map(|c| format!("nrms_{c}")));
    columns.extend(axes.iter().map(|(s, _)| format!("bri_{s}")));
    columns.extend(nrms.iter().map(|c| format!("rms_{c}")));
    columns.extend(maxima.iter().map(|c| format!("max_{c}")));
    let detector = results.iter().any(|r| r.metrics.detection.is_some());
    if detector {
        columns.extend(DETECTION_COLUMNS.iter().map(|c| c.to_string()));
    }
    let mut rows = Vec::new();
    let mut no_reference = Vec::new();
    for r in &results {
        let c = &r.case;
        let reference = results.iter().find(|f| {
            f.case.is_fault_free() && f.case.load_case == c.load_case && f.case.seed == c.seed
        });
        if reference.is_none() && !c.is_fault_free() {
            no_reference.push(c.id.clone());
        }
        let b = (c.blade - 1) as usize;
        let mut v: Vec<(String, Option<f64>)> = vec![("e_iebp".into(), r.metrics.e_iebp_rad2s[b])];
        for ch in &nrms {
            let x = rms_of(r, ch);
            let f = reference.and_then(|f| rms_of(f, ch));
            v.push((
                format!("nrms_{ch}"),
                match (x, f) {
                    (Some(x), Some(f)) if f != 0.0 => Some(x / f),
                    _ => None,
                },
            ));
        }
        for (s, _) in &axes {
            let val = reference.and_then(|f| {
                let mean: f64 = (1..=3)
                    .map(|k| rms_of(f, &format!("{s}{k}")))
                    .sum::<Option<f64>>()?
                    / 3.0;
                let own = rms_of(r, &format!("{s}{}", c.blade))?;
                (mean != 0.0).then(|| (mean - own) / mean)
            });
            v.push((format!("bri_{s}"), val));
        }
        for ch in &nrms {
            v.push((format!("rms_{ch}"), rms_of(r, ch)));
        }
        for ch in &maxima {
            v.push((format!("max_{ch}"), r.metrics.max_abs.get(*ch).copied()));
        }
        if detector {
            v.extend(detection_values(r));
        }
        rows.push(Row {
            result: r.clone(),
            values: v,
        });
    }
    Summary {
        rows,
        columns,
        missing,
        no_reference,
    }
}

/// The detector's columns of `summary.csv` (docs/guide/campaigns.md, "Detection"), present when any
/// case's output has the detector channels. "Faulty blade" is the case's `blade`; the others
/// are the remaining two (all three for a fault-free case).
pub const DETECTION_COLUMNS: &[&str] = &[
    "det_alarm_s",
    "det_delay_s",
    "det_class",
    "det_est_xvs_m",
    "det_est_ku_mpv",
    "det_est_fc_mps2",
    "det_blades",
    "det_others_alarm_s",
    "det_others_class",
    "det_false_alarm",
    "det_max_stat",
];

/// Columns of [`DETECTION_COLUMNS`] averaged over seeds in `summary_by_fault.csv` (the others
/// are codes or times, not quantities to average).
const DETECTION_MEANS: &[&str] = &["det_delay_s", "det_false_alarm", "det_max_stat"];

/// A case's detector outcome as the values of [`DETECTION_COLUMNS`].
fn detection_values(r: &CaseResult) -> Vec<(String, Option<f64>)> {
    let c = &r.case;
    let col = |n: &str, v: Option<f64>| (n.to_string(), v);
    let Some(d) = &r.metrics.detection else {
        return DETECTION_COLUMNS.iter().map(|n| col(n, None)).collect();
    };
    let fb = (c.blade - 1) as usize;
    let faulty = (!c.is_fault_free()).then(|| &d[fb]);
    let others: Vec<&super::metrics::BladeDetection> = (0..3)
        .filter(|&b| faulty.is_none() || b != fb)
        .map(|b| &d[b])
        .collect();
    // Blades alarmed, as their numbers in ascending order read as one number (13 = 1 and 3).
    let blades = (0..3)
        .filter(|&b| d[b].alarm_s.is_some())
        .fold(0u32, |acc, b| acc * 10 + b as u32 + 1);
    // A false alarm: on a blade with no fault, or on a faulty blade before its fault started.
    let false_alarm = d.iter().any(|b| match (b.alarm_s, b.onset_s) {
        (Some(_), None) => true,
        (Some(a), Some(on)) => a < on,
        _ => false,
    });
    let others_alarm = others.iter().filter_map(|b| b.alarm_s).reduce(f64::min);
    let others_class = others.iter().fold(0u32, |acc, b| acc | b.class);
    let max_stat = d.iter().map(|b| b.max_stat_healthy).fold(0.0, f64::max);
    let f = faulty;
    vec![
        col("det_alarm_s", f.and_then(|b| b.alarm_s)),
        col(
            "det_delay_s",
            f.and_then(|b| Some(b.alarm_s? - b.onset_s.unwrap_or(c.t_fault_s))),
        ),
        col("det_class", f.map(|b| b.class as f64)),
        col("det_est_xvs_m", f.map(|b| b.est_xvs_m)),
        col("det_est_ku_mpv", f.map(|b| b.est_ku_m_per_v)),
        col("det_est_fc_mps2", f.map(|b| b.est_fc_mps2)),
        col("det_blades", Some(blades as f64)),
        col("det_others_alarm_s", others_alarm),
        col("det_others_class", Some(others_class as f64)),
        col("det_false_alarm", Some(u32::from(false_alarm) as f64)),
        col("det_max_stat", Some(max_stat)),
    ]
}

fn mean_std(x: &[f64]) -> MeanStd {
    if x.is_empty() {
        return (None, None);
    }
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    if x.len() < 2 {
        return (Some(m), None);
    }
    let v = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0);
    (Some(m), Some(v.sqrt()))
}

/// (mean, sample standard deviation) over seeds; `None` where undefined.
pub type MeanStd = (Option<f64>, Option<f64>);

/// One row of `summary_by_fault.csv`: a load case and fault over its seeds.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    pub load_case: usize,
    pub wind_mps: f64,
    pub fault: String,
    pub seeds: usize,
    /// Column → (mean, std over seeds).
    pub values: Vec<(String, MeanStd)>,
}

impl Group {
    pub fn get(&self, col: &str) -> MeanStd {
        self.values
            .iter()
            .find(|v| v.0 == col)
            .map(|v| v.1)
            .unwrap_or((None, None))
    }
}

impl Summary {
    /// Per load case and fault (matrix order): mean and spread over seeds of e_IEBP, NRMS and
    /// eq 24, and the NEM of each channel with its spread (std of per-run maxima over the
    /// fault-free expected maximum).
    pub fn groups(&self) -> Vec<Group> {
        let mut keys: Vec<(usize, String)> = Vec::new();
        for r in &self.rows {
            let k = (r.result.case.load_case, r.result.case.fault.clone());
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
        let mut out = Vec::new();
        for (lc, fault) in keys {
            let rows: Vec<&Row> = self
                .rows
                .iter()
                .filter(|r| r.result.case.load_case == lc && r.result.case.fault == fault)
                .collect();
            let seeds: Vec<u64> = rows.iter().map(|r| r.result.case.seed).collect();
            let free: Vec<&Row> = self
                .rows
                .iter()
                .filter(|r| {
                    r.result.case.load_case == lc
                        && r.result.case.is_fault_free()
                        && seeds.contains(&r.result.case.seed)
                })
                .collect();
            let mut values = Vec::new();
            for col in &self.columns {
                if col.starts_with("rms_")
                    || col.starts_with("max_")
                    || (col.starts_with("det_") && !DETECTION_MEANS.contains(&col.as_str()))
                {
                    continue;
                }
                let xs: Vec<f64> = rows.iter().filter_map(|r| r.get(col)).collect();
                values.push((col.clone(), mean_std(&xs)));
            }
            for col in self.columns.iter().filter(|c| c.starts_with("max_")) {
                let ch = &col[4..];
                let xs: Vec<f64> = rows.iter().filter_map(|r| r.get(col)).collect();
                let fs: Vec<f64> = free.iter().filter_map(|r| r.get(col)).collect();
                let v = match (mean_std(&xs), mean_std(&fs).0) {
                    ((Some(m), s), Some(f)) if f != 0.0 && fs.len() == xs.len() => {
                        (Some(m / f), s.map(|s| s / f))
                    }
                    _ => (None, None),
                };
                values.push((format!("nem_{ch}"), v));
            }
            let first = rows[0];
            out.push(Group {
                load_case: lc,
                wind_mps: first.result.case.wind_mps,
                fault,
                seeds: rows.len(),
                values,
            });
        }
        out
    }

    pub fn csv(&self) -> String {
        let mut s = String::from("case,load_case,wind_mps,turbulence,fault,blade,seed");
        for c in &self.columns {
            s.push(',');
            s.push_str(c);
        }
        s.push('\n');
        for r in &self.rows {
            let c = &r.result.case;
            write!(
                s,
                "{},{},{},{},{},{},{}",
                c.id,
                c.load_case,
                fmt_num(c.wind_mps),
                c.turbulence.name(),
                c.fault,
                c.blade,
                c.seed
            )
            .unwrap();
            for (_, v) in &r.values {
                s.push(',');
                s.push_str(&num(*v));
            }
            s.push('\n');
        }
        s
    }

    /// [`UNITS_FILE`]: `summary.csv`'s header, then each column's unit.
    pub fn units_csv(&self) -> String {
        let mut names = String::from("case,load_case,wind_mps,turbulence,fault,blade,seed");
        let mut units = String::from("-,-,m/s,-,-,-,-");
        for c in &self.columns {
            names.push(',');
            names.push_str(c);
            units.push(',');
            units.push_str(&self.unit(c));
        }
        format!("{names}\n{units}\n")
    }

    /// The unit of a `summary.csv` column: e_IEBP rad^2-s; NRMS and BRI ratios `-`; `rms_` and
    /// `max_` those of the channel in the cases' files; the detector's from their names.
    pub fn unit(&self, col: &str) -> String {
        let channel_unit = |ch: &str| {
            self.rows
                .iter()
                .find_map(|r| {
                    r.result
                        .metrics
                        .units
                        .get(ch)
                        .filter(|u| !u.is_empty())
                        .cloned()
                })
                .unwrap_or_else(|| "-".into())
        };
        if col == "e_iebp" {
            return "rad^2-s".into();
        }
        if let Some(ch) = col
            .strip_prefix("rms_")
            .or_else(|| col.strip_prefix("max_"))
        {
            return channel_unit(ch);
        }
        match col {
            "det_alarm_s" | "det_delay_s" | "det_others_alarm_s" => "s",
            "det_est_xvs_m" => "m",
            "det_est_ku_mpv" => "m/V",
            "det_est_fc_mps2" => "m/s^2",
            _ => "-",
        }
        .into()
    }

    pub fn groups_csv(&self, groups: &[Group]) -> String {
        let mut s = String::from("load_case,wind_mps,fault,seeds");
        if let Some(g) = groups.first() {
            for (c, _) in &g.values {
                write!(s, ",{c}_mean,{c}_std").unwrap();
            }
        }
        s.push('\n');
        for g in groups {
            write!(
                s,
                "{},{},{},{}",
                g.load_case,
                fmt_num(g.wind_mps),
                g.fault,
                g.seeds
            )
            .unwrap();
            for (_, (m, sd)) in &g.values {
                write!(s, ",{},{}", num(*m), num(*sd)).unwrap();
            }
            s.push('\n');
        }
        s
    }

    pub fn markdown(&self, m: &Matrix, groups: &[Group]) -> String {
        let mut s = String::new();
        writeln!(s, "# Campaign summary\n").unwrap();
        writeln!(
            s,
            "Matrix `{}`: {} cases, {} finished and checked.\n",
            m.file.display(),
            m.cases.len(),
            self.rows.len()
        )
        .unwrap();
        writeln!(
            s,
            "e_iebp: eq 22 on the faulty blade from TF (rad²·s). nrms_X: RMS of X after TF over the \
             fault-free case of the same load case and seed (eq 23). bri_X: eq 24 for root moment X \
             (torsion RootMzc, flap RootMyc, edge RootMxc). nem_X: mean over seeds of the per-run \
             maxima of |X| after TF over the same for the fault-free runs. ± is the sample standard \
             deviation over seeds.\n"
        )
        .unwrap();
        if !self.missing.is_empty() {
            writeln!(
                s,
                "**Not finished ({}):** {}\n",
                self.missing.len(),
                self.missing.join(", ")
            )
            .unwrap();
        }
        if !self.no_reference.is_empty() {
            writeln!(
                s,
                "**No fault-free reference (normalised values empty):** {}\n",
                self.no_reference.join(", ")
            )
            .unwrap();
        }
        writeln!(s, "## By load case and fault\n").unwrap();
        if let Some(g) = groups.first() {
            write!(s, "| LC | wind (m/s) | fault | seeds |").unwrap();
            for (c, _) in &g.values {
                write!(s, " {c} |").unwrap();
            }
            write!(s, "\n|---|---|---|---|").unwrap();
            for _ in &g.values {
                write!(s, "---|").unwrap();
            }
            s.push('\n');
        }
        for g in groups {
            write!(
                s,
                "| {} | {} | {} | {} |",
                g.load_case,
                fmt_num(g.wind_mps),
                g.fault,
                g.seeds
            )
            .unwrap();
            for (_, (m, sd)) in &g.values {
                match (m, sd) {
                    (Some(_), Some(_)) => write!(s, " {} ± {} |", sig(*m), sig(*sd)).unwrap(),
                    _ => write!(s, " {} |", sig(*m)).unwrap(),
                }
            }
            s.push('\n');
        }
        if self.columns.iter().any(|c| c == "det_max_stat") {
            s.push_str(&self.detection_markdown());
        }
        writeln!(s, "\n## Cases\n").unwrap();
        write!(s, "| case | fault | seed |").unwrap();
        for c in &self.columns {
            write!(s, " {c} |").unwrap();
        }
        write!(s, "\n|---|---|---|").unwrap();
        for _ in &self.columns {
            write!(s, "---|").unwrap();
        }
        s.push('\n');
        for r in &self.rows {
            let c = &r.result.case;
            write!(s, "| {} | {} | {} |", c.id, c.fault, c.seed).unwrap();
            for (_, v) in &r.values {
                write!(s, " {} |", sig(*v)).unwrap();
            }
            s.push('\n');
        }
        s
    }

    /// The detector's tables (`summary.md`, "Detection"): per load case and fault the runs
    /// with the right blade and class and no false alarm, the delay range and the classes
    /// reported; the confusion of true and reported class on the faulty blade; fault-free
    /// hours, false alarms and the largest statistic.
    pub fn detection_markdown(&self) -> String {
        const CLASSES: [u32; 6] = [0, 1, 2, 4, 8, u32::MAX];
        let name = |c: u32| match c {
            u32::MAX => "mixed",
            c => crate::model::detect::FaultClassBits(c).name(),
        };
        let bucket = |c: u32| {
            if CLASSES[..5].contains(&c) {
                c
            } else {
                u32::MAX
            }
        };
        let mut s = String::new();
        writeln!(
            s,
            "\n## Detection\n\nright: the faulty blade alarmed with the injected class, no other \
             blade alarmed and no alarm before the onset. delay: alarm time − fault onset (s).\n"
        )
        .unwrap();
        writeln!(
            s,
            "| LC | wind (m/s) | fault | runs | right | delay min (s) | delay max (s) | classes reported | other blades alarmed |\n|---|---|---|---|---|---|---|---|---|"
        )
        .unwrap();
        let mut keys: Vec<(usize, String)> = Vec::new();
        for r in &self.rows {
            let k = (r.result.case.load_case, r.result.case.fault.clone());
            if !r.result.case.is_fault_free() && !keys.contains(&k) {
                keys.push(k);
            }
        }
        // confusion[true][reported], and runs with another blade alarmed, per true class.
        let mut confusion: BTreeMap<u32, ([usize; 6], usize, usize)> = BTreeMap::new();
        for (lc, fault) in &keys {
            let rows: Vec<&Row> = self
                .rows
                .iter()
                .filter(|r| r.result.case.load_case == *lc && r.result.case.fault == *fault)
                .collect();
            let mut right = 0;
            let mut delays = Vec::new();
            let mut reported: BTreeMap<&str, usize> = BTreeMap::new();
            let mut others = 0;
            for r in &rows {
                let Some(d) = &r.result.metrics.detection else {
                    continue;
                };
                let fb = (r.result.case.blade - 1) as usize;
                let truth = d[fb].true_class;
                let class = r.get("det_class").map_or(0, |c| c as u32);
                let other = r.get("det_others_alarm_s").is_some();
                let false_alarm = r.get("det_false_alarm") == Some(1.0);
                if class == truth && !other && !false_alarm && d[fb].alarm_s.is_some() {
                    right += 1;
                }
                if let Some(x) = r.get("det_delay_s") {
                    delays.push(x);
                }
                *reported.entry(name(bucket(class))).or_default() += 1;
                others += usize::from(other);
                let e = confusion.entry(truth).or_default();
                let i = CLASSES
                    .iter()
                    .position(|&c| c == bucket(class))
                    .unwrap_or(5);
                e.0[i] += 1;
                e.1 += usize::from(other);
                e.2 += 1;
            }
            let lo = delays.iter().copied().reduce(f64::min);
            let hi = delays.iter().copied().reduce(f64::max);
            let rep: Vec<String> = reported.iter().map(|(k, n)| format!("{k} ×{n}")).collect();
            writeln!(
                s,
                "| {lc} | {} | {fault} | {} | {right} | {} | {} | {} | {others} |",
                fmt_num(rows[0].result.case.wind_mps),
                rows.len(),
                sig(lo),
                sig(hi),
                rep.join(", ")
            )
            .unwrap();
        }
        if !confusion.is_empty() {
            writeln!(
                s,
                "\nConfusion (runs): injected class × class reported on the faulty blade.\n\n| injected | none | VEF | VSL | VWV | VCS | mixed | other blade alarmed | runs |\n|---|---|---|---|---|---|---|---|---|"
            )
            .unwrap();
            for (t, (n, other, runs)) in &confusion {
                write!(s, "| {} |", name(bucket(*t))).unwrap();
                for x in n {
                    write!(s, " {x} |").unwrap();
                }
                writeln!(s, " {other} | {runs} |").unwrap();
            }
        }
        let free: Vec<&Row> = self
            .rows
            .iter()
            .filter(|r| r.result.case.is_fault_free() && r.result.metrics.detection.is_some())
            .collect();
        if !free.is_empty() {
            let hours: f64 = free.iter().map(|r| r.result.case.duration_s).sum::<f64>() / 3600.0;
            let alarms = free
                .iter()
                .filter(|r| r.get("det_false_alarm") == Some(1.0))
                .count();
            let worst = free
                .iter()
                .filter_map(|r| Some((r.get("det_max_stat")?, &r.result.case.id)))
                .fold(
                    (0.0, None),
                    |acc, (x, id)| if x > acc.0 { (x, Some(id)) } else { acc },
                );
            writeln!(
                s,
                "\nFault-free: {} cases, {} simulated hours, {alarms} with a false alarm; largest \
                 DetStat (statistic / threshold) {}{}.",
                free.len(),
                sig(Some(hours)),
                sig(Some(worst.0)),
                worst.1.map_or(String::new(), |id| format!(" (case {id})"))
            )
            .unwrap();
        }
        s
    }

    /// Write the CSVs and the Markdown into `out` (each file atomically); the groups, for the
    /// figures (`figures::write_all`).
    pub fn write(&self, m: &Matrix, out: &Path) -> Result<Vec<Group>, CampaignError> {
        let groups = self.groups();
        write_atomic(&out.join("summary.csv"), &self.csv())?;
        write_atomic(&out.join(UNITS_FILE), &self.units_csv())?;
        write_atomic(&out.join("summary_by_fault.csv"), &self.groups_csv(&groups))?;
        write_atomic(&out.join("summary.md"), &self.markdown(m, &groups))?;
        let failures: String = self.missing.iter().map(|id| format!("{id}\n")).collect();
        let fpath = out.join("unfinished.txt");
        if failures.is_empty() {
            let _ = std::fs::remove_file(&fpath);
        } else {
            write_atomic(&fpath, &failures)?;
        }
        Ok(groups)
    }
}

/// Group rows by load case for figures: load case → (wind, groups in matrix order).
pub fn by_load_case(groups: &[Group]) -> BTreeMap<usize, (f64, Vec<&Group>)> {
    let mut m: BTreeMap<usize, (f64, Vec<&Group>)> = BTreeMap::new();
    for g in groups {
        m.entry(g.load_case)
            .or_insert((g.wind_mps, Vec::new()))
            .1
            .push(g);
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tools::campaign::metrics::CaseMetrics;
    use crate::tools::campaign::runner::{case_dir, RESULT_FILE};

    /// Records of finished cases with chosen statistics, as the runner would leave them.
    fn fake_results(
        out: &Path,
        m: &Matrix,
        f: impl Fn(&crate::tools::campaign::Case) -> CaseMetrics,
    ) {
        for c in &m.cases {
            let d = case_dir(out, c);
            std::fs::create_dir_all(&d).unwrap();
            std::fs::write(d.join("x.out"), "12345").unwrap();
            let r = CaseResult {
                case: c.clone(),
                engine: "test".into(),
                out_file: "x.out".into(),
                out_bytes: 5,
                metrics: f(c),
                wall_s: 0.0,
            };
            std::fs::write(d.join(RESULT_FILE), serde_json::to_string(&r).unwrap()).unwrap();
        }
    }

    #[test]
    fn summary_md_numbers_have_four_significant_digits() {
        let cases = [
            (4.46575e-8, "4.466e-8"),
            (1.064_97, "1.065"),
            (5027.3, "5027"),
            (16.1, "16.10"),
            (-0.000_812_3, "-8.123e-4"),
            (0.001, "0.001000"),
            (9.999_51, "10.00"),
            (123_456.0, "1.235e5"),
            (123_456.7, "1.235e5"),
            (13.0, "13"),
            (-2.0, "-2"),
        ];
        for (v, want) in cases {
            assert_eq!(sig(Some(v)), want, "{v}");
        }
        assert_eq!(sig(None), "");
        assert_eq!(sig(Some(f64::NAN)), "");
    }

    #[test]
    fn nrms_columns_are_the_response_channels_before_the_blade_root_moments() {
        let (nrms, root) = RESPONSE_CHANNELS.split_at(NRMS_CHANNELS.len());
        assert!(nrms.iter().all(|c| !c.starts_with("Root")), "{nrms:?}");
        assert!(root.iter().all(|c| c.starts_with("Root")), "{root:?}");
        assert_eq!(root.len(), 3 * ROOT_AXES.len());
    }

    #[test]
    fn eq23_eq24_and_expected_maxima_by_hand() {
        let m = Matrix::from_json(
            r#"{"load_cases": [{"wind_mps": 17}], "faults": ["none", "VSL-"], "seeds": [1, 2]}"#,
            Path::new("m.json"),
        )
        .unwrap();
        let out = std::env::temp_dir().join(format!("hp-summary-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        fake_results(&out, &m, |c| {
            let s = c.seed as f64;
            let faulty = !c.is_fault_free();
            let mut x = CaseMetrics {
                e_iebp_rad2s: [
                    Some(0.0),
                    Some(0.0),
                    Some(if faulty { 2.0 * s } else { 0.1 }),
                ],
                ..Default::default()
            };
            x.rms
                .insert("RotSpeed".into(), if faulty { 11.0 } else { 12.0 });
            x.rms.insert("GenPwr".into(), 5000.0);
            x.rms.insert(
                "RotThrust".into(),
                if faulty { 800.0 * s } else { 400.0 * s },
            );
            // Root flap moments: fault-free 10, 11, 12 (mean 11); faulty blade 3 at 33.
            for (b, v) in [(1, 10.0), (2, 11.0), (3, if faulty { 33.0 } else { 12.0 })] {
                x.rms.insert(format!("RootMyc{b}"), v);
            }
            for ch in ["RotSpeed", "GenPwr", "RotThrust"] {
                x.max_abs
                    .insert(ch.into(), if faulty { 3.0 * s } else { 1.0 + s });
            }
            x
        });
        let s = collect(&m, &out, "test");
        assert!(s.missing.is_empty());
        let row = |id: &str| s.rows.iter().find(|r| r.result.case.id == id).unwrap();
        let f1 = row("lc1-17mps-VSL--s1");
        assert_eq!(f1.get("nrms_RotSpeed"), Some(11.0 / 12.0));
        assert_eq!(f1.get("nrms_RotThrust"), Some(2.0));
        assert_eq!(f1.get("e_iebp"), Some(2.0));
        // eq 24: (11 - 33) / 11 = -2.
        assert_eq!(f1.get("bri_RootMyc"), Some(-2.0));
        assert_eq!(
            row("lc1-17mps-none-s2").get("bri_RootMyc"),
            Some((11.0 - 12.0) / 11.0)
        );
        // Only flap moments for all three blades: no torsion or edge column.
        assert!(!s.columns.iter().any(|c| c == "bri_RootMzc"));
        let g = s.groups();
        let v = g.iter().find(|g| g.fault == "VSL-").unwrap();
        // e_iebp over seeds 1, 2: 2 and 4 -> mean 3, sample std sqrt(2).
        assert_eq!(v.get("e_iebp"), (Some(3.0), Some(2f64.sqrt())));
        // NEM: mean of maxima 3, 6 -> 4.5 over fault-free mean of 2, 3 -> 2.5.
        let (nem, sd) = v.get("nem_RotSpeed");
        assert!((nem.unwrap() - 1.8).abs() < 1e-12);
        assert!((sd.unwrap() - 4.5f64.sqrt() / 2.5).abs() < 1e-12);
        // A missing fault-free case empties the normalised values of its seed, never guesses.
        std::fs::remove_file(
            case_dir(&out, m.case("lc1-17mps-none-s2").unwrap()).join(RESULT_FILE),
        )
        .unwrap();
        let s = collect(&m, &out, "test");
        assert_eq!(s.missing, ["lc1-17mps-none-s2"]);
        assert_eq!(s.no_reference, ["lc1-17mps-VSL--s2"]);
        let r2 = s
            .rows
            .iter()
            .find(|r| r.result.case.id == "lc1-17mps-VSL--s2")
            .unwrap();
        assert_eq!(r2.get("nrms_RotSpeed"), None);
        assert!(s.csv().lines().all(|l| !l.contains("NaN")));
        let _ = std::fs::remove_dir_all(&out);
    }

    #[test]
    fn detection_columns_and_tables_by_hand() {
        use crate::tools::campaign::metrics::BladeDetection;
        let m = Matrix::from_json(
            r#"{"load_cases": [{"wind_mps": 17}], "faults": ["none", "VSL-", "VCS"], "seeds": [1, 2],
                "duration_s": 1800}"#,
            Path::new("m.json"),
        )
        .unwrap();
        let out = std::env::temp_dir().join(format!("hp-summary-det-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        fake_results(&out, &m, |c| {
            let mut d = [BladeDetection {
                max_stat_healthy: 0.1 * c.seed as f64,
                ..Default::default()
            }; 3];
            match c.fault.as_str() {
                "VSL-" => {
                    d[2] = BladeDetection {
                        alarm_s: Some(100.05),
                        class: 2,
                        est_xvs_m: -0.005,
                        true_class: 2,
                        onset_s: Some(100.0),
                        ..d[2]
                    };
                }
                // Seed 2: VCS reported as VWV, and blade 1 alarms too.
                "VCS" => {
                    let class = if c.seed == 1 { 8 } else { 4 };
                    d[2] = BladeDetection {
                        alarm_s: Some(100.1),
                        class,
                        true_class: 8,
                        onset_s: Some(100.0),
                        ..d[2]
                    };
                    if c.seed == 2 {
                        d[0].alarm_s = Some(150.0);
                        d[0].class = 1;
                    }
                }
                _ => {}
            }
            CaseMetrics {
                e_iebp_rad2s: [Some(0.0); 3],
                detection: Some(d),
                ..Default::default()
            }
        });
        let s = collect(&m, &out, "test");
        let row = |id: &str| s.rows.iter().find(|r| r.result.case.id == id).unwrap();
        let v = row("lc1-17mps-VSL--s1");
        assert!((v.get("det_delay_s").unwrap() - 0.05).abs() < 1e-9);
        assert_eq!(v.get("det_class"), Some(2.0));
        assert_eq!(v.get("det_blades"), Some(3.0));
        assert_eq!(v.get("det_est_xvs_m"), Some(-0.005));
        assert_eq!(v.get("det_false_alarm"), Some(0.0));
        assert_eq!(v.get("det_others_alarm_s"), None);
        let w = row("lc1-17mps-VCS-s2");
        assert_eq!(w.get("det_blades"), Some(13.0));
        assert_eq!(w.get("det_others_class"), Some(1.0));
        assert_eq!(w.get("det_false_alarm"), Some(1.0));
        let f = row("lc1-17mps-none-s2");
        assert_eq!(f.get("det_alarm_s"), None);
        assert_eq!(f.get("det_max_stat"), Some(0.2));
        let md = s.detection_markdown();
        assert!(
            md.contains("| 1 | 17 | VSL- | 2 | 2 | 0.05000 | 0.05000 | VSL ×2 | 0 |"),
            "{md}"
        );
        assert!(
            md.contains("| 1 | 17 | VCS | 2 | 1 | 0.1000 | 0.1000 | VCS ×1, VWV ×1 | 1 |"),
            "{md}"
        );
        assert!(
            md.contains("| VCS | 0 | 0 | 0 | 1 | 1 | 0 | 1 | 2 |"),
            "{md}"
        );
        assert!(
            md.contains("Fault-free: 2 cases, 1 simulated hours, 0 with a false alarm; largest DetStat (statistic / threshold) 0.2000 (case lc1-17mps-none-s2)."),
            "{md}"
        );
        let _ = std::fs::remove_dir_all(&out);
    }
}
