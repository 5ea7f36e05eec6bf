//! Initial shapes: `nominal` (unstretched) and `equilibrium`, the relative equilibrium of the
//! sail spinning at Ω with no propulsion (physics.md section 3, "Initial state").
//!
//! In the frame spinning with the sail the equilibrium satisfies
//! F_elastic(x) + Ω² M_s x = 0 with the same mass matrix as the dynamics (otherwise the
//! start is not exactly an equilibrium). The sail is N-fold symmetric, so the unknowns are
//! the in-plane positions of one sector: main tether 1 (along +x) and the interior nodes of
//! auxiliary tether 1; the other sectors are rotated copies. The hub stays at the origin
//! (by symmetry it feels no net force) and remote unit 1's tangential coordinate is pinned
//! (the rotational zero mode). Dynamic relaxation brings the slack initial ring near the
//! solution, then Newton steps with a central-difference Jacobian drive the residual of the
//! full mesh to round-off.

use crate::math::DVec3;
use crate::model::Model;
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;

/// In-plane node positions of sector 1 (main tether 1 along +x), m.
#[derive(Debug, Clone, PartialEq)]
pub struct SectorShape {
    /// Nodes of main tether 1 from the hub outwards; the last is remote unit 1.
    pub main: Vec<[f64; 2]>,
    /// Interior nodes of auxiliary tether 1 (remote unit 1 → 2).
    pub aux: Vec<[f64; 2]>,
}

/// How the equilibrium solve went.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EquilibriumReport {
    /// Dynamic relaxation iterations.
    pub relaxation_iterations: usize,
    /// Newton iterations.
    pub newton_iterations: usize,
    /// Largest nodal force residual over the whole mesh, N.
    pub residual_n: f64,
}

/// The equilibrium solve did not converge.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error(
    "no relative equilibrium found: residual {residual_n:.3e} N after {newton_iterations} Newton iterations (target {target_n:.1e} N)"
)]
pub struct EquilibriumError {
    /// Residual reached, N.
    pub residual_n: f64,
    /// Newton iterations done.
    pub newton_iterations: usize,
    /// Residual aimed at, N.
    pub target_n: f64,
}

/// Residual the Newton phase aims at, N.
pub const EQUILIBRIUM_TARGET_N: f64 = 1e-10;

/// Unstretched shape: main tether nodes evenly spaced on +x, auxiliary nodes evenly spaced
/// on the straight chord.
pub fn nominal_sector(model: &Model, main_length_m: f64) -> SectorShape {
    let mesh = &model.mesh;
    let n_m = mesh.per_main;
    let main = (1..=n_m)
        .map(|j| [main_length_m * j as f64 / n_m as f64, 0.0])
        .collect();
    let theta = 2.0 * PI / mesh.n_main as f64;
    let (p0, p1) = (
        [main_length_m, 0.0],
        [main_length_m * theta.cos(), main_length_m * theta.sin()],
    );
    let aux = (1..mesh.per_aux.max(1))
        .map(|j| {
            let w = j as f64 / mesh.per_aux as f64;
            [p0[0] + w * (p1[0] - p0[0]), p0[1] + w * (p1[1] - p0[1])]
        })
        .collect();
    SectorShape { main, aux }
}

/// Full-mesh positions (z = 0 plane) of a sector shape repeated N times.
pub fn planar_positions(model: &Model, sector: &SectorShape, pos: &mut [DVec3]) {
    let mesh = &model.mesh;
    pos[0] = DVec3::ZERO;
    for t in 0..mesh.n_main {
        let (s, c) = (2.0 * PI * t as f64 / mesh.n_main as f64).sin_cos();
        let rot = |p: [f64; 2]| DVec3::new(c * p[0] - s * p[1], s * p[0] + c * p[1], 0.0);
        for (j, &p) in sector.main.iter().enumerate() {
            pos[mesh.main_node(t, j)] = rot(p);
        }
        if mesh.per_aux > 0 {
            for (j, &p) in sector.aux.iter().enumerate() {
                pos[mesh.aux_node(t, j)] = rot(p);
            }
        }
    }
}

/// Place a sector shape in 3-D: the N sectors rotated about n, the in-plane shape in the
/// (e1, e2) plane, the cone map p → |p| (cos β p̂ + sin β n) about the hub centre, then an
/// axial offset along n (the rigid hub's attachment plane; 0 for the lumped hub). The hub
/// (node 0) stays at the origin.
pub(crate) fn place(
    model: &Model,
    sector: &SectorShape,
    axes: &crate::initial::SpinPlaneAxes,
    coning_rad: f64,
    axial_m: f64,
    pos: &mut [DVec3],
) {
    planar_positions(model, sector, pos);
    let (sb, cb) = coning_rad.sin_cos();
    for p in pos.iter_mut().skip(1) {
        let radius = p.truncate().length();
        let inplane = axes.e1 * p.x + axes.e2 * p.y;
        *p = inplane * cb + axes.n * (radius * sb + axial_m);
    }
    pos[0] = DVec3::ZERO;
}

