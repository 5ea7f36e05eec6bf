//! The sparse mass-matrix factor and the element forces against a direct dense computation
//! with nalgebra on a small sail, and the two ways of distributing gravity against each
//! other.

use esail_plant::config::{GravityModel, MassMatrixKind};
use esail_plant::model::Model;
use esail_plant::sparse::{Ldlt, SymmetricCsr};
use esail_plant::tidal::TidalFrame;
use esail_plant::{ActuatorInput, SailConfig};
use glam::DVec3;
use nalgebra::{DMatrix, DVector};

fn small() -> SailConfig {
    let mut cfg = SailConfig::default();
    cfg.mesh.main_tethers = 4;
    cfg.mesh.elements_per_main_tether = 3;
    cfg.mesh.elements_per_aux_tether = 2;
    cfg
}

/// Deterministic pseudo-random numbers in [-1, 1) (xorshift).
struct Noise(u64);
impl Noise {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    fn vec(&mut self, scale: f64) -> DVec3 {
        DVec3::new(self.next(), self.next(), self.next()) * scale
    }
}

/// The dense scalar mass matrix assembled directly from the element list (3.31, 3.33).
fn dense_mass(model: &Model, lumped: bool) -> DMatrix<f64> {
    let mesh = &model.mesh;
    let mut m = DMatrix::zeros(mesh.n_nodes, mesh.n_nodes);
    for k in 0..mesh.n_elements() {
        let (a, b) = (mesh.node_a[k] as usize, mesh.node_b[k] as usize);
        let me = mesh.linear_density_kg_m[k] * mesh.rest_length_m[k];
        if lumped {
            m[(a, a)] += me / 2.0;
            m[(b, b)] += me / 2.0;
        } else {
            m[(a, a)] += me / 3.0;
            m[(b, b)] += me / 3.0;
            m[(a, b)] += me / 6.0;
            m[(b, a)] += me / 6.0;
        }
    }
    for i in 0..mesh.n_nodes {
        m[(i, i)] += mesh.point_mass_kg[i];
    }
    m
}

#[test]
fn sparse_mass_solve_agrees_with_dense_cholesky() {
    for lumped in [false, true] {
        let mut cfg = small();
        cfg.mesh.mass_matrix = if lumped {
            MassMatrixKind::Lumped
        } else {
            MassMatrixKind::Consistent
        };
        let model = Model::new(&cfg).unwrap();
        let n = model.mesh.n_nodes;
        let dense = dense_mass(&model, lumped);
        for i in 0..n {
            for j in 0..n {
                assert_eq!(model.mass.get(i, j), dense[(i, j)], "M[{i},{j}]");
            }
        }
        let chol = dense.clone().cholesky().expect("M is positive definite");
        let mut noise = Noise(0x9e37_79b9_7f4a_7c15);
        let rhs: Vec<DVec3> = (0..n).map(|_| noise.vec(1.0)).collect();
        let mut x = rhs.clone();
        let mut work = model.mass_factor.work();
        model.mass_factor.solve_in_place(&mut x, &mut work);
        for axis in 0..3 {
            let b = DVector::from_iterator(n, rhs.iter().map(|v| v[axis]));
            let want = chol.solve(&b);
            for i in 0..n {
                let err = (x[i][axis] - want[i]).abs() / want.amax();
                assert!(
                    err < 1e-12,
                    "node {i} axis {axis}: {} vs {}",
                    x[i][axis],
                    want[i]
                );
            }
        }
    }
}

#[test]
fn mass_factor_fill_stays_linear_in_the_node_count() {
    for (n, per_main, per_aux) in [(12, 5, 3), (48, 5, 3), (12, 20, 20), (48, 20, 20)] {
        let mut cfg = SailConfig::default();
        cfg.mesh.main_tethers = n;
        cfg.mesh.elements_per_main_tether = per_main;
        cfg.mesh.elements_per_aux_tether = per_aux;
        let model = Model::new(&cfg).unwrap();
        let nodes = model.mesh.n_nodes;
        let nnz = model.mass_factor.factor_nonzeros();
        assert!(nnz <= 3 * nodes, "N={n}: {nnz} non-zeros for {nodes} nodes");
    }
}

