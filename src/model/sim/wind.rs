//! Hub-height wind for the built-in rotor: steady, step, ramp, a time series, and turbulent
//! wind from the IEC 61400-1 Kaimal spectrum (normal turbulence model).
//!
//! Turbulence (IEC 61400-1 ed. 3, §6.3.1.3 and Annex B):
//! - σ₁ = I_ref (0.75 V_hub + 5.6 m/s), I_ref = 0.16 / 0.14 / 0.12 for classes A / B / C;
//! - longitudinal Kaimal spectrum S₁(f) = σ₁² · 4 L₁/V / (1 + 6 f L₁/V)^(5/3), L₁ = 8.1 Λ₁,
//!   Λ₁ = 0.7 z for z ≤ 60 m, else 42 m (L₁ = 340.2 m at the 90-m hub);
//! - coherence of the longitudinal component at separation r:
//!   Coh(r, f) = exp(−12 √((f r/V)² + (0.12 r/L_c)²)), L_c = L₁.
//!
//! The point series is synthesised with random phases and deterministic amplitudes
//! √(2 S₁(f_k) Δf) on the frequencies k/T of a period T ≥ the run (inverse FFT; seeded
//! SplitMix64, so a seed gives the same wind on every machine). The rotor-effective wind is
//! the disc average of a field with that point spectrum and coherence: its spectrum is
//! S₁(f) · A(f), A(f) = (1/n²) Σᵢⱼ Coh(|xᵢ − xⱼ|, f) over n equal-area points on the disc, and
//! it is made with the same phases and amplitudes √(2 S₁ A Δf). Variance below 1/T is not
//! represented (documented in `docs/design/simulator.md` with the fraction lost).

use std::f64::consts::PI;

/// IEC turbulence category.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TurbulenceClass {
    A,
    B,
    C,
}

impl TurbulenceClass {
    /// I_ref, the expected turbulence intensity at 15 m/s.
    pub fn i_ref(self) -> f64 {
        match self {
            TurbulenceClass::A => 0.16,
            TurbulenceClass::B => 0.14,
            TurbulenceClass::C => 0.12,
        }
    }
}

/// σ₁ of the normal turbulence model (m/s).
pub fn ntm_sigma_mps(class: TurbulenceClass, v_hub_mps: f64) -> f64 {
    class.i_ref() * (0.75 * v_hub_mps + 5.6)
}

/// Integral scale parameter L₁ = 8.1 Λ₁ (m) of the longitudinal component at hub height z.
pub fn kaimal_length_m(hub_height_m: f64) -> f64 {
    8.1 * 0.7 * hub_height_m.min(60.0)
}

/// One-sided Kaimal spectrum (m²/s² per Hz).
pub fn kaimal_psd(f_hz: f64, sigma_mps: f64, length_m: f64, v_hub_mps: f64) -> f64 {
    let tl = length_m / v_hub_mps;
    sigma_mps * sigma_mps * 4.0 * tl / (1.0 + 6.0 * f_hz * tl).powf(5.0 / 3.0)
}

/// The IEC coherence of the longitudinal component.
pub fn iec_coherence(r_m: f64, f_hz: f64, v_hub_mps: f64, lc_m: f64) -> f64 {
    (-12.0 * ((f_hz * r_m / v_hub_mps).powi(2) + (0.12 * r_m / lc_m).powi(2)).sqrt()).exp()
}

/// Disc-averaging of a field with the IEC coherence: A(f) = mean of Coh over all point pairs
/// of an equal-area polar grid on the rotor disc (8 rings × 16 points).
pub struct RotorAdmittance {
    /// (separation m, weight) with weights summing to 1, by increasing separation.
    bins: Vec<(f64, f64)>,
    /// The largest weight of the bins after each bin (0 after the last).
    max_weight_after: Vec<f64>,
}

