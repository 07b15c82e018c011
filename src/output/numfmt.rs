//! Fast float formatting for the per-call log, producing exactly the bytes of the standard
//! library's `{:.P$e}` and `{:.P$}` (so the files are unchanged), several times faster.
//!
//! The standard formatter converts the exact binary value digit by digit (Grisu with a
//! Dragon fallback) through `core::fmt`'s padding machinery; for the log's ~57 numbers per
//! row that was most of the cost of logging (`docs/design/performance.md`). Here the value is scaled
//! by a power of ten in one floating-point operation (the power exact from 10⁰ to 10²², else
//! rounded once or twice), so the scaled value differs from the exact product by a few ulps
//! at most; it is rounded to an integer unless it lies so close to a rounding boundary (a
//! half) that those ulps could decide the digit, and those rare values, non-finite values and
//! magnitudes outside the tables go to the standard formatter. The result is therefore the
//! correctly rounded decimal the standard library prints, by construction; `tests` compare
//! both on many values. `{:.6e}` and `{:.8e}`, the rows' precisions, take the power from a
//! table by the binary exponent (`exp_scaled`); rows are written through [`Cells`]
//! ([`RowBuf::row`]), `docs/design/performance.md` §12.
//!
//! Owns only byte formatting into a caller's buffer; no allocation unless the buffer grows.

use std::io::Write;

/// 10^0 … 10^22: every one exactly representable in f64.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Largest precision handled here (digits after the point); more goes to the standard library.
pub(super) const MAX_PREC: usize = 15;

/// 10^0 … 10^16 as integers.
const POW10_INT: [u64; 17] = {
    let mut t = [1u64; 17];
    let mut i = 1;
    while i < 17 {
        t[i] = t[i - 1] * 10;
        i += 1;
    }
    t
};

/// 2⁵²: adding it to 0 ≤ s < 2⁵² rounds s to an integer, which the sum's mantissa holds.
const TWO52: f64 = 4_503_599_627_370_496.0;

/// `s` ≥ 0 scaled from the exact value by one rounding, rounded to the nearest integer if the
/// rounding direction is certain: `None` within the error band around a half (and for
/// s ≥ 4.5·10¹⁵ or NaN).
#[inline(always)]
fn round_certain(s: f64) -> Option<u64> {
    if s.is_nan() || s >= 4.5e15 {
        return None;
    }
    // s + 2⁵² < 2⁵³ has ulp 1: the sum is s rounded to the nearest integer r (ties do not
    // matter: they fail the band below), and r is the sum's mantissa bits. No float–integer
    // conversion instruction (the checked ones are several instructions each).
    let big = s + TWO52;
    let frac = s - (big - TWO52); // exact: s − r ∈ [−½, ½]
                                  // |s − exact| ≤ ulp(s)/2 ≤ s·2⁻⁵³; keep a margin of four times that (and an absolute floor).
    let band = s * (4.0 * f64::EPSILON) + 1e-300;
    if (frac.abs() - 0.5).abs() <= band {
        return None;
    }
    Some(big.to_bits() - TWO52.to_bits())
}

/// [`round_certain`] with a given error band (at least the band of `s`'s own size).
#[inline(always)]
fn round_within(s: f64, band: f64) -> Option<u64> {
    // (NaN fails too.)
    if s.partial_cmp(&4.5e15) != Some(std::cmp::Ordering::Less) {
        return None;
    }
    let big = s + TWO52;
    let frac = s - (big - TWO52);
    if (frac.abs() - 0.5).abs() <= band {
        return None;
    }
    Some(big.to_bits() - TWO52.to_bits())
}

/// a·10^k with one rounding for |k| ≤ 22, two for |k| ≤ 44 (relative error ≤ 2⁻⁵³ resp.
/// ≈ 2⁻⁵², inside the band of [`round_certain`]); None beyond.
#[inline]
fn scale(a: f64, k: i32) -> Option<f64> {
    let i = k.unsigned_abs() as usize;
    let n = POW10.len() - 1;
    if i <= n {
        Some(if k >= 0 { a * POW10[i] } else { a / POW10[i] })
    } else if i <= 2 * n {
        Some(if k >= 0 {
            a * POW10[n] * POW10[i - n]
        } else {
            a / POW10[n] / POW10[i - n]
        })
    } else {
        None
    }
}

/// "00" … "99" as pairs, to be copied two bytes at a time.
const PAIR: [[u8; 2]; 100] = {
    let mut t = [[0u8; 2]; 100];
    let mut i = 0;
    while i < 100 {
        t[i] = [b'0' + (i / 10) as u8, b'0' + (i % 10) as u8];
        i += 1;
    }
    t
};

/// "e-99" … "e99": the exponent suffix of `{:e}` for |e| < 100, padded to 4 bytes, with its
/// length, at index e + 99.
const EXP_SUFFIX: [([u8; 4], u8); 199] = {
    let mut t = [([0u8; 4], 0u8); 199];
    let mut i = 0;
    while i < 199 {
        let e = i as i32 - 99;
        let a = e.unsigned_abs() as u8;
        let mut b = [b'e', 0, 0, 0];
        let mut n = 1;
        if e < 0 {
            b[n] = b'-';
            n += 1;
        }
        if a >= 10 {
            b[n] = b'0' + a / 10;
            n += 1;
        }
        b[n] = b'0' + a % 10;
        n += 1;
        t[i] = (b, n as u8);
        i += 1;
    }
    t
};

/// "00" "01" … "99".
const PAIRS: &[u8; 200] = b"\
0001020304050607080910111213141516171819\
2021222324252627282930313233343536373839\
4041424344454647484950515253545556575859\
6061626364656667686970717273747576777879\
8081828384858687888990919293949596979899";

/// Append `n` as exactly `width` ≤ 20 decimal digits (leading zeros), two at a time.
#[inline]
fn push_digits(out: &mut Vec<u8>, mut n: u64, width: usize) {
    let mut tmp = [b'0'; 20];
    let mut i = width;
    while i >= 2 {
        let d = (n % 100) as usize * 2;
        n /= 100;
        tmp[i - 2] = PAIRS[d];
        tmp[i - 1] = PAIRS[d + 1];
        i -= 2;
    }
    if i == 1 {
        tmp[0] = b'0' + (n % 10) as u8;
    }
    out.extend_from_slice(&tmp[..width]);
}

/// Append an unsigned integer (as `{}` prints it).
#[inline]
pub fn push_u64(out: &mut Vec<u8>, n: u64) {
    let mut w = 1;
    let mut p = 10u64;
    while w < 20 && n >= p {
        w += 1;
        p = p.saturating_mul(10);
    }
    push_digits(out, n, w);
}

/// Bytes one formatted number may take in the fast paths: a tab, a sign, 16 integer digits,
/// the point and 15 decimals ({:.15} below 9·10¹⁵), or d.ddd…(15)e-ddd.
pub(super) const CHUNK: usize = 40;

/// Append the `len` first bytes of `chunk`. The whole chunk is copied (a fixed-size copy the
/// compiler does in a few moves, where a variable length would be a `memcpy` call) and the
/// rest cut off again.
#[inline(always)]
fn append(out: &mut Vec<u8>, chunk: &[u8; CHUNK], len: usize) {
    let start = out.len();
    out.extend_from_slice(chunk);
    out.truncate(start + len);
}

/// Append `v` as `format!("{v:.prec$e}")` would.
#[inline]
pub fn push_exp(out: &mut Vec<u8>, v: f64, prec: usize) {
    let mut chunk = [0u8; CHUNK];
    // The two precisions the outputs use get their own copies, with the digit loops unrolled.
    let len = match prec {
        6 => fast_exp(&mut chunk, v, 6, false),
        8 => fast_exp(&mut chunk, v, 8, false),
        p => fast_exp(&mut chunk, v, p, false),
    };
    match len {
        Some(n) => append(out, &chunk, n),
        None => {
            let _ = write!(out, "{v:.prec$e}");
        }
    }
}

/// Fraction bits of the fixed-point digit generation of [`put_significand`].
const FRAC_BITS: u32 = 57;
const FRAC_MASK: u64 = (1 << FRAC_BITS) - 1;

/// ⌈2⁵⁷ / 10^p⌉ for p = 0 … 8.
const DIGIT_SCALE: [u64; 9] = {
    let mut t = [0u64; 9];
    let mut p = 0;
    let mut d = 1u64;
    while p < 9 {
        t[p] = (1u64 << FRAC_BITS).div_ceil(d);
        d *= 10;
        p += 1;
    }
    t
};

