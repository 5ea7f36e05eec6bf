//! Two f64 lanes: SSE2 on x86-64 (part of the baseline target, so always present), plain
//! pairs elsewhere. Every operation is the IEEE operation of each lane, so a computation in
//! pairs rounds exactly as the same computation on scalars.

#[cfg(target_arch = "x86_64")]
mod sse2 {
    use std::arch::x86_64::*;

    /// An SSE2 intrinsic call. SAFETY: SSE2 is part of the x86-64 baseline, so the
    /// instructions exist on every processor this target runs on.
    macro_rules! sse2 {
        ($e:expr) => {
            unsafe { $e }
        };
    }

    /// Two f64 lanes.
    #[derive(Clone, Copy, Debug)]
    pub struct Pair(__m128d);

    impl Pair {
        #[inline(always)]
        pub fn splat(x: f64) -> Pair {
            sse2!(Pair(_mm_set1_pd(x)))
        }

        /// Lanes `k` and `k + 1` of `v`.
        ///
        /// # Safety
        /// `k + 2 <= v.len()`.
        #[inline(always)]
        pub unsafe fn load(v: &[f64], k: usize) -> Pair {
            // SAFETY: the caller guarantees two elements at k; the load is unaligned.
            Pair(unsafe { _mm_loadu_pd(v.as_ptr().add(k)) })
        }

        /// Store into lanes `k` and `k + 1` of `v`.
        ///
        /// # Safety
        /// `k + 2 <= v.len()`.
        #[inline(always)]
        pub unsafe fn store(self, v: &mut [f64], k: usize) {
            // SAFETY: the caller guarantees two elements at k; the store is unaligned.
            unsafe { _mm_storeu_pd(v.as_mut_ptr().add(k), self.0) }
        }

        #[inline(always)]
        pub fn from_lanes(a: f64, b: f64) -> Pair {
            sse2!(Pair(_mm_set_pd(b, a)))
        }

        #[inline(always)]
        pub fn first(self) -> f64 {
            sse2!(_mm_cvtsd_f64(self.0))
        }

        #[inline(always)]
        pub fn second(self) -> f64 {
            sse2!(_mm_cvtsd_f64(_mm_unpackhi_pd(self.0, self.0)))
        }

        #[inline(always)]
        pub fn sqrt(self) -> Pair {
            sse2!(Pair(_mm_sqrt_pd(self.0)))
        }

        /// Each lane if `mask` is set in it, else 0.
        #[inline(always)]
        pub fn and(self, mask: Mask) -> Pair {
            sse2!(Pair(_mm_and_pd(self.0, mask.0)))
        }

        /// max(self, 0) per lane as `f64::max` (a NaN lane gives 0).
        #[inline(always)]
        pub fn max_zero(self) -> Pair {
            // maxpd returns its second operand when either is NaN: 0 for a NaN lane.
            sse2!(Pair(_mm_max_pd(self.0, _mm_setzero_pd())))
        }

        #[inline(always)]
        pub fn abs(self) -> Pair {
            sse2!(Pair(_mm_andnot_pd(_mm_set1_pd(-0.0), self.0)))
        }

        #[inline(always)]
        pub fn gt(self, other: Pair) -> Mask {
            sse2!(Mask(_mm_cmpgt_pd(self.0, other.0)))
        }

        #[inline(always)]
        pub fn lt(self, other: Pair) -> Mask {
            sse2!(Mask(_mm_cmplt_pd(self.0, other.0)))
        }

        /// `f64::to_bits` of each lane, added to `add` as a wrapping u64, shifted left by 52
        /// and back to f64 bits (2^k from the integer k in the low bits).
        #[inline(always)]
        pub fn bits_add_shl52(self, add: u64) -> Pair {
            let bits = sse2!(_mm_add_epi64(
                _mm_castpd_si128(self.0),
                _mm_set1_epi64x(add as i64)
            ));
            sse2!(Pair(_mm_castsi128_pd(_mm_slli_epi64::<52>(bits))))
        }
    }

    /// A comparison result per lane.
    #[derive(Clone, Copy, Debug)]
    pub struct Mask(__m128d);

