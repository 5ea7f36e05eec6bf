//! Tether deployment from reels on the rigid hub (docs/deployment.md, issue 13): the
//! variable-length root elements, the mass and momentum of the paid-out material, the split
//! rule, the reels' share of the hub's mass and inertia, the auxiliary tethers' pay-out from
//! the remote units, and the deployment diagnostics (lengths, reel speed, element counts,
//! wrap angle).
//!
//! The mesh has its final size from the start; the not-yet-deployed nodes are stowed at the
//! exit points. Between two steps ([`Deployment::after_step`]) the lengths follow the
//! profile, the mass matrix is re-assembled and refactored in place and the velocities are
//! remapped so that the nodal momentum M v is unchanged (mass, linear and angular momentum
//! conserved to round-off). Allocation-free after [`build`].

use crate::config::{DeploymentConfig, InitialShape, MassMatrixKind, SailConfig};
use crate::math::DVec3;
use crate::model::{ElementRecord, Model};
use crate::plant::{Npfem, PlantError};
use crate::rigid_hub::RigidHub;
use crate::sparse::{Ldlt, RefactorPlan, SymmetricCsr, WorkNode};

/// Spacing of the stowed nodes at an exit point (along the hub axis), m: they must not
/// coincide (an element of zero length has no direction).
const STOWED_SPACING_M: f64 = 1e-3;
/// Mass-matrix diagonal of a stowed node, kg: keeps the factor regular; counted nowhere.
const STOWED_PLACEHOLDER_KG: f64 = 1e-12;
/// Unstretched length of a stowed element, m (any positive value: it has no stiffness).
const STOWED_REST_M: f64 = 1.0;

/// The deployment state of a plant built with a `[deployment]` profile.
#[derive(Debug, Clone)]
pub struct Deployment {
    cfg: DeploymentConfig,
    /// Full (final) length of every main tether, m.
    full_length_m: f64,
    /// Target element length L_end / n_m, m.
    target_element_m: f64,
    /// A root element longer than this splits, m.
    split_length_m: f64,
    /// Deployed length of every main tether now, m.
    length_m: f64,
    /// Reel-out speed of the last step, m/s.
    reel_speed_m_s: f64,
    /// Active elements of each main tether.
    active: Vec<usize>,
    /// Full and current unstretched length of every auxiliary tether, m.
    aux_full_m: f64,
    aux_length_m: f64,
    /// Radius of the remote units at the full length (attachment radius + L_end), m.
    full_radius_m: f64,
    attachment_radius_m: f64,
    main: TetherMaterial,
    aux: TetherMaterial,
    mass_matrix: MassMatrixKind,
    hub_dry_kg: f64,
    hub_dry_inertia_kg_m2: DVec3,
    remote_unit_kg: f64,
    /// Unwrapped in-plane angle of each main tether's root element from its exit point's
    /// radial direction, rad, and its last raw value.
    root_angle_rad: Vec<f64>,
    root_angle_raw_rad: Vec<f64>,
    /// Splits so far.
    splits: u64,
    plan: RefactorPlan,
    /// M v (then the new velocities) during a remap.
    momentum: Vec<DVec3>,
    solve_work: Vec<WorkNode>,
}

/// What an element of one kind of tether needs.
#[derive(Debug, Clone, Copy)]
struct TetherMaterial {
    density_kg_m: f64,
    axial_stiffness_n: f64,
    kelvin_voigt_s: f64,
}

/// What a deployment reports (allocates: for logs and checks; the accessors of
/// [`crate::Plant`] are allocation-free).
#[derive(Debug, Clone, PartialEq)]
pub struct DeploymentDiagnostics {
    /// Deployed (unstretched) length of each main tether, exit point to remote unit, m.
    pub length_m: Vec<f64>,
    /// Unstretched length of each auxiliary tether, m (empty without them).
    pub aux_length_m: Vec<f64>,
    /// Reel-out speed of the last step, m/s.
    pub reel_speed_m_s: f64,
    /// Active elements of each main tether.
    pub elements: Vec<usize>,
    /// Wrap angle: mean rotation of the hub against its tethers' roots, rad (docs/deployment.md).
    pub wrap_angle_rad: f64,
    /// Element splits so far.
    pub splits: u64,
    /// Tether mass still on the reels (main tethers on the hub, auxiliary on the units), kg.
    pub stored_mass_kg: f64,
}