/// Write the `prec + 1` decimal digits of `m` < 10^(prec+1) as d.ddd (no point when `prec` =
/// 0) at `at`; returns the position after them.
///
/// Up to 9 digits: y = m·⌈2⁵⁷/10^prec⌉ holds m/10^prec in 57 fraction bits with an error
/// below m/2⁵⁷ < 10^(prec+1)/2⁵⁷; its integer part is the first digit, and each further digit
/// pair is the integer part after multiplying the fraction by 100. The error, multiplied by
/// 100 with each pair, stays below the gap 10^−r between the true fraction (r digits left)
/// and 1 as long as 10^(2 (prec+1) − 1) < 2⁵⁷, i.e. for up to 9 digits, so every digit is
/// exact. More digits: pairs by division.
#[inline(always)]
fn put_significand(buf: &mut [u8; CHUNK], at: usize, m: u64, prec: usize) -> usize {
    let mut p = at;
    if prec <= 8 {
        let mut y = m * DIGIT_SCALE[prec];
        buf[p] = b'0' + (y >> FRAC_BITS) as u8;
        p += 1;
        if prec > 0 {
            buf[p] = b'.';
            p += 1;
        }
        let mut left = prec;
        while left >= 2 {
            y = (y & FRAC_MASK) * 100;
            buf[p..p + 2].copy_from_slice(&PAIR[(y >> FRAC_BITS) as usize]);
            p += 2;
            left -= 2;
        }
        if left == 1 {
            y = (y & FRAC_MASK) * 10;
            buf[p] = b'0' + (y >> FRAC_BITS) as u8;
            p += 1;
        }
        return p;
    }
    // All prec + 1 digits one place to the right, then the first moved left over the '.'.
    let mut end = p + 1 + prec + 1;
    let stop = end;
    let mut left = prec + 1;
    let mut r = m;
    while left >= 2 {
        let d = (r % 100) as usize * 2;
        r /= 100;
        buf[end - 2] = PAIRS[d];
        buf[end - 1] = PAIRS[d + 1];
        end -= 2;
        left -= 2;
    }
    if left == 1 {
        buf[end - 1] = b'0' + (r % 10) as u8;
    }
    buf[p] = buf[p + 1];
    buf[p + 1] = b'.';
    stop
}

/// `{v:.prec$e}` (after a tab when `tab`) into `buf`, returning its length; None for the
/// standard library to do (non-finite, subnormal or nearly, beyond the exact powers of ten,
/// within the rounding band of a tie, or prec > [`MAX_PREC`]).
#[inline(always)]
fn fast_exp(buf: &mut [u8; CHUNK], v: f64, prec: usize, tab: bool) -> Option<usize> {
    exp_parts(buf, v, prec, tab).map(|p| p.0)
}

/// [`fast_exp`], returning with the length the printed significand's digits m (an integer
/// below 10^(prec+1)) and decimal exponent e: the bytes read `±m·10^(e−prec)` (m = 0 for
/// a zero).
#[inline(always)]
pub(super) fn exp_parts(
    buf: &mut [u8; CHUNK],
    v: f64,
    prec: usize,
    tab: bool,
) -> Option<(usize, u64, i32)> {
    if prec > MAX_PREC {
        return None;
    }
    let bits = v.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    buf[0] = b'\t';
    let mut n = usize::from(tab);
    // The sign, kept only when negative (the next byte overwrites it otherwise).
    buf[n] = b'-';
    n += (bits >> 63) as usize;
    // One range check for the usual values: normal, at least 2⁻¹⁰⁰⁰, finite (biased
    // exponent 23 … 2046). Zeros are written here; the rest (subnormal or nearly,
    // infinities, NaN) is rare and left to the standard library.
    if (biased - 23) as u32 > 2046 - 23 {
        if bits << 1 != 0 {
            return None;
        }
        // "0e0", "0.0…0e0": a copy of a constant and the length.
        buf[n..n + ZERO_EXP.len()].copy_from_slice(&ZERO_EXP);
        let at_e = if prec > 0 { n + 2 + prec } else { n + 1 };
        buf[at_e] = b'e';
        buf[at_e + 1] = b'0';
        return Some((at_e + 2, 0, 0));
    }
    let a = f64::from_bits(bits & !(1 << 63));
    // floor(bexp·log₁₀2) in integers (exact for |bexp| < 1650): the decimal exponent, or one
    // too small (corrected below).
    let mut e = ((biased - 1023) * 78_913) >> 18;
    let lo = POW10[prec];
    let hi = POW10[prec + 1];
    let mut s = scale(a, prec as i32 - e)?;
    if s >= hi {
        e += 1;
        s = scale(a, prec as i32 - e)?;
    }
    if !(lo..hi).contains(&s) {
        return None;
    }
    // s < 10^(prec+1): the band of `round_certain` at its largest, a constant for a given
    // precision (a few more values near ties go to the standard library).
    let mut m = round_within(s, hi * (4.0 * f64::EPSILON))?;
    if m >= POW10_INT[prec + 1] {
        // 9.99…95 rounded up to 10.0…0
        m /= 10;
        e += 1;
    }
    n = put_significand(buf, n, m, prec);
    if let Some(&(suffix, len)) = EXP_SUFFIX.get((e + 99) as usize) {
        buf[n..n + 4].copy_from_slice(&suffix);
        return Some((n + usize::from(len), m, e));
    }
    buf[n] = b'e';
    n += 1;
    if e < 0 {
        buf[n] = b'-';
        n += 1;
    }
    let ea = e.unsigned_abs() as usize;
    buf[n] = b'0' + (ea / 100) as u8;
    buf[n + 1..n + 3].copy_from_slice(&PAIR[ea % 100]);
    Some((n + 3, m, e))
}

/// Binary exponents k = biased − 1023 of the scaling tables ([`SCALE6`], [`SCALE8`]): values
/// 2⁻¹¹² ≤ |v| < 2¹¹² (≈ 1.9·10⁻³⁴ … 5.2·10³³), the log's and `simulate.out`'s magnitudes
/// and far beyond; the rest goes through [`exp_parts`].
const SCALE_K_MIN: i32 = -112;
pub(super) const SCALE_LEN: usize = 224;

/// What `{:.P$e}` needs of one binary exponent k: with e = ⌊k·log₁₀2⌋ (a value
/// 2^k ≤ a < 2^(k+1) has exponent e or e + 1), the threshold 10^(e+1) and, for the exponent
/// e and e + 1, the factor 10^(P−e) resp. 10^(P−e−1) and the suffix in the form of
/// [`EXP_PACKED`], all as [`pow10_f64`] rounds them (exact from 10⁰ to 10²²).
#[derive(Clone, Copy, Debug)]
pub(super) struct Scale {
    thr: f64,
    mul: [f64; 2],
    suffix: [u64; 2],
}

/// 10^j rounded to f64: once (correctly rounded) for |j| ≤ 22 and for 22 < j ≤ 44 (the
/// product of two exact powers), twice for −44 ≤ j < −22 (the reciprocal of that product):
/// within 2.0001·2⁻⁵³ of 10^j relatively.
const fn pow10_f64(j: i32) -> f64 {
    let a = j.unsigned_abs() as usize;
    let p = if a <= 22 {
        POW10[a]
    } else {
        POW10[22] * POW10[a - 22]
    };
    if j >= 0 {
        p
    } else {
        1.0 / p
    }
}

/// The exponent suffix of `{:e}` for |e| < 100 ("e-14", "e7") as one word: its bytes (padded)
/// in the low four bytes as they are stored, its length in the fifth, e (as i16) in the top
/// two; index e + 99.
const EXP_PACKED: [u64; 199] = {
    let mut t = [0u64; 199];
    let mut i = 0;
    while i < 199 {
        let (b, len) = EXP_SUFFIX[i];
        let e = i as i64 - 99;
        t[i] = u32::from_le_bytes(b) as u64 | (len as u64) << 32 | ((e as i16 as u16 as u64) << 48);
        i += 1;
    }
    t
};

/// The decimal exponent e of an [`EXP_PACKED`] word.
#[inline(always)]
fn packed_exp(w: u64) -> i32 {
    i32::from((w >> 48) as u16 as i16)
}

