//! The OpenFAST engine: each case gets its own folder with copies of only the input files it
//! changes, runs the named OpenFAST executable there, checks its exit status and log, and
//! reads its `.out` or `.outb`.
//!
//! ## What a case changes
//! - primary `.fst`: `TMax` = the case duration, `OutFileFmt` = `openfast.out_file_fmt` when
//!   given (else the deck's own; the text `.out` is read when the deck writes one, else the
//!   binary `.outb`), every input-file keyword made absolute (pointing into the template) except the copies below;
//! - ServoDyn: `PCMode` = 5, `VSContrl` = 5, `DLL_FileName` = our library (absolute),
//!   `DLL_InFile` = the case's JSON config (absolute), `Ptch_Cntrl` = 1;
//! - InflowWind: `WindType` = 1 and `HWindSpeed` for steady wind, or `WindType` = 3 and
//!   `FileName_BTS` = the case's `.bts` for turbulent wind: from `bts_dir`, or made by TurbSim
//!   from a template when `openfast.turbsim` is given ([`super::turbsim`]); either way
//!   checked complete and long enough ([`super::bts::check_bts`]);
//! - SeaState (or HydroDyn when the deck has no SeaState): `WaveHs`, `WaveTp`, `WaveSeed(1)` =
//!   the case seed, `WaveTMax` raised to the duration when shorter;
//! - any file named in `openfast.overrides`.
//!
//! ElastoDyn `PitchDOF` is read and a warning printed when it is not False. Relative file names
//! inside a copied file are made absolute against the template's folder.

use std::path::{Path, PathBuf};
use std::process::Command;

use super::abs;
use super::bts::check_bts;
use super::deck::{absolutise, keyword_value, normalise, quoted, set_keyword};
use super::engine::{CaseOutputs, Engine, WindBox, WindPlan};
use super::error::{CampaignError, FsOp, Needed, Unset};
use super::matrix::{bts_name, Case, OpenFastConfig, Turbulence};
use super::turbsim::{BoxState, TurbSim};

/// The `.fst` keywords naming module input files: (keyword, module name for overrides,
/// the feature switch that must be non-zero for the file to be needed).
pub const FST_FILES: &[(&str, &str, Option<&str>)] = &[
    ("EDFile", "ElastoDyn", None),
    ("InflowFile", "InflowWind", Some("CompInflow")),
    ("AeroFile", "AeroDyn", Some("CompAero")),
    ("ServoFile", "ServoDyn", Some("CompServo")),
    ("SeaStFile", "SeaState", Some("CompSeaSt")),
    ("HydroFile", "HydroDyn", Some("CompHydro")),
    ("SubFile", "SubDyn", Some("CompSub")),
    ("MooringFile", "Mooring", Some("CompMooring")),
];

/// The OpenFAST engine.
pub struct OpenFast {
    pub exe: PathBuf,
    pub fst: PathBuf,
    pub library: PathBuf,
    pub bts_dir: Option<PathBuf>,
    /// Makes the turbulent boxes (into `bts_dir`, default `<out>/wind/`) when given.
    pub turbsim: Option<TurbSim>,
    pub overrides: std::collections::BTreeMap<String, std::collections::BTreeMap<String, String>>,
    pub cost: f64,
    /// `OutFileFmt` forced into every case's deck (`None`: the template's own).
    pub out_file_fmt: Option<u8>,
    /// The DLL log's layout (the matrix's `output_format`).
    pub log_format: crate::output::outfile::OutFormat,
}

/// The library beside the running executable (`target/<profile>/libhydropitch.so`).
pub fn default_library() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("HYDROPITCH_LIBRARY") {
        return Some(PathBuf::from(p));
    }
    let exe = std::env::current_exe().ok()?;
    let dir = exe.parent()?;
    let name = format!(
        "{}hydropitch{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    );
    [dir.join(&name), dir.join("..").join(&name)]
        .into_iter()
        .find(|p| p.is_file())
}

/// CPU seconds per simulated second of OpenFAST v5.0.0 on the OC3-Hywind spar deck (DT 0.0125 s,
/// WAMIT hydrodynamics), measured on the development machine (docs/guide/campaigns.md).
pub const MEASURED_COST_S_PER_SIM_S: f64 = 8.0;

