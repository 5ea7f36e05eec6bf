//! Two f64 lanes in one SSE2 register, the lanes of the SSE2 path of [`super::lanes`]
//! (part of the x86-64 baseline, so present on every processor this target runs on). Every
//! operation is the IEEE operation of each lane, `mul_add` included (rounded twice), so a
//! kernel in pairs rounds exactly as on scalars.

use super::lanes::{LaneMask, Lanes};
use std::arch::x86_64::*;

/// An SSE2 intrinsic call. SAFETY: SSE2 is part of the x86-64 baseline, so the instructions
/// exist on every processor this target runs on.
macro_rules! sse2 {
    ($e:expr) => {
        unsafe { $e }
    };
}

/// Two f64 lanes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pair(__m128d);

/// A comparison result per lane of a [`Pair`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct PairMask(__m128d);

impl LaneMask for PairMask {
    #[inline(always)]
    fn and(self, other: PairMask) -> PairMask {
        sse2!(PairMask(_mm_and_pd(self.0, other.0)))
    }
    #[inline(always)]
    fn all(self) -> bool {
        sse2!(_mm_movemask_pd(self.0) == 0b11)
    }
}

impl Lanes for Pair {
    const WIDTH: usize = 2;
    type Mask = PairMask;

    #[inline(always)]
    fn splat(x: f64) -> Pair {
        sse2!(Pair(_mm_set1_pd(x)))
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Pair {
        let (a, b) = (f(0), f(1));
        sse2!(Pair(_mm_set_pd(b, a)))
    }
    #[inline(always)]
    unsafe fn load(v: &[f64], k: usize) -> Pair {
        // SAFETY: the caller guarantees two elements at k; the load is unaligned.
        Pair(unsafe { _mm_loadu_pd(v.as_ptr().add(k)) })
    }
    #[inline(always)]
    unsafe fn store(self, v: &mut [f64], k: usize) {
        // SAFETY: the caller guarantees two elements at k; the store is unaligned.
        unsafe { _mm_storeu_pd(v.as_mut_ptr().add(k), self.0) }
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        let mut out = [0.0; 4];
        // SAFETY: four elements.
        unsafe { self.store(&mut out, 0) };
        out
    }
    #[inline(always)]
    fn sqrt(self) -> Pair {
        sse2!(Pair(_mm_sqrt_pd(self.0)))
    }
    #[inline(always)]
    fn and(self, mask: PairMask) -> Pair {
        sse2!(Pair(_mm_and_pd(self.0, mask.0)))
    }
    #[inline(always)]
    fn max_zero(self) -> Pair {
        // maxpd returns its second operand when either is NaN or both are zeros.
        sse2!(Pair(_mm_max_pd(self.0, _mm_setzero_pd())))
    }
    #[inline(always)]
    fn abs(self) -> Pair {
        sse2!(Pair(_mm_andnot_pd(_mm_set1_pd(-0.0), self.0)))
    }
    #[inline(always)]
    fn gt(self, other: Pair) -> PairMask {
        sse2!(PairMask(_mm_cmpgt_pd(self.0, other.0)))
    }
    #[inline(always)]
    fn lt(self, other: Pair) -> PairMask {
        sse2!(PairMask(_mm_cmplt_pd(self.0, other.0)))
    }
    #[inline(always)]
    fn bits_add_shl52(self, add: u64) -> Pair {
        let bits = sse2!(_mm_add_epi64(
            _mm_castpd_si128(self.0),
            _mm_set1_epi64x(add as i64)
        ));
        sse2!(Pair(_mm_castsi128_pd(_mm_slli_epi64::<52>(bits))))
    }
    #[inline(always)]
    fn mul_add(self, b: Pair, c: Pair) -> Pair {
        self * b + c
    }
    #[inline(always)]
    fn nmul_add(self, b: Pair, c: Pair) -> Pair {
        c - self * b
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

        impl std::ops::$trait<f64> for Pair {
            type Output = Pair;
            #[inline(always)]
            fn $method(self, rhs: f64) -> Pair {
                std::ops::$trait::$method(self, Pair::splat(rhs))
            }
        }
    };
}
binary!(Add, add, _mm_add_pd);
binary!(Sub, sub, _mm_sub_pd);
binary!(Mul, mul, _mm_mul_pd);
binary!(Div, div, _mm_div_pd);