/// The table of [`Scale`] for precision `p`, index k − [`SCALE_K_MIN`].
const fn scales(p: usize) -> [Scale; SCALE_LEN] {
    let mut t = [Scale {
        thr: 0.0,
        mul: [0.0; 2],
        suffix: [0; 2],
    }; SCALE_LEN];
    let mut i = 0;
    while i < SCALE_LEN {
        let k = SCALE_K_MIN + i as i32;
        // ⌊k·log₁₀2⌋, exact for |k| < 1650 (as in exp_parts).
        let e = (k * 78_913) >> 18;
        let j = p as i32 - e;
        // Both e and e + 1 are within the factors' ±44 and the suffixes' ±99.
        assert!(j > -44 && j <= 44 && e > -99 && e + 2 < 99);
        // The fifth byte: the whole cell's length after a tab and without a sign (the
        // digits d.ddd, P + 2 bytes, and the suffix).
        let cell = ((p as u64) + 3) << 32;
        t[i] = Scale {
            thr: pow10_f64(e + 1),
            mul: [pow10_f64(j), pow10_f64(j - 1)],
            suffix: [
                EXP_PACKED[(e + 99) as usize] + cell,
                EXP_PACKED[(e + 100) as usize] + cell,
            ],
        };
        i += 1;
    }
    t
}

/// [`Scale`]s for `{:.6e}` and `{:.8e}`, the precisions of the log's and `simulate.out`'s
/// cells.
pub(super) static SCALE6: [Scale; SCALE_LEN] = scales(6);
pub(super) static SCALE8: [Scale; SCALE_LEN] = scales(8);

/// `{v:.P$e}` (after a tab when `tab`) of the value with bits `bits` into `w` for P = 6 or 8
/// through their [`Scale`] table: one look-up by the binary exponent instead of the exponent
/// estimate, its correction and the power's range checks of [`exp_parts`]; the same bytes.
/// Returns the length, the digits m and the decimal exponent as [`exp_parts`] does; None
/// outside the table (zeros, subnormals, huge values, non-finite) or within the rounding
/// band of a tie: [`exp_parts`] or the standard library decide those.
///
/// Why the bytes are std's: 2^k ≤ a = |v| < 2^(k+1) gives 10^e ≤ a < 10^(e+2), so the
/// exponent is e or e + 1, e + 1 when a ≥ 10^(e+1): the threshold decides, where its
/// rounding (below an ulp) can only move values within an ulp of 10^(e+1), whose digits are
/// 10^(P+1) (or 10^P at e + 1) either way, as below. s = a·10^(P−e′) rounded (e′ the exponent
/// taken): the factor is within 2.0001·2⁻⁵³ of 10^(P−e′) and the product rounds once more, so
/// |s − a·10^(P−e′)| ≤ 3.01·2⁻⁵³·s. s is rounded to the grid 2^−F of [`round_grid`] and to an
/// integer m, which is the nearest integer of the exact product unless that lies within the
/// grid's band of a half (None); 10^P ≤ m ≤ 10^(P+1) because the exact product is within an
/// ulp of that range and s within 0.5 of it. The rare s ≥ 10^(P+1) − ½, whose m may be
/// 10^(P+1) (9.99…95 rounded up, or a value just above the threshold taken at e), go to
/// [`exp_parts`] before rounding; below that bound an exact product that rounds to 10^(P+1)
/// lies within s's error of the half, which [`round_grid`] declines, so m < 10^(P+1). The
/// cell's length is that of the suffix word (the digits' P + 2 bytes and the tab added to the
/// suffix's length in the table) and the sign.
#[inline(always)]
pub(super) fn exp_scaled<const P: usize>(
    w: &mut [u8; CHUNK],
    bits: u64,
    table: &[Scale; SCALE_LEN],
    tab: bool,
) -> Option<(usize, u64, i32)> {
    let i = ((bits << 1) >> 53) as usize;
    let sc = table.get(i.wrapping_sub((1023 + SCALE_K_MIN) as usize))?;
    let a = f64::from_bits(bits & !(1 << 63));
    let up = usize::from(a >= sc.thr);
    let s = a * sc.mul[up];
    // s that rounds to 10^(P+1) (9.99…95 rounded up, or a value just above the threshold
    // taken at e) is 10^P at the next exponent: exp_parts writes those. Below, a product
    // within the error of that half is declined by round_grid.
    if s >= const { POW10_INT_20[P + 1] as f64 - 0.5 } {
        return None;
    }
    let m = round_grid::<P>(s)?;
    let suffix = sc.suffix[up];
    let sign = (bits >> 63) as usize;
    w[0] = b'\t';
    let mut n = usize::from(tab);
    w[n] = b'-';
    n += sign;
    n = put_significand_wide::<P>(w, n, m);
    w[n..n + 4].copy_from_slice(&(suffix as u32).to_le_bytes());
    let len = sign + ((suffix >> 32) & 31) as usize - usize::from(!tab);
    Some((len, m, packed_exp(suffix)))
}

/// The nearest integer of s (0 ≤ s ≤ 10^(P+1)·(1 + 2⁻⁵⁰), made by [`exp_scaled`]), or None
/// near a half: [`Grid::below`] 10^(P+1) (2³⁰ against 10⁹ at P = 8, 2²⁴ against 10⁷ at P = 6).
#[inline(always)]
fn round_grid<const P: usize>(s: f64) -> Option<u64> {
    const { Grid::below(P + 1) }.round(s)
}

/// Rounding to an integer on a grid of 2^−F, for values 0 ≤ s ≤ 10^D·(1 + 2⁻⁵⁰) whose error
/// from the exact value they stand for is below 2⁻⁵⁰·10^D (the band of [`round_within`]).
/// s + 2^(52−F), with 2^(52−F) the power of two above 10^D (and above s by far), is s on the
/// grid 2^−F (within 2^−(F+1)), and its significand bits count that grid: q = round(s·2^F).
/// The rounding of s may not decide the integer when q lies within T grid steps of a half, T
/// covering s's own error and the grid's: those are declined (None).
#[derive(Clone, Copy)]
struct Grid {
    /// F.
    f: u32,
    /// T.
    t: u64,
    /// 2^(52−F).
    grid: f64,
}

impl Grid {
    /// The grid for values below 10^d (d ≤ 15).
    const fn below(d: usize) -> Grid {
        let f = 52 - (64 - POW10_INT_20[d].leading_zeros());
        Grid {
            f,
            t: (POW10_INT_20[d] >> (50 - f)) + 2,
            grid: (1u64 << (52 - f)) as f64,
        }
    }

    /// The nearest integer of `s`, or None within the band of a half.
    #[inline(always)]
    fn round(self, s: f64) -> Option<u64> {
        let (f, t) = (self.f, self.t);
        let q = (s + self.grid).to_bits() - self.grid.to_bits();
        let half = 1u64 << (f - 1);
        if (q & ((1 << f) - 1)).wrapping_sub(half - t) <= 2 * t {
            return None;
        }
        Some((q + half) >> f)
    }
}

/// [`put_significand`] for 1 ≤ P ≤ 9 by 128-bit products. y = m·d with d = ⌈2⁶⁴/10^P⌉ =
/// 2⁶⁴/10^P + ε (0 < ε < 1) is m·2⁶⁴/10^P + m·ε, m·ε < 10^(P+1): its high word is the
/// first digit (m·ε/2⁶⁴ < 10^(P+1)/2⁶⁴ is below the gap 10^−P of m/10^P's fraction to 1)
/// and its low word the rest as a 64-bit fraction with that error. Each digit pair is the
/// high word of the fraction times 100; the error, times 100 per pair, stays below the gap
/// 10^−r·2⁶⁴ of the true fraction (r digits left) to the next integer while
/// 10^(P+1)·10^P < 2⁶⁴, i.e. for P ≤ 9, so every digit is exact.
#[inline(always)]
fn put_significand_wide<const P: usize>(buf: &mut [u8; CHUNK], at: usize, m: u64) -> usize {
    const { assert!(P >= 1 && P <= 9) };
    let d: u64 = const { u64::MAX / POW10_INT_20[P] + 1 };
    let y = u128::from(m) * u128::from(d);
    // The first digit and the point as one store.
    let lead = (y >> 64) as u16 + (u16::from(b'.') << 8 | u16::from(b'0'));
    buf[at..at + 2].copy_from_slice(&lead.to_le_bytes());
    let mut f = y as u64;
    let mut p = at + 2;
    let mut left = P;
    while left >= 2 {
        let y = u128::from(f) * 100;
        buf[p..p + 2].copy_from_slice(&PAIR[(y >> 64) as usize]);
        f = y as u64;
        p += 2;
        left -= 2;
    }
    if left == 1 {
        buf[p] = b'0' + ((u128::from(f) * 10) >> 64) as u8;
        p += 1;
    }
    p
}

