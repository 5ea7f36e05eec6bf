//! The tidal form of the Sun's gravity relative to a reference point (physics.md
//! "Numerical precision"): [`TidalFrame`] and the series of (1 + q)^p the force code shares.
//!
//! Node positions `x_i` are relative to a reference point on a Keplerian orbit (position R).
//! Because the element mass matrix integrates a uniform field exactly, subtracting the
//! reference's own acceleration g(R) from every mass leaves only the tidal field
//! g(R + x) − g(R), which is computed in closed form without cancellation.

use crate::math::lanes::{LaneKernel, LaneMask, Lanes, dispatch};
use crate::math::{DVec3, MU_SUN_M3_S2};
use crate::simd::SimdPath;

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

    /// [`TidalFrame::tidal`] of every position into `out` (as long), m/s²: in the SIMD lanes
    /// of `path` (which the CPU supports) with the near series, each by
    /// [`TidalFrame::tidal`] if some is not near. Equal to [`TidalFrame::tidal`] bit for bit
    /// on the paths without FMA.
    pub fn tidal_into(&self, path: SimdPath, pos: &[DVec3], out: &mut [DVec3]) {
        assert_eq!(pos.len(), out.len());
        let kernel = TidalKernel {
            frame: self,
            pos,
            out,
        };
        // SAFETY: the models hold only paths the CPU supports (`SimdPath::checked`).
        let near = unsafe { dispatch(path, kernel) };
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

/// The lanes' pass of [`TidalFrame::tidal_into`]; returns whether every node is near.
struct TidalKernel<'a> {
    frame: &'a TidalFrame,
    pos: &'a [DVec3],
    out: &'a mut [DVec3],
}

impl LaneKernel for TidalKernel<'_> {
    type Output = bool;

    #[inline(always)]
    fn run<L: Lanes>(self) -> bool {
        let TidalKernel { frame, pos, out } = self;
        let inv = L::splat(frame.inv_distance);
        let [ux, uy, uz] = frame.unit.to_array().map(L::splat);
        let neg_mu_over_r3 = -frame.mu_over_r3;
        let (one, width) = (L::splat(1.0), L::WIDTH);
        let mut near = true;
        let mut k = 0;
        while k + width <= pos.len() {
            let run = &pos[k..k + width];
            let (x, y, z) = (
                L::from_fn(|i| run[i].x),
                L::from_fn(|i| run[i].y),
                L::from_fn(|i| run[i].z),
            );
            // TidalFrame::q and TidalFrame::tidal, series branch.
            let u_dot_x = uz.mul_add(z, ux.mul_add(x, uy * y));
            let x_dot_x = z.mul_add(z, x.mul_add(x, y * y));
            let q = x_dot_x.mul_add(inv, u_dot_x * 2.0) * inv;
            near &= q.abs().lt(L::splat(1e-5)).all();
            let series = q.nmul_add(L::splat(2.1875), L::splat(1.875));
            let c = q * q.mul_add(series, L::splat(-1.5));
            let (one_c, r_c) = (one + c, c * frame.distance_m);
            let [ax, ay, az] = [
                x.mul_add(one_c, ux * r_c) * neg_mu_over_r3,
                y.mul_add(one_c, uy * r_c) * neg_mu_over_r3,
                z.mul_add(one_c, uz * r_c) * neg_mu_over_r3,
            ]
            .map(L::to_array);
            for (i, o) in out[k..k + width].iter_mut().enumerate() {
                *o = DVec3::new(ax[i], ay[i], az[i]);
            }
            k += width;
        }
        for (x, o) in pos[k..].iter().zip(&mut out[k..]) {
            *o = frame.tidal(*x).0;
        }
        near
    }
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
            for path in SimdPath::supported()
                .into_iter()
                .filter(|p| p.is_bit_identical())
            {
                frame.tidal_into(path, pos, &mut out);
                for (x, g) in pos.iter().zip(&out) {
                    assert_eq!(*g, frame.tidal(*x).0, "{path} at {x} m");
                }
            }
        }
    }
}
