//! TurbSim wind boxes for the OpenFAST engine (`openfast.turbsim`): for each distinct (wind
//! speed, turbulence class, seed) the campaign needs, one binary full-field `.bts` made by a
//! TurbSim executable from a template input file, generated once, checked, and placed
//! atomically into the box folder, so that a rerun reuses it and an interrupted campaign never
//! sees half a box.
//!
//! ## The input file of a box
//! A copy of the template `.inp` (TurbSim v2 layout), edited with the same keyword-line
//! functions as the OpenFAST files (`deck::set_keyword`: value first, keyword
//! second; the line count never changes, as TurbSim reads its input by position). First the
//! matrix's `overrides`, then, per box: `RandSeed1` = the case seed, `URef` = the wind speed,
//! `IECturbc` = the class letter, `IEC_WindType` = `"NTM"`, `UsableTime` = the case duration,
//! `AnalysisTime` = `UsableTime + GridWidth/URef` and `WrADFF` = True (the `.bts` output).
//! TurbSim writes `UsableTime + GridWidth/U_hub` seconds of non-periodic wind (TurbSim's own
//! rule, quoted in its input file); InflowWind reads such a box starting half a grid width
//! ahead of the rotor (at time t it uses the box at t + GridWidth/(2 U)), so the box covers
//! the case with GridWidth/(2 U) to spare for points upwind of the tower. Quoted relative file
//! names in the template are made absolute against the template's folder.
//!
//! ## Generating, checking, placing
//! Under a per-box lock (a mutex per box for the worker threads of one process, and an
//! exclusive `flock` on `<box folder>/.<name>.lock` for other processes, such as SLURM array
//! tasks sharing the folder), a box is used when `<name>.bts` exists, passes [`check_bts`], and
//! the `<name>.inp` beside it is byte for byte the input this case would write. A `.bts` with no
//! `.inp` beside it is the user's own box and is used after the same check. Otherwise the stale
//! box is removed and TurbSim runs in a fresh `.tmp-<name>-<pid>/` in the box folder; after exit
//! status 0, a non-empty summary `<name>.sum` and a `.bts` that passes [`check_bts`] (size equal
//! to what its header implies, grid as asked, long enough for the case), the summary, log and
//! input are renamed into the folder and the `.bts` last. A failed run leaves its temporary
//! folder (named in the error) until the next attempt; the other cases waiting for the same box
//! in this run get the same error instead of running TurbSim again.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Arc, Mutex};

use super::abs;
use super::bts::check_bts;
use super::deck::{absolutise, keyword_value, quoted, set_keyword};
use super::error::{BoxProblem, CampaignError, FsOp, Needed, Unset, WindBoxError};
use super::matrix::{bts_name, fmt_num, Case, TurbSimConfig, Turbulence, PER_BOX_KEYS};

/// What a campaign will do with one wind box ([`TurbSim::state`], and the `bts_dir`-only case
/// in the OpenFAST engine).
#[derive(Clone, Debug, PartialEq)]
pub enum BoxState {
    /// Made by an earlier run for exactly this input: used as it is.
    Reuse,
    /// A `.bts` with no `.inp` beside it (the user's own), complete and long enough: used.
    UserBox,
    /// TurbSim will make it, for the reason given.
    Make(String),
    /// The cases that need it will fail, with this message.
    Fails(String),
}

impl std::fmt::Display for BoxState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BoxState::Reuse => write!(f, "reuse (made earlier for this input)"),
            BoxState::UserBox => write!(f, "use (the user's own box, checked)"),
            BoxState::Make(why) => write!(f, "make with TurbSim ({why})"),
            BoxState::Fails(e) => write!(f, "FAILS: {e}"),
        }
    }
}

/// One box's failure in this process, shared by the cases that wait for the box.
type Slot = Arc<Mutex<Option<Arc<CampaignError>>>>;

/// Makes and keeps the boxes of one campaign.
pub struct TurbSim {
    pub exe: PathBuf,
    pub template: PathBuf,
    pub overrides: BTreeMap<String, String>,
    /// Per box name: the error of a failed generation in this process (waiters reuse it).
    slots: Mutex<HashMap<String, Slot>>,
}