/// "0.000000000000000e0": a zero's digits at the largest precision ([`MAX_PREC`]); the point
/// and the exponent are put where the precision wants them.
const ZERO_EXP: [u8; MAX_PREC + 4] = {
    let mut t = [b'0'; MAX_PREC + 4];
    t[1] = b'.';
    t[MAX_PREC + 2] = b'e';
    t
};

/// The value `str::parse` reads from the digits m and decimal exponent `k` of a printed
/// number, `±m·10^k`, when it is one correctly rounded operation on exact operands (m < 2⁵³,
/// |k| ≤ 22; Clinger's fast path, as `output::outfile`'s reader computes it): both are the
/// correctly rounded value of the same decimal. None otherwise.
#[inline(always)]
pub(super) fn read_value(m: u64, k: i32, neg: bool) -> Option<f64> {
    let x = if m == 0 {
        0.0
    } else {
        if m >= 1 << 53 || !(-22..=22).contains(&k) {
            return None;
        }
        if k >= 0 {
            m as f64 * POW10[k as usize]
        } else {
            m as f64 / POW10[(-k) as usize]
        }
    };
    Some(if neg { -x } else { x })
}

/// Append `v` as `format!("{v:.prec$}")` would.
#[inline]
pub fn push_fixed(out: &mut Vec<u8>, v: f64, prec: usize) {
    let mut chunk = [0u8; CHUNK];
    match fast_fixed(&mut chunk, v, prec, false) {
        Some(n) => append(out, &chunk, n),
        None => {
            let _ = write!(out, "{v:.prec$}");
        }
    }
}

/// `{v:.prec$}` (after a tab when `tab`) into `buf`, returning its length; None for the
/// standard library to do.
#[inline(always)]
fn fast_fixed(buf: &mut [u8; CHUNK], v: f64, prec: usize, tab: bool) -> Option<usize> {
    fixed_parts(buf, v, prec, tab).map(|p| p.0)
}

/// [`fast_fixed`], returning with the length the printed digits m: the bytes read
/// `±m·10^−prec`.
#[inline(always)]
fn fixed_parts(buf: &mut [u8; CHUNK], v: f64, prec: usize, tab: bool) -> Option<(usize, u64)> {
    if !v.is_finite() || prec > MAX_PREC {
        return None;
    }
    let bits = v.to_bits();
    let a = f64::from_bits(bits & !(1 << 63));
    // m < 4.5·10¹⁵: at most 16 digits, so tab, sign, digits and point fit the chunk.
    let m = round_certain(a * POW10[prec])?;
    buf[0] = b'\t';
    let mut n = usize::from(tab);
    buf[n] = b'-';
    n += (bits >> 63) as usize;
    let unit = POW10_INT[prec];
    let int = m / unit;
    let frac = m - int * unit;
    // The integer part's digits (at least one: a zero before the point).
    let mut k = 1;
    while k < 16 && int >= POW10_INT[k] {
        k += 1;
    }
    let end = n + k + usize::from(prec > 0) + prec;
    // Right to left from the end: the decimals, the point, the integer part.
    let p = put_digits_rtl(buf, end, frac, prec);
    let p = if prec > 0 {
        buf[p - 1] = b'.';
        p - 1
    } else {
        p
    };
    put_digits_rtl(buf, p, int, k);
    Some((end, m))
}

/// [`fixed_parts`] for 1 ≤ P ≤ 9 and |v| < 10⁴ (times, fractions and flags of the rows):
/// v·10^P (one rounding) rounded on the [`Grid`] below 10^(P+4) (declining the values near a
/// half, ties among them, as [`round_certain`] does with its narrower band), then the integer
/// part's up to four digits by their count and the P decimals by 128-bit products as in
/// [`put_significand_wide`] (frac·⌈2⁶⁴/10^P⌉ holds frac/10^P with an error below 10^P units,
/// exact digits while 10^(2P) < 2⁶⁴). None otherwise (larger, non-finite, near a tie).
#[inline(always)]
pub(super) fn fixed_small<const P: usize>(
    buf: &mut [u8; CHUNK],
    v: f64,
    tab: bool,
) -> Option<(usize, u64)> {
    const { assert!(P >= 1 && P <= 9) };
    let bits = v.to_bits();
    let a = f64::from_bits(bits & !(1 << 63));
    // (NaN fails too.)
    if a.partial_cmp(&1e4) != Some(std::cmp::Ordering::Less) {
        return None;
    }
    // a·10^P < 10^(P+4), one rounding from the exact product (10^P is exact).
    let m = const { Grid::below(P + 4) }.round(a * POW10[P])?;
    let int = m / POW10_INT[P];
    let frac = m - int * POW10_INT[P];
    buf[0] = b'\t';
    let mut n = usize::from(tab);
    buf[n] = b'-';
    n += (bits >> 63) as usize;
    let i = int as usize;
    n += match int {
        0..=9 => {
            buf[n] = b'0' + int as u8;
            1
        }
        10..=99 => {
            buf[n..n + 2].copy_from_slice(&PAIR[i]);
            2
        }
        100..=999 => {
            buf[n] = b'0' + (i / 100) as u8;
            buf[n + 1..n + 3].copy_from_slice(&PAIR[i % 100]);
            3
        }
        1000..=9999 => {
            buf[n..n + 2].copy_from_slice(&PAIR[i / 100]);
            buf[n + 2..n + 4].copy_from_slice(&PAIR[i % 100]);
            4
        }
        // 10⁴ (a value just below rounded up).
        _ => return None,
    };
    buf[n] = b'.';
    n += 1;
    let d: u64 = const { u64::MAX / POW10_INT_20[P] + 1 };
    let mut f = frac.wrapping_mul(d);
    let mut left = P;
    while left >= 2 {
        let y = u128::from(f) * 100;
        buf[n..n + 2].copy_from_slice(&PAIR[(y >> 64) as usize]);
        f = y as u64;
        n += 2;
        left -= 2;
    }
    if left == 1 {
        buf[n] = b'0' + ((u128::from(f) * 10) >> 64) as u8;
        n += 1;
    }
    Some((n, m))
}

/// [`fixed_parts`] for the cells [`fixed_small`] does not take: out of line, on plain values.
#[inline(never)]
pub(super) fn fixed_other(
    w: &mut [u8; CHUNK],
    v: f64,
    prec: usize,
    tab: bool,
) -> Option<(usize, u64)> {
    match prec {
        4 => fixed_parts(w, v, 4, tab),
        6 => fixed_parts(w, v, 6, tab),
        p => fixed_parts(w, v, p, tab),
    }
}

/// The `count` lowest decimal digits of `x` (with leading zeros) ending before `buf[end]`,
/// two at a time; returns where they start.
#[inline(always)]
pub(super) fn put_digits_rtl(buf: &mut [u8; CHUNK], end: usize, mut x: u64, count: usize) -> usize {
    let mut p = end;
    let mut left = count;
    while left >= 2 {
        buf[p - 2..p].copy_from_slice(&PAIR[(x % 100) as usize]);
        x /= 100;
        p -= 2;
        left -= 2;
    }
    if left == 1 {
        buf[p - 1] = b'0' + (x % 10) as u8;
        p -= 1;
    }
    p
}

/// `dst.copy_from_slice(src)` for the short runs of a row's bytes, by fixed-size moves (the
/// last one overlapping those before it) instead of a call for a copy of a variable length.
#[inline(always)]
pub(super) fn copy_bytes(dst: &mut [u8], src: &[u8]) {
    let n = src.len();
    let dst = &mut dst[..n];
    if n >= 32 {
        for (d, s) in dst.chunks_exact_mut(32).zip(src.chunks_exact(32)) {
            d.copy_from_slice(s);
        }
        dst[n - 32..].copy_from_slice(&src[n - 32..]);
    } else if n >= 16 {
        dst[..16].copy_from_slice(&src[..16]);
        dst[n - 16..].copy_from_slice(&src[n - 16..]);
    } else if n >= 8 {
        dst[..8].copy_from_slice(&src[..8]);
        dst[n - 8..].copy_from_slice(&src[n - 8..]);
    } else {
        dst.copy_from_slice(src);
    }
}

/// [`exp_parts`] for the cells outside the [`Scale`] tables (other precisions, −0,
/// subnormals, huge values, ties): out of line, on plain values.
#[inline(never)]
pub(super) fn exp_other(
    w: &mut [u8; CHUNK],
    v: f64,
    prec: usize,
    tab: bool,
) -> Option<(usize, u64, i32)> {
    match prec {
        6 => exp_parts(w, v, 6, tab),
        8 => exp_parts(w, v, 8, tab),
        p => exp_parts(w, v, p, tab),
    }
}

