//! Per-case statistics after the fault time TF, from a case's `.out`: RMS and maximum of the
//! response channels (eq 23 and the expected maxima are formed from these across cases in
//! `summary`), and e_IEBP of eq 22 for each blade.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::output::outfile::{si_factor, OutFile};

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
    /// The fault detector's outcome per blade, when the `.out` has its channels.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detection: Option<[BladeDetection; 3]>,
}

/// What the fault detector reported on one blade over a case, read from the `.out`'s detector
/// channels (`docs/design/detector.md` §5) and, for the truth, the plant's `Fault<b>` channel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BladeDetection {
    /// Time of the first row with `Alarm<b>` = 1 (s); `None`: never alarmed.
    pub alarm_s: Option<f64>,
    /// `FaultClass<b>` on the last row (the bits of `Fault<b>`: 1 VEF, 2 VSL, 4 VWV, 8 VCS).
    pub class: u32,
    /// `EstXvs<b>` (converted to m from the `.out`'s unit), `EstKu<b>` (m/V), `EstFc<b>`
    /// (m/s²) on the last row (0 = not estimated).
    pub est_xvs_m: f64,
    pub est_ku_m_per_v: f64,
    pub est_fc_mps2: f64,
    /// Largest `DetStat<b>` (statistic / threshold) on rows where the blade had no fault: the
    /// whole run for a healthy blade, the rows before the onset for a faulty one.
    pub max_stat_healthy: f64,
    /// The injected fault: OR of `Fault<b>` over the run (0 = healthy).
    pub true_class: u32,
    /// Earliest onset of a fault on this blade (s), from the case's fault list.
    pub onset_s: Option<f64>,
}

/// The detector's outcome per blade from a `.out` with `Alarm<b>`, `FaultClass<b>`,
/// `DetStat<b>`, `EstXvs<b>`, `EstKu<b>`, `EstFc<b>` and `Fault<b>`; `None` when any is missing
/// (detector off, ideal actuator, or an engine whose `.out` lacks them). `onset_s[b]` is the
/// earliest fault onset on blade b+1 (`None`: healthy).
pub fn detection_from(o: &OutFile, onset_s: [Option<f64>; 3]) -> Option<[BladeDetection; 3]> {
    let t = o.time();
    let mut r = [BladeDetection::default(); 3];
    for (b, d) in r.iter_mut().enumerate() {
        let col = |n: &str| o.col(&format!("{n}{}", b + 1));
        let (alarm, class, stat) = (col("Alarm")?, col("FaultClass")?, col("DetStat")?);
        let (xvs, ku, fc, truth) = (col("EstXvs")?, col("EstKu")?, col("EstFc")?, col("Fault")?);
        let last = t.len().checked_sub(1)?;
        d.alarm_s = t
            .iter()
            .zip(&alarm)
            .find(|(_, &a)| a >= 0.5)
            .map(|(&ti, _)| ti);
        d.class = class[last].round() as u32;
        let xvs_factor = o
            .unit(&format!("EstXvs{}", b + 1))
            .and_then(si_factor)
            .unwrap_or(1.0);
        (d.est_xvs_m, d.est_ku_m_per_v, d.est_fc_mps2) =
            (xvs[last] * xvs_factor, ku[last], fc[last]);
        d.onset_s = onset_s[b];
        d.max_stat_healthy = t
            .iter()
            .zip(&stat)
            .filter(|(&ti, _)| onset_s[b].is_none_or(|on| ti < on))
            .map(|(_, &s)| s)
            .fold(0.0, f64::max);
        d.true_class = truth.iter().fold(0, |acc, &f| acc | f.round() as u32);
    }
    Some(r)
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

/// e_IEBP per blade from a file with the actual and commanded pitch channels `BldPitch<b>`
/// and `BlPitchC<b>` (the built-in rotor's `.out` and the DLL's log both write them), unit
/// strings converted to rad.
pub fn e_iebp_from(o: &OutFile, t0: f64) -> [Option<f64>; 3] {
    let mut r = [None; 3];
    for (b, slot) in r.iter_mut().enumerate() {
        let (a, c) = (format!("BldPitch{}", b + 1), format!("BlPitchC{}", b + 1));
        if let (Some(x), Some(y)) = (o.col(&a), o.col(&c)) {
            let fa = o.unit(&a).and_then(si_factor);
            let fc = o.unit(&c).and_then(si_factor);
            if let (Some(fa), Some(fc)) = (fa, fc) {
                let xa: Vec<f64> = x.iter().map(|v| v * fa).collect();
                let yc: Vec<f64> = y.iter().map(|v| v * fc).collect();
                *slot = Some(iebp(&o.time(), &xa, &yc, t0));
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

    #[test]
    fn detection_outcome_by_hand() {
        // Blade 3 faulty from t = 1 (VSL, bits 2), alarmed at 1.5; blade 1 alarmed at 0.5
        // (a false alarm); blade 2 quiet. DetStat of blade 3 counts only before its onset.
        let mut head = String::from("Time");
        let mut units = String::from("(s)");
        for b in 1..=3 {
            for n in [
                "Fault",
                "DetStat",
                "Alarm",
                "FaultClass",
                "EstXvs",
                "EstKu",
                "EstFc",
            ] {
                head += &format!("\t{n}{b}");
                units += if n == "EstXvs" { "\t(mm)" } else { "\t(-)" };
            }
        }
        let rows = [
            "0\t0\t0.1\t0\t0\t0\t0\t0\t0\t0.2\t0\t0\t0\t0\t0\t0\t0.3\t0\t0\t0\t0\t0",
            "0.5\t0\t0.9\t1\t1\t0\t0\t55\t0\t0.1\t0\t0\t0\t0\t0\t0\t0.4\t0\t0\t0\t0\t0",
            "1\t0\t0.2\t1\t1\t0\t0\t56\t0\t0.1\t0\t0\t0\t0\t0\t2\t0.8\t0\t0\t0\t0\t0",
            "1.5\t0\t0.2\t1\t1\t0\t0\t57\t0\t0.1\t0\t0\t0\t0\t0\t2\t3.0\t1\t2\t-5\t0\t0",
        ];
        let text = format!("{head}\n{units}\n{}\n", rows.join("\n"));
        let o = OutFile::parse(&text, "t").unwrap();
        let d = detection_from(&o, [None, None, Some(1.0)]).unwrap();
        assert_eq!(d[0].alarm_s, Some(0.5));
        assert_eq!((d[0].class, d[0].est_fc_mps2), (1, 57.0));
        assert_eq!(d[0].max_stat_healthy, 0.9);
        assert_eq!(d[1].alarm_s, None);
        assert_eq!(d[1].max_stat_healthy, 0.2);
        assert_eq!(d[2].alarm_s, Some(1.5));
        assert_eq!(
            (d[2].class, d[2].true_class, d[2].est_xvs_m),
            (2, 2, -0.005)
        );
        // Only the rows before the onset at t = 1: 0.3 and 0.4.
        assert_eq!(d[2].max_stat_healthy, 0.4);
        // Without the detector's channels there is no outcome.
        let bare = OutFile::parse("Time\tFault1\n(s)\t(-)\n0\t0\n", "t").unwrap();
        assert_eq!(detection_from(&bare, [None; 3]), None);
    }
}
