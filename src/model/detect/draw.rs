//! The two transcendental functions of the sensors' Box–Muller draws, ln u and (sin, cos) of
//! 2πu for a uniform u in (0, 1), without libm: a call of the detector makes twelve Gaussian
//! draws (four sensors × three blades), and libm's `log` and `sincos` were a quarter of the
//! detector's cost (docs/design/detector.md §6). Each is a table of 64 exact reference points, filled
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

use super::lanes::F2;
use std::f64::consts::{LN_2, PI, TAU};
use std::sync::LazyLock;

/// The reference points of [`Tables::ln`] and [`Tables::sin_cos`].
pub struct Tables {
    /// c_j = 1 + (2j + 1)/128 (exact), ln c_j and 1/c_j for the 64 mantissa midpoints.
    c: [f64; 64],
    ln_c: [f64; 64],
    inv_c: [f64; 64],
    /// sin and cos of kπ/32, k = 0 … 64 (zero beyond: 128 entries, so that an index masked to
    /// seven bits needs no bounds check; the clamp of k to [0, 64] never reaches them).
    sin_k: [f64; 128],
    cos_k: [f64; 128],
    /// π/32 = hi + lo, hi with its last 8 mantissa bits zero (k·hi exact for k ≤ 64).
    pi32_hi: f64,
    pi32_lo: f64,
}

