//! The JSON parameter file named by `accINFILE`, and its validation into resolved parameters.
//!
//! Owns the file format (top-level keys `controller`, `actuator`, `faults`, `aero_moment`,
//! `log`; unknown keys rejected at every level; units in key names, degrees only where a key
//! says `_deg`) and the messages that name the file, key and value when something is wrong.
//! An empty file name means built-in defaults. Runs once per initialisation, never per call.
//! Every key, unit, default and source is documented in `docs/reference/configuration.md`.

use std::fmt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::model::actuator::HydraulicParams;
use crate::model::controller::{RateLimitFrom, Variant};
use crate::model::faults::{FaultEntry, FaultKind, FaultLimits, FaultSet, PresetDef};
use crate::swap::{MAX_USER_RECORD, MIN_SWAP_LEN};
use crate::util::error::ConfigError;

/// Largest |M_A| accepted from avrSWAP records or a configured constant (N·m); the 5-MW
/// blade sees tens of kN·m.
pub const MAX_AERO_MOMENT_NM: f64 = 1.0e8;

pub mod hydraulic;
pub use hydraulic::HydraulicConfig;

/// The whole file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    pub controller: ControllerConfig,
    pub actuator: ActuatorConfig,
    pub faults: Vec<FaultEntry>,
    /// Named fault magnitudes for `faults[i].preset` (e.g. `hydropitch calibrate`'s
    /// `fault_presets.json` for this actuator); they replace the built-in calibrated presets
    /// of the same name.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub fault_presets: Vec<PresetDef>,
    pub aero_moment: AeroMomentConfig,
    pub log: LogConfig,
    /// Online fault detection (`docs/design/detector.md`).
    pub detector: crate::model::detect::DetectorConfig,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerConfig {
    pub variant: Variant,
    pub pitch_rate_limit_from: RateLimitFrom,
}

/// Which actuator sits between the controller's command and the blade.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ActuatorModel {
    /// Demand = command: the DLL is a pure baseline controller.
    #[serde(rename = "ideal")]
    Ideal,
    /// Three hydraulic actuators of Cho et al. 2020 (default).
    #[default]
    #[serde(rename = "hydraulic")]
    Hydraulic,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorConfig {
    pub model: ActuatorModel,
    /// Warn once (aviFAIL = 1) when the host's measured pitch differs from the actuator's
    /// own angle by more than this (deg). Hydraulic model only.
    pub host_pitch_tolerance_deg: f64,
    pub hydraulic: HydraulicConfig,
}

impl Default for ActuatorConfig {
    fn default() -> Self {
        ActuatorConfig {
            model: ActuatorModel::default(),
            host_pitch_tolerance_deg: 0.1,
            hydraulic: HydraulicConfig::default(),
        }
    }
}

/// Source of the aerodynamic pitching moment M_A of eq 10 (positive toward feather).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "source", deny_unknown_fields)]
pub enum AeroMomentConfig {
    /// M_A = 0 (default; OpenFAST sends no pitching moment).
    #[default]
    #[serde(rename = "zero")]
    Zero,
    /// The same constant M_A on every blade (N·m).
    #[serde(rename = "constant")]
    Constant { m_a_nm: f64 },
    /// M_A of blades 1–3 read from these avrSWAP records (1-based), times `scale`.
    #[serde(rename = "records")]
    Records {
        records: [usize; 3],
        #[serde(default = "one")]
        scale: f64,
    },
}

