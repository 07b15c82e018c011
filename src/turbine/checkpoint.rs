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
pub const VERSION: u32 = 3;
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
struct File<S> {
    format: String,
    version: u32,
    /// The library that wrote it (informative).
    library: String,
    /// `avcOUTNAME` of the turbine (informative; shown lossily).
    turbine: String,
    log: Option<LogPosition>,
    session: S,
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
    let file = File {
        format: FORMAT.into(),
        version: VERSION,
        library: crate::VERSION.into(),
        turbine: String::from_utf8_lossy(turbine).into_owned(),
        log,
        session: &*session,
    };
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

/// Read a checkpoint: the session (without its log) and where its log stood.
pub fn read(path: &Path) -> Result<(Session, Option<LogPosition>), CheckpointError> {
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
    match serde_json::from_slice::<File<Session>>(&bytes) {
        Ok(f) if f.format == FORMAT && f.version == VERSION => Ok((f.session, f.log)),
        Ok(f) => Err(err(mismatch(f.format, f.version, f.library))),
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
