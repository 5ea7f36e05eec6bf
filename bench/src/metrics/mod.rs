//! Metrics of a run, computed from the payloads the bench receives (no IO, no clocks: every
//! time comes from a payload header).
//!
//! One [`Metrics`] accumulates over the whole run or over one time window (an assertion's
//! `window-s`): the run keeps one per distinct window, and each reports every key of
//! docs/report.md that the payloads determine.
//!
//! ```
//! use esail_bench::metrics::{Metrics, MetricsParams, truth::synthetic_state};
//! use glam::DVec3;
//! let mut m = Metrics::new(MetricsParams::example(), None);
//! let s = synthetic_state(12, 1e4, DVec3::X, 0.004, 0.0, DVec3::new(1.5e11, 0.0, 0.0));
//! m.on_state(&s);
//! let v = m.values();
//! assert!(v["stability.adjacent_dev_max_deg"].unwrap() < 1e-9);
//! ```

pub mod control;
pub mod deployment;
pub mod faults;
pub mod histogram;
pub mod hub;
pub mod stability;
pub mod timing;
pub mod trajectory;
pub mod truth;

use crate::scenario::SetpointDeg;
use control::{ControlMetrics, ControlParams};
use deployment::DeploymentMetrics;
use esail_bus::{Command, Estimate, EstimateMethod, PlantCounters, PlantState};
use glam::DVec3;
use hub::HubMetrics;
use stability::StabilityMetrics;
use std::collections::BTreeMap;
use timing::TimingMetrics;
use truth::{Truth, angle_between_deg};

/// Metric values by report key; `None` where the run gives no value.
pub type MetricValues = BTreeMap<String, Option<f64>>;

/// What the metrics need to know about the run.
#[derive(Debug, Clone)]
pub struct MetricsParams {
    /// Control metrics' parameters (setpoints, band, limits, period).
    pub control: ControlParams,
    /// Realtime tick period in wall time, ns (`None` in lockstep).
    pub tick_period_wall_ns: Option<u64>,
    /// Whether the sail has auxiliary tethers (their tension is reported only then).
    pub has_aux: bool,
    /// The timing-fault windows of the run, as sent to the processes (their effects are
    /// counted by replaying them: [`faults::FaultMetrics`]).
    pub faults: Vec<esail_bus::BenchControl>,
    /// The designed transfer of the scenario's `trajectory`, if any (the `trajectory.*` keys).
    pub trajectory: Option<std::sync::Arc<esail_trajectory::guidance::Guidance>>,
}

impl MetricsParams {
    /// Parameters of a 10 Hz lockstep run of the default sail holding α = 0, Ω = 0.004 rad/s.
    pub fn example() -> Self {
        MetricsParams {
            control: ControlParams {
                setpoints: vec![(
                    0.0,
                    SetpointDeg {
                        sail_angle_deg: 0.0,
                        clock_angle_deg: 0.0,
                        spin_rate_rad_s: 0.004,
                    },
                )],
                settle_band_deg: 1.0,
                voltage_limit_v: 40e3,
                saturation_margin_v: 1.0,
                control_period_s: 0.1,
            },
            tick_period_wall_ns: None,
            has_aux: true,
            faults: Vec::new(),
            trajectory: None,
        }
    }
}

/// Truth of a recent state, to judge the estimate computed from it.
#[derive(Debug, Clone, Copy)]
struct RecentTruth {
    seq: u64,
    axis: DVec3,
    sail_angle_deg: f64,
    spin_rate_rad_s: f64,
}

const TRUTH_RING: usize = 64;

/// What is judged of an estimate against the truth of its state.
#[derive(Debug, Clone, Copy)]
struct EstimateFacts {
    state_seq: u64,
    axis: DVec3,
    sail_angle_deg: f64,
    spin_rate_rad_s: f64,
}

