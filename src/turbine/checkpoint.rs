//! Checkpoint and restart (OpenFAST status −8 / −9).
//!
//! On status −8 the complete state of one turbine — configuration, controller, the three
//! actuators with their fault schedule and e_IEBP bookkeeping, the clock, and where its log
//! stands — is written to the file the host names in `accINFILE` (OpenFAST:
//! `<root>.<step>.dll.chkp`). On status −9, the first call of a new process (`openfast
//! -restart`, no status-0 call before it), that file is read back and the turbine goes on as if
//! it had never stopped: the log is cut back to where it stood at the checkpoint and appended to,
//! so it reads as the uninterrupted run's.
//!
//! Format: JSON through serde, with `format` and `version` first. Floats are written in their
//! shortest round-trip form and read back exactly (serde_json's `float_roundtrip`), so a
//! restart continues bit for bit. A file of another format version, truncated, damaged or
//! missing is an error naming the file, never a crash. The file is written to a temporary name
//! beside it and renamed into place, so a crash while writing leaves no half checkpoint under
//! the real name; every handle is closed before the call returns.
//!
//! Owns the file format only; the registry decides when to call it.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::turbine::session::Session;

/// The `format` field of every checkpoint file.
pub const FORMAT: &str = "hydropitch-checkpoint";
/// The format version this library writes and reads. Bump it whenever [`Session`] or anything
/// inside it changes shape.
pub const VERSION: u32 = 4;
/// Largest checkpoint file read (bytes); a real one is some tens of kB.
pub const MAX_BYTES: u64 = 64 << 20;

/// Where the turbine's log stood at the checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LogPosition {
    pub path: PathBuf,
    /// Length of the log file at the checkpoint (bytes; everything written out).
    pub bytes: u64,
    pub hydraulic: bool,
    /// The log carries the detector's channels.
    pub detector: bool,
    /// The log carries the reaction channels (`detector.reactions`).
    #[serde(default)]
    pub reactions: bool,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct File<S> {
    format: String,
    version: u32,
    /// The library that wrote it (informative).
    library: String,
    /// `avcOUTNAME` of the turbine (shown lossily); a restart under another name is refused.
    turbine: String,
    /// [`digest`] of everything else in the file: any edit is detected.
    integrity: String,
    log: Option<LogPosition>,
    session: S,
}

/// FNV-1a (64 bits) of the file's content without its `integrity` field, in canonical form
/// (serde_json's sorted-key printing of the parsed tree; every f64 in shortest round-trip
/// form, so parsing and printing again gives the same bytes), as 16 hex digits. Not a
/// defence against a forger (who can recompute it), but any edit by hand or any damage to a
/// value is detected.
fn digest(v: &serde_json::Value) -> String {
    let bytes = serde_json::to_vec(v).unwrap_or_default();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// Largest magnitude of any floating-point number in a restored state. Every physical value
/// of the model is far below it (the largest parameters are the bulk modulus, ≤ 1e10 Pa, and
/// the pitch damping, ≤ 1e10 N·m·s/rad); 1e300 or 1e308 is damage.
pub const MAX_STATE_MAGNITUDE: f64 = 1.0e20;

/// The first floating-point number in `v` (a parsed state) that is beyond
/// [`MAX_STATE_MAGNITUDE`], with its dotted path.
fn huge_number(v: &serde_json::Value, path: &str) -> Option<(String, f64)> {
    use serde_json::Value;
    match v {
        Value::Number(n) if n.is_f64() => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            (!(x.abs() <= MAX_STATE_MAGNITUDE)).then(|| (path.to_string(), x))
        }
        Value::Array(a) => a
            .iter()
            .enumerate()
            .find_map(|(i, e)| huge_number(e, &format!("{path}[{i}]"))),
        Value::Object(o) => o.iter().find_map(|(k, e)| {
            let sub = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            huge_number(e, &sub)
        }),
        _ => None,
    }
}