impl TurbSim {
    pub fn new(c: &TurbSimConfig) -> Result<TurbSim, CampaignError> {
        let exe = c
            .executable
            .clone()
            .or_else(|| std::env::var_os("HYDROPITCH_TURBSIM").map(PathBuf::from))
            .ok_or(Unset::TurbSimExecutable)?;
        let template = c.template_inp.clone().ok_or(Unset::TurbSimTemplate)?;
        for k in c.overrides.keys() {
            if PER_BOX_KEYS.contains(&k.as_str()) {
                return Err(CampaignError::PerBoxOverride { key: k.clone() });
            }
        }
        Ok(TurbSim {
            exe: abs(&exe),
            template: abs(&template),
            overrides: c.overrides.clone(),
            slots: Mutex::new(HashMap::new()),
        })
    }

    /// Checks before any case: the executable exists, the template reads, has every key this
    /// module sets and an IEC turbulence model, and its overrides apply.
    pub fn prepare(&self) -> Result<(), CampaignError> {
        if !self.exe.is_file() {
            return Err(CampaignError::NotFound {
                file: Needed::TurbSimExecutable,
                path: self.exe.clone(),
            });
        }
        let t = self.base_text()?;
        let what = self.template.display().to_string();
        for k in PER_BOX_KEYS
            .iter()
            .chain(&["GridWidth", "NumGrid_Z", "NumGrid_Y"])
        {
            keyword_value(&t, k, &what)?;
        }
        let (_, model) = keyword_value(&t, "TurbModel", &what)?;
        if !matches!(model.to_ascii_uppercase().as_str(), "IECKAI" | "IECVKM") {
            return Err(CampaignError::TurbModel { file: what, model });
        }
        Ok(())
    }

    /// The template with its file names made absolute and the overrides applied.
    fn base_text(&self) -> Result<String, CampaignError> {
        let what = self.template.display().to_string();
        let mut t = std::fs::read_to_string(&self.template).map_err(|error| {
            CampaignError::ReadTemplate {
                path: self.template.clone(),
                error,
            }
        })?;
        t = absolutise(&t, self.template.parent().unwrap_or(Path::new(".")));
        for (k, v) in &self.overrides {
            t = set_keyword(&t, k, v, &what).map_err(|error| CampaignError::Override {
                key: "openfast.turbsim.overrides".into(),
                error,
            })?;
        }
        Ok(t)
    }

    /// The input file of the case's box.
    pub fn input_text(&self, case: &Case) -> Result<String, CampaignError> {
        let what = self.template.display().to_string();
        if case.turbulence == Turbulence::None {
            return Err(CampaignError::SteadyBox);
        }
        let seed = i32::try_from(case.seed).map_err(|_| CampaignError::Seed { seed: case.seed })?;
        let mut t = self.base_text()?;
        let (_, gw) = keyword_value(&t, "GridWidth", &what)?;
        let gw: f64 = gw.trim().parse().map_err(|_| CampaignError::GridWidth {
            file: what.clone(),
            value: gw.clone(),
        })?;
        let analysis = ((case.duration_s + gw / case.wind_mps) * 1000.0).ceil() / 1000.0;
        for (k, v) in [
            ("RandSeed1", seed.to_string()),
            ("URef", fmt_num(case.wind_mps)),
            ("IECturbc", quoted(case.turbulence.name())),
            ("IEC_WindType", quoted("NTM")),
            ("UsableTime", fmt_num(case.duration_s)),
            ("AnalysisTime", fmt_num(analysis)),
            ("WrADFF", "True".to_string()),
        ] {
            t = set_keyword(&t, k, &v, &what)?;
        }
        Ok(t)
    }

    /// What [`TurbSim::ensure`] would do with the case's box in `folder`, without doing it (for
    /// `campaign plan`): reuse it, use the user's own box, make it (and why), or fail.
    pub fn state(&self, case: &Case, folder: &Path) -> BoxState {
        let name = bts_name(case);
        let stem = name.trim_end_matches(".bts");
        let bts = folder.join(&name);
        let inp = match self.input_text(case) {
            Ok(t) => t,
            Err(e) => return BoxState::Fails(e.to_string()),
        };
        if !bts.is_file() {
            return BoxState::Make("no box yet".into());
        }
        match std::fs::read_to_string(folder.join(format!("{stem}.inp"))) {
            Ok(t) if t == inp => match check_bts(&bts, case.duration_s) {
                Ok(_) => BoxState::Reuse,
                Err(e) => BoxState::Make(format!("the box there is incomplete: {e}")),
            },
            Ok(_) => BoxState::Make(
                "the .inp beside the box differs (template, overrides or duration changed)".into(),
            ),
            Err(_) => match check_bts(&bts, case.duration_s) {
                Ok(_) => BoxState::UserBox,
                Err(e) => BoxState::Fails(e.to_string()),
            },
        }
    }

