//! The campaign matrix file and its expansion into cases.
//!
//! Every key is optional; the defaults are the paper's study (Cho et al. 2020 §4): the four load
//! cases of Table 6, fault-free plus every named preset on blade 3 from 100 s, six seeds, 1 h.
//! Faults are preset names (`"none"` = fault-free) or fault specs exactly as in the DLL's
//! config (`faults` entries; `blade` and `t_on_s` default to the matrix's `blade` and
//! `t_fault_s`), or a list of such specs for simultaneous faults. Unknown keys are rejected at
//! every level and every error names the matrix file and the key.

use std::fmt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::config::Config;
use crate::model::faults::{preset_names, FaultEntry, PRESETS};

/// IEC 61400-1 turbulence class of a load case (`none` = steady wind).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Turbulence {
    #[serde(rename = "none")]
    None,
    A,
    B,
    C,
}

impl Turbulence {
    pub fn name(self) -> &'static str {
        match self {
            Turbulence::None => "none",
            Turbulence::A => "A",
            Turbulence::B => "B",
            Turbulence::C => "C",
        }
    }
}

fn class_c() -> Turbulence {
    Turbulence::C
}

/// One load case as written in the matrix.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadCaseSpec {
    /// Mean hub-height wind speed (m/s).
    pub wind_mps: f64,
    /// Turbulence class (default `C`, as in Table 6).
    #[serde(default = "class_c")]
    pub turbulence: Turbulence,
    /// Significant wave height (m); default from Table 6 when `wind_mps` is one of its speeds.
    #[serde(default)]
    pub hs_m: Option<f64>,
    /// Peak spectral period (s); default from Table 6 likewise.
    #[serde(default)]
    pub tp_s: Option<f64>,
}

/// The paper's Table 6: wind speed (m/s), H_s (m), T_p (s); IEC class C turbulence.
pub const TABLE6: [(f64, f64, f64); 4] = [
    (11.2, 3.2, 10.0),
    (14.0, 3.62, 10.30),
    (17.0, 4.2, 10.50),
    (20.0, 4.8, 10.80),
];

fn table6() -> Vec<LoadCaseSpec> {
    TABLE6
        .iter()
        .map(|&(u, hs, tp)| LoadCaseSpec {
            wind_mps: u,
            turbulence: Turbulence::C,
            hs_m: Some(hs),
            tp_s: Some(tp),
        })
        .collect()
}

/// A fault item of the matrix: a name, one spec, or several simultaneous specs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum FaultItem {
    Name(String),
    One(serde_json::Map<String, serde_json::Value>),
    Many(Vec<serde_json::Map<String, serde_json::Value>>),
}

fn default_faults() -> Vec<FaultItem> {
    let mut v = vec![FaultItem::Name("none".into())];
    v.extend(PRESETS.iter().map(|p| FaultItem::Name(p.0.into())));
    v
}

/// Seeds: an explicit list, or a count N meaning 1..=N.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Seeds {
    Count(u64),
    List(Vec<u64>),
}

impl Seeds {
    pub fn list(&self) -> Vec<u64> {
        match self {
            Seeds::Count(n) => (1..=*n).collect(),
            Seeds::List(v) => v.clone(),
        }
    }
}

/// SLURM resource requests for `--slurm` (all optional).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SlurmConfig {
    pub partition: Option<String>,
    pub account: Option<String>,
    pub qos: Option<String>,
    /// Wall-time limit per case (minutes); default: 2 × the case's cost estimate + 5 min.
    pub time_min: Option<u64>,
    /// CPUs per array task (default 1: every case is one serial simulation).
    pub cpus_per_task: Option<u32>,
    /// Memory per array task (MB; default 1000).
    pub mem_mb: Option<u64>,
    /// At most this many array tasks at once (`--array=...%N`).
    pub max_parallel: Option<u32>,
    /// Extra `#SBATCH` lines, verbatim without the prefix (e.g. `"--constraint=intel"`).
    pub extra: Vec<String>,
}