fn one() -> f64 {
    1.0
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LogConfig {
    /// Write the per-turbine log (default true).
    pub enabled: bool,
    /// Log file path; default `<avcOUTNAME>.hydropitch.out` (or `hydropitch.out` when the host
    /// gives no name). A relative path is taken from the host's working directory.
    pub path: Option<String>,
    /// Start of the e_IEBP window (eq 22), s. Default: the first fault onset on that blade, else
    /// the first onset on any blade, else 0.
    pub iebp_from_s: Option<f64>,
    /// `"text"` (OpenFAST's `.out` layout, the default) or `"binary"` (OpenFAST's compressed
    /// `.outb`, written when the run ends from the rows kept in `<log>.rows`; see
    /// `src/output/log.rs`). The default path's extension follows it.
    pub format: crate::util::out_format::OutFormat,
}

impl Default for LogConfig {
    fn default() -> Self {
        LogConfig {
            enabled: true,
            path: None,
            iebp_from_s: None,
            format: crate::util::out_format::OutFormat::Text,
        }
    }
}

/// M_A source, validated.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum AeroMoment {
    Zero,
    Constant(f64),
    Records([usize; 3], f64),
}

/// The actuator, resolved.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum ActuatorSetup {
    Ideal,
    Hydraulic(Box<HydraulicParams>),
}

/// A validated configuration, ready to build a session.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Resolved {
    pub variant: Variant,
    pub rate_limit_from: RateLimitFrom,
    pub actuator: ActuatorSetup,
    pub host_pitch_tolerance_rad: f64,
    pub faults: FaultSet,
    pub aero_moment: AeroMoment,
    pub log: LogConfig,
    pub detector: crate::model::detect::DetectorConfig,
}

/// Anything that stops a configuration from loading.
#[derive(Debug, Clone, PartialEq)]
pub enum LoadError {
    /// The file cannot be read.
    Io { file: PathBuf, message: String },
    /// Not JSON.
    Syntax {
        file: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
    /// JSON, but a key is unknown, misspelt or of the wrong type.
    Schema {
        file: PathBuf,
        key: String,
        message: String,
    },
    /// A value is out of range.
    Value { file: PathBuf, error: ConfigError },
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LoadError::Io { file, message } => write!(
                f,
                "config file '{}': cannot read: {message}",
                file.display()
            ),
            LoadError::Syntax {
                file,
                line,
                column,
                message,
            } => {
                write!(
                    f,
                    "config file '{}': malformed JSON at line {line}, column {column}: {message}",
                    file.display()
                )
            }
            LoadError::Schema { file, key, message } => write!(
                f,
                "config file '{}': key `{key}`: {message}",
                file.display()
            ),
            LoadError::Value { file, error } => {
                write!(f, "config file '{}': {error}", file.display())
            }
        }
    }
}

impl std::error::Error for LoadError {}

const DEFAULTS: &str = "(built-in defaults)";

/// Largest parameter file read (bytes).
pub const MAX_CONFIG_BYTES: u64 = 1 << 20;

/// A path from the host's bytes, without decoding them.
pub fn path_from_bytes(b: &[u8]) -> PathBuf {
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        PathBuf::from(std::ffi::OsStr::from_bytes(b))
    }
    #[cfg(not(unix))]
    {
        PathBuf::from(String::from_utf8_lossy(b).into_owned())
    }
}

