//! Tracking of a designed transfer (issue 14 part 2; scenario key `trajectory`): the sail's
//! distance from the designed trajectory at the same time, its radius against the design's,
//! the true attitude against the designed α(t), δ(t) on the thrust arcs, and the time a
//! tether voltage sat at a limit while the propulsion was on (on a coast arc every voltage is
//! 0 V by design and does not count).

use super::truth::{Truth, angle_between_deg};
use crate::scenario::wrap_deg;
use esail_bus::{Command, PlantState};
use esail_geometry::constants::AU_M;
use esail_trajectory::guidance::Guidance;
use glam::DVec3;
use std::sync::Arc;

/// One point of the tracking history (the plots of `plots::tracking`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackPoint {
    /// Simulated time, s.
    pub t_s: f64,
    /// True and designed sail angle, degrees.
    pub sail_angle_deg: (f64, f64),
    /// True and designed clock angle, degrees.
    pub clock_angle_deg: (f64, f64),
    /// True and designed distance from the Sun, au.
    pub radius_au: (f64, f64),
    /// Distance from the designed position at the same time, km.
    pub distance_km: f64,
    /// Propulsion on (τ = 1).
    pub on: bool,
}

/// The history keeps at most twice this many points (a stride that doubles).
const MAX_TRACK_POINTS: usize = 1000;

/// Running trajectory metrics.
#[derive(Debug, Clone)]
pub struct TrajectoryMetrics {
    guidance: Arc<Guidance>,
    /// The design's final radius, m.
    arrival_radius_m: f64,
    distance_last_m: Option<f64>,
    distance_max_m: f64,
    radius_error_last_au: Option<f64>,
    radius_error_max_au: f64,
    arrival_radius_error_au: Option<f64>,
    sail_error_max_deg: Option<f64>,
    sail_error_sq_sum: f64,
    clock_error_max_deg: Option<f64>,
    axis_error_max_deg: Option<f64>,
    thrust_states: u64,
    voltage_saturated_commands: u64,
    track: Vec<TrackPoint>,
    track_stride: u64,
    states: u64,
}

/// Below this designed sail angle the clock angle is not judged, degrees.
const CLOCK_UNDEFINED_BELOW_DEG: f64 = 0.5;

impl TrajectoryMetrics {
    /// Metrics against `guidance`.
    pub fn new(guidance: Arc<Guidance>) -> Self {
        let arrival_radius_m = guidance.state_at(guidance.end_s()).0.length();
        TrajectoryMetrics {
            guidance,
            arrival_radius_m,
            distance_last_m: None,
            distance_max_m: 0.0,
            radius_error_last_au: None,
            radius_error_max_au: 0.0,
            arrival_radius_error_au: None,
            sail_error_max_deg: None,
            sail_error_sq_sum: 0.0,
            clock_error_max_deg: None,
            axis_error_max_deg: None,
            thrust_states: 0,
            voltage_saturated_commands: 0,
            track: Vec::new(),
            track_stride: 1,
            states: 0,
        }
    }

    /// The designed spin axis (S axes) and angles (α ≥ 0, δ = ±90°, degrees) at `t_s`, with
    /// τ, seen from the true hub position `hub_m`.
    fn designed_attitude(&self, t_s: f64, hub_m: DVec3) -> (DVec3, f64, f64, bool) {
        let c = self.guidance.command(t_s);
        let (alpha, delta) = (c.signed_alpha_rad.abs(), 90f64.copysign(c.signed_alpha_rad));
        let r = hub_m.normalize();
        let transverse = DVec3::Z.cross(r).normalize();
        // δ = +90° leans the axis from the Sun line towards the direction of motion.
        let axis = r * alpha.cos() + transverse * (alpha.sin() * delta.signum());
        (axis, alpha.to_degrees(), delta, c.on)
    }