impl RotorAdmittance {
    pub fn new(radius_m: f64) -> Self {
        let (nr, nt) = (8usize, 16usize);
        let mut pts = Vec::with_capacity(nr * nt);
        for i in 0..nr {
            let r = radius_m * ((i as f64 + 0.5) / nr as f64).sqrt();
            for j in 0..nt {
                // Stagger alternate rings so no two rings line up.
                let th = 2.0 * PI * (j as f64 + 0.5 * (i % 2) as f64) / nt as f64;
                pts.push((r * th.cos(), r * th.sin()));
            }
        }
        // Histogram of pair separations in 0.25-m bins (exact enough: Coh is smooth in r).
        let bin = 0.25;
        let nb = (2.0 * radius_m / bin).ceil() as usize + 2;
        let mut w = vec![0.0; nb];
        let n2 = (pts.len() * pts.len()) as f64;
        for a in &pts {
            for b in &pts {
                let d = ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
                w[(d / bin).round() as usize] += 1.0 / n2;
            }
        }
        let bins: Vec<(f64, f64)> = w
            .iter()
            .enumerate()
            .filter(|(_, &x)| x > 0.0)
            .map(|(k, &x)| (k as f64 * bin, x))
            .collect();
        let mut max_weight_after = vec![0.0f64; bins.len()];
        for k in (0..bins.len().saturating_sub(1)).rev() {
            max_weight_after[k] = max_weight_after[k + 1].max(bins[k + 1].1);
        }
        RotorAdmittance {
            bins,
            max_weight_after,
        }
    }

    /// A(f) ∈ (0, 1].
    ///
    /// The sum over the bins in order of separation, stopped where no later bin can change
    /// it: the coherence falls with the separation, so once the largest later weight times
    /// this bin's coherence is at most 2⁻⁵⁵ of the sum (half of the smallest half-ulp a sum
    /// of that size can have; the other half is a margin for the rounding of the later terms),
    /// adding any later term would round back to the same sum. The result is the full sum bit for bit, with a fraction of the `exp` calls at the
    /// higher frequencies.
    pub fn at(&self, f_hz: f64, v_hub_mps: f64, lc_m: f64) -> f64 {
        let mut sum = 0.0;
        for (&(r, w), &w_after) in self.bins.iter().zip(&self.max_weight_after) {
            let coh = iec_coherence(r, f_hz, v_hub_mps, lc_m);
            sum += w * coh;
            if w_after * coh <= sum * NEGLIGIBLE_FRACTION {
                break;
            }
        }
        sum
    }
}

/// 2⁻⁵⁵: a positive term within a factor 1 + 2⁻⁴⁹ of this fraction of a positive sum is less
/// than half the sum's ulp (ulp(s) > s·2⁻⁵³), so adding it leaves the sum unchanged.
const NEGLIGIBLE_FRACTION: f64 = 1.0 / (1u64 << 55) as f64;

/// SplitMix64 (Steele, Lea and Flood 2014): a tiny, fully specified generator, so that a seed
/// gives the same wind on every platform and version.
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// In-place radix-2 FFT of (re, im); `inverse` uses e^{+i}. No scaling. Length a power of 2.
pub fn fft(re: &mut [f64], im: &mut [f64], inverse: bool) {
    let n = re.len();
    assert!(n.is_power_of_two() && im.len() == n);
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let sign = if inverse { 1.0 } else { -1.0 };
    // The twiddle factors of a stage are the same for every block of it: computed once per
    // stage (the same sin_cos calls, so the same values), not once per block.
    let mut twiddle: Vec<(f64, f64)> = Vec::with_capacity(n / 2);
    let mut len = 2;
    while len <= n {
        let ang = sign * 2.0 * PI / len as f64;
        twiddle.clear();
        twiddle.extend((0..len / 2).map(|k| (ang * k as f64).sin_cos()));
        for start in (0..n).step_by(len) {
            for (k, &(s, c)) in twiddle.iter().enumerate() {
                let (a, b) = (start + k, start + k + len / 2);
                let tr = re[b] * c - im[b] * s;
                let ti = re[b] * s + im[b] * c;
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
            }
        }
        len <<= 1;
    }
}

/// A turbulent wind realisation on a uniform grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Turbulence {
    pub mean_mps: f64,
    pub class: TurbulenceClass,
    pub seed: u64,
    pub dt_s: f64,
    /// σ₁ of the class at this mean (m/s).
    pub sigma_target_mps: f64,
    /// Fluctuation of the hub-height point wind (m/s), one period.
    pub point_mps: Vec<f64>,
    /// Fluctuation of the rotor-effective wind (m/s), same phases.
    pub rotor_mps: Vec<f64>,
}

