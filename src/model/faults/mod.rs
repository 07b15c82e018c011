//! Valve faults injected per blade (Cho et al. 2020 §3, Table 5): their specification in the
//! config (`faults` list), the paper's named presets (Table 7), validation with messages that
//! name the entry, key and value, and their effect at time t as a [`ValveCondition`] per blade.
//!
//! Everything here is a pure function of the spec and the time; it owns no actuator state and
//! never integrates anything. The actuator applies a condition; the plant
//! (`actuator::HydraulicPlant`) splits each call
//! interval at [`FaultSet::next_event_in`] so that onsets and ends fall on sub-step edges.

use serde::{Deserialize, Serialize};

use crate::util::error::ConfigError;

pub mod calibrated;
pub use calibrated::CALIBRATED;

/// How the spool is seized (VSL, eq 19).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub enum SpoolLock {
    /// Healthy: the spool moves by eq 1.
    #[default]
    Free,
    /// Seized at this spool position (m, within ±x_vs,max).
    At(f64),
    /// Seized wherever it is when the lock begins.
    Hold,
}

/// What the valve of one blade is doing over the current interval. `Default` is healthy.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct ValveCondition {
    /// Coulomb friction on the spool as an acceleration (m/s², VEF eqs 17–18); 0 = healthy.
    pub friction_mps2: f64,
    /// Seized spool (VSL).
    pub spool_lock: SpoolLock,
    /// Replaced voltage gain k_u (m/V, VWV eq 20); `None` = healthy.
    pub k_u_m_per_v: Option<f64>,
    /// Solenoid short circuit: valve voltage forced to 0 (VCS eq 21).
    pub voltage_short: bool,
}

/// The four valve faults of Table 5.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FaultKind {
    /// Excessive friction on the spool (eqs 17–18).
    #[serde(rename = "VEF")]
    Vef,
    /// Slit lock: the spool seized (eq 19).
    #[serde(rename = "VSL")]
    Vsl,
    /// Wrong voltage: the valve voltage gain replaced (eq 20).
    #[serde(rename = "VWV")]
    Vwv,
    /// Circuit short: the valve voltage forced to zero (eq 21).
    #[serde(rename = "VCS")]
    Vcs,
}

impl FaultKind {
    pub fn name(self) -> &'static str {
        match self {
            FaultKind::Vef => "VEF",
            FaultKind::Vsl => "VSL",
            FaultKind::Vwv => "VWV",
            FaultKind::Vcs => "VCS",
        }
    }
    /// Bit in the log's `Fault<b>` column (several may be set at once).
    pub fn code(self) -> u32 {
        match self {
            FaultKind::Vef => 1,
            FaultKind::Vsl => 2,
            FaultKind::Vwv => 4,
            FaultKind::Vcs => 8,
        }
    }
}

/// Where a seized spool is held: a position in metres or `"hold"` (where it is at onset).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SpoolSpec {
    Position(f64),
    Word(HoldWord),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum HoldWord {
    #[serde(rename = "hold")]
    Hold,
}

/// One entry of the `faults` list, as written in the JSON file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultEntry {
    /// Blade 1–3.
    pub blade: i64,
    /// A fault kind with its magnitude given by the matching key...
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<FaultKind>,
    /// ...or a named case: the paper's (`VEF-M1`, …, `VSL+`, `VSL-`, `VCS`), a calibrated one
    /// (`VEF-C1`, …, `VWV-C3`) or one of the config's `fault_presets`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// Onset time (s).
    pub t_on_s: f64,
    /// End time (s), for an intermittent fault; absent = lasts to the end of the run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_off_s: Option<f64>,
    /// VEF: Coulomb friction on the spool as an acceleration (m/s²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_mps2: Option<f64>,
    /// VSL: seized spool position (m) or `"hold"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spool_m: Option<SpoolSpec>,
    /// VWV: replaced valve voltage gain (m/V).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_u_m_per_v: Option<f64>,
}