#[test]
fn ldlt_solves_a_general_sparse_spd_matrix() {
    // A ring of 30 nodes plus a hub joined to every fifth: the sail's topology class.
    let n = 31;
    let mut triplets = Vec::new();
    for i in 1..n {
        triplets.push((i, i, 4.0));
        let j = if i == n - 1 { 1 } else { i + 1 };
        triplets.push((i, j, -1.0));
        if i % 5 == 0 {
            triplets.push((0, i, 0.5));
        }
    }
    triplets.push((0, 0, 10.0));
    let a = SymmetricCsr::from_triplets(n, &triplets);
    let ldlt = Ldlt::factor(&a).unwrap();
    let dense = DMatrix::from_fn(n, n, |i, j| a.get(i, j));
    let b: Vec<DVec3> = (0..n)
        .map(|i| DVec3::new(i as f64, 1.0, -(i as f64).sqrt()))
        .collect();
    // Every SIMD path solves with the same operations per axis: the portable path's bits.
    let mut portable = None;
    for path in esail_plant::SimdPath::supported() {
        let mut ldlt = ldlt.clone();
        ldlt.set_simd_path(path).unwrap();
        let mut x = b.clone();
        ldlt.solve_in_place(&mut x, &mut ldlt.work());
        for axis in 0..3 {
            let xv = DVector::from_iterator(n, x.iter().map(|v| v[axis]));
            let bv = DVector::from_iterator(n, b.iter().map(|v| v[axis]));
            assert!((&dense * xv - bv).amax() < 1e-12, "{path}");
        }
        match &portable {
            None => portable = Some(x),
            Some(want) => assert_eq!(&x, want, "{path}"),
        }
    }
    let indefinite = SymmetricCsr::from_triplets(2, &[(0, 0, 1.0), (1, 1, 1.0), (0, 1, 2.0)]);
    assert!(Ldlt::factor(&indefinite).is_err());
}

#[test]
fn element_forces_agree_with_a_direct_computation() {
    let mut cfg = small();
    cfg.main_tether.kelvin_voigt_s = 0.5;
    let model = Model::new(&cfg).unwrap();
    let mesh = &model.mesh;
    let mut noise = Noise(12345);
    // A shape with some elements stretched, some slack.
    let pos: Vec<DVec3> = (0..mesh.n_nodes)
        .map(|i| {
            let t = i as f64;
            DVec3::new(3000.0 * t.cos(), 3000.0 * t.sin(), 50.0 * t) + noise.vec(200.0)
        })
        .collect();
    let vel: Vec<DVec3> = (0..mesh.n_nodes).map(|_| noise.vec(0.5)).collect();
    let mut force = vec![DVec3::ZERO; mesh.n_nodes];
    model.elastic_forces(&pos, &vel, &mut force);
    let mut want = vec![[0.0f64; 3]; mesh.n_nodes];
    let mut slack = 0;
    for k in 0..mesh.n_elements() {
        let (a, b) = (mesh.node_a[k] as usize, mesh.node_b[k] as usize);
        let d = nalgebra::Vector3::new(
            pos[b].x - pos[a].x,
            pos[b].y - pos[a].y,
            pos[b].z - pos[a].z,
        );
        let dv = nalgebra::Vector3::new(
            vel[b].x - vel[a].x,
            vel[b].y - vel[a].y,
            vel[b].z - vel[a].z,
        );
        let len = d.norm();
        let l0 = mesh.rest_length_m[k];
        let strain = (len - l0) / l0;
        let rate = d.dot(&dv) / len / l0;
        let tension = if strain > 0.0 {
            (mesh.axial_stiffness_n[k] * (strain + mesh.kelvin_voigt_s[k] * rate)).max(0.0)
        } else {
            slack += 1;
            0.0
        };
        for axis in 0..3 {
            want[a][axis] += tension * d[axis] / len;
            want[b][axis] -= tension * d[axis] / len;
        }
    }
    assert!(
        slack > 0 && slack < mesh.n_elements(),
        "the shape must mix slack and taut elements"
    );
    let scale = want.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    for i in 0..mesh.n_nodes {
        for axis in 0..3 {
            assert!(
                (force[i][axis] - want[i][axis]).abs() <= 1e-12 * scale,
                "node {i}"
            );
        }
    }
}

