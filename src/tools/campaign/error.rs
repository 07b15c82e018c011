//! The campaign's errors: setting up an engine, making a wind box, writing a case's deck,
//! running and checking a case, writing the summary and figures, submitting to SLURM.
//!
//! [`CampaignError`]'s `Display` is the message the command line prints after `error: ` (tests
//! and scripts look for these texts); a wrapped error ([`KeywordError`],
//! [`super::bts::BtsError`], the configuration's, the simulator's, the `.out` reader's)
//! displays unchanged and is its `source()`.

use std::path::PathBuf;
use std::process::ExitStatus;
use std::sync::Arc;

use crate::config::LoadError;
use crate::output::outfile::OutFileError;
use crate::tools::harness::io::DataError;
use crate::tools::harness::simulate::SimError;

use super::bts::BtsError;

/// A keyword line of an OpenFAST or TurbSim input file (`deck::keyword_value`)
/// found zero or several times.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KeywordError {
    /// The file, as the message names it.
    pub file: String,
    pub key: String,
    /// How many lines have the keyword (0 or more than 1).
    pub found: usize,
}

impl std::fmt::Display for KeywordError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (file, key) = (&self.file, &self.key);
        match self.found {
            0 => write!(f, "{file}: keyword `{key}` not found"),
            n => write!(f, "{file}: keyword `{key}` found {n} times"),
        }
    }
}

impl std::error::Error for KeywordError {}

/// A file-system operation on one path: `cannot <op> '<path>': <error>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FsOp {
    Create,
    Write,
    /// Remove an unfinished case folder before running the case again.
    Clear,
    /// Remove a stale wind-box file before making the box again.
    RemoveStale,
    OpenLock,
    Lock,
}

impl FsOp {
    fn verb(self) -> &'static str {
        match self {
            FsOp::Create => "create",
            FsOp::Write => "write",
            FsOp::Clear => "clear",
            FsOp::RemoveStale => "remove stale",
            FsOp::OpenLock => "open lock",
            FsOp::Lock => "lock",
        }
    }
}

/// A setting the engine needs and the matrix (or the environment) does not give.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unset {
    /// `openfast.executable` / `HYDROPITCH_OPENFAST`.
    OpenFastExecutable,
    /// `openfast.template_fst`.
    TemplateFst,
    /// `openfast.library` / `HYDROPITCH_LIBRARY`, and no library beside the executable.
    Library,
    /// `openfast.turbsim.executable` / `HYDROPITCH_TURBSIM`.
    TurbSimExecutable,
    /// `openfast.turbsim.template_inp`.
    TurbSimTemplate,
    /// A turbulent case with neither `openfast.bts_dir` nor `openfast.turbsim`.
    WindSource,
}

impl std::fmt::Display for Unset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Unset::OpenFastExecutable => "the openfast engine needs `openfast.executable` in the matrix or env HYDROPITCH_OPENFAST",
            Unset::TemplateFst => "the openfast engine needs `openfast.template_fst` (the template deck's .fst)",
            Unset::Library => "cannot find libhydropitch beside the executable: set `openfast.library` or env HYDROPITCH_LIBRARY",
            Unset::TurbSimExecutable => "`openfast.turbsim` needs `executable` in the matrix or env HYDROPITCH_TURBSIM",
            Unset::TurbSimTemplate => "`openfast.turbsim` needs `template_inp` (a TurbSim .inp)",
            Unset::WindSource => "turbulent wind needs `openfast.bts_dir` (a folder of TurbSim .bts files) or `openfast.turbsim` (to make them)",
        })
    }
}

/// Which file does not exist ([`CampaignError::NotFound`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Needed {
    /// The library `openfast.library` names, checked when the engine is made.
    ConfiguredLibrary,
    /// The library, checked before any case runs.
    Library,
    OpenFastExecutable,
    TurbSimExecutable,
    /// A case's `.bts` in `bts_dir`.
    WindFile,
    /// A module file of the template deck: its keyword and the `.fst` naming it.
    DeckFile {
        key: String,
        fst: String,
    },
}

/// What a TurbSim run for one wind box did wrong ([`CampaignError::WindBox`]).
#[derive(Debug)]
pub enum BoxProblem {
    /// The executable could not be started.
    Start(std::io::Error),
    /// Non-zero exit; the log and its last lines.
    Exit {
        status: ExitStatus,
        log: PathBuf,
        tail: String,
    },
    /// No (or an empty) summary file; the log's last lines.
    NoSummary { sum: PathBuf, tail: String },
    /// The `.bts` it wrote does not pass [`super::bts::check_bts`].
    Bts(BtsError),
    /// The `.bts` grid is not the one the input asks for.
    Grid {
        nz: u32,
        ny: u32,
        want_z: Option<u32>,
        want_y: Option<u32>,
    },
}

