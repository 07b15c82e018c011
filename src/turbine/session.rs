//! One turbine: the fixed order of a call, shared by the DLL and the harness.
//!
//! Owns one baseline controller, one actuator (ideal, or the three-blade hydraulic plant with
//! its fault schedule), the e_IEBP bookkeeping and the log. It reads and writes the avrSWAP
//! array only through [`Swap`]; it never touches raw pointers or the instance registry.
//!
//! Order of a status-1 call at host time t_k (stated in `docs/reference/abi.md`):
//! 1. read and check the records;
//! 2. hydraulic only: compare the host's measured pitch with the actuator's own angle (warn
//!    once, aviFAIL = 1, when they differ by more than `actuator.host_pitch_tolerance_deg`);
//! 3. hydraulic only: integrate the actuators from t_{k−1} to t_k, holding the previous command
//!    β_C(t_{k−1}) and this call's M_A, with each interval split at fault onsets and ends;
//! 4. run the baseline controller on the measured pitch: the host's (ideal) or the actuator's
//!    actual angle β(t_k) (hydraulic);
//! 5. check every demand (records 42–47) is a finite float32 (else report
//!    [`CallError::NonFinite`] and write nothing, log nothing);
//!    write records 42–44: the new command (ideal) or the actual angle β(t_k) (hydraulic), so a
//!    host with `PitchDOF = False` applies the actuator's angle; the command issued at t_k acts
//!    on the actuator over the next interval (one-interval delay);
//! 6. append a log row.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::config::{ActuatorSetup, AeroMoment, Resolved, MAX_AERO_MOMENT_NM};
use crate::model::actuator::HydraulicPlant;
use crate::model::controller::{BaselineController, Demands, Measurements};
use crate::model::detect::{Monitor, ReactionRow, Reactions};
use crate::output::log::{DetectorRow, Log, Row};
use crate::swap::{CallInputs, CallOutputs, InputError, Swap};

/// The actuator behind the controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Plant {
    Ideal,
    Hydraulic(Box<HydraulicPlant>),
}

/// Largest interval between two calls that the actuators integrate over (s). Hosts call every
/// few to 100 ms; a longer gap means a restart or a broken time record.
pub const MAX_CALL_INTERVAL_S: f64 = 1.0;

/// What went wrong in a call after initialisation.
#[derive(Debug, Clone, PartialEq)]
pub enum CallError {
    Input(InputError),
    TimeBackwards {
        previous_s: f64,
        now_s: f64,
    },
    TimeJump {
        previous_s: f64,
        now_s: f64,
    },
    /// The log could not be written; `alarm`: the message of an alarm this call raised,
    /// which would otherwise go unheard.
    Log {
        error: LogWriteError,
        alarm: Option<String>,
    },
    /// A demand (records 42–47) is not a finite float32 (never expected; reported rather than
    /// sent: no record is written).
    NonFinite {
        what: &'static str,
        time_s: f64,
    },
}

impl std::fmt::Display for CallError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CallError::Input(e) => write!(f, "{e}"),
            CallError::Log { error, alarm: None } => write!(f, "{error}"),
            CallError::Log {
                error,
                alarm: Some(w),
            } => write!(f, "{error} | {w}"),
            CallError::TimeBackwards { previous_s, now_s } => {
                write!(
                    f,
                    "avrSWAP record 2 (time) = {now_s}: time went backwards from {previous_s} s"
                )
            }
            CallError::TimeJump { previous_s, now_s } => write!(
                f,
                "avrSWAP record 2 (time) = {now_s}: {} s since the previous call at {previous_s} s, more than the {MAX_CALL_INTERVAL_S} s the actuators integrate over (restart without status 0?)",
                now_s - previous_s
            ),
            CallError::NonFinite { what, time_s } => write!(
                f,
                "internal error at t = {time_s} s: the {what} became non-finite (as the host's float32); no demand was written"
            ),
        }
    }
}

