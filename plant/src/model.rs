//! The constant part of the NPFEM model (physics.md section 3): mesh, scalar mass matrix
//! M_s and its factor, quadrature, the element table of the hot loop and the propulsive
//! force model. The force evaluation ([`crate::forces`]) and the equations of motion
//! ([`crate::dynamics`]) read it; it depends on neither.

use crate::config::{GravityModel, MassMatrixKind, SailConfig};
use crate::math::DVec3;
use crate::mesh::Mesh;
use crate::propulsion::ForceModel;
use crate::simd::{SimdError, SimdPath};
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
    /// The lanes of the hot kernels (only a path this CPU supports: [`Model::set_simd_path`]).
    simd: SimdPath,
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
            simd: SimdPath::default_for_this_cpu(),
        })
    }
}

impl Model {
    /// The lanes of the hot kernels, the mass solve's included
    /// ([`SimdPath::default_for_this_cpu`] unless set).
    pub fn simd_path(&self) -> SimdPath {
        self.simd
    }

    /// Run the hot kernels in the lanes of `path` from now on; an error if this CPU lacks
    /// its instructions.
    pub fn set_simd_path(&mut self, path: SimdPath) -> Result<(), SimdError> {
        self.simd = path.checked()?;
        self.mass_factor.set_simd_path(path)
    }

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
                    // The element table's stiffness: zero for a severed element.
                    0.5 * self.elements[k].axial_stiffness_n * l0 * strain * strain
                } else {
                    0.0
                }
            })
            .sum()
    }
}
