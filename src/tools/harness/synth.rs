//! Synthetic inputs for `replay` and `track`, without a file: generator speed, pitch command
//! and per-blade aerodynamic moment M_A built from steps, ramps, sines and seeded
//! band-limited noise, described by a small JSON (`docs/reference/cli.md`).
//!
//! ```json
//! {"duration_s": 60, "dt_s": 0.0125,
//!  "gen_speed_radps": {"mean": 122.9, "sines": [{"amplitude": 5, "period_s": 25}],
//!                      "noise": {"std": 1, "f_lo_hz": 0.05, "f_hi_hz": 0.5, "seed": 1}},
//!  "m_a_nm": [{"mean": -20000, "steps": [{"t_s": 30, "delta": 10000}]}, {"mean": -20000}, {"mean": -20000}]}
//! ```
//!
//! Every signal is `mean` + Σ steps (`delta` from `t_s` on) + Σ ramps (0 before `t0_s`, rising
//! linearly to `delta` at `t1_s`, held after) + Σ sines (`amplitude` sin(2π t/`period_s` +
//! `phase_deg`)) + noise (flat spectrum between `f_lo_hz` and `f_hi_hz`, random phases from
//! `seed`, scaled to standard deviation `std`). Units are those of the key (rad/s, rad, N·m).

use serde::Deserialize;

use crate::model::sim::wind::{fft, SplitMix64};

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Step {
    pub t_s: f64,
    pub delta: f64,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ramp {
    pub t0_s: f64,
    pub t1_s: f64,
    pub delta: f64,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sine {
    pub amplitude: f64,
    pub period_s: f64,
    #[serde(default)]
    pub phase_deg: f64,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Noise {
    pub std: f64,
    pub f_lo_hz: f64,
    pub f_hi_hz: f64,
    #[serde(default)]
    pub seed: u64,
}

/// One synthetic signal.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Signal {
    pub mean: f64,
    pub steps: Vec<Step>,
    pub ramps: Vec<Ramp>,
    pub sines: Vec<Sine>,
    pub noise: Option<Noise>,
}

/// M_A: one signal for every blade, or one per blade.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum PerBlade {
    All(Signal),
    Each(Box<[Signal; 3]>),
}

/// The whole description.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SynthSpec {
    pub duration_s: f64,
    #[serde(default = "default_dt")]
    pub dt_s: f64,
    /// Generator speed for `replay` (rad/s); default rated 122.9096.
    #[serde(default)]
    pub gen_speed_radps: Option<Signal>,
    /// Measured pitch sent with the first call of `replay` (rad), and the pitch command of
    /// `track`; default 0.
    #[serde(default)]
    pub pitch_rad: Option<Signal>,
    /// Hub-height wind (record 27) for `replay` (m/s); default 0.
    #[serde(default)]
    pub wind_mps: Option<Signal>,
    /// Aerodynamic pitching moment (N·m, positive toward feather); default 0.
    #[serde(default)]
    pub m_a_nm: Option<PerBlade>,
}

fn default_dt() -> f64 {
    0.0125
}

/// The generated series on the grid t_k = k dt, k = 0..=n.
#[derive(Clone, Debug, PartialEq)]
pub struct SynthSeries {
    pub time_s: Vec<f64>,
    pub gen_speed_radps: Vec<f64>,
    pub pitch_rad: Vec<f64>,
    pub wind_mps: Vec<f64>,
    pub m_a_nm: [Vec<f64>; 3],
}

/// Why a synthetic-input spec was rejected; the messages name the file or inline JSON, the
/// key and the value.
#[derive(Debug)]
pub enum SynthError {
    /// The spec file could not be read.
    Read { file: String, error: std::io::Error },
    /// The text is not JSON.
    Json {
        what: String,
        error: serde_json::Error,
    },
    /// A key is unknown or its value has the wrong type.
    Key {
        what: String,
        key: String,
        error: serde_json::Error,
    },
    /// A value is out of its range.
    Value {
        key: String,
        value: f64,
        why: String,
    },
}