/// The restored state's parameters pass the configuration's bounds and its state lies within
/// physical ones (`docs/abi.md`, "Checkpoint files"); `Err((field, value, reason))` names the
/// first that does not.
fn check_state(s: &Session) -> Result<(), (String, f64, String)> {
    use crate::model::actuator::params::{
        KP_LIMIT, STEP_FLOOR_S, STEP_MAX_LIMIT_S, SUBSTEP_MAX_LIMIT_S, TI_MAX_S, TI_MIN_S,
        TOL_FLOOR,
    };
    let bad = |f: &str, v: f64, r: &str| Err((f.to_string(), v, r.to_string()));
    let within = |f: &str, v: f64, lo: f64, hi: f64| -> Result<(), (String, f64, String)> {
        if v.is_finite() && v >= lo && v <= hi {
            Ok(())
        } else {
            bad(f, v, &format!("outside [{lo:e}, {hi:e}]"))
        }
    };
    let crate::turbine::session::Plant::Hydraulic(h) = &s.plant else {
        return Ok(());
    };
    let p = &h.params;
    let f = "session.plant.Hydraulic.params.plant";
    within(&format!("{f}.rtol"), p.rtol, 0.0, 0.01)?;
    if p.rtol != 0.0 && p.rtol < TOL_FLOOR {
        return bad(&format!("{f}.rtol"), p.rtol, "must be 0 or at least 1e-10");
    }
    within(&format!("{f}.atol"), p.atol, TOL_FLOOR, 0.01)?;
    within(
        &format!("{f}.step_max_s"),
        p.step_max_s,
        STEP_FLOOR_S,
        STEP_MAX_LIMIT_S,
    )?;
    within(
        &format!("{f}.substep_max_s"),
        p.substep_max_s,
        STEP_FLOOR_S,
        SUBSTEP_MAX_LIMIT_S,
    )?;
    within(
        "session.plant.Hydraulic.params.pi.kp",
        p.pi.kp,
        f64::MIN_POSITIVE,
        KP_LIMIT,
    )?;
    within(
        "session.plant.Hydraulic.params.pi.ti_s",
        p.pi.ti_s,
        TI_MIN_S,
        TI_MAX_S,
    )?;
    within(&format!("{f}.p_s_pa"), p.p_s_pa, 1.0, 1000.0e5)?;
    within(&format!("{f}.p_r_pa"), p.p_r_pa, 0.0, p.p_s_pa)?;
    within(&format!("{f}.relief_pa"), p.relief_pa, p.p_s_pa, 2000.0e5)?;
    within(&format!("{f}.p_min_pa"), p.p_min_pa, -1.0e5, p.p_r_pa)?;
    for (k, v) in [
        ("a_a_m2", p.a_a_m2),
        ("a_b_m2", p.a_b_m2),
        ("v_a0_m3", p.v_a0_m3),
        ("v_b0_m3", p.v_b0_m3),
        ("k_q_m2_per_s_per_sqrt_pa", p.k_q_m2_per_s_per_sqrt_pa),
        ("sqrt_reg_pa", p.sqrt_reg_pa),
        ("k_u_m_per_v", p.k_u_m_per_v),
        ("omega_vs_radps", p.omega_vs_radps),
        ("zeta_vs", p.zeta_vs),
        ("x_vs_max_m", p.x_vs_max_m),
        ("u_max_v", p.u_max_v),
        ("e_eff_pa", p.e_eff_pa),
        ("j_bp_kgm2", p.j_bp_kgm2),
    ] {
        if !(v > 0.0 && v <= MAX_STATE_MAGNITUDE) {
            return bad(&format!("{f}.{k}"), v, "must be finite and > 0");
        }
    }
    within(
        &format!("{f}.beta_min_rad"),
        p.beta_min_rad,
        -45f64.to_radians(),
        135f64.to_radians(),
    )?;
    within(
        &format!("{f}.beta_max_rad"),
        p.beta_max_rad,
        p.beta_min_rad,
        135f64.to_radians(),
    )?;
    // The state: angles within the end stops, pressures between the anti-cavitation floor and
    // the relief setting, the spool within its stroke, each with a margin of 1 % of the range
    // (what one integrator step past a bound can leave before the projection).
    let bmargin = 0.01 * (p.beta_max_rad - p.beta_min_rad);
    let pmargin = 0.01 * p.relief_pa;
    for (b, st) in h.bank.blades.iter().enumerate() {
        let g = format!("session.plant.Hydraulic.bank.blades[{b}]");
        within(
            &format!("{g}.beta_rad"),
            st.beta_rad,
            p.beta_min_rad - bmargin,
            p.beta_max_rad + bmargin,
        )?;
        within(
            &format!("{g}.p_a_pa"),
            st.p_a_pa,
            p.p_min_pa.min(0.0) - pmargin,
            p.relief_pa + pmargin,
        )?;
        within(
            &format!("{g}.p_b_pa"),
            st.p_b_pa,
            p.p_min_pa.min(0.0) - pmargin,
            p.relief_pa + pmargin,
        )?;
        within(
            &format!("{g}.x_vs_m"),
            st.x_vs_m,
            -1.01 * p.x_vs_max_m,
            1.01 * p.x_vs_max_m,
        )?;
        within(
            &format!("{g}.u_v"),
            st.u_v,
            -1.01 * p.u_max_v,
            1.01 * p.u_max_v,
        )?;
        within(
            &format!("{g}.sq_err_integral_rad2s"),
            st.sq_err_integral_rad2s,
            0.0,
            MAX_STATE_MAGNITUDE,
        )?;
    }
    for (b, &c) in s.command_rad.iter().enumerate() {
        within(
            &format!("session.command_rad[{b}]"),
            c,
            -2.0 * std::f64::consts::PI,
            2.0 * std::f64::consts::PI,
        )?;
    }
    Ok(())
}