/// A deploying plant in its initial state: the relative equilibrium of the sail at the start
/// length (one element per main tether) placed into the mesh of the full length.
pub(crate) fn build(cfg: &SailConfig) -> Result<Npfem, PlantError> {
    let d = &cfg.deployment;
    let full = cfg.main_tether.length_m;
    let n_main = cfg.mesh.main_tethers;
    let l0 = d.initial_length_m(full);
    let r_s = cfg.hub.attachment_radius_m;
    let aux_full = cfg.aux_length_m();
    let aux0 = aux_full * (l0 + r_s) / (full + r_s);
    let aux_on = cfg.mesh.aux_tethers;
    // The sail at the start length, with the stored tether in the hub and the units.
    let mut start = cfg.clone();
    start.deployment = DeploymentConfig::default();
    start.main_tether.length_m = l0;
    start.mesh.elements_per_main_tether = 1;
    start.aux_tether.length_m = Some(aux0);
    start.masses.hub_kg += n_main as f64 * cfg.main_tether.linear_density_kg_m * (full - l0);
    if aux_on {
        start.masses.remote_unit_kg += cfg.aux_tether.linear_density_kg_m * (aux_full - aux0);
    }
    let small = Npfem::new(&start)?;
    // The full mesh (its own initial shape is not used).
    let mut full_cfg = cfg.clone();
    full_cfg.deployment = DeploymentConfig::default();
    full_cfg.initial.shape = InitialShape::Nominal;
    let mut plant = Npfem::new(&full_cfg)?;
    plant.cfg = cfg.clone();
    plant.equilibrium = small.equilibrium;
    let (mesh, small_mesh) = (&plant.model.mesh, &small.model.mesh);
    plant.pos[0] = small.pos[0];
    plant.vel[0] = small.vel[0];
    for t in 0..n_main {
        let (to, from) = (mesh.remote_unit(t), small_mesh.remote_unit(t));
        plant.pos[to] = small.pos[from];
        plant.vel[to] = small.vel[from];
        for j in 0..mesh.per_aux.saturating_sub(1) {
            let (to, from) = (mesh.aux_node(t, j), small_mesh.aux_node(t, j));
            plant.pos[to] = small.pos[from];
            plant.vel[to] = small.vel[from];
        }
    }
    // The deployed part already moves out at the initial reel speed (radially in the spin
    // plane), so that the remote units do not start from rest against a paying-out reel.
    let dt = cfg.integrator.dt_s;
    let reel_speed = (d.length_at_m(dt, full) - l0) / dt;
    let spin_axis = {
        let h = small
            .model
            .invariants(&small.pos, &small.vel)
            .angular_momentum_nms;
        (h + small
            .rigid_hub
            .as_deref()
            .map_or(DVec3::ZERO, |h| h.spin_angular_momentum_nms()))
        .normalize_or_zero()
    };
    for i in 1..plant.model.mesh.n_nodes {
        let r = plant.pos[i] - plant.pos[0];
        let radial = (r - r.dot(spin_axis) * spin_axis).normalize_or_zero();
        plant.vel[i] += reel_speed * radial;
    }
    let small_hub = small.rigid_hub.as_deref().expect("a rigid-hub start");
    let hub = plant.rigid_hub.as_deref_mut().expect("a rigid-hub plant");
    hub.attitude = small_hub.attitude;
    hub.omega_hub_rad_s = small_hub.omega_hub_rad_s;
    let mut deployment = Deployment::new(cfg, &plant.model, hub, l0, aux0);
    plant.model.mass = deployment_mass_pattern(&plant.model);
    deployment.write_mesh(&mut plant);
    deployment.reset_stowed(&mut plant);
    let factor = Ldlt::factor(&plant.model.mass)?;
    deployment.plan = RefactorPlan::new(&factor, &plant.model.mass);
    plant.model.mass_factor = factor;
    deployment.track_wrap(&mut plant, true);
    plant.deployment = Some(Box::new(deployment));
    Ok(plant)
}