/// The effect of one fault, resolved from its kind and magnitude.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum FaultEffect {
    Friction { friction_mps2: f64 },
    SpoolLock(SpoolLock),
    VoltageGain { k_u_m_per_v: f64 },
    VoltageShort,
}

impl FaultEffect {
    pub fn kind(&self) -> FaultKind {
        match self {
            FaultEffect::Friction { .. } => FaultKind::Vef,
            FaultEffect::SpoolLock(_) => FaultKind::Vsl,
            FaultEffect::VoltageGain { .. } => FaultKind::Vwv,
            FaultEffect::VoltageShort => FaultKind::Vcs,
        }
    }
}

/// A validated fault: blade index 0–2, effect, active on `[t_on_s, t_off_s)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Fault {
    pub blade: usize,
    pub effect: FaultEffect,
    pub t_on_s: f64,
    /// ∞ for a fault that never ends (checkpoints write it as "inf").
    #[serde(with = "crate::util::nonfinite")]
    pub t_off_s: f64,
}

/// Spool position (m) of the `VSL+` / `VSL-` presets. The paper gives no number (§3.1, Figure
/// 11 shows only that the spool stays open); a quarter of the ±0.02 m travel is this project's
/// assumption, documented in `docs/design/faults.md`.
pub const VSL_PRESET_SPOOL_M: f64 = 0.005;

/// The paper's named fault cases (Table 7 magnitudes; VSL± and VCS from §3.1–3.2).
pub const PRESETS: &[(&str, FaultKind, f64)] = &[
    ("VEF-M1", FaultKind::Vef, 45.0),
    ("VEF-M2", FaultKind::Vef, 155.0),
    ("VEF-M3", FaultKind::Vef, 260.0),
    ("VWV-M1", FaultKind::Vwv, 5.0e-4),
    ("VWV-M2", FaultKind::Vwv, 3.0e-4),
    ("VWV-M3", FaultKind::Vwv, 2.3e-4),
    ("VSL+", FaultKind::Vsl, VSL_PRESET_SPOOL_M),
    ("VSL-", FaultKind::Vsl, -VSL_PRESET_SPOOL_M),
    ("VCS", FaultKind::Vcs, 0.0),
];

/// A named fault magnitude defined in the config (`fault_presets`), as `hydropitch calibrate`
/// writes it for the user's own actuator: it replaces a calibrated preset of the same name
/// (`VEF-C1`, …) or adds a new name; the paper's Table 7 names cannot be redefined.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PresetDef {
    pub name: String,
    pub kind: FaultKind,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_mps2: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spool_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_u_m_per_v: Option<f64>,
}

impl PresetDef {
    /// The scalar magnitude of this definition (0 for VCS), checked to be the one key its kind
    /// needs. Errors name `fault_presets[i].<key>`.
    pub fn magnitude(&self, i: usize) -> Result<f64, ConfigError> {
        let key = |k: &str| format!("fault_presets[{i}].{k}");
        if self.name.is_empty() || PRESETS.iter().any(|p| p.0 == self.name) || self.name == "none" {
            return Err(ConfigError::new(
                key("name"),
                format!("\"{}\"", self.name),
                "a custom preset needs a non-empty name that is not one of the paper's (Table 7, VSL±, VCS) nor `none`",
            ));
        }
        let given = [
            ("friction_mps2", self.friction_mps2, FaultKind::Vef),
            ("spool_m", self.spool_m, FaultKind::Vsl),
            ("k_u_m_per_v", self.k_u_m_per_v, FaultKind::Vwv),
        ];
        let mut mag = None;
        for (k, v, owner) in given {
            match (v, owner == self.kind) {
                (Some(_), false) => {
                    return Err(ConfigError::new(
                        key(k),
                        "(set)",
                        format!(
                            "`{k}` belongs to {} faults, not {}",
                            owner.name(),
                            self.kind.name()
                        ),
                    ))
                }
                (Some(x), true) => mag = Some(x),
                (None, true) => {
                    return Err(ConfigError::new(
                        key(k),
                        "(missing)",
                        format!("a {} preset needs `{k}`", self.kind.name()),
                    ))
                }
                (None, false) => {}
            }
        }
        Ok(mag.unwrap_or(0.0))
    }
}