#[derive(Deserialize)]
struct Header {
    format: String,
    version: u32,
    #[serde(default)]
    library: String,
}

/// Why a checkpoint was not written or not read. The messages name the checkpoint file (or
/// the log file that could not be written out); the DLL passes them to the host in `avcMSG`.
#[derive(Debug)]
pub struct CheckpointError {
    /// The checkpoint file.
    pub path: PathBuf,
    pub kind: CheckpointErrorKind,
}

/// What went wrong with a checkpoint ([`CheckpointError`]).
#[derive(Debug)]
pub enum CheckpointErrorKind {
    /// Writing: the file exists and is not a regular file.
    ExistsNotRegular,
    /// Writing: the file exists and is not a checkpoint (the parameter file?).
    ExistsNotCheckpoint,
    /// Writing: the turbine's log could not be written out first.
    LogFlush { log: PathBuf, error: std::io::Error },
    /// Writing: the state could not be encoded.
    Encode(serde_json::Error),
    /// Writing: creating, writing or renaming the file failed.
    Write(std::io::Error),
    /// Reading: the file could not be read.
    Read(std::io::Error),
    /// Reading: not a regular file.
    NotRegular,
    /// Reading: larger than [`MAX_BYTES`].
    TooLarge { bytes: u64 },
    /// Reading: the JSON ends early (the file was not completely written).
    Truncated {
        bytes: usize,
        error: serde_json::Error,
    },
    /// Reading: JSON, but not a checkpoint of this format.
    Unreadable(serde_json::Error),
    /// Reading: another format name.
    Format(String),
    /// Reading: another version of this format.
    Version { version: u32, library: String },
    /// Reading: the content does not match its `integrity` digest (edited or damaged).
    Integrity { stored: String, computed: String },
    /// Reading: written for another turbine (`avcOUTNAME`).
    OtherTurbine {
        written_for: String,
        restarting: String,
    },
    /// Reading: a restored value is out of its bounds.
    Invalid {
        field: String,
        value: f64,
        reason: String,
    },
}