impl Config {
    /// Parse a JSON text. `file` is used only in messages.
    pub fn from_json(text: &str, file: &Path) -> Result<Config, LoadError> {
        // First pass: syntax, so that a syntax error reports line and column.
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| LoadError::Syntax {
                file: file.to_path_buf(),
                line: e.line(),
                column: e.column(),
                message: e.to_string(),
            })?;
        // JSON allows a key twice in one object and serde keeps the last: refuse it, or
        // `"faults"` given twice would silently run fault-free.
        if let Some(key) = duplicate_key(text) {
            return Err(LoadError::Schema {
                file: file.to_path_buf(),
                key,
                message: "this key appears twice in the same object; give it once".into(),
            });
        }
        // serde reads a struct from a JSON array by position (`[{"variant": …}, {"model":
        // "ideal"}]` would configure the controller and the actuator): refuse an array, or
        // any non-object, wherever the file's format has an object.
        if let Some((key, found)) = positional(&value) {
            let message = if key.is_empty() {
                format!("the configuration must be a JSON object with named keys ({{\"actuator\": {{…}}, …}}); found {found}")
            } else {
                format!("must be a JSON object with named keys; found {found} (values are never read by position)")
            };
            return Err(LoadError::Schema {
                file: file.to_path_buf(),
                key: if key.is_empty() {
                    "(top level)".into()
                } else {
                    key
                },
                message,
            });
        }
        // Second pass: schema, with the dotted path of the offending key.
        serde_path_to_error::deserialize(value).map_err(|e| {
            let key = e.path().to_string();
            let message = e.into_inner().to_string();
            LoadError::Schema {
                file: file.to_path_buf(),
                key,
                message,
            }
        })
    }

    /// Load the file; see [`Config::load_bytes`].
    pub fn load(file: &str) -> Result<(Config, PathBuf), LoadError> {
        Self::load_bytes(file.as_bytes())
    }

    /// Load the file named by the host's bytes, opened as those bytes (a name that is not
    /// UTF-8 is not decoded). Leading and trailing blanks (Fortran padding) are trimmed.
    ///
    /// Names that mean "no file", so built-in defaults: empty; a last component `-`
    /// (OpenFAST v5.0.0 sends `./-` for `DLL_InFile = ""`, and `<folder>/-` with the ServoDyn
    /// folder prepended); a folder (ROSCO's toolbox sends its working folder for an empty
    /// name). The returned path says which.
    ///
    /// Only a regular file of at most [`MAX_CONFIG_BYTES`] is read: a FIFO or a device such as
    /// `/dev/zero` would block the host's first call or never end. A UTF-8 byte-order mark is
    /// skipped.
    pub fn load_bytes(name: &[u8]) -> Result<(Config, PathBuf), LoadError> {
        let name = name.trim_ascii();
        if name.is_empty() {
            return Ok((Config::default(), PathBuf::from(DEFAULTS)));
        }
        let path = path_from_bytes(name);
        if path.file_name().is_some_and(|n| n == "-") {
            let shown = format!("{DEFAULTS} (accINFILE '{}' names no file)", path.display());
            return Ok((Config::default(), PathBuf::from(shown)));
        }
        let io = |message: String| LoadError::Io {
            file: path.clone(),
            message,
        };
        // metadata() does not open the file, so a FIFO cannot block here.
        let meta = std::fs::metadata(&path).map_err(|e| io(e.to_string()))?;
        if meta.is_dir() {
            let shown = format!("{DEFAULTS} (accINFILE '{}' is a folder)", path.display());
            return Ok((Config::default(), PathBuf::from(shown)));
        }
        if !meta.is_file() {
            return Err(io("not a regular file (a FIFO, device or socket); hydropitch reads its parameters only from a regular file, because reading a FIFO or a device such as /dev/zero can block the host or never end".into()));
        }
        let too_big = |n: u64| {
            io(format!(
                "{n} bytes or more, over the 1 MiB a parameter file may have (a full one is a few kB)"
            ))
        };
        if meta.len() > MAX_CONFIG_BYTES {
            return Err(too_big(meta.len()));
        }
        let mut bytes = Vec::new();
        {
            use std::io::Read;
            let f = std::fs::File::open(&path).map_err(|e| io(e.to_string()))?;
            // The cap holds even if the file grows after the check above.
            f.take(MAX_CONFIG_BYTES + 1)
                .read_to_end(&mut bytes)
                .map_err(|e| io(e.to_string()))?;
        }
        if bytes.len() as u64 > MAX_CONFIG_BYTES {
            return Err(too_big(bytes.len() as u64));
        }
        let body = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(&bytes);
        let text = std::str::from_utf8(body).map_err(|e| {
            io(format!(
                "not UTF-8 text (invalid byte at offset {}); save the file as UTF-8",
                e.valid_up_to()
            ))
        })?;
        Ok((Config::from_json(text, &path)?, path))
    }

    /// Validate every value and resolve the parameters. `file` is used only in messages.
    pub fn resolve(&self, file: &Path) -> Result<Resolved, LoadError> {
        self.resolve_inner().map_err(|error| LoadError::Value {
            file: file.to_path_buf(),
            error,
        })
    }

    fn resolve_inner(&self) -> Result<Resolved, ConfigError> {
        let tol = self.actuator.host_pitch_tolerance_deg;
        if !tol.is_finite() || tol <= 0.0 {
            return Err(ConfigError::new(
                "actuator.host_pitch_tolerance_deg",
                tol,
                "must be finite and > 0",
            ));
        }
        let actuator = match self.actuator.model {
            ActuatorModel::Ideal => ActuatorSetup::Ideal,
            ActuatorModel::Hydraulic => ActuatorSetup::Hydraulic(Box::new(
                self.actuator.hydraulic.resolve("actuator.hydraulic")?,
            )),
        };
        let mut custom: Vec<(String, FaultKind, f64)> = Vec::new();
        for (i, d) in self.fault_presets.iter().enumerate() {
            let mag = d.magnitude(i)?;
            if custom.iter().any(|c| c.0 == d.name) {
                return Err(ConfigError::new(
                    format!("fault_presets[{i}].name"),
                    format!("\"{}\"", d.name),
                    "the same preset name is defined twice",
                ));
            }
            custom.push((d.name.clone(), d.kind, mag));
        }
        let faults = match &actuator {
            ActuatorSetup::Ideal => {
                if !self.faults.is_empty() {
                    return Err(ConfigError::new(
                        "faults",
                        format!("[{} entries]", self.faults.len()),
                        "valve faults need `actuator.model` = \"hydraulic\"",
                    ));
                }
                FaultSet::default()
            }
            ActuatorSetup::Hydraulic(p) => {
                FaultSet::from_entries_with(&self.faults, &custom, &fault_limits(p))?
            }
        };
        let aero_moment = match &self.aero_moment {
            AeroMomentConfig::Zero => AeroMoment::Zero,
            AeroMomentConfig::Constant { m_a_nm } => {
                if !m_a_nm.is_finite() || m_a_nm.abs() > MAX_AERO_MOMENT_NM {
                    return Err(ConfigError::new(
                        "aero_moment.m_a_nm",
                        format!("{m_a_nm:?}"),
                        "must be finite with |M_A| <= 1e8 N·m (the 5-MW blade sees tens of kN·m), as for the records source",
                    ));
                }
                AeroMoment::Constant(*m_a_nm)
            }
            AeroMomentConfig::Records { records, scale } => {
                for (i, &r) in records.iter().enumerate() {
                    let written = crate::swap::RECORDS
                        .iter()
                        .any(|x| x.index == r && x.dir == crate::swap::Dir::Out);
                    let reserved =
                        r <= MIN_SWAP_LEN && crate::swap::RECORDS.iter().any(|x| x.index == r);
                    if r == 0 || r > MAX_USER_RECORD || written || reserved {
                        return Err(ConfigError::new(
                            format!("aero_moment.records[{i}]"),
                            r,
                            format!("must be a 1-based avrSWAP record in 1..={MAX_USER_RECORD} that hydropitch neither reads for its own inputs nor writes"),
                        ));
                    }
                }
                if !scale.is_finite() {
                    return Err(ConfigError::new(
                        "aero_moment.scale",
                        scale,
                        "must be finite",
                    ));
                }
                AeroMoment::Records(*records, *scale)
            }
        };
        if let Some(t) = self.log.iebp_from_s {
            if !t.is_finite() || t < 0.0 {
                return Err(ConfigError::new(
                    "log.iebp_from_s",
                    t,
                    "must be finite and >= 0 s",
                ));
            }
        }
        if let Some(p) = &self.log.path {
            if p.trim().is_empty() {
                return Err(ConfigError::new(
                    "log.path",
                    "\"\"",
                    "must not be empty (omit the key for the default path)",
                ));
            }
        }
        self.detector.check()?;
        let ex = &self.detector.excitation;
        match &actuator {
            ActuatorSetup::Hydraulic(h) => ex.check(h.u_max_v)?,
            ActuatorSetup::Ideal if ex.enabled => {
                return Err(ConfigError::new(
                    "actuator.model",
                    "\"ideal\"",
                    "detector.excitation probes the hydraulic valves: it needs \"hydraulic\"",
                ))
            }
            ActuatorSetup::Ideal => {}
        }
        if self.detector.reactions.any() && matches!(actuator, ActuatorSetup::Ideal) {
            return Err(ConfigError::new(
                "actuator.model",
                "\"ideal\"",
                "detector.reactions act on the hydraulic actuators: they need \"hydraulic\"",
            ));
        }
        if let Some(r) = self.detector.swap_record {
            let used = crate::swap::RECORDS.iter().any(|x| x.index == r)
                || matches!(aero_moment, AeroMoment::Records(a, _) if a.contains(&r));
            if r == 0 || r > MAX_USER_RECORD || used {
                return Err(ConfigError::new(
                    "detector.swap_record",
                    r,
                    format!("must be a 1-based avrSWAP record in 1..={MAX_USER_RECORD} that hydropitch does not otherwise read or write"),
                ));
            }
        }
        Ok(Resolved {
            variant: self.controller.variant,
            rate_limit_from: self.controller.pitch_rate_limit_from,
            actuator,
            host_pitch_tolerance_rad: tol.to_radians(),
            faults,
            aero_moment,
            log: self.log.clone(),
            detector: self.detector.clone(),
        })
    }
}

