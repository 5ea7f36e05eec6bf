//! The nodal forces of one evaluation (the hot loop): elastic, propulsive, gravity by
//! quadrature (optional) and the remote-unit inputs.
//!
//! With the `pic` law under the 2-point rule (the default), the main tether elements run in
//! SIMD lanes (`lanes`, of the model's [`crate::simd::SimdPath`]): elastic force, midpoint geometry, exponentials and force
//! law in separate passes over all elements, so that the independent work of many elements
//! overlaps in the processor instead of forming one long dependency chain per element, then
//! one addition of each element's nodal forces. The rest (auxiliary elements, other laws
//! and rules, and the rare main elements outside the lanes' common case) runs element by
//! element (`one_by_one`), with the same expressions. Node access skips bounds checks
//! after one length assertion (element node numbers are below the node count by
//! construction).

use crate::actuation::ActuatorInput;
use crate::config::{ForceModelKind, GravityModel};
use crate::math::DVec3;
use crate::model::Model;
use crate::propulsion::{ForceCoefficients, scale_exponent};
use crate::tidal::TidalFrame;

mod at;
mod elastic;
mod lanes;
mod one_by_one;

use elastic::ElasticLanes;
use lanes::{ElementOut, Lanes3, LawConstants, MainLanes};

/// What one force evaluation also reports.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ForceTotals {
    /// Total propulsive force, N.
    pub thrust_n: DVec3,
    /// Number of slack elements.
    pub slack_elements: u32,
}

