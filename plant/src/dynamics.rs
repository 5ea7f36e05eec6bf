//! The equations of motion in coordinates relative to a reference orbit (physics.md section 3
//! and "Numerical precision"): M_s a = F_elastic + F_gravity,tidal + F_propulsive + F_input.
//!
//! Node positions `x_i` are relative to a reference point on a Keplerian orbit (position R).
//! Because the element mass matrix integrates a uniform field exactly, subtracting the
//! reference's own acceleration g(R) from every mass leaves only the tidal field
//! g(R + x) − g(R), which is computed in closed form without cancellation.

use crate::actuation::ActuatorInput;
use crate::config::{GravityModel, MassMatrixKind, SailConfig};
use crate::forces::ForceBuffers;
use crate::math::{DVec3, MU_SUN_M3_S2};
use crate::mesh::Mesh;
use crate::propulsion::ForceModel;
use crate::sparse::{Ldlt, NotPositiveDefinite, SymmetricCsr};

/// Everything constant during a run: mesh, mass matrix and its factor, quadrature, force
/// model.
#[derive(Debug, Clone)]
pub struct Model {
    /// The mesh.
    pub mesh: Mesh,
    /// Scalar mass matrix M_s (M = M_s ⊗ I₃), kg.
    pub mass: SymmetricCsr,
    /// Its LDLᵀ factor.
    pub mass_factor: Ldlt,
    /// Total mass, kg.
    pub total_mass_kg: f64,
    /// Lumped mass of each node (row sums of M_s), kg.
    pub node_mass_kg: Vec<f64>,
    /// Gauss points: (shape function of node a, of node b, weight / 2).
    pub quadrature: Vec<(f64, f64, f64)>,
    /// Propulsive force model of the main tethers.
    pub force_model: ForceModel,
    /// Nodes with a lumped point mass (hub, remote units), with that mass, kg.
    pub point_masses: Vec<(usize, f64)>,
    /// The element table the hot loop reads (one record per element).
    pub elements: Vec<ElementRecord>,
    /// Main tether of each main element (element k / n_m, without a division per step).
    pub tether_of: Vec<u32>,
    /// Whether any element has Kelvin–Voigt damping.
    pub damped: bool,
    /// How gravity is distributed.
    pub gravity: GravityModel,
}

/// What the hot loop needs of one element, in one record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElementRecord {
    /// First node.
    pub node_a: u32,
    /// Second node.
    pub node_b: u32,
    /// Undeformed length L0, m.
    pub rest_length_m: f64,
    /// 1 / L0, 1/m.
    pub inv_rest_length: f64,
    /// E·A, N.
    pub axial_stiffness_n: f64,
    /// E·A·τ (Kelvin–Voigt), N·s.
    pub damping_n_s: f64,
}

impl ElementRecord {
    /// Unit vector a → b, current length (m) and tension (N, ≥ 0: slack in compression).
    #[inline(always)]
    pub fn tension(&self, pos: &[DVec3], vel: &[DVec3], damped: bool) -> (DVec3, f64, f64) {
        let (a, b) = (self.node_a as usize, self.node_b as usize);
        let d = pos[b] - pos[a];
        let len = d.length();
        let e = d * (1.0 / len);
        let strain = (len - self.rest_length_m) * self.inv_rest_length;
        let mut t = 0.0;
        if strain > 0.0 {
            t = self.axial_stiffness_n * strain;
            if damped {
                let rate = e.dot(vel[b] - vel[a]) * self.inv_rest_length;
                t = (t + self.damping_n_s * rate).max(0.0);
            }
        }
        (e, len, t)
    }
}

/// Gauss–Legendre points and weights on [−1, 1].
fn gauss_legendre(points: usize) -> Vec<(f64, f64)> {
    let a = (3.0f64 / 7.0 - 2.0 / 7.0 * (6.0f64 / 5.0).sqrt()).sqrt();
    let b = (3.0f64 / 7.0 + 2.0 / 7.0 * (6.0f64 / 5.0).sqrt()).sqrt();
    let wa = (18.0 + 30f64.sqrt()) / 36.0;
    let wb = (18.0 - 30f64.sqrt()) / 36.0;
    let c = 1.0 / 3.0 * (5.0 - 2.0 * (10.0f64 / 7.0).sqrt()).sqrt();
    let d = 1.0 / 3.0 * (5.0 + 2.0 * (10.0f64 / 7.0).sqrt()).sqrt();
    let wc = (322.0 + 13.0 * 70f64.sqrt()) / 900.0;
    let wd = (322.0 - 13.0 * 70f64.sqrt()) / 900.0;
    match points {
        1 => vec![(0.0, 2.0)],
        2 => vec![(-1.0 / 3f64.sqrt(), 1.0), (1.0 / 3f64.sqrt(), 1.0)],
        3 => vec![
            (-(0.6f64.sqrt()), 5.0 / 9.0),
            (0.0, 8.0 / 9.0),
            (0.6f64.sqrt(), 5.0 / 9.0),
        ],
        4 => vec![(-b, wb), (-a, wa), (a, wa), (b, wb)],
        _ => vec![(-d, wd), (-c, wc), (0.0, 128.0 / 225.0), (c, wc), (d, wd)],
    }
}