impl OpenFast {
    pub fn new(c: &OpenFastConfig) -> Result<OpenFast, CampaignError> {
        let exe = c
            .executable
            .clone()
            .or_else(|| std::env::var_os("HYDROPITCH_OPENFAST").map(PathBuf::from))
            .ok_or(Unset::OpenFastExecutable)?;
        let fst = c.template_fst.clone().ok_or(Unset::TemplateFst)?;
        let library = c
            .library
            .clone()
            .or_else(default_library)
            .ok_or(Unset::Library)?;
        if !library.is_file() {
            return Err(CampaignError::NotFound {
                file: Needed::ConfiguredLibrary,
                path: library,
            });
        }
        Ok(OpenFast {
            exe: abs(&exe),
            fst: abs(&fst),
            library: abs(&library),
            bts_dir: c.bts_dir.as_deref().map(abs),
            turbsim: c.turbsim.as_ref().map(TurbSim::new).transpose()?,
            overrides: c.overrides.clone(),
            cost: c.cost_s_per_sim_s.unwrap_or(MEASURED_COST_S_PER_SIM_S),
            out_file_fmt: c.out_file_fmt,
            log_format: crate::output::outfile::OutFormat::Binary,
        })
    }

    fn template_dir(&self) -> PathBuf {
        self.fst.parent().map(Path::to_path_buf).unwrap_or_default()
    }

    fn read(p: &Path) -> Result<String, CampaignError> {
        std::fs::read_to_string(p).map_err(|error| CampaignError::ReadDeck {
            path: p.to_path_buf(),
            error,
        })
    }

    /// The module files of the template deck: (keyword, module, absolute path, needed).
    fn modules(
        &self,
        fst_text: &str,
    ) -> Result<Vec<(String, String, PathBuf, bool)>, CampaignError> {
        let f = self.fst.display().to_string();
        let mut v = Vec::new();
        for (key, module, switch) in FST_FILES {
            let Ok((_, val)) = keyword_value(fst_text, key, &f) else {
                continue;
            };
            let needed = match switch {
                None => true,
                Some(s) => keyword_value(fst_text, s, &f)
                    .map(|(_, x)| x.trim() != "0")
                    .unwrap_or(false),
            };
            let p = normalise(&self.template_dir().join(&val));
            v.push((key.to_string(), module.to_string(), p, needed));
        }
        Ok(v)
    }

    /// The turbulent case's `.bts`: made (or reused) by TurbSim when `turbsim` is given, in
    /// `bts_dir` or else `<out>/wind/` (the case folder is `<out>/cases/<id>/`); otherwise
    /// from `bts_dir`. Checked complete and long enough for the case.
    pub fn wind_file(&self, case: &Case, case_dir: &Path) -> Result<PathBuf, CampaignError> {
        if let Some(ts) = &self.turbsim {
            let folder = match &self.bts_dir {
                Some(d) => d.clone(),
                None => case_dir
                    .parent()
                    .and_then(Path::parent)
                    .map(|out| out.join("wind"))
                    .ok_or_else(|| CampaignError::NoCampaignFolder {
                        case_dir: case_dir.to_path_buf(),
                    })?,
            };
            return ts.ensure(case, &folder);
        }
        let d = self.bts_dir.as_ref().ok_or(Unset::WindSource)?;
        let b = d.join(bts_name(case));
        if !b.is_file() {
            return Err(CampaignError::NotFound {
                file: Needed::WindFile,
                path: b,
            });
        }
        check_bts(&b, case.duration_s)?;
        Ok(b)
    }

    /// The folder the boxes go to: `bts_dir`, else (with TurbSim) `<out>/wind/`; `None` when
    /// that needs `out` and none is given.
    fn box_folder(&self, out: Option<&Path>) -> Option<PathBuf> {
        match (&self.bts_dir, &self.turbsim) {
            (Some(d), _) => Some(d.clone()),
            (None, Some(_)) => out.map(|o| abs(o).join("wind")),
            (None, None) => None,
        }
    }

