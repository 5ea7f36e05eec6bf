//! Timing metrics from the payloads: tick lateness, period jitter, loop latency and each hop
//! (from the plant's `last_command` timeline), command age, lost samples.

use super::histogram::LatencyHistogram;
use esail_bus::{Command, Estimate, PlantState};

/// Counts gaps in a stream's sequence numbers (a restarted publisher starts again from 0: that
/// is a restart, not a loss).
#[derive(Debug, Clone, Copy, Default)]
pub struct GapCounter {
    next: Option<u64>,
    /// Samples missing from the sequence.
    pub lost: u64,
}

impl GapCounter {
    /// Note one received sequence number.
    pub fn note(&mut self, seq: u64) {
        if let Some(next) = self.next
            && seq > next
        {
            self.lost += seq - next;
        }
        self.next = Some(seq + 1);
    }
}

/// The timing histograms and counters.
#[derive(Debug, Clone)]
pub struct TimingMetrics {
    /// Wake − scheduled, per realtime tick.
    pub tick_lateness: LatencyHistogram,
    /// |wake period − nominal period| between consecutive ticks.
    pub period_jitter: LatencyHistogram,
    /// Command received at the plant − state published.
    pub loop_latency: LatencyHistogram,
    /// Estimator receive − state publish.
    pub plant_to_estimator: LatencyHistogram,
    /// Estimator compute time.
    pub estimator_compute: LatencyHistogram,
    /// Controller receive − estimate publish.
    pub estimator_to_controller: LatencyHistogram,
    /// Controller compute time.
    pub controller_compute: LatencyHistogram,
    /// Plant receive − command publish.
    pub controller_to_plant: LatencyHistogram,
    /// Sum and maximum of the command age, control ticks, and the number of ticks measured.
    pub command_age_sum: u64,
    /// Largest command age, control ticks.
    pub command_age_max: Option<u64>,
    /// Number of ticks with a command active.
    pub command_age_count: u64,
    /// Gaps in the state, estimate and command streams as the bench received them.
    pub lost_state: GapCounter,
    /// See `lost_state`.
    pub lost_estimate: GapCounter,
    /// See `lost_state`.
    pub lost_command: GapCounter,
    nominal_period_ns: Option<u64>,
    last_wake: Option<(u64, u64)>,
    last_command: Option<(u64, u64)>,
}

impl TimingMetrics {
    /// Empty metrics; `nominal_period_ns` is the wall-clock tick period of realtime mode
    /// (`None` in lockstep: no schedule, so no jitter).
    pub fn new(nominal_period_ns: Option<u64>) -> Self {
        TimingMetrics {
            tick_lateness: LatencyHistogram::new(),
            period_jitter: LatencyHistogram::new(),
            loop_latency: LatencyHistogram::new(),
            plant_to_estimator: LatencyHistogram::new(),
            estimator_compute: LatencyHistogram::new(),
            estimator_to_controller: LatencyHistogram::new(),
            controller_compute: LatencyHistogram::new(),
            controller_to_plant: LatencyHistogram::new(),
            command_age_sum: 0,
            command_age_max: None,
            command_age_count: 0,
            lost_state: GapCounter::default(),
            lost_estimate: GapCounter::default(),
            lost_command: GapCounter::default(),
            nominal_period_ns,
            last_wake: None,
            last_command: None,
        }
    }

    /// A plant state.
    pub fn on_state(&mut self, s: &PlantState) {
        let seq = s.header.seq;
        self.lost_state.note(seq);
        let (sched, wake) = (s.tick_scheduled_time_ns, s.tick_wake_time_ns);
        if sched > 0 && wake > 0 {
            self.tick_lateness.record_ns(wake.saturating_sub(sched));
        }
        if let Some(period) = self.nominal_period_ns
            && wake > 0
        {
            if let Some((last_seq, last)) = self.last_wake
                && last_seq + 1 == seq
            {
                self.period_jitter
                    .record_ns(wake.saturating_sub(last).abs_diff(period));
            }
            self.last_wake = Some((seq, wake));
        }
        let c = &s.last_command;
        // The same command is reported by every state until the next one arrives.
        let id = (c.command_seq, c.plant_received_ns);
        if c.valid != 0 && self.last_command != Some(id) {
            self.last_command = Some(id);
            self.loop_latency.record_ns(c.loop_latency_ns());
            let hops = c.hops_ns();
            for (hist, ns) in [
                &mut self.plant_to_estimator,
                &mut self.estimator_compute,
                &mut self.estimator_to_controller,
                &mut self.controller_compute,
                &mut self.controller_to_plant,
            ]
            .into_iter()
            .zip(hops)
            {
                hist.record_ns(ns);
            }
        }
        if s.active_command_state_seq != u64::MAX {
            let age = seq.saturating_sub(s.active_command_state_seq);
            self.command_age_sum += age;
            self.command_age_count += 1;
            self.command_age_max = Some(self.command_age_max.map_or(age, |m| m.max(age)));
        }
    }