    impl Mask {
        #[inline(always)]
        pub fn all_true() -> Mask {
            sse2!(Mask(_mm_castsi128_pd(_mm_set1_epi64x(-1))))
        }

        #[inline(always)]
        pub fn and(self, other: Mask) -> Mask {
            sse2!(Mask(_mm_and_pd(self.0, other.0)))
        }

        /// Whether the mask is set in both lanes.
        #[inline(always)]
        pub fn all(self) -> bool {
            sse2!(_mm_movemask_pd(self.0) == 0b11)
        }

        /// Whether the mask is set in the first lane.
        #[inline(always)]
        pub fn first(self) -> bool {
            sse2!(_mm_movemask_pd(self.0) & 1 == 1)
        }
    }

    macro_rules! binary {
        ($trait:ident, $method:ident, $intrinsic:ident) => {
            impl std::ops::$trait for Pair {
                type Output = Pair;
                #[inline(always)]
                fn $method(self, rhs: Pair) -> Pair {
                    sse2!(Pair($intrinsic(self.0, rhs.0)))
                }
            }
        };
    }
    binary!(Add, add, _mm_add_pd);
    binary!(Sub, sub, _mm_sub_pd);
    binary!(Mul, mul, _mm_mul_pd);
    binary!(Div, div, _mm_div_pd);
}

// Compiled everywhere for the tests, which hold it to the SSE2 version.
#[cfg(any(test, not(target_arch = "x86_64")))]
mod portable {
    /// Two f64 lanes.
    #[derive(Clone, Copy, Debug)]
    pub struct Pair([f64; 2]);

    impl Pair {
        #[inline(always)]
        pub fn splat(x: f64) -> Pair {
            Pair([x, x])
        }

        /// Lanes `k` and `k + 1` of `v`.
        ///
        /// # Safety
        /// None needed here (checked); unsafe to match the SSE2 version.
        #[inline(always)]
        pub unsafe fn load(v: &[f64], k: usize) -> Pair {
            Pair([v[k], v[k + 1]])
        }

        /// Store into lanes `k` and `k + 1` of `v`.
        ///
        /// # Safety
        /// None needed here (checked); unsafe to match the SSE2 version.
        #[inline(always)]
        pub unsafe fn store(self, v: &mut [f64], k: usize) {
            (v[k], v[k + 1]) = (self.0[0], self.0[1]);
        }

        #[inline(always)]
        pub fn from_lanes(a: f64, b: f64) -> Pair {
            Pair([a, b])
        }

        #[inline(always)]
        pub fn first(self) -> f64 {
            self.0[0]
        }

        #[inline(always)]
        pub fn second(self) -> f64 {
            self.0[1]
        }

        #[inline(always)]
        pub fn sqrt(self) -> Pair {
            Pair(self.0.map(f64::sqrt))
        }

        #[inline(always)]
        pub fn and(self, mask: Mask) -> Pair {
            Pair([0, 1].map(|i| if mask.0[i] { self.0[i] } else { 0.0 }))
        }

        #[inline(always)]
        pub fn max_zero(self) -> Pair {
            Pair(self.0.map(|x| x.max(0.0)))
        }

        #[inline(always)]
        pub fn abs(self) -> Pair {
            Pair(self.0.map(f64::abs))
        }

        #[inline(always)]
        pub fn gt(self, other: Pair) -> Mask {
            Mask([self.0[0] > other.0[0], self.0[1] > other.0[1]])
        }

        #[inline(always)]
        pub fn lt(self, other: Pair) -> Mask {
            Mask([self.0[0] < other.0[0], self.0[1] < other.0[1]])
        }

        #[inline(always)]
        pub fn bits_add_shl52(self, add: u64) -> Pair {
            Pair(
                self.0
                    .map(|x| f64::from_bits(x.to_bits().wrapping_add(add) << 52)),
            )
        }
    }

    /// A comparison result per lane.
    #[derive(Clone, Copy, Debug)]
    pub struct Mask([bool; 2]);

    impl Mask {
        #[inline(always)]
        pub fn all_true() -> Mask {
            Mask([true, true])
        }

        #[inline(always)]
        pub fn and(self, other: Mask) -> Mask {
            Mask([self.0[0] & other.0[0], self.0[1] & other.0[1]])
        }

