//! The instance registry: one [`Session`] per turbine, keyed by `avcOUTNAME`.
//!
//! This is the only process-wide state in the crate, and the Bladed ABI forces it: the host
//! passes no handle, only the turbine's output name. Lookups take a read lock on the map and
//! then lock just that turbine, so turbines called from parallel threads (FAST.Farm) do not
//! wait on each other. A per-call lookup does not allocate.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, RwLock};

use std::sync::LazyLock;

use crate::config::Config;
use crate::swap::Swap;
use crate::turbine::session::Session;

/// A turbine's slot: running, or stopped by an internal error until the next status-0 call.
#[derive(Debug)]
pub enum Instance {
    Live(Box<Session>),
    Poisoned(String),
}

type Slot = Arc<Mutex<Instance>>;

/// 64-bit FNV-1a (Fowler, Noll, Vo: offset basis 14695981039346656037, prime 1099511628211)
/// over a turbine name's bytes. The registry is looked up on every call with a short key the
/// host controls; SipHash's resistance to chosen colliding keys buys nothing there and cost
/// ≈ 200 instructions a call.
struct NameHasher(u64);

impl Default for NameHasher {
    fn default() -> Self {
        NameHasher(0xcbf2_9ce4_8422_2325)
    }
}

impl Hasher for NameHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

/// FNV-1a of `bytes` alone (the registry's hash without the length the map also writes).
#[cfg(test)]
pub(crate) fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h = NameHasher::default();
    h.write(bytes);
    h.finish()
}

/// Keyed by the host's `avcOUTNAME` bytes, not decoded: two names that differ only in bytes
/// that are not UTF-8 are two turbines.
static REGISTRY: LazyLock<RwLock<Slots>> = LazyLock::new(|| RwLock::new(HashMap::default()));

type Slots = HashMap<Vec<u8>, Slot, BuildHasherDefault<NameHasher>>;

/// Log files of live instances: the file (see [`file_identity`]) → the turbine writing it.
static LOGS: LazyLock<Mutex<HashMap<PathBuf, Vec<u8>>>> =
    LazyLock::new(|| Mutex::new(HashMap::new()));

/// The file a log path names however it is spelt (relative, `..`, symbolic links), or `None`
/// for an existing file that is not a regular one (`/dev/null` may be shared).
pub fn file_identity(p: &Path) -> Option<PathBuf> {
    let abs = if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir()
            .map(|d| d.join(p))
            .unwrap_or_else(|_| p.to_path_buf())
    };
    if let Ok(meta) = std::fs::metadata(&abs) {
        if !meta.is_file() {
            return None;
        }
        if let Ok(c) = std::fs::canonicalize(&abs) {
            return Some(c);
        }
    }
    Some(
        match (
            abs.parent().and_then(|d| std::fs::canonicalize(d).ok()),
            abs.file_name(),
        ) {
            (Some(d), Some(n)) => d.join(n),
            _ => abs,
        },
    )
}

fn forget_logs(name: &[u8]) {
    let mut logs = LOGS.lock().unwrap_or_else(|e| e.into_inner());
    logs.retain(|_, owner| owner.as_slice() != name);
}

/// A turbine name for messages (bytes that are not UTF-8 shown as U+FFFD).
pub struct Name<'a>(pub &'a [u8]);

impl std::fmt::Display for Name<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", String::from_utf8_lossy(self.0))
    }
}

/// What to report to the host.
#[derive(Debug)]
pub struct Reply {
    pub code: i32,
    pub message: Option<String>,
}

impl Reply {
    fn ok() -> Self {
        Reply {
            code: 0,
            message: None,
        }
    }
    fn err(m: String) -> Self {
        Reply {
            code: -1,
            message: Some(m),
        }
    }
}

fn lookup(name: &[u8]) -> Option<Slot> {
    let map = REGISTRY.read().unwrap_or_else(|e| e.into_inner());
    map.get(name).cloned()
}

/// Replace an instance's slot by a stopped one (after a panic).
pub fn poison(name: &[u8], why: &str) {
    forget_logs(name);
    let mut map = REGISTRY.write().unwrap_or_else(|e| e.into_inner());
    map.insert(
        name.to_vec(),
        Arc::new(Mutex::new(Instance::Poisoned(why.to_string()))),
    );
}

/// Take an instance out of the registry (and its log out of the table of live logs). The
/// caller flushes its log ([`Session::finish`]); one dropped without that is flushed by the
/// log's `Drop`, errors unreported.
fn release(name: &[u8]) -> Option<Slot> {
    forget_logs(name);
    let mut map = REGISTRY.write().unwrap_or_else(|e| e.into_inner());
    map.remove(name)
}