impl std::error::Error for CallError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            CallError::Input(e) => Some(e),
            CallError::Log { error, .. } => Some(error),
            _ => None,
        }
    }
}

/// A log row that could not be written (a full disk): the file, the call's time and the
/// write's error as the system gave it. The log is stopped after it.
#[derive(Debug, Clone, PartialEq)]
pub struct LogWriteError {
    pub path: PathBuf,
    pub time_s: f64,
    pub error: String,
}

impl std::fmt::Display for LogWriteError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "log file '{}': write failed at t = {} s: {}; rows since the last write are lost (free space, or set \"log\": {{\"enabled\": false}})",
            self.path.display(),
            self.time_s,
            self.error
        )
    }
}

impl std::error::Error for LogWriteError {}

impl From<InputError> for CallError {
    fn from(e: InputError) -> Self {
        CallError::Input(e)
    }
}

/// Why a status-0 call did not start the turbine.
#[derive(Debug)]
pub enum StartError {
    /// A record of the first call is out of range.
    Input(InputError),
    /// `detector.swap_record` lies beyond the host's array.
    DetectorRecord { record: usize, swap_len: usize },
    /// The log file could not be created.
    LogCreate {
        path: PathBuf,
        error: std::io::Error,
    },
    /// The first demand is not finite ([`CallError::NonFinite`]).
    Demand(CallError),
    /// The first log row could not be written.
    LogWrite(LogWriteError),
}

impl std::fmt::Display for StartError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StartError::Input(e) => write!(f, "{e}"),
            StartError::DetectorRecord { record, swap_len } => write!(
                f,
                "detector.swap_record = {record}: the host's avrSWAP array holds only {swap_len} records"
            ),
            StartError::LogCreate { path, error } => write!(
                f,
                "log file '{}': cannot create: {error} (set \"log\": {{\"enabled\": false}} or \"log.path\")",
                path.display()
            ),
            StartError::Demand(e) => write!(f, "{e}"),
            StartError::LogWrite(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for StartError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            StartError::LogCreate { error, .. } => Some(error),
            StartError::LogWrite(e) => Some(e),
            _ => None,
        }
    }
}

impl From<InputError> for StartError {
    fn from(e: InputError) -> Self {
        StartError::Input(e)
    }
}

/// A call that succeeded, possibly with a one-time warning for the host (aviFAIL = 1).
#[derive(Debug, Clone, PartialEq)]
pub struct CallOk {
    pub outputs: CallOutputs,
    pub warning: Option<String>,
}

/// One turbine.
#[derive(Debug, Serialize, Deserialize)]
pub struct Session {
    pub resolved: Resolved,
    pub controller: BaselineController,
    pub plant: Plant,
    /// Host time of the last call (s).
    pub last_time_s: f64,
    /// Last command β_C issued by the controller (rad).
    pub command_rad: [f64; 3],
    /// Simulation time in f64, reconstructed from the host's float32 time record.
    pub clock: crate::swap::clock::HostClock,
    warned_host_pitch: bool,
    #[serde(skip)]
    log: Option<Log>,
    /// Sensors and fault detector (hydraulic, `detector.enabled`); monitoring only. Part of
    /// the checkpoint (noise generator, residual model, CUSUM, windows, latched alarms).
    monitor: Option<Box<Monitor>>,
    /// The reactions to the detector's report (`detector.reactions`; all off by default):
    /// a shutdown in progress. The per-blade PI trims are in the actuators' state.
    #[serde(default)]
    reactions: Reactions,
}

