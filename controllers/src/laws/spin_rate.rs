//! Spin-rate control (physics.md §7, 6.2–6.3).

use super::{begin, finish};
use crate::config::LawConfig;
use crate::geometry::SailGeometry;
use crate::math::DVec3;
use crate::{ControlLaw, Setpoint};
use esail_bus::{Command, Estimate, actuators};

/// Tangential remote-unit forces F_i = k_t (Ω_des − Ω) (n × b_i)/‖n × b_i‖, each saturated
/// at the force limit, and — when a hub rate is known ([`SpinRateLaw::set_hub_rate`]) — the
/// hub torque k_c (Ω_des − Ω_hub) about the hub axis, saturated at the hub-torque limit.
pub struct SpinRateLaw {
    cfg: LawConfig,
    geom: SailGeometry,
    hub_rate: Option<(DVec3, f64)>,
    saturated_ticks: u64,
}

impl SpinRateLaw {
    /// The law with the gains and limits of `cfg`.
    pub fn new(cfg: &LawConfig) -> Self {
        SpinRateLaw {
            cfg: cfg.clone(),
            geom: SailGeometry::default(),
            hub_rate: None,
            saturated_ticks: 0,
        }
    }

    /// The rigid hub's axis (unit, S axes) and its spin rate about it (rad/s), which
    /// enable the hub-torque term; `None` (the default, and the lumped-mass hub) disables it.
    pub fn set_hub_rate(&mut self, hub: Option<(DVec3, f64)>) {
        self.hub_rate = hub;
    }
}

impl ControlLaw for SpinRateLaw {
    fn name(&self) -> &'static str {
        "spin-rate"
    }

    fn compute(&mut self, estimate: &Estimate, setpoint: &Setpoint, out: &mut Command) {
        begin(estimate, self.cfg.model.baseline_voltage_v, out);
        if !self.geom.update(estimate) || !estimate.spin_rate_rad_s.is_finite() {
            return;
        }
        let limit = self.cfg.limits.ru_force_n;
        let error = setpoint.spin_rate_rad_s - estimate.spin_rate_rad_s;
        let mut magnitude = self.cfg.spin_rate.k_t * error;
        let mut saturated = false;
        if magnitude.abs() > limit {
            magnitude = limit.copysign(magnitude);
            saturated = true;
        }
        for i in 0..self.geom.count {
            out.ru_force_n[i] = (self.geom.tangential(i) * magnitude).to_array();
        }
        out.actuators |= actuators::THRUST;
        if let Some((axis, rate)) = self.hub_rate {
            let mut torque = self.cfg.spin_rate.k_c * (setpoint.spin_rate_rad_s - rate);
            if torque.abs() > self.cfg.limits.hub_torque_nm {
                torque = self.cfg.limits.hub_torque_nm.copysign(torque);
                saturated = true;
            }
            out.hub_torque_nm = (axis * torque).to_array();
            out.actuators |= actuators::HUB_TORQUE;
        }
        finish(saturated, &mut self.saturated_ticks, out);
    }

    fn saturated_ticks(&self) -> u64 {
        self.saturated_ticks
    }

    fn reset(&mut self) {
        self.saturated_ticks = 0;
    }
}