/// The unknowns of a sector solve: the in-plane coordinates of main tether 1's nodes and
/// auxiliary tether 1's interior nodes (index into main ++ aux, axis), but remote unit 1's
/// tangential coordinate (the rotational zero mode; the mirror symmetry of each sector).
#[derive(Debug, Clone)]
pub(crate) struct SectorDofs {
    per_main: usize,
    dofs: Vec<(usize, usize)>,
}

impl SectorDofs {
    /// The unknowns of a mesh's sector.
    pub(crate) fn new(mesh: &crate::mesh::Mesh) -> SectorDofs {
        let n_m = mesh.per_main;
        let n_aux = mesh.per_aux.saturating_sub(1);
        let mut dofs = Vec::new();
        for k in 0..n_m + n_aux {
            dofs.push((k, 0));
            if k != n_m - 1 {
                dofs.push((k, 1));
            }
        }
        SectorDofs {
            per_main: n_m,
            dofs,
        }
    }

    /// The unknowns' values in a shape.
    pub(crate) fn values(&self, s: &SectorShape) -> DVector<f64> {
        let n_m = self.per_main;
        DVector::from_iterator(
            self.dofs.len(),
            self.dofs.iter().map(|&(k, axis)| {
                if k < n_m {
                    s.main[k][axis]
                } else {
                    s.aux[k - n_m][axis]
                }
            }),
        )
    }

    /// `base` with the unknowns set to `u`.
    pub(crate) fn shape(&self, base: &SectorShape, u: &DVector<f64>) -> SectorShape {
        let mut s = base.clone();
        let n_m = self.per_main;
        for (d, &(k, axis)) in self.dofs.iter().enumerate() {
            if k < n_m {
                s.main[k][axis] = u[d];
            } else {
                s.aux[k - n_m][axis] = u[d];
            }
        }
        s
    }

    /// Mesh node of sector node `k` (index into main ++ aux).
    pub(crate) fn node(&self, mesh: &crate::mesh::Mesh, k: usize) -> usize {
        if k < self.per_main {
            mesh.main_node(0, k)
        } else {
            mesh.aux_node(0, k - self.per_main)
        }
    }

    /// The unknowns' components of nodal forces `force`.
    pub(crate) fn residual(&self, mesh: &crate::mesh::Mesh, force: &[DVec3]) -> DVector<f64> {
        DVector::from_iterator(
            self.dofs.len(),
            self.dofs
                .iter()
                .map(|&(k, axis)| force[self.node(mesh, k)][axis]),
        )
    }
}

struct Problem<'a> {
    model: &'a Model,
    spin_rate_rad_s: f64,
    pos: Vec<DVec3>,
    zero_vel: Vec<DVec3>,
    force: Vec<DVec3>,
    inertial: Vec<DVec3>,
    dofs: SectorDofs,
}

impl Problem<'_> {
    /// Residual F_el + Ω² M x at every node; returns (sector residual vector, max over mesh).
    fn residual(&mut self, base: &SectorShape, u: &DVector<f64>) -> (DVector<f64>, f64) {
        let shape = self.dofs.shape(base, u);
        planar_positions(self.model, &shape, &mut self.pos);
        self.model
            .elastic_forces(&self.pos, &self.zero_vel, &mut self.force);
        self.model.mass.mul_vec3(&self.pos, &mut self.inertial);
        let w2 = self.spin_rate_rad_s * self.spin_rate_rad_s;
        let mut max = 0.0f64;
        for i in 0..self.force.len() {
            self.force[i] += w2 * self.inertial[i];
            max = max.max(self.force[i].abs().max_element());
        }
        (self.dofs.residual(&self.model.mesh, &self.force), max)
    }
}