/// The dotted path of the first value of `user` that is not a JSON object where the format
/// has one (the default configuration's tree marks those; every `faults` entry is one too),
/// with a short rendering of what was found.
fn positional(user: &serde_json::Value) -> Option<(String, String)> {
    use serde_json::Value;
    fn shown(v: &Value) -> String {
        let kind = match v {
            Value::Array(_) => "an array",
            Value::Null => "null",
            Value::Bool(_) => "a boolean",
            Value::Number(_) => "a number",
            Value::String(_) => "a string",
            Value::Object(_) => "an object",
        };
        let mut t = v.to_string();
        if t.len() > 60 {
            let mut cut = 57;
            while !t.is_char_boundary(cut) {
                cut -= 1;
            }
            t.truncate(cut);
            t.push('…');
        }
        format!("{kind} `{t}`")
    }
    fn walk(user: &Value, shape: &Value, path: &str) -> Option<(String, String)> {
        let Value::Object(s) = shape else { return None };
        let Value::Object(u) = user else {
            return Some((path.to_string(), shown(user)));
        };
        for (k, v) in u {
            let sub = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            if path.is_empty() && k == "faults" {
                if let Value::Array(items) = v {
                    for (i, e) in items.iter().enumerate() {
                        if !e.is_object() {
                            return Some((format!("faults[{i}]"), shown(e)));
                        }
                    }
                }
                continue;
            }
            if let Some(sv) = s.get(k) {
                if let Some(found) = walk(v, sv, &sub) {
                    return Some(found);
                }
            }
        }
        None
    }
    let shape = serde_json::to_value(Config::default()).ok()?;
    walk(user, &shape, "")
}