impl Deployment {
    fn new(cfg: &SailConfig, model: &Model, hub: &RigidHub, l0: f64, aux0: f64) -> Deployment {
        let n_m = cfg.mesh.elements_per_main_tether;
        let full = cfg.main_tether.length_m;
        let target = full / n_m as f64;
        let material = |t: &crate::config::MainTetherConfig| TetherMaterial {
            density_kg_m: t.linear_density_kg_m,
            axial_stiffness_n: crate::config::axial_stiffness_n(t.youngs_modulus_pa, t.radius_m),
            kelvin_voigt_s: t.kelvin_voigt_s,
        };
        let a = &cfg.aux_tether;
        let n = model.mesh.n_nodes;
        Deployment {
            cfg: cfg.deployment.clone(),
            full_length_m: full,
            target_element_m: target,
            split_length_m: cfg.deployment.split_factor * target,
            length_m: l0,
            reel_speed_m_s: 0.0,
            active: vec![1; cfg.mesh.main_tethers],
            aux_full_m: cfg.aux_length_m(),
            aux_length_m: aux0,
            full_radius_m: full + cfg.hub.attachment_radius_m,
            attachment_radius_m: cfg.hub.attachment_radius_m,
            main: material(&cfg.main_tether),
            aux: TetherMaterial {
                density_kg_m: a.linear_density_kg_m,
                axial_stiffness_n: crate::config::axial_stiffness_n(
                    a.youngs_modulus_pa,
                    a.radius_m,
                ),
                kelvin_voigt_s: a.kelvin_voigt_s,
            },
            mass_matrix: cfg.mesh.mass_matrix,
            hub_dry_kg: cfg.masses.hub_kg,
            hub_dry_inertia_kg_m2: hub.forces.body.inertia_kg_m2,
            remote_unit_kg: cfg.masses.remote_unit_kg,
            root_angle_rad: vec![0.0; cfg.mesh.main_tethers],
            root_angle_raw_rad: vec![0.0; cfg.mesh.main_tethers],
            splits: 0,
            plan: RefactorPlan::default(),
            momentum: vec![DVec3::ZERO; n],
            solve_work: vec![WorkNode::default(); n],
        }
    }

    /// Root element (innermost active) index along main tether `t`.
    fn root_index(&self, mesh: &crate::mesh::Mesh, t: usize) -> usize {
        mesh.per_main - self.active[t]
    }

    /// Unstretched length of main tether `t`'s root element, m.
    fn root_rest_m(&self, t: usize) -> f64 {
        self.length_m - (self.active[t] - 1) as f64 * self.target_element_m
    }

    /// Main tether mass on each hub reel, kg.
    fn reel_kg(&self) -> f64 {
        self.main.density_kg_m * (self.full_length_m - self.length_m)
    }

    /// Auxiliary tether mass on each remote unit, kg (0 without auxiliary tethers).
    fn aux_stored_kg(&self, mesh: &crate::mesh::Mesh) -> f64 {
        if mesh.per_aux == 0 {
            return 0.0;
        }
        self.aux.density_kg_m * (self.aux_full_m - self.aux_length_m)
    }

    /// The hub's principal inertia with its reels (point masses at the exit points), kg·m².
    fn hub_inertia_kg_m2(&self, attachment_hub_m: &[DVec3]) -> DVec3 {
        let m = self.reel_kg();
        let mut inertia = self.hub_dry_inertia_kg_m2;
        for r in attachment_hub_m {
            inertia += m * DVec3::new(
                r.y * r.y + r.z * r.z,
                r.x * r.x + r.z * r.z,
                r.x * r.x + r.y * r.y,
            );
        }
        inertia
    }

