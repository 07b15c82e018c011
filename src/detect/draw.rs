//! The two transcendental functions of the sensors' Box–Muller draws, ln u and (sin, cos) of
//! 2πu for a uniform u in (0, 1), without libm: a call of the detector makes twelve Gaussian
//! draws (four sensors × three blades), and libm's `log` and `sincos` were a quarter of the
//! detector's cost (docs/detection.md §6). Each is a table of 64 exact reference points, filled
//! once by libm, and a short series about the nearest point:
//!
//! - ln u = e·ln 2 + ln c_j + ln(1 + s), u = m·2^e with m in [1, 2), c_j = 1 + (2j + 1)/128 the
//!   midpoint of the mantissa's 64th j, s = (m − c_j)/c_j, |s| ≤ 1/128; ln(1 + s) by its
//!   alternating series to s⁸ (truncation below 1.3e-20); within 1/128 of 1 the series of
//!   ln(1 + (u − 1)) alone, so that ln u stays accurate relative to itself where it is small.
//! - sin t and cos t, t = fl(2π·u) as the libm form computed it, from k = round(32 t/π),
//!   r = t − kπ/32 in two parts (Cody–Waite: π/32 split so that k·hi is exact, the rest of π's
//!   digits in lo), |r| ≤ π/64, and sin r, cos r by their Taylor series to r⁹ and r⁸
//!   (truncation below 1e-19), combined with sin, cos of kπ/32 by the angle-addition formulas.
//!
//! The values agree with libm's to a few units in the last place (test
//! `draws_agree_with_libm`): a noise sample differs by about 1e-15 of its standard deviation,
//! so every statistic and alarm time of the documents is the same.

use once_cell::sync::Lazy;
use std::f64::consts::{LN_2, PI};

/// The reference points of [`Tables::ln`] and [`Tables::sin_cos`].
pub struct Tables {
    /// c_j = 1 + (2j + 1)/128 (exact), ln c_j and 1/c_j for the 64 mantissa midpoints.
    c: [f64; 64],
    ln_c: [f64; 64],
    inv_c: [f64; 64],
    /// sin and cos of kπ/32, k = 0 … 64.
    sin_k: [f64; 65],
    cos_k: [f64; 65],
    /// π/32 = hi + lo, hi with its last 8 mantissa bits zero (k·hi exact for k ≤ 64).
    pi32_hi: f64,
    pi32_lo: f64,
}

static TABLES: Lazy<Tables> = Lazy::new(|| {
    let mut t = Tables {
        c: [0.0; 64],
        ln_c: [0.0; 64],
        inv_c: [0.0; 64],
        sin_k: [0.0; 65],
        cos_k: [0.0; 65],
        pi32_hi: 0.0,
        pi32_lo: 0.0,
    };
    for j in 0..64 {
        let c = 1.0 + (2 * j + 1) as f64 / 128.0;
        t.c[j] = c;
        t.ln_c[j] = c.ln();
        t.inv_c[j] = 1.0 / c;
    }
    for k in 0..=64 {
        let (s, c) = (k as f64 * PI / 32.0).sin_cos();
        t.sin_k[k] = s;
        t.cos_k[k] = c;
    }
    // π − fl(π) = sin(fl(π)) to within its cube (~1e-48).
    let pi_tail = PI.sin();
    let pi32 = PI / 32.0;
    t.pi32_hi = f64::from_bits(pi32.to_bits() & !0xff);
    t.pi32_lo = (pi32 - t.pi32_hi) + pi_tail / 32.0;
    t
});

/// Fill the tables now (so that the first draw of a call costs what every other one does).
pub fn init() {
    Lazy::force(&TABLES);
}

/// The tables, for a caller that makes several draws (one look at the lazy cell instead of one
/// per function call).
#[inline]
pub fn tables() -> &'static Tables {
    &TABLES
}

/// ln(1 + s) for |s| ≤ 1/128: s − s²/2 + s³/3 − … − s⁸/8.
#[inline]
fn ln_1p_small(s: f64) -> f64 {
    s * (1.0
        + s * (-0.5
            + s * (1.0 / 3.0
                + s * (-0.25 + s * (0.2 + s * (-1.0 / 6.0 + s * (1.0 / 7.0 + s * (-0.125))))))))
}

