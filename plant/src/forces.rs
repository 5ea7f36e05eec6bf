//! The nodal forces of one evaluation (the hot loop): elastic, propulsive, gravity by
//! quadrature (optional) and the remote-unit inputs.
//!
//! The loop runs in three passes over per-element records (elastic forces and midpoint
//! geometry; the exponentials of the `pic` law; the force law and its quadrature) so that
//! the independent work of many elements overlaps in the processor instead of forming one
//! long dependency chain per element. Node access in the passes skips bounds checks after
//! one length assertion (element node numbers are below the node count by construction).

use crate::actuation::ActuatorInput;
use crate::config::{ForceModelKind, GravityModel};
use crate::dynamics::{ForceTotals, Model, TidalFrame};
use crate::math::DVec3;
use crate::propulsion::{ForceCoefficients, PIC_EXPONENT_PER_LN_R, ln1p, pow1p, scale_exponent};

mod lanes;
mod pair;

use lanes::{ElementOut, Lanes3, LawConstants, MainLanes};

/// Work space of the force evaluation, allocated once per plant.
#[derive(Debug, Clone)]
pub struct ForceBuffers {
    /// Tension of each element after the last evaluation, N.
    pub tension_n: Vec<f64>,
    /// Unit vector a → b of each element.
    unit: Lanes3,
    /// Current length of each element, m.
    length_m: Vec<f64>,
    /// Force-law state of each main tether element.
    main: MainLanes,
    /// Work space of the mass solve.
    pub(crate) solve_work: Vec<DVec3>,
}

impl ForceBuffers {
    /// Buffers for a model.
    pub fn new(model: &Model) -> ForceBuffers {
        let (n_el, n_main_el) = (model.mesh.n_elements(), model.mesh.n_main_elements());
        ForceBuffers {
            tension_n: vec![0.0; n_el],
            unit: Lanes3::new(n_el),
            length_m: vec![0.0; n_el],
            main: MainLanes::new(
                (model.elements[..n_main_el].iter())
                    .map(|el| (el.rest_length_m, el.axial_stiffness_n, el.damping_n_s)),
            ),
            solve_work: vec![DVec3::ZERO; model.mesh.n_nodes],
        }
    }
}

const THIRD: f64 = 1.0 / 3.0;

/// Node `i` of `v` without a bounds check.
///
/// # Safety
/// `i < v.len()`: the callers index with element node numbers, all below the node count
/// (`Mesh::new`), after asserting that the slices have the node count.
#[inline(always)]
unsafe fn node(v: &[DVec3], i: u32) -> DVec3 {
    // SAFETY: the caller guarantees i < v.len().
    unsafe { *v.get_unchecked(i as usize) }
}