/// Options of the OpenFAST engine.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OpenFastConfig {
    /// The OpenFAST executable (default: env `HYDROPITCH_OPENFAST`).
    pub executable: Option<PathBuf>,
    /// The template deck's primary input file (`.fst`).
    pub template_fst: Option<PathBuf>,
    /// Our library (default: `libhydropitch.so` beside the running `hydropitch`, or env
    /// `HYDROPITCH_LIBRARY`).
    pub library: Option<PathBuf>,
    /// Folder with one TurbSim `.bts` per turbulent case, named by [`bts_name`] (with
    /// `turbsim`: where the generated boxes go; default `<out>/wind/`).
    pub bts_dir: Option<PathBuf>,
    /// Generate the turbulent boxes with TurbSim from a template input file.
    pub turbsim: Option<TurbSimConfig>,
    /// Extra keyword values per input file: `{"ElastoDyn": {"BlPitch(1)": "12"}, "fst": {..}}`.
    /// Files are named by the `.fst` keyword that points to them without `File`
    /// (`ElastoDyn` = `EDFile`, `InflowWind`, `ServoDyn`, `HydroDyn`, `SeaState`, `AeroDyn`)
    /// or `fst` for the primary file.
    pub overrides: std::collections::BTreeMap<String, std::collections::BTreeMap<String, String>>,
    /// CPU seconds per simulated second, for `plan`'s estimate (default 3).
    pub cost_s_per_sim_s: Option<f64>,
    /// `OutFileFmt` written into every case's `.fst` (1 text, 2 binary, 3 both; OpenFAST's
    /// values); default: the template deck's own. The case's text `.out` is read when the
    /// deck writes one, else its `.outb`.
    pub out_file_fmt: Option<u8>,
}

/// `openfast.turbsim`: make each turbulent case's `.bts` with a TurbSim executable.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TurbSimConfig {
    /// The TurbSim executable (default: env `HYDROPITCH_TURBSIM`).
    pub executable: Option<PathBuf>,
    /// The template TurbSim input file (`.inp`, TurbSim v2 format); the per-box keys are set
    /// from the case (see `campaign::turbsim`).
    pub template_inp: Option<PathBuf>,
    /// Extra keyword values for the `.inp` (`{"NumGrid_Z": "11"}`), written as given; not the
    /// keys set per box.
    pub overrides: std::collections::BTreeMap<String, String>,
}

/// The matrix file as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MatrixFile {
    pub load_cases: Vec<LoadCaseSpec>,
    pub faults: Vec<FaultItem>,
    /// Faulty blade (1–3) for faults that do not name one.
    pub blade: i64,
    /// Fault time TF (s): onset of faults that do not give `t_on_s`, and start of every
    /// metric window (eqs 22–24).
    pub t_fault_s: f64,
    pub seeds: Seeds,
    pub duration_s: f64,
    /// Base DLL configuration for every case (the config file's keys except `faults`).
    pub config: serde_json::Map<String, serde_json::Value>,
    pub slurm: SlurmConfig,
    pub openfast: OpenFastConfig,
    /// Built-in engine: CPU seconds per simulated second, for `plan`'s estimate (default: the
    /// figure measured on the development machine, see docs/guide/campaigns.md).
    pub builtin_cost_s_per_sim_s: Option<f64>,
    /// Built-in engine: output interval of each case's `.out` (s, default 0.05; the metrics
    /// use these rows, e_IEBP the DLL's own integral over every step).
    pub builtin_dt_out_s: Option<f64>,
    /// Built-in engine: `"rigid"` (the one-DOF rotor on a fixed tower, default) or
    /// `"floating"` (the OC3-Hywind spar, each load case in its own sea state `hs_m`, `tp_s`).
    pub structure: crate::model::sim::floating::StructureKind,
    /// Layout of each case's output files, `"text"` (`.out`) or `"binary"` (`.outb`,
    /// OpenFAST's compressed binary; the default): the built-in engine's `<id>.outb` and the
    /// DLL's log of OpenFAST cases. `campaign --format` overrides it.
    pub output_format: Option<crate::output::outfile::OutFormat>,
}