/// The metrics of one window of a run.
#[derive(Debug, Clone)]
pub struct Metrics {
    params: MetricsParams,
    window_s: Option<[f64; 2]>,
    /// Timing histograms and counters.
    pub timing: TimingMetrics,
    /// What the timing faults did.
    pub faults: faults::FaultMetrics,
    stability: StabilityMetrics,
    control: ControlMetrics,
    hub: HubMetrics,
    deployment: DeploymentMetrics,
    trajectory: Option<trajectory::TrajectoryMetrics>,
    counters_before: PlantCounters,
    counters_last: Option<PlantCounters>,
    ticks: u64,
    watchdog_ticks: u64,
    truth_ring: Box<[Option<RecentTruth>; TRUTH_RING]>,
    newest_state_seq: Option<u64>,
    /// Estimates received before their state (the bench reads the streams one after the
    /// other, so an estimate can overtake its state): judged when the state comes.
    pending: Vec<EstimateFacts>,
    estimates: u64,
    estimates_valid: u64,
    /// Estimates that flagged a remote unit.
    flagged: u64,
    /// Estimates by fallback method: another triple, the plane fit without the flagged
    /// units, the last estimate held.
    fallback: [u64; 3],
    axis_error_max_deg: f64,
    est_sail_error_max_deg: f64,
    est_spin_error_max: f64,
}

impl Metrics {
    /// Empty metrics over `window_s` (`None`: the whole run).
    pub fn new(params: MetricsParams, window_s: Option<[f64; 2]>) -> Self {
        let trajectory = params
            .trajectory
            .clone()
            .map(trajectory::TrajectoryMetrics::new);
        Metrics {
            timing: TimingMetrics::new(params.tick_period_wall_ns),
            faults: faults::FaultMetrics::new(&params.faults, params.tick_period_wall_ns.is_none()),
            params,
            window_s,
            stability: StabilityMetrics::default(),
            control: ControlMetrics::default(),
            hub: HubMetrics::default(),
            deployment: DeploymentMetrics::default(),
            trajectory,
            counters_before: PlantCounters::default(),
            counters_last: None,
            ticks: 0,
            watchdog_ticks: 0,
            truth_ring: Box::new([None; TRUTH_RING]),
            newest_state_seq: None,
            pending: Vec::with_capacity(TRUTH_RING),
            estimates: 0,
            estimates_valid: 0,
            flagged: 0,
            fallback: [0; 3],
            axis_error_max_deg: 0.0,
            est_sail_error_max_deg: 0.0,
            est_spin_error_max: 0.0,
        }
    }

    /// The window, if any.
    pub fn window_s(&self) -> Option<[f64; 2]> {
        self.window_s
    }

    /// -1 before the window, 0 inside, 1 after.
    fn place(&self, t_s: f64) -> i8 {
        match self.window_s {
            Some([from, _]) if t_s < from => -1,
            Some([_, to]) if t_s > to => 1,
            _ => 0,
        }
    }

    /// A plant state.
    pub fn on_state(&mut self, s: &PlantState) {
        match self.place(s.header.sim_time_s) {
            -1 => {
                self.counters_before = s.counters;
                return;
            }
            1 => return,
            _ => {}
        }
        self.timing.on_state(s);
        self.faults.on_state(s);
        let truth = Truth::of(s);
        self.stability.on_state(s, &truth, self.params.has_aux);
        self.control.on_state(&self.params.control, s, &truth);
        self.hub.on_state(&self.params.control, s);
        self.deployment.on_state(s);
        if let Some(t) = &mut self.trajectory {
            t.on_state(s, &truth);
        }
        self.counters_last = Some(s.counters);
        self.ticks += 1;
        self.watchdog_ticks += u64::from(s.watchdog_active != 0);
        let recent = RecentTruth {
            seq: s.header.seq,
            axis: truth.spin_axis,
            sail_angle_deg: truth.sail_angle_deg,
            spin_rate_rad_s: truth.spin_rate_rad_s,
        };
        self.truth_ring[(s.header.seq % TRUTH_RING as u64) as usize] = Some(recent);
        self.newest_state_seq = Some(s.header.seq);
        let seq = s.header.seq;
        let mut i = 0;
        while i < self.pending.len() {
            let p = self.pending[i];
            if p.state_seq == seq {
                self.judge(&p, &recent);
            }
            if p.state_seq <= seq {
                // Judged, or its state was lost (realtime): either way done.
                self.pending.swap_remove(i);
            } else {
                i += 1;
            }
        }
    }