/// The standard library's bytes of `a`, after a tab when `tab`, at the start of `room`:
/// their length, or None when they do not fit.
#[cold]
#[inline(never)]
pub(super) fn std_bytes(room: &mut [u8], tab: bool, a: std::fmt::Arguments) -> Option<usize> {
    let total = room.len();
    let mut rest = room;
    if tab {
        rest.write_all(b"\t").ok()?;
    }
    rest.write_fmt(a).ok()?;
    Some(total - rest.len())
}

/// [`std_bytes`] of `{v:.prec$e}` (`exp`) or `{v:.prec$}`: the value passed in a register,
/// so that the cells' common path keeps no copy of it in memory for this rare one.
#[cold]
#[inline(never)]
pub(super) fn std_value(
    room: &mut [u8],
    tab: bool,
    v: f64,
    prec: usize,
    exp: bool,
) -> Option<usize> {
    if exp {
        std_bytes(room, tab, format_args!("{v:.prec$e}"))
    } else {
        std_bytes(room, tab, format_args!("{v:.prec$}"))
    }
}

/// What `str::parse` reads from a cell's bytes (after its tab; NaN for a word that is not a
/// number).
#[cold]
#[inline(never)]
pub(super) fn parse_cell(b: &[u8]) -> f64 {
    std::str::from_utf8(b)
        .ok()
        .and_then(|t| t.trim_start_matches('\t').parse().ok())
        .unwrap_or(f64::NAN)
}

/// "\t0e0", "\t0.0e0", …, "\t0.000000000000000e0": a tab and `{:.P$e}` of +0 for every
/// precision P ≤ [`MAX_PREC`] (padded).
pub(super) const TAB_ZERO_EXP: [[u8; MAX_PREC + 5]; MAX_PREC + 1] = {
    let mut t = [[0u8; MAX_PREC + 5]; MAX_PREC + 1];
    let mut p = 0;
    while p <= MAX_PREC {
        t[p][0] = b'\t';
        t[p][1] = b'0';
        let mut i = 2;
        if p > 0 {
            t[p][2] = b'.';
            i = 3;
            while i < 3 + p {
                t[p][i] = b'0';
                i += 1;
            }
        }
        t[p][i] = b'e';
        t[p][i + 1] = b'0';
        p += 1;
    }
    t
};

/// 10^0 … 10^19 as integers (every power below 2⁶⁴).
pub(super) const POW10_INT_20: [u64; 20] = {
    let mut t = [1u64; 20];
    let mut i = 1;
    while i < 20 {
        t[i] = t[i - 1] * 10;
        i += 1;
    }
    t
};