/// The dotted path (as `serde_path_to_error` writes it, e.g. `faults[0].t_on_s`) of the first
/// key that appears twice in one object of a syntactically valid JSON text.
fn duplicate_key(text: &str) -> Option<String> {
    use serde::de::{DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};
    use std::cell::RefCell;

    struct Walk<'a> {
        path: String,
        found: &'a RefCell<Option<String>>,
    }
    impl<'de> DeserializeSeed<'de> for Walk<'_> {
        type Value = ();
        fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
            d.deserialize_any(self)
        }
    }
    impl<'de> Visitor<'de> for Walk<'_> {
        type Value = ();
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("any JSON value")
        }
        fn visit_bool<E>(self, _: bool) -> Result<(), E> {
            Ok(())
        }
        fn visit_i64<E>(self, _: i64) -> Result<(), E> {
            Ok(())
        }
        fn visit_u64<E>(self, _: u64) -> Result<(), E> {
            Ok(())
        }
        fn visit_f64<E>(self, _: f64) -> Result<(), E> {
            Ok(())
        }
        fn visit_str<E>(self, _: &str) -> Result<(), E> {
            Ok(())
        }
        fn visit_unit<E>(self) -> Result<(), E> {
            Ok(())
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut a: A) -> Result<(), A::Error> {
            let mut i = 0;
            while a
                .next_element_seed(Walk {
                    path: format!("{}[{i}]", self.path),
                    found: self.found,
                })?
                .is_some()
            {
                i += 1;
            }
            Ok(())
        }
        fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<(), A::Error> {
            let mut seen = std::collections::HashSet::new();
            while let Some(k) = m.next_key::<String>()? {
                let path = if self.path.is_empty() {
                    k.clone()
                } else {
                    format!("{}.{k}", self.path)
                };
                if !seen.insert(k) {
                    *self.found.borrow_mut() = Some(path);
                    return Err(serde::de::Error::custom("duplicate key"));
                }
                m.next_value_seed(Walk {
                    path,
                    found: self.found,
                })?;
            }
            Ok(())
        }
    }
    let found = RefCell::new(None);
    let mut d = serde_json::Deserializer::from_str(text);
    let _ = Walk {
        path: String::new(),
        found: &found,
    }
    .deserialize(&mut d);
    found.into_inner()
}