/// Work space of the force evaluation, allocated once per plant.
#[derive(Debug, Clone)]
pub struct ForceBuffers {
    /// Tension of each element after the last evaluation, N.
    pub tension_n: Vec<f64>,
    /// Unit vector a → b of each element (written for the main elements when charged).
    unit: Lanes3,
    /// Current length of each element, m (as `unit`).
    length_m: Vec<f64>,
    /// Force-law state of each main tether element.
    main: MainLanes,
    /// Elastic lanes of the auxiliary elements.
    aux_elastic: ElasticLanes,
    /// Elastic lanes of every element.
    all_elastic: ElasticLanes,
    /// Work space of the mass solve.
    pub(crate) solve_work: Vec<crate::sparse::WorkNode>,
    /// Nodal tidal acceleration, m/s².
    pub(crate) tidal_m_s2: Vec<DVec3>,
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
                &model.elements[..n_main_el],
                &model.tether_of,
                model.mesh.n_nodes,
            ),
            aux_elastic: ElasticLanes::new(&model.elements[n_main_el..], model.mesh.n_nodes),
            all_elastic: ElasticLanes::new(&model.elements, model.mesh.n_nodes),
            solve_work: vec![crate::sparse::WorkNode::default(); model.mesh.n_nodes],
            tidal_m_s2: vec![DVec3::ZERO; model.mesh.n_nodes],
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
        self.forces_by(frame, pos, vel, wind_speed_m_s, input, force, buffers, true)
    }

    /// [`Model::forces`], with the main elements in lanes where they apply (`lanes`) or
    /// all element by element.
    #[allow(clippy::too_many_arguments)]
    fn forces_by(
        &self,
        frame: &TidalFrame,
        pos: &[DVec3],
        vel: &[DVec3],
        wind_speed_m_s: f64,
        input: &ActuatorInput,
        force: &mut [DVec3],
        buffers: &mut ForceBuffers,
        lanes: bool,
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
        let path = self.simd_path();
        let pic_two_point =
            self.force_model.kind == ForceModelKind::Pic && self.quadrature.len() == 2;
        if lanes && charged && pic_two_point {
            // The common case: the main elements in lanes, elastic and propulsive forces
            // together; the auxiliary ones in elastic lanes.
            let aux_tension = &mut tension[n_main_el..];
            if self.damped {
                (buffers.aux_elastic).add::<true>(path, pos, vel, aux_tension, force);
            } else {
                (buffers.aux_elastic).add::<false>(path, pos, vel, aux_tension, force);
            }
            let out = ElementOut {
                tension_n: &mut tension[..n_main_el],
                unit: [geometry.x, geometry.y, geometry.z],
                length_m: geometry.length_m,
            };
            let constants = law.constants();
            let main = &mut buffers.main;
            let iv = &law.inv_voltage;
            let (c, n) = (&constants, n_main_el);
            let usual = if self.damped {
                lanes::main_elements::<true>(path, frame, c, iv, pos, vel, main, out, n)
            } else {
                lanes::main_elements::<false>(path, frame, c, iv, pos, vel, main, out, n)
            };
            if !usual {
                self.main_elements_one_by_one(frame, &law, pos, input, buffers);
            }
            totals.thrust_n = self.add_main_forces(force, &buffers.main);
        } else if lanes && !charged {
            // Elastic forces only.
            if self.damped {
                (buffers.all_elastic).add::<true>(path, pos, vel, tension, force);
            } else {
                (buffers.all_elastic).add::<false>(path, pos, vel, tension, force);
            }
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
                    let (xa, xb) =
                        self.elastic_element::<true>(k, pos, vel, force, tension, &mut geometry);
                    let xm = 0.5 * (xa + xb);
                    (mx[k], my[k], mz[k]) = (xm.x, xm.y, xm.z);
                    inv_voltage[k] = law.inv_voltage[tether_of[k] as usize];
                }
            } else {
                for k in 0..n_main_el {
                    self.elastic_element::<false>(k, pos, vel, force, tension, &mut geometry);
                }
            }
            for k in n_main_el..n_el {
                self.elastic_element::<false>(k, pos, vel, force, tension, &mut geometry);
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
    fn elastic_element<const GEOMETRY: bool>(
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
        if GEOMETRY {
            (geometry.x[k], geometry.y[k], geometry.z[k]) = (e.x, e.y, e.z);
            geometry.length_m[k] = len;
        }
        // SAFETY: as above.
        unsafe {
            *node_mut(force, el.node_a) += t * e;
            *node_mut(force, el.node_b) -= t * e;
        }
        (xa, xb)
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
}

/// Where the element loops write each element's unit vector (by coordinate) and length, m.
struct GeometryOut<'a> {
    x: &'a mut [f64],
    y: &'a mut [f64],
    z: &'a mut [f64],
    length_m: &'a mut [f64],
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Plant, SailConfig};

    /// Largest relative difference of the `avx2-fma` path's nodal forces from the portable
    /// path's, on the scale of the largest force (the elastic and the propulsive part each).
    /// Its fused multiply-adds round once where the others round twice: an ulp of an
    /// element's length becomes a larger part of its strain (L − L₀)/L₀, and the nodal
    /// force is a small difference of the tensions: 1.1e-13 measured on the default and the
    /// 21-element sail (the bound leaves a factor 9).
    const FMA_FORCE_BOUND: f64 = 1e-12;

    /// Forces of a plant's current state in lanes (on every SIMD path this CPU supports) and
    /// element by element, with the node positions shifted by `shift_m`; asserts that they
    /// agree to round-off, the propulsive part (the forces less those without wind) on its
    /// own scale, and that each path's lanes give the portable path's forces, tensions and
    /// thrust bit for bit (`avx2-fma`: within [`FMA_FORCE_BOUND`]).
    fn lanes_agree(cfg: &SailConfig, input: &ActuatorInput, shift_m: DVec3) {
        let plant = Plant::new(cfg).unwrap();
        let n = plant.n_nodes();
        let (mut pos, mut vel) = (vec![DVec3::ZERO; n], vec![DVec3::ZERO; n]);
        plant.positions_rel_hub_m(&mut pos);
        for (i, (x, v)) in pos.iter_mut().zip(&mut vel).enumerate() {
            // A spin-like velocity with some stretching, so that damping acts.
            *v = DVec3::new(-x.y, x.x, 0.0) * 0.01 + *x * (1e-4 * (i % 3) as f64);
            *x += shift_m;
        }
        let frame = TidalFrame::new(plant.hub_position_helio_m());
        let mut portable = None;
        for path in crate::SimdPath::supported() {
            let mut model = plant.model().expect("an NPFEM model").clone();
            model.set_simd_path(path).unwrap();
            let mut buffers = ForceBuffers::new(&model);
            let mut evaluate = |wind_m_s: f64, lanes: bool| {
                let mut force = vec![DVec3::ZERO; n];
                let totals = model.forces_by(
                    &frame,
                    &pos,
                    &vel,
                    wind_m_s,
                    input,
                    &mut force,
                    &mut buffers,
                    lanes,
                );
                (force, totals, buffers.tension_n.clone())
            };
            let quiet = evaluate(0.0, true);
            let charged = evaluate(4e5, true);
            let fma = !path.is_bit_identical();
            agrees_with_the_per_element_path(&mut evaluate, &quiet, &charged, fma);
            let Some((quiet_0, charged_0)) = &portable else {
                assert_eq!(
                    path,
                    crate::SimdPath::Portable,
                    "the portable path comes first"
                );
                portable = Some((quiet, charged));
                continue;
            };
            for ((f, totals, tension), (f_0, totals_0, tension_0)) in
                [(&quiet, quiet_0), (&charged, charged_0)]
            {
                if path.is_bit_identical() {
                    assert_eq!(f, f_0, "{path}: nodal forces");
                    assert_eq!(tension, tension_0, "{path}: tensions");
                    assert_eq!(totals, totals_0, "{path}: thrust and slack count");
                    continue;
                }
                let scale = f_0.iter().map(|f| f.length()).fold(0.0, f64::max);
                let worst = (f.iter().zip(f_0.iter()))
                    .map(|(a, b)| (*a - *b).length() / scale)
                    .fold(0.0, f64::max);
                println!("{path}: nodal forces within {worst:.1e} of the portable path's");
                assert!(
                    worst <= FMA_FORCE_BOUND,
                    "{path}: nodal forces {worst:e} apart"
                );
                let thrust = totals_0.thrust_n.length();
                let apart = (totals.thrust_n - totals_0.thrust_n).length();
                assert!(
                    apart <= FMA_FORCE_BOUND * thrust.max(1e-300),
                    "{path}: thrust"
                );
                assert_eq!(
                    totals.slack_elements, totals_0.slack_elements,
                    "{path}: slack"
                );
            }
        }
    }

    type Evaluation = (Vec<DVec3>, ForceTotals, Vec<f64>);

    /// The lanes' evaluations without wind (`quiet`) and charged at 400 km/s, against the
    /// per-element path's (from `evaluate(wind, lanes)`); `fma`: the lanes fused multiply-adds
    /// (round-off apart from the per-element path, not bit-identical).
    fn agrees_with_the_per_element_path(
        evaluate: &mut dyn FnMut(f64, bool) -> Evaluation,
        quiet: &Evaluation,
        charged: &Evaluation,
        fma: bool,
    ) {
        let n = quiet.0.len();
        let (elastic, _, elastic_tension) = evaluate(0.0, false);
        // Without wind the lanes compute the same expressions in the same order.
        let (elastic_lanes, elastic_totals, elastic_lanes_tension) = quiet;
        if !fma {
            assert_eq!(elastic_lanes, &elastic);
            assert_eq!(elastic_lanes_tension, &elastic_tension);
        }
        assert_eq!(elastic_totals.thrust_n, DVec3::ZERO);
        let (lanes, lanes_totals, lanes_tension) = charged;
        let (each, each_totals, each_tension) = evaluate(4e5, false);

        let propulsive =
            |f: &[DVec3]| -> Vec<DVec3> { f.iter().zip(&elastic).map(|(a, b)| *a - *b).collect() };
        let (p_lanes, p_each) = (propulsive(lanes), propulsive(&each));
        let scale = |f: &[DVec3]| f.iter().map(|f| f.length()).fold(0.0, f64::max);
        let (total_scale, propulsive_scale) = (scale(&each), scale(&p_each));
        let elastic_bound = if fma { FMA_FORCE_BOUND } else { 1e-14 };
        assert!(propulsive_scale > 0.0);
        for i in 0..n {
            let (a, b) = (lanes[i], each[i]);
            assert!(a.is_finite() && b.is_finite(), "node {i}: {a} and {b} N");
            assert!(
                (a - b).length() <= elastic_bound * total_scale,
                "node {i}: {a} vs {b} N"
            );
            let (a, b) = (p_lanes[i], p_each[i]);
            assert!(
                (a - b).length() <= 1e-9 * propulsive_scale,
                "node {i}: propulsive {a} vs {b} N"
            );
        }
        let thrust = each_totals.thrust_n.length();
        assert!((lanes_totals.thrust_n - each_totals.thrust_n).length() <= elastic_bound * thrust);
        assert_eq!(lanes_totals.slack_elements, each_totals.slack_elements);
        if !fma {
            assert_eq!(lanes_tension, &each_tension);
        }
    }

    #[test]
    fn the_lanes_agree_with_the_per_element_path() {
        let mut default = SailConfig::default();
        default.initial.sail_angle_deg = 30.0;
        let safe = ActuatorInput::safe(&default);
        lanes_agree(&default, &safe, DVec3::ZERO);
        // 21 main elements (a shorter last run in every lane width) with damping.
        let mut odd = default.clone();
        (odd.mesh.main_tethers, odd.mesh.elements_per_main_tether) = (7, 3);
        odd.main_tether.kelvin_voigt_s = 0.05;
        lanes_agree(&odd, &ActuatorInput::safe(&odd), DVec3::ZERO);
        // Tethers off, slightly and strongly charged (exponential arguments below 0.25).
        let mut input = safe.clone();
        (input.voltage_v[2], input.voltage_v[5], input.voltage_v[7]) = (0.0, 100.0, 4e5);
        // A few volts: the exponential overflows, the force vanishes.
        input.voltage_v[9] = 5.0;
        lanes_agree(&default, &input, DVec3::ZERO);
        // Far from the reference (|q| ≥ 1e-5: the series do not apply).
        lanes_agree(&default, &safe, DVec3::new(3e7, -1e6, 2e6));
    }
}
