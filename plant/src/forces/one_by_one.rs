//! The propulsive force element by element: the path for every force model and quadrature
//! rule, and for the main elements outside the lanes' common case.

use super::lanes::{Lanes3, LawConstants, MainLanes};
use super::{ForceBuffers, PropulsionLaw, THIRD, node_mut};
use crate::actuation::ActuatorInput;
use crate::config::ForceModelKind;
use crate::math::{DVec3, exp_in_range};
use crate::model::Model;
use crate::propulsion::{PIC_EXPONENT_PER_LN_R, ln1p, ln1p_series, pow1p};
use crate::tidal::{TidalFrame, inv_sqrt_1p_series};

impl Model {
    /// Propulsive forces on the main tether elements (3.43), from the midpoints of pass 1;
    /// returns the total, N.
    ///
    /// The force law is evaluated once per element at its midpoint, with its
    /// log-derivatives, and corrected to first order along the element: the wind direction
    /// and the distance change by ~1e-8 across an element, so the neglected second order is
    /// below round-off. The common case runs in the lanes of [`lanes`]; the rest element by
    /// element here, with the same result to the bit where both apply.
    pub(super) fn propulsion(
        &self,
        frame: &TidalFrame,
        law: &PropulsionLaw,
        pos: &[DVec3],
        input: &ActuatorInput,
        force: &mut [DVec3],
        buffers: &mut ForceBuffers,
    ) -> DVec3 {
        let n = self.mesh.n_main_elements();
        let (unit, main) = (&buffers.unit, &mut buffers.main);
        if !midpoints_near(frame, &law.constants(), unit, main, n) {
            for k in 0..n {
                midpoint_any(frame, law, unit, main, k);
            }
        }
        // The exponentials, independent of each other.
        if self.force_model.kind == ForceModelKind::Pic {
            exp_in_place(&mut main.exp[..n]);
        }
        let elements = &self.elements[..n];
        let mut thrust = DVec3::ZERO;
        for (k, el) in elements.iter().enumerate() {
            if let Some((fa, fb)) = self.element_propulsion(frame, law, pos, input, buffers, k) {
                thrust += fa + fb;
                // SAFETY: node numbers are < n_nodes ≤ force.len() (asserted in `forces`).
                unsafe {
                    *node_mut(force, el.node_a) += fa;
                    *node_mut(force, el.node_b) += fb;
                }
            }
        }
        thrust
    }

    /// Replace the lanes' nodal forces of the main elements outside their common case by
    /// the per-element force law (their elastic part, tension and geometry are right).
    #[cold]
    pub(super) fn main_elements_one_by_one(
        &self,
        frame: &TidalFrame,
        law: &PropulsionLaw,
        pos: &[DVec3],
        input: &ActuatorInput,
        buffers: &mut ForceBuffers,
    ) {
        for k in 0..self.mesh.n_main_elements() {
            let main = &mut buffers.main;
            let el = &self.elements[k];
            main.mid
                .set(k, 0.5 * (pos[el.node_a as usize] + pos[el.node_b as usize]));
            midpoint_any(frame, law, &buffers.unit, main, k);
            let lane_is_right = lane_applies(law, main, k);
            main.exp[k] = exp_any(main.exp[k]);
            if lane_is_right {
                continue;
            }
            let (fa, fb) = self
                .element_propulsion(frame, law, pos, input, buffers, k)
                .unwrap_or((DVec3::ZERO, DVec3::ZERO));
            let elastic = buffers.tension_n[k] * buffers.unit.get(k);
            let main = &mut buffers.main;
            main.force_a.set(k, elastic + fa);
            main.force_b.set(k, fb - elastic);
            main.thrust.set(k, fa + fb);
        }
    }

