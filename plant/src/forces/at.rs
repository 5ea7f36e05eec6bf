//! Lane indices of the SIMD passes: runs of `L::WIDTH` lanes, then the last, shorter run
//! with its missing lanes filled by copies of its last lane (so that a test of "every lane"
//! is a test of the real ones, and the copies compute harmless values that are not stored).

use super::lanes::Lanes3;
use crate::math::DVec3;
use crate::math::lanes::{LaneMask, Lanes};
use std::marker::PhantomData;

/// Lanes `k..k + L::WIDTH` of equally long slices (`FULL`), or the `valid` lanes from k of
/// the last run.
#[derive(Clone, Copy)]
pub(super) struct At<L, const FULL: bool> {
    pub k: usize,
    valid: usize,
    lanes: PhantomData<L>,
}

/// Run `$body` with `$at` standing for each full run of `$L`'s width in `$n` lanes in order
/// (an `At<$L, true>`), then for the shorter last run (an `At<$L, false>`).
macro_rules! for_lanes {
    ($L:ty, $n:expr, $at:ident => $body:block) => {{
        let n = $n;
        let width = <$L as crate::math::lanes::Lanes>::WIDTH;
        let mut k = 0;
        while k + width <= n {
            let $at = At::<$L, true>::full(k);
            $body
            k += width;
        }
        if k < n {
            let $at = At::<$L, false>::last(k, n - k);
            $body
        }
    }};
}

impl<L: Lanes> At<L, true> {
    #[inline(always)]
    pub(super) fn full(k: usize) -> Self {
        At {
            k,
            valid: L::WIDTH,
            lanes: PhantomData,
        }
    }
}

impl<L: Lanes> At<L, false> {
    /// The last run: lanes k..k + valid, 0 < valid < L::WIDTH.
    #[inline(always)]
    pub(super) fn last(k: usize, valid: usize) -> Self {
        At {
            k,
            valid,
            lanes: PhantomData,
        }
    }
}

impl<L: Lanes, const FULL: bool> At<L, FULL> {
    /// Index of lane i (the last valid lane for the filled ones).
    #[inline(always)]
    fn index(self, i: usize) -> usize {
        if FULL {
            self.k + i
        } else {
            self.k + i.min(self.valid - 1)
        }
    }

    /// Lane i is `f(index of lane i)`.
    #[inline(always)]
    pub(super) fn map(self, mut f: impl FnMut(usize) -> f64) -> L {
        L::from_fn(|i| f(self.index(i)))
    }

    /// # Safety
    /// k + L::WIDTH ≤ v.len(), or k + valid ≤ v.len() for the last run.
    #[inline(always)]
    pub(super) unsafe fn ld(self, v: &[f64]) -> L {
        // SAFETY: as the caller guarantees.
        unsafe {
            if FULL {
                L::load(v, self.k)
            } else {
                self.map(|j| *v.get_unchecked(j))
            }
        }
    }

    /// # Safety
    /// As [`At::ld`].
    #[inline(always)]
    pub(super) unsafe fn ld3(self, v: &Lanes3) -> [L; 3] {
        // SAFETY: as the caller guarantees.
        unsafe { [self.ld(&v.x), self.ld(&v.y), self.ld(&v.z)] }
    }

    /// # Safety
    /// As [`At::ld`].
    #[inline(always)]
    pub(super) unsafe fn st(self, p: L, v: &mut [f64]) {
        // SAFETY: as the caller guarantees.
        unsafe {
            if FULL {
                p.store(v, self.k);
            } else {
                // Lane by lane (at most three), not a call to memcpy.
                let lanes = p.to_array();
                for (i, &x) in lanes.iter().enumerate().take(3) {
                    if i < self.valid {
                        *v.get_unchecked_mut(self.k + i) = x;
                    }
                }
            }
        }
    }

    /// # Safety
    /// As [`At::ld`].
    #[inline(always)]
    pub(super) unsafe fn st3(self, p: [L; 3], v: &mut Lanes3) {
        // SAFETY: as the caller guarantees.
        unsafe {
            self.st(p[0], &mut v.x);
            self.st(p[1], &mut v.y);
            self.st(p[2], &mut v.z);
        }
    }

    /// Entries `idx[k + i]` of `v`, by coordinate.
    ///
    /// # Safety
    /// As [`At::ld`] for `idx`, and every entry of `idx` below `v.len()`.
    #[inline(always)]
    pub(super) unsafe fn gather(self, idx: &[u32], v: &[DVec3]) -> [L; 3] {
        // SAFETY: as the caller guarantees.
        let point = |j: usize| unsafe { *v.get_unchecked(*idx.get_unchecked(j) as usize) };
        let mut points = [DVec3::ZERO; 4];
        for (i, p) in points.iter_mut().enumerate().take(L::WIDTH) {
            *p = point(self.index(i));
        }
        [
            L::from_fn(|i| points[i].x),
            L::from_fn(|i| points[i].y),
            L::from_fn(|i| points[i].z),
        ]
    }

    /// Whether the mask is set in every lane (the filled ones copy a real one).
    #[inline(always)]
    pub(super) fn all(self, mask: L::Mask) -> bool {
        mask.all()
    }
}

pub(super) use for_lanes;