impl std::fmt::Display for SynthError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SynthError::Read { file, error } => {
                write!(f, "synthetic input '{file}': cannot read: {error}")
            }
            SynthError::Json { what, error } => write!(f, "{what}: malformed JSON: {error}"),
            SynthError::Key { what, key, error } => write!(f, "{what}: key `{key}`: {error}"),
            SynthError::Value { key, value, why } => {
                write!(f, "synthetic input: `{key}` = {value}: {why}")
            }
        }
    }
}

impl std::error::Error for SynthError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            SynthError::Read { error, .. } => Some(error),
            SynthError::Json { error, .. } | SynthError::Key { error, .. } => Some(error),
            SynthError::Value { .. } => None,
        }
    }
}

fn check(cond: bool, key: &str, value: f64, why: &str) -> Result<(), SynthError> {
    if cond {
        Ok(())
    } else {
        Err(SynthError::Value {
            key: key.into(),
            value,
            why: why.into(),
        })
    }
}

impl Signal {
    fn validate(&self, key: &str) -> Result<(), SynthError> {
        let fin =
            |v: f64, k: &str| check(v.is_finite(), &format!("{key}.{k}"), v, "must be finite");
        fin(self.mean, "mean")?;
        for (i, s) in self.steps.iter().enumerate() {
            fin(s.t_s, &format!("steps[{i}].t_s"))?;
            fin(s.delta, &format!("steps[{i}].delta"))?;
        }
        for (i, r) in self.ramps.iter().enumerate() {
            fin(r.delta, &format!("ramps[{i}].delta"))?;
            check(
                r.t0_s.is_finite() && r.t1_s.is_finite() && r.t1_s > r.t0_s,
                &format!("{key}.ramps[{i}].t1_s"),
                r.t1_s,
                "must be finite and after t0_s",
            )?;
        }
        for (i, s) in self.sines.iter().enumerate() {
            fin(s.amplitude, &format!("sines[{i}].amplitude"))?;
            fin(s.phase_deg, &format!("sines[{i}].phase_deg"))?;
            check(
                s.period_s.is_finite() && s.period_s > 0.0,
                &format!("{key}.sines[{i}].period_s"),
                s.period_s,
                "must be > 0",
            )?;
        }
        if let Some(n) = &self.noise {
            check(
                n.std.is_finite() && n.std >= 0.0,
                &format!("{key}.noise.std"),
                n.std,
                "must be >= 0",
            )?;
            check(
                n.f_lo_hz.is_finite()
                    && n.f_lo_hz >= 0.0
                    && n.f_hi_hz.is_finite()
                    && n.f_hi_hz > n.f_lo_hz,
                &format!("{key}.noise.f_hi_hz"),
                n.f_hi_hz,
                "need 0 <= f_lo_hz < f_hi_hz",
            )?;
        }
        Ok(())
    }

    /// The deterministic part at t.
    fn at(&self, t: f64) -> f64 {
        let mut v = self.mean;
        for s in &self.steps {
            if t >= s.t_s {
                v += s.delta;
            }
        }
        for r in &self.ramps {
            v += r.delta * ((t - r.t0_s) / (r.t1_s - r.t0_s)).clamp(0.0, 1.0);
        }
        for s in &self.sines {
            v += s.amplitude
                * (2.0 * std::f64::consts::PI * t / s.period_s + s.phase_deg.to_radians()).sin();
        }
        v
    }

    fn series(&self, n: usize, dt: f64) -> Vec<f64> {
        let mut v: Vec<f64> = (0..n).map(|k| self.at(k as f64 * dt)).collect();
        if let Some(nz) = &self.noise {
            let noise = band_limited_noise(n, dt, nz);
            for (a, b) in v.iter_mut().zip(noise) {
                *a += b;
            }
        }
        v
    }
}

