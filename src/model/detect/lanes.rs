//! Two f64 lanes ([`F2`]) for the sensors' Box–Muller draws (`detect::draw`): the same IEEE
//! operation on each lane, so a lane's result is the scalar code's bit for bit (no fused
//! multiply-add: each `mul` and `add` rounds on its own, as Rust's `*` and `+` do).
//!
//! On x86-64 the lanes are an SSE2 register (SSE2 is part of the x86-64 baseline, so every
//! x86-64 build has it; LLVM's own vectoriser did not pair the draws' operations reliably);
//! elsewhere two plain `f64`s with the same semantics, including [`F2::max`]'s and
//! [`F2::min`]'s (the second operand where the comparison is false or unordered).

#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[allow(unsafe_code)]
mod imp {
    use std::arch::x86_64::*;

    // SAFETY (every `unsafe` block below): the intrinsics need SSE2, which this module's
    // `cfg` guarantees is enabled for the whole build; none of them takes a pointer.

    /// Two f64 lanes.
    #[derive(Clone, Copy, Debug)]
    pub struct F2(__m128d);

    impl F2 {
        /// Lanes (a, b).
        #[inline(always)]
        pub fn new(a: f64, b: f64) -> F2 {
            unsafe { F2(_mm_set_pd(b, a)) }
        }
        #[inline(always)]
        pub fn splat(a: f64) -> F2 {
            unsafe { F2(_mm_set1_pd(a)) }
        }
        #[inline(always)]
        pub fn add(self, o: F2) -> F2 {
            unsafe { F2(_mm_add_pd(self.0, o.0)) }
        }
        #[inline(always)]
        pub fn sub(self, o: F2) -> F2 {
            unsafe { F2(_mm_sub_pd(self.0, o.0)) }
        }
        #[inline(always)]
        pub fn mul(self, o: F2) -> F2 {
            unsafe { F2(_mm_mul_pd(self.0, o.0)) }
        }
        #[inline(always)]
        pub fn sqrt(self) -> F2 {
            unsafe { F2(_mm_sqrt_pd(self.0)) }
        }
        /// Per lane `if self > o { self } else { o }` (o where unordered).
        #[inline(always)]
        pub fn max(self, o: F2) -> F2 {
            unsafe { F2(_mm_max_pd(self.0, o.0)) }
        }
        /// Per lane `if self < o { self } else { o }` (o where unordered).
        #[inline(always)]
        pub fn min(self, o: F2) -> F2 {
            unsafe { F2(_mm_min_pd(self.0, o.0)) }
        }
        /// Per lane 1.0 where `self > o`, else 0.0.
        #[inline(always)]
        pub fn gt_as_one(self, o: F2) -> F2 {
            unsafe { F2(_mm_and_pd(_mm_cmpgt_pd(self.0, o.0), _mm_set1_pd(1.0))) }
        }
        /// Per lane the bits `(bits & and) | or`.
        #[inline(always)]
        pub fn mask_bits(self, and: u64, or: u64) -> F2 {
            unsafe {
                let a = _mm_castsi128_pd(_mm_set1_epi64x(and as i64));
                let o = _mm_castsi128_pd(_mm_set1_epi64x(or as i64));
                F2(_mm_or_pd(_mm_and_pd(self.0, a), o))
            }
        }
        #[inline(always)]
        pub fn lanes(self) -> [f64; 2] {
            unsafe {
                [
                    _mm_cvtsd_f64(self.0),
                    _mm_cvtsd_f64(_mm_unpackhi_pd(self.0, self.0)),
                ]
            }
        }
        #[inline(always)]
        pub fn bits(self) -> [u64; 2] {
            unsafe {
                let i = _mm_castpd_si128(self.0);
                [
                    _mm_cvtsi128_si64(i) as u64,
                    _mm_cvtsi128_si64(_mm_unpackhi_epi64(i, i)) as u64,
                ]
            }
        }
    }
}

#[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
mod imp {
    /// Two f64 lanes.
    #[derive(Clone, Copy, Debug)]
    pub struct F2([f64; 2]);

