//! Error types shared by the configuration loader, the fault specs and the session.
//!
//! Errors format only when they happen; nothing here runs on the per-call hot path.

use std::fmt;

/// A configuration value was rejected. `key` is the dotted path of the offending entry
/// (for example `actuator.hydraulic.p_s_bar` or `faults[1].blade`), `value` the value as
/// written, `reason` what was expected.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError {
    pub key: String,
    pub value: String,
    pub reason: String,
}

impl ConfigError {
    pub fn new(
        key: impl Into<String>,
        value: impl fmt::Display,
        reason: impl Into<String>,
    ) -> Self {
        ConfigError {
            key: key.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "key `{}` = {}: {}", self.key, self.value, self.reason)
    }
}

impl std::error::Error for ConfigError {}