    /// Write every element (both models: the plant's, whose root elements start at the hub
    /// node, and the hub's force model, whose start at the exit points), the point masses,
    /// the lanes, the mass matrix values (pattern of the full deployment) and the hub's
    /// inertia from the deployment state. Allocation-free once the pattern exists.
    fn write_mesh(&self, plant: &mut Npfem) {
        let hub = plant.rigid_hub.as_deref_mut().expect("a rigid-hub plant");
        let n = plant.model.mesh.n_nodes;
        let (n_main, per_main, per_aux) = (
            plant.model.mesh.n_main,
            plant.model.mesh.per_main,
            plant.model.mesh.per_aux,
        );
        let mut stowed = 0;
        for t in 0..n_main {
            let j0 = self.root_index(&plant.model.mesh, t);
            for j in 0..per_main {
                let k = plant.model.mesh.main_element(t, j);
                let inner = |plant_side: bool| -> u32 {
                    if j == 0 || j == j0 {
                        if plant_side { 0 } else { (n + t) as u32 }
                    } else {
                        plant.model.mesh.main_node(t, j - 1) as u32
                    }
                };
                let (node_a_plant, node_a_hub) = (inner(true), inner(false));
                let (rest, material) = if j < j0 {
                    stowed += 1;
                    (STOWED_REST_M, None)
                } else if j == j0 {
                    (self.root_rest_m(t), Some(self.main))
                } else {
                    (self.target_element_m, Some(self.main))
                };
                set_element(&mut plant.model, k, node_a_plant, rest, material);
                set_element(&mut hub.forces.model, k, node_a_hub, rest, material);
            }
            plant.model.mesh.main_root[t] = plant.model.mesh.main_element(t, j0);
            hub.forces.model.mesh.main_root[t] = plant.model.mesh.main_element(t, j0);
        }
        for t in 0..n_main {
            for j in 0..per_aux {
                let k = plant.model.mesh.aux_element(t, j);
                let node_a = plant.model.mesh.node_a[k];
                let rest = self.aux_length_m / per_aux as f64;
                set_element(&mut plant.model, k, node_a, rest, Some(self.aux));
                set_element(&mut hub.forces.model, k, node_a, rest, Some(self.aux));
            }
        }
        plant.model.mesh.stowed_elements = stowed;
        hub.forces.model.mesh.stowed_elements = stowed;
        for k in 0..plant.model.elements.len() {
            hub.forces.buffers.set_element(&hub.forces.model, k);
            plant.scratch.buffers.set_element(&plant.model, k);
        }
        // Point masses: the hub with its reels, the units with their auxiliary reels.
        let hub_kg = self.hub_dry_kg + n_main as f64 * self.reel_kg();
        let unit_kg = self.remote_unit_kg + self.aux_stored_kg(&plant.model.mesh);
        for model in [&mut plant.model, &mut hub.forces.model] {
            model.mesh.point_mass_kg[0] = hub_kg;
            for t in 0..n_main {
                let ru = model.mesh.remote_unit(t);
                model.mesh.point_mass_kg[ru] = unit_kg;
            }
            for (i, m) in model.point_masses.iter_mut() {
                *m = model.mesh.point_mass_kg[*i];
            }
        }
        self.assemble_mass(&mut plant.model);
        hub.forces.body.inertia_kg_m2 = self.hub_inertia_kg_m2(&hub.forces.body.attachment_hub_m);
    }

