//! Elastic forces of a run of elements in SIMD lanes (tension only, Kelvin–Voigt damping),
//! for elements whose geometry nothing reads afterwards: the auxiliary tethers under the
//! lanes' propulsion, every element without it. The expressions are those of
//! `Model::elastic_element`, so both round identically, and the forces are added to the
//! nodes in element order as there.

use super::at::{At, for_lanes};
use super::lanes::Lanes3;
use crate::math::DVec3;
use crate::math::lanes::{LaneKernel, Lanes, dispatch};
use crate::model::ElementRecord;
use crate::simd::SimdPath;

/// Constants and work lanes of a run of elements.
#[derive(Debug, Clone, Default)]
pub(super) struct ElasticLanes {
    node_a: Vec<u32>,
    node_b: Vec<u32>,
    /// Every node number is below it.
    n_nodes: usize,
    rest_length_m: Vec<f64>,
    inv_rest_length: Vec<f64>,
    axial_stiffness_n: Vec<f64>,
    damping_n_s: Vec<f64>,
    /// T ê of each element (onto node a; −T ê onto node b), N.
    force: Lanes3,
}

impl ElasticLanes {
    /// Lanes of these elements, in a model of `n_nodes` nodes.
    pub fn new(elements: &[ElementRecord], n_nodes: usize) -> ElasticLanes {
        let mut lanes = ElasticLanes {
            n_nodes,
            force: Lanes3::new(elements.len()),
            ..ElasticLanes::default()
        };
        for el in elements {
            assert!((el.node_a as usize) < n_nodes && (el.node_b as usize) < n_nodes);
            lanes.node_a.push(el.node_a);
            lanes.node_b.push(el.node_b);
            lanes.rest_length_m.push(el.rest_length_m);
            lanes.inv_rest_length.push(el.inv_rest_length);
            lanes.axial_stiffness_n.push(el.axial_stiffness_n);
            lanes.damping_n_s.push(el.damping_n_s);
        }
        lanes
    }

    /// Tension of each element (N) into `tension_n` (as long as the run) and its elastic
    /// nodal forces added into `force`, N, with the lanes of `path` (which the CPU supports).
    pub fn add<const DAMPED: bool>(
        &mut self,
        path: SimdPath,
        pos: &[DVec3],
        vel: &[DVec3],
        tension_n: &mut [f64],
        force: &mut [DVec3],
    ) {
        let n = self.node_a.len();
        let lens = [
            self.node_b.len(),
            self.rest_length_m.len(),
            self.inv_rest_length.len(),
            self.axial_stiffness_n.len(),
            self.damping_n_s.len(),
            self.force.x.len(),
            self.force.y.len(),
            self.force.z.len(),
            tension_n.len(),
        ];
        assert!(lens.iter().all(|&len| len == n), "lanes of unequal length");
        assert!(pos.len() >= self.n_nodes && vel.len() >= self.n_nodes);
        assert!(force.len() >= self.n_nodes);
        let kernel = ElasticKernel::<DAMPED> {
            lanes: self,
            pos,
            vel,
            tension_n,
        };
        // SAFETY: the models hold only paths the CPU supports (`SimdPath::checked`).
        unsafe { dispatch(path, kernel) };
        for (k, (&a, &b)) in self.node_a.iter().zip(&self.node_b).enumerate() {
            let f = self.force.get(k);
            // SAFETY: node numbers are below n_nodes ≤ force.len() (asserted above).
            unsafe {
                *force.get_unchecked_mut(a as usize) += f;
                *force.get_unchecked_mut(b as usize) -= f;
            }
        }
    }
}

/// The lanes' pass of [`ElasticLanes::add`]: tension and T ê of each element.
struct ElasticKernel<'a, const DAMPED: bool> {
    lanes: &'a mut ElasticLanes,
    pos: &'a [DVec3],
    vel: &'a [DVec3],
    tension_n: &'a mut [f64],
}

impl<const DAMPED: bool> LaneKernel for ElasticKernel<'_, DAMPED> {
    type Output = ();

    #[inline(always)]
    fn run<L: Lanes>(self) {
        let ElasticKernel {
            lanes,
            pos,
            vel,
            tension_n,
        } = self;
        let n = lanes.node_a.len();
        let zero = L::splat(0.0);
        // SAFETY (every ld, st and gather): every lane has n entries (asserted by `add`),
        // `for_lanes` gives runs inside 0..n, and node numbers are below n_nodes
        // (ElasticLanes::new), which the positions and velocities reach (asserted by `add`).
        for_lanes!(L, n, at => {
            let xa = unsafe { at.gather(&lanes.node_a, pos) };
            let xb = unsafe { at.gather(&lanes.node_b, pos) };
            let [dx, dy, dz] = [xb[0] - xa[0], xb[1] - xa[1], xb[2] - xa[2]];
            let len = dz.mul_add(dz, dx.mul_add(dx, dy * dy)).sqrt();
            let inv_len = L::splat(1.0) / len;
            let (ex, ey, ez) = (dx * inv_len, dy * inv_len, dz * inv_len);
            let inv_rest = unsafe { at.ld(&lanes.inv_rest_length) };
            let strain = (len - unsafe { at.ld(&lanes.rest_length_m) }) * inv_rest;
            let mut taut = unsafe { at.ld(&lanes.axial_stiffness_n) } * strain;
            if DAMPED {
                let va = unsafe { at.gather(&lanes.node_a, vel) };
                let vb = unsafe { at.gather(&lanes.node_b, vel) };
                let [rx, ry, rz] = [vb[0] - va[0], vb[1] - va[1], vb[2] - va[2]];
                let rate = ez.mul_add(rz, ex.mul_add(rx, ey * ry));
                let damping = unsafe { at.ld(&lanes.damping_n_s) } * rate;
                taut = damping.mul_add(inv_rest, taut).max_zero();
            }
            let t = taut.and(strain.gt(zero));
            unsafe {
                at.st(t, tension_n);
                at.st3([t * ex, t * ey, t * ez], &mut lanes.force);
            }
        });
    }
}
