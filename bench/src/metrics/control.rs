//! Control metrics: the true attitude against the setpoint in force, settling, overshoot,
//! effort and time at actuator limits.

use super::truth::Truth;
use crate::scenario::{SetpointDeg, wrap_deg};
use esail_bus::{Command, PlantState, actuators};
use glam::DVec3;

/// Sail angles below this make the clock angle meaningless: no clock error is computed, degrees.
const CLOCK_UNDEFINED_BELOW_DEG: f64 = 0.5;

/// The spin rate has settled when it stays within this fraction of the spin-rate step
/// (|Ω setpoint − Ω| when the setpoint came into force) of the setpoint.
const SPIN_SETTLE_FRACTION: f64 = 0.02;

/// Smallest spin-rate settling band, rad/s (a setpoint equal to the rate in force).
const SPIN_SETTLE_BAND_MIN_RAD_S: f64 = 1e-7;

/// Parameters of the control metrics.
#[derive(Debug, Clone)]
pub struct ControlParams {
    /// `(from time s, setpoint)`, sorted, the first at 0.
    pub setpoints: Vec<(f64, SetpointDeg)>,
    /// Settling band half-width, degrees.
    pub settle_band_deg: f64,
    /// Upper tether voltage limit, V.
    pub voltage_limit_v: f64,
    /// Distance to a voltage limit that counts as saturated, V.
    pub saturation_margin_v: f64,
    /// Control period, s of simulated time.
    pub control_period_s: f64,
}

impl ControlParams {
    /// The setpoint in force at `t_s` and the time it came into force.
    pub fn setpoint_at(&self, t_s: f64) -> (f64, SetpointDeg) {
        let i = self.setpoints.partition_point(|(from, _)| *from <= t_s);
        let (from, sp) = self.setpoints[i.saturating_sub(1)];
        (from, sp.normalized())
    }
}

/// Running control metrics.
#[derive(Debug, Clone, Default)]
pub struct ControlMetrics {
    states: u64,
    first: Option<(f64, f64)>,
    last: Option<(f64, f64, f64)>,
    sail_error_last: Option<f64>,
    sail_error_max: f64,
    sail_error_sq_sum: f64,
    clock_error_last: Option<f64>,
    clock_error_max: Option<f64>,
    spin_error_last: Option<f64>,
    spin_error_max: Option<f64>,
    spin_band_rad_s: f64,
    spin_settled_since: Option<f64>,
    step_from: Option<f64>,
    step_direction: f64,
    settled_since: Option<f64>,
    overshoot_deg: f64,
    effort_thrust_ns: f64,
    ru_force_last_n: Option<f64>,
    voltage_peak_v: f64,
    commands: u64,
    saturated_commands: u64,
    voltage_saturated_commands: u64,
}

impl ControlMetrics {
    /// One state and its truth.
    pub fn on_state(&mut self, p: &ControlParams, s: &PlantState, t: &Truth) {
        let time = s.header.sim_time_s;
        let (from, sp) = p.setpoint_at(time);
        let alpha = t.sail_angle_deg;
        if self.step_from.is_none_or(|f| f < from) {
            // A new step (or the first state): settling and overshoot start again.
            self.step_from = Some(from.max(self.first.map_or(time, |f| f.0).min(time)));
            self.step_direction = (sp.sail_angle_deg - alpha).signum();
            self.settled_since = None;
            self.overshoot_deg = 0.0;
            self.spin_band_rad_s = (SPIN_SETTLE_FRACTION
                * (sp.spin_rate_rad_s - t.spin_rate_rad_s).abs())
            .max(SPIN_SETTLE_BAND_MIN_RAD_S);
            self.spin_settled_since = None;
        }
        self.states += 1;
        self.first.get_or_insert((time, alpha));
        self.last = Some((time, alpha, t.clock_angle_deg));
        let err = alpha - sp.sail_angle_deg;
        self.sail_error_last = Some(err.abs());
        self.sail_error_max = self.sail_error_max.max(err.abs());
        self.sail_error_sq_sum += err * err;
        if alpha >= CLOCK_UNDEFINED_BELOW_DEG && sp.sail_angle_deg >= CLOCK_UNDEFINED_BELOW_DEG {
            let clock_err = wrap_deg(t.clock_angle_deg - sp.clock_angle_deg).abs();
            self.clock_error_last = Some(clock_err);
            self.clock_error_max =
                Some(self.clock_error_max.map_or(clock_err, |m| m.max(clock_err)));
        }
        let spin_err = (t.spin_rate_rad_s - sp.spin_rate_rad_s).abs();
        self.spin_error_last = Some(spin_err);
        self.spin_error_max = Some(self.spin_error_max.map_or(spin_err, |m| m.max(spin_err)));
        if spin_err <= self.spin_band_rad_s {
            self.spin_settled_since.get_or_insert(time);
        } else {
            self.spin_settled_since = None;
        }
        if err.abs() <= p.settle_band_deg {
            self.settled_since.get_or_insert(time);
        } else {
            self.settled_since = None;
        }
        self.overshoot_deg = self.overshoot_deg.max(err * self.step_direction);
        let n = t.n_main;
        let force_sum: f64 = s.ru_force_applied_n[..n]
            .iter()
            .map(|f| DVec3::from_array(*f).length())
            .sum();
        self.effort_thrust_ns += force_sum * p.control_period_s;
        self.ru_force_last_n = Some(
            s.ru_force_applied_n[..n]
                .iter()
                .map(|f| DVec3::from_array(*f).length())
                .fold(0.0, f64::max),
        );
        let vmax = s.voltage_applied_v[..n].iter().copied().fold(0.0, f64::max);
        self.voltage_peak_v = self.voltage_peak_v.max(vmax);
    }

