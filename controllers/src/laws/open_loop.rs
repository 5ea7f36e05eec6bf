//! Open-loop commands: constant or scheduled, the baseline of every comparison.

use super::{begin, finish, realise_torque};
use crate::config::{LawConfig, OpenLoopSegment};
use crate::geometry::SailGeometry;
use crate::math::DVec3;
use crate::{ControlLaw, Setpoint};
use esail_bus::{Command, Estimate, actuators};

/// Applies the schedule segment active at the estimate's simulated time (the last with
/// `start-s` ≤ t): uniform normal and tangential remote-unit forces, uniform voltages,
/// a torque demand in sp axes through the configured actuation, a hub torque. Forces
/// beyond the limit are scaled to it, voltages and hub torque clamped. Before the first
/// segment, and with an empty schedule, it commands nothing (the plant's safe input).
pub struct OpenLoopLaw {
    cfg: LawConfig,
    geom: SailGeometry,
    saturated_ticks: u64,
}

impl OpenLoopLaw {
    /// The law with the schedule and limits of `cfg`.
    pub fn new(cfg: &LawConfig) -> Self {
        OpenLoopLaw {
            cfg: cfg.clone(),
            geom: SailGeometry::default(),
            saturated_ticks: 0,
        }
    }

    fn segment(&self, t: f64) -> Option<&OpenLoopSegment> {
        self.cfg.open_loop.iter().rev().find(|s| s.start_s <= t)
    }
}

impl ControlLaw for OpenLoopLaw {
    fn name(&self) -> &'static str {
        "open-loop"
    }

    fn compute(&mut self, estimate: &Estimate, _setpoint: &Setpoint, out: &mut Command) {
        begin(estimate, self.cfg.model.baseline_voltage_v, out);
        let Some(seg) = self.segment(estimate.header.sim_time_s).copied() else {
            return;
        };
        let limits = self.cfg.limits;
        let mut saturated = false;
        let needs_geometry = seg.normal_force_n != 0.0
            || seg.tangential_force_n != 0.0
            || seg.torque_sp_nm.is_some();
        if needs_geometry && self.geom.update(estimate) {
            if let Some(torque) = seg.torque_sp_nm {
                let torque_s = self.geom.c_s_sp * DVec3::from_array(torque);
                saturated |= realise_torque(&self.cfg, &self.geom, torque_s, out).saturated;
            }
            if seg.normal_force_n != 0.0 || seg.tangential_force_n != 0.0 {
                for i in 0..self.geom.count {
                    let extra = self.geom.n * seg.normal_force_n
                        + self.geom.tangential(i) * seg.tangential_force_n;
                    let mut f = DVec3::from_array(out.ru_force_n[i]) + extra;
                    if f.length() > limits.ru_force_n {
                        f *= limits.ru_force_n / f.length();
                        saturated = true;
                    }
                    out.ru_force_n[i] = f.to_array();
                }
                out.actuators |= actuators::THRUST;
            }
        }
        if let Some(v) = seg.voltage_v {
            let clamped = v.clamp(limits.voltage_min_v, limits.voltage_max_v);
            saturated |= clamped != v;
            for slot in out.voltage_v[..out.n_main as usize].iter_mut() {
                *slot = clamped;
            }
            out.actuators |= actuators::VOLTAGE;
        }
        if let Some(t) = seg.hub_torque_nm {
            let mut t = DVec3::from_array(t);
            if t.length() > limits.hub_torque_nm {
                t *= limits.hub_torque_nm / t.length();
                saturated = true;
            }
            out.hub_torque_nm = t.to_array();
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
