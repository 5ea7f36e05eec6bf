//! The propulsive force of the main tether elements in structure-of-arrays form: plain loops
//! over f64 lanes without branches, which the compiler turns into two-wide SIMD on the
//! default x86-64 target (SSE2), for the common case of every evaluation: all midpoints near
//! the reference (|q| < 1e-5, the series of [`crate::dynamics`] and [`crate::propulsion`]
//! apply) and, for `pic`, arguments of the exponential above 0.25.
//!
//! Each loop writes the same expressions in the same order as the per-element code of
//! [`super`], so both round identically; an element outside the common case is recomputed
//! there (the loops report whether any is).

use crate::dynamics::{TidalFrame, inv_sqrt_1p_series, sqrt_1p_series};
use crate::math::{DVec3, exp_in_range};
use crate::propulsion::{PIC_EXPONENT_PER_LN_R, ln1p_series, pow1p_series};

/// Three coordinates of one vector per element.
#[derive(Debug, Clone, Default)]
pub(super) struct Lanes3 {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub z: Vec<f64>,
}

impl Lanes3 {
    pub fn new(n: usize) -> Lanes3 {
        Lanes3 {
            x: vec![0.0; n],
            y: vec![0.0; n],
            z: vec![0.0; n],
        }
    }

    #[inline(always)]
    pub fn get(&self, k: usize) -> DVec3 {
        DVec3::new(self.x[k], self.y[k], self.z[k])
    }

    #[inline(always)]
    pub fn set(&mut self, k: usize, v: DVec3) {
        (self.x[k], self.y[k], self.z[k]) = (v.x, v.y, v.z);
    }

    /// The three coordinate slices cut to `n`.
    #[inline(always)]
    fn cut(&self, n: usize) -> (&[f64], &[f64], &[f64]) {
        (&self.x[..n], &self.y[..n], &self.z[..n])
    }

    /// The three coordinate slices cut to `n`, mutable.
    #[inline(always)]
    fn cut_mut(&mut self, n: usize) -> (&mut [f64], &mut [f64], &mut [f64]) {
        (&mut self.x[..n], &mut self.y[..n], &mut self.z[..n])
    }
}

/// Force-law state of every main tether element, one lane per element.
#[derive(Debug, Clone, Default)]
pub(super) struct MainLanes {
    /// Midpoint x_m relative to the reference, m.
    pub mid: Lanes3,
    /// 1/V of the element's tether (0 for V ≤ 0), 1/V.
    pub inv_voltage: Vec<f64>,
    /// Unit vector Sun → midpoint.
    pub dir: Lanes3,
    /// Cosine between the element and the wind.
    pub cos: Vec<f64>,
    /// 1 − cos².
    pub sin2: Vec<f64>,
    /// q of the midpoint.
    pub q: Vec<f64>,
    /// `pic` exponent per unit u⊥²/V at the midpoint's distance.
    pub exponent: Vec<f64>,
    /// The `pic` law's exponential (its argument until it is taken).
    pub exp: Vec<f64>,
    /// Force onto node a, N.
    pub force_a: Lanes3,
    /// Force onto node b, N.
    pub force_b: Lanes3,
}

impl MainLanes {
    pub fn new(n: usize) -> MainLanes {
        MainLanes {
            mid: Lanes3::new(n),
            inv_voltage: vec![0.0; n],
            dir: Lanes3::new(n),
            cos: vec![0.0; n],
            sin2: vec![0.0; n],
            q: vec![0.0; n],
            exponent: vec![0.0; n],
            exp: vec![0.0; n],
            force_a: Lanes3::new(n),
            force_b: Lanes3::new(n),
        }
    }
}

/// The constants the lanes need of one evaluation.
pub(super) struct LawConstants {
    /// `pic` exponent per unit u⊥²/V at the reference distance.
    pub exponent_per_u2_over_v: f64,
    /// Scale of the force law at the reference distance.
    pub scale: f64,
    /// Exponent of the scale in (1 + q), over 2.
    pub scale_power: f64,
    /// Wind speed squared, m²/s².
    pub u2_wind: f64,
}