    impl F2 {
        #[inline(always)]
        fn map2(self, o: F2, f: impl Fn(f64, f64) -> f64) -> F2 {
            F2([f(self.0[0], o.0[0]), f(self.0[1], o.0[1])])
        }
        /// Lanes (a, b).
        #[inline(always)]
        pub fn new(a: f64, b: f64) -> F2 {
            F2([a, b])
        }
        #[inline(always)]
        pub fn splat(a: f64) -> F2 {
            F2([a, a])
        }
        #[inline(always)]
        pub fn add(self, o: F2) -> F2 {
            self.map2(o, |a, b| a + b)
        }
        #[inline(always)]
        pub fn sub(self, o: F2) -> F2 {
            self.map2(o, |a, b| a - b)
        }
        #[inline(always)]
        pub fn mul(self, o: F2) -> F2 {
            self.map2(o, |a, b| a * b)
        }
        #[inline(always)]
        pub fn sqrt(self) -> F2 {
            F2([self.0[0].sqrt(), self.0[1].sqrt()])
        }
        /// Per lane `if self > o { self } else { o }` (o where unordered).
        #[inline(always)]
        pub fn max(self, o: F2) -> F2 {
            self.map2(o, |a, b| if a > b { a } else { b })
        }
        /// Per lane `if self < o { self } else { o }` (o where unordered).
        #[inline(always)]
        pub fn min(self, o: F2) -> F2 {
            self.map2(o, |a, b| if a < b { a } else { b })
        }
        /// Per lane 1.0 where `self > o`, else 0.0.
        #[inline(always)]
        pub fn gt_as_one(self, o: F2) -> F2 {
            self.map2(o, |a, b| if a > b { 1.0 } else { 0.0 })
        }
        /// Per lane the bits `(bits & and) | or`.
        #[inline(always)]
        pub fn mask_bits(self, and: u64, or: u64) -> F2 {
            let m = |a: f64| f64::from_bits((a.to_bits() & and) | or);
            F2([m(self.0[0]), m(self.0[1])])
        }
        #[inline(always)]
        pub fn lanes(self) -> [f64; 2] {
            self.0
        }
        #[inline(always)]
        pub fn bits(self) -> [u64; 2] {
            [self.0[0].to_bits(), self.0[1].to_bits()]
        }
    }
}

pub use imp::F2;

#[cfg(test)]
mod tests {
    use super::F2;

    /// Each operation is the scalar one per lane, bit for bit, on ordinary and special values
    /// (signed zeros, infinities, NaN, subnormals).
    #[test]
    fn lanes_are_the_scalar_operations() {
        let v = [
            0.0,
            -0.0,
            1.0,
            -1.5,
            0.1,
            3.0e300,
            -2.5e-310,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            64.0,
            0.5,
        ];
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
        for &a in &v {
            for &b in &v {
                let x = F2::new(a, b);
                let y = F2::new(b, a);
                let check = |r: F2, f: &dyn Fn(f64, f64) -> f64| {
                    let l = r.lanes();
                    assert!(same(l[0], f(a, b)) && same(l[1], f(b, a)), "{a} {b}: {l:?}");
                };
                check(x.add(y), &|a, b| a + b);
                check(x.sub(y), &|a, b| a - b);
                check(x.mul(y), &|a, b| a * b);
                check(x.max(y), &|a, b| if a > b { a } else { b });
                check(x.min(y), &|a, b| if a < b { a } else { b });
                check(x.gt_as_one(y), &|a, b| if a > b { 1.0 } else { 0.0 });
                check(x.sqrt(), &|a, _| a.sqrt());
                check(
                    x.mask_bits(0x000f_ffff_ffff_ffff, 0x3ff0_0000_0000_0000),
                    &|a, _| {
                        f64::from_bits(
                            (a.to_bits() & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000,
                        )
                    },
                );
                assert_eq!(x.bits(), [a.to_bits(), b.to_bits()]);
                let s = F2::splat(a).lanes();
                assert!(same(s[0], a) && same(s[1], a));
            }
        }
    }
}