    /// Write the case's deck into `dir`; returns the case `.fst` and warnings.
    pub fn write_deck(
        &self,
        case: &Case,
        dir: &Path,
    ) -> Result<(PathBuf, Vec<String>), CampaignError> {
        let fname = self.fst.display().to_string();
        let mut fst = Self::read(&self.fst)?;
        let mods = self.modules(&fst)?;
        // Template-relative names first; the case's own copies are set by name below.
        fst = absolutise(&fst, &self.template_dir());
        let mut warnings = Vec::new();
        for (key, _, p, needed) in &mods {
            if *needed && !p.is_file() {
                return Err(CampaignError::NotFound {
                    file: Needed::DeckFile {
                        key: key.clone(),
                        fst: fname.clone(),
                    },
                    path: p.clone(),
                });
            }
        }
        let waves_in = if mods.iter().any(|m| m.0 == "SeaStFile" && m.3) {
            "SeaState"
        } else {
            "HydroDyn"
        };
        let mut changed: Vec<String> = vec!["ServoDyn".into(), "InflowWind".into()];
        if case.hs_m.is_some() || case.tp_s.is_some() {
            changed.push(waves_in.into());
        }
        for m in self.overrides.keys() {
            if m != "fst" && !changed.contains(m) {
                if !mods.iter().any(|x| &x.1 == m) {
                    return Err(CampaignError::UnknownModule {
                        module: m.clone(),
                        fst: fname.clone(),
                        known: mods.iter().map(|x| x.1.clone()).collect(),
                    });
                }
                changed.push(m.clone());
            }
        }
        let cfg = dir.join(super::engine::CONFIG_FILE);
        for (key, module, path, needed) in &mods {
            let val = if changed.contains(module) {
                if !needed {
                    return Err(CampaignError::ModuleOff {
                        fst: fname.clone(),
                        module: module.clone(),
                        key: key.clone(),
                    });
                }
                let what = path.display().to_string();
                let mut t = Self::read(path)?;
                let base = path.parent().unwrap_or(Path::new("."));
                t = absolutise(&t, base);
                match module.as_str() {
                    "ServoDyn" => {
                        t = set_keyword(&t, "PCMode", "5", &what)?;
                        t = set_keyword(&t, "VSContrl", "5", &what)?;
                        t = set_keyword(
                            &t,
                            "DLL_FileName",
                            &quoted(&self.library.to_string_lossy()),
                            &what,
                        )?;
                        t = set_keyword(&t, "DLL_InFile", &quoted(&cfg.to_string_lossy()), &what)?;
                        t = set_keyword(&t, "Ptch_Cntrl", "1", &what)?;
                    }
                    "InflowWind" => {
                        if case.turbulence == Turbulence::None {
                            t = set_keyword(&t, "WindType", "1", &what)?;
                            t = set_keyword(
                                &t,
                                "HWindSpeed",
                                &format!("{}", case.wind_mps),
                                &what,
                            )?;
                        } else {
                            let b = self.wind_file(case, dir)?;
                            t = set_keyword(&t, "WindType", "3", &what)?;
                            t = set_keyword(
                                &t,
                                "FileName_BTS",
                                &quoted(&b.to_string_lossy()),
                                &what,
                            )?;
                        }
                    }
                    _ => {}
                }
                if module == waves_in {
                    if let Some(h) = case.hs_m {
                        t = set_keyword(&t, "WaveHs", &format!("{h}"), &what)?;
                    }
                    if let Some(tp) = case.tp_s {
                        t = set_keyword(&t, "WaveTp", &format!("{tp}"), &what)?;
                    }
                    t = set_keyword(&t, "WaveSeed(1)", &format!("{}", case.seed), &what)?;
                    if let Ok((_, w)) = keyword_value(&t, "WaveTMax", &what) {
                        if w.parse::<f64>()
                            .map(|w| w < case.duration_s)
                            .unwrap_or(false)
                        {
                            t = set_keyword(
                                &t,
                                "WaveTMax",
                                &format!("{}", case.duration_s),
                                &what,
                            )?;
                        }
                    }
                }
                if let Some(ov) = self.overrides.get(module) {
                    for (k, v) in ov {
                        t = set_keyword(&t, k, v, &what).map_err(|error| {
                            CampaignError::Override {
                                key: format!("openfast.overrides.{module}"),
                                error,
                            }
                        })?;
                    }
                }
                let name = path
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_else(|| format!("{module}.dat"));
                std::fs::write(dir.join(&name), t)
                    .map_err(CampaignError::fs(FsOp::Write, dir.join(&name)))?;
                quoted(&name)
            } else {
                quoted(&path.to_string_lossy())
            };
            fst = set_keyword(&fst, key, &val, &fname)?;
        }
        // ElastoDyn PitchDOF, as the case will run it (the copy when the case changes it).
        if let Some((_, _, ed, _)) = mods.iter().find(|m| m.0 == "EDFile") {
            let used = if changed.iter().any(|m| m == "ElastoDyn") {
                dir.join(ed.file_name().unwrap_or_default())
            } else {
                ed.clone()
            };
            let t = Self::read(&used)?;
            match keyword_value(&t, "PitchDOF", &used.display().to_string()) {
                Ok((_, v)) if v.eq_ignore_ascii_case("false") || v.eq_ignore_ascii_case("f") => {}
                Ok((_, v)) => warnings.push(format!(
                    "ElastoDyn '{}': PitchDOF = {v}; hydropitch returns each actuator's actual angle and expects PitchDOF = False",
                    used.display()
                )),
                Err(e) => warnings.push(e.to_string()),
            }
        }
        fst = set_keyword(&fst, "TMax", &format!("{}", case.duration_s), &fname)?;
        if let Some(f) = self.out_file_fmt {
            fst = set_keyword(&fst, "OutFileFmt", &f.to_string(), &fname)?;
        }
        if let Some(ov) = self.overrides.get("fst") {
            for (k, v) in ov {
                fst = set_keyword(&fst, k, v, &fname).map_err(|error| CampaignError::Override {
                    key: "openfast.overrides.fst".into(),
                    error,
                })?;
            }
        }
        let name = self
            .fst
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "case.fst".into());
        let out = dir.join(&name);
        std::fs::write(&out, fst).map_err(CampaignError::fs(FsOp::Write, &out))?;
        Ok((out, warnings))
    }
}

