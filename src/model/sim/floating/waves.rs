//! Linear irregular long-crested waves from a JONSWAP spectrum, seeded, and their kinematics
//! at the spar's strips, precomputed on a time grid by inverse FFT (as HydroDyn does) and
//! interpolated linearly in time.
//!
//! Owns the sea state and the wave field at the undisplaced strips (x = y = 0); knows nothing
//! of the loads (`hydro`).
//!
//! Spectrum: the JONSWAP form of IEC 61400-3 (Annex B), with its default peak-shape parameter
//! γ from T_p/√H_s, as HydroDyn's `WavePkShp = DEFAULT`:
//! S(ω) = (5/16) H_s² ω_p⁴ ω⁻⁵ exp(−(5/4)(ω_p/ω)⁴) (1 − 0.287 ln γ) γ^exp(−(ω−ω_p)²/(2σ²ω_p²)),
//! σ = 0.07 for ω ≤ ω_p, 0.09 above. Components: normally distributed complex amplitudes of
//! variance 2 S Δω (HydroDyn's `WaveNDAmp = TRUE`), Δω = 2π/(N Δt). Airy kinematics for the
//! 320-m depth (dispersion ω² = g k tanh(k d)), no stretching above the SWL.

use super::hydro::WaveSample;
use super::hydro::{
    Strip, DRAFT_M, RHO_WATER_KGPM3, TAPER_BOTTOM_Z_M, TAPER_TOP_Z_M, WATER_DEPTH_M,
};
use super::platform::G_MPS2;
use crate::model::sim::wind::{fft, SplitMix64};

/// A sea state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeaState {
    pub hs_m: f64,
    pub tp_s: f64,
    /// Peak-shape parameter; `None` for the IEC default.
    pub gamma: Option<f64>,
    pub seed: u64,
}

/// IEC 61400-3's default peak-shape parameter.
pub fn default_gamma(hs_m: f64, tp_s: f64) -> f64 {
    let r = tp_s / hs_m.sqrt();
    if r <= 3.6 {
        5.0
    } else if r >= 5.0 {
        1.0
    } else {
        (5.75 - 1.15 * r).exp()
    }
}

/// One-sided JONSWAP spectral density (m²/(rad/s)).
pub fn jonswap_psd(omega: f64, hs_m: f64, tp_s: f64, gamma: f64) -> f64 {
    if omega <= 0.0 {
        return 0.0;
    }
    let wp = 2.0 * std::f64::consts::PI / tp_s;
    let sigma = if omega <= wp { 0.07 } else { 0.09 };
    let r = (-(omega - wp).powi(2) / (2.0 * sigma * sigma * wp * wp)).exp();
    5.0 / 16.0
        * hs_m
        * hs_m
        * wp.powi(4)
        * omega.powi(-5)
        * (-1.25 * (wp / omega).powi(4)).exp()
        * (1.0 - 0.287 * gamma.ln())
        * gamma.powf(r)
}

/// Wave number k (1/m) of angular frequency ω in depth d: ω² = g k tanh(k d).
pub fn wave_number(omega: f64, depth_m: f64) -> f64 {
    let mut k = omega * omega / G_MPS2; // deep water
    for _ in 0..50 {
        let t = (k * depth_m).tanh();
        let f = G_MPS2 * k * t - omega * omega;
        let df = G_MPS2 * (t + k * depth_m * (1.0 - t * t));
        let dk = f / df;
        k -= dk;
        if dk.abs() < 1e-14 * k {
            break;
        }
    }
    k
}

/// Depth attenuations at height z (≤ 0) for wave number k, depth d, without overflow:
/// cosh(k(z+d))/sinh(kd), sinh(k(z+d))/sinh(kd), cosh(k(z+d))/cosh(kd).
fn attenuation(k: f64, z: f64, d: f64) -> (f64, f64, f64) {
    let a = (k * z).exp();
    let b = (-k * (z + 2.0 * d)).exp();
    let e = (-2.0 * k * d).exp();
    (
        (a + b) / (1.0 - e),
        (a - b) / (1.0 - e),
        (a + b) / (1.0 + e),
    )
}

/// Wave-grid step (s).
pub const WAVE_DT_S: f64 = 0.125;

/// The wave field at the strips on a periodic time grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Waves {
    n_strips: usize,
    n_time: usize,
    /// Row per grid time: [ζ, u_1..u_n, u̇_1..u̇_n, p_keel, p_taper, ẇ_keel].
    data: Vec<f64>,
}

impl Waves {
    fn width(n_strips: usize) -> usize {
        1 + 2 * n_strips + 3
    }

