//! The per-turbine log: one row per call in the OpenFAST text `.out` layout
//! ([`crate::outfile`]: channel names on line 7, units on line 8, tab separated) and OpenFAST's
//! units (rpm, kN-m, deg; bar and mm for the actuator), so that the readers engineers already
//! use for OpenFAST output read it unchanged. SI inside; converted here, at the edge.
//!
//! Owns the file and its buffer; writes buffered, flushes on [`Log::finish`] (the host's final
//! call) and on drop. Rows are formatted straight into the buffer: no allocation per row. It
//! knows the column layout, not the physics.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// Values of one hydraulic blade for one row (SI).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BladeRow {
    pub beta_rad: f64,
    pub beta_dot_radps: f64,
    pub x_vs_m: f64,
    pub u_v: f64,
    pub p_a_pa: f64,
    pub p_b_pa: f64,
    pub x_p_m: f64,
    pub m_a_nm: f64,
    pub fault_code: u32,
    pub e_iebp_rad2s: f64,
}

/// The detector's values of one blade for one row (SI), `docs/detection.md`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DetectorRow {
    /// Spool residual x_vs,measured − bias − x̂_vs (m).
    pub residual_m: f64,
    /// CUSUM statistic as a fraction of its threshold.
    pub stat_fraction: f64,
    pub alarm: u32,
    /// Isolated class, the bits of `Fault<b>`.
    pub fault_class: u32,
    pub est_spool_m: f64,
    pub est_k_u_m_per_v: f64,
    pub est_friction_mps2: f64,
}

/// Detector channels per blade, appended after all blade channels when the detector runs.
pub const DETECTOR_CHANNELS: [(&str, &str); 7] = [
    ("ResXvs", "(m)"),
    ("DetStat", "(-)"),
    ("Alarm", "(-)"),
    ("FaultClass", "(-)"),
    ("EstXvs", "(m)"),
    ("EstKu", "(m/V)"),
    ("EstFc", "(m/s^2)"),
];

/// One row.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Row {
    pub time_s: f64,
    pub gen_speed_radps: f64,
    pub gen_torque_nm: f64,
    pub beta_cmd_rad: [f64; 3],
    /// Ideal actuator: the measured pitch; hydraulic: unused (see `blades`).
    pub beta_meas_rad: [f64; 3],
    /// `Some` for the hydraulic actuator.
    pub blades: Option<[BladeRow; 3]>,
    /// `Some` when the detector runs (hydraulic only).
    pub detector: Option<[DetectorRow; 3]>,
}

/// Channel names and units (ASCII, without parentheses), in column order. Names and units
/// follow OpenFAST where OpenFAST has the quantity (`GenSpeed` rpm, `GenTq` kN-m,
/// `BlPitchC<b>` and `BldPitch<b>` deg); the actuator channels use deg, mm, bar and kN-m.
pub fn channels(hydraulic: bool) -> Vec<(String, &'static str)> {
    let mut c: Vec<(String, &'static str)> = vec![
        ("Time".into(), "s"),
        ("GenSpeed".into(), "rpm"),
        ("GenTq".into(), "kN-m"),
    ];
    for b in 1..=3 {
        c.push((format!("BlPitchC{b}"), "deg"));
    }
    if hydraulic {
        for b in 1..=3 {
            for (n, u) in BLADE_CHANNELS {
                c.push((format!("{n}{b}"), u));
            }
        }
    } else {
        for b in 1..=3 {
            c.push((format!("BldPitch{b}"), "deg"));
        }
    }
    c
}

/// The per-blade channels of the hydraulic actuator (name prefix, unit), in the order of
/// [`blade_values`]; the blade number follows the prefix.
pub const BLADE_CHANNELS: [(&str, &str); 10] = [
    ("BldPitch", "deg"),
    ("BetaDot", "deg/s"),
    ("Xvs", "mm"),
    ("U", "V"),
    ("PA", "bar"),
    ("PB", "bar"),
    ("Xp", "mm"),
    ("MA", "kN-m"),
    ("Fault", "-"),
    ("EIEBP", "deg^2-s"),
];

/// One blade's values in the units of [`BLADE_CHANNELS`].
pub fn blade_values(b: &BladeRow) -> [f64; 10] {
    let deg = f64::to_degrees;
    [
        deg(b.beta_rad),
        deg(b.beta_dot_radps),
        b.x_vs_m * 1e3,
        b.u_v,
        b.p_a_pa * 1e-5,
        b.p_b_pa * 1e-5,
        b.x_p_m * 1e3,
        b.m_a_nm * 1e-3,
        b.fault_code as f64,
        deg(deg(b.e_iebp_rad2s)),
    ]
}

/// rad/s → rpm.
pub const RPM_PER_RADPS: f64 = 30.0 / std::f64::consts::PI;

pub struct Log {
    path: PathBuf,
    w: BufWriter<File>,
    /// One row's bytes, reused (its capacity is kept, so rows do not allocate).
    line: Vec<u8>,
    hydraulic: bool,
    detector: bool,
}

