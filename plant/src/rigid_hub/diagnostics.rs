//! Diagnostics of the rigid hub (physics.md section 4 outputs, study 3.81–3.84): hub rates in
//! its own frame, nutation, in-plane libration of every main tether, centres of mass and of
//! thrust, and the torques on the hub and on the sail.

use crate::forces::ForceTotals;
use crate::math::DVec3;
use crate::plant::Npfem;

/// What the rigid-hub model can tell about the hub. Allocates (the libration per tether):
/// for logs and checks, not for the hot loop ([`HubLoadsNow`] and the bus state are
/// allocation-free). Vectors are in S axes unless named otherwise;
/// positions are relative to the hub centre of mass.
#[derive(Debug, Clone, PartialEq)]
pub struct HubDiagnostics {
    /// Hub angular velocity in the hub frame (z along the hub axis), rad/s.
    pub angular_velocity_hub_rad_s: DVec3,
    /// Hub axis (unit), S axes.
    pub hub_axis: DVec3,
    /// Spin axis n: unit vector along the total angular momentum about the centre of mass
    /// (tethers, remote units and the hub's rotation).
    pub spin_axis: DVec3,
    /// Nutation: angle between the hub axis and n, deg.
    pub nutation_deg: f64,
    /// In-plane libration of each main tether, deg: the signed angle, about the hub axis and
    /// in the hub's plane normal to it, from the hub-fixed radial direction of the
    /// attachment point to the chord attachment point → remote unit (positive with the
    /// spin).
    pub libration_deg: Vec<f64>,
    /// Centres of mass and thrust, the thrust and the torques on the hub and the sail.
    pub loads: HubLoadsNow,
    /// Total angular momentum about the centre of mass, hub rotation included, N·m·s.
    pub angular_momentum_total_nms: DVec3,
    /// Internal energy: kinetic about the centre of mass (hub rotation included) plus the
    /// strain energy with the roots at the attachment points, J.
    pub energy_internal_j: f64,
}

/// The loads on the rigid hub and the sail at one state (physics.md §4, 3.81–3.84):
/// allocation-free, what the bus state carries. Positions are relative to the hub centre of
/// mass, vectors in S axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HubLoadsNow {
    /// Centre of mass of the whole sail, m.
    pub centre_of_mass_m: DVec3,
    /// Centre of thrust (3.81), m: the centroid of the propulsive nodal forces weighted by
    /// their magnitudes, Σ|F_k| x_k / Σ|F_k| (the centre of mass when there is no thrust).
    pub centre_of_thrust_m: DVec3,
    /// Total propulsive force, N.
    pub thrust_n: DVec3,
    /// Propulsive disturbance torque (3.83), (centre of thrust − centre of mass) × thrust, N·m.
    pub disturbance_torque_nm: DVec3,
    /// The exact propulsive torque about the centre of mass, Σ (x_k − x_cm) × F_k, N·m.
    pub propulsive_torque_cm_nm: DVec3,
    /// Tether-tension torque on the hub about its centre of mass (3.84),
    /// Σ R r_i × T_i ê_i over the root elements, N·m.
    pub tether_torque_nm: DVec3,
    /// Gravity-gradient torque on the hub (3.67), N·m.
    pub gravity_gradient_torque_nm: DVec3,
    /// Hub torque applied (the command after clamping), N·m.
    pub applied_torque_nm: DVec3,
}

impl Npfem {
    /// The loads on the rigid hub and the sail at the current state; `None` for the lumped
    /// hub. Allocation-free; evaluates the forces twice (uncharged, then charged: their
    /// difference is the propulsive nodal force), which leaves the charged evaluation's
    /// attachment points and tensions in place as `evaluate_now` would.
    pub fn hub_loads(&mut self) -> Option<HubLoadsNow> {
        self.hub_loads_now().map(|(loads, _)| loads)
    }

    /// The forces at the current state (as `evaluate_now`) and, with the rigid hub, its
    /// loads from the same charged evaluation: what `write_state` needs, evaluated once.
    pub(crate) fn evaluate_with_hub_loads(&mut self) -> (ForceTotals, Option<HubLoadsNow>) {
        match self.hub_loads_now() {
            Some((loads, totals)) => (totals, Some(loads)),
            None => (self.evaluate_now(), None),
        }
    }

