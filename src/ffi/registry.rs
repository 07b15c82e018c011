//! The instance registry: one [`Session`] per turbine, keyed by `avcOUTNAME`.
//!
//! This is the only process-wide state in the crate, and the Bladed ABI forces it: the host
//! passes no handle, only the turbine's output name. Lookups take a read lock on the map and
//! then lock just that turbine, so turbines called from parallel threads (FAST.Farm) do not
//! wait on each other. A per-call lookup does not allocate.

use std::collections::HashMap;
use std::path::Path;
use std::sync::{Arc, Mutex, RwLock};

use once_cell::sync::Lazy;

use crate::config::Config;
use crate::session::Session;
use crate::swap::Swap;

/// A turbine's slot: running, or stopped by an internal error until the next status-0 call.
#[derive(Debug)]
pub enum Instance {
    Live(Box<Session>),
    Poisoned(String),
}

type Slot = Arc<Mutex<Instance>>;

static REGISTRY: Lazy<RwLock<HashMap<String, Slot>>> = Lazy::new(|| RwLock::new(HashMap::new()));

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

fn lookup(name: &str) -> Option<Slot> {
    let map = REGISTRY.read().unwrap_or_else(|e| e.into_inner());
    map.get(name).cloned()
}

/// Replace an instance's slot by a stopped one (after a panic).
pub fn poison(name: &str, why: &str) {
    let mut map = REGISTRY.write().unwrap_or_else(|e| e.into_inner());
    map.insert(
        name.to_string(),
        Arc::new(Mutex::new(Instance::Poisoned(why.to_string()))),
    );
}

/// Take an instance out of the registry. The caller flushes its log ([`Session::finish`]);
/// one dropped without that is flushed by the log's `Drop`, errors unreported.
fn release(name: &str) -> Option<Slot> {
    let mut map = REGISTRY.write().unwrap_or_else(|e| e.into_inner());
    map.remove(name)
}

/// One DISCON call for turbine `name`. `swap_for(n)` gives a view of the host's array holding
/// at least `n` records.
pub fn call(name: &str, infile: &str, swap_for: &mut dyn FnMut(usize) -> Swap<'static>) -> Reply {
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
                        return Reply::err(format!("hydropitch: turbine '{name}': cannot flush the log: {e}"));
                    }
                }
            }
            Reply::ok()
        }
        -8 | -9 => Reply::err(format!(
            "hydropitch: avrSWAP record 1 (status) = {status}: checkpoint/restart is not supported by this version; run without checkpoints"
        )),
        s => Reply::err(format!("hydropitch: avrSWAP record 1 (status) = {s}: unknown status; expected 0 (first call), 1 (step) or -1 (final call)")),
    }
}

fn start(name: &str, infile: &str, swap_for: &mut dyn FnMut(usize) -> Swap<'static>) -> Reply {
    // A re-sent status 0 fully re-initialises: drop (and flush) any previous instance first.
    if let Some(old) = release(name) {
        if let Ok(mut inst) = old.lock() {
            if let Instance::Live(s) = &mut *inst {
                let _ = s.finish();
            }
        }
    }
    let (cfg, path) = match Config::load(infile) {
        Ok(v) => v,
        Err(e) => return Reply::err(format!("hydropitch: {e}")),
    };
    let resolved = match cfg.resolve(&path) {
        Ok(r) => r,
        Err(e) => return Reply::err(format!("hydropitch: {e}")),
    };
    let mut swap = swap_for(needed_len(&resolved));
    match Session::start(resolved, name, Path::new(&path), &mut swap) {
        Ok((session, _)) => {
            let log = session
                .log_path()
                .map(|p| p.display().to_string())
                .unwrap_or_else(|| "off".into());
            let msg = format!(
                "hydropitch {}: turbine '{name}' initialised from {} (log: {log})",
                crate::VERSION,
                path.display()
            );
            let mut map = REGISTRY.write().unwrap_or_else(|e| e.into_inner());
            map.insert(
                name.to_string(),
                Arc::new(Mutex::new(Instance::Live(Box::new(session)))),
            );
            Reply {
                code: 0,
                message: Some(msg),
            }
        }
        Err(e) => Reply::err(format!("hydropitch: turbine '{name}': {e}")),
    }
}

fn needed_len(r: &crate::config::Resolved) -> usize {
    match r.aero_moment {
        crate::config::AeroMoment::Records(recs, _) => recs.into_iter().max().unwrap_or(0),
        _ => 0,
    }
}

fn step(name: &str, swap_for: &mut dyn FnMut(usize) -> Swap<'static>) -> Reply {
    let Some(slot) = lookup(name) else {
        return Reply::err(format!(
            "hydropitch: no controller instance for avcOUTNAME '{name}': the first call for a turbine must have avrSWAP record 1 (status) = 0"
        ));
    };
    let mut inst = slot.lock().unwrap_or_else(|e| e.into_inner());
    match &mut *inst {
        Instance::Poisoned(why) => Reply::err(why.clone()),
        Instance::Live(s) => {
            #[cfg(test)]
            if name == super::tests::PANIC_NAME {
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
                Err(e) => Reply::err(format!("hydropitch: turbine '{name}': {e}")),
            }
        }
    }
}