impl Session {
    /// A status-0 call: build the turbine from a resolved configuration and this call's
    /// records, run the controller's first update and write the demands.
    /// `outname` is the host's `avcOUTNAME` (names the default log), `config_file` is used in
    /// the log header only. A log that cannot be created is an error (the message names it).
    pub fn start(
        resolved: Resolved,
        outname: &[u8],
        config_file: &Path,
        swap: &mut Swap,
    ) -> Result<(Session, CallOk), StartError> {
        let inp = swap.read_inputs(0)?;
        let m_a = read_aero_moment(&resolved.aero_moment, swap)?;
        if let (true, ActuatorSetup::Hydraulic(_), Some(r)) = (
            resolved.detector.enabled,
            &resolved.actuator,
            resolved.detector.swap_record,
        ) {
            if r > swap.len() {
                return Err(StartError::DetectorRecord {
                    record: r,
                    swap_len: swap.len(),
                });
            }
        }
        let (s, ok) = Self::start_with(resolved, outname, config_file, &inp, m_a)?;
        swap.write_outputs(&ok.outputs);
        s.write_detector_record(swap);
        Ok((s, ok))
    }

    /// [`Session::start`] on measurements already read and checked (the DTU-style entry
    /// points pass f64 values, not records). Writes nothing to the host.
    pub fn start_with(
        resolved: Resolved,
        outname: &[u8],
        config_file: &Path,
        inp: &CallInputs,
        m_a: [f64; 3],
    ) -> Result<(Session, CallOk), StartError> {
        let mut controller = BaselineController::new(resolved.variant, resolved.rate_limit_from);
        let plant = match &resolved.actuator {
            ActuatorSetup::Ideal => Plant::Ideal,
            ActuatorSetup::Hydraulic(p) => Plant::Hydraulic(Box::new(HydraulicPlant::new(
                p.clone(),
                resolved.faults.clone(),
                resolved.log.iebp_from_s,
                inp.time_s,
                inp.pitch_rad,
                m_a,
            ))),
        };
        let d = controller.initialise(&Measurements {
            time_s: inp.time_s,
            gen_speed_radps: inp.gen_speed_radps,
            pitch_rad: inp.pitch_rad,
        });
        let log = if resolved.log.enabled {
            let path = log_path(&resolved, outname);
            let header = vec![
                format!(
                    "hydropitch {} log for turbine '{}' (config: {})",
                    crate::VERSION,
                    String::from_utf8_lossy(outname),
                    config_file.display()
                ),
                format!(
                    "controller: {}, pitch rate limit from {}; actuator: {}",
                    resolved.variant.config_name(),
                    resolved.rate_limit_from.config_name(),
                    match &resolved.actuator {
                        ActuatorSetup::Ideal => "ideal".to_string(),
                        ActuatorSetup::Hydraulic(_) => "hydraulic".to_string(),
                    }
                ),
            ];
            let hydraulic = matches!(resolved.actuator, ActuatorSetup::Hydraulic(_));
            let detector = hydraulic && resolved.detector.enabled;
            let reactions = detector && resolved.detector.reactions.any();
            Some(
                Log::create_as(
                    &path,
                    hydraulic,
                    detector,
                    reactions,
                    &header,
                    resolved.log.format,
                )
                .map_err(|error| StartError::LogCreate { path, error })?,
            )
        } else {
            None
        };
        let monitor = match &plant {
            Plant::Hydraulic(h) if resolved.detector.enabled => {
                // detector.swap_record is checked against the array in start() (records only).
                Some(Box::new(Monitor::new(
                    &resolved.detector,
                    &h.params,
                    h,
                    d.pitch_rad,
                )))
            }
            _ => None,
        };
        let mut s = Session {
            resolved,
            controller,
            plant,
            last_time_s: inp.time_s,
            command_rad: d.pitch_rad,
            clock: crate::swap::clock::HostClock::start(inp.time_s),
            warned_host_pitch: false,
            log,
            monitor,
            reactions: Reactions::default(),
        };
        let out = s.outputs(&d);
        check_demands(&out, inp.time_s).map_err(StartError::Demand)?;
        s.log_row(inp, &d, m_a).map_err(StartError::LogWrite)?;
        Ok((
            s,
            CallOk {
                outputs: out,
                warning: None,
            },
        ))
    }