/// TurbSim's run for wind box `stem`: the executable, the box's input file in the temporary
/// folder, the template it came from, and what went wrong.
#[derive(Debug)]
pub struct WindBoxError {
    pub stem: String,
    pub exe: PathBuf,
    pub inp: PathBuf,
    pub template: PathBuf,
    pub problem: BoxProblem,
}

impl std::fmt::Display for WindBoxError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let stem = &self.stem;
        let what = format!(
            "TurbSim '{}' on '{}' (from template '{}')",
            self.exe.display(),
            self.inp.display(),
            self.template.display()
        );
        match &self.problem {
            BoxProblem::Start(e) => write!(f, "cannot start {what}: {e}"),
            BoxProblem::Exit { status, log, tail } => write!(
                f,
                "wind box {stem}: {what} exited with {status} (log '{}': {tail})",
                log.display()
            ),
            BoxProblem::NoSummary { sum, tail } => write!(
                f,
                "wind box {stem}: {what} wrote no summary '{}' (log: {tail})",
                sum.display()
            ),
            BoxProblem::Bts(e) => write!(f, "wind box {stem}: {what}: {e}"),
            BoxProblem::Grid {
                nz,
                ny,
                want_z,
                want_y,
            } => write!(
                f,
                "wind box {stem}: {what}: the .bts grid is {nz} x {ny}, the input asks for {want_z:?} x {want_y:?}"
            ),
        }
    }
}

impl std::error::Error for WindBoxError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match &self.problem {
            BoxProblem::Start(e) => Some(e),
            BoxProblem::Bts(e) => Some(e),
            _ => None,
        }
    }
}

/// Why a campaign step failed.
#[derive(Debug)]
pub enum CampaignError {
    /// `cannot <op> '<path>': <error>`.
    Fs {
        op: FsOp,
        path: PathBuf,
        error: std::io::Error,
    },
    /// `cannot move '<from>' into '<into>': <error>` (a finished wind box into its folder).
    Move {
        from: PathBuf,
        into: PathBuf,
        error: std::io::Error,
    },
    /// An I/O error shown as the system gives it.
    Io(std::io::Error),
    /// A deck file that cannot be read.
    ReadDeck {
        path: PathBuf,
        error: std::io::Error,
    },
    /// The TurbSim template that cannot be read.
    ReadTemplate {
        path: PathBuf,
        error: std::io::Error,
    },
    /// A file that must exist does not.
    NotFound { file: Needed, path: PathBuf },
    /// A setting the engine needs is not given.
    Unset(Unset),
    /// A keyword line ([`KeywordError`]).
    Keyword(KeywordError),
    /// An override in the matrix (`key`: `openfast.overrides.<module>`,
    /// `openfast.turbsim.overrides`) names a keyword the file does not have once.
    Override { key: String, error: KeywordError },
    /// `openfast.overrides` names a module the template deck does not have.
    UnknownModule {
        module: String,
        fst: String,
        known: Vec<String>,
    },
    /// The case changes a module the deck switches off.
    ModuleOff {
        fst: String,
        module: String,
        key: String,
    },
    /// `builtin_dt_out_s` is shorter than the controller interval.
    OutputInterval { dt_s: f64 },
    /// `openfast.turbsim.overrides` sets a key that is set per box.
    PerBoxOverride { key: String },
    /// The TurbSim template's `TurbModel` is not an IEC model.
    TurbModel { file: String, model: String },
    /// The TurbSim template's `GridWidth` is not a number.
    GridWidth { file: String, value: String },
    /// A steady-wind case asked for a wind box.
    SteadyBox,
    /// The case seed does not fit TurbSim's `RandSeed1`.
    Seed { seed: u64 },
    /// The case folder is not inside a campaign folder (`<out>/cases/<id>/`).
    NoCampaignFolder { case_dir: PathBuf },
    /// A `.bts` that cannot be used.
    Bts(BtsError),
    /// TurbSim's run for a wind box failed.
    WindBox(Box<WindBoxError>),
    /// A wind box's failure, shared by every case of this run that needs the box.
    Shared(Arc<CampaignError>),
    /// OpenFAST could not be started.
    StartOpenFast { exe: PathBuf, error: std::io::Error },
    /// OpenFAST exited with a failure status.
    OpenFastExit {
        status: ExitStatus,
        log: PathBuf,
        tail: String,
    },
    /// OpenFAST's log lacks "OpenFAST terminated normally".
    OpenFastAbnormal { log: PathBuf, tail: String },
    /// The case's DLL configuration does not load.
    Config(LoadError),
    /// The built-in engine's closed loop stopped.
    Sim(SimError),
    /// The built-in engine's `.out` could not be written.
    Data(DataError),
    /// A case's `.out` is unreadable or incomplete.
    OutFile(OutFileError),
    /// The pitch file lacks blade `blade`'s actual and commanded pitch.
    NoPitch { file: PathBuf, blade: i64 },
    /// The engine panicked (the panic's message).
    Panicked(String),
    /// A figure could not be drawn (the drawing library's message).
    Figure { path: PathBuf, message: String },
    /// `sbatch` could not be run.
    SbatchStart(std::io::Error),
    /// `sbatch` failed: its arguments, exit status and standard error.
    SbatchFailed {
        args: String,
        status: ExitStatus,
        stderr: String,
    },
    /// `sbatch --parsable` printed no job id.
    SbatchNoId { stdout: String },
    /// An error of case `id`.
    Case {
        id: String,
        error: Box<CampaignError>,
    },
}