    /// The mass matrix values from the element table and point masses (pattern kept),
    /// the lumped node masses and the total (stowed nodes' placeholders left out).
    fn assemble_mass(&self, model: &mut Model) {
        let mass = &mut model.mass;
        mass.val.fill(0.0);
        let add = |mass: &mut SymmetricCsr, i: usize, j: usize, v: f64| {
            let at = mass
                .index_of(i, j)
                .expect("entry of the deployment pattern");
            mass.val[at] += v;
        };
        let mesh = &model.mesh;
        for k in 0..mesh.n_elements() {
            let (a, b) = (mesh.node_a[k] as usize, mesh.node_b[k] as usize);
            let m = mesh.linear_density_kg_m[k] * mesh.rest_length_m[k];
            if m == 0.0 {
                continue;
            }
            match self.mass_matrix {
                MassMatrixKind::Consistent => {
                    add(mass, a, a, m / 3.0);
                    add(mass, b, b, m / 3.0);
                    add(mass, a, b, m / 6.0);
                    add(mass, b, a, m / 6.0);
                }
                MassMatrixKind::Lumped => {
                    add(mass, a, a, m / 2.0);
                    add(mass, b, b, m / 2.0);
                }
            }
        }
        for (i, &m) in mesh.point_mass_kg.iter().enumerate() {
            if m > 0.0 {
                add(mass, i, i, m);
            }
        }
        for t in 0..mesh.n_main {
            for j in 0..self.root_index(mesh, t) {
                add(
                    mass,
                    mesh.main_node(t, j),
                    mesh.main_node(t, j),
                    STOWED_PLACEHOLDER_KG,
                );
            }
        }
        for (i, m) in model.node_mass_kg.iter_mut().enumerate() {
            *m = mass.val[mass.row_start[i]..mass.row_start[i + 1]]
                .iter()
                .sum();
        }
        for t in 0..mesh.n_main {
            for j in 0..self.root_index(mesh, t) {
                model.node_mass_kg[mesh.main_node(t, j)] = 0.0;
            }
        }
        model.total_mass_kg = model.node_mass_kg.iter().sum();
    }

    /// Place the stowed nodes at their exit points (1 mm apart along the hub axis), moving
    /// with them.
    fn reset_stowed(&self, plant: &mut Npfem) {
        let hub = plant.rigid_hub.as_deref().expect("a rigid-hub plant");
        let rot = hub.rotation();
        let omega = rot * hub.omega_hub_rad_s;
        let mesh = &plant.model.mesh;
        for t in 0..mesh.n_main {
            let r = rot * hub.forces.body.attachment_hub_m[t];
            let (x, v) = (plant.pos[0] + r, plant.vel[0] + omega.cross(r));
            for j in 0..self.root_index(mesh, t) {
                let i = mesh.main_node(t, j);
                plant.pos[i] = x + ((j + 1) as f64 * STOWED_SPACING_M) * rot.z_axis;
                plant.vel[i] = v;
            }
        }
    }

    /// The new lengths of time `time_s` (the state's), the momentum remap, any splits, the
    /// stowed nodes reset and the wrap angle tracked. Allocation-free.
    pub(crate) fn after_step(&mut self, plant: &mut Npfem) -> Result<(), PlantError> {
        let length = self.cfg.length_at_m(plant.time_s(), self.full_length_m);
        let dl = length - self.length_m;
        self.reel_speed_m_s = dl / plant.dt_s;
        if dl > 0.0 {
            self.pay_out(plant, length)?;
        }
        for t in 0..plant.model.mesh.n_main {
            while self.root_rest_m(t) > self.split_length_m {
                self.split(plant, t)?;
            }
        }
        self.reset_stowed(plant);
        self.track_wrap(plant, false);
        Ok(())
    }

    /// Reel out to `length` (m): the masses move from the reels into the tethers with the
    /// nodal momentum M v kept, and the angular momentum the material carries about the hub,
    /// Δm r × (ω × r), moved from the hub's rotation into the tether (docs/deployment.md).
    fn pay_out(&mut self, plant: &mut Npfem, length: f64) -> Result<(), PlantError> {
        let dm = self.main.density_kg_m * (length - self.length_m);
        plant.model.mass.mul_vec3(&plant.vel, &mut self.momentum);
        let hub = plant.rigid_hub.as_deref().expect("a rigid-hub plant");
        let rot = hub.rotation();
        let omega = rot * hub.omega_hub_rad_s;
        let mesh = &plant.model.mesh;
        let mut kept_by_hub = DVec3::ZERO;
        for t in 0..mesh.n_main {
            let r = rot * hub.forces.body.attachment_hub_m[t];
            let carried = dm * r.cross(omega.cross(r));
            let outer = mesh.main_node(t, self.root_index(mesh, t));
            let d = plant.pos[outer] - plant.pos[0];
            // The material leaves the reel along the tether at the reel speed: the pair
            // (outer node, hub) along d that keeps a uniformly paid-out straight root
            // element's outer node at the reel speed (its consistent mass grows by Δm/3).
            let pay_out = (dm * self.reel_speed_m_s / 3.0) * d.normalize();
            let impulse = carried.cross(d) / d.length_squared() + pay_out;
            self.momentum[outer] += impulse;
            self.momentum[0] -= impulse;
            kept_by_hub += d * (d.dot(carried) / d.length_squared());
        }
        self.length_m = length;
        self.aux_length_m =
            self.aux_full_m * (length + self.attachment_radius_m) / self.full_radius_m;
        self.write_mesh(plant);
        self.refactor(plant)?;
        plant
            .model
            .mass_factor
            .solve_in_place(&mut self.momentum, &mut self.solve_work);
        plant.vel.copy_from_slice(&self.momentum);
        // The hub keeps ω (its inertia fell by what left with ω), plus what the tether
        // could not take.
        let hub = plant.rigid_hub.as_deref_mut().expect("a rigid-hub plant");
        hub.omega_hub_rad_s += rot.transpose() * kept_by_hub / hub.forces.body.inertia_kg_m2;
        Ok(())
    }