    /// An estimate (only its sequence number: the hops come from the plant's timeline).
    pub fn on_estimate(&mut self, e: &Estimate) {
        self.lost_estimate.note(e.header.seq);
    }

    /// A command (only its sequence number).
    pub fn on_command(&mut self, c: &Command) {
        if c.header.seq == 0 {
            // A (re)started controller: its numbering starts again.
            self.lost_command = GapCounter {
                next: None,
                ..self.lost_command
            };
        }
        self.lost_command.note(c.header.seq);
    }

    /// The histograms by report group name (without the `timing.` or `timing.floor.` prefix).
    pub fn histograms(&self) -> [(&'static str, &LatencyHistogram); 8] {
        [
            ("tick_lateness_us", &self.tick_lateness),
            ("period_jitter_us", &self.period_jitter),
            ("loop_latency_us", &self.loop_latency),
            ("hop.plant_to_estimator_us", &self.plant_to_estimator),
            ("hop.estimator_compute_us", &self.estimator_compute),
            (
                "hop.estimator_to_controller_us",
                &self.estimator_to_controller,
            ),
            ("hop.controller_compute_us", &self.controller_compute),
            ("hop.controller_to_plant_us", &self.controller_to_plant),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use esail_bus::CommandTiming;

    fn state(seq: u64) -> PlantState {
        let mut s = PlantState::zeroed();
        s.header.seq = seq;
        s.tick_scheduled_time_ns = seq * 1_000_000 + 1;
        s.tick_wake_time_ns = seq * 1_000_000 + 1 + 20_000 * (seq % 2);
        s.active_command_state_seq = u64::MAX;
        s.last_command = CommandTiming::NONE;
        s
    }

    #[test]
    fn hops_add_up_to_the_loop_latency_and_repeats_count_once() {
        let mut m = TimingMetrics::new(Some(1_000_000));
        m.on_state(&state(0));
        let t0 = 5_000_000;
        let timing = CommandTiming {
            state_seq: 0,
            command_seq: 0,
            state_publish_time_ns: t0,
            estimator_received_ns: t0 + 10_000,
            estimator_compute_ns: 3_000,
            estimate_publish_time_ns: t0 + 13_000,
            controller_received_ns: t0 + 25_000,
            controller_compute_ns: 2_000,
            command_publish_time_ns: t0 + 27_000,
            plant_received_ns: t0 + 40_000,
            valid: 1,
            late: 0,
        };
        for seq in [1, 2] {
            let mut s = state(seq);
            s.last_command = timing;
            s.active_command_state_seq = 0;
            m.on_state(&s);
        }
        let us = |h: &LatencyHistogram| h.stat("p50").unwrap();
        assert_eq!(m.loop_latency.len(), 1);
        assert!((us(&m.loop_latency) - 40.0).abs() < 0.05);
        assert!((us(&m.plant_to_estimator) - 10.0).abs() < 0.01);
        assert!((us(&m.controller_to_plant) - 13.0).abs() < 0.01);
        let parts = us(&m.plant_to_estimator)
            + us(&m.estimator_compute)
            + us(&m.estimator_to_controller)
            + us(&m.controller_compute)
            + us(&m.controller_to_plant);
        assert!((parts - 40.0).abs() < 0.1, "{parts}");
        assert_eq!(m.command_age_max, Some(2));
        // Lateness alternates 0 and 20 µs; so does the period error.
        assert_eq!(m.tick_lateness.len(), 3);
        assert!((m.tick_lateness.stat("max").unwrap() - 20.0).abs() < 0.05);
        assert_eq!(m.period_jitter.len(), 2);
        assert!((m.period_jitter.stat("max").unwrap() - 20.0).abs() < 0.05);
    }

    #[test]
    fn lockstep_states_have_no_lateness() {
        let mut m = TimingMetrics::new(None);
        let mut s = state(3);
        s.tick_scheduled_time_ns = 0;
        m.on_state(&s);
        assert!(m.tick_lateness.is_empty() && m.period_jitter.is_empty());
    }

    #[test]
    fn sequence_gaps_count_lost_samples_and_a_restart_is_not_a_loss() {
        let mut g = GapCounter::default();
        for s in [0, 1, 2, 5, 6, 9] {
            g.note(s);
        }
        assert_eq!(g.lost, 4);
        let mut m = TimingMetrics::new(None);
        for s in [0u64, 1, 3, 0, 1] {
            let mut c = Command::zeroed();
            c.header.seq = s;
            m.on_command(&c);
        }
        assert_eq!(m.lost_command.lost, 1);
    }
}