/// Noise with a flat spectrum on [f_lo, f_hi], random phases, standard deviation `std` over
/// the generated period (zero if no grid frequency falls in the band).
pub fn band_limited_noise(n: usize, dt: f64, nz: &Noise) -> Vec<f64> {
    let m = n.next_power_of_two().max(2);
    let df = 1.0 / (m as f64 * dt);
    let mut rng = SplitMix64::new(nz.seed);
    let (mut re, mut im) = (vec![0.0; m], vec![0.0; m]);
    let mut count = 0usize;
    for k in 1..m / 2 {
        let f = k as f64 * df;
        let phi = 2.0 * std::f64::consts::PI * rng.next_f64();
        if f >= nz.f_lo_hz && f <= nz.f_hi_hz {
            re[k] = phi.cos();
            im[k] = phi.sin();
            re[m - k] = re[k];
            im[m - k] = -im[k];
            count += 1;
        }
    }
    if count == 0 {
        return vec![0.0; n];
    }
    fft(&mut re, &mut im, true);
    // Each line contributes amplitude 2/m... after the inverse: x = (2/ m) Σ cos → variance
    // count · 2 / m² per unit; scale to std over the whole period.
    let var: f64 = re.iter().map(|x| x * x).sum::<f64>() / m as f64;
    let s = nz.std / var.sqrt();
    re.truncate(n);
    re.iter().map(|x| x * s).collect()
}