    /// The field of `sea` at `strips` for at least `duration_s` (the grid repeats after
    /// N·Δt ≥ duration + 10 s, N a power of two ≥ 4 096).
    pub fn generate(sea: &SeaState, strips: &[Strip], duration_s: f64) -> Waves {
        let n_time = (((duration_s + 10.0) / WAVE_DT_S).ceil() as usize)
            .max(4096)
            .next_power_of_two();
        let dw = 2.0 * std::f64::consts::PI / (n_time as f64 * WAVE_DT_S);
        let gamma = sea
            .gamma
            .unwrap_or_else(|| default_gamma(sea.hs_m, sea.tp_s));
        let mut rng = SplitMix64::new(sea.seed);
        let mut normal = || {
            // Box–Muller
            let u1 = (1.0 - rng.next_f64()).max(1e-300);
            let u2 = rng.next_f64();
            (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
        };
        let half = n_time / 2;
        let mut zr = vec![0.0; half];
        let mut zi = vec![0.0; half];
        let mut kk = vec![0.0; half];
        for k in 1..half {
            let w = k as f64 * dw;
            let s = (jonswap_psd(w, sea.hs_m, sea.tp_s, gamma) * dw).sqrt();
            zr[k] = normal() * s;
            zi[k] = normal() * s;
            kk[k] = wave_number(w, WATER_DEPTH_M);
        }
        let width = Self::width(strips.len());
        let mut data = vec![0.0; width * n_time];
        let (mut re, mut im) = (vec![0.0; n_time], vec![0.0; n_time]);
        let d = WATER_DEPTH_M;
        let z_taper = 0.5 * (TAPER_TOP_Z_M + TAPER_BOTTOM_Z_M);
        let mut column = |col: usize, h: &dyn Fn(f64, f64) -> (f64, f64)| {
            re.iter_mut().for_each(|v| *v = 0.0);
            im.iter_mut().for_each(|v| *v = 0.0);
            for k in 1..half {
                let (hr, hi) = h(k as f64 * dw, kk[k]);
                re[k] = zr[k] * hr - zi[k] * hi;
                im[k] = zr[k] * hi + zi[k] * hr;
            }
            fft(&mut re, &mut im, true);
            for (t, v) in re.iter().enumerate() {
                data[t * width + col] = *v;
            }
        };
        column(0, &|_, _| (1.0, 0.0));
        let n = strips.len();
        for (i, s) in strips.iter().enumerate() {
            let z = s.z_m;
            column(1 + i, &|w, k| (w * attenuation(k, z, d).0, 0.0));
            column(1 + n + i, &|w, k| (0.0, w * w * attenuation(k, z, d).0));
        }
        let rg = RHO_WATER_KGPM3 * G_MPS2;
        column(1 + 2 * n, &|_, k| (rg * attenuation(k, -DRAFT_M, d).2, 0.0));
        column(2 + 2 * n, &|_, k| (rg * attenuation(k, z_taper, d).2, 0.0));
        column(3 + 2 * n, &|w, k| {
            (-w * w * attenuation(k, -DRAFT_M, d).1, 0.0)
        });
        Waves {
            n_strips: n,
            n_time,
            data,
        }
    }

    /// The field at time `t_s` (linear in time between grid points) into `out`.
    pub fn sample(&self, t_s: f64, out: &mut WaveSample) {
        let x = (t_s / WAVE_DT_S).max(0.0);
        let i0 = x.floor();
        let f = x - i0;
        let i0 = (i0 as usize) % self.n_time;
        let i1 = (i0 + 1) % self.n_time;
        let w = Self::width(self.n_strips);
        let (a, b) = (
            &self.data[i0 * w..(i0 + 1) * w],
            &self.data[i1 * w..(i1 + 1) * w],
        );
        let lerp = |j: usize| a[j] + f * (b[j] - a[j]);
        let n = self.n_strips;
        out.elevation_m = lerp(0);
        for i in 0..n {
            out.u_mps[i] = lerp(1 + i);
            out.du_mps2[i] = lerp(1 + n + i);
        }
        out.p_keel_pa = lerp(1 + 2 * n);
        out.p_taper_pa = lerp(2 + 2 * n);
        out.dw_keel_mps2 = lerp(3 + 2 * n);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spectrum_integrates_to_the_significant_height() {
        // m0 = H_s²/16 for any γ (the (1 − 0.287 ln γ) normalisation, to about 1 %).
        for (hs, tp) in [(6.0, 10.0), (4.2, 10.5), (3.0, 7.0)] {
            let g = default_gamma(hs, tp);
            let m0 = super::super::tower::simpson(0.05, 10.0, 20000, |w| jonswap_psd(w, hs, tp, g));
            let hm0 = 4.0 * m0.sqrt();
            assert!((hm0 - hs).abs() < 0.015 * hs, "{hs} {tp}: {hm0}");
        }
    }

    #[test]
    fn dispersion_has_the_deep_and_shallow_limits() {
        let w = 0.6;
        assert!((wave_number(w, 5000.0) - w * w / G_MPS2).abs() < 1e-12);
        let k = wave_number(0.01, 10.0);
        assert!((k - 0.01 / (G_MPS2 * 10.0).sqrt()).abs() < 1e-3 * k);
    }

    #[test]
    fn generated_elevation_has_the_requested_variance() {
        let strips = super::super::hydro::strips();
        let sea = SeaState {
            hs_m: 6.0,
            tp_s: 10.0,
            gamma: None,
            seed: 7,
        };
        let w = Waves::generate(&sea, &strips, 3600.0);
        let mut s = WaveSample::still(strips.len());
        let n = 20000;
        let mut var = 0.0;
        for i in 0..n {
            w.sample(i as f64 * 0.2, &mut s);
            var += s.elevation_m * s.elevation_m;
        }
        let hs = 4.0 * (var / n as f64).sqrt();
        // One hour of a random realisation: H_s within 5 %.
        assert!((hs - 6.0).abs() < 0.3, "{hs}");
    }
}