/// Sample interval of the generated wind (s), as the paper's TurbSim boxes (0.05 s).
pub const TURBULENCE_DT_S: f64 = 0.05;

impl Turbulence {
    /// Generate at least `duration_s` of wind (the period is the next power-of-two number of
    /// 0.05-s samples, at least 2¹⁴ = 819.2 s) for a rotor of `radius_m` at `hub_height_m`.
    pub fn generate(
        mean_mps: f64,
        class: TurbulenceClass,
        seed: u64,
        duration_s: f64,
        hub_height_m: f64,
        radius_m: f64,
    ) -> Turbulence {
        let dt = TURBULENCE_DT_S;
        let need = (duration_s / dt).ceil() as usize + 2;
        let n = need.next_power_of_two().max(1 << 14);
        let df = 1.0 / (n as f64 * dt);
        let sigma = ntm_sigma_mps(class, mean_mps);
        let l1 = kaimal_length_m(hub_height_m);
        let adm = RotorAdmittance::new(radius_m);
        let mut rng = SplitMix64::new(seed);
        let (mut pr, mut pi) = (vec![0.0; n], vec![0.0; n]);
        let (mut rr, mut ri) = (vec![0.0; n], vec![0.0; n]);
        for k in 1..n / 2 {
            let f = k as f64 * df;
            let a = (2.0 * kaimal_psd(f, sigma, l1, mean_mps) * df).sqrt();
            let ar = a * adm.at(f, mean_mps, l1).sqrt();
            let phi = 2.0 * PI * rng.next_f64();
            let (s, c) = phi.sin_cos();
            // x[m] = Σ_k a_k cos(2π k m/n + φ_k) = (1/n) Σ X e^{+i...} with X_k = (n/2) a e^{iφ}.
            let h = 0.5 * n as f64;
            pr[k] = h * a * c;
            pi[k] = h * a * s;
            pr[n - k] = pr[k];
            pi[n - k] = -pi[k];
            rr[k] = h * ar * c;
            ri[k] = h * ar * s;
            rr[n - k] = rr[k];
            ri[n - k] = -ri[k];
        }
        fft(&mut pr, &mut pi, true);
        fft(&mut rr, &mut ri, true);
        let scale = 1.0 / n as f64;
        Turbulence {
            mean_mps,
            class,
            seed,
            dt_s: dt,
            sigma_target_mps: sigma,
            point_mps: pr.iter().map(|v| v * scale).collect(),
            rotor_mps: rr.iter().map(|v| v * scale).collect(),
        }
    }

    fn interp(v: &[f64], dt: f64, t_s: f64) -> f64 {
        let n = v.len();
        let x = (t_s / dt).max(0.0);
        // x ≥ 0 (NaN became 0): truncation is the floor, without a libm call.
        let i = x as usize;
        let f = x - i as f64;
        v[i % n] * (1.0 - f) + v[(i + 1) % n] * f
    }

    /// (hub-height point wind, rotor-effective wind) at time t ≥ 0 (m/s).
    pub fn at(&self, t_s: f64) -> (f64, f64) {
        (
            self.mean_mps + Self::interp(&self.point_mps, self.dt_s, t_s),
            self.mean_mps + Self::interp(&self.rotor_mps, self.dt_s, t_s),
        )
    }
}

/// The wind a simulation sees.
#[derive(Clone, Debug, PartialEq)]
pub enum Wind {
    Steady(f64),
    /// `from_mps` until `t_s`, then `to_mps`.
    Step {
        from_mps: f64,
        to_mps: f64,
        t_s: f64,
    },
    /// Linear from `from_mps` at `t0_s` to `to_mps` at `t1_s`, constant outside.
    Ramp {
        from_mps: f64,
        to_mps: f64,
        t0_s: f64,
        t1_s: f64,
    },
    /// (time s, wind m/s) samples, interpolated linearly, held beyond the ends.
    Series(Vec<(f64, f64)>),
    Turbulent(Box<Turbulence>),
}