impl SynthSpec {
    /// Parse and validate. `text` is the JSON itself when it starts with `{`, else a file
    /// name to read.
    pub fn load(text_or_file: &str) -> Result<SynthSpec, SynthError> {
        let (text, what) = if text_or_file.trim_start().starts_with('{') {
            (
                text_or_file.to_string(),
                "synthetic input (inline JSON)".to_string(),
            )
        } else {
            let t = std::fs::read_to_string(text_or_file).map_err(|error| SynthError::Read {
                file: text_or_file.into(),
                error,
            })?;
            (t, format!("synthetic input '{text_or_file}'"))
        };
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|error| SynthError::Json {
                what: what.clone(),
                error,
            })?;
        let spec: SynthSpec = serde_path_to_error::deserialize(v).map_err(|e| SynthError::Key {
            what: what.clone(),
            key: e.path().to_string(),
            error: e.into_inner(),
        })?;
        spec.validate()?;
        Ok(spec)
    }

    fn validate(&self) -> Result<(), SynthError> {
        check(
            self.duration_s.is_finite() && self.duration_s > 0.0,
            "duration_s",
            self.duration_s,
            "must be > 0",
        )?;
        check(
            self.dt_s.is_finite() && self.dt_s > 0.0 && self.dt_s <= 1.0,
            "dt_s",
            self.dt_s,
            "must be in (0, 1] s",
        )?;
        check(
            self.duration_s / self.dt_s <= 1.0e7,
            "duration_s",
            self.duration_s,
            "more than 10 million samples",
        )?;
        for (k, s) in [
            ("gen_speed_radps", &self.gen_speed_radps),
            ("pitch_rad", &self.pitch_rad),
            ("wind_mps", &self.wind_mps),
        ] {
            if let Some(s) = s {
                s.validate(k)?;
            }
        }
        match &self.m_a_nm {
            Some(PerBlade::All(s)) => s.validate("m_a_nm")?,
            Some(PerBlade::Each(s)) => {
                for (b, s) in s.iter().enumerate() {
                    s.validate(&format!("m_a_nm[{b}]"))?;
                }
            }
            None => {}
        }
        Ok(())
    }

    /// Generate the series.
    pub fn generate(&self) -> SynthSeries {
        let n = (self.duration_s / self.dt_s).round() as usize + 1;
        let dt = self.dt_s;
        let or = |s: &Option<Signal>, mean: f64| {
            s.clone()
                .unwrap_or(Signal {
                    mean,
                    ..Signal::default()
                })
                .series(n, dt)
        };
        let m_a = match &self.m_a_nm {
            None => [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            Some(PerBlade::All(s)) => {
                let v = s.series(n, dt);
                [v.clone(), v.clone(), v]
            }
            Some(PerBlade::Each(s)) => [s[0].series(n, dt), s[1].series(n, dt), s[2].series(n, dt)],
        };
        SynthSeries {
            time_s: (0..n).map(|k| k as f64 * dt).collect(),
            gen_speed_radps: or(
                &self.gen_speed_radps,
                crate::model::controller::constants::PC_REF_SPD_RADPS,
            ),
            pitch_rad: or(&self.pitch_rad, 0.0),
            wind_mps: or(&self.wind_mps, 0.0),
            m_a_nm: m_a,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deterministic_parts_add_up() {
        let s = SynthSpec::load(
            r#"{"duration_s": 10, "dt_s": 0.5,
                "gen_speed_radps": {"mean": 100, "steps": [{"t_s": 2, "delta": 5}],
                                    "ramps": [{"t0_s": 4, "t1_s": 6, "delta": 2}],
                                    "sines": [{"amplitude": 1, "period_s": 8, "phase_deg": 90}]}}"#,
        )
        .unwrap()
        .generate();
        assert_eq!(s.time_s.len(), 21);
        let g = |t: f64| s.gen_speed_radps[(t / 0.5) as usize];
        // t = 0: mean + cos(0) = 101; t = 2: +5 step, sine cos(π/2) = 0; t = 5: ramp half.
        assert!((g(0.0) - 101.0).abs() < 1e-12);
        assert!((g(2.0) - 105.0).abs() < 1e-12);
        assert!(
            (g(5.0)
                - (105.0
                    + 1.0
                    + (2.0 * std::f64::consts::PI * 5.0 / 8.0 + std::f64::consts::FRAC_PI_2)
                        .sin()))
            .abs()
                < 1e-12
        );
        assert!(s.m_a_nm.iter().all(|v| v.iter().all(|&x| x == 0.0)));
    }

    #[test]
    fn noise_has_its_std_and_band_and_a_seed_repeats() {
        let nz = Noise {
            std: 2.0,
            f_lo_hz: 0.1,
            f_hi_hz: 0.5,
            seed: 3,
        };
        let n = 1 << 14;
        let dt = 0.0125;
        let x = band_limited_noise(n, dt, &nz);
        let var = x.iter().map(|v| v * v).sum::<f64>() / n as f64;
        assert!((var.sqrt() - 2.0).abs() < 1e-9, "{}", var.sqrt());
        // All power inside the band.
        let (mut re, mut im) = (x.clone(), vec![0.0; n]);
        fft(&mut re, &mut im, false);
        let df = 1.0 / (n as f64 * dt);
        let (mut inside, mut total) = (0.0, 0.0);
        for k in 1..n / 2 {
            let p = re[k] * re[k] + im[k] * im[k];
            total += p;
            if (k as f64 * df) >= 0.1 && (k as f64 * df) <= 0.5 {
                inside += p;
            }
        }
        println!(
            "noise: std {:.6}, power in band {:.6} of total",
            var.sqrt(),
            inside / total
        );
        assert!(inside / total > 0.999999);
        assert_eq!(x, band_limited_noise(n, dt, &nz));
        assert_ne!(
            x,
            band_limited_noise(
                n,
                dt,
                &Noise {
                    seed: 4,
                    ..nz.clone()
                }
            )
        );
    }

    #[test]
    fn per_blade_moments_and_bad_specs() {
        let s = SynthSpec::load(
            r#"{"duration_s": 1, "m_a_nm": [{"mean": 1}, {"mean": 2}, {"mean": 3}]}"#,
        )
        .unwrap()
        .generate();
        assert_eq!(
            (s.m_a_nm[0][0], s.m_a_nm[1][5], s.m_a_nm[2][80]),
            (1.0, 2.0, 3.0)
        );
        assert_eq!(
            s.gen_speed_radps[0],
            crate::model::controller::constants::PC_REF_SPD_RADPS
        );
        let e = SynthSpec::load(r#"{"duration_s": -1}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`duration_s` = -1"), "{e}");
        let e = SynthSpec::load(r#"{"duration_s": 1, "gen_speed": {}}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("gen_speed"), "{e}");
        let e = SynthSpec::load(
            r#"{"duration_s": 1, "pitch_rad": {"sines": [{"amplitude": 1, "period_s": 0}]}}"#,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("pitch_rad.sines[0].period_s"), "{e}");
        let e = SynthSpec::load("/nonexistent/s.json")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("/nonexistent/s.json") && e.contains("cannot read"),
            "{e}"
        );
    }
}