    fn outputs(&self, d: &Demands) -> CallOutputs {
        match &self.plant {
            Plant::Ideal => CallOutputs {
                pitch_rad: d.pitch_rad,
                gen_torque_nm: d.gen_torque_nm,
            },
            Plant::Hydraulic(h) => CallOutputs {
                pitch_rad: h.bank.pitch_rad(),
                gen_torque_nm: d.gen_torque_nm,
            },
        }
    }

    /// A status-1 call.
    pub fn step(&mut self, swap: &mut Swap) -> Result<CallOk, CallError> {
        let mut inp = swap.read_inputs(1)?;
        // float32 time stalls in long runs: use the f64 time counted from DT (crate::swap::clock).
        let clock = self.clock.next(inp.time_s, inp.dt_s);
        inp.time_s = clock.now_s();
        let m_a = read_aero_moment(&self.resolved.aero_moment, swap)?;
        match self.step_with(&inp, m_a) {
            Ok(ok) => {
                self.clock = clock;
                swap.write_outputs(&ok.outputs);
                self.write_detector_record(swap);
                Ok(ok)
            }
            Err(e) => {
                if matches!(e, CallError::Log { .. }) {
                    // The state advanced; only the row was lost.
                    self.clock = clock;
                }
                Err(e)
            }
        }
    }

    /// [`Session::step`] on measurements already read, with the time in f64 (the DTU-style
    /// entry points). Writes nothing to the host.
    pub fn step_with(&mut self, inp: &CallInputs, m_a: [f64; 3]) -> Result<CallOk, CallError> {
        let inp = *inp;
        if inp.time_s < self.last_time_s {
            return Err(CallError::TimeBackwards {
                previous_s: self.last_time_s,
                now_s: inp.time_s,
            });
        }
        if inp.time_s - self.last_time_s > MAX_CALL_INTERVAL_S {
            return Err(CallError::TimeJump {
                previous_s: self.last_time_s,
                now_s: inp.time_s,
            });
        }
        let mut warning = None;
        let mut alarms = [None; 3];
        let mut reacted = [None; 3];
        let measured = match &mut self.plant {
            Plant::Ideal => inp.pitch_rad,
            Plant::Hydraulic(h) => {
                if !self.warned_host_pitch {
                    let own = h.bank.pitch_rad();
                    for (b, own_b) in own.iter().enumerate() {
                        // The host echoes the float32 angle we returned last call.
                        let diff = (inp.pitch_rad[b] - own_b).abs();
                        if diff > self.resolved.host_pitch_tolerance_rad {
                            self.warned_host_pitch = true;
                            warning = Some(format!(
                                "hydropitch: at t = {} s the host's pitch of blade {} ({:.4} deg) differs from the hydraulic actuator's angle ({:.4} deg) by more than actuator.host_pitch_tolerance_deg = {}; the host may run its own pitch actuator (OpenFAST: ElastoDyn PitchDOF = False expected). Warned once; the actuator's angle is used.",
                                inp.time_s,
                                b + 1,
                                inp.pitch_rad[b].to_degrees(),
                                own_b.to_degrees(),
                                self.resolved.host_pitch_tolerance_rad.to_degrees()
                            ));
                            break;
                        }
                    }
                }
                h.advance_to(inp.time_s, self.command_rad, m_a);
                if let Some(m) = self.monitor.as_mut() {
                    alarms = m.observe(h, self.command_rad);
                    // With every reaction off (the default) nothing reacts and `reacted`
                    // stays as it is.
                    if self.resolved.detector.reactions.any() {
                        reacted = self.reactions.after_detection(
                            &self.resolved.detector.reactions,
                            &m.detector,
                            h,
                            inp.time_s,
                            self.command_rad,
                        );
                    }
                }
                h.bank.pitch_rad()
            }
        };
        let mut d = self.controller.step(&Measurements {
            time_s: inp.time_s,
            gen_speed_radps: inp.gen_speed_radps,
            pitch_rad: measured,
        });
        if let Plant::Hydraulic(h) = &self.plant {
            self.reactions.shape_demands(
                &self.resolved.detector.reactions,
                inp.time_s - self.last_time_s,
                inp.gen_speed_radps,
                crate::model::controller::constants::PC_REF_SPD_RADPS,
                crate::model::controller::constants::VS_RGN2K_NM_PER_RADPS2
                    * inp.gen_speed_radps
                    * inp.gen_speed_radps,
                h.params.beta_max_rad,
                &mut d.pitch_rad,
                &mut d.gen_torque_nm,
            );
        }
        let out = self.outputs(&d);
        check_demands(&out, inp.time_s)?;
        self.command_rad = d.pitch_rad;
        self.last_time_s = inp.time_s;
        if let (Some(m), Plant::Hydraulic(h)) = (self.monitor.as_mut(), &mut self.plant) {
            m.issue(h, d.pitch_rad);
        }
        for (b, r) in reacted.iter().enumerate() {
            if let (Some(r), None) = (r, alarms[b]) {
                let msg = format!(
                    "hydropitch: blade {} reaction: {r} at t = {:.3} s",
                    b + 1,
                    inp.time_s
                );
                warning = Some(match warning {
                    Some(w) => format!("{w} | {msg}"),
                    None => msg,
                });
            }
        }
        for (b, a) in alarms.iter().enumerate() {
            if let Some(a) = a {
                let mut msg = format!(
                    "hydropitch: fault detected: blade {} {} at t = {:.3} s",
                    b + 1,
                    a.class.name(),
                    a.time_s
                );
                if let Some(r) = reacted[b] {
                    msg.push_str("; reaction: ");
                    msg.push_str(r);
                }
                warning = Some(match warning {
                    Some(w) => format!("{w} | {msg}"),
                    None => msg,
                });
            }
        }
        // The log row before the demands reach the host: a call whose row cannot be written
        // fails and writes no demand (an alarm of this call is named in that message too).
        self.log_row(&inp, &d, m_a)
            .map_err(|error| CallError::Log {
                error,
                alarm: warning.clone(),
            })?;
        Ok(CallOk {
            outputs: out,
            warning,
        })
    }

