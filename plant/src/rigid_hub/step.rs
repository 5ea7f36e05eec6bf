//! The rigid-hub model's time derivative for the integrator ([`crate::integrator`]): the
//! nodes as in the NPFEM model, the hub attitude (quaternion and body rates) as the
//! first-order part of the state, in the same stages.

use super::{HubForces, RigidHub};
use crate::actuation::ActuatorInput;
use crate::dynamics::StepContext;
use crate::forces::ForceTotals;
use crate::integrator::{Dynamics, ExtraState, Stage};
use crate::math::{DMat3, DVec3, MU_SUN_M3_S2};
use crate::model::Model;
use crate::tidal::TidalFrame;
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

/// Node positions, velocities and forces of one evaluation: the n nodes, then the
/// attachment points (the force model's node count).
pub(crate) type Points<'a> = (&'a mut [DVec3], &'a mut [DVec3], &'a mut [DVec3]);

impl HubForces {
    /// Forces at the state in `pos[..n]`, `vel[..n]` with the hub at attitude `attitude`
    /// (unit) and body rates `omega_hub`: attachment points placed into `pos[n..]`,
    /// `vel[n..]`, forces into `force` (the root forces added to node 0), tensions into
    /// `self.buffers`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn evaluate(
        &mut self,
        (pos, vel, force): Points<'_>,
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
        let (hub_x, hub_v) = (pos[0], vel[0]);
        for (t, r_body) in self.body.attachment_hub_m.iter().enumerate() {
            let r = rot * *r_body;
            pos[n + t] = hub_x + r;
            vel[n + t] = hub_v + omega.cross(r);
        }
        let totals = self.model.forces(
            frame,
            pos,
            vel,
            wind_speed_m_s,
            input,
            force,
            &mut self.buffers,
        );
        let mut loads = HubLoads::default();
        for t in 0..self.body.attachment_hub_m.len() {
            let f = force[n + t];
            loads.tether_force_n += f;
            loads.tether_torque_nm += (pos[n + t] - hub_x).cross(f);
        }
        force[0] += loads.tether_force_n;
        let distance = helio_hub_m.length();
        let u = helio_hub_m / distance;
        let inertia = rot * DMat3::from_diagonal(self.body.inertia_kg_m2) * rot.transpose();
        loads.gravity_gradient_nm =
            3.0 * MU_SUN_M3_S2 / (distance * distance * distance) * u.cross(inertia * u);
        loads.applied_nm = self.body.clamp_torque(input.hub_torque_nm);
        (totals, loads)
    }
}

/// An attitude: quaternion components (x, y, z, w, not normalised during the stages) and
/// body rates, rad/s (the rigid hub's first-order state).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Attitude {
    /// Quaternion (hub frame → S) as a 4-vector.
    pub q: DVec4,
    /// Angular velocity in the hub frame, rad/s.
    pub omega: DVec3,
}

impl ExtraState for Attitude {
    const ZERO: Self = Attitude {
        q: DVec4::ZERO,
        omega: DVec3::ZERO,
    };
    #[inline(always)]
    fn add_scaled(self, f: f64, slope: Self) -> Self {
        Attitude {
            q: self.q + f * slope.q,
            omega: self.omega + f * slope.omega,
        }
    }
    #[inline(always)]
    fn element_sum(self) -> f64 {
        self.q.element_sum() + self.omega.element_sum()
    }
}

/// The rigid-hub model during one step, as the integrator sees it: the plant's mesh and
/// mass matrix, the hub, and the step's reference orbit, wind and input.
pub(crate) struct RigidHubDynamics<'a> {
    pub model: &'a Model,
    pub hub: &'a mut RigidHub,
    pub ctx: StepContext<'a>,
}

impl RigidHub {
    /// The first-order part of the integrated state: attitude and body rates.
    pub(crate) fn attitude_state(&self) -> Attitude {
        Attitude {
            q: DVec4::from(self.attitude),
            omega: self.omega_hub_rad_s,
        }
    }
}

impl Dynamics for RigidHubDynamics<'_> {
    type Extra = Attitude;

    /// Node accelerations into `acc[..n]` (attachment points into `pos[n..]`, `vel[n..]`,
    /// their forces into `acc[n..]`); returns (dq/dt, dω/dt in the hub frame).
    fn derivative(
        &mut self,
        stage: Stage,
        pos: &mut [DVec3],
        vel: &mut [DVec3],
        extra: Attitude,
        acc: &mut [DVec3],
    ) -> Attitude {
        let model = self.model;
        let n = model.mesh.n_nodes;
        let helio_ref_m = self.ctx.reference_m(stage);
        let frame = TidalFrame::new(helio_ref_m);
        let wind_speed_m_s = self.ctx.wind_m_s(stage);
        let omega_hub = extra.omega;
        let unit = DQuat::from_vec4(extra.q).normalize();
        let helio_hub = helio_ref_m + pos[0];
        let forces = &mut self.hub.forces;
        let (_, loads) = forces.evaluate(
            (&mut *pos, vel, &mut *acc),
            n,
            &frame,
            helio_hub,
            wind_speed_m_s,
            self.ctx.input,
            unit,
            omega_hub,
        );
        let work = &mut forces.buffers.solve_work;
        if model.gravity == crate::config::GravityModel::Nodal {
            // The nodal tidal field (in SIMD lanes) is added as each node's solution is
            // stored, as the NPFEM model does.
            let tidal = &mut forces.buffers.tidal_m_s2[..n];
            frame.tidal_into(model.simd_path(), &pos[..n], tidal);
            model
                .mass_factor
                .solve_in_place_then(acc, work, |i, a| a + tidal[i]);
        } else {
            model.mass_factor.solve_in_place(acc, work);
        }
        let torque_s = loads.tether_torque_nm + loads.gravity_gradient_nm + loads.applied_nm;
        let torque_hub = unit.inverse() * torque_s;
        let inertia = forces.body.inertia_kg_m2;
        let omega_dot = (torque_hub - omega_hub.cross(inertia * omega_hub)) / inertia;
        // dq/dt = ½ q ⊗ (ω, 0) with body rates.
        let q_dot =
            0.5 * DVec4::from(unit * DQuat::from_xyzw(omega_hub.x, omega_hub.y, omega_hub.z, 0.0));
        Attitude {
            q: q_dot,
            omega: omega_dot,
        }
    }

    /// The attitude normalised (no constraint drift), the reference orbit advanced and
    /// re-centred on the hub when it is far (attitude unaffected).
    fn after_step(&mut self, pos: &mut [DVec3], vel: &mut [DVec3], extra: Attitude) {
        self.hub.attitude = DQuat::from_vec4(extra.q).normalize();
        self.hub.omega_hub_rad_s = extra.omega;
        self.ctx.advance(pos, vel);
    }
}

impl RigidHub {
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
        let points = (&mut self.pos[..], &mut self.vel[..], &mut self.acc[..]);
        let result = self.forces.evaluate(
            points,
            n,
            &frame,
            helio_hub,
            wind_speed_m_s,
            input,
            attitude,
            omega,
        );
        tension_out.copy_from_slice(&self.forces.buffers.tension_n);
        result
    }
}