impl CampaignError {
    /// `cannot <op> '<path>': <error>`.
    pub fn fs(op: FsOp, path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> CampaignError {
        let path = path.into();
        move |error| CampaignError::Fs { op, path, error }
    }

    /// This error, of case `id`.
    pub fn in_case(self, id: &str) -> CampaignError {
        CampaignError::Case {
            id: id.to_string(),
            error: Box::new(self),
        }
    }
}

impl std::fmt::Display for CampaignError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use CampaignError as E;
        match self {
            E::Fs { op, path, error } => {
                write!(f, "cannot {} '{}': {error}", op.verb(), path.display())
            }
            E::Move { from, into, error } => write!(
                f,
                "cannot move '{}' into '{}': {error}",
                from.display(),
                into.display()
            ),
            E::Io(e) => write!(f, "{e}"),
            E::ReadDeck { path, error } => {
                write!(f, "deck file '{}': cannot read: {error}", path.display())
            }
            E::ReadTemplate { path, error } => {
                write!(f, "TurbSim template '{}': cannot read: {error}", path.display())
            }
            E::NotFound { file, path } => {
                let p = path.display();
                match file {
                    Needed::ConfiguredLibrary => write!(
                        f,
                        "openfast.library '{p}': no such file (the DLL every case deck loads)"
                    ),
                    Needed::Library => write!(f, "library '{p}' does not exist"),
                    Needed::OpenFastExecutable => {
                        write!(f, "OpenFAST executable '{p}' does not exist")
                    }
                    Needed::TurbSimExecutable => write!(
                        f,
                        "TurbSim executable '{p}' does not exist (openfast.turbsim.executable or env HYDROPITCH_TURBSIM)"
                    ),
                    Needed::WindFile => write!(
                        f,
                        "wind file '{p}' does not exist (bts_dir holds one .bts per wind speed, class and seed)"
                    ),
                    Needed::DeckFile { key, fst } => {
                        write!(f, "deck file '{p}' ({key} in '{fst}') does not exist")
                    }
                }
            }
            E::Unset(u) => write!(f, "{u}"),
            E::Keyword(e) => write!(f, "{e}"),
            E::Override { key, error } => write!(f, "{key}: {error}"),
            E::UnknownModule { module, fst, known } => write!(
                f,
                "openfast.overrides: no module `{module}` in '{fst}' (known: fst, {})",
                known.join(", ")
            ),
            E::ModuleOff { fst, module, key } => write!(
                f,
                "'{fst}': the case changes {module} but {key}'s module is switched off"
            ),
            E::OutputInterval { dt_s } => write!(
                f,
                "matrix key `builtin_dt_out_s` = {dt_s}: must be at least the controller interval {} s",
                crate::tools::harness::simulate::SIM_DT_S
            ),
            E::PerBoxOverride { key } => write!(
                f,
                "openfast.turbsim.overrides: `{key}` is set per box from the case ({})",
                super::matrix::PER_BOX_KEYS.join(", ")
            ),
            E::TurbModel { file, model } => write!(
                f,
                "{file}: TurbModel = {model}; the boxes need an IEC model (\"IECKAI\" or \"IECVKM\") for the class letter to apply"
            ),
            E::GridWidth { file, value } => {
                write!(f, "{file}: GridWidth `{value}` is not a number")
            }
            E::SteadyBox => write!(f, "steady wind needs no TurbSim box"),
            E::Seed { seed } => write!(
                f,
                "seed {seed} does not fit TurbSim's RandSeed1 (-2147483648 to 2147483647)"
            ),
            E::NoCampaignFolder { case_dir } => {
                write!(f, "no campaign folder above '{}'", case_dir.display())
            }
            E::Bts(e) => write!(f, "{e}"),
            E::WindBox(e) => write!(f, "{e}"),
            E::Shared(e) => write!(f, "{e}"),
            E::StartOpenFast { exe, error } => {
                write!(f, "cannot start OpenFAST '{}': {error}", exe.display())
            }
            E::OpenFastExit { status, log, tail } => write!(
                f,
                "OpenFAST exited with {status} (log '{}': {tail})",
                log.display()
            ),
            E::OpenFastAbnormal { log, tail } => write!(
                f,
                "OpenFAST log '{}' does not say it terminated normally: {tail}",
                log.display()
            ),
            E::Config(e) => write!(f, "{e}"),
            E::Sim(e) => write!(f, "{e}"),
            E::Data(e) => write!(f, "{e}"),
            E::OutFile(e) => write!(f, "{e}"),
            E::NoPitch { file, blade } => write!(
                f,
                "'{}' has no actual and commanded pitch channels of blade {blade} for e_IEBP",
                file.display()
            ),
            E::Panicked(m) => write!(f, "the engine panicked: {m}"),
            E::Figure { path, message } => write!(f, "figure '{}': {message}", path.display()),
            E::SbatchStart(e) => write!(f, "cannot run sbatch (is SLURM installed?): {e}"),
            E::SbatchFailed {
                args,
                status,
                stderr,
            } => write!(f, "sbatch {args} failed ({status}): {stderr}"),
            E::SbatchNoId { stdout } => write!(f, "sbatch printed no job id: `{stdout}`"),
            E::Case { id, error } => write!(f, "case {id}: {error}"),
        }
    }
}