    /// Append this call's row. A failed write (a full disk) is an error naming the file: the
    /// host hears of it on this call, and on every later one (the log is then stopped).
    fn log_row(
        &mut self,
        inp: &CallInputs,
        d: &Demands,
        m_a: [f64; 3],
    ) -> Result<(), LogWriteError> {
        if self.log.is_none() {
            return Ok(());
        }
        let reactions = self.reaction_rows();
        let Some(log) = self.log.as_mut() else {
            return Ok(());
        };
        let blades = match &self.plant {
            Plant::Ideal => None,
            Plant::Hydraulic(h) => Some(h.snapshot(m_a)),
        };
        let detector = self.monitor.as_ref().map(|m| detector_rows(m));
        let row = Row {
            time_s: inp.time_s,
            gen_speed_radps: inp.gen_speed_radps,
            gen_torque_nm: d.gen_torque_nm,
            beta_cmd_rad: d.pitch_rad,
            beta_meas_rad: inp.pitch_rad,
            blades: blades.as_ref(),
            detector: detector.as_ref(),
            reactions: reactions.as_ref(),
        };
        log.write_row(&row).map_err(|e| LogWriteError {
            path: log.path().to_path_buf(),
            time_s: inp.time_s,
            error: e.to_string(),
        })
    }

    /// The detector's state in `detector.swap_record`: Σ_b FaultClass_b · 16^(b−1).
    fn write_detector_record(&self, swap: &mut Swap) {
        if let (Some(m), Some(r)) = (self.monitor.as_ref(), self.resolved.detector.swap_record) {
            if r <= swap.len() {
                swap.set(r, m.detector.state_code() as f32);
            }
        }
    }

