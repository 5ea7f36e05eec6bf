//! f64 lanes of any width, for the hot kernels written once and compiled per SIMD path
//! ([`crate::simd::SimdPath`]): plain `f64` (one lane, the portable path), SSE2 pairs
//! ([`super::pair`]), AVX2 quadruples with or without FMA ([`super::quad`]).
//!
//! Every operation but [`Lanes::mul_add`]/[`Lanes::nmul_add`] is the IEEE operation of each
//! lane, so a kernel computes the same bits in every width. Those two are `a·b + c` and
//! `c − a·b` rounded twice on every path except AVX2+FMA, where they are fused (rounded
//! once): the kernels write them where the unfused form is exactly the expression they had
//! before, so the paths without FMA keep the golden digests.
//!
//! [`dispatch`] runs a [`LaneKernel`] in the lanes of a path, the AVX2 ones inside functions
//! compiled with `#[target_feature]`, so that the kernel's body is compiled for them.

use crate::simd::SimdPath;
use std::ops::{Add, Div, Mul, Sub};

/// A comparison result per lane.
pub(crate) trait LaneMask: Copy {
    /// Set where both are set.
    fn and(self, other: Self) -> Self;
    /// Whether it is set in every lane.
    fn all(self) -> bool;
}

/// `WIDTH` f64 lanes.
pub(crate) trait Lanes:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// Number of lanes, 1 to 4.
    const WIDTH: usize;
    /// Comparison results.
    type Mask: LaneMask;

    /// Every lane `x`.
    fn splat(x: f64) -> Self;
    /// Lane i is `f(i)`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// Lanes `k..k + WIDTH` of `v`.
    ///
    /// # Safety
    /// `k + WIDTH <= v.len()`.
    unsafe fn load(v: &[f64], k: usize) -> Self;
    /// Store into lanes `k..k + WIDTH` of `v`.
    ///
    /// # Safety
    /// `k + WIDTH <= v.len()`.
    unsafe fn store(self, v: &mut [f64], k: usize);
    /// The lanes, then zeros up to 4.
    fn to_array(self) -> [f64; 4];
    /// Square root per lane.
    fn sqrt(self) -> Self;
    /// Each lane if `mask` is set in it, else +0.
    fn and(self, mask: Self::Mask) -> Self;
    /// max(x, 0) per lane as SSE2's `maxpd(x, 0)`: x if x > 0, else +0 (NaN and −0 too).
    fn max_zero(self) -> Self;
    /// |x| per lane.
    fn abs(self) -> Self;
    /// self > other per lane.
    fn gt(self, other: Self) -> Self::Mask;
    /// self < other per lane.
    fn lt(self, other: Self) -> Self::Mask;
    /// `f64::to_bits` of each lane, added to `add` as a wrapping u64, shifted left by 52
    /// and back to f64 bits (2^k from the integer k in the low bits).
    fn bits_add_shl52(self, add: u64) -> Self;
    /// self·b + c: rounded twice, fused on the AVX2+FMA path.
    fn mul_add(self, b: Self, c: Self) -> Self;
    /// c − self·b: rounded twice, fused on the AVX2+FMA path.
    fn nmul_add(self, b: Self, c: Self) -> Self;
}

impl LaneMask for bool {
    #[inline(always)]
    fn and(self, other: bool) -> bool {
        self & other
    }
    #[inline(always)]
    fn all(self) -> bool {
        self
    }
}

/// One lane: the portable path, plain scalar arithmetic.
impl Lanes for f64 {
    const WIDTH: usize = 1;
    type Mask = bool;

