//! The nodal forces of one evaluation (the hot loop): elastic, propulsive, gravity by
//! quadrature (optional) and the remote-unit inputs.
//!
//! The loop runs in passes over struct-of-arrays buffers so that the independent work of
//! many elements (square roots, divisions, the exponential of the `pic` law) overlaps in
//! the processor instead of forming one long dependency chain per element.

use crate::actuation::ActuatorInput;
use crate::config::{ForceModelKind, GravityModel};
use crate::dynamics::{ForceTotals, Model, TidalFrame};
use crate::math::DVec3;
use crate::propulsion::{ForceCoefficients, PIC_EXPONENT_PER_LN_R, ln1p, pow1p, scale_exponent};

/// Work space of the force evaluation, allocated once per plant.
#[derive(Debug, Clone)]
pub struct ForceBuffers {
    /// Tension of each element after the last evaluation, N.
    pub tension_n: Vec<f64>,
    /// Unit vector a → b of each element.
    unit: Vec<DVec3>,
    /// Current length of each element, m.
    length_m: Vec<f64>,
    /// Main elements: sin² of the angle between element and wind at the midpoint.
    sin2: Vec<f64>,
    /// Main elements: q at the midpoint.
    q_mid: Vec<f64>,
    /// Main elements: cosine between element and wind at the midpoint.
    cos_mid: Vec<f64>,
    /// Main elements: unit vector Sun → midpoint.
    dir_mid: Vec<DVec3>,
    /// Main elements: `pic` exponent per unit u⊥²/V at the midpoint's distance.
    exponent: Vec<f64>,
    /// Main elements: exp(argument) of the `pic` law.
    exp_arg: Vec<f64>,
    /// Work space of the mass solve.
    pub(crate) solve_work: Vec<DVec3>,
}

impl ForceBuffers {
    /// Buffers for a model.
    pub fn new(model: &Model) -> ForceBuffers {
        let (n_el, n_main_el) = (model.mesh.n_elements(), model.mesh.n_main_elements());
        ForceBuffers {
            tension_n: vec![0.0; n_el],
            unit: vec![DVec3::ZERO; n_el],
            length_m: vec![0.0; n_el],
            sin2: vec![0.0; n_main_el],
            q_mid: vec![0.0; n_main_el],
            cos_mid: vec![0.0; n_main_el],
            dir_mid: vec![DVec3::ZERO; n_main_el],
            exponent: vec![0.0; n_main_el],
            exp_arg: vec![0.0; n_main_el],
            solve_work: vec![DVec3::ZERO; model.mesh.n_nodes],
        }
    }
}

impl Model {
    /// Nodal forces, N, into `force`; element tensions into `buffers.tension_n`.
    /// Allocation-free.
    #[allow(clippy::too_many_arguments)]
    pub fn forces(
        &self,
        frame: &TidalFrame,
        pos: &[DVec3],
        vel: &[DVec3],
        wind_speed_m_s: f64,
        input: &ActuatorInput,
        force: &mut [DVec3],
        buffers: &mut ForceBuffers,
    ) -> ForceTotals {
        let mesh = &self.mesh;
        let mut totals = ForceTotals::default();
        force.fill(DVec3::ZERO);
        let charged = self.force_model.kind != ForceModelKind::None && wind_speed_m_s > 0.0;
        let law = PropulsionLaw::new(self, frame, wind_speed_m_s, input);
        // Pass 1: elastic forces of every element; on the main tethers also the geometry of
        // the force law at each element's midpoint.
        let n_main_el = mesh.n_main_elements();
        for k in 0..mesh.n_elements() {
            let el = &self.elements[k];
            let (e, len, t) = el.tension(pos, vel, self.damped);
            totals.slack_elements += u32::from(t == 0.0);
            buffers.tension_n[k] = t;
            buffers.unit[k] = e;
            buffers.length_m[k] = len;
            let (xa, xb) = (pos[el.node_a as usize], pos[el.node_b as usize]);
            force[el.node_a as usize] += t * e;
            force[el.node_b as usize] -= t * e;
            if charged && k < n_main_el {
                let xm = 0.5 * (xa + xb);
                let qm = frame.q(xm);
                let d = frame.direction(xm, qm);
                let c = d.dot(e);
                let sin2 = 1.0 - c * c;
                buffers.dir_mid[k] = d;
                let exponent =
                    law.coeff.exponent_per_u2_over_v + PIC_EXPONENT_PER_LN_R * 0.5 * ln1p(qm);
                buffers.cos_mid[k] = c;
                buffers.sin2[k] = sin2;
                buffers.q_mid[k] = qm;
                buffers.exponent[k] = exponent;
                buffers.exp_arg[k] =
                    exponent * law.u2_wind * sin2 * law.inv_voltage[self.tether_of[k] as usize];
            }
        }
        if charged {
            totals.thrust_n = self.propulsion(frame, &law, pos, input, force, buffers);
        }
        if self.gravity == GravityModel::Quadrature {
            for (k, el) in self.elements.iter().enumerate() {
                let (a, b) = (el.node_a as usize, el.node_b as usize);
                let mass_half = mesh.linear_density_kg_m[k] * el.rest_length_m;
                let (mut fa, mut fb) = (DVec3::ZERO, DVec3::ZERO);
                for &(na, nb, w) in &self.quadrature {
                    let (g, _) = frame.tidal(na * pos[a] + nb * pos[b]);
                    let f = g * (mass_half * w);
                    fa += na * f;
                    fb += nb * f;
                }
                force[a] += fa;
                force[b] += fb;
            }
            for &(i, m) in &self.point_masses {
                force[i] += m * frame.tidal(pos[i]).0;
            }
        }
        for t in 0..mesh.n_main {
            force[mesh.remote_unit(t)] += input.ru_force_n[t];
        }
        totals
    }