impl std::fmt::Debug for Log {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Log").field("path", &self.path).finish()
    }
}

impl Log {
    /// Create (truncate) the file and write the header.
    pub fn create(path: &Path, hydraulic: bool, header: &[String]) -> io::Result<Log> {
        Self::create_with_detector(path, hydraulic, false, header)
    }

    /// As [`Log::create`], with the detector's channels ([`DETECTOR_CHANNELS`]) appended per
    /// blade when `detector` (hydraulic only).
    pub fn create_with_detector(
        path: &Path,
        hydraulic: bool,
        detector: bool,
        header: &[String],
    ) -> io::Result<Log> {
        let detector = detector && hydraulic;
        let f = File::create(path)?;
        let mut w = BufWriter::with_capacity(1 << 16, f);
        let mut ch = channels(hydraulic);
        if detector {
            for b in 1..=3 {
                for (n, u) in DETECTOR_CHANNELS {
                    ch.push((format!("{n}{b}"), u));
                }
            }
        }
        let names: Vec<&str> = ch.iter().map(|c| c.0.as_str()).collect();
        // The detector's units carry their parentheses; the header adds them.
        let units: Vec<&str> = ch
            .iter()
            .map(|c| c.1.trim_start_matches('(').trim_end_matches(')'))
            .collect();
        let line = |i: usize| header.get(i).map(String::as_str).unwrap_or("");
        crate::outfile::write_header(
            &mut w,
            [line(0), line(1)],
            // The legend only where its columns are (an ideal-actuator log has neither).
            if hydraulic {
                "Fault<b> is a bitmask: 1 VEF, 2 VSL, 4 VWV, 8 VCS; EIEBP<b> is e_IEBP of eq 22 so far (deg^2-s)."
            } else {
                "Ideal actuator: BldPitch<b> is the host's measured pitch."
            },
            &names,
            &units,
        )?;
        Ok(Log {
            path: path.to_path_buf(),
            w,
            line: Vec::with_capacity(4096),
            hydraulic,
            detector,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Append one row (buffered). The numbers are formatted by [`crate::numfmt`] into a
    /// reused line buffer, byte for byte what `{:.6}`, `{:.6e}`, `{:.8e}`, `{:.4}` and `{}`
    /// print, then written in one piece.
    pub fn write_row(&mut self, r: &Row) -> io::Result<()> {
        use crate::numfmt::{push_exp, push_fixed, push_u64};
        let l = &mut self.line;
        l.clear();
        let deg = f64::to_degrees;
        push_fixed(l, r.time_s, 6);
        l.push(b'\t');
        push_exp(l, r.gen_speed_radps * RPM_PER_RADPS, 6);
        l.push(b'\t');
        push_exp(l, r.gen_torque_nm * 1e-3, 6);
        for v in r.beta_cmd_rad {
            l.push(b'\t');
            push_exp(l, deg(v), 8);
        }
        match (&r.blades, self.hydraulic) {
            (Some(bl), true) => {
                for b in bl {
                    for v in blade_values(b) {
                        l.push(b'\t');
                        push_exp(l, v, 8);
                    }
                }
            }
            _ => {
                for v in r.beta_meas_rad {
                    l.push(b'\t');
                    push_exp(l, deg(v), 8);
                }
            }
        }
        if self.detector {
            let d = r.detector.unwrap_or_default();
            for b in &d {
                l.push(b'\t');
                push_exp(l, b.residual_m, 6);
                l.push(b'\t');
                push_fixed(l, b.stat_fraction, 4);
                l.push(b'\t');
                push_u64(l, u64::from(b.alarm));
                l.push(b'\t');
                push_u64(l, u64::from(b.fault_class));
                for v in [b.est_spool_m, b.est_k_u_m_per_v, b.est_friction_mps2] {
                    l.push(b'\t');
                    push_exp(l, v, 6);
                }
            }
        }
        l.push(b'\n');
        self.w.write_all(l)
    }

    /// Flush everything written so far (the host's final call).
    pub fn finish(&mut self) -> io::Result<()> {
        self.w.flush()
    }
}

impl Drop for Log {
    fn drop(&mut self) {
        let _ = self.w.flush();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header_of(hydraulic: bool) -> String {
        let dir = std::env::temp_dir().join(format!("hydropitch-log-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(format!("h{hydraulic}.out"));
        let mut log = Log::create(&path, hydraulic, &["title".to_string()]).unwrap();
        log.finish().unwrap();
        std::fs::read_to_string(&path).unwrap()
    }

    #[test]
    fn the_legend_explains_only_columns_the_log_has() {
        let ideal = header_of(false);
        assert!(
            !ideal.contains("Fault") && !ideal.contains("EIEBP"),
            "ideal-actuator log explains columns it does not have:\n{ideal}"
        );
        let hyd = header_of(true);
        assert!(hyd.contains("Fault<b> is a bitmask"), "{hyd}");
        let names = channels(true);
        for c in ["Fault1", "EIEBP3"] {
            assert!(names.iter().any(|(n, _)| n == c), "{c}");
        }
    }
}