    /// Split main tether `t`'s root element: its outer part keeps the target length, the
    /// next stowed node goes onto the straight line exit point → outer node at the new root's
    /// fraction, with the element's velocity field there (docs/deployment.md).
    fn split(&mut self, plant: &mut Npfem, t: usize) -> Result<(), PlantError> {
        let h_before = self.mesh_angular_momentum(plant);
        let mesh = &plant.model.mesh;
        let j0 = self.root_index(mesh, t);
        assert!(j0 > 0, "a root element to split needs a stowed node");
        let (outer, new) = (mesh.main_node(t, j0), mesh.main_node(t, j0 - 1));
        let rest = self.root_rest_m(t);
        let s = (rest - self.target_element_m) / rest;
        let hub = plant.rigid_hub.as_deref().expect("a rigid-hub plant");
        let rot = hub.rotation();
        let exit = plant.pos[0] + rot * hub.forces.body.attachment_hub_m[t];
        plant.pos[new] = exit + s * (plant.pos[outer] - exit);
        plant.vel[new] = (1.0 - s) * plant.vel[0] + s * plant.vel[outer];
        self.active[t] += 1;
        self.splits += 1;
        self.write_mesh(plant);
        self.refactor(plant)?;
        // The root-end approximation's change of angular momentum goes back out of the
        // tether, where it arose: an impulse pair (new node +, hub node −) normal to the
        // line between them (linear momentum kept), whose moment is the change's component
        // normal to that line; the hub's rotation takes only the rest (about nothing for a
        // radial root). Given to the hub's rotation whole, it kicked the hub's spin by a
        // third on the 10 km sail (study 6.4.3) and set the hub ringing against its tethers.
        let change = self.mesh_angular_momentum(plant) - h_before;
        let d = plant.pos[new] - plant.pos[0];
        let impulse = (-change).cross(d) / d.length_squared();
        self.momentum[new] += impulse;
        self.momentum[0] -= impulse;
        plant
            .model
            .mass_factor
            .solve_in_place(&mut self.momentum, &mut self.solve_work);
        plant.vel.copy_from_slice(&self.momentum);
        let kept_by_hub = d * (d.dot(change) / d.length_squared());
        let hub = plant.rigid_hub.as_deref_mut().expect("a rigid-hub plant");
        hub.omega_hub_rad_s -= rot.transpose() * kept_by_hub / hub.forces.body.inertia_kg_m2;
        Ok(())
    }

    /// Split main tether `t`'s root element now, whatever its length (the split rule does it
    /// by itself past `split-factor` target lengths): for checks of the split's
    /// conservation. Refused when the root is not longer than a target element or no node
    /// is left on the reel.
    pub(crate) fn split_now(&mut self, plant: &mut Npfem, t: usize) -> Result<(), String> {
        if self.root_rest_m(t) <= self.target_element_m
            || self.active[t] == plant.model.mesh.per_main
        {
            return Err(format!(
                "main tether {t}: root element {} m, {} of {} elements active",
                self.root_rest_m(t),
                self.active[t],
                plant.model.mesh.per_main
            ));
        }
        self.split(plant, t).map_err(|e| e.to_string())?;
        self.reset_stowed(plant);
        Ok(())
    }