    /// Propulsive forces on the main tether elements (3.43), from the midpoint geometry of
    /// pass 1; returns the total, N.
    ///
    /// The force law is evaluated once per element at its midpoint, with its
    /// log-derivatives, and corrected to first order along the element: the wind direction
    /// and the distance change by ~1e-8 across an element, so the neglected second order is
    /// below round-off.
    fn propulsion(
        &self,
        frame: &TidalFrame,
        law: &PropulsionLaw,
        pos: &[DVec3],
        input: &ActuatorInput,
        force: &mut [DVec3],
        buffers: &mut ForceBuffers,
    ) -> DVec3 {
        let n_main_el = self.mesh.n_main_elements();
        let model = &self.force_model;
        let pic = model.kind == ForceModelKind::Pic;
        // Pass 2: the exponentials, independent of each other.
        if pic {
            for x in &mut buffers.exp_arg[..n_main_el] {
                *x = x.exp();
            }
        }
        // Pass 3: force law, its derivatives and the quadrature.
        let mut thrust = DVec3::ZERO;
        let (u2_wind, scale_power) = (law.u2_wind, law.scale_power);
        for k in 0..n_main_el {
            let sin2m = buffers.sin2[k];
            let tether = self.tether_of[k] as usize;
            let voltage = input.voltage_v[tether];
            if sin2m <= 1e-24 || voltage <= 0.0 {
                continue;
            }
            let qm = buffers.q_mid[k];
            let inv_sin2m = 1.0 / sin2m;
            let u2 = u2_wind * sin2m;
            let scale = law.coeff.scale * pow1p(qm, scale_power);
            // f and ∂ln f/∂sin², ∂ln f/∂q (the factor 1/(1 + q) ≈ 1 − 1e-7 left out of the
            // latter multiplies a 1e-8 correction).
            let (fm, d_sin2, d_q) = if pic {
                // ln f = ln scale + ln u² − ½ ln(exp(a u²/V) − 1).
                let ex = buffers.exp_arg[k];
                let u2_over_v = u2 * law.inv_voltage[tether];
                let arg = buffers.exponent[k] * u2_over_v;
                let em1 = if arg > 0.25 {
                    ex - 1.0
                } else {
                    exp_m1_small(arg)
                };
                let inv_em1 = 1.0 / em1;
                let ratio = 0.5 * ex * inv_em1;
                (
                    scale * u2 * inv_em1.sqrt(),
                    inv_sin2m - ratio * arg * inv_sin2m,
                    scale_power - ratio * u2_over_v * PIC_EXPONENT_PER_LN_R * 0.5,
                )
            } else {
                let f = scale * (voltage - model.wind_potential_v).max(0.0) * u2.sqrt();
                (f, 0.5 * inv_sin2m, scale_power)
            };
            let el = &self.elements[k];
            let (e, len, cm) = (buffers.unit[k], buffers.length_m[k], buffers.cos_mid[k]);
            let inv_sin_m = inv_sin2m.sqrt();
            let (fa, fb) = if self.quadrature.len() == 2 {
                // f_dl(ξ) = f (d − c e)/sin is linear in ξ along the element to round-off
                // (its curvature is of relative order (L_e/r)² ≈ 1e-16), and the 2-point
                // rule integrates N·f_dl exactly: ∫N_a f_dl = (L/2)(p_m − p'/3), ∫N_b f_dl =
                // (L/2)(p_m + p'/3), p_m and p' the value and ξ-derivative at the midpoint.
                // With x(ξ) = x_m + ξ (L/2) e and d = (û + x/R) S, S = (1 + q)^(-1/2):
                // q' = (L/R)(û + x_m/R)·e = (L/R) c_m/S, c' = (L/2)S/R − ½S²q' c_m and
                // (d − c e)' = −½ S² q' (d − c e), so p' is parallel to p_m.
                let s = frame.inv_sqrt_1p(qm);
                let r_inv = frame.inv_distance();
                let q_rate = len * r_inv * cm / s;
                let c_rate = 0.5 * len * s * r_inv - 0.5 * s * s * q_rate * cm;
                let s2_rate = -2.0 * cm * c_rate;
                let f_rate = fm * (d_sin2 * s2_rate + d_q * q_rate);
                let g = f_rate - 0.5 * fm * (s * s * q_rate + inv_sin2m * s2_rate);
                let v = (buffers.dir_mid[k] - cm * e) * (0.5 * len * inv_sin_m);
                (v * (fm - g / 3.0), v * (fm + g / 3.0))
            } else {
                // Any other rule: the force law corrected to first order at each point.
                let (xa, xb) = (pos[el.node_a as usize], pos[el.node_b as usize]);
                let half_inv_sin2m = 0.5 * inv_sin2m;
                let (mut fa, mut fb) = (DVec3::ZERO, DVec3::ZERO);
                for &(na, nb, w) in &self.quadrature {
                    let x = na * xa + nb * xb;
                    let q = frame.q(x);
                    let d = frame.direction(x, q);
                    let c = d.dot(e);
                    let ds2 = (1.0 - c * c) - sin2m;
                    let fq = fm * (1.0 + d_sin2 * ds2 + d_q * (q - qm));
                    let p = (d - c * e) * (fq * len * w * inv_sin_m * (1.0 - half_inv_sin2m * ds2));
                    fa += na * p;
                    fb += nb * p;
                }
                (fa, fb)
            };
            thrust += fa + fb;
            force[el.node_a as usize] += fa;
            force[el.node_b as usize] += fb;
        }
        thrust
    }
}

