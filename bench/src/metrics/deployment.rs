//! Tether deployment metrics (docs/deployment.md, study section 6.4.3): how far the tethers
//! are out, the wrap angle between the hub and its tethers' roots and how closely the hub's
//! spin follows the sail's, from the plant's `deploy_*` state fields. Every key is `None`
//! for a sail with fixed-length tethers (`deploying` = 0).

use esail_bus::{MAX_MAIN_TETHERS, PlantState};

/// Extremes and final values over the states of a deploying plant.
#[derive(Debug, Clone, Default)]
pub struct DeploymentMetrics {
    states: u64,
    length_last_m: f64,
    elements_last: u32,
    reeling_last_s: Option<f64>,
    wrap_max_rad: f64,
    spin_difference_max_rad_s: f64,
}

impl DeploymentMetrics {
    /// One state (ignored unless the plant deploys).
    pub fn on_state(&mut self, s: &PlantState) {
        if s.deploying != 1 {
            return;
        }
        self.states += 1;
        let n = (s.n_main as usize).clamp(1, MAX_MAIN_TETHERS);
        self.length_last_m = s.deploy_main_length_m[..n]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        self.elements_last = s.deploy_main_elements[..n]
            .iter()
            .copied()
            .min()
            .unwrap_or(0);
        if s.deploy_reel_speed_m_s > 0.0 {
            self.reeling_last_s = Some(s.header.sim_time_s);
        }
        self.wrap_max_rad = self.wrap_max_rad.max(s.deploy_wrap_angle_rad.abs());
        let hub_spin = s.hub_angular_velocity_hub_rad_s[2];
        self.spin_difference_max_rad_s = self
            .spin_difference_max_rad_s
            .max((hub_spin - s.deploy_sail_spin_rate_rad_s).abs());
    }

    /// `(key, value)` for every `deployment.*` metric.
    pub fn values(&self) -> Vec<(&'static str, Option<f64>)> {
        let some = |v: f64| (self.states > 0).then_some(v);
        vec![
            ("deployment.length_m", some(self.length_last_m)),
            ("deployment.elements", some(f64::from(self.elements_last))),
            ("deployment.end_time_s", self.reeling_last_s),
            (
                "deployment.wrap_angle_max_deg",
                some(self.wrap_max_rad.to_degrees()),
            ),
            (
                "deployment.spin_difference_max_rad_s",
                some(self.spin_difference_max_rad_s),
            ),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn deploying_state(t_s: f64, length_m: f64, reel_m_s: f64, wrap_rad: f64) -> Box<PlantState> {
        let mut s = Box::new(PlantState::zeroed());
        s.header.sim_time_s = t_s;
        s.n_main = 2;
        s.rigid_hub = 1;
        s.deploying = 1;
        s.deploy_main_length_m[..2].fill(length_m);
        s.deploy_main_length_m[2] = 1.0; // beyond n_main: not a tether
        s.deploy_main_elements[..2].copy_from_slice(&[3, 4]);
        s.deploy_reel_speed_m_s = reel_m_s;
        s.deploy_wrap_angle_rad = wrap_rad;
        s.deploy_sail_spin_rate_rad_s = 0.004;
        s.hub_angular_velocity_hub_rad_s = [0.0, 0.0, 0.004 + wrap_rad * 1e-3];
        s
    }

    #[test]
    fn deployment_metrics_follow_the_deploy_fields() {
        let mut m = DeploymentMetrics::default();
        m.on_state(&deploying_state(0.0, 1000.0, 0.5, 0.1));
        m.on_state(&deploying_state(10.0, 1005.0, 0.5, -0.3));
        m.on_state(&deploying_state(20.0, 1005.0, 0.0, 0.2));
        let v: std::collections::BTreeMap<_, _> = m.values().into_iter().collect();
        assert_eq!(v["deployment.length_m"], Some(1005.0));
        assert_eq!(v["deployment.elements"], Some(3.0));
        assert_eq!(v["deployment.end_time_s"], Some(10.0));
        assert!((v["deployment.wrap_angle_max_deg"].unwrap() - 0.3f64.to_degrees()).abs() < 1e-12);
        assert!((v["deployment.spin_difference_max_rad_s"].unwrap() - 3e-4).abs() < 1e-15);
    }

    #[test]
    fn fixed_length_tethers_have_no_deployment_metrics() {
        let mut m = DeploymentMetrics::default();
        let mut s = deploying_state(0.0, 1000.0, 0.5, 0.1);
        s.deploying = 0;
        m.on_state(&s);
        assert!(m.values().iter().all(|(_, v)| v.is_none()));
    }
}
