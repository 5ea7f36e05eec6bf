//! One RK4 step of the rigid-hub model: the nodes as in the NPFEM model, the hub attitude
//! (quaternion and body rates) in the same stages.

use super::RigidHub;
use crate::actuation::ActuatorInput;
use crate::dynamics::{ForceTotals, Model, TidalFrame};
use crate::math::{DMat3, DVec3, MU_SUN_M3_S2};
use crate::plant::{Plant, PlantError};
use glam::{DQuat, DVec4};

/// Loads on the hub of one force evaluation, S axes.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct HubLoads {
    /// Force of the root elements on the attachment points, N.
    pub tether_force_n: DVec3,
    /// Their torque about the hub centre of mass, N·m.
    pub tether_torque_nm: DVec3,
    /// Gravity-gradient torque (3.67), N·m.
    pub gravity_gradient_nm: DVec3,
    /// The hub-torque command after clamping, N·m.
    pub applied_nm: DVec3,
}

impl RigidHub {
    /// Forces at the state in `self.pos[..n]`, `self.vel[..n]` with the hub at attitude
    /// `attitude` (unit) and body rates `omega_hub`: attachment points placed, forces into
    /// `self.acc` (the root forces added to node 0), tensions into `self.buffers`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn evaluate(
        &mut self,
        n: usize,
        frame: &TidalFrame,
        helio_hub_m: DVec3,
        wind_speed_m_s: f64,
        input: &ActuatorInput,
        attitude: DQuat,
        omega_hub: DVec3,
    ) -> (ForceTotals, HubLoads) {
        let rot = DMat3::from_quat(attitude);
        let omega = rot * omega_hub;
        let (hub_x, hub_v) = (self.pos[0], self.vel[0]);
        for (t, r_body) in self.body.attachment_hub_m.iter().enumerate() {
            let r = rot * *r_body;
            self.pos[n + t] = hub_x + r;
            self.vel[n + t] = hub_v + omega.cross(r);
        }
        let totals = self.force_model.forces(
            frame,
            &self.pos,
            &self.vel,
            wind_speed_m_s,
            input,
            &mut self.acc,
            &mut self.buffers,
        );
        let mut loads = HubLoads::default();
        for t in 0..self.body.attachment_hub_m.len() {
            let f = self.acc[n + t];
            loads.tether_force_n += f;
            loads.tether_torque_nm += (self.pos[n + t] - hub_x).cross(f);
        }
        self.acc[0] += loads.tether_force_n;
        let distance = helio_hub_m.length();
        let u = helio_hub_m / distance;
        let inertia = rot * DMat3::from_diagonal(self.body.inertia_kg_m2) * rot.transpose();
        loads.gravity_gradient_nm =
            3.0 * MU_SUN_M3_S2 / (distance * distance * distance) * u.cross(inertia * u);
        loads.applied_nm = self.body.clamp_torque(input.hub_torque_nm);
        (totals, loads)
    }

    /// Time derivatives at one stage: node accelerations into `self.acc[..n]`; returns
    /// (dq/dt, dω/dt in the hub frame).
    #[allow(clippy::too_many_arguments)]
    fn derivative(
        &mut self,
        model: &Model,
        frame: &TidalFrame,
        helio_ref_m: DVec3,
        wind_speed_m_s: f64,
        input: &ActuatorInput,
        q: DVec4,
        omega_hub: DVec3,
    ) -> (DVec4, DVec3) {
        let n = model.mesh.n_nodes;
        let unit = DQuat::from_vec4(q).normalize();
        let helio_hub = helio_ref_m + self.pos[0];
        let (_, loads) = self.evaluate(n, frame, helio_hub, wind_speed_m_s, input, unit, omega_hub);
        let work = &mut self.buffers.solve_work;
        if model.gravity == crate::config::GravityModel::Nodal {
            // The nodal tidal field (two nodes at a time) is added as each node's solution is
            // stored, as the NPFEM model does.
            let tidal = &mut self.buffers.tidal_m_s2[..n];
            frame.tidal_into(&self.pos[..n], tidal);
            model
                .mass_factor
                .solve_in_place_then(&mut self.acc, work, |i, a| a + tidal[i]);
        } else {
            model.mass_factor.solve_in_place(&mut self.acc, work);
        }
        let torque_s = loads.tether_torque_nm + loads.gravity_gradient_nm + loads.applied_nm;
        let torque_hub = unit.inverse() * torque_s;
        let inertia = self.body.inertia_kg_m2;
        let omega_dot = (torque_hub - omega_hub.cross(inertia * omega_hub)) / inertia;
        // dq/dt = ½ q ⊗ (ω, 0) with body rates.
        let q_dot =
            0.5 * DVec4::from(unit * DQuat::from_xyzw(omega_hub.x, omega_hub.y, omega_hub.z, 0.0));
        (q_dot, omega_dot)
    }

    /// One RK4 step of `plant` (whose hub this is) with `input`; same contract as
    /// [`Plant::step`].
    pub(crate) fn step(
        &mut self,
        plant: &mut Plant,
        input: &ActuatorInput,
    ) -> Result<(), PlantError> {
        let n_main = plant.model.mesh.n_main;
        if input.n_main() != n_main || input.ru_force_n.len() != n_main {
            return Err(PlantError::InputSize {
                expected: n_main,
                got: input.n_main(),
            });
        }
        plant.faults.apply(input, &mut plant.applied);
        let model = &plant.model;
        let n = model.mesh.n_nodes;
        let h = plant.dt_s;
        let t0 = plant.time_s();
        let (stage_ref, next_ref) = plant.reference.rk4_stage_positions(h);
        let stage_time = [t0, t0 + 0.5 * h, t0 + 0.5 * h, t0 + h];
        let stage_factor = [0.5 * h, 0.5 * h, h, 0.0];
        let weight = [1.0, 2.0, 2.0, 1.0];
        self.pos[..n].copy_from_slice(&plant.pos);
        self.vel[..n].copy_from_slice(&plant.vel);
        let (q0, w0) = (DVec4::from(self.attitude), self.omega_hub_rad_s);
        let (mut q, mut w) = (q0, w0);
        let (mut sum_q, mut sum_w) = (DVec4::ZERO, DVec3::ZERO);
        for stage in 0..4 {
            let frame = TidalFrame::new(stage_ref[stage]);
            let wind = plant
                .wind_override_m_s
                .unwrap_or_else(|| plant.wind.speed_m_s(stage_time[stage]));
            let (q_dot, w_dot) =
                self.derivative(model, &frame, stage_ref[stage], wind, &plant.applied, q, w);
            let (wt, f) = (weight[stage], stage_factor[stage]);
            sum_q += wt * q_dot;
            sum_w += wt * w_dot;
            q = q0 + f * q_dot;
            w = w0 + f * w_dot;
            for i in 0..n {
                let (sv, a) = (self.vel[i], self.acc[i]);
                if stage == 0 {
                    self.sum_vel[i] = sv;
                    self.sum_acc[i] = a;
                } else {
                    self.sum_vel[i] += wt * sv;
                    self.sum_acc[i] += wt * a;
                }
                if stage < 3 {
                    self.pos[i] = plant.pos[i] + f * sv;
                    self.vel[i] = plant.vel[i] + f * a;
                }
            }
        }
        let sixth = h / 6.0;
        let mut check = 0.0;
        for i in 0..n {
            self.pos[i] = plant.pos[i] + sixth * self.sum_vel[i];
            self.vel[i] = plant.vel[i] + sixth * self.sum_acc[i];
            check += self.pos[i].element_sum() + self.vel[i].element_sum();
        }
        let q_next = q0 + sixth * sum_q;
        let w_next = w0 + sixth * sum_w;
        check += q_next.element_sum() + w_next.element_sum();
        if !check.is_finite() {
            let node = (0..n)
                .find(|&i| !(self.pos[i].is_finite() && self.vel[i].is_finite()))
                .unwrap_or(0);
            return Err(PlantError::NonFinite {
                step: plant.step_index,
                time_s: t0,
                node,
                element: model.mesh.element_at_node(node),
            });
        }
        plant.pos.copy_from_slice(&self.pos[..n]);
        plant.vel.copy_from_slice(&self.vel[..n]);
        self.attitude = DQuat::from_vec4(q_next).normalize();
        self.omega_hub_rad_s = w_next;
        plant.reference = next_ref;
        plant.step_index += 1;
        if plant.pos[0].length() > plant.cfg.integrator.recenter_distance_m {
            recenter(plant);
        }
        Ok(())
    }

    /// Forces and hub loads at a plant state (positions, velocities, heliocentric reference
    /// position) with the current attitude, for `write_state` and the diagnostics; element
    /// tensions into `tension_out` (the plant's scratch space, as the NPFEM model does).
    pub(crate) fn evaluate_at(
        &mut self,
        (pos, vel, helio_ref_m): (&[DVec3], &[DVec3], DVec3),
        wind_speed_m_s: f64,
        input: &ActuatorInput,
        tension_out: &mut [f64],
    ) -> (ForceTotals, HubLoads) {
        let n = pos.len();
        self.pos[..n].copy_from_slice(pos);
        self.vel[..n].copy_from_slice(vel);
        let frame = TidalFrame::new(helio_ref_m);
        let (attitude, omega) = (self.attitude, self.omega_hub_rad_s);
        let helio_hub = helio_ref_m + pos[0];
        let result = self.evaluate(n, &frame, helio_hub, wind_speed_m_s, input, attitude, omega);
        tension_out.copy_from_slice(&self.buffers.tension_n);
        result
    }
}

/// Move the reference point onto the hub (as the NPFEM plant does; attitude unaffected).
fn recenter(plant: &mut Plant) {
    let (dx, dv) = (plant.pos[0], plant.vel[0]);
    plant.reference.shift(dx, dv);
    for (p, v) in plant.pos.iter_mut().zip(plant.vel.iter_mut()) {
        *p -= dx;
        *v -= dv;
    }
    plant.recenterings += 1;
}