    /// The hub loads and the charged evaluation's totals; `None` for the lumped hub.
    fn hub_loads_now(&mut self) -> Option<(HubLoadsNow, ForceTotals)> {
        let wind = self.solar_wind_speed_m_s();
        let hub = self.rigid_hub.as_deref_mut()?;
        let n = self.model.mesh.n_nodes;
        let helio_ref = self.reference.pos_m.value();
        let state = (self.pos.as_slice(), self.vel.as_slice(), helio_ref);
        let tensions = &mut self.scratch.buffers.tension_n;
        let _ = hub.evaluate_at(state, 0.0, &self.applied, tensions);
        hub.quiet_acc.copy_from_slice(&hub.acc);
        let (totals, loads) = hub.evaluate_at(state, wind, &self.applied, tensions);
        let (x0, mesh) = (self.pos[0], &self.model.mesh);
        let cm = self.model.invariants(&self.pos, &self.vel).centre_of_mass_m - x0;
        // Propulsive nodal forces: the charged evaluation minus the uncharged one, on every
        // node but the hub centre (whose entry holds the root forces' sum).
        let (mut weight, mut centroid, mut torque_cm) = (0.0, DVec3::ZERO, DVec3::ZERO);
        for ((charged, uncharged), at) in hub.acc.iter().zip(&hub.quiet_acc).zip(&hub.pos).skip(1) {
            let f = *charged - *uncharged;
            let x = *at - x0;
            weight += f.length();
            centroid += f.length() * x;
            torque_cm += (x - cm).cross(f);
        }
        let centre_of_thrust = if weight > 0.0 { centroid / weight } else { cm };
        let mut tether_torque = DVec3::ZERO;
        for t in 0..mesh.n_main {
            let (k, att) = (mesh.root_element(t), hub.pos[n + t]);
            let el = &hub.forces.model.elements[k];
            let root_dir = (hub.pos[el.node_b as usize] - att).normalize_or_zero();
            tether_torque += (att - x0).cross(self.scratch.buffers.tension_n[k] * root_dir);
        }
        let now = HubLoadsNow {
            centre_of_mass_m: cm,
            centre_of_thrust_m: centre_of_thrust,
            thrust_n: totals.thrust_n,
            disturbance_torque_nm: (centre_of_thrust - cm).cross(totals.thrust_n),
            propulsive_torque_cm_nm: torque_cm,
            tether_torque_nm: tether_torque,
            gravity_gradient_torque_nm: loads.gravity_gradient_nm,
            applied_torque_nm: loads.applied_nm,
        };
        Some((now, totals))
    }

    /// The rigid hub's diagnostics at the current state; `None` for the lumped-hub model.
    /// Re-evaluates the forces (hence `&mut`).
    pub fn hub_diagnostics(&mut self) -> Option<HubDiagnostics> {
        let (loads, _) = self.hub_loads_now()?;
        let hub = self.rigid_hub.as_deref()?;
        let mesh = &self.model.mesh;
        let inv = self.model.invariants(&self.pos, &self.vel);
        let h_total = inv.angular_momentum_nms + hub.spin_angular_momentum_nms();
        let spin_axis = h_total.normalize_or_zero();
        let rot = hub.rotation();
        let hub_axis = rot.z_axis;
        let libration_deg = (0..mesh.n_main)
            .map(|t| libration_rad(hub, rot, &self.pos, mesh, t).to_degrees())
            .collect();
        let strain = hub.forces.model.strain_energy_j(&hub.pos);
        let diagnostics = HubDiagnostics {
            angular_velocity_hub_rad_s: hub.omega_hub_rad_s,
            hub_axis,
            spin_axis,
            nutation_deg: angle_rad(hub_axis, spin_axis).to_degrees(),
            libration_deg,
            loads,
            angular_momentum_total_nms: h_total,
            energy_internal_j: inv.kinetic_j + hub.rotational_energy_j() + strain,
        };
        Some(diagnostics)
    }
}

impl Npfem {
    /// Hub angular velocity in the hub frame (z along the hub axis), rad/s; `None` for the
    /// lumped hub. Cheap (no force evaluation): for control loops.
    pub fn hub_angular_velocity_rad_s(&self) -> Option<DVec3> {
        self.rigid_hub.as_ref().map(|hub| hub.omega_hub_rad_s)
    }

    /// Hub axis (unit), S axes; `None` for the lumped hub. Cheap.
    pub fn hub_axis(&self) -> Option<DVec3> {
        self.rigid_hub.as_ref().map(|hub| hub.rotation().z_axis)
    }

