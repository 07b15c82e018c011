//! Fast float formatting for the per-call log, producing exactly the bytes of the standard
//! library's `{:.P$e}` and `{:.P$}` (so the files are unchanged), several times faster.
//!
//! The standard formatter converts the exact binary value digit by digit (Grisu with a
//! Dragon fallback) through `core::fmt`'s padding machinery; for the log's ~57 numbers per
//! row that was most of the cost of logging (`docs/performance.md`). Here the value is scaled
//! by an exact power of ten in one correctly rounded floating-point operation, so the scaled
//! value differs from the exact product by at most half an ulp; it is rounded to an integer
//! unless it lies so close to a rounding boundary (a half) that the ulp could decide the
//! digit, and those rare values, non-finite values and magnitudes outside the exact powers
//! of ten go to the standard formatter. The result is therefore the correctly rounded decimal
//! the standard library prints, by construction; `tests` compare both on many values.
//!
//! Owns only byte formatting into a caller's buffer; no allocation unless the buffer grows.

use std::io::Write;

/// 10^0 … 10^22: every one exactly representable in f64.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Largest precision handled here (digits after the point); more goes to the standard library.
const MAX_PREC: usize = 15;

/// `s` scaled from the exact value by one rounding, as an integer if the rounding direction
/// is certain: `None` within the error band around a half.
#[inline]
fn round_certain(s: f64) -> Option<u64> {
    // Also rejects NaN.
    if s.is_nan() || s >= 9.0e15 {
        return None;
    }
    let n = s as u64; // floor, as s ≥ 0 (and no libm call)
    let frac = s - n as f64; // exact: s < 2^53
                             // |s − exact| ≤ ulp(s)/2 ≤ s·2⁻⁵³; keep a margin of four times that (and an absolute floor).
    let band = s * (4.0 * f64::EPSILON) + 1e-300;
    if (frac - 0.5).abs() <= band {
        return None;
    }
    Some(n + u64::from(frac > 0.5))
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

/// Append `v` as `format!("{v:.prec$e}")` would.
pub fn push_exp(out: &mut Vec<u8>, v: f64, prec: usize) {
    if !fast_exp(out, v, prec) {
        let _ = write!(out, "{v:.prec$e}");
    }
}

fn fast_exp(out: &mut Vec<u8>, v: f64, prec: usize) -> bool {
    if !v.is_finite() || prec > MAX_PREC {
        return false;
    }
    let neg = v.is_sign_negative();
    let a = v.abs();
    if a == 0.0 {
        if neg {
            out.push(b'-');
        }
        out.push(b'0');
        if prec > 0 {
            out.push(b'.');
            out.extend(std::iter::repeat_n(b'0', prec));
        }
        out.extend_from_slice(b"e0");
        return true;
    }
    // Decimal exponent from the binary one (may be one too small; corrected below).
    let bexp = ((a.to_bits() >> 52) & 0x7ff) as i32 - 1023;
    if bexp < -1000 {
        return false; // subnormal or nearly: rare, let the standard library do it
    }
    // floor(bexp·log₁₀2) in integers (exact for |bexp| < 1650).
    let mut e = (bexp * 78_913) >> 18;
    let lo = POW10[prec];
    let hi = POW10[prec + 1];
    let mut s = match scale(a, prec as i32 - e) {
        Some(s) => s,
        None => return false,
    };
    if s >= hi {
        e += 1;
        s = match scale(a, prec as i32 - e) {
            Some(s) => s,
            None => return false,
        };
    }
    if !(lo..hi).contains(&s) {
        return false;
    }
    let Some(mut m) = round_certain(s) else {
        return false;
    };
    if m as f64 >= hi {
        // 9.99…95 rounded up to 10.0…0
        m /= 10;
        e += 1;
    }
    // Sign, d.ddd…d, 'e', exponent, assembled on the stack and appended in one piece.
    let mut buf = [0u8; 40];
    let mut n = usize::from(neg);
    buf[0] = b'-';
    // All prec + 1 digits one place to the right, then the first moved left over the '.'.
    let mut end = n + 1 + prec + 1;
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
    buf[n] = buf[n + 1];
    buf[n + 1] = b'.';
    n += if prec > 0 { prec + 2 } else { 1 };
    buf[n] = b'e';
    n += 1;
    if e < 0 {
        buf[n] = b'-';
        n += 1;
    }
    let ea = e.unsigned_abs() as usize;
    if ea >= 100 {
        buf[n] = b'0' + (ea / 100) as u8;
        n += 1;
    }
    if ea >= 10 {
        buf[n] = PAIRS[(ea % 100) * 2];
        n += 1;
    }
    buf[n] = PAIRS[(ea % 100) * 2 + 1];
    n += 1;
    out.extend_from_slice(&buf[..n]);
    true
}

/// Append `v` as `format!("{v:.prec$}")` would.
pub fn push_fixed(out: &mut Vec<u8>, v: f64, prec: usize) {
    if !fast_fixed(out, v, prec) {
        let _ = write!(out, "{v:.prec$}");
    }
}

fn fast_fixed(out: &mut Vec<u8>, v: f64, prec: usize) -> bool {
    if !v.is_finite() || prec > MAX_PREC {
        return false;
    }
    let neg = v.is_sign_negative();
    let a = v.abs();
    let Some(m) = round_certain(a * POW10[prec]) else {
        return false;
    };
    if neg {
        out.push(b'-');
    }
    let unit = POW10[prec] as u64;
    push_u64(out, m / unit);
    if prec > 0 {
        out.push(b'.');
        push_digits(out, m % unit, prec);
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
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
        for p in [0, 1, 4, 6, 8, 12] {
            for &v in edge.iter().chain(&samples()) {
                assert_eq!(exp(v, p), format!("{v:.p$e}"), "{v:e} at precision {p}");
            }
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
            fe += usize::from(fast_exp(&mut Vec::new(), x, 8));
            // Times and fractions: |x| < 10⁴ (larger values mod 10⁴ would be binary fractions
            // with exact decimal ties, which rightly go to the standard library).
            ff += usize::from(fast_fixed(&mut Vec::new(), x / 1e26, 6));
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
        for p in [0, 1, 4, 6] {
            for &v in edge.iter().chain(&samples()) {
                assert_eq!(fixed(v, p), format!("{v:.p$}"), "{v:e} at precision {p}");
            }
        }
    }

    #[test]
    fn integers_match_the_standard_library() {
        for n in [0u64, 1, 9, 10, 99, 100, 4_294_967_295, u64::MAX] {
            let mut b = Vec::new();
            push_u64(&mut b, n);
            assert_eq!(String::from_utf8(b).unwrap(), n.to_string());
        }
    }
}
