//! The initial state of the rigid-hub model: the relative equilibrium of the spinning sail
//! with the main tether roots at R_s on the hub (physics.md section 3 "Initial state", with
//! the attachment radius of section 4).
//!
//! In the frame spinning with the sail: F_elastic(x, attachment points) + Ω² M_s x = 0 with
//! node 0 (the hub centre of mass) at the origin, exactly the balance the dynamics of
//! [`super::step`] see (the mass matrix couples the roots with node 0, which does not
//! accelerate in the relative equilibrium). By N-fold symmetry the root forces on the hub
//! cancel in force and torque, so the hub spins steadily at Ω about n. The lumped-hub
//! equilibrium, moved outwards by R_s, is the first guess; Newton steps with a
//! central-difference Jacobian on one sector's coordinates finish it.

use super::RigidHub;
use crate::config::InitialShape;
use crate::equilibrium::{
    EQUILIBRIUM_TARGET_N, EquilibriumError, EquilibriumReport, SectorDofs, SectorShape, newton,
    place, planar_positions,
};
use crate::integrator::Rk4;
use crate::math::{DMat3, DVec3};
use crate::model::Model;
use crate::plant::{Npfem, PlantError};
use glam::DQuat;
use nalgebra::DVector;

/// Give `plant` (just built by the NPFEM constructor from a `rigid-hub` config) its rigid
/// hub, and place the sail in the rigid-hub initial state.
pub(crate) fn attach(plant: &mut Npfem) -> Result<(), PlantError> {
    let cfg = plant.cfg.clone();
    let spin = cfg.initial.spin_rate_rad_s;
    let r_s = cfg.hub.attachment_radius_m;
    let main_len = cfg.main_tether.length_m;
    let axes = crate::initial::spin_plane_axes(&cfg, plant.hub_position_helio_m());
    let rot = DMat3::from_cols(axes.e1, axes.e2, axes.n);
    let attitude = DQuat::from_mat3(&rot).normalize();
    let hub = RigidHub::new(&cfg, &plant.model, attitude, DVec3::new(0.0, 0.0, spin));
    let sector = match cfg.initial.shape {
        InitialShape::Equilibrium if spin > 0.0 => {
            let (lumped, _) = crate::equilibrium::equilibrium_sector(&plant.model, main_len, spin)?;
            let mut solver = Solver::new(&plant.model, &hub, spin);
            let (sector, report) = solver.solve(moved_out(&lumped, r_s))?;
            plant.equilibrium = Some(report);
            sector
        }
        _ => {
            plant.equilibrium = None;
            moved_out(
                &crate::equilibrium::nominal_sector(&plant.model, main_len),
                r_s,
            )
        }
    };
    let axial = cfg.hub.attachment.axial_offset_m(cfg.hub.height_m);
    let coning = cfg.initial.coning_deg.to_radians();
    place(&plant.model, &sector, &axes, coning, axial, &mut plant.pos);
    for (v, p) in plant.vel.iter_mut().zip(&plant.pos) {
        *v = spin * axes.n.cross(*p);
    }
    plant.rk4 = Rk4::new(plant.model.mesh.n_nodes, hub.work_len());
    plant.rigid_hub = Some(Box::new(hub));
    Ok(())
}

/// The sector moved radially outwards by R_s (the roots leave the hub centre for the rim).
fn moved_out(sector: &SectorShape, r_s: f64) -> SectorShape {
    let out = |p: [f64; 2]| {
        let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
        let s = (r + r_s) / r;
        [p[0] * s, p[1] * s]
    };
    SectorShape {
        main: sector.main.iter().map(|&p| out(p)).collect(),
        aux: sector.aux.iter().map(|&p| out(p)).collect(),
    }
}

/// The rigid-hub equilibrium residual on one sector's in-plane coordinates.
struct Solver<'a> {
    model: &'a Model,
    hub: &'a RigidHub,
    spin_rate_rad_s: f64,
    pos: Vec<DVec3>,
    zero_vel: Vec<DVec3>,
    force: Vec<DVec3>,
    inertial: Vec<DVec3>,
    dofs: SectorDofs,
}

impl<'a> Solver<'a> {
    fn new(model: &'a Model, hub: &'a RigidHub, spin_rate_rad_s: f64) -> Solver<'a> {
        let n_ext = hub.work_len();
        Solver {
            model,
            hub,
            spin_rate_rad_s,
            pos: vec![DVec3::ZERO; n_ext],
            zero_vel: vec![DVec3::ZERO; n_ext],
            force: vec![DVec3::ZERO; n_ext],
            inertial: vec![DVec3::ZERO; model.mesh.n_nodes],
            dofs: SectorDofs::new(&model.mesh),
        }
    }

    /// (sector residual, largest nodal residual over the mesh but the hub, N).
    fn residual(&mut self, base: &SectorShape, u: &DVector<f64>) -> (DVector<f64>, f64) {
        let shape = self.dofs.shape(base, u);
        let n = self.model.mesh.n_nodes;
        planar_positions(self.model, &shape, &mut self.pos[..n]);
        for (t, r) in self.hub.forces.body.attachment_hub_m.iter().enumerate() {
            self.pos[n + t] = DVec3::new(r.x, r.y, 0.0);
        }
        self.hub
            .forces
            .model
            .elastic_forces(&self.pos, &self.zero_vel, &mut self.force);
        self.model.mass.mul_vec3(&self.pos[..n], &mut self.inertial);
        let w2 = self.spin_rate_rad_s * self.spin_rate_rad_s;
        let mut max = 0.0f64;
        for i in 1..n {
            self.force[i] += w2 * self.inertial[i];
            max = max.max(self.force[i].abs().max_element());
        }
        (self.dofs.residual(&self.model.mesh, &self.force), max)
    }

    fn solve(
        &mut self,
        base: SectorShape,
    ) -> Result<(SectorShape, EquilibriumReport), EquilibriumError> {
        let mut u = self.dofs.values(&base);
        let (iterations, max) = newton(|u| self.residual(&base, u), &mut u);
        if max.is_nan() || max > EQUILIBRIUM_TARGET_N {
            return Err(EquilibriumError {
                residual_n: max,
                newton_iterations: iterations,
                target_n: EQUILIBRIUM_TARGET_N,
            });
        }
        let report = EquilibriumReport {
            relaxation_iterations: 0,
            newton_iterations: iterations,
            residual_n: max,
        };
        Ok((self.dofs.shape(&base, &u), report))
    }
}