/// A preset name resolved to its kind and magnitude: the config's own definitions first, then
/// the calibrated table ([`CALIBRATED`]), then the paper's ([`PRESETS`]).
pub fn find_preset(name: &str, custom: &[(String, FaultKind, f64)]) -> Option<(FaultKind, f64)> {
    custom
        .iter()
        .find(|p| p.0 == name)
        .map(|p| (p.1, p.2))
        .or_else(|| {
            CALIBRATED
                .iter()
                .chain(PRESETS)
                .find(|p| p.0 == name)
                .map(|p| (p.1, p.2))
        })
}

/// Every built-in preset name: the paper's, then the calibrated ones.
pub fn preset_names() -> Vec<&'static str> {
    PRESETS.iter().chain(CALIBRATED).map(|p| p.0).collect()
}

/// Limits a fault magnitude is checked against, from the resolved actuator parameters.
#[derive(Clone, Copy, Debug)]
pub struct FaultLimits {
    /// Spool travel limit x_vs,max (m).
    pub spool_max_m: f64,
    /// Largest solenoid drive ω_vs²·k_u·u_max (m/s²): friction at or above it seizes the spool.
    pub max_drive_mps2: f64,
}

/// A fault's kind and magnitude as given (by a preset or by `kind` and its key), before
/// validation.
#[derive(Clone, Copy, Debug)]
enum Spec {
    Friction(f64),
    Spool(SpoolSpec),
    Gain(f64),
    Short,
}

impl Spec {
    /// The magnitude checks every fault gets. An error is the magnitude key, its value and
    /// what was expected.
    fn validate(self, limits: &FaultLimits) -> Result<FaultEffect, (&'static str, String, String)> {
        match self {
            Spec::Friction(f) => {
                if !f.is_finite() || f < 0.0 || f >= limits.max_drive_mps2 {
                    return Err(("friction_mps2", f.to_string(), format!("friction must be >= 0 and below the solenoid's maximum drive {:.1} m/s² (at or above it the spool is seized: use VSL)", limits.max_drive_mps2)));
                }
                Ok(FaultEffect::Friction { friction_mps2: f })
            }
            Spec::Spool(SpoolSpec::Word(HoldWord::Hold)) => {
                Ok(FaultEffect::SpoolLock(SpoolLock::Hold))
            }
            Spec::Spool(SpoolSpec::Position(x)) => {
                if !x.is_finite() || x.abs() > limits.spool_max_m {
                    return Err((
                        "spool_m",
                        x.to_string(),
                        format!("spool position must lie within ±{} m", limits.spool_max_m),
                    ));
                }
                Ok(FaultEffect::SpoolLock(SpoolLock::At(x)))
            }
            Spec::Gain(k) => {
                if !k.is_finite() || k <= 0.0 {
                    return Err((
                        "k_u_m_per_v",
                        k.to_string(),
                        "voltage gain must be finite and > 0 (use VCS for zero voltage)".into(),
                    ));
                }
                Ok(FaultEffect::VoltageGain { k_u_m_per_v: k })
            }
            Spec::Short => Ok(FaultEffect::VoltageShort),
        }
    }
}

/// All faults of one turbine, validated.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FaultSet {
    pub faults: Vec<Fault>,
}

impl FaultSet {
    /// Validate the `faults` list. Each error names the entry (`faults[i]`), key and value.
    pub fn from_entries(
        entries: &[FaultEntry],
        limits: &FaultLimits,
    ) -> Result<FaultSet, ConfigError> {
        FaultSet::from_entries_with(entries, &[], limits)
    }

