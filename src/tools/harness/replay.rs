//! Controller replays through the exported `DISCON` itself, with one avrSWAP array kept
//! across calls as OpenFAST keeps it (through the in-process [`Host`]).

use crate::ffi::host::{Host, HostError};

use std::io::Write;
use std::path::Path;

use super::io::{create, DataError, TraceRow};

/// What the host feeds back in records 4/33/34.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feedback {
    /// The previous call's records 42–44, as OpenFAST does with ElastoDyn `PitchDOF = False`.
    Echo,
    /// The trace's own pitch columns.
    Trace,
}

/// One DISCON call's results.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReplayRow {
    pub time_s: f64,
    pub status: i32,
    pub avi_fail: i32,
    pub pitch_rad: [f64; 3],
    pub gen_torque_nm: f64,
}

/// The result of a replay: every call's outputs and every non-empty message.
pub struct Replay {
    pub rows: Vec<ReplayRow>,
    pub messages: Vec<(usize, i32, String)>,
}

/// Per-blade aerodynamic moments M_A (N·m, positive toward feather), one per trace row, handed
/// to the DLL through its `"records"` source: each call writes M_A / `scale` into `records`
/// (1-based), so that the DLL, which multiplies by `scale`, sees M_A.
#[derive(Clone, Copy, Debug)]
pub struct MomentInput<'a> {
    pub m_a_nm: &'a [[f64; 3]],
    pub records: [usize; 3],
    pub scale: f64,
}

/// Why a replay stopped.
#[derive(Clone, Debug, PartialEq)]
pub enum ReplayError {
    /// The per-blade M_A series and the trace differ in length.
    MomentRows { moments: usize, trace: usize },
    /// The in-process host could not be set up.
    Host(HostError),
    /// `DISCON` returned aviFAIL < 0 at call `call` = (index, time in s), or at the final
    /// call (`None`), with its message.
    Failed {
        call: Option<(usize, f64)>,
        avi_fail: i32,
        message: String,
    },
}

impl std::fmt::Display for ReplayError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReplayError::MomentRows { moments, trace } => {
                write!(f, "{moments} M_A rows for {trace} trace rows")
            }
            ReplayError::Host(e) => std::fmt::Display::fmt(e, f),
            ReplayError::Failed {
                call: Some((i, t_s)),
                avi_fail,
                message,
            } => write!(
                f,
                "call {i} at t = {t_s} s: aviFAIL = {avi_fail}: {message}"
            ),
            ReplayError::Failed {
                call: None,
                avi_fail,
                message,
            } => write!(f, "final call: aviFAIL = {avi_fail}: {message}"),
        }
    }
}

impl std::error::Error for ReplayError {}

impl From<HostError> for ReplayError {
    fn from(e: HostError) -> Self {
        ReplayError::Host(e)
    }
}

/// Replay `trace` through the exported `DISCON`, with one avrSWAP array kept for the whole
/// run (records filled as OpenFAST fills them), status 0 on the first call, 1 after, and a
/// final −1 call. `config` is the parameter file ("" for built-in defaults); `outname` the
/// turbine name (the log goes to `<outname>.hydropitch.out` unless the config says otherwise).
/// Stops at the first call that returns aviFAIL < 0, as OpenFAST does.
pub fn replay(
    trace: &[TraceRow],
    config: &str,
    outname: &str,
    dt_s: f64,
    feedback: Feedback,
) -> Result<Replay, ReplayError> {
    replay_with_moments(trace, None, config, outname, dt_s, feedback)
}

/// [`replay`] with per-blade M_A written into the configured records each call.
pub fn replay_with_moments(
    trace: &[TraceRow],
    moments: Option<MomentInput>,
    config: &str,
    outname: &str,
    dt_s: f64,
    feedback: Feedback,
) -> Result<Replay, ReplayError> {
    if let Some(m) = &moments {
        if m.m_a_nm.len() != trace.len() {
            return Err(ReplayError::MomentRows {
                moments: m.m_a_nm.len(),
                trace: trace.len(),
            });
        }
    }
    let mut h = Host::new(config, outname)?;
    let mut out = Replay {
        rows: Vec::with_capacity(trace.len()),
        messages: Vec::new(),
    };
    for (i, r) in trace.iter().enumerate() {
        let status = if i == 0 { 0 } else { 1 };
        h.set(1, status as f32);
        h.set(2, r.time_s as f32);
        h.set(3, dt_s as f32);
        let pitch = match feedback {
            Feedback::Echo if i > 0 => [h.get(42), h.get(43), h.get(44)],
            _ => [
                r.pitch_rad[0] as f32,
                r.pitch_rad[1] as f32,
                r.pitch_rad[2] as f32,
            ],
        };
        h.set(4, pitch[0]);
        h.set(33, pitch[1]);
        h.set(34, pitch[2]);
        h.set(20, r.gen_speed_radps as f32);
        h.set(21, (r.gen_speed_radps / 97.0) as f32);
        h.set(27, r.wind_mps as f32);
        if let Some(m) = &moments {
            for b in 0..3 {
                let v = if m.scale != 0.0 {
                    m.m_a_nm[i][b] / m.scale
                } else {
                    0.0
                };
                h.set(m.records[b], v as f32);
            }
        }
        let (fail, text) = h.call();
        if !text.is_empty() {
            out.messages.push((i, fail, text.clone()));
        }
        if fail < 0 {
            h.set(1, -1.0);
            h.call();
            return Err(ReplayError::Failed {
                call: Some((i, r.time_s)),
                avi_fail: fail,
                message: text,
            });
        }
        out.rows.push(ReplayRow {
            time_s: r.time_s,
            status,
            avi_fail: fail,
            pitch_rad: [h.get(42) as f64, h.get(43) as f64, h.get(44) as f64],
            gen_torque_nm: h.get(47) as f64,
        });
    }
    h.set(1, -1.0);
    let (fail, text) = h.call();
    if fail < 0 {
        return Err(ReplayError::Failed {
            call: None,
            avi_fail: fail,
            message: text,
        });
    }
    Ok(out)
}

/// Write replay results as CSV: `time_s,status,aviFAIL,pitch1_rad,pitch2_rad,pitch3_rad,gen_torque_Nm`.
pub fn write_replay_csv(path: &Path, r: &Replay) -> Result<(), DataError> {
    let (mut w, io) = create(path)?;
    writeln!(
        w,
        "time_s,status,aviFAIL,pitch1_rad,pitch2_rad,pitch3_rad,gen_torque_Nm"
    )
    .map_err(io)?;
    for x in &r.rows {
        writeln!(
            w,
            "{},{},{},{:.9e},{:.9e},{:.9e},{:.6}",
            x.time_s,
            x.status,
            x.avi_fail,
            x.pitch_rad[0],
            x.pitch_rad[1],
            x.pitch_rad[2],
            x.gen_torque_nm
        )
        .map_err(io)?;
    }
    w.flush().map_err(io)
}