    /// Nodal forces (a, b), N, of the propulsion on main element k, or `None` when it has
    /// none (parallel to the wind, or its tether at V ≤ 0).
    #[inline(always)]
    fn element_propulsion(
        &self,
        frame: &TidalFrame,
        law: &PropulsionLaw,
        pos: &[DVec3],
        input: &ActuatorInput,
        buffers: &ForceBuffers,
        k: usize,
    ) -> Option<(DVec3, DVec3)> {
        let model = &self.force_model;
        let pic = model.kind == ForceModelKind::Pic;
        let main = &buffers.main;
        let (dir, cm, sin2, q) = (main.dir.get(k), main.cos[k], main.sin2[k], main.q[k]);
        let tether = self.tether_of[k] as usize;
        let voltage = input.voltage_v[tether];
        if sin2 <= 1e-24 || voltage <= 0.0 {
            return None;
        }
        let (u2_wind, scale_power) = (law.u2_wind, law.scale_power);
        let u2 = u2_wind * sin2;
        let scale = law.coeff.scale * pow1p(q, scale_power);
        // f/sin (what multiplies d − c e), 1/sin², and sin² ∂ln f/∂sin², ∂ln f/∂q (the
        // factor 1/(1 + q) ≈ 1 − 1e-7 left out of the latter multiplies a 1e-8
        // correction). Written with one division and one square root per element.
        let (f_over_sin, inv_sin2m, sin2_d_sin2, d_q) = if pic {
            // ln f = ln scale + ln u² − ½ ln(exp(a u²/V) − 1).
            let ex = main.exp[k];
            let u2_over_v = u2 * law.inv_voltage[tether];
            let arg = main.exponent[k] * u2_over_v;
            if !arg.is_finite() {
                // u²/V overflows (a voltage of a few 1e-300 V, which a command may carry):
                // f ∝ e^(−x/2) is 0 there, as at 0 V, and its derivatives would be inf·0.
                return None;
            }
            let (f_over_sin, inv_sin2m, ratio) = if ex == f64::INFINITY {
                // eˣ overflows (a tether at a few volts): f ∝ e^(−x/2) and ½ eˣ/(eˣ − 1)
                // = ½ to round-off, without inf/inf.
                (
                    scale * u2 * (-0.5 * arg).exp() / sin2.sqrt(),
                    1.0 / sin2,
                    0.5,
                )
            } else {
                let em1 = if arg > 0.25 {
                    ex - 1.0
                } else {
                    exp_m1_small(arg)
                };
                let inv = 1.0 / (sin2 * em1);
                // The last: ½ eˣ / (eˣ − 1).
                (scale * u2 * inv.sqrt(), em1 * inv, 0.5 * ex * sin2 * inv)
            };
            (
                f_over_sin,
                inv_sin2m,
                1.0 - ratio * arg,
                scale_power - ratio * u2_over_v * PIC_EXPONENT_PER_LN_R * 0.5,
            )
        } else {
            // f = scale (V − V_w) U sin, so f/sin needs no root.
            let inv_sin2m = 1.0 / sin2;
            let f_over_sin = scale * (voltage - model.wind_potential_v).max(0.0) * u2_wind.sqrt();
            (f_over_sin, inv_sin2m, 0.5, scale_power)
        };
        let el = &self.elements[k];
        let (e, len) = (buffers.unit.get(k), buffers.length_m[k]);
        if self.quadrature.len() == 2 {
            // f_dl(ξ) = f (d − c e)/sin is linear in ξ along the element to round-off (its
            // curvature is of relative order (L_e/r)² ≈ 1e-16), and the 2-point rule
            // integrates N·f_dl exactly: ∫N_a f_dl = (L/2)(p_m − p'/3), ∫N_b f_dl =
            // (L/2)(p_m + p'/3), p_m and p' the value and ξ-derivative at the midpoint.
            // With x(ξ) = x_m + ξ (L/2) e and d = (û + x/R) S, S = (1 + q)^(-1/2):
            // q' = (L/R)(û + x_m/R)·e = (L/R) c_m/S, c' = (L/2)S/R − ½S²q' c_m and
            // (d − c e)' = −½ S² q' (d − c e), so p' = p_m·G with
            // G = ∂ln f/∂sin² (sin²)' + ∂ln f/∂q q' − ½ (S² q' + (sin²)'/sin²).
            // As S/S⁻¹ = 1 and sin² = 1 − c_m², c' = ½ (L/R) S sin² and (sin²)' =
            // −(L/R) S c_m sin², so the last bracket vanishes and
            // G = (L/R) c_m (∂ln f/∂q S⁻¹ − S sin² ∂ln f/∂sin²).
            let (s, s_inv) = frame.sqrt_1p_pair(q);
            let g = len * frame.inv_distance() * cm * (d_q * s_inv - s * sin2_d_sin2);
            let v = (dir - cm * e) * (0.5 * len * f_over_sin);
            return Some((v * (1.0 - g * THIRD), v * (1.0 + g * THIRD)));
        }
        // Any other rule: the force law corrected to first order at each point.
        let (xa, xb) = (pos[el.node_a as usize], pos[el.node_b as usize]);
        let inv_sin_m = inv_sin2m.sqrt();
        let fm = f_over_sin / inv_sin_m;
        let half_inv_sin2m = 0.5 * inv_sin2m;
        let d_sin2 = inv_sin2m * sin2_d_sin2;
        let (mut fa, mut fb) = (DVec3::ZERO, DVec3::ZERO);
        for &(na, nb, w) in &self.quadrature {
            let x = na * xa + nb * xb;
            let q_x = frame.q(x);
            let d = frame.direction(x, q_x);
            let c = d.dot(e);
            let ds2 = (1.0 - c * c) - sin2;
            let fq = fm * (1.0 + d_sin2 * ds2 + d_q * (q_x - q));
            let p = (d - c * e) * (fq * len * w * inv_sin_m * (1.0 - half_inv_sin2m * ds2));
            fa += na * p;
            fb += nb * p;
        }
        Some((fa, fb))
    }
}