static TABLES: LazyLock<Tables> = LazyLock::new(|| {
    let mut t = Tables {
        c: [0.0; 64],
        ln_c: [0.0; 64],
        inv_c: [0.0; 64],
        sin_k: [0.0; 128],
        cos_k: [0.0; 128],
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
    LazyLock::force(&TABLES);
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

/// [`ln_1p_small`] on two lanes, the same operations in the same order.
#[inline(always)]
fn ln_1p_small_x2(s: F2) -> F2 {
    let c = F2::splat;
    let mut p = s.mul(c(-0.125));
    p = s.mul(c(1.0 / 7.0).add(p));
    p = s.mul(c(-1.0 / 6.0).add(p));
    p = s.mul(c(0.2).add(p));
    p = s.mul(c(-0.25).add(p));
    p = s.mul(c(1.0 / 3.0).add(p));
    p = s.mul(c(-0.5).add(p));
    s.mul(c(1.0).add(p))
}

/// 2⁵², to round a value in [0, 2⁵²) to an integer by adding and subtracting it.
const ROUND_2_52: f64 = 4_503_599_627_370_496.0;

impl Tables {
    /// [`Tables::ln`] of two values, lane by lane the same bits (the arithmetic on two lanes
    /// at once, [`F2`]); either value within 1/128 of 1 takes the scalar function for both.
    #[inline(always)]
    fn ln_x2(&self, u: [f64; 2]) -> F2 {
        if (u[0] - 1.0).abs() <= 1.0 / 128.0 || (u[1] - 1.0).abs() <= 1.0 / 128.0 {
            return F2::new(self.ln(u[0]), self.ln(u[1]));
        }
        let b = [u[0].to_bits(), u[1].to_bits()];
        let e = b.map(|b| f64::from(((b >> 52) & 0x7ff) as i32 - 1023));
        let j = b.map(|b| ((b >> 46) & 0x3f) as usize);
        let m = F2::new(u[0], u[1]).mask_bits(0x000f_ffff_ffff_ffff, 0x3ff0_0000_0000_0000);
        let s = m
            .sub(F2::new(self.c[j[0]], self.c[j[1]]))
            .mul(F2::new(self.inv_c[j[0]], self.inv_c[j[1]]));
        F2::new(e[0], e[1])
            .mul(F2::splat(LN_2))
            .add(F2::new(self.ln_c[j[0]], self.ln_c[j[1]]).add(ln_1p_small_x2(s)))
    }

    /// [`Tables::sin_cos`] of two angles, lane by lane the same bits. The table index is
    /// found without the scalar conversion's saturation code: x = t·32/π + 0.5 clamped to
    /// [0, 64] by `max`/`min` (NaN to 0), truncated by rounding with 2⁵² and stepping down
    /// where that rounded up — the `(x as i32).clamp(0, 64)` of the scalar function for every
    /// x, and its low mantissa bits give the index.
    #[inline(always)]
    fn sin_cos_x2(&self, t: F2) -> (F2, F2) {
        let c = F2::splat;
        let x = t.mul(c(32.0 / PI)).add(c(0.5)).max(c(0.0)).min(c(64.0));
        let rounded = x.add(c(ROUND_2_52)).sub(c(ROUND_2_52));
        let k = rounded.sub(rounded.gt_as_one(x));
        let i = k.add(c(ROUND_2_52)).bits().map(|b| (b & 0x7f) as usize);
        let r = t.sub(k.mul(c(self.pi32_hi))).sub(k.mul(c(self.pi32_lo)));
        let r2 = r.mul(r);
        let mut sp = r2.mul(c(1.0 / 362_880.0));
        sp = r2.mul(c(-1.0 / 5040.0).add(sp));
        sp = r2.mul(c(1.0 / 120.0).add(sp));
        sp = r2.mul(c(-1.0 / 6.0).add(sp));
        let sr = r.mul(c(1.0).add(sp));
        let mut cp = r2.mul(c(1.0 / 40_320.0));
        cp = r2.mul(c(-1.0 / 720.0).add(cp));
        cp = r2.mul(c(1.0 / 24.0).add(cp));
        cp = r2.mul(c(-0.5).add(cp));
        let cr = c(1.0).add(cp);
        let sk = F2::new(self.sin_k[i[0]], self.sin_k[i[1]]);
        let ck = F2::new(self.cos_k[i[0]], self.cos_k[i[1]]);
        (sk.mul(cr).add(ck.mul(sr)), ck.mul(cr).sub(sk.mul(sr)))
    }

    /// Six Box–Muller pairs from twelve uniforms in (0, 1), uniforms 2k and 2k + 1 making
    /// pair k: out[2k] = √(−2 ln u_2k)·cos(2π u_2k+1), out[2k+1] = the same with sin — what
    /// [`Tables::ln`] and [`Tables::sin_cos`] give pair by pair, bit for bit (test
    /// `six_pairs_are_the_scalar_pairs`), two pairs at a time.
    #[inline]
    pub fn box_muller_6(&self, u: &[f64; 12]) -> [f64; 12] {
        let mut out = [0.0; 12];
        for g in 0..3 {
            let q = &u[4 * g..4 * g + 4];
            let r = self.ln_x2([q[0], q[2]]).mul(F2::splat(-2.0)).sqrt();
            let (sin, cos) = self.sin_cos_x2(F2::new(q[1], q[3]).mul(F2::splat(TAU)));
            let (rc, rs) = (r.mul(cos).lanes(), r.mul(sin).lanes());
            out[4 * g..4 * g + 4].copy_from_slice(&[rc[0], rs[0], rc[1], rs[1]]);
        }
        out
    }

    /// Two Box–Muller pairs, pair k from `u_ln[k]` and `u_angle[k]`: ([r·cos] of both,
    /// [r·sin] of both), the operations of one group of [`Tables::box_muller_6`] (its lanes),
    /// so pair k is [`Tables::box_muller`]'s bit for bit (test `two_pairs_are_the_scalar_pairs`).
    #[inline(always)]
    pub fn box_muller_2(&self, u_ln: [f64; 2], u_angle: [f64; 2]) -> ([f64; 2], [f64; 2]) {
        let r = self.ln_x2(u_ln).mul(F2::splat(-2.0)).sqrt();
        let (sin, cos) = self.sin_cos_x2(F2::new(u_angle[0], u_angle[1]).mul(F2::splat(TAU)));
        (r.mul(cos).lanes(), r.mul(sin).lanes())
    }

    /// One pair the scalar way (the reference of [`Tables::box_muller_6`]): (r·cos, r·sin).
    #[inline]
    pub fn box_muller(&self, u_ln: f64, u_angle: f64) -> (f64, f64) {
        let r = (-2.0 * self.ln(u_ln)).sqrt();
        let (sin, cos) = self.sin_cos(TAU * u_angle);
        (r * cos, r * sin)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sensors' generator (SplitMix64's step, uniforms in (0, 1) as `Rng::uniform`) from
    /// `state`, for the tests' draws.
    fn uniforms(mut state: u64) -> impl FnMut() -> f64 {
        move || {
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^= z >> 31;
            ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        }
    }

    /// The six lane-wise pairs are the scalar pairs bit for bit: on the generator's uniforms,
    /// on uniforms within 1/128 of 1 (the scalar ln's own branch, alone and beside an
    /// ordinary lane), at the ends of the range and on both sides of every table joint of the
    /// angle (t·32/π + 0.5 at an integer) and of the mantissa.
    #[test]
    fn six_pairs_are_the_scalar_pairs() {
        let t = tables();
        let check = |u: &[f64; 12]| {
            let v = t.box_muller_6(u);
            for k in 0..6 {
                let (c, s) = t.box_muller(u[2 * k], u[2 * k + 1]);
                assert_eq!(
                    [v[2 * k].to_bits(), v[2 * k + 1].to_bits()],
                    [c.to_bits(), s.to_bits()],
                    "pair {k} of {u:?}"
                );
            }
        };
        let mut next = uniforms(0x0bad_5eed_u64);
        for _ in 0..100_000 {
            let u: [f64; 12] = std::array::from_fn(|_| next());
            check(&u);
        }
        let n53 = (1u64 << 53) as f64;
        let mut special = vec![
            0.5 / n53,
            1.5 / n53,
            1.0 - 0.5 / n53,
            0.5,
            0.25,
            0.999,
            1e-20,
        ];
        for k in 0..=64 {
            // The angle's joints: u with 2πu·32/π + 0.5 = k, and its neighbours.
            let u = (k as f64 - 0.5) / 64.0;
            for d in -2i64..=2 {
                let v = f64::from_bits((u.to_bits() as i64 + d) as u64);
                if v > 0.0 && v < 1.0 {
                    special.push(v);
                }
            }
        }
        for j in 0..64 {
            let m = 1.0 + j as f64 / 64.0;
            special.push(m / 2.0);
            special.push(f64::from_bits((m / 2.0).to_bits() - 1));
        }
        for d in 0..40 {
            // Near 1 from below, inside and outside the series' 1/128.
            special.push(1.0 - d as f64 / 4096.0 - 0.5 / n53);
        }
        for (i, &a) in special.iter().enumerate() {
            for &b in special.iter().skip(i % 7).step_by(7) {
                let mut u: [f64; 12] = std::array::from_fn(|_| next());
                u[(i % 6) * 2] = a;
                u[(i % 6) * 2 + 1] = b;
                u[((i + 3) % 6) * 2] = b;
                u[((i + 3) % 6) * 2 + 1] = a;
                check(&u);
            }
        }
    }

    /// The two lane-wise pairs of `box_muller_2` are the scalar pairs bit for bit, on the
    /// generator's uniforms and with uniforms within 1/128 of 1 in either lane.
    #[test]
    fn two_pairs_are_the_scalar_pairs() {
        let t = tables();
        let mut next = uniforms(0x5eed_0002_u64);
        for k in 0..200_000 {
            let mut u = [next(), next(), next(), next()];
            if k % 97 == 0 {
                u[(k / 97) % 2 * 2] = 1.0 - (k % 50) as f64 / 8192.0 - 1e-17;
            }
            let (c, s) = t.box_muller_2([u[0], u[2]], [u[1], u[3]]);
            for lane in 0..2 {
                let (c0, s0) = t.box_muller(u[2 * lane], u[2 * lane + 1]);
                assert_eq!(
                    [c[lane].to_bits(), s[lane].to_bits()],
                    [c0.to_bits(), s0.to_bits()],
                    "{u:?}"
                );
            }
        }
    }

    /// Largest difference from libm over n uniforms of the generator's form, and at the ends.
    #[test]
    fn draws_agree_with_libm() {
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
        let mut next = uniforms(0x1234_5678_9abc_def0_u64);
        for _ in 0..400_000 {
            check(next());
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