    /// [`FaultSet::from_entries`] with the config's own presets (`fault_presets`, resolved to
    /// name, kind and magnitude), which take precedence over the built-in calibrated ones.
    pub fn from_entries_with(
        entries: &[FaultEntry],
        custom: &[(String, FaultKind, f64)],
        limits: &FaultLimits,
    ) -> Result<FaultSet, ConfigError> {
        let mut faults = Vec::with_capacity(entries.len());
        for (i, e) in entries.iter().enumerate() {
            let key = |k: &str| format!("faults[{i}].{k}");
            if !(1..=3).contains(&e.blade) {
                return Err(ConfigError::new(
                    key("blade"),
                    e.blade,
                    "blade must be 1, 2 or 3",
                ));
            }
            if !e.t_on_s.is_finite() || e.t_on_s < 0.0 {
                return Err(ConfigError::new(
                    key("t_on_s"),
                    e.t_on_s,
                    "onset time must be finite and >= 0 s",
                ));
            }
            let t_off_s = match e.t_off_s {
                None => f64::INFINITY,
                Some(t) if t.is_nan() || t <= e.t_on_s => {
                    return Err(ConfigError::new(
                        key("t_off_s"),
                        t,
                        format!("end time must be later than t_on_s = {}", e.t_on_s),
                    ));
                }
                Some(t) => t,
            };
            let magnitude_keys = [
                ("friction_mps2", e.friction_mps2.is_some(), FaultKind::Vef),
                ("spool_m", e.spool_m.is_some(), FaultKind::Vsl),
                ("k_u_m_per_v", e.k_u_m_per_v.is_some(), FaultKind::Vwv),
            ];
            // 1. Resolve the entry to a kind and magnitude: a preset's, or `kind` with its key.
            let (spec, preset) = match (&e.kind, &e.preset) {
                (Some(_), Some(p)) => {
                    return Err(ConfigError::new(
                        key("preset"),
                        format!("\"{p}\""),
                        "give either `kind` with its magnitude or `preset`, not both",
                    ));
                }
                (None, None) => {
                    return Err(ConfigError::new(
                        key("kind"),
                        "(missing)",
                        "each fault needs `kind` (VEF, VSL, VWV, VCS) or `preset`",
                    ));
                }
                (None, Some(p)) => {
                    let Some((kind, mag)) = find_preset(p, custom) else {
                        let mut names: Vec<&str> = preset_names();
                        names.extend(custom.iter().map(|c| c.0.as_str()));
                        return Err(ConfigError::new(
                            key("preset"),
                            format!("\"{p}\""),
                            format!("unknown preset; known: {}", names.join(", ")),
                        ));
                    };
                    let name = p.as_str();
                    if let Some((k, _, _)) = magnitude_keys.iter().find(|m| m.1) {
                        return Err(ConfigError::new(
                            key(k),
                            "(set)",
                            format!("a preset fixes its magnitude; remove `{k}` or use `kind`"),
                        ));
                    }
                    let spec = match kind {
                        FaultKind::Vef => Spec::Friction(mag),
                        FaultKind::Vsl => Spec::Spool(SpoolSpec::Position(mag)),
                        FaultKind::Vwv => Spec::Gain(mag),
                        FaultKind::Vcs => Spec::Short,
                    };
                    (spec, Some(name))
                }
                (Some(kind), None) => {
                    for (k, set, owner) in magnitude_keys {
                        if set && owner != *kind {
                            return Err(ConfigError::new(
                                key(k),
                                "(set)",
                                format!(
                                    "`{k}` belongs to {} faults, not {}",
                                    owner.name(),
                                    kind.name()
                                ),
                            ));
                        }
                    }
                    let missing = |k: &str, what: &str| {
                        ConfigError::new(
                            key(k),
                            "(missing)",
                            format!("a {} fault needs {what}", kind.name()),
                        )
                    };
                    let spec = match kind {
                        FaultKind::Vef => Spec::Friction(
                            e.friction_mps2
                                .ok_or_else(|| missing("friction_mps2", "its friction in m/s²"))?,
                        ),
                        FaultKind::Vsl => Spec::Spool(e.spool_m.ok_or_else(|| {
                            missing("spool_m", "`spool_m`: a position in m or \"hold\"")
                        })?),
                        FaultKind::Vwv => Spec::Gain(
                            e.k_u_m_per_v
                                .ok_or_else(|| missing("k_u_m_per_v", "its voltage gain in m/V"))?,
                        ),
                        FaultKind::Vcs => Spec::Short,
                    };
                    (spec, None)
                }
            };
            // 2. One validation of the magnitude, whichever way it was given.
            let effect = spec
                .validate(limits)
                .map_err(|(k, value, reason)| match preset {
                    Some(name) => ConfigError::new(
                        key("preset"),
                        format!("\"{name}\""),
                        format!("the preset's {k} = {value}: {reason}"),
                    ),
                    None => ConfigError::new(key(k), value, reason),
                })?;
            let f = Fault {
                blade: (e.blade - 1) as usize,
                effect,
                t_on_s: e.t_on_s,
                t_off_s,
            };
            for (j, g) in faults.iter().enumerate() {
                let g: &Fault = g;
                if g.blade == f.blade
                    && g.effect.kind() == f.effect.kind()
                    && f.t_on_s < g.t_off_s
                    && g.t_on_s < f.t_off_s
                {
                    return Err(ConfigError::new(
                        key("t_on_s"),
                        f.t_on_s,
                        format!(
                            "overlaps faults[{j}], a {} fault on the same blade active from {} s",
                            g.effect.kind().name(),
                            g.t_on_s
                        ),
                    ));
                }
            }
            faults.push(f);
        }
        Ok(FaultSet { faults })
    }

