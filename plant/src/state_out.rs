//! Filling the bus payload [`esail_bus::PlantState`] from the plant, in place.

use crate::plant::Npfem;
use esail_bus::PlantState;

impl Npfem {
    /// Fill every field of `state` except `header`, `counters`, `watchdog_active` and the
    /// loop-timing fields (the process owns those). Allocation-free: the ~100 KiB payload is written where it lies
    /// (a loaned shared-memory sample). Takes `&mut self` because it re-evaluates the forces
    /// at the current state in the plant's scratch space.
    pub fn write_state(&mut self, state: &mut PlantState) {
        let (totals, hub_loads) = self.evaluate_with_hub_loads();
        let mesh = &self.model.mesh;
        let n = mesh.n_nodes.min(esail_bus::MAX_NODES);
        state.n_main = mesh.n_main as u32;
        state.n_nodes = n as u32;
        state.dt_s = self.dt_s;
        state.hub_pos_helio_m = self.hub_position_helio_m().to_array();
        state.hub_vel_helio_m_s = self.hub_velocity_helio_m_s().to_array();
        let (x0, v0) = (self.pos[0], self.vel[0]);
        for i in 0..n {
            state.node_pos_rel_hub_m[i] = (self.pos[i] - x0).to_array();
            state.node_vel_rel_hub_m_s[i] = (self.vel[i] - v0).to_array();
        }
        for t in 0..mesh.n_main {
            let ru = mesh.remote_unit(t);
            state.ru_pos_rel_hub_m[t] = (self.pos[ru] - x0).to_array();
            state.ru_vel_rel_hub_m_s[t] = (self.vel[ru] - v0).to_array();
            state.tension_main_root_n[t] = self.scratch.buffers.tension_n[mesh.root_element(t)];
            state.tension_aux_n[t] = if mesh.per_aux > 0 {
                (0..mesh.per_aux)
                    .map(|j| self.scratch.buffers.tension_n[mesh.aux_element(t, j)])
                    .fold(0.0, f64::max)
            } else {
                0.0
            };
            state.voltage_applied_v[t] = self.applied.voltage_v[t];
            state.ru_force_applied_n[t] = self.applied.ru_force_n[t].to_array();
        }
        state.hub_torque_applied_nm = self.applied.hub_torque_nm.to_array();
        state.thrust_n = totals.thrust_n.to_array();
        state.solar_wind_speed_m_s = self.solar_wind_speed_m_s();
        let mut inv = self.model.invariants(&self.pos, &self.vel);
        self.include_rigid_hub(&mut inv); // no-op for the lumped hub
        let spin_axis = inv.angular_momentum_nms.normalize_or_zero();
        state.spin_axis_true = spin_axis.to_array();
        self.write_hub_state(hub_loads, spin_axis, state);
        match self.deployment.as_deref() {
            Some(d) => d.write_state(&self.model.mesh, &self.pos, &self.vel, spin_axis, state),
            None => crate::deploy::clear_state(state),
        }
        state.energy_internal_j = inv.energy_j();
        state.angular_momentum_internal_nms = inv.angular_momentum_nms.to_array();
        state.slack_elements = totals.slack_elements;
    }
}
