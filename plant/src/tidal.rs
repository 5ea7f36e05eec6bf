//! The tidal form of the Sun's gravity relative to a reference point (physics.md
//! "Numerical precision"): [`TidalFrame`] and the series of (1 + q)^p the force code shares.
//!
//! Node positions `x_i` are relative to a reference point on a Keplerian orbit (position R).
//! Because the element mass matrix integrates a uniform field exactly, subtracting the
//! reference's own acceleration g(R) from every mass leaves only the tidal field
//! g(R + x) − g(R), which is computed in closed form without cancellation.

use crate::math::{DVec3, MU_SUN_M3_S2};

/// The reference point's heliocentric position and what every force evaluation derives from
/// it once.
#[derive(Debug, Clone, Copy)]
pub struct TidalFrame {
    /// |R|, m.
    distance_m: f64,
    /// 1 / |R|, 1/m.
    inv_distance: f64,
    /// R / |R|.
    unit: DVec3,
    /// μ / |R|³, 1/s².
    mu_over_r3: f64,
}

impl TidalFrame {
    /// The frame of a reference at heliocentric position `r_m`.
    pub fn new(r_m: DVec3) -> TidalFrame {
        let distance_m = r_m.length();
        TidalFrame {
            distance_m,
            inv_distance: 1.0 / distance_m,
            unit: r_m / distance_m,
            mu_over_r3: MU_SUN_M3_S2 / (distance_m * distance_m * distance_m),
        }
    }

    /// q = (|R + x|² − |R|²) / |R|², computed without cancellation.
    #[inline]
    pub fn q(&self, x: DVec3) -> f64 {
        let inv = self.inv_distance;
        (2.0 * self.unit.dot(x) + x.length_squared() * inv) * inv
    }

    /// Tidal acceleration g(R + x) − g(R), m/s², and q.
    #[inline]
    pub fn tidal(&self, x: DVec3) -> (DVec3, f64) {
        let q = self.q(x);
        // c = (1 + q)^(-3/2) − 1; the series is exact to round-off for |q| < 1e-5.
        let c = if q.abs() < 1e-5 {
            q * (-1.5 + q * (1.875 - q * 2.1875))
        } else {
            far_power(q, -1.5) - 1.0
        };
        let acc = -self.mu_over_r3 * (x * (1.0 + c) + self.unit * (self.distance_m * c));
        (acc, q)
    }

    /// [`TidalFrame::tidal`] of every position into `out` (as long), m/s²: two at a time
    /// in SIMD lanes with the near series, each by [`TidalFrame::tidal`] if some is not near.
    pub fn tidal_into(&self, pos: &[DVec3], out: &mut [DVec3]) {
        use crate::math::pair::Pair;
        assert_eq!(pos.len(), out.len());
        let (pairs, rest) = pos.as_chunks::<2>();
        let (out_pairs, out_rest) = out.as_chunks_mut::<2>();
        let inv = self.inv_distance;
        let (u, neg_mu_over_r3) = (self.unit, -self.mu_over_r3);
        let mut near = true;
        for ([a, b], [oa, ob]) in pairs.iter().zip(out_pairs) {
            let (x, y, z) = (
                Pair::from_lanes(a.x, b.x),
                Pair::from_lanes(a.y, b.y),
                Pair::from_lanes(a.z, b.z),
            );
            // TidalFrame::q and TidalFrame::tidal, series branch.
            let q = (2.0 * (u.x * x + u.y * y + u.z * z) + (x * x + y * y + z * z) * inv) * inv;
            near &= q.abs().lt(Pair::splat(1e-5)).all();
            let c = q * (-1.5 + q * (1.875 - q * 2.1875));
            let (one_c, r_c) = (1.0 + c, self.distance_m * c);
            let ax = neg_mu_over_r3 * (x * one_c + u.x * r_c);
            let ay = neg_mu_over_r3 * (y * one_c + u.y * r_c);
            let az = neg_mu_over_r3 * (z * one_c + u.z * r_c);
            *oa = DVec3::new(ax.first(), ay.first(), az.first());
            *ob = DVec3::new(ax.second(), ay.second(), az.second());
        }
        for (x, o) in rest.iter().zip(out_rest) {
            *o = self.tidal(*x).0;
        }
        if !near {
            for (x, o) in pos.iter().zip(out) {
                *o = self.tidal(*x).0;
            }
        }
    }

    /// Unit vector from the Sun to R + x, given q of x.
    #[inline]
    pub fn direction(&self, x: DVec3, q: f64) -> DVec3 {
        let w = self.unit + x * self.inv_distance;
        let inv_len = if q.abs() < 1e-5 {
            inv_sqrt_1p_series(q)
        } else {
            far_power(q, -0.5)
        };
        w * inv_len
    }

    /// ((1 + q)^(-1/2), (1 + q)^(1/2)), exact to round-off by their series for |q| < 1e-5.
    #[inline]
    pub fn sqrt_1p_pair(&self, q: f64) -> (f64, f64) {
        if q.abs() < 1e-5 {
            (inv_sqrt_1p_series(q), sqrt_1p_series(q))
        } else {
            (far_power(q, -0.5), far_power(q, 0.5))
        }
    }

    /// (1 + q)^(-1/2), exact to round-off by its series for |q| < 1e-5.
    #[inline]
    pub fn inv_sqrt_1p(&self, q: f64) -> f64 {
        if q.abs() < 1e-5 {
            inv_sqrt_1p_series(q)
        } else {
            far_power(q, -0.5)
        }
    }

    /// R / |R|.
    pub fn unit(&self) -> DVec3 {
        self.unit
    }

    /// 1 / |R|, 1/m.
    pub fn inv_distance(&self) -> f64 {
        self.inv_distance
    }

    /// Distance of the reference from the Sun, m.
    pub fn distance_m(&self) -> f64 {
        self.distance_m
    }
}

/// (1 + q)^(-1/2) by its series, exact to round-off for |q| < 1e-5 (the common case, shared
/// by the branchy and the batched force paths so that both round identically).
#[inline(always)]
pub(crate) fn inv_sqrt_1p_series(q: f64) -> f64 {
    1.0 + q * (-0.5 + q * 0.375)
}

/// (1 + q)^(1/2) by its series, exact to round-off for |q| < 1e-5.
#[inline(always)]
pub(crate) fn sqrt_1p_series(q: f64) -> f64 {
    1.0 + q * (0.5 - q * 0.125)
}

/// (1 + q)^p for the rare points far from the reference (|q| ≥ 1e-5). Kept out of line so
/// that the compiler does not evaluate it speculatively on the common path.
#[cold]
#[inline(never)]
pub(crate) fn far_power(q: f64, p: f64) -> f64 {
    (1.0 + q).powf(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tidal_into_equals_the_tidal_field_node_by_node() {
        let frame = TidalFrame::new(DVec3::new(1.4e11, 3e10, -2e9));
        let near: Vec<DVec3> = (0..7)
            .map(|i| DVec3::new(1e4 * i as f64, -3e3 + 500.0 * i as f64, 20.0 * i as f64))
            .collect();
        let mut far = near.clone();
        far[4] = DVec3::new(2e7, 1e6, 0.0);
        for pos in [&near[..], &near[..6], &far[..]] {
            let mut out = vec![DVec3::ZERO; pos.len()];
            frame.tidal_into(pos, &mut out);
            for (x, g) in pos.iter().zip(&out) {
                assert_eq!(*g, frame.tidal(*x).0, "at {x} m");
            }
        }
    }
}