impl Default for MatrixFile {
    fn default() -> Self {
        MatrixFile {
            load_cases: table6(),
            faults: default_faults(),
            blade: 3,
            t_fault_s: 100.0,
            seeds: Seeds::Count(6),
            duration_s: 3600.0,
            config: serde_json::Map::new(),
            slurm: SlurmConfig::default(),
            openfast: OpenFastConfig::default(),
            builtin_cost_s_per_sim_s: None,
            builtin_dt_out_s: None,
            structure: Default::default(),
            output_format: None,
        }
    }
}

/// One case of the campaign: everything an engine needs, and its identity for resuming.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Case {
    /// Unique, file-name safe: `lc3-17mps-VSL+-s1`.
    pub id: String,
    /// 1-based index of the load case in the matrix.
    pub load_case: usize,
    pub wind_mps: f64,
    pub turbulence: Turbulence,
    pub hs_m: Option<f64>,
    pub tp_s: Option<f64>,
    /// `none` or the fault's name as given (preset name, `name` key, or kind with magnitude).
    pub fault: String,
    /// The DLL fault entries of this case (empty when fault-free).
    pub faults: Vec<FaultEntry>,
    /// Blade whose e_IEBP is reported and whose root moments enter eq 24 (1–3).
    pub blade: i64,
    pub t_fault_s: f64,
    pub seed: u64,
    pub duration_s: f64,
    /// The DLL configuration of this case (base config + faults + e_IEBP window).
    pub config: serde_json::Value,
}

impl Case {
    pub fn is_fault_free(&self) -> bool {
        self.faults.is_empty()
    }
}

/// The validated matrix.
#[derive(Clone, Debug, PartialEq)]
pub struct Matrix {
    pub file: PathBuf,
    pub spec: MatrixFile,
    pub cases: Vec<Case>,
}

/// A matrix that cannot be used: names the file, the key and what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct MatrixError {
    pub file: PathBuf,
    pub key: String,
    pub message: String,
}

impl fmt::Display for MatrixError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.key.is_empty() {
            write!(f, "matrix '{}': {}", self.file.display(), self.message)
        } else {
            write!(
                f,
                "matrix '{}': key `{}`: {}",
                self.file.display(),
                self.key,
                self.message
            )
        }
    }
}

impl std::error::Error for MatrixError {}

/// The `.bts` file the OpenFAST engine expects for a turbulent case in `bts_dir`.
pub fn bts_name(c: &Case) -> String {
    format!(
        "{}mps_{}_s{}.bts",
        fmt_num(c.wind_mps),
        c.turbulence.name(),
        c.seed
    )
}

/// A number as short text (`17`, `11.2`).
pub fn fmt_num(x: f64) -> String {
    let s = format!("{x}");
    s
}

