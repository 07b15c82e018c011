//! One case interface for every engine: given a case and an empty folder, run it and name the
//! response `.out` and the file holding actual and commanded pitch (for e_IEBP).

use std::path::{Path, PathBuf};

use super::error::CampaignError;
use super::matrix::Case;

/// The files a finished run left in its folder.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseOutputs {
    /// Response channels in OpenFAST's names and units (`RotSpeed`, `GenPwr`, `RotThrust`, …).
    pub out: PathBuf,
    /// Actual and commanded pitch per blade (may be the same file as `out`).
    pub pitch: PathBuf,
    /// e_IEBP per blade from TF as the engine measured it at every integration step (the
    /// built-in engine: the DLL's own integral); `None`: computed from `pitch`'s rows.
    pub e_iebp_rad2s: Option<[f64; 3]>,
    /// What the engine wrote into `out` when it wrote that file itself (the built-in
    /// engine): the runner then checks the file on disk against it
    /// ([`crate::output::outfile::Written::verify`]: every byte, by length and digest) instead of
    /// parsing the text again. `None`: the runner reads and parses `out`.
    pub written: Option<crate::output::outfile::Written>,
}

/// One wind file of a campaign's plan.
#[derive(Clone, Debug, PartialEq)]
pub struct WindBox {
    /// `<wind>mps_<class>_s<seed>.bts`.
    pub name: String,
    /// How many of the planned cases use it.
    pub cases: usize,
    pub state: super::turbsim::BoxState,
}

/// The wind files of a plan and where they come from.
#[derive(Clone, Debug, PartialEq)]
pub struct WindPlan {
    /// `TurbSim '…' from template '…' into '…'`, or `the boxes in bts_dir '…'`.
    pub source: String,
    pub boxes: Vec<WindBox>,
}

/// A simulator that runs campaign cases. Engines are shared by the worker threads.
pub trait Engine: Sync {
    /// `builtin` or `openfast`.
    fn name(&self) -> &'static str;
    /// CPU seconds per simulated second, for the plan's estimate.
    fn cost_s_per_sim_s(&self) -> f64;
    /// Checks before any case runs (executables, template files); a message naming what is
    /// missing.
    fn prepare(&self) -> Result<(), CampaignError> {
        Ok(())
    }
    /// Run `case` in `dir` (exists, empty except the runner's `hydropitch.json`, the case's DLL
    /// config). Errors need not name the case: the runner adds it.
    fn run(&self, case: &Case, dir: &Path) -> Result<CaseOutputs, CampaignError>;
    /// For `campaign plan`: the turbulent wind files the unfinished `cases` need and what the
    /// engine will do with each (`out`: the campaign folder when given). `None`: the engine
    /// makes its wind itself (the built-in rotor) or no case is turbulent.
    fn wind_boxes(&self, _out: Option<&Path>, _cases: &[&Case]) -> Option<WindPlan> {
        None
    }
    /// Channels its `.out` must have for the case to count as finished.
    fn required_channels(&self) -> Vec<&'static str> {
        super::metrics::REQUIRED_CHANNELS.to_vec()
    }
    /// The last `.out` row must lie within this of the case's duration (s).
    fn end_tolerance_s(&self) -> f64 {
        0.1
    }
}

/// Which engine the command line asked for.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
pub enum EngineKind {
    Builtin,
    Openfast,
}

impl EngineKind {
    pub fn name(self) -> &'static str {
        match self {
            EngineKind::Builtin => "builtin",
            EngineKind::Openfast => "openfast",
        }
    }
}

/// The case's configuration file, in its folder (the engines point the DLL at it).
pub const CONFIG_FILE: &str = "hydropitch.json";