    #[inline(always)]
    fn splat(x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> f64 {
        f(0)
    }
    #[inline(always)]
    unsafe fn load(v: &[f64], k: usize) -> f64 {
        // SAFETY: the caller guarantees k < v.len().
        unsafe { *v.get_unchecked(k) }
    }
    #[inline(always)]
    unsafe fn store(self, v: &mut [f64], k: usize) {
        // SAFETY: the caller guarantees k < v.len().
        unsafe { *v.get_unchecked_mut(k) = self }
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        [self, 0.0, 0.0, 0.0]
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn and(self, mask: bool) -> f64 {
        if mask { self } else { 0.0 }
    }
    #[inline(always)]
    fn max_zero(self) -> f64 {
        if self > 0.0 { self } else { 0.0 }
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn gt(self, other: f64) -> bool {
        self > other
    }
    #[inline(always)]
    fn lt(self, other: f64) -> bool {
        self < other
    }
    #[inline(always)]
    fn bits_add_shl52(self, add: u64) -> f64 {
        f64::from_bits(self.to_bits().wrapping_add(add) << 52)
    }
    #[inline(always)]
    fn mul_add(self, b: f64, c: f64) -> f64 {
        // Not f64::mul_add, which is fused.
        self * b + c
    }
    #[inline(always)]
    fn nmul_add(self, b: f64, c: f64) -> f64 {
        c - self * b
    }
}

/// A kernel written once over [`Lanes`] (its arguments in `self`).
pub(crate) trait LaneKernel {
    /// What the kernel returns.
    type Output;
    /// Run the kernel in lanes `L`. Implementations are `#[inline(always)]`, so that the
    /// body is compiled inside [`dispatch`]'s per-path functions with their target features.
    fn run<L: Lanes>(self) -> Self::Output;
}

/// Run `kernel` in the lanes of `path`.
///
/// # Safety
/// The CPU has the instructions of `path` ([`SimdPath::is_supported`]; the models check it
/// when the path is chosen).
#[inline]
pub(crate) unsafe fn dispatch<K: LaneKernel>(path: SimdPath, kernel: K) -> K::Output {
    match path {
        SimdPath::Portable => kernel.run::<f64>(),
        #[cfg(target_arch = "x86_64")]
        SimdPath::Sse2 => kernel.run::<super::pair::Pair>(),
        #[cfg(target_arch = "x86_64")]
        // SAFETY: the caller guarantees AVX2.
        SimdPath::Avx2 => unsafe { x86::run_avx2(kernel) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: the caller guarantees AVX2 and FMA.
        SimdPath::Avx2Fma => unsafe { x86::run_avx2_fma(kernel) },
        #[cfg(not(target_arch = "x86_64"))]
        _ => unreachable!("SimdPath::is_supported admits only the portable path here"),
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::LaneKernel;
    use crate::math::quad::Quad;

    /// The kernel compiled for AVX2 (four lanes, no fused operations).
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn run_avx2<K: LaneKernel>(kernel: K) -> K::Output {
        kernel.run::<Quad<false>>()
    }

    /// The kernel compiled for AVX2 and FMA (four lanes, `mul_add` fused).
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn run_avx2_fma<K: LaneKernel>(kernel: K) -> K::Output {
        kernel.run::<Quad<true>>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every operation of [`Lanes`] on lanes a, b, c; each result as four lanes.
    struct Operations {
        a: [f64; 4],
        b: [f64; 4],
        c: [f64; 4],
    }

    /// The results' index of `mul_add` and `nmul_add` (the fused ones on `avx2-fma`).
    const FUSED: [usize; 2] = [14, 15];

    impl LaneKernel for Operations {
        type Output = (Vec<[f64; 4]>, bool);

        #[inline(always)]
        fn run<L: Lanes>(self) -> (Vec<[f64; 4]>, bool) {
            let (a, b, c) = (
                L::from_fn(|i| self.a[i]),
                L::from_fn(|i| self.b[i]),
                L::from_fn(|i| self.c[i]),
            );
            let mut stored = [f64::NAN; 5];
            // SAFETY: WIDTH ≤ 4 lanes from index 1 of five.
            let loaded = unsafe {
                a.store(&mut stored, 1);
                L::load(&stored, 1)
            };
            let results = [
                a + b,
                a - b,
                a * b,
                a / b,
                a + 2.5,
                a - 2.5,
                a * 0.1,
                a / 3.0,
                a.sqrt(),
                a.max_zero(),
                a.abs(),
                a.and(a.gt(b)),
                a.and(a.lt(b).and(b.gt(c))),
                a.bits_add_shl52(1023),
                a.mul_add(b, c),
                a.nmul_add(b, c),
                L::splat(self.a[0]),
                loaded,
            ];
            (results.map(L::to_array).to_vec(), a.gt(b).all())
        }
    }

    /// Equal bits, or both NaN.
    fn same(x: f64, y: f64) -> bool {
        x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan())
    }

    #[test]
    fn every_path_computes_each_lane_as_the_portable_one() {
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
            1.0 + f64::EPSILON,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            6_755_399_441_055_744.5,
        ];
        let m = values.len();
        let mut checked = 0;
        for path in SimdPath::supported() {
            for i in 0..m {
                for j in 0..m {
                    let lanes = |f: &dyn Fn(usize) -> usize| [0, 1, 2, 3].map(|l| values[f(l) % m]);
                    let operands = Operations {
                        a: lanes(&|l| i + l),
                        b: lanes(&|l| j + 3 * l),
                        c: lanes(&|l| i + j + 5 * l),
                    };
                    let (a, b, c) = (operands.a, operands.b, operands.c);
                    // SAFETY: `path` is supported.
                    let (got, all_gt) = unsafe { dispatch(path, operands) };
                    let width =
                        [1, 2, 4, 4][SimdPath::ALL.iter().position(|&p| p == path).unwrap()];
                    for lane in 0..width {
                        let one = Operations {
                            a: [a[lane]; 4],
                            b: [b[lane]; 4],
                            c: [c[lane]; 4],
                        };
                        // SAFETY: the portable path runs everywhere.
                        let (mut want, _) = unsafe { dispatch(SimdPath::Portable, one) };
                        want[16][0] = a[0];
                        if !path.is_bit_identical() {
                            want[FUSED[0]][0] = a[lane].mul_add(b[lane], c[lane]);
                            want[FUSED[1]][0] = (-a[lane]).mul_add(b[lane], c[lane]);
                        }
                        for (k, (g, w)) in got.iter().zip(&want).enumerate() {
                            assert!(
                                same(g[lane], w[0]),
                                "{path}: operation {k}, lane {lane} of a {a:?}, b {b:?}, c {c:?}: \
                                 {} against {}",
                                g[lane],
                                w[0]
                            );
                        }
                        checked += 1;
                    }
                    let want_all = (0..width).all(|l| a[l] > b[l]);
                    assert_eq!(all_gt, want_all, "{path}: all(a > b) of {a:?}, {b:?}");
                }
            }
        }
        assert!(checked >= m * m, "{checked} lanes checked");
    }
}
