//! The panic boundary: the turbine's work in `DISCON` (the registry call: config, session,
//! controller, actuators, log) runs inside [`catch`]. A panic becomes an error message; the
//! turbine instance it happened in is stopped, the host is not. What `DISCON` does before
//! and after it — null checks, reading records 49–51, copying the two strings in and the
//! message out — runs outside the guard; it has no panicking path (every read and write is
//! bounded by a checked length, and nothing there indexes or unwraps).

use std::cell::{Cell, RefCell};
use std::panic::{self, AssertUnwindSafe};
use std::sync::Once;

thread_local! {
    /// Set while this thread runs a guarded body: its panics are reported to the host, not
    /// printed.
    static GUARDED: Cell<bool> = const { Cell::new(false) };
    /// Where the last guarded panic on this thread happened (file:line), for the report.
    static WHERE: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Install, once per process, a panic hook that is silent for panics inside [`catch`] (no
/// "panicked at" line and no backtrace reach the host's stderr: the host gets the message in
/// `avcMSG`) and hands every other panic to the hook that was there before (the host's own, if
/// the host is a Rust program, or the default one).
fn install_quiet_hook() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if GUARDED.with(|g| g.get()) {
                let at = info
                    .location()
                    .map(|l| format!("{}:{}", l.file(), l.line()));
                let _ = WHERE.try_with(|w| w.replace(at));
            } else {
                previous(info);
            }
        }));
    });
}

/// A panic caught at the boundary: the turbine it stopped and the panic's message. Its text
/// is what the host gets in `avcMSG`.
#[derive(Clone, Debug, PartialEq)]
pub struct Panicked {
    /// The turbine's name (`avcOUTNAME`, lossily decoded).
    pub turbine: String,
    /// The panic payload's text, or `unknown panic`.
    pub message: String,
}

impl std::fmt::Display for Panicked {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "hydropitch: internal error in turbine '{}': {}. This turbine's controller is stopped; a status-0 call restarts it. Please report this.",
            self.turbine, self.message
        )
    }
}

impl std::error::Error for Panicked {}

/// Run `f`; on panic, stop the instance `name` and return what happened (for `avcMSG`).
pub fn catch<T>(name: &[u8], f: impl FnOnce() -> T) -> Result<T, Panicked> {
    install_quiet_hook();
    let outer = GUARDED.with(|g| g.replace(true));
    let r = panic::catch_unwind(AssertUnwindSafe(f));
    GUARDED.with(|g| g.set(outer));
    match r {
        Ok(v) => Ok(v),
        Err(payload) => {
            let mut message = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            if let Some(at) = WHERE.with(|w| w.take()) {
                message = format!("{message} (at {at})");
            }
            let p = Panicked {
                turbine: String::from_utf8_lossy(name).into_owned(),
                message,
            };
            let text = p.to_string();
            // Poisoning must not panic in turn.
            let _ = panic::catch_unwind(AssertUnwindSafe(|| super::registry::poison(name, &text)));
            Err(p)
        }
    }
}