/// Mutable node `i` of `v` without a bounds check (same contract as [`node`]).
#[inline(always)]
unsafe fn node_mut(v: &mut [DVec3], i: u32) -> &mut DVec3 {
    // SAFETY: the caller guarantees i < v.len().
    unsafe { v.get_unchecked_mut(i as usize) }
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
        let n_nodes = mesh.n_nodes;
        assert!(pos.len() >= n_nodes && vel.len() >= n_nodes && force.len() >= n_nodes);
        let mut totals = ForceTotals::default();
        force.fill(DVec3::ZERO);
        let charged = self.force_model.kind != ForceModelKind::None && wind_speed_m_s > 0.0;
        let law = PropulsionLaw::new(self, frame, wind_speed_m_s, input);
        let n_el = self.elements.len();
        let n_main_el = mesh.n_main_elements();
        let tension = &mut buffers.tension_n[..n_el];
        let mut geometry = GeometryOut {
            x: &mut buffers.unit.x[..n_el],
            y: &mut buffers.unit.y[..n_el],
            z: &mut buffers.unit.z[..n_el],
            length_m: &mut buffers.length_m[..n_el],
        };
        if charged && self.force_model.kind == ForceModelKind::Pic && self.quadrature.len() == 2 {
            // The common case: the main elements in lanes, elastic and propulsive forces
            // together; the auxiliary ones element by element.
            self.gather_main(&law, pos, vel, &mut buffers.main);
            for k in n_main_el..n_el {
                self.elastic_element(k, pos, vel, force, tension, &mut geometry);
            }
            let out = ElementOut {
                tension_n: &mut tension[..n_main_el],
                unit: [geometry.x, geometry.y, geometry.z],
                length_m: geometry.length_m,
            };
            let constants = law.constants();
            let main = &mut buffers.main;
            let usual = if self.damped {
                lanes::main_elements::<true>(frame, &constants, main, out, n_main_el)
            } else {
                lanes::main_elements::<false>(frame, &constants, main, out, n_main_el)
            };
            if !usual {
                self.main_elements_one_by_one(frame, &law, pos, input, buffers);
            }
            totals.thrust_n = self.add_main_forces(force, &buffers.main);
        } else {
            // Pass 1: elastic forces of every element; on the main tethers (elements
            // 0..n_main_el) also each element's midpoint and tether voltage for the force
            // law. Then the propulsion element by element.
            if charged {
                let main = &mut buffers.main;
                let [mx, my, mz] = main.mid.cut_mut(n_main_el);
                let inv_voltage = &mut main.inv_voltage[..n_main_el];
                let tether_of = &self.tether_of[..n_main_el];
                for k in 0..n_main_el {
                    let (xa, xb) = self.elastic_element(k, pos, vel, force, tension, &mut geometry);
                    let xm = 0.5 * (xa + xb);
                    (mx[k], my[k], mz[k]) = (xm.x, xm.y, xm.z);
                    inv_voltage[k] = law.inv_voltage[tether_of[k] as usize];
                }
            } else {
                for k in 0..n_main_el {
                    self.elastic_element(k, pos, vel, force, tension, &mut geometry);
                }
            }
            for k in n_main_el..n_el {
                self.elastic_element(k, pos, vel, force, tension, &mut geometry);
            }
            if charged {
                totals.thrust_n = self.propulsion(frame, &law, pos, input, force, buffers);
            }
        }
        totals.slack_elements = buffers.tension_n.iter().map(|&t| u32::from(t == 0.0)).sum();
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

    /// Elastic force of element k onto its nodes, its tension and geometry into the
    /// buffers; returns its end positions. The caller asserts that `pos`, `vel` and `force`
    /// have the node count.
    #[inline(always)]
    fn elastic_element(
        &self,
        k: usize,
        pos: &[DVec3],
        vel: &[DVec3],
        force: &mut [DVec3],
        tension: &mut [f64],
        geometry: &mut GeometryOut,
    ) -> (DVec3, DVec3) {
        let el = &self.elements[k];
        // SAFETY: node numbers are < n_nodes ≤ the slices' lengths (asserted by the caller).
        let (xa, xb) = unsafe { (node(pos, el.node_a), node(pos, el.node_b)) };
        let d = xb - xa;
        let len = d.length();
        let e = d * (1.0 / len);
        let strain = (len - el.rest_length_m) * el.inv_rest_length;
        let mut t = 0.0;
        if strain > 0.0 {
            t = el.axial_stiffness_n * strain;
            if self.damped {
                // SAFETY: as above.
                let dv = unsafe { node(vel, el.node_b) - node(vel, el.node_a) };
                t = (t + el.damping_n_s * e.dot(dv) * el.inv_rest_length).max(0.0);
            }
        }
        tension[k] = t;
        (geometry.x[k], geometry.y[k], geometry.z[k]) = (e.x, e.y, e.z);
        geometry.length_m[k] = len;
        // SAFETY: as above.
        unsafe {
            *node_mut(force, el.node_a) += t * e;
            *node_mut(force, el.node_b) -= t * e;
        }
        (xa, xb)
    }

    /// Propulsive forces on the main tether elements (3.43), from the midpoints of pass 1;
    /// returns the total, N.
    ///
    /// The force law is evaluated once per element at its midpoint, with its
    /// log-derivatives, and corrected to first order along the element: the wind direction
    /// and the distance change by ~1e-8 across an element, so the neglected second order is
    /// below round-off. The common case runs in the lanes of [`lanes`]; the rest element by
    /// element here, with the same result to the bit where both apply.
    fn propulsion(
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
        if !lanes::midpoints_near(frame, &law.constants(), unit, main, n) {
            for k in 0..n {
                midpoint_any(frame, law, unit, main, k);
            }
        }
        // The exponentials, independent of each other.
        if self.force_model.kind == ForceModelKind::Pic {
            lanes::exp_in_place(&mut main.exp[..n]);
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

    /// Span, midpoint, span rate (damped sails) and tether 1/V of every main element into
    /// the lanes. The caller asserts that `pos` and `vel` have the node count.
    fn gather_main(&self, law: &PropulsionLaw, pos: &[DVec3], vel: &[DVec3], main: &mut MainLanes) {
        let n = self.mesh.n_main_elements();
        let elements = &self.elements[..n];
        let tether_of = &self.tether_of[..n];
        let [sx, sy, sz] = main.span.cut_mut(n);
        let [mx, my, mz] = main.mid.cut_mut(n);
        let inv_voltage = &mut main.inv_voltage[..n];
        for (k, el) in elements.iter().enumerate() {
            // SAFETY: node numbers are < n_nodes ≤ pos.len() (asserted in `forces`).
            let (xa, xb) = unsafe { (node(pos, el.node_a), node(pos, el.node_b)) };
            let (d, xm) = (xb - xa, 0.5 * (xa + xb));
            (sx[k], sy[k], sz[k]) = (d.x, d.y, d.z);
            (mx[k], my[k], mz[k]) = (xm.x, xm.y, xm.z);
            inv_voltage[k] = law.inv_voltage[tether_of[k] as usize];
        }
        if self.damped {
            let [rx, ry, rz] = main.span_rate.cut_mut(n);
            for (k, el) in elements.iter().enumerate() {
                // SAFETY: as above, vel.len() ≥ n_nodes.
                let dv = unsafe { node(vel, el.node_b) - node(vel, el.node_a) };
                (rx[k], ry[k], rz[k]) = (dv.x, dv.y, dv.z);
            }
        }
    }

    /// Replace the lanes' nodal forces of the main elements outside their common case by
    /// the per-element force law (their elastic part, tension and geometry are right).
    #[cold]
    fn main_elements_one_by_one(
        &self,
        frame: &TidalFrame,
        law: &PropulsionLaw,
        pos: &[DVec3],
        input: &ActuatorInput,
        buffers: &mut ForceBuffers,
    ) {
        for k in 0..self.mesh.n_main_elements() {
            let main = &mut buffers.main;
            midpoint_any(frame, law, &buffers.unit, main, k);
            let lane_is_right = lane_applies(law, main, k);
            main.exp[k] = lanes::exp_any(main.exp[k]);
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

    /// Add the main elements' nodal forces of the lanes into `force`; returns their total
    /// propulsive force, N. The caller asserts that `force` has the node count.
    fn add_main_forces(&self, force: &mut [DVec3], main: &MainLanes) -> DVec3 {
        let n = self.mesh.n_main_elements();
        let elements = &self.elements[..n];
        let ([ax, ay, az], [bx, by, bz]) = (main.force_a.cut(n), main.force_b.cut(n));
        let [tx, ty, tz] = main.thrust.cut(n);
        let mut thrust = DVec3::ZERO;
        for (k, el) in elements.iter().enumerate() {
            thrust += DVec3::new(tx[k], ty[k], tz[k]);
            // SAFETY: node numbers are < n_nodes ≤ force.len().
            unsafe {
                *node_mut(force, el.node_a) += DVec3::new(ax[k], ay[k], az[k]);
                *node_mut(force, el.node_b) += DVec3::new(bx[k], by[k], bz[k]);
            }
        }
        thrust
    }

    /// Nodal forces (a, b), N, of the propulsion on main element k, or `None` when it has
    /// none (parallel to the wind, or its tether at V ≤ 0).
    #[inline(never)]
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
            let em1 = if arg > 0.25 {
                ex - 1.0
            } else {
                exp_m1_small(arg)
            };
            let inv = 1.0 / (sin2 * em1);
            let inv_sin2m = em1 * inv;
            let ratio = 0.5 * ex * sin2 * inv; // ½ eˣ / (eˣ − 1)
            (
                scale * u2 * inv.sqrt(),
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

/// The end of the lanes: the unit vector and length of each element.
struct GeometryOut<'a> {
    x: &'a mut [f64],
    y: &'a mut [f64],
    z: &'a mut [f64],
    length_m: &'a mut [f64],
}

/// Midpoint geometry of main element k for any distance from the reference (what
/// [`lanes::midpoints_near`] computes for the near ones).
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
/// [`lanes::main_elements`]), from its per-element midpoint state with the exponential's
/// argument not yet taken.
#[inline(always)]
fn lane_applies(law: &PropulsionLaw, main: &MainLanes, k: usize) -> bool {
    let (sin2, iv, q) = (main.sin2[k], main.inv_voltage[k], main.q[k]);
    let arg = main.exponent[k] * (law.u2_wind * sin2 * iv);
    sin2 > 1e-24 && iv > 0.0 && arg > 0.25 && q.abs() < 1e-5 && main.exp[k].abs() < 700.0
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
    /// What the lanes need of the law.
    fn constants(&self) -> LawConstants {
        LawConstants {
            exponent_per_u2_over_v: self.coeff.exponent_per_u2_over_v,
            scale: self.coeff.scale,
            scale_power: self.scale_power,
            u2_wind: self.u2_wind,
        }
    }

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