    pub fn is_empty(&self) -> bool {
        self.faults.is_empty()
    }

    /// The valve conditions over an interval that starts at `t_s` (faults active on
    /// `[t_on, t_off)`), and the fault-code bitmask per blade.
    pub fn conditions_at(&self, t_s: f64) -> ([ValveCondition; 3], [u32; 3]) {
        let mut c = [ValveCondition::default(); 3];
        let mut codes = [0u32; 3];
        for f in &self.faults {
            if t_s >= f.t_on_s && t_s < f.t_off_s {
                let v = &mut c[f.blade];
                codes[f.blade] |= f.effect.kind().code();
                match f.effect {
                    FaultEffect::Friction { friction_mps2 } => v.friction_mps2 = friction_mps2,
                    FaultEffect::SpoolLock(l) => v.spool_lock = l,
                    FaultEffect::VoltageGain { k_u_m_per_v } => v.k_u_m_per_v = Some(k_u_m_per_v),
                    FaultEffect::VoltageShort => v.voltage_short = true,
                }
            }
        }
        (c, codes)
    }

    /// The earliest fault event strictly inside `(t0, t1)`, if any: the session splits the
    /// interval there so that an onset or end falls on a sub-step edge.
    pub fn next_event_in(&self, t0: f64, t1: f64) -> Option<f64> {
        let mut best: Option<f64> = None;
        for f in &self.faults {
            for t in [f.t_on_s, f.t_off_s] {
                if t > t0 && t < t1 && best.is_none_or(|b| t < b) {
                    best = Some(t);
                }
            }
        }
        best
    }

    /// Earliest onset on blade `b` (0-based), if any.
    pub fn first_onset(&self, b: usize) -> Option<f64> {
        self.faults
            .iter()
            .filter(|f| f.blade == b)
            .map(|f| f.t_on_s)
            .reduce(f64::min)
    }