/// One DISCON call for turbine `name`. `swap_for(n)` gives a view of the host's array holding
/// at least `n` records.
pub fn call(
    name_bytes: &[u8],
    infile: &[u8],
    swap_for: &mut dyn FnMut(usize) -> Swap<'static>,
) -> Reply {
    let name = name_bytes;
    let nm = Name(name);
    // The view used to read the status ends here, before any other view of the array exists.
    let status = match swap_for(0).status() {
        Ok(s) => s,
        Err(e) => return Reply::err(format!("hydropitch: {e}")),
    };
    match status {
        0 => start(name, infile, swap_for),
        1 => step(name, swap_for),
        -1 => {
            if let Some(slot) = release(name) {
                let mut inst = slot.lock().unwrap_or_else(|e| e.into_inner());
                if let Instance::Live(s) = &mut *inst {
                    if let Err(e) = s.finish() {
                        return Reply::err(format!("hydropitch: turbine '{nm}': cannot flush the log: {e}"));
                    }
                }
            }
            Reply::ok()
        }
        -8 => checkpoint(name, infile),
        -9 => restart(name, infile),
        s => Reply::err(format!("hydropitch: avrSWAP record 1 (status) = {s}: unknown status; expected exactly 0 (first call), 1 (step), -1 (final call), -8 (checkpoint) or -9 (restart)")),
    }
}

fn start(name: &[u8], infile: &[u8], swap_for: &mut dyn FnMut(usize) -> Swap<'static>) -> Reply {
    let nm = Name(name);
    // A re-sent status 0 fully re-initialises: drop (and flush) any previous instance first.
    if let Some(old) = release(name) {
        if let Ok(mut inst) = old.lock() {
            if let Instance::Live(s) = &mut *inst {
                let _ = s.finish();
            }
        }
    }
    let (cfg, path) = match Config::load_bytes(infile) {
        Ok(v) => v,
        Err(e) => return Reply::err(format!("hydropitch: {e}")),
    };
    let resolved = match cfg.resolve(&path) {
        Ok(r) => r,
        Err(e) => return Reply::err(format!("hydropitch: {e}")),
    };
    // Two live turbines must not write (and truncate) one log file: check before creating it,
    // and hold the table until this turbine's entry is in.
    let mut logs = LOGS.lock().unwrap_or_else(|e| e.into_inner());
    let ident = if resolved.log.enabled {
        file_identity(&crate::turbine::session::log_path(&resolved, name))
    } else {
        None
    };
    if let Some(id) = &ident {
        // The parameter file itself (however spelt: both are canonical paths) would be
        // truncated by the log.
        if file_identity(&path).as_ref() == Some(id) {
            return Reply::err(format!(
                "hydropitch: config file '{}': key `log.path` = \"{}\": names the parameter file itself ('{}'), which the log would overwrite; give the log its own file",
                path.display(),
                resolved.log.path.as_deref().unwrap_or(""),
                id.display()
            ));
        }
        if let Some(owner) = logs.get(id) {
            return Reply::err(format!(
                "hydropitch: turbine '{nm}': log file '{}' is already being written by turbine '{}' in this process; give each turbine its own `log.path` (or omit it: the default is <avcOUTNAME>.hydropitch.out)",
                id.display(),
                Name(owner)
            ));
        }
    }
    let mut swap = swap_for(needed_len(&resolved));
    match Session::start(resolved, name, Path::new(&path), &mut swap) {
        Ok((session, _)) => {
            if let Some(id) = ident {
                logs.insert(id, name.to_vec());
            }
            drop(logs);
            let log = session
                .log_path()
                .map(|p| p.display().to_string())
                .unwrap_or_else(|| "off".into());
            let msg = format!(
                "hydropitch {}: turbine '{nm}' initialised from {} (log: {log})",
                crate::VERSION,
                path.display()
            );
            let mut map = REGISTRY.write().unwrap_or_else(|e| e.into_inner());
            map.insert(
                name.to_vec(),
                Arc::new(Mutex::new(Instance::Live(Box::new(session)))),
            );
            Reply {
                code: 0,
                message: Some(msg),
            }
        }
        Err(e) => Reply::err(format!("hydropitch: turbine '{nm}': {e}")),
    }
}