    /// The rigid hub's parameters (inertia, attachment points, torque limit); `None` for the
    /// lumped hub.
    pub fn hub_body(&self) -> Option<&super::HubBody> {
        self.rigid_hub.as_ref().map(|hub| &hub.forces.body)
    }
}

/// In-plane libration of main tether `t`, rad: the signed angle about the hub axis from the
/// hub-fixed radial direction of its attachment point to the chord attachment point → remote
/// unit. Reads the attachment points placed by the last force evaluation.
fn libration_rad(
    hub: &super::RigidHub,
    rot: glam::DMat3,
    pos: &[DVec3],
    mesh: &crate::mesh::Mesh,
    t: usize,
) -> f64 {
    let hub_axis = rot.z_axis;
    let att = hub.pos[mesh.n_nodes + t];
    let r_body = hub.forces.body.attachment_hub_m[t];
    let radial = (rot * DVec3::new(r_body.x, r_body.y, 0.0)).normalize_or_zero();
    let chord = pos[mesh.remote_unit(t)] - att;
    let inplane = chord - chord.dot(hub_axis) * hub_axis;
    radial
        .cross(inplane)
        .dot(hub_axis)
        .atan2(radial.dot(inplane))
}

impl Npfem {
    /// Fill the rigid-hub fields of the bus state (`rigid_hub`, `hub_axis`,
    /// `hub_angular_velocity_hub_rad_s`, `nutation_rad` about `spin_axis`, `libration_rad`,
    /// and `loads`, from [`Plant::evaluate_with_hub_loads`]); zeros for the lumped hub.
    /// Allocation-free; call after that evaluation (it reads the attachment points it placed).
    pub(crate) fn write_hub_state(
        &self,
        loads: Option<HubLoadsNow>,
        spin_axis: DVec3,
        state: &mut esail_bus::PlantState,
    ) {
        state.reserved_hub = 0;
        state.libration_rad = [0.0; esail_bus::MAX_MAIN_TETHERS];
        let (Some(loads), Some(hub)) = (loads, &self.rigid_hub) else {
            state.rigid_hub = 0;
            state.hub_axis = [0.0; 3];
            state.hub_angular_velocity_hub_rad_s = [0.0; 3];
            state.nutation_rad = 0.0;
            state.centre_of_mass_m = [0.0; 3];
            state.centre_of_thrust_m = [0.0; 3];
            state.disturbance_torque_nm = [0.0; 3];
            state.tether_torque_nm = [0.0; 3];
            state.gravity_gradient_torque_nm = [0.0; 3];
            return;
        };
        state.centre_of_mass_m = loads.centre_of_mass_m.to_array();
        state.centre_of_thrust_m = loads.centre_of_thrust_m.to_array();
        state.disturbance_torque_nm = loads.disturbance_torque_nm.to_array();
        state.tether_torque_nm = loads.tether_torque_nm.to_array();
        state.gravity_gradient_torque_nm = loads.gravity_gradient_torque_nm.to_array();
        let rot = hub.rotation();
        state.rigid_hub = 1;
        state.hub_axis = rot.z_axis.to_array();
        state.hub_angular_velocity_hub_rad_s = hub.omega_hub_rad_s.to_array();
        state.nutation_rad = angle_rad(rot.z_axis, spin_axis);
        let mesh = &self.model.mesh;
        for t in 0..mesh.n_main.min(esail_bus::MAX_MAIN_TETHERS) {
            state.libration_rad[t] = libration_rad(hub, rot, &self.pos, mesh, t);
        }
    }
}

/// Angle between two vectors, rad, accurate for tiny angles (atan2 of |a × b| and a · b).
fn angle_rad(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

impl Npfem {
    /// With the rigid hub, complete the NPFEM invariants of the current state: the hub's
    /// rotation added to the angular momentum and the kinetic energy, and the strain energy
    /// taken with the roots at the attachment points. Reads the attachment points placed by
    /// the last force evaluation, so call it after `evaluate_now`. No-op for the lumped hub;
    /// allocation-free.
    pub(crate) fn include_rigid_hub(&self, inv: &mut crate::invariants::Invariants) {
        if let Some(hub) = &self.rigid_hub {
            inv.angular_momentum_nms += hub.spin_angular_momentum_nms();
            inv.kinetic_j += hub.rotational_energy_j();
            inv.strain_j = hub.forces.model.strain_energy_j(&hub.pos);
        }
    }
}