/// Midpoint geometry of the first `n` elements (unit vectors `unit`) with the near series;
/// returns false when some midpoint is not near (|q| ≥ 1e-5 or NaN), whose lanes are then
/// wrong.
#[inline(never)]
pub(super) fn midpoints_near(
    frame: &TidalFrame,
    law: &LawConstants,
    unit: &Lanes3,
    lanes: &mut MainLanes,
    n: usize,
) -> bool {
    let (ux, uy, uz) = unit.cut(n);
    let (mx, my, mz) = lanes.mid.cut(n);
    let inv_voltage = &lanes.inv_voltage[..n];
    let (dx, dy, dz) = lanes.dir.cut_mut(n);
    let (cos, sin2, q, exponent, exp) = (
        &mut lanes.cos[..n],
        &mut lanes.sin2[..n],
        &mut lanes.q[..n],
        &mut lanes.exponent[..n],
        &mut lanes.exp[..n],
    );
    let r = frame.unit();
    let inv = frame.inv_distance();
    let mut near = true;
    for k in 0..n {
        let (x, y, z) = (mx[k], my[k], mz[k]);
        // TidalFrame::q and TidalFrame::direction.
        let qk = (2.0 * (r.x * x + r.y * y + r.z * z) + (x * x + y * y + z * z) * inv) * inv;
        near &= qk.abs() < 1e-5;
        let s = inv_sqrt_1p_series(qk);
        let (wx, wy, wz) = (
            (r.x + x * inv) * s,
            (r.y + y * inv) * s,
            (r.z + z * inv) * s,
        );
        let c = wx * ux[k] + wy * uy[k] + wz * uz[k];
        let s2 = 1.0 - c * c;
        let ex = law.exponent_per_u2_over_v + PIC_EXPONENT_PER_LN_R * 0.5 * ln1p_series(qk);
        (dx[k], dy[k], dz[k]) = (wx, wy, wz);
        (cos[k], sin2[k], q[k], exponent[k]) = (c, s2, qk, ex);
        exp[k] = ex * law.u2_wind * s2 * inv_voltage[k];
    }
    near
}

/// Nodal forces of the `pic` law under the 2-point rule into `force_a`/`force_b` for the
/// first `n` elements (unit vectors `unit`, lengths `length_m`), from the midpoint lanes with
/// the exponential taken; returns false when some element is outside the common case
/// (slack-free: sin² ≤ 1e-24, V ≤ 0, exponential argument ≤ 0.25, or not near), whose lanes
/// are then wrong.
#[inline(never)]
pub(super) fn pic_two_point(
    frame: &TidalFrame,
    law: &LawConstants,
    unit: &Lanes3,
    length_m: &[f64],
    lanes: &mut MainLanes,
    n: usize,
) -> bool {
    let (ux, uy, uz) = unit.cut(n);
    let length_m = &length_m[..n];
    let (dx, dy, dz) = lanes.dir.cut(n);
    let (cos, sin2, q, exponent, exp, inv_voltage) = (
        &lanes.cos[..n],
        &lanes.sin2[..n],
        &lanes.q[..n],
        &lanes.exponent[..n],
        &lanes.exp[..n],
        &lanes.inv_voltage[..n],
    );
    let (ax, ay, az) = lanes.force_a.cut_mut(n);
    let (bx, by, bz) = lanes.force_b.cut_mut(n);
    let r_inv = frame.inv_distance();
    let (u2_wind, scale_power) = (law.u2_wind, law.scale_power);
    let mut usual = true;
    for k in 0..n {
        let (s2, qk, ex, iv) = (sin2[k], q[k], exp[k], inv_voltage[k]);
        // The per-element code of `super` (pic, two_point), branch for branch.
        let u2 = u2_wind * s2;
        let scale = law.scale * pow1p_series(qk, scale_power);
        let u2_over_v = u2 * iv;
        let arg = exponent[k] * u2_over_v;
        usual &= (s2 > 1e-24) & (iv > 0.0) & (arg > 0.25) & (qk.abs() < 1e-5);
        let em1 = ex - 1.0;
        let inv = 1.0 / (s2 * em1);
        let ratio = 0.5 * ex * s2 * inv;
        let f_over_sin = scale * u2 * inv.sqrt();
        let sin2_d_sin2 = 1.0 - ratio * arg;
        let d_q = scale_power - ratio * u2_over_v * PIC_EXPONENT_PER_LN_R * 0.5;
        let (len, cm) = (length_m[k], cos[k]);
        let (s, s_inv) = (inv_sqrt_1p_series(qk), sqrt_1p_series(qk));
        let g = len * r_inv * cm * (d_q * s_inv - s * sin2_d_sin2);
        let h = 0.5 * len * f_over_sin;
        let (vx, vy, vz) = (
            (dx[k] - cm * ux[k]) * h,
            (dy[k] - cm * uy[k]) * h,
            (dz[k] - cm * uz[k]) * h,
        );
        let (wa, wb) = (1.0 - g * super::THIRD, 1.0 + g * super::THIRD);
        (ax[k], ay[k], az[k]) = (vx * wa, vy * wa, vz * wa);
        (bx[k], by[k], bz[k]) = (vx * wb, vy * wb, vz * wb);
    }
    usual
}

/// eˣ of every value in place: in lanes when all are in the range of [`exp_in_range`], else
/// by the library.
#[inline(never)]
pub(super) fn exp_in_place(values: &mut [f64]) {
    if values.iter().fold(true, |all, x| all & (x.abs() < 700.0)) {
        for x in values {
            *x = exp_in_range(*x);
        }
    } else {
        for x in values {
            *x = x.exp();
        }
    }
}
