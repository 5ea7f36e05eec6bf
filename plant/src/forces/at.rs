//! Lane indices of the SIMD passes: pairs of lanes, and the odd last lane alone.

use super::lanes::Lanes3;
use crate::math::DVec3;
use crate::math::pair::{Mask, Pair};

/// Lanes k and k + 1 of equally long slices, or lane k alone (`ONE`, the last of an odd
/// count, computed twice in a pair).
#[derive(Clone, Copy)]
pub(super) struct At<const ONE: bool> {
    pub k: usize,
}

/// Run `$body` with `$at` standing for each pair of `$n` lanes in order (an `At<false>`),
/// then for the last lane of an odd count (an `At<true>`).
macro_rules! for_pairs {
    ($n:expr, $at:ident => $body:block) => {{
        let n = $n;
        let mut k = 0;
        while k + 1 < n {
            let $at = At::<false> { k };
            $body
            k += 2;
        }
        if k < n {
            let $at = At::<true> { k };
            $body
        }
    }};
}

impl<const ONE: bool> At<ONE> {
    /// The second lane's index.
    #[inline(always)]
    pub(super) fn k2(self) -> usize {
        if ONE { self.k } else { self.k + 1 }
    }

    /// # Safety
    /// k + 1 < v.len(), or k < v.len() when `ONE`.
    #[inline(always)]
    pub(super) unsafe fn ld(self, v: &[f64]) -> Pair {
        // SAFETY: as the caller guarantees.
        unsafe {
            if ONE {
                Pair::splat(*v.get_unchecked(self.k))
            } else {
                Pair::load(v, self.k)
            }
        }
    }

    /// # Safety
    /// As [`At::ld`].
    #[inline(always)]
    pub(super) unsafe fn ld3(self, v: &Lanes3) -> [Pair; 3] {
        // SAFETY: as the caller guarantees.
        unsafe { [self.ld(&v.x), self.ld(&v.y), self.ld(&v.z)] }
    }

    /// # Safety
    /// As [`At::ld`].
    #[inline(always)]
    pub(super) unsafe fn st(self, p: Pair, v: &mut [f64]) {
        // SAFETY: as the caller guarantees.
        unsafe {
            if ONE {
                *v.get_unchecked_mut(self.k) = p.first();
            } else {
                p.store(v, self.k);
            }
        }
    }

    /// # Safety
    /// As [`At::ld`].
    #[inline(always)]
    pub(super) unsafe fn st3(self, p: [Pair; 3], v: &mut Lanes3) {
        // SAFETY: as the caller guarantees.
        unsafe {
            self.st(p[0], &mut v.x);
            self.st(p[1], &mut v.y);
            self.st(p[2], &mut v.z);
        }
    }

    /// Entries `idx[k]` (and `idx[k + 1]`) of `v`, by coordinate.
    ///
    /// # Safety
    /// As [`At::ld`] for `idx`, and every entry of `idx` below `v.len()`.
    #[inline(always)]
    pub(super) unsafe fn gather(self, idx: &[u32], v: &[DVec3]) -> [Pair; 3] {
        // SAFETY: as the caller guarantees.
        unsafe {
            let i0 = *idx.get_unchecked(self.k) as usize;
            let i1 = *idx.get_unchecked(if ONE { self.k } else { self.k + 1 }) as usize;
            let (p, q) = (*v.get_unchecked(i0), *v.get_unchecked(i1));
            [
                Pair::from_lanes(p.x, q.x),
                Pair::from_lanes(p.y, q.y),
                Pair::from_lanes(p.z, q.z),
            ]
        }
    }

    /// Whether the mask is set in the lanes this stands for.
    #[inline(always)]
    pub(super) fn all(self, mask: Mask) -> bool {
        if ONE { mask.first() } else { mask.all() }
    }
}

pub(super) use for_pairs;