impl Tables {
    /// ln u for u in (0, 1) (and any positive normal u).
    #[inline]
    pub fn ln(&self, u: f64) -> f64 {
        if (u - 1.0).abs() <= 1.0 / 128.0 {
            // Near 1, where ln u → 0: u − 1 is exact, and the series alone keeps ln u accurate
            // relative to itself (no cancellation of e·ln 2 against ln c_j).
            return ln_1p_small(u - 1.0);
        }
        let bits = u.to_bits();
        let e = ((bits >> 52) & 0x7ff) as i32 - 1023;
        let j = ((bits >> 46) & 0x3f) as usize;
        let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
        // m − c is exact (both in [1, 2), multiples of 2^-52).
        let s = (m - self.c[j]) * self.inv_c[j];
        f64::from(e) * LN_2 + (self.ln_c[j] + ln_1p_small(s))
    }

    /// (sin t, cos t) for t in [0, 2π].
    #[inline]
    pub fn sin_cos(&self, t_rad: f64) -> (f64, f64) {
        // The nearest k by truncation of a non-negative value (`round` is a library call on
        // the baseline x86-64 target); `as i32` saturates (NaN to 0) and the clamp keeps the
        // index in the table: the k of a conversion to `usize` with `min(64)`, in fewer
        // instructions (a signed conversion is one on x86-64, an unsigned one is not).
        let i = ((t_rad * (32.0 / PI) + 0.5) as i32).clamp(0, 64) as usize;
        let k = i as f64;
        let r = (t_rad - k * self.pi32_hi) - k * self.pi32_lo;
        let r2 = r * r;
        let sr = r
            * (1.0
                + r2 * (-1.0 / 6.0
                    + r2 * (1.0 / 120.0 + r2 * (-1.0 / 5040.0 + r2 * (1.0 / 362_880.0)))));
        let cr =
            1.0 + r2 * (-0.5 + r2 * (1.0 / 24.0 + r2 * (-1.0 / 720.0 + r2 * (1.0 / 40_320.0))));
        let (sk, ck) = (self.sin_k[i], self.cos_k[i]);
        (sk * cr + ck * sr, ck * cr - sk * sr)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Largest difference from libm over n uniforms of the generator's form, and at the ends.
    #[test]
    fn draws_agree_with_libm() {
        let mut state = 0x1234_5678_9abc_def0_u64;
        let mut worst_ln: f64 = 0.0;
        let mut worst_ln_rel: f64 = 0.0;
        let mut worst_sc: f64 = 0.0;
        let mut check = |u: f64| {
            let a = tables().ln(u);
            let b = u.ln();
            worst_ln = worst_ln.max((a - b).abs());
            if b != 0.0 {
                worst_ln_rel = worst_ln_rel.max(((a - b) / b).abs());
            }
            let t = std::f64::consts::TAU * u;
            let (s, c) = tables().sin_cos(t);
            let (s0, c0) = t.sin_cos();
            worst_sc = worst_sc.max((s - s0).abs()).max((c - c0).abs());
        };
        for _ in 0..400_000 {
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^= z >> 31;
            check(((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64);
        }
        // The ends of the generator's range, the table's joints and the turn's quadrants.
        let n53 = (1u64 << 53) as f64;
        for u in [
            0.5 / n53,
            1.5 / n53,
            1.0 - 0.5 / n53,
            0.5,
            0.25,
            0.75,
            0.125,
            1.0 / 64.0,
            1.0 / 128.0,
            0.999,
            1e-20,
        ] {
            check(u);
        }
        for j in 0..64 {
            let m = 1.0 + j as f64 / 64.0;
            check(m / 2.0);
            check(f64::from_bits((m / 2.0).to_bits() - 1));
        }
        eprintln!("worst: sin/cos {worst_sc:e}, ln {worst_ln:e} abs, {worst_ln_rel:e} rel");
        // Absolute error of a unit-scale value: a few ulp of 1 (2.2e-16) at most.
        assert!(worst_sc <= 1e-15, "sin/cos off libm by {worst_sc:e}");
        assert!(worst_ln <= 2e-14, "ln off libm by {worst_ln:e}");
        assert!(
            worst_ln_rel <= 3e-14,
            "ln off libm by {worst_ln_rel:e} relative"
        );
    }
}