/// Midpoint geometry of main element k for any distance from the reference (what
/// [`midpoints_near`] computes for the near ones).
#[cold]
fn midpoint_any(
    frame: &TidalFrame,
    law: &PropulsionLaw,
    unit: &Lanes3,
    main: &mut MainLanes,
    k: usize,
) {
    let (xm, e) = (main.mid.get(k), unit.get(k));
    let q = frame.q(xm);
    let dir = frame.direction(xm, q);
    let cos = dir.dot(e);
    let sin2 = 1.0 - cos * cos;
    let exponent = law.coeff.exponent_per_u2_over_v + PIC_EXPONENT_PER_LN_R * 0.5 * ln1p(q);
    main.dir.set(k, dir);
    (main.cos[k], main.sin2[k], main.q[k], main.exponent[k]) = (cos, sin2, q, exponent);
    main.exp[k] = exponent * law.u2_wind * sin2 * main.inv_voltage[k];
}

/// Whether the lanes' result of main element k is right (it is in the common case of
/// [`super::lanes::main_elements`]), from its per-element midpoint state with the exponential's
/// argument not yet taken.
#[inline(always)]
fn lane_applies(law: &PropulsionLaw, main: &MainLanes, k: usize) -> bool {
    let (sin2, iv, q) = (main.sin2[k], main.inv_voltage[k], main.q[k]);
    let arg = main.exponent[k] * (law.u2_wind * sin2 * iv);
    sin2 > 1e-24 && iv > 0.0 && arg > 0.25 && q.abs() < 1e-5 && main.exp[k].abs() < 700.0
}

/// exp(x) − 1 for the rare small arguments (kept out of line so that the compiler does not
/// evaluate it speculatively).
#[cold]
#[inline(never)]
fn exp_m1_small(x: f64) -> f64 {
    x.exp_m1()
}

/// Midpoint geometry of the first `n` elements (unit vectors `unit`) with the near series;
/// returns false when some midpoint is not near (|q| ≥ 1e-5 or NaN), whose lanes are then
/// wrong.
#[inline(never)]
fn midpoints_near(
    frame: &TidalFrame,
    law: &LawConstants,
    unit: &Lanes3,
    lanes: &mut MainLanes,
    n: usize,
) -> bool {
    let [ux, uy, uz] = unit.cut(n);
    let [mx, my, mz] = lanes.mid.cut(n);
    let inv_voltage = &lanes.inv_voltage[..n];
    let [dx, dy, dz] = lanes.dir.cut_mut(n);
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

/// eˣ of every value in place: in lanes when all are in the range of [`exp_in_range`], else
/// each by [`exp_any`].
#[inline(never)]
fn exp_in_place(values: &mut [f64]) {
    if values.iter().fold(true, |all, x| all & (x.abs() < 700.0)) {
        for x in values {
            *x = exp_in_range(*x);
        }
    } else {
        for x in values {
            *x = exp_any(*x);
        }
    }
}

/// eˣ as the lanes take it: [`exp_in_range`] for |x| < 700, the library's otherwise.
fn exp_any(x: f64) -> f64 {
    if x.abs() < 700.0 {
        exp_in_range(x)
    } else {
        x.exp()
    }
}