        #[inline(always)]
        pub fn all(self) -> bool {
            self.0[0] & self.0[1]
        }

        #[inline(always)]
        pub fn first(self) -> bool {
            self.0[0]
        }
    }

    macro_rules! binary {
        ($trait:ident, $method:ident) => {
            impl std::ops::$trait for Pair {
                type Output = Pair;
                #[inline(always)]
                fn $method(self, rhs: Pair) -> Pair {
                    Pair([
                        std::ops::$trait::$method(self.0[0], rhs.0[0]),
                        std::ops::$trait::$method(self.0[1], rhs.0[1]),
                    ])
                }
            }
        };
    }
    binary!(Add, add);
    binary!(Sub, sub);
    binary!(Mul, mul);
    binary!(Div, div);
}

#[cfg(not(target_arch = "x86_64"))]
pub(crate) use portable::{Mask, Pair};
#[cfg(target_arch = "x86_64")]
pub(crate) use sse2::{Mask, Pair};

// Scalars on either side stand for both lanes.
macro_rules! with_scalar {
    ($trait:ident, $method:ident) => {
        impl std::ops::$trait<Pair> for f64 {
            type Output = Pair;
            #[inline(always)]
            fn $method(self, rhs: Pair) -> Pair {
                std::ops::$trait::$method(Pair::splat(self), rhs)
            }
        }

        impl std::ops::$trait<f64> for Pair {
            type Output = Pair;
            #[inline(always)]
            fn $method(self, rhs: f64) -> Pair {
                std::ops::$trait::$method(self, Pair::splat(rhs))
            }
        }
    };
}
with_scalar!(Add, add);
with_scalar!(Sub, sub);
with_scalar!(Mul, mul);
with_scalar!(Div, div);

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::{portable, sse2};

    /// Equal bits, or both NaN, or both zeros (the sign of max(−0, 0) is unspecified).
    fn same(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()) || (a == 0.0 && b == 0.0)
    }

    #[test]
    fn sse2_and_portable_pairs_compute_the_same_lanes() {
        let values = [
            0.0,
            -0.0,
            1.0,
            -2.5,
            3e-300,
            1e300,
            0.25,
            700.0,
            -1e-24,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            6_755_399_441_055_744.5,
        ];
        for &a in &values {
            for &b in &values {
                let (s, p) = (
                    sse2::Pair::from_lanes(a, b),
                    portable::Pair::from_lanes(a, b),
                );
                let (s2, p2) = (sse2::Pair::splat(b), portable::Pair::splat(b));
                let results = [
                    (s + s2, p + p2),
                    (s - s2, p - p2),
                    (s * s2, p * p2),
                    (s / s2, p / p2),
                    (s.sqrt(), p.sqrt()),
                    (s.max_zero(), p.max_zero()),
                    (s.abs(), p.abs()),
                    (s.and(s.gt(s2)), p.and(p.gt(p2))),
                    (s.and(s.lt(s2)), p.and(p.lt(p2))),
                    (s.bits_add_shl52(1023), p.bits_add_shl52(1023)),
                ];
                for (i, (x, y)) in results.into_iter().enumerate() {
                    assert!(
                        same(x.first(), y.first()) && same(x.second(), y.second()),
                        "operation {i} on ({a}, {b}) and {b}"
                    );
                }
                let ms = s.gt(s2).and(sse2::Mask::all_true());
                let mp = p.gt(p2).and(portable::Mask::all_true());
                assert_eq!(
                    (ms.all(), ms.first()),
                    (mp.all(), mp.first()),
                    "({a}, {b}) > {b}"
                );
                let (mut out_s, mut out_p) = ([0.0; 3], [0.0; 3]);
                let lanes = [a, b, 1.0];
                // SAFETY: two lanes from index 1 of three.
                unsafe {
                    sse2::Pair::load(&lanes, 1).store(&mut out_s, 1);
                    portable::Pair::load(&lanes, 1).store(&mut out_p, 1);
                }
                assert!(out_s.iter().zip(&out_p).all(|(x, y)| same(*x, *y)));
            }
        }
    }
}