    /// The detector (None when off or with the ideal actuator).
    pub fn monitor(&self) -> Option<&Monitor> {
        self.monitor.as_deref()
    }

    /// The reactions' state (a shutdown in progress).
    pub fn reactions(&self) -> &Reactions {
        &self.reactions
    }

    /// The reaction channels' values per blade (None unless a reaction is switched on and the
    /// detector runs).
    pub fn reaction_rows(&self) -> Option<[ReactionRow; 3]> {
        match (&self.plant, &self.monitor) {
            (Plant::Hydraulic(h), Some(_)) if self.resolved.detector.reactions.any() => {
                Some(self.reactions.rows(h))
            }
            _ => None,
        }
    }

    /// The final (status −1) call: flush and close the log.
    pub fn finish(&mut self) -> std::io::Result<()> {
        if let Some(mut log) = self.log.take() {
            log.finish()?;
        }
        Ok(())
    }

    /// The log, if on (checkpoints write it out and record its position).
    pub fn log_mut(&mut self) -> Option<&mut Log> {
        self.log.as_mut()
    }

    /// Attach a log (a restart reopens the one the checkpoint names).
    pub fn set_log(&mut self, log: Option<Log>) {
        self.log = log;
    }

    /// Where the log goes (None when off).
    pub fn log_path(&self) -> Option<&Path> {
        self.log.as_ref().map(|l| l.path())
    }
}

/// Every demand (records 42–47) as the host will read it, a float32, must be finite: a value
/// that is NaN, infinite or beyond the float32 range is reported and no record is written.
/// Records 45 (= 42) and 46 (0) follow from the checked values.
fn check_demands(out: &CallOutputs, time_s: f64) -> Result<(), CallError> {
    const PITCH: [&str; 3] = [
        "pitch demand of blade 1 (record 42)",
        "pitch demand of blade 2 (record 43)",
        "pitch demand of blade 3 (record 44)",
    ];
    for (what, v) in PITCH.iter().zip(out.pitch_rad) {
        if !(v as f32).is_finite() {
            return Err(CallError::NonFinite { what, time_s });
        }
    }
    if !(out.gen_torque_nm as f32).is_finite() {
        return Err(CallError::NonFinite {
            what: "generator torque demand (record 47)",
            time_s,
        });
    }
    Ok(())
}

/// The default log path: `log.path`, else `<avcOUTNAME>.hydropitch.out` (`.outb` with
/// `log.format` = `"binary"`), else `hydropitch.out` (`.outb`) in the host's working
/// directory.
/// The turbine name is taken as the host's bytes, not decoded.
pub fn log_path<O: AsRef<[u8]> + ?Sized>(r: &Resolved, outname: &O) -> PathBuf {
    if let Some(p) = &r.log.path {
        return PathBuf::from(p);
    }
    let o = outname.as_ref().trim_ascii();
    let ext = r.log.format.extension();
    if o.is_empty() {
        PathBuf::from(format!("hydropitch.{ext}"))
    } else {
        let mut b = o.to_vec();
        b.extend_from_slice(b".hydropitch.");
        b.extend_from_slice(ext.as_bytes());
        crate::config::path_from_bytes(&b)
    }
}

/// M_A per blade for this call, from the configured source (N·m).
pub fn read_aero_moment(src: &AeroMoment, swap: &Swap) -> Result<[f64; 3], InputError> {
    Ok(match *src {
        AeroMoment::Zero => [0.0; 3],
        AeroMoment::Constant(m) => [m; 3],
        AeroMoment::Records(r, scale) => {
            let mut m = [0.0; 3];
            for b in 0..3 {
                if r[b] > swap.len() {
                    return Err(InputError {
                        record: r[b],
                        name: "aero_moment",
                        value: 0.0,
                        reason: "record lies beyond the host's avrSWAP array",
                    });
                }
                m[b] = scale * swap.read_finite(r[b], "aero_moment")?;
                if m[b].abs() > MAX_AERO_MOMENT_NM {
                    return Err(InputError {
                        record: r[b],
                        name: "aero_moment",
                        value: swap.get(r[b]),
                        reason: "|M_A| above 1e8 N·m (after scale): not a blade pitching moment",
                    });
                }
            }
            m
        }
    })
}