    /// One command.
    pub fn on_command(&mut self, p: &ControlParams, c: &Command) {
        self.commands += 1;
        self.saturated_commands += u64::from(c.saturated != 0);
        if c.actuators & actuators::VOLTAGE != 0 {
            let n = (c.n_main as usize).min(c.voltage_v.len());
            let at_limit = c.voltage_v[..n].iter().any(|&v| {
                v <= p.saturation_margin_v || v >= p.voltage_limit_v - p.saturation_margin_v
            });
            self.voltage_saturated_commands += u64::from(at_limit);
        }
    }

    /// `(key, value)` for every `control.*` metric.
    pub fn values(&self, p: &ControlParams) -> Vec<(&'static str, Option<f64>)> {
        let seen = self.states > 0;
        let change = match (self.first, self.last) {
            (Some((t0, a0)), Some((t1, a1, _))) => Some((a1 - a0, t1 - t0)),
            _ => None,
        };
        let settling = match (self.settled_since, self.step_from) {
            (Some(since), Some(from)) => Some((since - from).max(0.0)),
            _ => None,
        };
        vec![
            ("control.sail_angle_deg", self.last.map(|l| l.1)),
            ("control.clock_angle_deg", self.last.map(|l| l.2)),
            ("control.sail_angle_change_deg", change.map(|c| c.0)),
            (
                "control.sail_angle_rate_deg_per_day",
                change.and_then(|(d, dt)| (dt > 0.0).then(|| d / dt * 86_400.0)),
            ),
            ("control.sail_angle_error_deg", self.sail_error_last),
            (
                "control.sail_angle_error_max_deg",
                seen.then_some(self.sail_error_max),
            ),
            (
                "control.sail_angle_error_rms_deg",
                seen.then(|| (self.sail_error_sq_sum / self.states as f64).sqrt()),
            ),
            ("control.clock_angle_error_deg", self.clock_error_last),
            ("control.clock_angle_error_max_deg", self.clock_error_max),
            ("control.spin_rate_error_rad_s", self.spin_error_last),
            ("control.spin_rate_error_max_rad_s", self.spin_error_max),
            ("control.settling_time_s", settling),
            (
                "control.spin_rate_settling_time_s",
                self.spin_settled_since
                    .zip(self.step_from)
                    .map(|(since, from)| (since - from).max(0.0)),
            ),
            (
                "control.overshoot_deg",
                seen.then_some(self.overshoot_deg.max(0.0)),
            ),
            ("control.ru_force_n", self.ru_force_last_n),
            (
                "control.effort_thrust_ns",
                seen.then_some(self.effort_thrust_ns),
            ),
            (
                "control.voltage_peak_kv",
                seen.then_some(self.voltage_peak_v / 1e3),
            ),
            (
                "control.time_at_limit_s",
                Some(self.saturated_commands as f64 * p.control_period_s),
            ),
            (
                "control.voltage_saturation_time_s",
                Some(self.voltage_saturated_commands as f64 * p.control_period_s),
            ),
        ]
    }
}