impl Model {
    /// Build the mesh, assemble M_s and factor it once.
    pub fn new(cfg: &SailConfig) -> Result<Model, NotPositiveDefinite> {
        let mesh = Mesh::new(cfg);
        let mut triplets = Vec::new();
        for k in 0..mesh.n_elements() {
            let (a, b) = (mesh.node_a[k] as usize, mesh.node_b[k] as usize);
            let m = mesh.linear_density_kg_m[k] * mesh.rest_length_m[k];
            match cfg.mesh.mass_matrix {
                MassMatrixKind::Consistent => {
                    triplets.push((a, a, m / 3.0));
                    triplets.push((b, b, m / 3.0));
                    triplets.push((a, b, m / 6.0));
                }
                MassMatrixKind::Lumped => {
                    triplets.push((a, a, m / 2.0));
                    triplets.push((b, b, m / 2.0));
                }
            }
        }
        let point_masses: Vec<(usize, f64)> = (0..mesh.n_nodes)
            .filter(|&i| mesh.point_mass_kg[i] > 0.0)
            .map(|i| (i, mesh.point_mass_kg[i]))
            .collect();
        for &(i, m) in &point_masses {
            triplets.push((i, i, m));
        }
        let mass = SymmetricCsr::from_triplets(mesh.n_nodes, &triplets);
        let mass_factor = Ldlt::factor(&mass)?;
        let node_mass_kg = mass.row_sums();
        let total_mass_kg = node_mass_kg.iter().sum();
        let quadrature = gauss_legendre(cfg.mesh.quadrature_points)
            .into_iter()
            .map(|(xi, w)| ((1.0 - xi) / 2.0, (1.0 + xi) / 2.0, w / 2.0))
            .collect();
        let force_model = ForceModel::new(&cfg.propulsion, cfg.main_tether.radius_m);
        let elements = (0..mesh.n_elements())
            .map(|k| ElementRecord {
                node_a: mesh.node_a[k],
                node_b: mesh.node_b[k],
                rest_length_m: mesh.rest_length_m[k],
                inv_rest_length: 1.0 / mesh.rest_length_m[k],
                axial_stiffness_n: mesh.axial_stiffness_n[k],
                damping_n_s: mesh.axial_stiffness_n[k] * mesh.kelvin_voigt_s[k],
            })
            .collect();
        let damped = mesh.kelvin_voigt_s.iter().any(|&t| t > 0.0);
        Ok(Model {
            tether_of: (0..mesh.n_main_elements())
                .map(|k| (k / mesh.per_main) as u32)
                .collect(),
            elements,
            damped,
            gravity: cfg.mesh.gravity,
            mesh,
            mass,
            mass_factor,
            total_mass_kg,
            node_mass_kg,
            quadrature,
            force_model,
            point_masses,
        })
    }
}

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

/// What one force evaluation also reports.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ForceTotals {
    /// Total propulsive force, N.
    pub thrust_n: DVec3,
    /// Number of slack elements.
    pub slack_elements: u32,
}

impl Model {
    /// Accelerations, m/s², into `acc`: forces, then M_s a = F per axis (and the nodal
    /// tidal field). Allocation-free.
    #[allow(clippy::too_many_arguments)]
    pub fn accelerations(
        &self,
        frame: &TidalFrame,
        pos: &[DVec3],
        vel: &[DVec3],
        wind_speed_m_s: f64,
        input: &ActuatorInput,
        acc: &mut [DVec3],
        buffers: &mut ForceBuffers,
    ) -> ForceTotals {
        let totals = self.forces(frame, pos, vel, wind_speed_m_s, input, acc, buffers);
        let work = &mut buffers.solve_work;
        if self.gravity == GravityModel::Nodal {
            // The nodal tidal field is added as each node's solution is stored.
            let n = self.mass_factor.order();
            let tidal = &mut buffers.tidal_m_s2[..n];
            frame.tidal_into(&pos[..n], tidal);
            self.mass_factor.solve_in_place_then(acc, work, |i, a| {
                // SAFETY: `solve_in_place_then` passes only node indices below the matrix
                // order, the length of `tidal`.
                a + unsafe { *tidal.get_unchecked(i) }
            });
        } else {
            self.mass_factor.solve_in_place(acc, work);
        }
        totals
    }
}

impl Model {
    /// Unit vector a → b, current length (m) and tension (N, ≥ 0) of element k.
    #[inline(always)]
    pub fn element_tension(&self, k: usize, pos: &[DVec3], vel: &[DVec3]) -> (DVec3, f64, f64) {
        self.elements[k].tension(pos, vel, self.damped)
    }

    /// Elastic nodal forces only (+T ê on node a, −T ê on node b), N.
    pub fn elastic_forces(&self, pos: &[DVec3], vel: &[DVec3], force: &mut [DVec3]) {
        force.fill(DVec3::ZERO);
        for k in 0..self.mesh.n_elements() {
            let (e, _, t) = self.element_tension(k, pos, vel);
            force[self.mesh.node_a[k] as usize] += t * e;
            force[self.mesh.node_b[k] as usize] -= t * e;
        }
    }

    /// Strain energy Σ ½ E A L0 ε² over taut elements, J.
    pub fn strain_energy_j(&self, pos: &[DVec3]) -> f64 {
        let mesh = &self.mesh;
        (0..mesh.n_elements())
            .map(|k| {
                let (a, b) = (mesh.node_a[k] as usize, mesh.node_b[k] as usize);
                let l0 = mesh.rest_length_m[k];
                let strain = ((pos[b] - pos[a]).length() - l0) / l0;
                if strain > 0.0 {
                    0.5 * mesh.axial_stiffness_n[k] * l0 * strain * strain
                } else {
                    0.0
                }
            })
            .sum()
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
            frame.tidal_into(pos, &mut out);
            for (x, g) in pos.iter().zip(&out) {
                assert_eq!(*g, frame.tidal(*x).0, "at {x} m");
            }
        }
    }
}