impl std::fmt::Display for CheckpointError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use CheckpointErrorKind::*;
        if let LogFlush { log, error } = &self.kind {
            return write!(
                f,
                "checkpoint: log file '{}' cannot be written out: {error}",
                log.display()
            );
        }
        write!(f, "checkpoint file '{}': ", self.path.display())?;
        match &self.kind {
            ExistsNotRegular => write!(f, "exists and is not a regular file; not replaced"),
            ExistsNotCheckpoint => write!(
                f,
                "exists and is not a hydropitch checkpoint (the parameter file?); not replaced"
            ),
            LogFlush { .. } => unreachable!("written above"),
            Encode(e) => write!(f, "cannot encode the state: {e}"),
            Write(e) => write!(f, "cannot write: {e}"),
            Read(e) => write!(f, "cannot read: {e}"),
            NotRegular => write!(f, "not a regular file"),
            TooLarge { bytes } => write!(f, "{bytes} bytes, more than a checkpoint can be"),
            Truncated { bytes, error } => write!(
                f,
                "truncated ({bytes} bytes; {error}): the checkpoint was not completely written"
            ),
            Unreadable(e) => write!(f, "not a readable hydropitch checkpoint: {e}"),
            Format(format) => write!(f, "not a hydropitch checkpoint (format '{format}')"),
            Version { version, library } => write!(
                f,
                "checkpoint format version {version} (written by hydropitch {library}); this library (hydropitch {}) reads version {VERSION}: restart with the library that wrote it",
                crate::VERSION
            ),
            Integrity { stored, computed } => write!(
                f,
                "its content does not match its integrity digest (stored '{stored}', computed '{computed}'): the file was edited or damaged; restart from an unmodified checkpoint"
            ),
            OtherTurbine { written_for, restarting } => write!(
                f,
                "written for turbine '{written_for}', not for '{restarting}' (avcOUTNAME): restart each turbine from its own checkpoint"
            ),
            Invalid { field, value, reason } => {
                write!(f, "field `{field}` = {value:e}: {reason}; not restored")
            }
        }
    }
}

impl std::error::Error for CheckpointError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        use CheckpointErrorKind::*;
        match &self.kind {
            LogFlush { error, .. } | Write(error) | Read(error) => Some(error),
            Encode(e) | Unreadable(e) | Truncated { error: e, .. } => Some(e),
            _ => None,
        }
    }
}

/// Write `session`'s state to `path`. The log is written out first, so that its position is
/// exact.
pub fn write(session: &mut Session, turbine: &[u8], path: &Path) -> Result<(), CheckpointError> {
    let err = |kind| CheckpointError {
        path: path.to_path_buf(),
        kind,
    };
    // Renaming over a device or a folder (accINFILE = /dev/null, a working folder) would
    // replace it: only a regular file, or a new one, is written.
    // Nor is any other file replaced: a host that sends status -8 with the parameter file's
    // name must not destroy the user's configuration.
    if let Ok(m) = std::fs::symlink_metadata(path) {
        if !m.is_file() {
            return Err(err(CheckpointErrorKind::ExistsNotRegular));
        }
        if !is_checkpoint(path) {
            return Err(err(CheckpointErrorKind::ExistsNotCheckpoint));
        }
    }
    let log = match session.log_mut() {
        Some(l) => {
            l.finish().map_err(|error| {
                err(CheckpointErrorKind::LogFlush {
                    log: l.path().to_path_buf(),
                    error,
                })
            })?;
            Some(LogPosition {
                path: l.path().to_path_buf(),
                bytes: l.written_bytes(),
                hydraulic: l.is_hydraulic(),
                detector: l.has_detector(),
                reactions: l.has_reactions(),
            })
        }
        None => None,
    };
    let mut file = File {
        format: FORMAT.into(),
        version: VERSION,
        library: crate::VERSION.into(),
        turbine: String::from_utf8_lossy(turbine).into_owned(),
        integrity: String::new(),
        log,
        session: &*session,
    };
    let mut tree = serde_json::to_value(&file).map_err(|e| err(CheckpointErrorKind::Encode(e)))?;
    if let Some(o) = tree.as_object_mut() {
        o.remove("integrity");
    }
    file.integrity = digest(&tree);
    drop(tree);
    let bytes = serde_json::to_vec(&file).map_err(|e| err(CheckpointErrorKind::Encode(e)))?;
    let tmp = {
        let mut name = path.file_name().unwrap_or_default().to_os_string();
        name.push(".hydropitch-tmp");
        path.with_file_name(name)
    };
    let res = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(&bytes)?;
        f.flush()?;
        drop(f);
        std::fs::rename(&tmp, path)
    })();
    res.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        err(CheckpointErrorKind::Write(e))
    })
}

