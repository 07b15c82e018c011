//! Controller replays through the exported `DISCON` itself, with one avrSWAP array kept
//! across calls as OpenFAST keeps it (through the in-process [`Host`]).

use crate::ffi::host::Host;

use super::io::TraceRow;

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
) -> Result<Replay, String> {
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
) -> Result<Replay, String> {
    if let Some(m) = &moments {
        if m.m_a_nm.len() != trace.len() {
            return Err(format!(
                "{} M_A rows for {} trace rows",
                m.m_a_nm.len(),
                trace.len()
            ));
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
            return Err(format!(
                "call {i} at t = {} s: aviFAIL = {fail}: {text}",
                r.time_s
            ));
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
        return Err(format!("final call: aviFAIL = {fail}: {text}"));
    }
    Ok(out)
}
