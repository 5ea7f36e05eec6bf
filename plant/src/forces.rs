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
use crate::propulsion::{PIC_EXPONENT_PER_LN_R, ln1p, pow1p, scale_exponent};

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
        // Pass 1: elastic forces.
        for k in 0..mesh.n_elements() {
            let (e, len, t) = self.element_tension(k, pos, vel);
            totals.slack_elements += u32::from(t == 0.0);
            buffers.tension_n[k] = t;
            buffers.unit[k] = e;
            buffers.length_m[k] = len;
            force[mesh.node_a[k] as usize] += t * e;
            force[mesh.node_b[k] as usize] -= t * e;
        }
        let kind = self.force_model.kind;
        if kind != ForceModelKind::None && wind_speed_m_s > 0.0 {
            totals.thrust_n = self.propulsion(frame, pos, wind_speed_m_s, input, force, buffers);
        }
        if self.gravity == GravityModel::Quadrature {
            for k in 0..mesh.n_elements() {
                let (a, b) = (mesh.node_a[k] as usize, mesh.node_b[k] as usize);
                let mass_half = mesh.linear_density_kg_m[k] * mesh.rest_length_m[k];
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

    /// Propulsive forces on the main tether elements (3.43); returns the total, N.
    ///
    /// The force law is evaluated once per element at its midpoint, with its
    /// log-derivatives, and corrected to first order at each Gauss point: the wind direction
    /// and the distance change by ~1e-8 across an element, so the neglected second order is
    /// below round-off.
    fn propulsion(
        &self,
        frame: &TidalFrame,
        pos: &[DVec3],
        wind_speed_m_s: f64,
        input: &ActuatorInput,
        force: &mut [DVec3],
        buffers: &mut ForceBuffers,
    ) -> DVec3 {
        let mesh = &self.mesh;
        let model = &self.force_model;
        let n_main_el = mesh.n_main_elements();
        let coeff = model.coefficients(frame.distance_m());
        let scale_power = scale_exponent(model.kind) / 2.0;
        let u2_wind = wind_speed_m_s * wind_speed_m_s;
        let mut inv_voltage = [0.0; esail_bus::MAX_MAIN_TETHERS];
        for (inv, &v) in inv_voltage.iter_mut().zip(&input.voltage_v) {
            *inv = if v > 0.0 { 1.0 / v } else { 0.0 };
        }
        let pic = model.kind == ForceModelKind::Pic;
        // Pass 2: geometry at the midpoints and the exponent of the pic law.
        for k in 0..n_main_el {
            let (a, b) = (mesh.node_a[k] as usize, mesh.node_b[k] as usize);
            let xm = 0.5 * (pos[a] + pos[b]);
            let qm = frame.q(xm);
            let d = frame.direction(xm, qm);
            let c = d.dot(buffers.unit[k]);
            buffers.dir_mid[k] = d;
            buffers.sin2[k] = 1.0 - c * c;
            buffers.q_mid[k] = qm;
            let exponent = coeff.exponent_per_u2_over_v + PIC_EXPONENT_PER_LN_R * 0.5 * ln1p(qm);
            buffers.exponent[k] = exponent;
            buffers.exp_arg[k] =
                exponent * u2_wind * buffers.sin2[k] * inv_voltage[k / mesh.per_main];
        }
        // Pass 3: the exponentials, independent of each other.
        if pic {
            for x in &mut buffers.exp_arg[..n_main_el] {
                *x = x.exp();
            }
        }
        // Pass 4: force law, its derivatives and the quadrature.
        let mut thrust = DVec3::ZERO;
        for k in 0..n_main_el {
            let sin2m = buffers.sin2[k];
            let tether = k / mesh.per_main;
            let voltage = input.voltage_v[tether];
            if sin2m <= 1e-24 || voltage <= 0.0 {
                continue;
            }
            let qm = buffers.q_mid[k];
            let inv_sin2m = 1.0 / sin2m;
            let u2 = u2_wind * sin2m;
            let scale = coeff.scale * pow1p(qm, scale_power);
            // f and ∂ln f/∂sin², ∂ln f/∂q (the factor 1/(1 + q) ≈ 1 − 1e-7 left out of the
            // latter multiplies a 1e-8 correction).
            let (fm, d_sin2, d_q) = if pic {
                // ln f = ln scale + ln u² − ½ ln(exp(a u²/V) − 1).
                let ex = buffers.exp_arg[k];
                let arg = buffers.exponent[k] * u2 * inv_voltage[tether];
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
                    scale_power - ratio * u2 * inv_voltage[tether] * PIC_EXPONENT_PER_LN_R * 0.5,
                )
            } else {
                let f = scale * (voltage - model.wind_potential_v).max(0.0) * u2.sqrt();
                (f, 0.5 * inv_sin2m, scale_power)
            };
            let (a, b) = (mesh.node_a[k] as usize, mesh.node_b[k] as usize);
            let (xa, xb, e, len) = (pos[a], pos[b], buffers.unit[k], buffers.length_m[k]);
            let inv_sin_m = inv_sin2m.sqrt();
            let (fa, fb) = if self.quadrature.len() == 2 {
                // f_dl(ξ) = f (d − c e)/sin is linear in ξ along the element to round-off
                // (its curvature is of relative order (L_e/r)² ≈ 1e-16), and the 2-point
                // rule integrates N·f_dl exactly: ∫N_a f_dl = (L/2)(p_m − p'/3), ∫N_b f_dl =
                // (L/2)(p_m + p'/3), with p_m, p' the value and ξ-derivative at the midpoint.
                let h = 0.5 * (xb - xa);
                let (dm, dd, dq) =
                    frame.direction_derivative(0.5 * (xa + xb), h, qm, buffers.dir_mid[k]);
                let cm = dm.dot(e);
                let dc = dd.dot(e);
                let ds2 = -2.0 * cm * dc;
                let vm = dm - cm * e;
                let dv = dd - dc * e;
                let df = fm * (d_sin2 * ds2 + d_q * dq);
                let pm = vm * (fm * inv_sin_m);
                let dp = (vm * df + dv * fm - vm * (0.5 * fm * inv_sin2m * ds2)) * inv_sin_m;
                let half = 0.5 * len;
                ((pm - dp / 3.0) * half, (pm + dp / 3.0) * half)
            } else {
                // Any other rule: the force law corrected to first order at each point.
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
            force[a] += fa;
            force[b] += fb;
        }
        thrust
    }
}

/// exp(x) − 1 for the rare small arguments (kept out of line so that the compiler does not
/// evaluate it speculatively).
#[cold]
#[inline(never)]
fn exp_m1_small(x: f64) -> f64 {
    x.exp_m1()
}