    fn slot(&self, name: &str) -> Slot {
        let mut m = self.slots.lock().unwrap_or_else(|p| p.into_inner());
        m.entry(name.to_string()).or_default().clone()
    }

    /// The case's box in `folder`: reused when finished, else generated (see the module docs).
    pub fn ensure(&self, case: &Case, folder: &Path) -> Result<PathBuf, CampaignError> {
        let name = bts_name(case);
        let stem = name.trim_end_matches(".bts").to_string();
        let inp = self.input_text(case)?;
        let slot = self.slot(&name);
        let mut failed = slot.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(e) = failed.as_ref() {
            return Err(CampaignError::Shared(e.clone()));
        }
        std::fs::create_dir_all(folder).map_err(CampaignError::fs(FsOp::Create, folder))?;
        let _lock = FileLock::exclusive(&folder.join(format!(".{stem}.lock")))?;
        let bts = folder.join(&name);
        let inp_path = folder.join(format!("{stem}.inp"));
        if bts.is_file() {
            match std::fs::read_to_string(&inp_path) {
                Ok(t) if t == inp => {
                    if check_bts(&bts, case.duration_s).is_ok() {
                        return Ok(bts);
                    }
                }
                Ok(_) => {}
                Err(_) => {
                    // The user's own box (we always write the .inp before the .bts).
                    check_bts(&bts, case.duration_s)?;
                    return Ok(bts);
                }
            }
        }
        match self.generate(case, folder, &stem, &inp) {
            Ok(()) => Ok(bts),
            Err(e) => {
                let e = Arc::new(e);
                *failed = Some(e.clone());
                Err(CampaignError::Shared(e))
            }
        }
    }

    fn generate(
        &self,
        case: &Case,
        folder: &Path,
        stem: &str,
        inp: &str,
    ) -> Result<(), CampaignError> {
        let fin = |ext: &str| folder.join(format!("{stem}.{ext}"));
        for ext in ["bts", "inp", "sum", "log"] {
            remove(&fin(ext))?;
        }
        // Leftovers of interrupted generations of this box (we hold its lock).
        let prefix = format!(".tmp-{stem}-");
        if let Ok(rd) = std::fs::read_dir(folder) {
            for e in rd.flatten() {
                if e.file_name().to_string_lossy().starts_with(&prefix) {
                    let _ = std::fs::remove_dir_all(e.path());
                }
            }
        }
        let tmp = folder.join(format!("{prefix}{}", std::process::id()));
        std::fs::create_dir_all(&tmp).map_err(CampaignError::fs(FsOp::Create, &tmp))?;
        let t = |ext: &str| tmp.join(format!("{stem}.{ext}"));
        std::fs::write(t("inp"), inp).map_err(CampaignError::fs(FsOp::Write, t("inp")))?;
        let logf =
            std::fs::File::create(t("log")).map_err(CampaignError::fs(FsOp::Create, t("log")))?;
        let fail = |problem| {
            CampaignError::WindBox(Box::new(WindBoxError {
                stem: stem.to_string(),
                exe: self.exe.clone(),
                inp: t("inp"),
                template: self.template.clone(),
                problem,
            }))
        };
        let status = Command::new(&self.exe)
            .arg(format!("{stem}.inp"))
            .current_dir(&tmp)
            .stdin(std::process::Stdio::null())
            .stdout(logf.try_clone().map_err(CampaignError::Io)?)
            .stderr(logf)
            .status()
            .map_err(|e| fail(BoxProblem::Start(e)))?;
        let log = std::fs::read_to_string(t("log")).unwrap_or_default();
        let tail = || {
            let lines: Vec<&str> = log.lines().filter(|l| !l.trim().is_empty()).collect();
            lines[lines.len().saturating_sub(4)..]
                .iter()
                .map(|l| l.trim())
                .collect::<Vec<_>>()
                .join(" | ")
        };
        if !status.success() {
            return Err(fail(BoxProblem::Exit {
                status,
                log: t("log"),
                tail: tail(),
            }));
        }
        let sum_ok = std::fs::metadata(t("sum")).is_ok_and(|m| m.len() > 0);
        if !sum_ok {
            return Err(fail(BoxProblem::NoSummary {
                sum: t("sum"),
                tail: tail(),
            }));
        }
        let h = check_bts(&t("bts"), case.duration_s).map_err(|e| fail(BoxProblem::Bts(e)))?;
        let want = |k: &str| -> Option<u32> {
            keyword_value(inp, k, "")
                .ok()
                .and_then(|(_, v)| v.trim().parse().ok())
        };
        if want("NumGrid_Z") != Some(h.nz) || want("NumGrid_Y") != Some(h.ny) {
            return Err(fail(BoxProblem::Grid {
                nz: h.nz,
                ny: h.ny,
                want_z: want("NumGrid_Z"),
                want_y: want("NumGrid_Y"),
            }));
        }
        // The .bts last: its presence with this .inp beside it marks a finished box.
        for ext in ["sum", "log", "inp", "bts"] {
            std::fs::rename(t(ext), fin(ext)).map_err(|error| CampaignError::Move {
                from: t(ext),
                into: folder.to_path_buf(),
                error,
            })?;
        }
        let _ = std::fs::remove_dir_all(&tmp);
        Ok(())
    }
}