impl Wind {
    /// (hub-height wind, rotor-effective wind) at t (m/s). Only turbulence tells them apart.
    pub fn at(&self, t_s: f64) -> (f64, f64) {
        let v = match self {
            Wind::Steady(v) => *v,
            Wind::Step {
                from_mps,
                to_mps,
                t_s: ts,
            } => {
                if t_s < *ts {
                    *from_mps
                } else {
                    *to_mps
                }
            }
            Wind::Ramp {
                from_mps,
                to_mps,
                t0_s,
                t1_s,
            } => {
                if t_s <= *t0_s {
                    *from_mps
                } else if t_s >= *t1_s {
                    *to_mps
                } else {
                    from_mps + (to_mps - from_mps) * (t_s - t0_s) / (t1_s - t0_s)
                }
            }
            Wind::Series(s) => {
                let k = s.partition_point(|p| p.0 <= t_s);
                if k == 0 {
                    s[0].1
                } else if k == s.len() {
                    s[k - 1].1
                } else {
                    let (a, b) = (s[k - 1], s[k]);
                    a.1 + (b.1 - a.1) * (t_s - a.0) / (b.0 - a.0)
                }
            }
            Wind::Turbulent(t) => return t.at(t_s),
        };
        (v, v)
    }

    /// Check a wind series: at least two samples, time strictly increasing, finite
    /// non-negative speeds. `what` names the source.
    pub fn series(samples: Vec<(f64, f64)>, what: &str) -> Result<Wind, WindSeriesError> {
        let what = what.to_string();
        if samples.len() < 2 {
            return Err(WindSeriesError::TooFewRows { what });
        }
        for (i, w) in samples.windows(2).enumerate() {
            if w[1].0 <= w[0].0 {
                return Err(WindSeriesError::TimeNotIncreasing {
                    what,
                    row: i + 2,
                    t_s: w[0].0,
                    then_s: w[1].0,
                });
            }
        }
        if let Some((i, s)) = samples
            .iter()
            .enumerate()
            .find(|(_, s)| !(s.1 >= 0.0 && s.1 < 100.0))
        {
            return Err(WindSeriesError::Speed {
                what,
                row: i + 1,
                wind_mps: s.1,
            });
        }
        Ok(Wind::Series(samples))
    }
}

/// Why a wind series was rejected; `what` names the source, `row` is 1-based.
#[derive(Clone, Debug, PartialEq)]
pub enum WindSeriesError {
    TooFewRows {
        what: String,
    },
    TimeNotIncreasing {
        what: String,
        row: usize,
        t_s: f64,
        then_s: f64,
    },
    /// `wind_mps` is not in 0..100 m/s.
    Speed {
        what: String,
        row: usize,
        wind_mps: f64,
    },
}

impl std::fmt::Display for WindSeriesError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WindSeriesError::TooFewRows { what } => write!(f, "{what}: need at least two rows"),
            WindSeriesError::TimeNotIncreasing {
                what,
                row,
                t_s,
                then_s,
            } => write!(
                f,
                "{what}: row {row}: time_s must increase strictly ({t_s} then {then_s})"
            ),
            WindSeriesError::Speed {
                what,
                row,
                wind_mps,
            } => write!(
                f,
                "{what}: row {row}: wind_mps = {wind_mps} is not a wind speed in 0..100 m/s"
            ),
        }
    }
}