/// Status −8: write this turbine's state to the file named in `accINFILE`. No record is
/// written.
fn checkpoint(name: &[u8], infile: &[u8]) -> Reply {
    let nm = Name(name);
    let Some(slot) = lookup(name) else {
        return Reply::err(format!(
            "hydropitch: checkpoint (status -8) for avcOUTNAME '{nm}', which has no controller instance (no status-0 or -9 call before)"
        ));
    };
    let path = crate::config::path_from_bytes(infile);
    if infile.is_empty() {
        return Reply::err(format!(
            "hydropitch: turbine '{nm}': checkpoint (status -8) needs the checkpoint file name in accINFILE, and it is empty"
        ));
    }
    let mut inst = slot.lock().unwrap_or_else(|e| e.into_inner());
    match &mut *inst {
        Instance::Poisoned(why) => Reply::err(why.clone()),
        Instance::Live(s) => match crate::turbine::checkpoint::write(s, name, &path) {
            Ok(()) => Reply::ok(),
            Err(e) => Reply::err(format!("hydropitch: turbine '{nm}': {e}")),
        },
    }
}

/// Status −9: restore a turbine from the checkpoint named in `accINFILE` (the first call of a
/// new process; replaces any instance of that name). Its log is reopened where it stood and
/// appended to. No record is written.
fn restart(name: &[u8], infile: &[u8]) -> Reply {
    let nm = Name(name);
    let path = crate::config::path_from_bytes(infile);
    // Read first: a bad file leaves a live instance of that name untouched.
    let (mut session, logpos) = match crate::turbine::checkpoint::read(&path, name) {
        Ok(v) => v,
        Err(e) => {
            return Reply::err(format!(
                "hydropitch: turbine '{nm}': restart (status -9): {e}"
            ))
        }
    };
    if let Some(old) = release(name) {
        if let Ok(mut inst) = old.lock() {
            if let Instance::Live(s) = &mut *inst {
                let _ = s.finish();
            }
        }
    }
    let mut logs = LOGS.lock().unwrap_or_else(|e| e.into_inner());
    let mut ident = None;
    if let Some(lp) = &logpos {
        ident = file_identity(&lp.path);
        if let Some(owner) = ident.as_ref().and_then(|id| logs.get(id)) {
            return Reply::err(format!(
                "hydropitch: turbine '{nm}': restart (status -9): log file '{}' is already being written by turbine '{}' in this process",
                lp.path.display(),
                Name(owner)
            ));
        }
        match crate::output::log::Log::reopen(&lp.path, lp.hydraulic, lp.detector, lp.bytes) {
            Ok(l) => session.set_log(Some(l.with_reactions(lp.reactions))),
            Err(e) => {
                return Reply::err(format!(
                    "hydropitch: turbine '{nm}': restart (status -9): log file '{}' cannot be reopened to append at byte {}: {e}",
                    lp.path.display(),
                    lp.bytes
                ))
            }
        }
    }
    if let Some(id) = ident {
        logs.insert(id, name.to_vec());
    }
    drop(logs);
    let t = session.last_time_s;
    let mut map = REGISTRY.write().unwrap_or_else(|e| e.into_inner());
    map.insert(
        name.to_vec(),
        Arc::new(Mutex::new(Instance::Live(Box::new(session)))),
    );
    Reply {
        code: 0,
        message: Some(format!(
            "hydropitch {}: turbine '{nm}' restarted at t = {t} s from checkpoint '{}'",
            crate::VERSION,
            path.display()
        )),
    }
}

fn needed_len(r: &crate::config::Resolved) -> usize {
    match r.aero_moment {
        crate::config::AeroMoment::Records(recs, _) => recs.into_iter().max().unwrap_or(0),
        _ => 0,
    }
}

fn step(name: &[u8], swap_for: &mut dyn FnMut(usize) -> Swap<'static>) -> Reply {
    let nm = Name(name);
    let Some(slot) = lookup(name) else {
        return Reply::err(format!(
            "hydropitch: no controller instance for avcOUTNAME '{nm}': the first call for a turbine must have avrSWAP record 1 (status) = 0"
        ));
    };
    let mut inst = slot.lock().unwrap_or_else(|e| e.into_inner());
    match &mut *inst {
        Instance::Poisoned(why) => Reply::err(why.clone()),
        Instance::Live(s) => {
            #[cfg(test)]
            if name == super::tests::PANIC_NAME.as_bytes() {
                panic!("injected test panic");
            }
            let mut swap = swap_for(needed_len(&s.resolved));
            match s.step(&mut swap) {
                Ok(ok) => match ok.warning {
                    Some(w) => Reply {
                        code: 1,
                        message: Some(w),
                    },
                    None => Reply::ok(),
                },
                Err(e) => Reply::err(format!("hydropitch: turbine '{nm}': {e}")),
            }
        }
    }
}
