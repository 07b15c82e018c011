//! `hydropitch campaign`: the paper's fault study (Cho et al. 2020 §4) as a matrix of cases run
//! by an engine (the built-in rotor or OpenFAST), locally on a worker pool or as a SLURM job
//! array, resumable, and summarised into the paper's metrics and figures. See
//! `docs/guide/campaigns.md`.
//!
//! - [`matrix`]: the matrix file (every key optional, defaults = the paper's study) → cases;
//! - [`engine`]: the one case interface both engines implement; [`builtin`], [`openfast`]
//!   (with [`turbsim`] making its turbulent wind boxes);
//! - [`runner`]: case folders, the worker pool, "finished" = output complete and checked;
//! - [`metrics`]: per-case statistics after the fault time from a `.out` ([`crate::output::outfile`]);
//! - [`summary`], [`figures`]: eqs 22–24, expected maxima, spread over seeds, SVG bars;
//! - [`calibrate`]: `hydropitch calibrate`, fault magnitudes against e_IEBP targets (Figure 10);
//! - [`slurm`]: job-array scripts and submission; [`cli`]: the command line;
//! - [`error`]: [`CampaignError`], what every step above returns when it fails.

pub mod bts;
pub mod builtin;
pub mod calibrate;
pub mod cli;
pub mod deck;
pub mod engine;
pub mod error;
pub mod figures;
pub mod matrix;
pub mod metrics;
pub mod openfast;
pub mod runner;
pub mod slurm;
pub mod summary;
pub mod turbsim;

pub use engine::{CaseOutputs, Engine, EngineKind};
pub use error::{CampaignError, KeywordError};
pub use matrix::{Case, Matrix, MatrixError};

/// `p` made absolute against the current directory (left as it is when that cannot be read):
/// the one home for the case decks', the boxes' and the command line's paths.
pub(crate) fn abs(p: &std::path::Path) -> std::path::PathBuf {
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir()
            .map(|d| d.join(p))
            .unwrap_or_else(|_| p.to_path_buf())
    }
}