    /// Earliest onset on any blade.
    pub fn first_onset_any(&self) -> Option<f64> {
        self.faults.iter().map(|f| f.t_on_s).reduce(f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIM: FaultLimits = FaultLimits {
        spool_max_m: 0.02,
        max_drive_mps2: 397.62,
    };

    fn parse(json: &str) -> Result<FaultSet, ConfigError> {
        let e: Vec<FaultEntry> = serde_json::from_str(json).unwrap();
        FaultSet::from_entries(&e, &LIM)
    }

    #[test]
    fn preset_vsl_minus_seizes_blade_three_negative_from_onset() {
        let s = parse(r#"[{"blade": 3, "preset": "VSL-", "t_on_s": 100}]"#).unwrap();
        let (c, codes) = s.conditions_at(99.9);
        assert_eq!(c[2], ValveCondition::default());
        assert_eq!(codes, [0, 0, 0]);
        let (c, codes) = s.conditions_at(100.0);
        assert_eq!(c[2].spool_lock, SpoolLock::At(-VSL_PRESET_SPOOL_M));
        assert_eq!(c[0], ValveCondition::default());
        assert_eq!(codes, [0, 0, 2]);
    }

    #[test]
    fn intermittent_fault_ends_at_t_off() {
        let s = parse(
            r#"[{"blade": 1, "kind": "VEF", "friction_mps2": 100, "t_on_s": 10, "t_off_s": 20}]"#,
        )
        .unwrap();
        assert_eq!(s.conditions_at(15.0).0[0].friction_mps2, 100.0);
        assert_eq!(s.conditions_at(20.0).0[0].friction_mps2, 0.0);
        assert_eq!(s.next_event_in(9.99, 10.01), Some(10.0));
        assert_eq!(s.next_event_in(10.0, 19.0), None);
    }

    #[test]
    fn simultaneous_faults_combine_on_one_blade() {
        let s = parse(r#"[{"blade": 2, "preset": "VWV-M2", "t_on_s": 0}, {"blade": 2, "kind": "VCS", "t_on_s": 5}]"#).unwrap();
        let (c, codes) = s.conditions_at(6.0);
        assert_eq!(c[1].k_u_m_per_v, Some(3.0e-4));
        assert!(c[1].voltage_short);
        assert_eq!(codes[1], 4 | 8);
    }

    fn err(json: &str) -> ConfigError {
        parse(json).unwrap_err()
    }

    #[test]
    fn blade_outside_one_to_three_is_rejected_by_entry() {
        let e = err(
            r#"[{"blade": 3, "preset": "VCS", "t_on_s": 1}, {"blade": 4, "preset": "VCS", "t_on_s": 1}]"#,
        );
        assert_eq!(e.key, "faults[1].blade");
        assert_eq!(e.value, "4");
        let e = err(r#"[{"blade": 0, "preset": "VCS", "t_on_s": 1}]"#);
        assert_eq!((e.key.as_str(), e.value.as_str()), ("faults[0].blade", "0"));
    }

    #[test]
    fn unknown_preset_is_rejected_and_known_ones_listed() {
        let e = err(r#"[{"blade": 1, "preset": "VEF-M4", "t_on_s": 1}]"#);
        assert_eq!(e.key, "faults[0].preset");
        assert_eq!(e.value, "\"VEF-M4\"");
        assert!(e.reason.contains("VEF-M3"));
    }

    #[test]
    fn unknown_kind_is_rejected_by_serde() {
        let r: Result<Vec<FaultEntry>, _> =
            serde_json::from_str(r#"[{"blade": 1, "kind": "VXX", "t_on_s": 1}]"#);
        assert!(r.unwrap_err().to_string().contains("VXX"));
    }

    #[test]
    fn negative_or_nan_or_too_large_friction_is_rejected() {
        let e = err(r#"[{"blade": 1, "kind": "VEF", "friction_mps2": -1, "t_on_s": 1}]"#);
        assert_eq!(
            (e.key.as_str(), e.value.as_str()),
            ("faults[0].friction_mps2", "-1")
        );
        let e = err(r#"[{"blade": 1, "kind": "VEF", "friction_mps2": 400, "t_on_s": 1}]"#);
        assert!(e.reason.contains("maximum drive"), "{e}");
        // JSON has no NaN literal; a NaN can only reach us from code, which the same check catches.
        let entries = vec![FaultEntry {
            blade: 1,
            kind: Some(FaultKind::Vef),
            preset: None,
            t_on_s: 1.0,
            t_off_s: None,
            friction_mps2: Some(f64::NAN),
            spool_m: None,
            k_u_m_per_v: None,
        }];
        let e = FaultSet::from_entries(&entries, &LIM).unwrap_err();
        assert_eq!(
            (e.key.as_str(), e.value.as_str()),
            ("faults[0].friction_mps2", "NaN")
        );
    }

    #[test]
    fn negative_voltage_gain_is_rejected() {
        let e = err(r#"[{"blade": 2, "kind": "VWV", "k_u_m_per_v": -0.001, "t_on_s": 1}]"#);
        assert_eq!(
            (e.key.as_str(), e.value.as_str()),
            ("faults[0].k_u_m_per_v", "-0.001")
        );
    }

    #[test]
    fn spool_outside_travel_is_rejected_and_hold_accepted() {
        let e = err(r#"[{"blade": 1, "kind": "VSL", "spool_m": 0.03, "t_on_s": 1}]"#);
        assert_eq!(
            (e.key.as_str(), e.value.as_str()),
            ("faults[0].spool_m", "0.03")
        );
        let s = parse(r#"[{"blade": 1, "kind": "VSL", "spool_m": "hold", "t_on_s": 1}]"#).unwrap();
        assert_eq!(s.conditions_at(2.0).0[0].spool_lock, SpoolLock::Hold);
    }

    #[test]
    fn t_off_not_after_t_on_is_rejected() {
        let e = err(r#"[{"blade": 1, "preset": "VCS", "t_on_s": 10, "t_off_s": 10}]"#);
        assert_eq!(
            (e.key.as_str(), e.value.as_str()),
            ("faults[0].t_off_s", "10")
        );
    }

    #[test]
    fn overlapping_faults_of_one_kind_on_one_blade_are_rejected() {
        let e = err(
            r#"[{"blade": 1, "preset": "VEF-M1", "t_on_s": 10, "t_off_s": 50}, {"blade": 1, "preset": "VEF-M2", "t_on_s": 40}]"#,
        );
        assert_eq!(
            (e.key.as_str(), e.value.as_str()),
            ("faults[1].t_on_s", "40")
        );
        assert!(e.reason.contains("faults[0]"));
        // Same kind, other blade, or back to back: fine.
        parse(r#"[{"blade": 1, "preset": "VEF-M1", "t_on_s": 10, "t_off_s": 50}, {"blade": 2, "preset": "VEF-M2", "t_on_s": 40}, {"blade": 1, "preset": "VEF-M3", "t_on_s": 50}]"#).unwrap();
    }

    #[test]
    fn magnitude_for_another_kind_or_with_a_preset_is_rejected() {
        let e = err(r#"[{"blade": 1, "kind": "VCS", "friction_mps2": 3, "t_on_s": 1}]"#);
        assert_eq!(e.key, "faults[0].friction_mps2");
        let e = err(r#"[{"blade": 1, "preset": "VEF-M1", "friction_mps2": 3, "t_on_s": 1}]"#);
        assert_eq!(e.key, "faults[0].friction_mps2");
        let e = err(r#"[{"blade": 1, "t_on_s": 1}]"#);
        assert_eq!(e.key, "faults[0].kind");
    }

    #[test]
    fn presets_get_the_same_magnitude_checks_as_custom_faults() {
        // A slow solenoid: maximum drive 100 m/s², below VEF-M3's 260 m/s².
        let slow = FaultLimits {
            spool_max_m: 0.02,
            max_drive_mps2: 100.0,
        };
        let entries = |json: &str| -> Vec<FaultEntry> { serde_json::from_str(json).unwrap() };
        let custom = FaultSet::from_entries(
            &entries(r#"[{"blade": 1, "kind": "VEF", "friction_mps2": 260, "t_on_s": 1}]"#),
            &slow,
        )
        .unwrap_err();
        assert_eq!(custom.key, "faults[0].friction_mps2");
        let preset = FaultSet::from_entries(
            &entries(r#"[{"blade": 1, "preset": "VEF-M3", "t_on_s": 1}]"#),
            &slow,
        )
        .unwrap_err();
        assert_eq!(
            (preset.key.as_str(), preset.value.as_str()),
            ("faults[0].preset", "\"VEF-M3\"")
        );
        assert!(preset.reason.contains("maximum drive"), "{preset}");
        // VEF-M1 (45 m/s²) stays below that drive.
        FaultSet::from_entries(
            &entries(r#"[{"blade": 1, "preset": "VEF-M1", "t_on_s": 1}]"#),
            &slow,
        )
        .unwrap();
    }

    #[test]
    fn a_vsl_preset_beyond_the_spool_travel_is_rejected_not_clamped() {
        let short = FaultLimits {
            spool_max_m: 0.004,
            max_drive_mps2: 397.62,
        };
        for name in ["VSL+", "VSL-"] {
            let e: Vec<FaultEntry> = serde_json::from_str(&format!(
                r#"[{{"blade": 2, "preset": "{name}", "t_on_s": 1}}]"#
            ))
            .unwrap();
            let err = FaultSet::from_entries(&e, &short).unwrap_err();
            assert_eq!(err.key, "faults[0].preset", "{err}");
            assert!(err.reason.contains("0.004"), "{err}");
        }
    }

    #[test]
    fn calibrated_presets_parse_beside_table_7_and_config_presets_replace_them() {
        for (name, kind, mag) in CALIBRATED {
            let s = parse(&format!(
                r#"[{{"blade": 3, "preset": "{name}", "t_on_s": 1}}]"#
            ))
            .unwrap();
            let c = s.conditions_at(2.0).0[2];
            match kind {
                FaultKind::Vef => assert_eq!(c.friction_mps2, *mag),
                FaultKind::Vwv => assert_eq!(c.k_u_m_per_v, Some(*mag)),
                _ => panic!("{name}: calibrated presets are VEF or VWV"),
            }
        }
        assert!(preset_names().contains(&"VWV-C3") && preset_names().contains(&"VEF-M1"));
        // The config's own definition wins over the shipped table, and new names work.
        let e: Vec<FaultEntry> = serde_json::from_str(
            r#"[{"blade": 1, "preset": "VEF-C1", "t_on_s": 1}, {"blade": 2, "preset": "mine", "t_on_s": 1}]"#,
        )
        .unwrap();
        let custom = [
            ("VEF-C1".to_string(), FaultKind::Vef, 12.5),
            ("mine".to_string(), FaultKind::Vwv, 1e-4),
        ];
        let s = FaultSet::from_entries_with(&e, &custom, &LIM).unwrap();
        let c = s.conditions_at(2.0).0;
        assert_eq!(c[0].friction_mps2, 12.5);
        assert_eq!(c[1].k_u_m_per_v, Some(1e-4));
        // A custom preset gets the same magnitude checks.
        let bad = [("VEF-C1".to_string(), FaultKind::Vef, 500.0)];
        let err = FaultSet::from_entries_with(&e[..1], &bad, &LIM).unwrap_err();
        assert_eq!(err.key, "faults[0].preset");
        assert!(err.reason.contains("maximum drive"), "{err}");
    }

    #[test]
    fn a_custom_preset_cannot_redefine_table_7_or_miss_its_magnitude() {
        let d = |json: &str| -> PresetDef { serde_json::from_str(json).unwrap() };
        let e = d(r#"{"name": "VEF-M1", "kind": "VEF", "friction_mps2": 3}"#)
            .magnitude(0)
            .unwrap_err();
        assert_eq!(e.key, "fault_presets[0].name");
        let e = d(r#"{"name": "x", "kind": "VWV"}"#)
            .magnitude(1)
            .unwrap_err();
        assert_eq!(e.key, "fault_presets[1].k_u_m_per_v");
        let e = d(r#"{"name": "x", "kind": "VWV", "friction_mps2": 3, "k_u_m_per_v": 1e-4}"#)
            .magnitude(0)
            .unwrap_err();
        assert_eq!(e.key, "fault_presets[0].friction_mps2");
        assert_eq!(
            d(r#"{"name": "x", "kind": "VWV", "k_u_m_per_v": 1e-4}"#)
                .magnitude(0)
                .unwrap(),
            1e-4
        );
    }
}
