//! Rigid-hub metrics (physics.md §4, study section 6.4.2): the hub's own spin rate against
//! the setpoint, its transverse rates and nutation, the tethers' in-plane libration and the
//! hub-torque effort. Every key is `None` for a plant without a rigid hub (`rigid_hub` = 0).

use super::control::ControlParams;
use esail_bus::{MAX_MAIN_TETHERS, PlantState};
use glam::DVec3;

/// Extremes and final values over the states of a rigid-hub plant.
#[derive(Debug, Clone, Default)]
pub struct HubMetrics {
    states: u64,
    spin_rate_last_rad_s: f64,
    spin_error_last_rad_s: f64,
    transverse_rate_max_rad_s: f64,
    nutation_last_rad: f64,
    nutation_max_rad: f64,
    libration_max_rad: f64,
    torque_effort_nms: f64,
    torque_last_nm: f64,
    disturbance_torque_max_nm: f64,
}

impl HubMetrics {
    /// One state (ignored unless it comes from a rigid hub).
    pub fn on_state(&mut self, p: &ControlParams, s: &PlantState) {
        if s.rigid_hub != 1 {
            return;
        }
        self.states += 1;
        let w = DVec3::from_array(s.hub_angular_velocity_hub_rad_s);
        let (_, sp) = p.setpoint_at(s.header.sim_time_s);
        self.spin_rate_last_rad_s = w.z;
        self.spin_error_last_rad_s = (w.z - sp.spin_rate_rad_s).abs();
        self.transverse_rate_max_rad_s = self.transverse_rate_max_rad_s.max(w.x.hypot(w.y));
        self.nutation_last_rad = s.nutation_rad;
        self.nutation_max_rad = self.nutation_max_rad.max(s.nutation_rad);
        let n = (s.n_main as usize).min(MAX_MAIN_TETHERS);
        for &l in &s.libration_rad[..n] {
            self.libration_max_rad = self.libration_max_rad.max(l.abs());
        }
        let torque = DVec3::from_array(s.hub_torque_applied_nm).length();
        self.torque_effort_nms += torque * p.control_period_s;
        self.torque_last_nm = torque;
        let disturbance = DVec3::from_array(s.disturbance_torque_nm).length();
        self.disturbance_torque_max_nm = self.disturbance_torque_max_nm.max(disturbance);
    }

    /// `(key, value)` for every `hub.*` metric.
    pub fn values(&self) -> Vec<(&'static str, Option<f64>)> {
        let some = |v: f64| (self.states > 0).then_some(v);
        vec![
            ("hub.spin_rate_rad_s", some(self.spin_rate_last_rad_s)),
            (
                "hub.spin_rate_error_rad_s",
                some(self.spin_error_last_rad_s),
            ),
            (
                "hub.transverse_rate_max_rad_s",
                some(self.transverse_rate_max_rad_s),
            ),
            (
                "hub.nutation_deg",
                some(self.nutation_last_rad.to_degrees()),
            ),
            (
                "hub.nutation_max_deg",
                some(self.nutation_max_rad.to_degrees()),
            ),
            (
                "hub.libration_max_deg",
                some(self.libration_max_rad.to_degrees()),
            ),
            ("hub.torque_effort_nms", some(self.torque_effort_nms)),
            ("hub.torque_nm", some(self.torque_last_nm)),
            (
                "hub.disturbance_torque_max_nm",
                some(self.disturbance_torque_max_nm),
            ),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::MetricsParams;

    fn rigid_state(t_s: f64, w: [f64; 3], nutation_rad: f64) -> Box<PlantState> {
        let mut s = Box::new(PlantState::zeroed());
        s.header.sim_time_s = t_s;
        s.n_main = 2;
        s.rigid_hub = 1;
        s.hub_axis = [0.0, 0.0, 1.0];
        s.hub_angular_velocity_hub_rad_s = w;
        s.nutation_rad = nutation_rad;
        s.libration_rad[0] = 0.01;
        s.libration_rad[1] = -0.02;
        s.libration_rad[2] = 9.0; // beyond n_main: not a tether
        s.hub_torque_applied_nm = [0.0, 0.006, 0.008];
        s.disturbance_torque_nm = [0.0, 3e-4 * t_s, 4e-4 * t_s];
        s
    }

    #[test]
    fn a_lumped_hub_gives_no_hub_values() {
        let p = MetricsParams::example().control;
        let mut m = HubMetrics::default();
        m.on_state(&p, &PlantState::zeroed());
        assert!(m.values().iter().all(|(_, v)| v.is_none()));
    }

    #[test]
    fn extremes_finals_and_effort() {
        let p = MetricsParams::example().control; // Ω_sp = 0.004 rad/s, 0.1 s period
        let mut m = HubMetrics::default();
        m.on_state(&p, &rigid_state(0.0, [3e-5, 4e-5, 0.0041], 0.002));
        m.on_state(&p, &rigid_state(0.1, [0.0, 1e-5, 0.0042], 0.001));
        let v: std::collections::BTreeMap<_, _> = m.values().into_iter().collect();
        assert_eq!(v["hub.spin_rate_rad_s"], Some(0.0042));
        assert!((v["hub.spin_rate_error_rad_s"].unwrap() - 2e-4).abs() < 1e-15);
        assert!((v["hub.transverse_rate_max_rad_s"].unwrap() - 5e-5).abs() < 1e-15);
        assert!((v["hub.nutation_max_deg"].unwrap() - 0.002f64.to_degrees()).abs() < 1e-12);
        assert!((v["hub.nutation_deg"].unwrap() - 0.001f64.to_degrees()).abs() < 1e-12);
        assert!((v["hub.libration_max_deg"].unwrap() - 0.02f64.to_degrees()).abs() < 1e-12);
        assert!((v["hub.torque_effort_nms"].unwrap() - 2.0 * 0.01 * 0.1).abs() < 1e-15);
        assert!((v["hub.torque_nm"].unwrap() - 0.01).abs() < 1e-15);
        assert!((v["hub.disturbance_torque_max_nm"].unwrap() - 5e-5).abs() < 1e-18);
    }
}