#[test]
fn nodal_gravity_agrees_with_element_quadrature() {
    // The tidal field is linear over an element to 1e-18 m/s², so both distributions give
    // the same accelerations to round-off of the 4e-10 m/s² tidal field.
    let mut accs = Vec::new();
    for gravity in [GravityModel::Nodal, GravityModel::Quadrature] {
        let mut cfg = SailConfig::default();
        cfg.mesh.gravity = gravity;
        cfg.mesh.quadrature_points = 3;
        cfg.propulsion.model = esail_plant::config::ForceModelKind::None;
        let model = Model::new(&cfg).unwrap();
        let n = model.mesh.n_nodes;
        let mut noise = Noise(777);
        let pos: Vec<DVec3> = (0..n).map(|_| noise.vec(1e4)).collect();
        let vel = vec![DVec3::ZERO; n];
        let input = ActuatorInput::safe(&cfg);
        let frame = TidalFrame::new(DVec3::new(1.2e11, 8e10, 1e9));
        let mut acc = vec![DVec3::ZERO; n];
        let mut buffers = esail_plant::forces::ForceBuffers::new(&model);
        // Elastic forces off: compare gravity alone by giving every element slack.
        let shrunk: Vec<DVec3> = pos.iter().map(|p| *p * 1e-3).collect();
        model.accelerations(&frame, &shrunk, &vel, 0.0, &input, &mut acc, &mut buffers);
        assert!(buffers.tension_n.iter().all(|&t| t == 0.0));
        accs.push(acc);
    }
    let scale = accs[0].iter().map(|a| a.length()).fold(0.0, f64::max);
    assert!(scale > 1e-16, "tidal accelerations present");
    for (a, b) in accs[0].iter().zip(&accs[1]) {
        assert!((*a - *b).length() <= 1e-9 * scale + 1e-24, "{a} vs {b}");
    }
}

#[test]
fn two_point_propulsion_integral_agrees_with_other_gauss_rules() {
    // The default 2-point rule integrates the linearised force exactly; 3 and 5 points go
    // through the general quadrature loop. On a bent, tilted sail all must agree.
    let mut results = Vec::new();
    for points in [2, 3, 5] {
        let mut cfg = SailConfig::default();
        cfg.mesh.quadrature_points = points;
        cfg.initial.sail_angle_deg = 40.0;
        cfg.initial.clock_angle_deg = 30.0;
        cfg.initial.coning_deg = 2.0;
        let model = Model::new(&cfg).unwrap();
        let n = model.mesh.n_nodes;
        let mut noise = Noise(4242);
        let mut plant = esail_plant::Plant::new(&cfg).unwrap();
        let mut pos = vec![DVec3::ZERO; n];
        plant.positions_rel_hub_m(&mut pos);
        pos.iter_mut().skip(1).for_each(|p| *p += noise.vec(100.0));
        let vel = vec![DVec3::ZERO; n];
        let input = ActuatorInput::safe(&cfg);
        let frame = TidalFrame::new(plant.hub_position_helio_m());
        let mut force = vec![DVec3::ZERO; n];
        let mut buffers = esail_plant::forces::ForceBuffers::new(&model);
        let totals = model.forces(&frame, &pos, &vel, 400e3, &input, &mut force, &mut buffers);
        let mut elastic = vec![DVec3::ZERO; n];
        model.elastic_forces(&pos, &vel, &mut elastic);
        let propulsive: Vec<DVec3> = force.iter().zip(&elastic).map(|(f, e)| *f - *e).collect();
        results.push((totals.thrust_n, propulsive));
        let _ = plant.step(&input);
    }
    let scale = results[0].0.length() / 12.0;
    for (thrust, nodal) in &results[1..] {
        assert!((*thrust - results[0].0).length() < 1e-12 * results[0].0.length());
        for (a, b) in nodal.iter().zip(&results[0].1) {
            assert!((*a - *b).length() < 1e-12 * scale, "{a} vs {b}");
        }
    }
}