fn remove(p: &Path) -> Result<(), CampaignError> {
    match std::fs::remove_file(p) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(CampaignError::fs(FsOp::RemoveStale, p)(e)),
    }
}

/// An exclusive advisory lock on a file, held until dropped (between processes; on systems
/// without `flock` only the in-process mutex serialises).
struct FileLock {
    _file: std::fs::File,
}

impl FileLock {
    fn exclusive(path: &Path) -> Result<FileLock, CampaignError> {
        let file = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(path)
            .map_err(CampaignError::fs(FsOp::OpenLock, path))?;
        crate::util::sys::flock_exclusive(&file).map_err(CampaignError::fs(FsOp::Lock, path))?;
        Ok(FileLock { _file: file })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tools::campaign::bts::*;

    fn header(nz: i32, ny: i32, ntwr: i32, nt: i32, desc: &str) -> Vec<u8> {
        let mut b = Vec::new();
        b.extend(7i16.to_le_bytes());
        for v in [nz, ny, ntwr, nt] {
            b.extend(v.to_le_bytes());
        }
        // dz, dy, dt, u_hub, hub height, z bottom, then u/v/w slope, offset.
        for v in [
            10.0f32, 10.0, 0.05, 17.0, 90.0, 70.0, 100.0, -1700.0, 100.0, 0.0, 100.0, 0.0,
        ] {
            b.extend(v.to_le_bytes());
        }
        b.extend((desc.len() as i32).to_le_bytes());
        b.extend(desc.as_bytes());
        b
    }

    #[test]
    fn bts_size_and_length_follow_the_header() {
        let d = std::env::temp_dir().join(format!("hp-bts-unit-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let p = d.join("x.bts");
        // 5 x 5 grid, 20 m half width: 20/17 s ahead; 401 steps of 0.05 s = 20 s span.
        let mut b = header(5, 5, 1, 401, "made by a test");
        b.extend(vec![0u8; 6 * 401 * 26]);
        std::fs::write(&p, &b).unwrap();
        let h = check_bts(&p, 18.0).unwrap();
        assert_eq!((h.nz, h.ny, h.n_tower, h.nt), (5, 5, 1, 401));
        assert_eq!(h.description, "made by a test");
        assert!((h.serves_s() - (20.0 - 20.0 / 17.0)).abs() < 1e-5);
        // Int16 0 decodes to (0 + 1700)/100 = 17 m/s, everywhere.
        assert_eq!(hub_u_stats(&p).unwrap(), (17.0, 0.0));
        let e = check_bts(&p, 19.5).unwrap_err().to_string();
        assert!(e.contains("the case needs 19.5 s"), "{e}");
        // One byte short: incomplete.
        std::fs::write(&p, &b[..b.len() - 1]).unwrap();
        let e = check_bts(&p, 1.0).unwrap_err().to_string();
        assert!(e.contains("incomplete"), "{e}");
        std::fs::write(&p, &b[..30]).unwrap();
        let e = check_bts(&p, 1.0).unwrap_err();
        assert!(
            matches!(e.problem, BtsProblem::ShortHeader { bytes: 30 }),
            "{e:?}"
        );
        assert_eq!(
            e.to_string(),
            format!("'{}': 30 bytes, shorter than a TurbSim header", p.display())
        );
        let _ = std::fs::remove_dir_all(&d);
    }
}