impl std::error::Error for CampaignError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        use CampaignError as E;
        match self {
            E::Fs { error, .. }
            | E::Move { error, .. }
            | E::ReadDeck { error, .. }
            | E::ReadTemplate { error, .. }
            | E::StartOpenFast { error, .. } => Some(error),
            E::Io(e) | E::SbatchStart(e) => Some(e),
            E::Keyword(e) | E::Override { error: e, .. } => Some(e),
            E::Bts(e) => Some(e),
            E::WindBox(e) => Some(e.as_ref()),
            E::Shared(e) => Some(e.as_ref()),
            E::Config(e) => Some(e),
            E::Sim(e) => Some(e),
            E::Data(e) => Some(e),
            E::OutFile(e) => Some(e),
            E::Case { error, .. } => Some(error.as_ref()),
            _ => None,
        }
    }
}

impl From<KeywordError> for CampaignError {
    fn from(e: KeywordError) -> Self {
        CampaignError::Keyword(e)
    }
}

impl From<BtsError> for CampaignError {
    fn from(e: BtsError) -> Self {
        CampaignError::Bts(e)
    }
}

impl From<Unset> for CampaignError {
    fn from(u: Unset) -> Self {
        CampaignError::Unset(u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::error::Error as _;

    #[test]
    fn a_case_error_names_the_case_and_keeps_its_cause() {
        let io = std::io::Error::new(std::io::ErrorKind::PermissionDenied, "denied");
        let e = CampaignError::fs(FsOp::Clear, "/c/cases/x")(io).in_case("x");
        assert_eq!(e.to_string(), "case x: cannot clear '/c/cases/x': denied");
        let inner = e.source().expect("the case error wraps the failure");
        assert_eq!(inner.to_string(), "cannot clear '/c/cases/x': denied");
        assert_eq!(
            inner.source().expect("and the I/O error").to_string(),
            "denied"
        );
    }

    #[test]
    fn an_override_names_the_matrix_key_then_the_file_and_keyword() {
        let e = CampaignError::Override {
            key: "openfast.overrides.ServoDyn".into(),
            error: KeywordError {
                file: "sd.dat".into(),
                key: "PCMod".into(),
                found: 0,
            },
        };
        assert_eq!(
            e.to_string(),
            "openfast.overrides.ServoDyn: sd.dat: keyword `PCMod` not found"
        );
        assert!(e.source().is_some());
    }
}