    /// One state and its truth.
    pub fn on_state(&mut self, s: &PlantState, t: &Truth) {
        let time = s.header.sim_time_s;
        let hub = DVec3::from_array(s.hub_pos_helio_m);
        let (designed, _) = self.guidance.state_at(time);
        let distance = (hub - designed).length();
        self.distance_last_m = Some(distance);
        self.distance_max_m = self.distance_max_m.max(distance);
        let radius_error = (hub.length() - designed.length()) / AU_M;
        self.radius_error_last_au = Some(radius_error);
        self.radius_error_max_au = self.radius_error_max_au.max(radius_error.abs());
        self.arrival_radius_error_au = Some((hub.length() - self.arrival_radius_m) / AU_M);
        let (axis, alpha_d, delta_d, on) = self.designed_attitude(time, hub);
        if self.states.is_multiple_of(self.track_stride) {
            self.track.push(TrackPoint {
                t_s: time,
                sail_angle_deg: (t.sail_angle_deg, alpha_d),
                clock_angle_deg: (t.clock_angle_deg, delta_d),
                radius_au: (hub.length() / AU_M, designed.length() / AU_M),
                distance_km: distance * 1e-3,
                on,
            });
            if self.track.len() >= 2 * MAX_TRACK_POINTS {
                self.track = self.track.iter().step_by(2).copied().collect();
                self.track_stride *= 2;
            }
        }
        self.states += 1;
        if !on {
            return;
        }
        self.thrust_states += 1;
        let sail_error = (t.sail_angle_deg - alpha_d).abs();
        self.sail_error_max_deg = Some(self.sail_error_max_deg.unwrap_or(0.0).max(sail_error));
        self.sail_error_sq_sum += sail_error * sail_error;
        self.axis_error_max_deg = Some(
            self.axis_error_max_deg
                .unwrap_or(0.0)
                .max(angle_between_deg(t.spin_axis, axis)),
        );
        if alpha_d >= CLOCK_UNDEFINED_BELOW_DEG {
            let clock_error = wrap_deg(t.clock_angle_deg - delta_d).abs();
            self.clock_error_max_deg =
                Some(self.clock_error_max_deg.unwrap_or(0.0).max(clock_error));
        }
    }

    /// One command: counted as saturated when the propulsion is on and a commanded voltage is
    /// within `margin_v` of a limit (0 V or `limit_v`).
    pub fn on_command(&mut self, c: &Command, limit_v: f64, margin_v: f64) {
        if !self.guidance.command(c.header.sim_time_s).on
            || c.actuators & esail_bus::actuators::VOLTAGE == 0
        {
            return;
        }
        let n = (c.n_main as usize).min(c.voltage_v.len());
        let at_limit = c.voltage_v[..n]
            .iter()
            .any(|&v| v <= margin_v || v >= limit_v - margin_v);
        self.voltage_saturated_commands += u64::from(at_limit);
    }

    /// The decimated history, in time order.
    pub fn track(&self) -> &[TrackPoint] {
        &self.track
    }

    /// The `trajectory.*` keys (docs/report.md).
    pub fn values(&self, control_period_s: f64) -> Vec<(&'static str, Option<f64>)> {
        let km = |m: f64| m * 1e-3;
        vec![
            ("trajectory.distance_error_km", self.distance_last_m.map(km)),
            (
                "trajectory.distance_error_max_km",
                self.distance_last_m.map(|_| km(self.distance_max_m)),
            ),
            ("trajectory.radius_error_au", self.radius_error_last_au),
            (
                "trajectory.radius_error_max_au",
                self.radius_error_last_au.map(|_| self.radius_error_max_au),
            ),
            (
                "trajectory.arrival_radius_error_au",
                self.arrival_radius_error_au,
            ),
            (
                "trajectory.sail_angle_error_max_deg",
                self.sail_error_max_deg,
            ),
            (
                "trajectory.sail_angle_error_rms_deg",
                (self.thrust_states > 0)
                    .then(|| (self.sail_error_sq_sum / self.thrust_states as f64).sqrt()),
            ),
            (
                "trajectory.clock_angle_error_max_deg",
                self.clock_error_max_deg,
            ),
            ("trajectory.axis_error_max_deg", self.axis_error_max_deg),
            (
                "trajectory.voltage_saturation_time_s",
                Some(self.voltage_saturated_commands as f64 * control_period_s),
            ),
        ]
    }
}