/// The DLL's own log in a case folder (e_IEBP comes from its actual and commanded pitch):
/// `dll.hydropitch.out`, or `dll.hydropitch.outb` in the binary layout.
pub const DLL_LOG: &str = "dll.hydropitch.out";

impl OpenFast {
    /// The DLL log's file name in a case folder, in the campaign's layout.
    pub fn dll_log(&self) -> String {
        format!("dll.hydropitch.{}", self.log_format.extension())
    }
}

impl Engine for OpenFast {
    fn name(&self) -> &'static str {
        "openfast"
    }
    fn cost_s_per_sim_s(&self) -> f64 {
        self.cost
    }
    fn prepare(&self) -> Result<(), CampaignError> {
        if !self.exe.is_file() {
            return Err(CampaignError::NotFound {
                file: Needed::OpenFastExecutable,
                path: self.exe.clone(),
            });
        }
        if !self.library.is_file() {
            return Err(CampaignError::NotFound {
                file: Needed::Library,
                path: self.library.clone(),
            });
        }
        if let Some(ts) = &self.turbsim {
            ts.prepare()?;
        }
        let text = Self::read(&self.fst)?;
        for (key, _, p, needed) in self.modules(&text)? {
            if needed && !p.is_file() {
                return Err(CampaignError::NotFound {
                    file: Needed::DeckFile {
                        key,
                        fst: self.fst.display().to_string(),
                    },
                    path: p,
                });
            }
        }
        Ok(())
    }
    fn wind_boxes(&self, out: Option<&Path>, cases: &[&Case]) -> Option<WindPlan> {
        let mut boxes: Vec<(String, usize, &Case)> = Vec::new();
        for &c in cases.iter().filter(|c| c.turbulence != Turbulence::None) {
            let name = bts_name(c);
            match boxes.iter_mut().find(|b| b.0 == name) {
                Some(b) => b.1 += 1,
                None => boxes.push((name, 1, c)),
            }
        }
        if boxes.is_empty() {
            return None;
        }
        let folder = self.box_folder(out);
        let source = match (&self.turbsim, &folder) {
            (Some(ts), Some(d)) => format!(
                "TurbSim '{}' from template '{}' into '{}'",
                ts.exe.display(),
                ts.template.display(),
                d.display()
            ),
            (Some(ts), None) => format!(
                "TurbSim '{}' from template '{}' into <out>/wind/ (no --out given)",
                ts.exe.display(),
                ts.template.display()
            ),
            (None, Some(d)) => format!("the boxes in bts_dir '{}'", d.display()),
            (None, None) => "no source: set openfast.bts_dir or openfast.turbsim".into(),
        };
        let rows = boxes
            .into_iter()
            .map(|(name, n, c)| {
                let state = match (&self.turbsim, &folder) {
                    (Some(ts), Some(d)) => ts.state(c, d),
                    (Some(ts), None) => match ts.input_text(c) {
                        Ok(_) => BoxState::Make("no --out given to look in".into()),
                        Err(e) => BoxState::Fails(e.to_string()),
                    },
                    (None, Some(d)) => {
                        let b = d.join(&name);
                        if !b.is_file() {
                            BoxState::Fails(format!("wind file '{}' does not exist", b.display()))
                        } else {
                            match check_bts(&b, c.duration_s) {
                                Ok(_) => BoxState::UserBox,
                                Err(e) => BoxState::Fails(e.to_string()),
                            }
                        }
                    }
                    (None, None) => BoxState::Fails(
                        "turbulent wind needs `openfast.bts_dir` or `openfast.turbsim`".into(),
                    ),
                };
                WindBox {
                    name,
                    cases: n,
                    state,
                }
            })
            .collect();
        Some(WindPlan {
            source,
            boxes: rows,
        })
    }

    fn run(&self, case: &Case, dir: &Path) -> Result<CaseOutputs, CampaignError> {
        // The case config, with the DLL's log in the case folder.
        let mut cfg = case.config.clone();
        let log_file = dir.join(self.dll_log());
        cfg["log"]["path"] = serde_json::Value::String(log_file.to_string_lossy().into_owned());
        cfg["log"]["format"] = serde_json::Value::String(self.log_format.name().into());
        std::fs::write(
            dir.join(super::engine::CONFIG_FILE),
            serde_json::to_string_pretty(&cfg).expect("config serialises"),
        )
        .map_err(CampaignError::Io)?;
        let (fst, warnings) = self.write_deck(case, dir)?;
        for w in &warnings {
            eprintln!("warning: case {}: {w}", case.id);
        }
        let root = fst.with_extension("");
        let log = root.with_extension("log");
        let logf = std::fs::File::create(&log).map_err(CampaignError::fs(FsOp::Create, &log))?;
        let status = Command::new(&self.exe)
            .arg(&fst)
            .current_dir(dir)
            .stdout(logf.try_clone().map_err(CampaignError::Io)?)
            .stderr(logf)
            .status()
            .map_err(|error| CampaignError::StartOpenFast {
                exe: self.exe.clone(),
                error,
            })?;
        let text = std::fs::read_to_string(&log).unwrap_or_default();
        let tail = || {
            let lines: Vec<&str> = text
                .split(['\n', '\r'])
                .filter(|l| !l.trim().is_empty() && !l.contains(" of "))
                .collect();
            lines[lines.len().saturating_sub(6)..].join(" | ")
        };
        if !status.success() {
            return Err(CampaignError::OpenFastExit {
                status,
                log,
                tail: tail(),
            });
        }
        if !text.contains("OpenFAST terminated normally") {
            return Err(CampaignError::OpenFastAbnormal { log, tail: tail() });
        }
        // The deck's OutFileFmt says which files OpenFAST wrote: its text `.out` when it
        // wrote one (bit 1; full precision), else its binary `.outb`.
        let fmt = match self.out_file_fmt {
            Some(f) => u32::from(f),
            None => {
                let t = Self::read(&fst)?;
                let (_, v) = keyword_value(&t, "OutFileFmt", &fst.display().to_string())?;
                v.parse::<u32>().unwrap_or(1)
            }
        };
        Ok(CaseOutputs {
            out: root.with_extension(if fmt & 1 == 1 { "out" } else { "outb" }),
            pitch: log_file,
            e_iebp_rad2s: None,
            written: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: &str = "------- header\n          60   TMax            - Total run time (s)\n\"../a b/x.dat\"    EDFile  - file\n\"unused\"      SubFile         - none\n  123  WaveSeed(1)  - seed\n";

    #[test]
    fn keyword_lines_read_and_write() {
        assert_eq!(keyword_value(T, "TMax", "f").unwrap(), (1, "60".into()));
        assert_eq!(keyword_value(T, "EDFile", "f").unwrap().1, "../a b/x.dat");
        assert_eq!(keyword_value(T, "WaveSeed(1)", "f").unwrap().1, "123");
        let e = keyword_value(T, "DT", "f.fst").unwrap_err().to_string();
        assert!(e.contains("f.fst") && e.contains("`DT`"), "{e}");
        let t = set_keyword(T, "TMax", "3600", "f").unwrap();
        assert!(
            t.contains("          3600   TMax            - Total run time (s)\n"),
            "{t}"
        );
        let t = set_keyword(&t, "EDFile", "\"ed.dat\"", "f").unwrap();
        assert!(t.contains("\"ed.dat\"    EDFile  - file\n"), "{t}");
        assert_eq!(t.lines().count(), T.lines().count());
        let twice = format!("{T}  5  TMax - again\n");
        assert!(keyword_value(&twice, "TMax", "f")
            .unwrap_err()
            .to_string()
            .contains("2 times"));
    }
}