/// Per-evaluation constants of the propulsive force law.
struct PropulsionLaw {
    /// Coefficients at the reference distance.
    coeff: ForceCoefficients,
    /// Exponent of the coefficients' scale in (1 + q).
    scale_power: f64,
    /// Wind speed squared, m²/s².
    u2_wind: f64,
    /// 1/V of each tether (0 for V ≤ 0), 1/V.
    inv_voltage: [f64; esail_bus::MAX_MAIN_TETHERS],
}

impl PropulsionLaw {
    fn new(model: &Model, frame: &TidalFrame, wind_speed_m_s: f64, input: &ActuatorInput) -> Self {
        let mut inv_voltage = [0.0; esail_bus::MAX_MAIN_TETHERS];
        for (inv, &v) in inv_voltage.iter_mut().zip(&input.voltage_v) {
            *inv = if v > 0.0 { 1.0 / v } else { 0.0 };
        }
        PropulsionLaw {
            coeff: model.force_model.coefficients(frame.distance_m()),
            scale_power: scale_exponent(model.force_model.kind) / 2.0,
            u2_wind: wind_speed_m_s * wind_speed_m_s,
            inv_voltage,
        }
    }
}

/// exp(x) − 1 for the rare small arguments (kept out of line so that the compiler does not
/// evaluate it speculatively).
#[cold]
#[inline(never)]
fn exp_m1_small(x: f64) -> f64 {
    x.exp_m1()
}