/// Whether the file starts as a checkpoint this library writes.
fn is_checkpoint(path: &Path) -> bool {
    let head = format!("{{\"format\":\"{FORMAT}\"");
    let mut buf = vec![0u8; head.len()];
    std::fs::File::open(path)
        .and_then(|mut f| f.read_exact(&mut buf))
        .is_ok()
        && buf == head.as_bytes()
}

/// Read a checkpoint: the session (without its log) and where its log stood. `turbine` is
/// the restarting turbine's `avcOUTNAME`: a checkpoint written for another is refused. The
/// content must match its integrity digest, and the restored parameters and state must lie
/// within their bounds.
pub fn read(
    path: &Path,
    turbine: &[u8],
) -> Result<(Session, Option<LogPosition>), CheckpointError> {
    use CheckpointErrorKind as K;
    let err = |kind| CheckpointError {
        path: path.to_path_buf(),
        kind,
    };
    let meta = std::fs::metadata(path).map_err(|e| err(K::Read(e)))?;
    if !meta.is_file() {
        return Err(err(K::NotRegular));
    }
    if meta.len() > MAX_BYTES {
        return Err(err(K::TooLarge { bytes: meta.len() }));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_BYTES + 1).read_to_end(&mut bytes))
        .map_err(|e| err(K::Read(e)))?;
    let parsed = serde_json::from_slice::<serde_json::Value>(&bytes).and_then(|mut tree| {
        let h = Header::deserialize(&tree)?;
        if h.format != FORMAT || h.version != VERSION {
            return Ok(Err(err(mismatch(h.format, h.version, h.library))));
        }
        let stored = tree.as_object_mut().and_then(|o| o.remove("integrity"));
        let computed = digest(&tree);
        let stored = match stored {
            Some(serde_json::Value::String(s)) => s,
            Some(other) => other.to_string(),
            None => "none".into(),
        };
        if stored != computed {
            return Ok(Err(err(K::Integrity { stored, computed })));
        }
        if let Some((field, value)) = huge_number(&tree, "") {
            return Ok(Err(err(K::Invalid {
                field,
                value,
                reason: format!("beyond ±{MAX_STATE_MAGNITUDE:e}, no value of this model"),
            })));
        }
        if let Some(o) = tree.as_object_mut() {
            o.insert("integrity".into(), serde_json::Value::String(stored));
        }
        let f = File::<Session>::deserialize(tree)?;
        let restarting = String::from_utf8_lossy(turbine).into_owned();
        if f.turbine != restarting {
            return Ok(Err(err(K::OtherTurbine {
                written_for: f.turbine,
                restarting,
            })));
        }
        if let Err((field, value, reason)) = check_state(&f.session) {
            return Ok(Err(err(K::Invalid {
                field,
                value,
                reason,
            })));
        }
        Ok(Ok((f.session, f.log)))
    });
    match parsed {
        Ok(r) => r,
        Err(e) => match serde_json::from_slice::<Header>(&bytes) {
            Ok(h) if h.format != FORMAT || h.version != VERSION => {
                Err(err(mismatch(h.format, h.version, h.library)))
            }
            _ if e.is_eof() => Err(err(K::Truncated {
                bytes: bytes.len(),
                error: e,
            })),
            _ => Err(err(K::Unreadable(e))),
        },
    }
}

fn mismatch(format: String, version: u32, library: String) -> CheckpointErrorKind {
    if format != FORMAT {
        CheckpointErrorKind::Format(format)
    } else {
        CheckpointErrorKind::Version { version, library }
    }
}