impl std::error::Error for WindSeriesError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fft_matches_a_direct_dft() {
        let n = 64;
        let mut rng = SplitMix64::new(7);
        let x: Vec<f64> = (0..n).map(|_| rng.next_f64() - 0.5).collect();
        let (mut re, mut im) = (x.clone(), vec![0.0; n]);
        fft(&mut re, &mut im, false);
        for k in [0, 1, 5, 31, 32, 63] {
            let (mut sr, mut si) = (0.0, 0.0);
            for (m, v) in x.iter().enumerate() {
                let a = -2.0 * PI * (k * m) as f64 / n as f64;
                sr += v * a.cos();
                si += v * a.sin();
            }
            assert!((re[k] - sr).abs() < 1e-12 && (im[k] - si).abs() < 1e-12);
        }
    }

    #[test]
    fn kaimal_spectrum_integrates_to_sigma_squared() {
        // ∫₀^∞ S df = σ² analytically; check numerically on a log grid.
        let (s, l, v) = (2.64, 340.2, 17.0);
        let mut sum = 0.0;
        let mut f: f64 = 1e-7;
        while f < 1e4 {
            let f2 = f * 1.001;
            sum += 0.5 * (kaimal_psd(f, s, l, v) + kaimal_psd(f2, s, l, v)) * (f2 - f);
            f = f2;
        }
        assert!((sum / (s * s) - 1.0).abs() < 1e-3, "{}", sum / (s * s));
        // Class C at 17 m/s: σ₁ = 0.12 (0.75·17 + 5.6) = 2.202 m/s.
        assert!((ntm_sigma_mps(TurbulenceClass::C, 17.0) - 2.202).abs() < 1e-12);
        assert!((kaimal_length_m(90.0) - 340.2).abs() < 1e-9);
    }

    fn welch(x: &[f64], dt: f64, seg: usize) -> Vec<f64> {
        // Hann-windowed, 50 % overlap, one-sided PSD (m²/s²/Hz).
        let w: Vec<f64> = (0..seg)
            .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / seg as f64).cos())
            .collect();
        let u: f64 = w.iter().map(|v| v * v).sum::<f64>();
        let mut psd = vec![0.0; seg / 2];
        let mut count = 0;
        let mut s = 0;
        while s + seg <= x.len() {
            let mean: f64 = x[s..s + seg].iter().sum::<f64>() / seg as f64;
            let mut re: Vec<f64> = (0..seg).map(|i| (x[s + i] - mean) * w[i]).collect();
            let mut im = vec![0.0; seg];
            fft(&mut re, &mut im, false);
            for k in 1..seg / 2 {
                psd[k] += 2.0 * (re[k] * re[k] + im[k] * im[k]) * dt / u;
            }
            count += 1;
            s += seg / 2;
        }
        psd.iter().map(|p| p / count as f64).collect()
    }

    #[test]
    fn turbulence_has_the_target_spectrum_and_standard_deviation() {
        let (v, class) = (17.0, TurbulenceClass::C);
        let l1 = kaimal_length_m(90.0);
        let seg = 4096; // 204.8 s segments
        let df = 1.0 / (seg as f64 * TURBULENCE_DT_S);
        let bands = [
            (0.01, 0.03),
            (0.03, 0.1),
            (0.1, 0.3),
            (0.3, 1.0),
            (1.0, 3.0),
        ];
        let mut meas = vec![0.0; bands.len()];
        let mut want = vec![0.0; bands.len()];
        let seeds = [1u64, 2, 3, 4];
        let mut var_sum = 0.0;
        for &seed in &seeds {
            let t = Turbulence::generate(v, class, seed, 600.0, 90.0, 63.0);
            let n = t.point_mps.len();
            let mean = t.point_mps.iter().sum::<f64>() / n as f64;
            let var = t.point_mps.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
            var_sum += var;
            let p = welch(&t.point_mps, t.dt_s, seg);
            for (b, &(lo, hi)) in bands.iter().enumerate() {
                for (k, pk) in p.iter().enumerate().skip(1) {
                    let f = k as f64 * df;
                    if f >= lo && f < hi {
                        meas[b] += pk / seeds.len() as f64;
                        want[b] += kaimal_psd(f, t.sigma_target_mps, l1, v) / seeds.len() as f64;
                    }
                }
            }
        }
        let sigma = ntm_sigma_mps(class, v);
        let std = (var_sum / seeds.len() as f64).sqrt();
        // The discrete spectrum k/T (T = 819.2 s) stands for the band above Δf/2 and below
        // the Nyquist frequency: the resolved fraction of σ₁² is
        // (1 + 3 L₁/(V T))^(−2/3) − (1 + 6 f_N L₁/V)^(−2/3).
        let t_per = 16384.0 * TURBULENCE_DT_S;
        let kept = (1.0 + 3.0 * (l1 / v) / t_per).powf(-2.0 / 3.0)
            - (1.0 + 6.0 * (0.5 / TURBULENCE_DT_S) * l1 / v).powf(-2.0 / 3.0);
        let expected = sigma * kept.sqrt();
        println!("σ₁ target {sigma:.4} m/s, resolved part {expected:.4} ({:.1} % of the variance), measured {std:.4} m/s", 100.0 * kept);
        assert!((std / expected - 1.0).abs() < 0.005, "{std} vs {expected}");
        assert!(std > 0.95 * sigma);
        for (b, &(lo, hi)) in bands.iter().enumerate() {
            let r = meas[b] / want[b];
            println!("band {lo}-{hi} Hz: measured/Kaimal = {r:.3}");
            assert!((r - 1.0).abs() < 0.2, "band {lo}-{hi}: {r}");
        }
    }

    #[test]
    fn rotor_effective_wind_has_the_disc_averaged_spectrum() {
        let v = 17.0;
        let t = Turbulence::generate(v, TurbulenceClass::C, 1, 600.0, 90.0, 63.0);
        let adm = RotorAdmittance::new(63.0);
        let l1 = kaimal_length_m(90.0);
        // A(0) = mean exp(−1.44 r/L_c) < 1, A decreases with f, tiny above 1 Hz.
        let (a0, a1, a2) = (adm.at(0.0, v, l1), adm.at(0.05, v, l1), adm.at(1.0, v, l1));
        println!("A(0) = {a0:.3}, A(0.05 Hz) = {a1:.3}, A(1 Hz) = {a2:.4}");
        assert!(a0 < 1.0 && a0 > 0.7 && a1 < a0 && a2 < 0.05);
        // Variance ratio equals ∫S A / ∫S over the generated frequencies.
        let n = t.point_mps.len();
        let df = 1.0 / (n as f64 * t.dt_s);
        let (mut num, mut den) = (0.0, 0.0);
        for k in 1..n / 2 {
            let f = k as f64 * df;
            let s = kaimal_psd(f, t.sigma_target_mps, l1, v);
            num += s * adm.at(f, v, l1);
            den += s;
        }
        let var = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64;
        let ratio = var(&t.rotor_mps) / var(&t.point_mps);
        println!("rotor/point variance {ratio:.4}, expected {:.4}", num / den);
        assert!((ratio - num / den).abs() < 1e-6);
        // Same phases: the two series are strongly correlated.
        let cov: f64 = t
            .rotor_mps
            .iter()
            .zip(&t.point_mps)
            .map(|(a, b)| a * b)
            .sum::<f64>()
            / n as f64;
        assert!(cov / (var(&t.rotor_mps) * var(&t.point_mps)).sqrt() > 0.8);
    }

    #[test]
    fn the_admittance_stops_only_where_the_rest_of_the_sum_cannot_change_it() {
        // The full sum over every bin, in the same order, against the early-stopping one: the
        // same bits at every frequency of a 1-h run's spectrum (and beyond), for two winds;
        // and the stop does skip most of the bins at the higher frequencies.
        let adm = RotorAdmittance::new(63.0);
        let l1 = kaimal_length_m(90.0);
        for v in [6.0, 11.2, 17.0, 25.0] {
            let df = 1.0 / (131_072.0 * TURBULENCE_DT_S);
            let mut k = 0usize;
            while k < 200_000 {
                let f = k as f64 * df;
                let mut full = 0.0;
                for &(r, w) in &adm.bins {
                    full += w * iec_coherence(r, f, v, l1);
                }
                let fast = adm.at(f, v, l1);
                assert_eq!(fast.to_bits(), full.to_bits(), "A({f} Hz) at {v} m/s");
                k += 1 + k / 50;
            }
        }
        let used = |f: f64| {
            let mut sum = 0.0;
            let mut n = 0;
            for (&(r, w), &after) in adm.bins.iter().zip(&adm.max_weight_after) {
                let coh = iec_coherence(r, f, 17.0, l1);
                sum += w * coh;
                n += 1;
                if after * coh <= sum * NEGLIGIBLE_FRACTION {
                    break;
                }
            }
            n
        };
        println!(
            "bins {}, used at 1 Hz {}, at 5 Hz {}",
            adm.bins.len(),
            used(1.0),
            used(5.0)
        );
        assert!(used(5.0) < adm.bins.len() / 4);
    }

    #[test]
    fn the_fft_computes_each_stage_with_the_twiddles_of_a_direct_evaluation() {
        // The radix-2 butterflies with sin_cos evaluated per block, as the FFT was written
        // before its twiddles were computed once per stage: the same bits.
        fn per_block(re: &mut [f64], im: &mut [f64], inverse: bool) {
            let n = re.len();
            let mut j = 0;
            for i in 1..n {
                let mut bit = n >> 1;
                while j & bit != 0 {
                    j ^= bit;
                    bit >>= 1;
                }
                j |= bit;
                if i < j {
                    re.swap(i, j);
                    im.swap(i, j);
                }
            }
            let sign = if inverse { 1.0 } else { -1.0 };
            let mut len = 2;
            while len <= n {
                let ang = sign * 2.0 * PI / len as f64;
                for start in (0..n).step_by(len) {
                    for k in 0..len / 2 {
                        let (s, c) = (ang * k as f64).sin_cos();
                        let (a, b) = (start + k, start + k + len / 2);
                        let tr = re[b] * c - im[b] * s;
                        let ti = re[b] * s + im[b] * c;
                        re[b] = re[a] - tr;
                        im[b] = im[a] - ti;
                        re[a] += tr;
                        im[a] += ti;
                    }
                }
                len <<= 1;
            }
        }
        let mut rng = SplitMix64::new(7);
        for n in [1usize, 2, 8, 1024] {
            for inverse in [false, true] {
                let re: Vec<f64> = (0..n).map(|_| rng.next_f64() - 0.5).collect();
                let im: Vec<f64> = (0..n).map(|_| rng.next_f64() - 0.5).collect();
                let (mut a, mut b) = (re.clone(), im.clone());
                let (mut c, mut d) = (re, im);
                fft(&mut a, &mut b, inverse);
                per_block(&mut c, &mut d, inverse);
                let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&a), bits(&c), "re, n = {n}");
                assert_eq!(bits(&b), bits(&d), "im, n = {n}");
            }
        }
    }

    #[test]
    fn a_seed_gives_the_same_wind_and_another_seed_does_not() {
        let a = Turbulence::generate(17.0, TurbulenceClass::C, 1, 100.0, 90.0, 63.0);
        let b = Turbulence::generate(17.0, TurbulenceClass::C, 1, 100.0, 90.0, 63.0);
        let c = Turbulence::generate(17.0, TurbulenceClass::C, 2, 100.0, 90.0, 63.0);
        assert_eq!(a, b);
        assert!(a.point_mps.iter().zip(&c.point_mps).any(|(x, y)| x != y));
        // Pinned values: the same on every platform (SplitMix64 and the FFT are fixed).
        // SplitMix64's published first output for seed 0.
        assert_eq!(SplitMix64::new(0).next_u64(), 0xE220_A839_7B1D_CDAF);
    }

    #[test]
    fn deterministic_winds() {
        let s = Wind::Step {
            from_mps: 10.0,
            to_mps: 14.0,
            t_s: 5.0,
        };
        assert_eq!(s.at(4.99).0, 10.0);
        assert_eq!(s.at(5.0).0, 14.0);
        let r = Wind::Ramp {
            from_mps: 10.0,
            to_mps: 20.0,
            t0_s: 10.0,
            t1_s: 20.0,
        };
        assert_eq!(r.at(0.0).0, 10.0);
        assert_eq!(r.at(15.0).0, 15.0);
        assert_eq!(r.at(30.0).0, 20.0);
        let f = Wind::series(vec![(0.0, 8.0), (10.0, 12.0)], "w.csv").unwrap();
        assert_eq!(f.at(-1.0).0, 8.0);
        assert_eq!(f.at(2.5).0, 9.0);
        assert_eq!(f.at(11.0).0, 12.0);
        let e = Wind::series(vec![(0.0, 8.0), (0.0, 12.0)], "w.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("w.csv") && e.contains("row 2"), "{e}");
        let e = Wind::series(vec![(0.0, 8.0), (1.0, -1.0)], "w.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("wind_mps = -1"), "{e}");
    }
}
