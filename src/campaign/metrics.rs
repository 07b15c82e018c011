//! Per-case statistics after the fault time TF, from a case's `.out`: RMS and maximum of the
//! response channels (eq 23 and the expected maxima are formed from these across cases in
//! [`super::summary`]), and e_IEBP of eq 22 for each blade.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::outfile::{si_factor, OutFile};

/// Response channels summarised when the `.out` has them (OpenFAST names): rotor, platform
/// motions, tower-base moments, blade-root moments.
pub const RESPONSE_CHANNELS: &[&str] = &[
    "RotSpeed",
    "GenPwr",
    "RotThrust",
    "PtfmRoll",
    "PtfmPitch",
    "PtfmYaw",
    "TwrBsMxt",
    "TwrBsMyt",
    "TwrBsMzt",
    "RootMxc1",
    "RootMxc2",
    "RootMxc3",
    "RootMyc1",
    "RootMyc2",
    "RootMyc3",
    "RootMzc1",
    "RootMzc2",
    "RootMzc3",
];

/// The channels every engine must give.
pub const REQUIRED_CHANNELS: &[&str] = &["RotSpeed", "GenPwr", "RotThrust"];

/// What one finished case measured.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CaseMetrics {
    /// e_IEBP per blade from TF to the end (rad²·s, eq 22); `None` without pitch channels.
    pub e_iebp_rad2s: [Option<f64>; 3],
    /// RMS after TF per channel, in the `.out`'s units.
    pub rms: BTreeMap<String, f64>,
    /// Maximum of |x| after TF per channel, in the `.out`'s units.
    pub max_abs: BTreeMap<String, f64>,
    /// Mean after TF per channel, in the `.out`'s units.
    pub mean: BTreeMap<String, f64>,
    /// Units of each channel as written in the `.out`.
    pub units: BTreeMap<String, String>,
}

/// RMS, max |x| and mean of `x` over rows with `t >= t0`.
pub fn stats_after(t: &[f64], x: &[f64], t0: f64) -> Option<(f64, f64, f64)> {
    let mut n = 0usize;
    let (mut s2, mut mx, mut s) = (0.0, 0.0f64, 0.0);
    for (&ti, &xi) in t.iter().zip(x) {
        if ti >= t0 {
            n += 1;
            s2 += xi * xi;
            s += xi;
            mx = mx.max(xi.abs());
        }
    }
    (n > 0).then(|| ((s2 / n as f64).sqrt(), mx, s / n as f64))
}

/// ∫_{t0}^{T} (β − β_c)² dt by the trapezoid rule, both in rad.
pub fn iebp(t: &[f64], beta: &[f64], beta_c: &[f64], t0: f64) -> f64 {
    let mut e = 0.0;
    for i in 1..t.len() {
        if t[i - 1] < t0 {
            continue;
        }
        let a = (beta[i - 1] - beta_c[i - 1]).powi(2);
        let b = (beta[i] - beta_c[i]).powi(2);
        e += 0.5 * (a + b) * (t[i] - t[i - 1]);
    }
    e
}

/// e_IEBP per blade from a file with actual and commanded pitch channels: `BldPitch<b>` with
/// `BlPitchC<b>` (the built-in rotor's `.out`), or `Beta<b>` with `BetaC<b>` (the DLL's log),
/// unit strings converted to rad.
pub fn e_iebp_from(o: &OutFile, t0: f64) -> [Option<f64>; 3] {
    let mut r = [None; 3];
    for (b, slot) in r.iter_mut().enumerate() {
        for (act, cmd) in [("BldPitch", "BlPitchC"), ("Beta", "BetaC")] {
            let (a, c) = (format!("{act}{}", b + 1), format!("{cmd}{}", b + 1));
            if let (Some(x), Some(y)) = (o.col(&a), o.col(&c)) {
                let fa = o.unit(&a).and_then(si_factor);
                let fc = o.unit(&c).and_then(si_factor);
                if let (Some(fa), Some(fc)) = (fa, fc) {
                    let xa: Vec<f64> = x.iter().map(|v| v * fa).collect();
                    let yc: Vec<f64> = y.iter().map(|v| v * fc).collect();
                    *slot = Some(iebp(&o.time(), &xa, &yc, t0));
                    break;
                }
            }
        }
    }
    r
}

/// The statistics of one case's response `.out` after `t0`, with e_IEBP from `pitch` (the
/// same file for the built-in engine, the DLL's log for OpenFAST).
pub fn case_metrics(out: &OutFile, pitch: &OutFile, t0: f64) -> CaseMetrics {
    let mut m = CaseMetrics {
        e_iebp_rad2s: e_iebp_from(pitch, t0),
        ..Default::default()
    };
    let t = out.time();
    for ch in RESPONSE_CHANNELS {
        if let Some(x) = out.col(ch) {
            if let Some((rms, mx, mean)) = stats_after(&t, &x, t0) {
                m.rms.insert(ch.to_string(), rms);
                m.max_abs.insert(ch.to_string(), mx);
                m.mean.insert(ch.to_string(), mean);
                m.units
                    .insert(ch.to_string(), out.unit(ch).unwrap_or("").to_string());
            }
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_and_iebp_by_hand() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let x = [100.0, 3.0, -4.0, 0.0];
        let (rms, mx, mean) = stats_after(&t, &x, 1.0).unwrap();
        assert!((rms - (25.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(mx, 4.0);
        assert!((mean + 1.0 / 3.0).abs() < 1e-12);
        // Constant error 0.1 rad from t=1 to 3: 0.01 * 2.
        let b = [9.0, 0.1, 0.1, 0.1];
        let c = [0.0; 4];
        assert!((iebp(&t, &b, &c, 1.0) - 0.02).abs() < 1e-15);
    }

    #[test]
    fn iebp_converts_degrees() {
        let text = "Time BldPitch1 BlPitchC1\n(s) (deg) (deg)\n0 1 0\n1 1 0\n2 1 0\n";
        let o = OutFile::parse(text, "t").unwrap();
        let e = e_iebp_from(&o, 0.0);
        let want = (1.0f64.to_radians()).powi(2) * 2.0;
        assert!((e[0].unwrap() - want).abs() < 1e-15);
        assert_eq!(e[1], None);
    }
}