/// The detector's log values per blade.
pub fn detector_rows(m: &Monitor) -> [DetectorRow; 3] {
    let d = &m.detector;
    let mut rows = [DetectorRow::default(); 3];
    for (r, b) in rows.iter_mut().zip(d.blades.iter()) {
        *r = DetectorRow {
            residual_m: b.residual_m,
            stat_fraction: b.stat_fraction(&d.settings),
            alarm: u32::from(b.alarm.is_some()),
            fault_class: b.alarm.map_or(0, |a| a.class.0),
            est_spool_m: b.estimates.spool_m,
            est_k_u_m_per_v: b.estimates.k_u_m_per_v,
            est_friction_mps2: b.estimates.friction_mps2,
        };
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;

    const SENTINEL: f32 = 777.0;

    /// An ideal-actuator turbine after a good status-0 call, on a host array `data`.
    fn started(data: &mut [f32]) -> Session {
        let f = Path::new("test.json");
        let r = Config::from_json(
            r#"{"actuator": {"model": "ideal"}, "log": {"enabled": false}}"#,
            f,
        )
        .unwrap()
        .resolve(f)
        .unwrap();
        data[0] = 0.0; // status
        data[2] = 0.0125; // DT
        data[3] = 0.1;
        data[32] = 0.1;
        data[33] = 0.1;
        data[19] = 122.9; // generator speed
        data[60] = 3.0; // blades
        let mut swap = Swap::new(data);
        Session::start(r, b"t", f, &mut swap).unwrap().0
    }

    /// A status-1 call at t = 0.0125 s with records 35–48 preset to a sentinel.
    fn call(s: &mut Session, data: &mut [f32]) -> Result<CallOk, CallError> {
        data[0] = 1.0;
        data[1] = 0.0125;
        for v in &mut data[34..48] {
            *v = SENTINEL;
        }
        s.step(&mut Swap::new(data))
    }

    fn untouched(data: &[f32]) {
        for (i, v) in data[34..48].iter().enumerate() {
            assert_eq!(*v, SENTINEL, "record {} was written", i + 35);
        }
    }

    #[test]
    fn a_non_finite_pitch_demand_is_reported_and_nothing_is_written() {
        let mut data = vec![0.0f32; 200];
        let mut s = started(&mut data);
        // Hold the pitch controller's command (no update due) and make blade 2's non-finite.
        s.controller.pitch.last_time_pc_s = f64::INFINITY;
        s.controller.pitch.pitch_cmd_rad[1] = f64::NAN;
        let e = call(&mut s, &mut data).unwrap_err();
        assert!(
            matches!(e, CallError::NonFinite { what, .. } if what.contains("record 43")),
            "{e}"
        );
        untouched(&data);
    }

    #[test]
    fn a_torque_demand_beyond_float32_is_reported_and_nothing_is_written() {
        let mut data = vec![0.0f32; 200];
        let mut s = started(&mut data);
        // Finite in f64, infinite as the host's float32 record.
        s.controller.torque.last_time_vs_s = f64::INFINITY;
        s.controller.torque.last_gen_torque_nm = 1e39;
        let e = call(&mut s, &mut data).unwrap_err();
        assert!(
            matches!(e, CallError::NonFinite { what, .. } if what.contains("record 47")),
            "{e}"
        );
        untouched(&data);
    }

    #[test]
    fn finite_demands_are_written() {
        let mut data = vec![0.0f32; 200];
        let mut s = started(&mut data);
        call(&mut s, &mut data).unwrap();
        assert!(data[41..47].iter().all(|v| v.is_finite() && *v != SENTINEL));
    }
}