/// The relative equilibrium at spin rate Ω, from the nominal shape.
pub fn equilibrium_sector(
    model: &Model,
    main_length_m: f64,
    spin_rate_rad_s: f64,
) -> Result<(SectorShape, EquilibriumReport), EquilibriumError> {
    let mesh = &model.mesh;
    let mut base = nominal_sector(model, main_length_m);
    // Start taut: main tether slightly stretched, auxiliary nodes bulged outwards.
    for p in &mut base.main {
        p[0] *= 1.001;
    }
    let ru = base.main[mesh.per_main - 1];
    let theta = 2.0 * PI / mesh.n_main as f64;
    let ru_next = [ru[0] * theta.cos(), ru[0] * theta.sin()];
    let outward = [(theta / 2.0).cos(), (theta / 2.0).sin()];
    let chord = ((ru_next[0] - ru[0]).powi(2) + (ru_next[1] - ru[1]).powi(2)).sqrt();
    for (j, p) in base.aux.iter_mut().enumerate() {
        let w = (j + 1) as f64 / mesh.per_aux as f64;
        let bulge = 0.25 * chord * 4.0 * w * (1.0 - w);
        *p = [
            ru[0] + w * (ru_next[0] - ru[0]) + bulge * outward[0],
            ru[1] + w * (ru_next[1] - ru[1]) + bulge * outward[1],
        ];
    }
    let mut problem = Problem {
        model,
        spin_rate_rad_s,
        pos: vec![DVec3::ZERO; mesh.n_nodes],
        zero_vel: vec![DVec3::ZERO; mesh.n_nodes],
        force: vec![DVec3::ZERO; mesh.n_nodes],
        inertial: vec![DVec3::ZERO; mesh.n_nodes],
        dofs: SectorDofs::new(mesh),
    };
    let mut u = problem.dofs.values(&base);
    let (relaxation_iterations, _) = relax(&mut problem, &base, &mut u);
    let (newton_iterations, residual_n) = newton(|u| problem.residual(&base, u), &mut u);
    let report = EquilibriumReport {
        relaxation_iterations,
        newton_iterations,
        residual_n,
    };
    if residual_n.is_nan() || residual_n > EQUILIBRIUM_TARGET_N {
        return Err(EquilibriumError {
            residual_n,
            newton_iterations,
            target_n: EQUILIBRIUM_TARGET_N,
        });
    }
    Ok((problem.dofs.shape(&base, &u), report))
}

/// Dynamic relaxation with kinetic damping: pseudo-time steps of 1 with fictitious masses
/// from the element stiffness, velocities zeroed at each kinetic-energy peak.
fn relax(problem: &mut Problem, base: &SectorShape, u: &mut DVector<f64>) -> (usize, f64) {
    let model = problem.model;
    let mesh = &model.mesh;
    let mut stiffness = vec![0.0; mesh.n_nodes];
    for k in 0..mesh.n_elements() {
        let s = mesh.axial_stiffness_n[k] / mesh.rest_length_m[k];
        stiffness[mesh.node_a[k] as usize] += s;
        stiffness[mesh.node_b[k] as usize] += s;
    }
    let mass: Vec<f64> = problem
        .dofs
        .dofs
        .iter()
        .map(|&(k, _)| stiffness[problem.dofs.node(mesh, k)])
        .collect();
    let mut v = DVector::zeros(u.len());
    let mut last_kinetic = 0.0;
    let mut max = f64::INFINITY;
    for it in 0..200_000 {
        let (r, m) = problem.residual(base, u);
        max = m;
        if max < 1e-5 {
            return (it, max);
        }
        for d in 0..u.len() {
            v[d] += r[d] / mass[d];
        }
        let kinetic: f64 = (0..u.len()).map(|d| mass[d] * v[d] * v[d]).sum();
        if kinetic < last_kinetic {
            v.fill(0.0);
            last_kinetic = 0.0;
        } else {
            last_kinetic = kinetic;
            *u += &v;
        }
    }
    (200_000, max)
}

/// Newton iterations on a sector residual (`residual(u)`: the residual vector and the largest
/// nodal residual over the mesh, N) until the largest is 1e-2 of the target, Jacobian by
/// central differences, with a backtracking line search on the residual norm. Returns the
/// iterations done and the largest residual reached.
pub(crate) fn newton(
    mut residual: impl FnMut(&DVector<f64>) -> (DVector<f64>, f64),
    u: &mut DVector<f64>,
) -> (usize, f64) {
    let (mut r, mut max) = residual(u);
    let n = u.len();
    for it in 0..50 {
        if max <= EQUILIBRIUM_TARGET_N * 1e-2 {
            return (it, max);
        }
        let mut jac = DMatrix::zeros(n, n);
        for d in 0..n {
            let h = 1e-6 * u[d].abs().max(1.0);
            let mut up = u.clone();
            up[d] += h;
            let (rp, _) = residual(&up);
            up[d] -= 2.0 * h;
            let (rm, _) = residual(&up);
            jac.set_column(d, &((rp - rm) / (2.0 * h)));
        }
        let Some(step) = jac.lu().solve(&(-&r)) else {
            return (it, max);
        };
        let norm = r.norm();
        let mut lambda = 1.0;
        let mut improved = false;
        for _ in 0..30 {
            let trial = &*u + lambda * &step;
            let (rt, mt) = residual(&trial);
            if rt.norm() < norm {
                *u = trial;
                r = rt;
                max = mt;
                improved = true;
                break;
            }
            lambda *= 0.5;
        }
        if !improved {
            return (it, max);
        }
    }
    (50, max)
}