/// The tests' deterministic bit source (Marsaglia's xorshift64 from `seed`, nonzero): one
/// generator for the formatter's, the log's and the `.out` writer's tests.
#[cfg(test)]
pub(crate) fn xorshift64(seed: u64) -> impl FnMut() -> u64 {
    let mut x = seed;
    move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    // The row cache is tested here too: its cells must be these functions' bytes.
    use crate::output::cells::*;

    fn exp(v: f64, p: usize) -> String {
        let mut b = Vec::new();
        push_exp(&mut b, v, p);
        String::from_utf8(b).unwrap()
    }

    fn fixed(v: f64, p: usize) -> String {
        let mut b = Vec::new();
        push_fixed(&mut b, v, p);
        String::from_utf8(b).unwrap()
    }

    /// A deterministic spread of doubles: random mantissas over many decades, both signs.
    fn samples() -> Vec<f64> {
        let mut next = crate::output::numfmt::xorshift64(0x9E37_79B9_7F4A_7C15);
        let mut v = Vec::new();
        for _ in 0..100_000 {
            let r = next();
            let mant = (r >> 11) as f64 / (1u64 << 53) as f64; // [0, 1)
            let dec = (next() % 60) as i32 - 30;
            let s = if r & 1 == 0 { 1.0 } else { -1.0 };
            v.push(s * (1.0 + 9.0 * mant) * 10f64.powi(dec));
        }
        // Random bit patterns too (every exponent, subnormals, NaN, infinities).
        for _ in 0..20_000 {
            v.push(f64::from_bits(next()));
        }
        v
    }

    /// Values at and next to the places where formatting goes wrong: exact decimal ties
    /// (odd multiples of a power of two, halves of every last digit), powers of ten and their
    /// neighbouring doubles, the rounding carry 9.99…5 → 10, subnormals, the extremes, both
    /// zeros, values of every decimal exponent the log sees and far beyond.
    fn edges() -> Vec<f64> {
        let near = |x: f64, n: i64| {
            (-n..=n).map(move |u| f64::from_bits(x.to_bits().wrapping_add_signed(u)))
        };
        let ulps = |x: f64| near(x, 3);
        let mut v = vec![
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            2.225e-308,
            1e-310,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            123_456_789.5,
            1.000_000_005,
            9.999_999_995,
            9.999_999_999_5e-5,
            250.0e5,
        ];
        for k in -330..=310 {
            let p = 10f64.powi(k);
            v.extend(ulps(p));
            v.extend(ulps(-p));
            // The carry: 9.999…95 at every number of nines.
            for nines in 1..=16 {
                let x = (10.0 - 5.0 * 10f64.powi(-nines)) * 10f64.powi(k);
                v.extend(near(x, 1));
            }
        }
        // Exact binary ties: n + 1/2, odd multiples of 2^-k, and halves of a last digit
        // (d.ddd5 · 10^k for small k are exact in binary when they are dyadic).
        for n in 0..500u64 {
            for k in 1..=12 {
                let x = (2 * n + 1) as f64 / (1u64 << k) as f64;
                v.push(x);
                v.push(-x * 1024.0);
            }
        }
        let mut x: u64 = 0x1234_5678_9ABC_DEF1;
        for _ in 0..5_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            // d.ddddddd5 with 1…15 digits before the 5, at exponents −12 … 12.
            let digits = 1 + (x % 15) as i32;
            let m = (x >> 8) % 10u64.pow(digits as u32);
            let t = (m as f64 * 10.0 + 5.0) / 10f64.powi(digits + 1) + 1.0;
            v.extend(near(t * 10f64.powi((x >> 60) as i32 - 7), 1));
        }
        v
    }

    #[test]
    fn exponent_form_matches_the_standard_library_byte_for_byte() {
        let edge = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            9.5,
            0.5,
            1e22,
            1e23,
            1e-22,
            1e-23,
            9.999_999_995,
            9.999_999_999_5e-5,
            0.125,
            2.5e-7,
            123_456_789.5,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1.000_000_005,
            250.0e5,
        ];
        let (samples, edges) = (samples(), edges());
        for p in 0..=17 {
            for &v in edge.iter().chain(&edges) {
                assert_eq!(exp(v, p), format!("{v:.p$e}"), "{v:e} at precision {p}");
            }
        }
        for p in [0, 1, 4, 6, 8, 12] {
            for &v in &samples {
                assert_eq!(exp(v, p), format!("{v:.p$e}"), "{v:e} at precision {p}");
            }
        }
        // After a tab, as the rows write them; appended to what the buffer holds.
        for p in [6, 8] {
            let mut b = RowBuf::with_capacity(0);
            b.push(b'x');
            let mut want = String::from("x");
            for &v in samples.iter().chain(&edges).take(50_000) {
                b.tab_exp(v, p);
                want.push_str(&format!("\t{v:.p$e}"));
            }
            assert_eq!(std::str::from_utf8(b.as_bytes()).unwrap(), want);
        }
    }

    /// The [`Scale`]-table path of `{:.6e}` and `{:.8e}` against std on every binary exponent
    /// of its table and a few beyond (random significands, both signs, the ends of each
    /// binade), on exact decimal ties (m + ½ and their multiples by powers of ten, which are
    /// doubles) and their neighbours, and on the edge values (powers of ten ± 3 ulps, the
    /// 9.99…95 carries at every exponent, subnormals, zeros, NaN, infinities, which it must
    /// leave to the other paths); and that it takes nearly all normal values of its range (so
    /// that the comparison tests it, not the fallback).
    #[test]
    fn the_scaled_path_is_std_on_every_exponent_ties_and_carries() {
        fn scaled(v: f64, p: usize) -> Option<String> {
            let mut w = [0u8; CHUNK];
            let got = match p {
                6 => exp_scaled::<6>(&mut w, v.to_bits(), &SCALE6, true),
                8 => exp_scaled::<8>(&mut w, v.to_bits(), &SCALE8, true),
                _ => unreachable!(),
            };
            got.map(|(n, m, e)| {
                let s = String::from_utf8(w[..n].to_vec()).unwrap();
                // The digits and exponent returned are those printed.
                let digits: String = s.chars().filter(char::is_ascii_digit).collect();
                let mant = s[..s.find('e').unwrap()]
                    .chars()
                    .filter(char::is_ascii_digit);
                assert_eq!(mant.collect::<String>(), m.to_string(), "{s}");
                assert_eq!(
                    s[s.find('e').unwrap() + 1..].parse::<i32>().unwrap(),
                    e,
                    "{digits}"
                );
                s
            })
        }
        let mut next = crate::output::numfmt::xorshift64(0x0DDB_A11C_AFE5_EED5);
        let mut vals = Vec::new();
        for biased in (1023 + SCALE_K_MIN - 3)..(1023 + SCALE_K_MIN + SCALE_LEN as i32 + 3) {
            let b = (biased as u64) << 52;
            // The binade's ends and random significands between, both signs.
            for frac in [0, 1, 2, (1 << 52) - 2, (1 << 52) - 1] {
                vals.push(f64::from_bits(b | frac));
            }
            for _ in 0..300 {
                vals.push(f64::from_bits(b | (next() >> 12) | (next() & 1 << 63)));
            }
        }
        // Random bit patterns over all exponents.
        for _ in 0..50_000 {
            vals.push(f64::from_bits(next()));
        }
        // (The values above, nearly all of which the path must take.)
        let random = vals.len();
        for p in [6u32, 8] {
            // Exact ties of the last digit: m + ½ (m of p + 1 digits) times 10^k, and their
            // neighbours.
            for _ in 0..5_000 {
                let m = 10u64.pow(p) + next() % (9 * 10u64.pow(p));
                for k in 0..6 {
                    let t = (2 * m + 1) * 10u64.pow(k);
                    if t < 1 << 53 {
                        let v = t as f64 / 2.0;
                        vals.extend(
                            [-1i64, 0, 1]
                                .map(|u| f64::from_bits(v.to_bits().wrapping_add_signed(u))),
                        );
                    }
                }
            }
        }
        vals.extend(edges());
        for p in [6, 8] {
            let (mut taken, mut normal_in_range) = (0usize, 0usize);
            for (i, &v) in vals.iter().enumerate() {
                let in_range = v.is_normal()
                    && (SCALE_K_MIN..SCALE_K_MIN + SCALE_LEN as i32)
                        .contains(&(((v.to_bits() >> 52) & 0x7ff) as i32 - 1023));
                normal_in_range += usize::from(in_range && i < random);
                match scaled(v, p) {
                    Some(s) => {
                        assert!(in_range, "{v:e} taken outside the table");
                        assert_eq!(s, format!("\t{v:.p$e}"), "{v:e} at precision {p}");
                        taken += usize::from(i < random);
                    }
                    None => {
                        // Left to the other paths, which give std's bytes too.
                        let mut b = RowBuf::with_capacity(0);
                        b.tab_exp(v, p);
                        assert_eq!(b.as_bytes(), format!("\t{v:.p$e}").as_bytes(), "{v:e}");
                    }
                }
            }
            // Of the random values in its range only near-ties are left to the others.
            assert!(
                taken as f64 > 0.999 * normal_in_range as f64,
                "precision {p}: {taken} of {normal_in_range}"
            );
        }
    }

    /// [`fixed_small`] against std on every integer-part length it takes (1–4 digits) with
    /// random decimals, on exact ties of the last decimal (odd multiples of 2⁻ᵏ), the carries
    /// 9.99…95 → 10 at each length and 9999.99…95 → 10⁴ (which it leaves to
    /// [`fixed_parts`]), zeros and the edge values; and that it takes nearly all of its range.
    #[test]
    fn the_small_fixed_path_is_std_on_each_length_ties_and_carries() {
        let mut next = crate::output::numfmt::xorshift64(0xF1ED_0000_0000_0007);
        let mut vals = Vec::new();
        for digits in 0..=4 {
            for _ in 0..20_000 {
                let r = next();
                let scale = 10f64.powi(digits);
                let v = (r >> 11) as f64 / (1u64 << 53) as f64 * scale;
                vals.push(if r & 1 == 0 { v } else { -v });
            }
        }
        let random = vals.len();
        for k in 1..=14 {
            for n in 0..2000u64 {
                vals.push((2 * n + 1) as f64 / (1u64 << k) as f64);
                vals.push(-((2 * n + 1) as f64 * 9.75) / (1u64 << k) as f64);
            }
        }
        for p in [4, 6] {
            for int in [0.0, 9.0, 99.0, 999.0, 9999.0] {
                let x: f64 = int + 1.0 - 0.5 * 10f64.powi(-p);
                vals.extend(
                    (-2i64..=2).map(|u| f64::from_bits(x.to_bits().wrapping_add_signed(u))),
                );
            }
        }
        vals.extend(edges());
        for p in [4, 6] {
            let mut taken = 0;
            for (i, &v) in vals.iter().enumerate() {
                let mut w = [0u8; CHUNK];
                let got = match p {
                    4 => fixed_small::<4>(&mut w, v, true),
                    _ => fixed_small::<6>(&mut w, v, true),
                };
                let want = format!("\t{v:.p$}");
                match got {
                    Some((n, m)) => {
                        assert_eq!(std::str::from_utf8(&w[..n]).unwrap(), want, "{v:e}");
                        let digits: String = want.chars().filter(char::is_ascii_digit).collect();
                        assert_eq!(digits.parse::<u64>().unwrap(), m, "{want}");
                        taken += usize::from(i < random);
                    }
                    None => {
                        let mut b = RowBuf::with_capacity(0);
                        b.tab_fixed(v, p);
                        assert_eq!(b.as_bytes(), want.as_bytes(), "{v:e}");
                    }
                }
            }
            assert!(
                taken as f64 > 0.999 * random as f64,
                "precision {p}: {taken} of {random}"
            );
        }
    }

    /// [`round_grid`] leaves every value within its band of a half to the standard library and
    /// rounds the others to the nearest integer.
    #[test]
    fn the_grid_rounding_declines_near_halves_and_rounds_the_rest() {
        for (p, hi) in [(6usize, 1e7), (8, 1e9)] {
            let round = |s: f64| match p {
                6 => round_grid::<6>(s),
                _ => round_grid::<8>(s),
            };
            let band = hi * 4.0 * f64::EPSILON;
            let mut x: u64 = 0x5EED_0000_0000_0001;
            for _ in 0..200_000 {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                let int = (x >> 11) % (hi as u64 - 1) + 1;
                // Offsets from the half above int, out to several bands and beyond.
                let d = ((x & 0x7ff) as f64 - 1024.0) / 1024.0 * 8.0 * band;
                let s = int as f64 + 0.5 + d;
                let got = round(s);
                if (s - (int as f64 + 0.5)).abs() <= band {
                    assert_eq!(got, None, "{s} at precision {p}");
                } else if let Some(m) = got {
                    assert_eq!(m, s.round() as u64, "{s} at precision {p}");
                }
                let far = int as f64 + [0.0, 0.25, 0.75][((x >> 40) % 3) as usize];
                assert_eq!(round(far), Some(far.round() as u64), "{far}");
            }
            assert_eq!(round(0.0), Some(0));
            assert_eq!(round(hi - 0.25), Some(hi as u64));
        }
    }

    /// A row that does not fit its room is written again with more: the same bytes as std,
    /// however small the room and however long the cells (the standard library's forms of
    /// huge fixed values), and only the final run's cells and flags are kept.
    #[test]
    fn a_row_longer_than_its_room_is_written_whole() {
        let vals = [
            1.5,
            f64::MAX,
            -1e300,
            f64::NAN,
            0.0,
            -0.0,
            3.25e-7,
            f64::INFINITY,
        ];
        for room in [0, 1, 40, 100, 1000] {
            let mut b = RowBuf::with_capacity(8);
            b.extend_from_slice(b"head");
            let mut want = String::from("head");
            let mut runs = 0;
            let got: Vec<f64> = b.row(room, |c| {
                runs += 1;
                let mut got = Vec::new();
                for &v in &vals {
                    got.push(c.tab_fixed_read(v, 4));
                    got.push(c.tab_exp_read(v, 8));
                    c.tab_fixed(v, 17);
                    c.tab_u64(v.abs().min(1e19) as u64);
                }
                c.push(b'\n');
                got
            });
            for &v in &vals {
                want.push_str(&format!(
                    "\t{v:.4}\t{v:.8e}\t{v:.17}\t{}",
                    v.abs().min(1e19) as u64
                ));
            }
            want.push('\n');
            assert_eq!(
                std::str::from_utf8(b.as_bytes()).unwrap(),
                want,
                "room {room}"
            );
            assert!(
                room >= 1000 || runs > 1,
                "room {room}: written {runs} times"
            );
            for (i, &v) in vals.iter().enumerate() {
                for (g, text) in [
                    (got[2 * i], format!("{v:.4}")),
                    (got[2 * i + 1], format!("{v:.8e}")),
                ] {
                    let read: f64 = text.parse().unwrap_or(f64::NAN);
                    assert!(g.to_bits() == read.to_bits() || (g.is_nan() && read.is_nan()));
                }
            }
            // NaN and the infinities read back as non-finite: flagged once.
            assert!(b.take_nonfinite() && !b.take_nonfinite());
            // A row of finite values that had to be written again raises no flag.
            b.row(1, |c| {
                c.tab_fixed_read(1e300, 4);
                c.tab_exp_read(2.5, 6);
            });
            assert!(!b.take_nonfinite());
        }
    }

    #[test]
    fn the_fast_path_handles_nearly_every_value_of_the_log_range() {
        // Otherwise the byte-for-byte tests above would only test the fallback.
        let v: Vec<f64> = samples()
            .into_iter()
            .filter(|x| (1e-30..1e30).contains(&x.abs()))
            .collect();
        let (mut fe, mut ff) = (0, 0);
        for &x in &v {
            fe += usize::from(fast_exp(&mut [0; CHUNK], x, 8, true).is_some());
            // Times and fractions: |x| < 10⁴ (larger values mod 10⁴ would be binary fractions
            // with exact decimal ties, which rightly go to the standard library).
            ff += usize::from(fast_fixed(&mut [0; CHUNK], x / 1e26, 6, true).is_some());
        }
        let n = v.len() as f64;
        assert!(
            fe as f64 > 0.999 * n && ff as f64 > 0.999 * n,
            "{fe}, {ff} of {n}"
        );
    }

    #[test]
    fn fixed_form_matches_the_standard_library_byte_for_byte() {
        let edge = [
            0.0,
            -0.0,
            0.5,
            1.5,
            2.5,
            -1e-9,
            1e-7,
            0.000_000_5,
            0.000_001_5,
            3600.0,
            599.987_5,
            1e15,
            1e16,
            1e300,
            -7.25,
        ];
        let (samples, edges) = (samples(), edges());
        for p in 0..=17 {
            for &v in edge.iter().chain(&edges) {
                assert_eq!(fixed(v, p), format!("{v:.p$}"), "{v:e} at precision {p}");
            }
        }
        for p in [0, 1, 4, 6] {
            for &v in &samples {
                assert_eq!(fixed(v, p), format!("{v:.p$}"), "{v:e} at precision {p}");
            }
        }
        for p in [4, 6] {
            let mut b = RowBuf::with_capacity(0);
            b.push(b'x');
            let mut want = String::from("x");
            for &v in samples.iter().chain(&edges).take(50_000) {
                b.tab_fixed(v, p);
                want.push_str(&format!("\t{v:.p$}"));
            }
            assert_eq!(std::str::from_utf8(b.as_bytes()).unwrap(), want);
        }
    }

    /// The row buffer's cells: std's bytes, and the values `str::parse` reads from std's text
    /// (bit for bit, the sign of zero included), for every precision on the edge values and
    /// the usual ones on the random values; from a small buffer that has to grow.
    #[test]
    fn row_buffer_cells_are_std_bytes_and_read_back_as_parse_reads_them() {
        let (samples, edges) = (samples(), edges());
        let check = |vals: &mut dyn Iterator<Item = f64>, precs: &[usize]| {
            for &p in precs {
                let mut b = RowBuf::with_capacity(0);
                let mut want = String::new();
                for (n, v) in (&mut *vals).take(40_000).enumerate() {
                    // Alternate the four cell kinds over the values.
                    let (text, got) = match n % 4 {
                        0 => (format!("\t{v:.p$e}"), Some(b.tab_exp_read(v, p))),
                        1 => (format!("\t{v:.p$}"), Some(b.tab_fixed_read(v, p))),
                        2 => {
                            b.tab_exp(v, p);
                            (format!("\t{v:.p$e}"), None)
                        }
                        _ => {
                            b.tab_fixed(v, p);
                            (format!("\t{v:.p$}"), None)
                        }
                    };
                    if let Some(got) = got {
                        let read: f64 = text[1..].parse().unwrap_or(f64::NAN);
                        assert!(
                            got.to_bits() == read.to_bits() || (got.is_nan() && read.is_nan()),
                            "{v:e} at precision {p}: read {got:e}, parse {read:e} of {text:?}"
                        );
                    }
                    want.push_str(&text);
                }
                assert_eq!(
                    std::str::from_utf8(b.as_bytes()).unwrap(),
                    want,
                    "precision {p}"
                );
            }
        };
        let all: Vec<usize> = (0..=17).collect();
        check(
            &mut edges.iter().copied().cycle().take(edges.len() * 18),
            &all,
        );
        check(
            &mut samples.iter().copied().cycle(),
            &[0, 1, 4, 6, 8, 12, 15],
        );
        // The first cell of a row, without a tab.
        for &v in edges.iter().chain(&samples).step_by(7) {
            for p in [4, 6] {
                let mut b = RowBuf::with_capacity(64);
                let got = b.fixed_read(v, p);
                let text = format!("{v:.p$}");
                assert_eq!(std::str::from_utf8(b.as_bytes()).unwrap(), text);
                let read: f64 = text.parse().unwrap_or(f64::NAN);
                assert!(got.to_bits() == read.to_bits() || (got.is_nan() && read.is_nan()));
                b.clear();
                b.fixed(v, p);
                assert_eq!(std::str::from_utf8(b.as_bytes()).unwrap(), text);
            }
        }
    }

    #[test]
    fn row_buffer_integers_and_bytes_match_the_standard_library() {
        let mut all: Vec<u64> = (0..1000).collect();
        all.extend([4_294_967_295, u64::MAX, u64::MAX - 1]);
        all.extend((0..20).map(|k| 10u64.pow(k)));
        all.extend((1..20).map(|k| 10u64.pow(k) - 1));
        let mut b = RowBuf::with_capacity(1);
        let mut want = String::new();
        for &n in &all {
            b.tab_u64(n);
            want.push_str(&format!("\t{n}"));
        }
        b.push(b'\n');
        b.extend_from_slice(b"end");
        use std::io::Write as _;
        write!(b, "{}", 1.5).unwrap();
        want.push_str("\nend1.5");
        assert_eq!(std::str::from_utf8(b.as_bytes()).unwrap(), want);
        assert_eq!(b.len(), want.len());
        b.clear();
        assert!(b.is_empty() && b.as_bytes().is_empty());
        // Only a value read back as non-finite raises the flag, and taking it clears it.
        for v in [1.0, -0.0, 0.0, 1e-310, 1e300, f64::MAX] {
            b.tab_exp_read(v, 6);
            b.tab_fixed_read(v, 4);
        }
        assert!(!b.take_nonfinite());
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(!b.tab_exp_read(v, 6).is_finite());
            assert!(b.take_nonfinite());
            assert!(!b.tab_fixed_read(v, 4).is_finite());
            assert!(b.take_nonfinite());
            assert!(!b.take_nonfinite());
        }
    }

    /// A run of cells made once is the cells' bytes (std's), and a row with it written by
    /// [`Cells::run`] is the row with the cells written: at any position, between other
    /// cells, in a room that has to grow and at a room's end (written again with more room);
    /// a run longer than one window is refused.
    #[test]
    fn a_cell_run_is_the_bytes_of_its_cells() {
        let cells = |l: &mut Cells<'_>, v: &[f64]| {
            for (i, &x) in v.iter().enumerate() {
                match i % 3 {
                    0 => l.tab_exp(x, 6),
                    1 => l.tab_fixed(x, 4),
                    _ => l.tab_u64(x.abs() as u64),
                }
            }
        };
        let mut next = xorshift64(0x5EED_0FCE_1150);
        for k in 0..2000 {
            let n = 1 + k % 4;
            let v: Vec<f64> = (0..n)
                .map(|i| match next() % 5 {
                    0 => 0.0,
                    1 => -0.0,
                    2 => (next() % 1000) as f64,
                    _ => f64::from_bits(next()) * if i % 2 == 0 { 1.0 } else { 1e-300 },
                })
                .collect();
            let want: String = v
                .iter()
                .enumerate()
                .map(|(i, &x)| match i % 3 {
                    0 => format!("\t{x:.6e}"),
                    1 => format!("\t{x:.4}"),
                    _ => format!("\t{}", x.abs() as u64),
                })
                .collect();
            let run = CellRun::of(|l| cells(l, &v));
            if want.len() > CHUNK {
                assert_eq!(run, None, "{want:?}");
                continue;
            }
            let run = run.expect("fits a window");
            assert_eq!(run.as_bytes(), want.as_bytes());
            let mut b = RowBuf::with_capacity(k % 97);
            let lead = (k % 5) as f64 * 1.25;
            b.row(k % 150, |l| {
                l.fixed(lead, 6);
                l.run(&run);
                l.tab_u64(k as u64);
                l.run(&run);
            });
            let row = format!("{lead:.6}{want}\t{k}{want}");
            assert_eq!(std::str::from_utf8(b.as_bytes()).unwrap(), row);
        }
        // Five cells of 13, 7, 2, 13 and 7 bytes: 42 > 40.
        assert_eq!(
            CellRun::of(|l| cells(l, &[1.5, 2.5, 3.5, 4.5, 5.5].map(|x| x * 1e-10))),
            None
        );
    }

    /// [`put_significand_wide`]'s digits of m (10^P ≤ m < 10^(P+1)) are `format!`'s of m, with
    /// the point after the first: random significands, both ends, every single nonzero digit
    /// among zeros and every single zero among nines.
    #[test]
    fn the_wide_significand_digits_are_the_integers_digits() {
        fn check<const P: usize>(m: u64) {
            let mut w = [b'#'; CHUNK];
            let at = (m % 3) as usize;
            let end = put_significand_wide::<P>(&mut w, at, m);
            let d = m.to_string();
            assert_eq!(d.len(), P + 1, "{m}");
            let want = format!("{}.{}", &d[..1], &d[1..]);
            assert_eq!(
                std::str::from_utf8(&w[at..end]).unwrap(),
                want,
                "{m} at precision {P}"
            );
            assert!(w[..at].iter().chain(&w[end..]).all(|&b| b == b'#'));
        }
        fn all<const P: usize>(next: &mut impl FnMut() -> u64) {
            let lo = POW10_INT[P];
            let hi = POW10_INT[P + 1];
            let mut ms = vec![lo, lo + 1, hi - 1, hi - 2, 5 * lo, 9 * lo];
            for (i, &p) in POW10_INT[..=P].iter().enumerate() {
                for d in 1..10 {
                    // One digit d at place i among zeros (over a leading 1 when i < P).
                    ms.push(if i == P { d * p } else { lo + d * p });
                    // One digit 9 − d at place i among nines.
                    ms.push(hi - 1 - d * p.min(lo));
                }
            }
            for _ in 0..200_000 {
                ms.push(lo + next() % (hi - lo));
            }
            for m in ms {
                if (lo..hi).contains(&m) {
                    check::<P>(m);
                }
            }
        }
        let mut next = xorshift64(0xD161_7500_0011);
        all::<1>(&mut next);
        all::<4>(&mut next);
        all::<6>(&mut next);
        all::<8>(&mut next);
        all::<9>(&mut next);
    }

    /// [`Cells::repeated`] writes std's bytes of its cells the given number of times, for
    /// runs of every length from 1 byte to a few hundred (each way [`copy_bytes`] copies),
    /// among other cells and in rooms that have to grow.
    #[test]
    fn a_kept_cell_is_the_cell_of_its_value_and_holds_a_true_pair() {
        // Sequences where a value often has the bits of the one before it (the copy), and
        // otherwise differs from it by the sign of a zero, one ulp, a power of ten (the same
        // digits, another exponent), or is a carry into the next exponent, a cell longer than
        // a kept one (a three-digit exponent at P = 8), a subnormal, NaN or an infinity.
        let mut next = xorshift64(0x4B3F_7E11_CE11_0001);
        for prec in [6, 8] {
            let mut kept = Kept::exp(prec);
            assert_eq!(kept.held().0, 0);
            assert_eq!(kept.held().1, format!("\t{:.prec$e}", 0.0).as_bytes());
            let mut prev = 0.0f64;
            let (mut copies, mut replaced, mut kept_back) = (0, 0, 0);
            for k in 0..20_000usize {
                let r = next();
                let v = match r % 12 {
                    0..=4 => prev,
                    5 => -prev,
                    6 => f64::from_bits(prev.to_bits() ^ 1),
                    7 => prev * 10.0,
                    8 => [0.0, -0.0, 9.999_999_995, -9.999_999_5e-7, 1e-320][(r >> 8) as usize % 5],
                    9 => [-1.234_567_89e-100, 5e300, f64::NAN, f64::NEG_INFINITY]
                        [(r >> 8) as usize % 4],
                    10 => f64::from_bits(r >> 1 | (r & 1) << 63),
                    _ => {
                        ((r >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
                            * 10f64.powi((r % 41) as i32 - 20)
                    }
                };
                let held = kept.held().0;
                copies += usize::from(v.to_bits() == held);
                let mut b = RowBuf::with_capacity(k % 64);
                b.row(k % 90, |l| {
                    l.fixed(k as f64, 0);
                    l.tab_exp_kept(v, prec, &mut kept);
                    l.push(b'\n');
                });
                let want = format!("{k}\t{v:.prec$e}\n");
                assert_eq!(
                    std::str::from_utf8(b.as_bytes()).unwrap(),
                    want,
                    "{v:e} after {:?}",
                    f64::from_bits(held)
                );
                // What it holds is always a value's bits and those bits' cell.
                let (bits, bytes) = kept.held();
                let x = f64::from_bits(bits);
                assert_eq!(bytes, format!("\t{x:.prec$e}").as_bytes(), "{x:e}");
                // Either the new value (written on the common path in at most 16 bytes) or
                // the one before (NaN, infinities, a longer cell, a rare tie: the standard
                // library's).
                assert!(bits == v.to_bits() || bits == held, "{v:e}");
                // A cell longer than a kept one is never taken.
                if want.len() - format!("{k}").len() - 1 > KEPT_BYTES {
                    assert_ne!(bits, v.to_bits(), "{v:e}");
                }
                if bits != v.to_bits() {
                    kept_back += 1;
                } else if bits != held {
                    replaced += 1;
                }
                prev = v;
            }
            assert!(copies > 3_000, "{copies} copies");
            assert!(
                replaced > 2_000 && kept_back > 500,
                "{replaced} replaced, {kept_back} kept back"
            );
        }
    }

    #[test]
    fn repeated_cells_are_the_cells_written_again() {
        let mut next = xorshift64(0x0EE7_5EED_0042);
        for k in 0..3000usize {
            let cells = 1 + k % 23;
            let v: Vec<f64> = (0..cells)
                .map(|_| match next() % 4 {
                    0 => 0.0,
                    1 => (next() % 10) as f64,
                    _ => f64::from_bits(next() >> 2) * 1e-150,
                })
                .collect();
            let times = 1 + k % 4;
            // Single digits alone for the shortest runs (2 bytes a cell).
            let small = k % 5 == 0;
            let text: String = v
                .iter()
                .map(|&x| {
                    if small {
                        format!("\t{}", x as u64 % 10)
                    } else {
                        format!("\t{x:.8e}")
                    }
                })
                .collect();
            let want = format!("{k}{}\n", text.repeat(times));
            let mut b = RowBuf::with_capacity(k % 300);
            b.row(k % 700, |l| {
                l.fixed(k as f64, 0);
                l.repeated(times, |l| {
                    for &x in &v {
                        if small {
                            l.tab_u64(x as u64 % 10);
                        } else {
                            l.tab_exp(x, 8);
                        }
                    }
                });
                l.push(b'\n');
            });
            assert_eq!(std::str::from_utf8(b.as_bytes()).unwrap(), want, "case {k}");
        }
    }

    #[test]
    fn integers_match_the_standard_library() {
        let mut all = vec![
            0u64,
            1,
            9,
            10,
            99,
            100,
            4_294_967_295,
            u64::MAX,
            u64::MAX - 1,
        ];
        all.extend((0..20).map(|k| 10u64.pow(k)));
        all.extend((1..20).map(|k| 10u64.pow(k) - 1));
        for n in all {
            let mut b = Vec::new();
            push_u64(&mut b, n);
            assert_eq!(String::from_utf8(b).unwrap(), n.to_string());
        }
    }
}