    /// Σ x_i × (M v)_i over the nodes, N·m·s (about the coordinates' origin).
    fn mesh_angular_momentum(&mut self, plant: &Npfem) -> DVec3 {
        plant.model.mass.mul_vec3(&plant.vel, &mut self.momentum);
        plant
            .pos
            .iter()
            .zip(&self.momentum)
            .fold(DVec3::ZERO, |h, (x, p)| h + x.cross(*p))
    }

    fn refactor(&mut self, plant: &mut Npfem) -> Result<(), PlantError> {
        let model = &mut plant.model;
        model.mass_factor.refactor(&model.mass, &mut self.plan)?;
        Ok(())
    }

    /// Follow each root element's in-plane angle from its exit point's radial direction,
    /// unwrapped (`first`: start the count).
    fn track_wrap(&mut self, plant: &mut Npfem, first: bool) {
        let hub = plant.rigid_hub.as_deref().expect("a rigid-hub plant");
        let rot = hub.rotation();
        let axis = rot.z_axis;
        let mesh = &plant.model.mesh;
        for t in 0..mesh.n_main {
            let r_body = hub.forces.body.attachment_hub_m[t];
            let exit = plant.pos[0] + rot * r_body;
            let radial = (rot * DVec3::new(r_body.x, r_body.y, 0.0)).normalize_or_zero();
            let d = plant.pos[mesh.main_node(t, self.root_index(mesh, t))] - exit;
            let inplane = d - d.dot(axis) * axis;
            let raw = radial.cross(inplane).dot(axis).atan2(radial.dot(inplane));
            if first {
                self.root_angle_rad[t] = raw;
            } else {
                let step = raw - self.root_angle_raw_rad[t];
                let step = step - std::f64::consts::TAU * (step / std::f64::consts::TAU).round();
                self.root_angle_rad[t] += step;
            }
            self.root_angle_raw_rad[t] = raw;
        }
    }

    /// Deployed length of every main tether, m.
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// Reel-out speed of the last step, m/s.
    pub fn reel_speed_m_s(&self) -> f64 {
        self.reel_speed_m_s
    }

    /// Active elements of main tether `t`.
    pub fn elements(&self, t: usize) -> usize {
        self.active[t]
    }

    /// Unstretched length of every auxiliary tether, m.
    pub fn aux_length_m(&self) -> f64 {
        self.aux_length_m
    }

    /// Wrap angle: the hub's rotation against its tethers' roots, the mean over the main
    /// tethers, unwrapped, rad (positive when the hub leads).
    pub fn wrap_angle_rad(&self) -> f64 {
        -self.root_angle_rad.iter().sum::<f64>() / self.root_angle_rad.len() as f64
    }

    /// Time at which the tethers reach their full length, s.
    pub fn end_time_s(&self) -> f64 {
        self.cfg.end_time_s(self.full_length_m)
    }

    /// Fill the `deploy_*` fields of the bus state (`deploying` = 1): lengths, element
    /// counts, reel speed, the sail's spin rate about `spin_axis` (unit, the total angular
    /// momentum's direction), wrap angle and splits. Allocation-free.
    pub(crate) fn write_state(
        &self,
        mesh: &crate::mesh::Mesh,
        pos: &[DVec3],
        vel: &[DVec3],
        spin_axis: DVec3,
        state: &mut esail_bus::PlantState,
    ) {
        clear_state(state);
        state.deploying = 1;
        let mut spin_sum = 0.0;
        for t in 0..mesh.n_main.min(esail_bus::MAX_MAIN_TETHERS) {
            state.deploy_main_length_m[t] = self.length_m;
            state.deploy_main_elements[t] = self.active[t] as u32;
            if mesh.per_aux > 0 {
                state.deploy_aux_length_m[t] = self.aux_length_m;
            }
            let ru = mesh.remote_unit(t);
            let (r, v) = (pos[ru] - pos[0], vel[ru] - vel[0]);
            let r = r - r.dot(spin_axis) * spin_axis;
            spin_sum += r.cross(v).dot(spin_axis) / r.length_squared();
        }
        state.deploy_reel_speed_m_s = self.reel_speed_m_s;
        state.deploy_sail_spin_rate_rad_s = spin_sum / mesh.n_main as f64;
        state.deploy_wrap_angle_rad = self.wrap_angle_rad();
        state.deploy_splits = self.splits;
    }

