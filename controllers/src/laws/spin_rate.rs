//! Spin-rate control (physics.md §7, 6.2–6.3).

use super::{begin, finish};
use crate::config::LawConfig;
use crate::geometry::SailGeometry;
use crate::math::DVec3;
use crate::{ControlLaw, Setpoint};
use esail_bus::{Command, Estimate, actuators};

/// Tangential remote-unit forces F_i = k_t (Ω_des − Ω) (n × b_i)/‖n × b_i‖, each saturated
/// at the force limit, and — when the estimate carries the rigid hub's rate
/// (`hub_rate_valid`, physics.md §4) — the hub torque k_c (Ω_des − Ω_hub) about the hub axis,
/// saturated at the hub-torque limit (study section 6.4.2). With k_t = 0 the hub acts alone.
pub struct SpinRateLaw {
    cfg: LawConfig,
    geom: SailGeometry,
    saturated_ticks: u64,
}

impl SpinRateLaw {
    /// The law with the gains and limits of `cfg`.
    pub fn new(cfg: &LawConfig) -> Self {
        SpinRateLaw {
            cfg: cfg.clone(),
            geom: SailGeometry::default(),
            saturated_ticks: 0,
        }
    }
}

/// The rigid hub's axis (unit, S axes) and its spin rate about it (rad/s) from the estimate,
/// or `None` for a lumped hub or a non-finite reading.
fn hub_rate(estimate: &Estimate) -> Option<(DVec3, f64)> {
    if estimate.hub_rate_valid != 1 {
        return None;
    }
    let axis = DVec3::from_array(estimate.hub_axis);
    let rate = estimate.hub_angular_velocity_hub_rad_s[2];
    (axis.is_finite() && rate.is_finite() && axis.length_squared() > 0.5).then_some((axis, rate))
}

/// Writes the hub torque k_c (Ω_des − Ω_hub) about the hub axis, saturated at the hub-torque
/// limit, when the estimate carries the rigid hub's rate; `Some(saturated)` then, `None` (and
/// no hub torque) otherwise.
pub(crate) fn hub_torque(
    cfg: &LawConfig,
    estimate: &Estimate,
    setpoint: &Setpoint,
    out: &mut Command,
) -> Option<bool> {
    let (axis, rate) = hub_rate(estimate)?;
    let mut torque = cfg.spin_rate.k_c * (setpoint.spin_rate_rad_s - rate);
    let saturated = torque.abs() > cfg.limits.hub_torque_nm;
    if saturated {
        torque = cfg.limits.hub_torque_nm.copysign(torque);
    }
    out.hub_torque_nm = (axis * torque).to_array();
    out.actuators |= actuators::HUB_TORQUE;
    Some(saturated)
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
        if let Some(hub_saturated) = hub_torque(&self.cfg, estimate, setpoint, out) {
            saturated |= hub_saturated;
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
