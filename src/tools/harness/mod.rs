//! The command-line harness's engine, in the library so that tests run exactly what the
//! `hydropitch` binary runs. Owns input parsing and CSV output; no physics of its own.
//!
//! - [`io`]: the one CSV/table reader (optionally gzipped) used by the harness and the tests,
//!   controller traces, command series, and the CSV writers.
//! - [`replay`](mod@replay): recorded or synthetic controller inputs driven through the exported `DISCON`
//!   symbol itself, with an avrSWAP array kept across calls as OpenFAST does.
//! - [`track`](mod@track): the three hydraulic actuators driven by a command series or a step, through
//!   [`HydraulicPlant`](crate::model::actuator::HydraulicPlant), the type the DLL's session advances.
//! - [`presets`]: the Table 7 preset campaign on the stand-alone actuators.
//! - [`accuracy`]: an integrator setting against a fine fixed-step reference (docs/design/performance.md).
//! - [`simulate`]: the closed loop around the DLL's session on the built-in NREL 5-MW rotor.
//! - [`synth`]: synthetic generator-speed, pitch and per-blade M_A inputs for `replay` and
//!   `track`.
//!
//! Further drivers (the closed-loop `simulate`, fault `campaign`s) go beside these as
//! `src/harness/<name>.rs`.

pub mod accuracy;
pub mod io;
pub mod presets;
pub mod replay;
pub mod simulate;
pub mod synth;
pub mod track;

pub use io::{
    builtin_trace, moments_from_table, read_commands, trace_from_out, trace_from_table, CommandRow,
    DataError, Moments, Table, TraceRow, BUILTIN_TRACE_GZ,
};
pub use presets::{preset_campaign, CaseResult};
pub use replay::{
    replay, replay_with_moments, write_replay_csv, Feedback, MomentInput, Replay, ReplayRow,
};
pub use track::{step, step_metrics, track, track_with_moments, write_track_csv, TrackRow};
