//! The panic boundary: the turbine's work in `DISCON` (the registry call: config, session,
//! controller, actuators, log) runs inside [`catch`]. A panic becomes an error message; the
//! turbine instance it happened in is stopped, the host is not. What `DISCON` does before
//! and after it — null checks, reading records 49–51, copying the two strings in and the
//! message out — runs outside the guard; it has no panicking path (every read and write is
//! bounded by a checked length, and nothing there indexes or unwraps).

use std::panic::{self, AssertUnwindSafe};

/// Run `f`; on panic, stop the instance `name` and return the message for `avcMSG`.
pub fn catch<T>(name: &[u8], f: impl FnOnce() -> T) -> Result<T, String> {
    match panic::catch_unwind(AssertUnwindSafe(f)) {
        Ok(v) => Ok(v),
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            let shown = String::from_utf8_lossy(name);
            let text = format!("hydropitch: internal error in turbine '{shown}': {what}. This turbine's controller is stopped; a status-0 call restarts it. Please report this.");
            // Poisoning must not panic in turn.
            let _ = panic::catch_unwind(AssertUnwindSafe(|| super::registry::poison(name, &text)));
            Err(text)
        }
    }
}
