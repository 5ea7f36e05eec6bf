//! Four f64 lanes in one AVX register, for the AVX2 paths of [`super::lanes`]: `Quad<false>`
//! rounds every operation as the scalar one (so its results equal the SSE2 and portable
//! paths' bit for bit), `Quad<true>` fuses [`Lanes::mul_add`]/[`Lanes::nmul_add`] (FMA).
//!
//! Only [`super::lanes::dispatch`] runs these, inside functions compiled with
//! `#[target_feature(enable = "avx2")]` (and `"fma"` for `Quad<true>`), after the models
//! checked the CPU.

use super::lanes::{LaneMask, Lanes};
use std::arch::x86_64::*;

/// An AVX/AVX2/FMA intrinsic call. SAFETY: a `Quad` exists only inside the AVX2 functions
/// of `lanes::dispatch`, which run after the CPU was found to have AVX2 (and FMA for
/// `Quad<true>`).
macro_rules! avx {
    ($e:expr) => {
        unsafe { $e }
    };
}

/// Four f64 lanes; `FMA`: whether `mul_add`/`nmul_add` are fused.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Quad<const FMA: bool>(__m256d);

/// A comparison result per lane of a [`Quad`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct QuadMask(__m256d);

impl LaneMask for QuadMask {
    #[inline(always)]
    fn and(self, other: QuadMask) -> QuadMask {
        avx!(QuadMask(_mm256_and_pd(self.0, other.0)))
    }
    #[inline(always)]
    fn all(self) -> bool {
        avx!(_mm256_movemask_pd(self.0) == 0b1111)
    }
}

impl<const FMA: bool> Lanes for Quad<FMA> {
    const WIDTH: usize = 4;
    type Mask = QuadMask;

    #[inline(always)]
    fn splat(x: f64) -> Self {
        avx!(Quad(_mm256_set1_pd(x)))
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        let (a, b, c, d) = (f(0), f(1), f(2), f(3));
        avx!(Quad(_mm256_set_pd(d, c, b, a)))
    }
    #[inline(always)]
    unsafe fn load(v: &[f64], k: usize) -> Self {
        // SAFETY: the caller guarantees four elements at k; the load is unaligned.
        Quad(unsafe { _mm256_loadu_pd(v.as_ptr().add(k)) })
    }
    #[inline(always)]
    unsafe fn store(self, v: &mut [f64], k: usize) {
        // SAFETY: the caller guarantees four elements at k; the store is unaligned.
        unsafe { _mm256_storeu_pd(v.as_mut_ptr().add(k), self.0) }
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        let mut out = [0.0; 4];
        // SAFETY: four elements.
        unsafe { self.store(&mut out, 0) };
        out
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        avx!(Quad(_mm256_sqrt_pd(self.0)))
    }
    #[inline(always)]
    fn and(self, mask: QuadMask) -> Self {
        avx!(Quad(_mm256_and_pd(self.0, mask.0)))
    }
    #[inline(always)]
    fn max_zero(self) -> Self {
        // vmaxpd returns its second operand when either is NaN or both are zeros.
        avx!(Quad(_mm256_max_pd(self.0, _mm256_setzero_pd())))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        avx!(Quad(_mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0)))
    }
    #[inline(always)]
    fn gt(self, other: Self) -> QuadMask {
        avx!(QuadMask(_mm256_cmp_pd::<_CMP_GT_OQ>(self.0, other.0)))
    }
    #[inline(always)]
    fn lt(self, other: Self) -> QuadMask {
        avx!(QuadMask(_mm256_cmp_pd::<_CMP_LT_OQ>(self.0, other.0)))
    }
    #[inline(always)]
    fn bits_add_shl52(self, add: u64) -> Self {
        let bits = avx!(_mm256_add_epi64(
            _mm256_castpd_si256(self.0),
            _mm256_set1_epi64x(add as i64)
        ));
        avx!(Quad(_mm256_castsi256_pd(_mm256_slli_epi64::<52>(bits))))
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        if FMA {
            avx!(Quad(_mm256_fmadd_pd(self.0, b.0, c.0)))
        } else {
            self * b + c
        }
    }
    #[inline(always)]
    fn nmul_add(self, b: Self, c: Self) -> Self {
        if FMA {
            avx!(Quad(_mm256_fnmadd_pd(self.0, b.0, c.0)))
        } else {
            c - self * b
        }
    }
}

macro_rules! binary {
    ($trait:ident, $method:ident, $intrinsic:ident) => {
        impl<const FMA: bool> std::ops::$trait for Quad<FMA> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, rhs: Self) -> Self {
                avx!(Quad($intrinsic(self.0, rhs.0)))
            }
        }

        impl<const FMA: bool> std::ops::$trait<f64> for Quad<FMA> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, rhs: f64) -> Self {
                std::ops::$trait::$method(self, <Self as Lanes>::splat(rhs))
            }
        }
    };
}
binary!(Add, add, _mm256_add_pd);
binary!(Sub, sub, _mm256_sub_pd);
binary!(Mul, mul, _mm256_mul_pd);
binary!(Div, div, _mm256_div_pd);