/// Fault magnitude limits implied by the actuator parameters.
pub fn fault_limits(p: &HydraulicParams) -> FaultLimits {
    FaultLimits {
        spool_max_m: p.x_vs_max_m,
        max_drive_mps2: p.omega_vs_radps.powi(2) * p.k_u_m_per_v * p.u_max_v,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn schema_err(json: &str) -> (String, String) {
        match Config::from_json(json, Path::new("t.json")).unwrap_err() {
            LoadError::Schema { key, message, .. } => (key, message),
            e => panic!("expected a schema error, got {e}"),
        }
    }

    #[test]
    fn empty_object_is_defaults() {
        let c = Config::from_json("{}", Path::new("t.json")).unwrap();
        assert_eq!(c, Config::default());
        assert_eq!(c.controller.variant, Variant::Oc3Hywind);
        assert_eq!(c.controller.pitch_rate_limit_from, RateLimitFrom::Command);
    }

    #[test]
    fn unknown_key_is_named_with_its_path() {
        let (key, msg) = schema_err(r#"{"controller": {"variant": "oc3-hywind", "gain": 2}}"#);
        assert_eq!(key, "controller.gain");
        assert!(msg.contains("unknown field `gain`"), "{msg}");
        let (key, _) = schema_err(r#"{"contoller": {}}"#);
        assert_eq!(key, "contoller");
    }

    #[test]
    fn bad_enum_value_is_named() {
        let (key, msg) = schema_err(r#"{"controller": {"pitch_rate_limit_from": "measure"}}"#);
        assert_eq!(key, "controller.pitch_rate_limit_from");
        assert!(msg.contains("measure"), "{msg}");
        let (key, _) = schema_err(r#"{"actuator": {"model": "electric"}}"#);
        assert_eq!(key, "actuator.model");
    }

    /// A JSON array is never read by position: not as the whole file, not where an object
    /// is expected, not as a fault entry.
    #[test]
    fn arrays_where_objects_belong_are_refused() {
        for (json, want) in [
            (
                r#"[{"variant":"nrel-5mw"},{"model":"ideal"}]"#,
                "(top level)",
            ),
            ("[]", "(top level)"),
            ("3", "(top level)"),
            (r#"{"controller": ["nrel-5mw", "command"]}"#, "controller"),
            (
                r#"{"actuator": {"hydraulic": [1, 2]}}"#,
                "actuator.hydraulic",
            ),
            (r#"{"log": [true, "x.out"]}"#, "log"),
            (r#"{"faults": [[1, "VCS", 0, 1]]}"#, "faults[0]"),
        ] {
            let e = Config::from_json(json, Path::new("arr.json")).unwrap_err();
            let s = e.to_string();
            match &e {
                LoadError::Schema { key, .. } => assert_eq!(key, want, "{json}: {s}"),
                _ => panic!("{json}: {s}"),
            }
            assert!(s.contains("arr.json") && s.contains("JSON object"), "{s}");
        }
        let s = Config::from_json(
            r#"[{"variant":"nrel-5mw"},{"model":"ideal"}]"#,
            Path::new("a.json"),
        )
        .unwrap_err()
        .to_string();
        assert!(s.contains(r#"[{"variant":"nrel-5mw"}"#), "{s}");
        // Arrays where the format has them still read.
        Config::from_json(
            r#"{"faults": [{"blade": 1, "preset": "VCS", "t_on_s": 1}], "aero_moment": {"source": "records", "records": [130, 131, 132]}}"#,
            Path::new("ok.json"),
        )
        .unwrap();
    }

    #[test]
    fn malformed_json_reports_line_and_column() {
        let e =
            Config::from_json("{\n  \"controller\": {,}\n}", Path::new("bad.json")).unwrap_err();
        let s = e.to_string();
        assert!(matches!(e, LoadError::Syntax { line: 2, .. }), "{s}");
        assert!(s.contains("bad.json"), "{s}");
    }

    #[test]
    fn aero_moment_sources_parse() {
        let c = Config::from_json(
            r#"{"aero_moment": {"source": "constant", "m_a_nm": -20000}}"#,
            Path::new("t"),
        )
        .unwrap();
        assert_eq!(
            c.aero_moment,
            AeroMomentConfig::Constant { m_a_nm: -20000.0 }
        );
        let c = Config::from_json(
            r#"{"aero_moment": {"source": "records", "records": [130, 131, 132]}}"#,
            Path::new("t"),
        )
        .unwrap();
        assert_eq!(
            c.aero_moment,
            AeroMomentConfig::Records {
                records: [130, 131, 132],
                scale: 1.0
            }
        );
        let (key, _) = schema_err(r#"{"aero_moment": {"source": "constant", "m_a": 1}}"#);
        assert!(key.starts_with("aero_moment"), "{key}");
    }

    #[test]
    fn aero_moment_record_that_hydropitch_writes_is_rejected() {
        let mut c = Config::default();
        c.actuator.model = ActuatorModel::Ideal;
        c.aero_moment = AeroMomentConfig::Records {
            records: [130, 47, 132],
            scale: 1.0,
        };
        match c.resolve(Path::new("x.json")).unwrap_err() {
            LoadError::Value { error, .. } => {
                assert_eq!(error.key, "aero_moment.records[1]");
                assert_eq!(error.value, "47");
            }
            e => panic!("{e}"),
        }
    }

    #[test]
    fn faults_with_the_ideal_actuator_are_rejected() {
        let c = Config::from_json(r#"{"actuator": {"model": "ideal"}, "faults": [{"blade": 1, "preset": "VCS", "t_on_s": 1}]}"#, Path::new("f.json")).unwrap();
        let s = c.resolve(Path::new("f.json")).unwrap_err().to_string();
        assert!(s.contains("f.json") && s.contains("`faults`"), "{s}");
    }

    #[test]
    fn missing_file_names_the_file() {
        let s = Config::load("/nonexistent/dir/hp.json")
            .unwrap_err()
            .to_string();
        assert!(
            s.contains("/nonexistent/dir/hp.json") && s.contains("cannot read"),
            "{s}"
        );
    }
}