    /// The diagnostics (allocates).
    pub fn diagnostics(&self, n_aux: usize) -> DeploymentDiagnostics {
        let n = self.active.len();
        DeploymentDiagnostics {
            length_m: vec![self.length_m; n],
            aux_length_m: vec![self.aux_length_m; n_aux],
            reel_speed_m_s: self.reel_speed_m_s,
            elements: self.active.clone(),
            wrap_angle_rad: self.wrap_angle_rad(),
            splits: self.splits,
            stored_mass_kg: n as f64 * self.reel_kg()
                + if n_aux > 0 {
                    n as f64 * self.aux.density_kg_m * (self.aux_full_m - self.aux_length_m)
                } else {
                    0.0
                },
        }
    }
}

/// The `deploy_*` fields of a bus state for fixed-length tethers: `deploying` = 0, zeros.
pub(crate) fn clear_state(state: &mut esail_bus::PlantState) {
    state.deploying = 0;
    state.reserved_deploy = 0;
    state.deploy_main_length_m = [0.0; esail_bus::MAX_MAIN_TETHERS];
    state.deploy_aux_length_m = [0.0; esail_bus::MAX_MAIN_TETHERS];
    state.deploy_reel_speed_m_s = 0.0;
    state.deploy_sail_spin_rate_rad_s = 0.0;
    state.deploy_wrap_angle_rad = 0.0;
    state.deploy_splits = 0;
    state.deploy_main_elements = [0; esail_bus::MAX_MAIN_TETHERS];
}

/// Element `k` of `model`: first node `node_a`, unstretched length `rest_m`, the material or
/// `None` for a stowed element (no stiffness, no mass).
fn set_element(
    model: &mut Model,
    k: usize,
    node_a: u32,
    rest_m: f64,
    material: Option<TetherMaterial>,
) {
    let m = material.unwrap_or(TetherMaterial {
        density_kg_m: 0.0,
        axial_stiffness_n: 0.0,
        kelvin_voigt_s: 0.0,
    });
    let mesh = &mut model.mesh;
    mesh.node_a[k] = node_a;
    mesh.rest_length_m[k] = rest_m;
    mesh.axial_stiffness_n[k] = m.axial_stiffness_n;
    mesh.linear_density_kg_m[k] = m.density_kg_m;
    mesh.kelvin_voigt_s[k] = m.kelvin_voigt_s;
    model.elements[k] = ElementRecord {
        node_a,
        node_b: mesh.node_b[k],
        rest_length_m: rest_m,
        inv_rest_length: 1.0 / rest_m,
        axial_stiffness_n: m.axial_stiffness_n,
        damping_n_s: m.axial_stiffness_n * m.kelvin_voigt_s,
    };
}

/// The mass-matrix pattern of a deploying sail: the mesh's, plus the hub node coupled with
/// every node of every main tether (each may become a root element's outer node).
pub(crate) fn deployment_mass_pattern(model: &Model) -> SymmetricCsr {
    let mesh = &model.mesh;
    let mut triplets: Vec<(usize, usize, f64)> = (0..mesh.n_nodes).map(|i| (i, i, 0.0)).collect();
    for k in 0..mesh.n_elements() {
        triplets.push((mesh.node_a[k] as usize, mesh.node_b[k] as usize, 0.0));
    }
    for t in 0..mesh.n_main {
        for j in 0..mesh.per_main {
            triplets.push((0, mesh.main_node(t, j), 0.0));
        }
    }
    SymmetricCsr::from_triplets(mesh.n_nodes, &triplets)
}