fn safe(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.' | '_') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

impl Matrix {
    /// Read and validate a matrix file.
    pub fn load(path: &Path) -> Result<Matrix, MatrixError> {
        let text = std::fs::read_to_string(path).map_err(|e| MatrixError {
            file: path.to_path_buf(),
            key: String::new(),
            message: format!("cannot read: {e}"),
        })?;
        Matrix::from_json(&text, path)
    }

    /// Parse and validate a matrix text; `file` is used in messages.
    pub fn from_json(text: &str, file: &Path) -> Result<Matrix, MatrixError> {
        let err = |key: &str, message: String| MatrixError {
            file: file.to_path_buf(),
            key: key.to_string(),
            message,
        };
        let value: serde_json::Value = serde_json::from_str(text).map_err(|e| {
            err(
                "",
                format!(
                    "malformed JSON at line {}, column {}: {e}",
                    e.line(),
                    e.column()
                ),
            )
        })?;
        let spec: MatrixFile = serde_path_to_error::deserialize(value).map_err(|e| {
            let key = e.path().to_string();
            err(&key, e.into_inner().to_string())
        })?;
        let cases = expand(&spec).map_err(|(k, m)| err(&k, m))?;
        Ok(Matrix {
            file: file.to_path_buf(),
            spec,
            cases,
        })
    }

    /// The case with this id.
    pub fn case(&self, id: &str) -> Option<&Case> {
        self.cases.iter().find(|c| c.id == id)
    }
}

type KeyErr = (String, String);

fn expand(m: &MatrixFile) -> Result<Vec<Case>, KeyErr> {
    if !(1..=3).contains(&m.blade) {
        return Err(("blade".into(), format!("{}: must be 1, 2 or 3", m.blade)));
    }
    if !m.duration_s.is_finite()
        || m.duration_s <= 0.0
        || m.duration_s > crate::tools::harness::simulate::MAX_DURATION_S
    {
        return Err((
            "duration_s".into(),
            format!(
                "{}: must be > 0 and at most {:e} s (a case's output is held in memory)",
                m.duration_s,
                crate::tools::harness::simulate::MAX_DURATION_S
            ),
        ));
    }
    if !m.t_fault_s.is_finite() || m.t_fault_s < 0.0 || m.t_fault_s >= m.duration_s {
        return Err((
            "t_fault_s".into(),
            format!(
                "{}: must be >= 0 and below duration_s = {} s (the metrics need time after the fault)",
                m.t_fault_s, m.duration_s
            ),
        ));
    }
    if m.load_cases.is_empty() {
        return Err(("load_cases".into(), "must not be empty".into()));
    }
    if m.faults.is_empty() {
        return Err(("faults".into(), "must not be empty".into()));
    }
    if m.config.contains_key("faults") {
        return Err((
            "config.faults".into(),
            "faults belong in the matrix's `faults` list, not in the base config".into(),
        ));
    }
    let seeds = m.seeds.list();
    if seeds.is_empty() {
        return Err(("seeds".into(), "must not be empty".into()));
    }
    for (i, s) in seeds.iter().enumerate() {
        if seeds[..i].contains(s) {
            return Err((format!("seeds[{i}]"), format!("{s}: repeated")));
        }
    }
    // Load cases.
    let mut lcs = Vec::new();
    for (i, lc) in m.load_cases.iter().enumerate() {
        let key = |k: &str| format!("load_cases[{i}].{k}");
        // The turbine operates between cut-in and cut-out (as `simulate` checks): a case at
        // 30 or 1000 m/s is no operating case (1000 m/s "finished" with 168 302 kW).
        let rp = crate::model::sim::RotorParams::NREL5MW;
        if !lc.wind_mps.is_finite() || lc.wind_mps < rp.cut_in_mps || lc.wind_mps > rp.cut_out_mps {
            return Err((
                key("wind_mps"),
                format!(
                    "{}: must be between the cut-in {} m/s and the cut-out {} m/s of the NREL 5-MW turbine",
                    lc.wind_mps, rp.cut_in_mps, rp.cut_out_mps
                ),
            ));
        }
        let row = TABLE6.iter().find(|r| (r.0 - lc.wind_mps).abs() < 1e-9);
        let hs = lc.hs_m.or(row.map(|r| r.1));
        let tp = lc.tp_s.or(row.map(|r| r.2));
        for (k, v) in [("hs_m", hs), ("tp_s", tp)] {
            if let Some(v) = v {
                if !v.is_finite() || v <= 0.0 {
                    return Err((key(k), format!("{v}: must be > 0")));
                }
            }
        }
        lcs.push((lc, hs, tp));
    }
    // Faults: names, checked against the DLL's own validation with the base config.
    let mut faults: Vec<(String, Vec<FaultEntry>)> = Vec::new();
    for (i, item) in m.faults.iter().enumerate() {
        let key = format!("faults[{i}]");
        let entry_from = |obj: &serde_json::Map<String, serde_json::Value>,
                          key: &str|
         -> Result<(Option<String>, FaultEntry), KeyErr> {
            let mut obj = obj.clone();
            let name = match obj.remove("name") {
                None => None,
                Some(serde_json::Value::String(s)) => Some(s),
                Some(v) => return Err((format!("{key}.name"), format!("{v}: must be a string"))),
            };
            obj.entry("blade").or_insert(m.blade.into());
            obj.entry("t_on_s").or_insert(m.t_fault_s.into());
            let e: FaultEntry = serde_path_to_error::deserialize(serde_json::Value::Object(obj))
                .map_err(|e| {
                    let p = e.path().to_string();
                    (format!("{key}.{p}"), e.into_inner().to_string())
                })?;
            Ok((name, e))
        };
        let (name, entries) = match item {
            FaultItem::Name(n) if n == "none" => ("none".to_string(), vec![]),
            FaultItem::Name(n) => {
                // Built-in presets (Table 7 and calibrated) and the base config's own.
                let custom: Vec<String> = m
                    .config
                    .get("fault_presets")
                    .and_then(|v| v.as_array())
                    .map(|a| {
                        a.iter()
                            .filter_map(|d| d.get("name")?.as_str().map(String::from))
                            .collect()
                    })
                    .unwrap_or_default();
                let mut names: Vec<&str> = preset_names();
                names.extend(custom.iter().map(String::as_str));
                if !names.contains(&n.as_str()) {
                    return Err((
                        key,
                        format!(
                            "\"{n}\": unknown fault; give `none`, a preset ({}) or a fault spec object with `kind` (VEF, VSL, VWV, VCS)",
                            names.join(", ")
                        ),
                    ));
                }
                (
                    n.clone(),
                    vec![FaultEntry {
                        blade: m.blade,
                        kind: None,
                        preset: Some(n.clone()),
                        t_on_s: m.t_fault_s,
                        t_off_s: None,
                        friction_mps2: None,
                        spool_m: None,
                        k_u_m_per_v: None,
                    }],
                )
            }
            FaultItem::One(obj) => {
                let (name, e) = entry_from(obj, &key)?;
                (name.unwrap_or_else(|| auto_name(&e)), vec![e])
            }
            FaultItem::Many(list) => {
                if list.is_empty() {
                    return Err((key, "an empty list of faults: use \"none\"".into()));
                }
                let mut names = Vec::new();
                let mut out = Vec::new();
                let mut given = None;
                for (j, obj) in list.iter().enumerate() {
                    let (n, e) = entry_from(obj, &format!("{key}[{j}]"))?;
                    if n.is_some() {
                        given = n;
                    }
                    names.push(auto_name(&e));
                    out.push(e);
                }
                (given.unwrap_or_else(|| names.join("+")), out)
            }
        };
        if faults.iter().any(|f| f.0 == name) {
            return Err((
                key,
                format!("\"{name}\": the same fault name appears twice"),
            ));
        }
        // The DLL's own validation, on the base config with these faults.
        let cfg = case_config(&m.config, &entries, m.t_fault_s, (1, 1));
        let parsed = Config::from_json(&cfg.to_string(), Path::new("(case config)"))
            .map_err(|e| ("config".to_string(), strip_file(&e.to_string())))?;
        parsed.resolve(Path::new("(case config)")).map_err(|e| {
            (
                key.clone(),
                format!("fault \"{name}\": {}", strip_file(&e.to_string())),
            )
        })?;
        for e in &entries {
            if e.t_on_s < m.t_fault_s {
                return Err((
                    format!("{key}.t_on_s"),
                    format!(
                        "{}: before t_fault_s = {} s, where the metric windows start",
                        e.t_on_s, m.t_fault_s
                    ),
                ));
            }
        }
        faults.push((name, entries));
    }
    let mut cases = Vec::new();
    for (li, (lc, hs, tp)) in lcs.iter().enumerate() {
        for (fname, entries) in &faults {
            for &seed in &seeds {
                let id = safe(&format!(
                    "lc{}-{}mps-{}-s{}",
                    li + 1,
                    fmt_num(lc.wind_mps),
                    fname,
                    seed
                ));
                let blade = entries.first().map(|e| e.blade).unwrap_or(m.blade);
                cases.push(Case {
                    id,
                    load_case: li + 1,
                    wind_mps: lc.wind_mps,
                    turbulence: lc.turbulence,
                    hs_m: *hs,
                    tp_s: *tp,
                    fault: fname.clone(),
                    faults: entries.clone(),
                    blade,
                    t_fault_s: m.t_fault_s,
                    seed,
                    duration_s: m.duration_s,
                    config: case_config(&m.config, entries, m.t_fault_s, (li + 1, seed)),
                });
            }
        }
    }
    for (i, c) in cases.iter().enumerate() {
        if cases[..i].iter().any(|d| d.id == c.id) {
            return Err((
                "load_cases".into(),
                format!(
                    "two cases share the id `{}`: load cases or fault names repeat",
                    c.id
                ),
            ));
        }
    }
    Ok(cases)
}

fn strip_file(s: &str) -> String {
    s.trim_start_matches("config file '(case config)': ")
        .to_string()
}

fn auto_name(e: &FaultEntry) -> String {
    if let Some(p) = &e.preset {
        return p.clone();
    }
    match e.kind {
        Some(k) => {
            let mag = e
                .friction_mps2
                .map(|v| format!("{v}"))
                .or(e.k_u_m_per_v.map(|v| format!("{v}")))
                .or(e.spool_m.map(|s| match s {
                    crate::model::faults::SpoolSpec::Position(x) => format!("{x}"),
                    crate::model::faults::SpoolSpec::Word(_) => "hold".into(),
                }));
            match mag {
                Some(m) => format!("{}_{m}", k.name()),
                None => k.name().to_string(),
            }
        }
        None => "fault".into(),
    }
}

/// The DLL config of a case: the base config, its faults, e_IEBP measured from TF, and (unless
/// the base config sets it) the detector's sensor-noise seed `1000 × load case + seed`, so that
/// no two cases of a matrix share a noise sequence.
pub fn case_config(
    base: &serde_json::Map<String, serde_json::Value>,
    faults: &[FaultEntry],
    t_fault_s: f64,
    (load_case, seed): (usize, u64),
) -> serde_json::Value {
    let mut c = base.clone();
    let det = c
        .entry("detector")
        .or_insert_with(|| serde_json::Value::Object(Default::default()));
    if let serde_json::Value::Object(d) = det {
        d.entry("seed")
            .or_insert((1000 * load_case as u64 + seed).into());
    }
    c.insert(
        "faults".into(),
        serde_json::to_value(faults).expect("fault entries serialise"),
    );
    let log = c
        .entry("log")
        .or_insert_with(|| serde_json::Value::Object(Default::default()));
    if let serde_json::Value::Object(l) = log {
        l.entry("iebp_from_s").or_insert(t_fault_s.into());
    }
    serde_json::Value::Object(c)
}

/// The keys set per box (not allowed in `overrides`).
pub const PER_BOX_KEYS: &[&str] = &[
    "RandSeed1",
    "URef",
    "IECturbc",
    "IEC_WindType",
    "UsableTime",
    "AnalysisTime",
    "WrADFF",
];

#[cfg(test)]
mod tests {
    use super::*;

    fn m(text: &str) -> Result<Matrix, MatrixError> {
        Matrix::from_json(text, Path::new("m.json"))
    }

    #[test]
    fn empty_matrix_is_the_papers_study() {
        let x = m("{}").unwrap();
        // 4 load cases x (fault-free + 9 presets) x 6 seeds.
        assert_eq!(x.cases.len(), 4 * 10 * 6);
        let c = x.case("lc3-17mps-VSL+-s6").unwrap();
        assert_eq!((c.hs_m, c.tp_s), (Some(4.2), Some(10.5)));
        assert_eq!(c.turbulence, Turbulence::C);
        assert_eq!(c.blade, 3);
        assert_eq!(c.duration_s, 3600.0);
        assert_eq!(c.faults[0].t_on_s, 100.0);
        assert!(x.case("lc1-11.2mps-none-s1").unwrap().is_fault_free());
    }

    #[test]
    fn the_issue_example_matrix() {
        let x = m(r#"{"load_cases": [{"wind_mps": 14, "turbulence": "C"}, {"wind_mps": 17, "turbulence": "C"}],
            "faults": ["none", "VSL+", "VCS"], "blade": 3, "t_fault_s": 100, "seeds": [1, 2],
            "duration_s": 200}"#)
        .unwrap();
        assert_eq!(x.cases.len(), 12);
        let ids: Vec<&str> = x.cases.iter().map(|c| c.id.as_str()).collect();
        assert_eq!(ids[0], "lc1-14mps-none-s1");
        assert_eq!(ids[11], "lc2-17mps-VCS-s2");
        let c = x.case("lc1-14mps-VSL+-s2").unwrap();
        assert_eq!(c.config["faults"][0]["preset"], "VSL+");
        assert_eq!(c.config["log"]["iebp_from_s"], 100.0);
        assert_eq!(c.hs_m, Some(3.62));
    }

    #[test]
    fn custom_fault_specs_take_matrix_defaults() {
        let x = m(
            r#"{"load_cases": [{"wind_mps": 15}], "seeds": 1, "faults": ["none",
            {"kind": "VEF", "friction_mps2": 100},
            {"name": "stuck1", "kind": "VSL", "spool_m": "hold", "blade": 1, "t_on_s": 150},
            [{"kind": "VCS", "blade": 1}, {"kind": "VCS", "blade": 2}]]}"#,
        )
        .unwrap();
        let f: Vec<&str> = x.cases.iter().map(|c| c.fault.as_str()).collect();
        assert_eq!(f, ["none", "VEF_100", "stuck1", "VCS+VCS"]);
        assert_eq!(x.cases[1].faults[0].blade, 3);
        assert_eq!(x.cases[2].blade, 1);
        assert_eq!(x.cases[2].faults[0].t_on_s, 150.0);
        assert_eq!(x.cases[3].faults.len(), 2);
        // No Table 6 row for 15 m/s: no waves.
        assert_eq!(x.cases[0].hs_m, None);
    }

    #[test]
    fn unknown_fault_kind_and_name_are_named() {
        let e = m(r#"{"faults": ["none", "VXX"]}"#).unwrap_err().to_string();
        assert!(
            e.contains("m.json") && e.contains("faults[1]") && e.contains("VXX"),
            "{e}"
        );
        let e = m(r#"{"faults": [{"kind": "VZZ"}]}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("faults[0].kind") && e.contains("VZZ"), "{e}");
        // Magnitude out of the DLL's range: its own message, naming the fault.
        let e = m(r#"{"faults": [{"kind": "VEF", "friction_mps2": 1e9}]}"#)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("faults[0]") && e.contains("friction_mps2"),
            "{e}"
        );
        let e = m(r#"{"duration_s": 50}"#).unwrap_err().to_string();
        assert!(e.contains("t_fault_s"), "{e}");
        let e = m(r#"{"seeds": [1, 1]}"#).unwrap_err().to_string();
        assert!(e.contains("seeds[1]"), "{e}");
        let e = m(r#"{"sedes": 3}"#).unwrap_err().to_string();
        assert!(e.contains("sedes"), "{e}");
    }

    #[test]
    fn calibrated_and_config_defined_presets_are_matrix_fault_names() {
        let x = m(r#"{"load_cases": [{"wind_mps": 17}], "seeds": 1,
            "faults": ["none", "VEF-C1", "VWV-C3", "mine"],
            "config": {"fault_presets": [{"name": "mine", "kind": "VEF", "friction_mps2": 20}]}}"#)
        .unwrap();
        let c = x.case("lc1-17mps-VWV-C3-s1").unwrap();
        assert_eq!(c.config["faults"][0]["preset"], "VWV-C3");
        assert_eq!(
            x.case("lc1-17mps-mine-s1").unwrap().faults[0]
                .preset
                .as_deref(),
            Some("mine")
        );
        let e = m(r#"{"faults": ["VEF-C9"]}"#).unwrap_err().to_string();
        assert!(e.contains("VEF-C9") && e.contains("VWV-C1"), "{e}");
    }
}