    fn judge(&mut self, e: &EstimateFacts, t: &RecentTruth) {
        self.axis_error_max_deg = self
            .axis_error_max_deg
            .max(angle_between_deg(e.axis, t.axis));
        let sail_err = (e.sail_angle_deg - t.sail_angle_deg).abs();
        self.est_sail_error_max_deg = self.est_sail_error_max_deg.max(sail_err);
        let spin_err = (e.spin_rate_rad_s - t.spin_rate_rad_s).abs();
        self.est_spin_error_max = self.est_spin_error_max.max(spin_err);
    }

    /// An estimate.
    pub fn on_estimate(&mut self, e: &Estimate) {
        if self.place(e.header.sim_time_s) != 0 {
            return;
        }
        self.timing.on_estimate(e);
        self.faults.on_estimate(e);
        self.estimates += 1;
        self.flagged += u64::from(e.flagged_units != 0);
        match EstimateMethod::try_from(e.method) {
            Ok(EstimateMethod::OtherTriple) => self.fallback[0] += 1,
            Ok(EstimateMethod::PlaneFitWithoutFlagged) => self.fallback[1] += 1,
            Ok(EstimateMethod::Held) => self.fallback[2] += 1,
            _ => {}
        }
        if e.valid == 0 {
            return;
        }
        self.estimates_valid += 1;
        let facts = EstimateFacts {
            state_seq: e.source.state_seq,
            axis: DVec3::from_array(e.spin_axis).normalize_or_zero(),
            sail_angle_deg: e.sail_angle_rad.to_degrees(),
            spin_rate_rad_s: e.spin_rate_rad_s,
        };
        let slot = self.truth_ring[(facts.state_seq % TRUTH_RING as u64) as usize];
        if let Some(t) = slot.filter(|t| t.seq == facts.state_seq) {
            self.judge(&facts, &t);
        } else if self.newest_state_seq.is_none_or(|n| facts.state_seq > n)
            && self.pending.len() < TRUTH_RING
        {
            self.pending.push(facts);
        }
    }

    /// A command.
    pub fn on_command(&mut self, c: &Command) {
        if self.place(c.header.sim_time_s) != 0 {
            return;
        }
        self.timing.on_command(c);
        self.faults.on_command(c);
        self.control.on_command(&self.params.control, c);
        if let Some(t) = &mut self.trajectory {
            let p = &self.params.control;
            t.on_command(c, p.voltage_limit_v, p.saturation_margin_v);
        }
    }

    /// The tracking of the scenario's designed transfer, if it has one.
    pub fn trajectory(&self) -> Option<&trajectory::TrajectoryMetrics> {
        self.trajectory.as_ref()
    }

