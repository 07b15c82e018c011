//! The panic boundary: the turbine's work in `DISCON` (the registry call: config, session,
//! controller, actuators, log) runs inside [`catch`]. A panic becomes an error message; the
//! turbine instance it happened in is stopped, the host is not. What `DISCON` does before
//! and after it — null checks, reading records 49–51, copying the two strings in and the
//! message out — runs outside the guard; it has no panicking path (every read and write is
//! bounded by a checked length, and nothing there indexes or unwraps).

use std::panic::{self, AssertUnwindSafe};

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
    match panic::catch_unwind(AssertUnwindSafe(f)) {
        Ok(v) => Ok(v),
        Err(payload) => {
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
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