    /// Every key these metrics determine (the `run.*`, `record.*`, floor and ratio keys are
    /// added by the run).
    pub fn values(&self) -> MetricValues {
        let mut v = MetricValues::new();
        for (group, hist) in self.timing.histograms() {
            for (stat, value) in hist.stats() {
                v.insert(format!("timing.{group}.{stat}"), value);
            }
        }
        let t = &self.timing;
        let mut put = |k: &str, x: Option<f64>| {
            v.insert(k.to_string(), x);
        };
        put(
            "timing.command_age_ticks.mean",
            (t.command_age_count > 0)
                .then(|| t.command_age_sum as f64 / t.command_age_count as f64),
        );
        put(
            "timing.command_age_ticks.max",
            t.command_age_max.map(|m| m as f64),
        );
        let c = self.counters_last.map(|last| {
            let b = self.counters_before;
            PlantCounters {
                steps: last.steps - b.steps.min(last.steps),
                commands_received: last.commands_received.saturating_sub(b.commands_received),
                commands_rejected: last.commands_rejected.saturating_sub(b.commands_rejected),
                values_clamped: last.values_clamped.saturating_sub(b.values_clamped),
                deadline_misses: last.deadline_misses.saturating_sub(b.deadline_misses),
                late_commands: last.late_commands.saturating_sub(b.late_commands),
                watchdog_trips: last.watchdog_trips.saturating_sub(b.watchdog_trips),
                overruns: last.overruns.saturating_sub(b.overruns),
            }
        });
        let counter = |f: fn(&PlantCounters) -> u64| Some(c.as_ref().map_or(0.0, |c| f(c) as f64));
        put("timing.deadline_misses", counter(|c| c.deadline_misses));
        put("timing.late_commands", counter(|c| c.late_commands));
        put("timing.watchdog_trips", counter(|c| c.watchdog_trips));
        put("timing.overruns", counter(|c| c.overruns));
        put("commands.received", counter(|c| c.commands_received));
        put("commands.rejected", counter(|c| c.commands_rejected));
        put("commands.clamped_values", counter(|c| c.values_clamped));
        let period = self.params.control.control_period_s;
        put(
            "timing.watchdog_active_s",
            Some(self.watchdog_ticks as f64 * period),
        );
        put("timing.lost_samples.state", Some(t.lost_state.lost as f64));
        put(
            "timing.lost_samples.estimate",
            Some(t.lost_estimate.lost as f64),
        );
        put(
            "timing.lost_samples.command",
            Some(t.lost_command.lost as f64),
        );
        put("run.control_ticks", Some(self.ticks as f64));
        for stream in esail_bus::faults::FaultStream::ALL {
            let c = self.faults.counters(stream);
            let name = stream.name();
            for (what, n) in [
                ("delayed", c.delayed),
                ("dropped", c.dropped),
                ("repeated", c.repeated),
                ("reordered", c.reordered),
            ] {
                put(&format!("timing.faults.{name}.{what}"), Some(n as f64));
            }
        }
        put(
            "timing.faults.slow_compute.estimator",
            Some(self.faults.slowed[0] as f64),
        );
        put(
            "timing.faults.slow_compute.controller",
            Some(self.faults.slowed[1] as f64),
        );
        let judged = self.estimates_valid > 0;
        put(
            "estimator.axis_error_max_deg",
            judged.then_some(self.axis_error_max_deg),
        );
        put(
            "estimator.sail_angle_error_max_deg",
            judged.then_some(self.est_sail_error_max_deg),
        );
        put(
            "estimator.spin_rate_error_max_rad_s",
            judged.then_some(self.est_spin_error_max),
        );
        put(
            "estimator.valid_fraction",
            (self.estimates > 0).then(|| self.estimates_valid as f64 / self.estimates as f64),
        );
        put("estimator.flagged_ticks", Some(self.flagged as f64));
        for (name, n) in ["other_triple", "plane_fit", "hold"]
            .iter()
            .zip(self.fallback)
        {
            put(&format!("estimator.fallback.{name}"), Some(n as f64));
        }
        for (k, x) in self.stability.values() {
            put(k, x);
        }
        for (k, x) in self.control.values(&self.params.control) {
            put(k, x);
        }
        for (k, x) in self.hub.values() {
            put(k, x);
        }
        for (k, x) in self.deployment.values() {
            put(k, x);
        }
        if let Some(t) = &self.trajectory {
            for (k, x) in t.values(self.params.control.control_period_s) {
                put(k, x);
            }
        }
        v
    }
}

#[cfg(test)]
mod tests;
