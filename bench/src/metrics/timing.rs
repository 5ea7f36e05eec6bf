//! Timing metrics from the headers of the payloads: tick lateness, period jitter, loop latency
//! and each hop, command age, lost samples.

use super::histogram::LatencyHistogram;
use esail_bus::{Command, Estimate};

/// The plant's report of the last command it received (see docs/architecture.md, "Requests from
/// the bench").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CommandReceipt {
    /// `source.state_seq` of that command.
    pub state_seq: u64,
    /// Its `header.publish_time_ns`.
    pub command_publish_ns: u64,
    /// CLOCK_MONOTONIC time the plant received it, ns.
    pub received_ns: u64,
}

/// The timing facts of one plant state (what the state's header and the plant's timing fields
/// say; `None` where the plant does not report them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateTiming {
    /// `header.seq` (the control tick index).
    pub seq: u64,
    /// `header.sim_time_s`.
    pub sim_time_s: f64,
    /// `header.publish_time_ns`.
    pub publish_ns: u64,
    /// The tick's scheduled wake time, ns (realtime only).
    pub tick_scheduled_ns: Option<u64>,
    /// When the plant woke for the tick, ns.
    pub tick_wake_ns: Option<u64>,
    /// The last command received before this state was published.
    pub last_command: Option<CommandReceipt>,
    /// The state the command applied from this state on answers (`None`: safe input).
    pub active_command_state_seq: Option<u64>,
}

/// Size of the rings that match a sample to the publish time of its source.
const RING: usize = 1024;

/// Publish times of recent samples by sequence number.
#[derive(Debug, Clone)]
struct PublishRing {
    seq: Box<[u64; RING]>,
    time_ns: Box<[u64; RING]>,
}

impl PublishRing {
    fn new() -> Self {
        PublishRing {
            seq: Box::new([u64::MAX; RING]),
            time_ns: Box::new([0; RING]),
        }
    }
    fn insert(&mut self, seq: u64, time_ns: u64) {
        let i = (seq % RING as u64) as usize;
        self.seq[i] = seq;
        self.time_ns[i] = time_ns;
    }
    fn get(&self, seq: u64) -> Option<u64> {
        let i = (seq % RING as u64) as usize;
        (self.seq[i] == seq).then_some(self.time_ns[i])
    }
}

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
    state_publish: PublishRing,
    estimate_publish: PublishRing,
    last_wake: Option<(u64, u64)>,
    last_receipt: Option<CommandReceipt>,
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
            state_publish: PublishRing::new(),
            estimate_publish: PublishRing::new(),
            last_wake: None,
            last_receipt: None,
        }
    }

    /// A plant state.
    pub fn on_state(&mut self, t: &StateTiming) {
        self.lost_state.note(t.seq);
        self.state_publish.insert(t.seq, t.publish_ns);
        if let (Some(sched), Some(wake)) = (t.tick_scheduled_ns, t.tick_wake_ns)
            && sched > 0
        {
            self.tick_lateness.record_ns(wake.saturating_sub(sched));
        }
        if let (Some(period), Some(wake)) = (self.nominal_period_ns, t.tick_wake_ns) {
            if let Some((seq, last)) = self.last_wake
                && seq + 1 == t.seq
            {
                let actual = wake.saturating_sub(last);
                self.period_jitter.record_ns(actual.abs_diff(period));
            }
            self.last_wake = Some((t.seq, wake));
        }
        if let Some(r) = t.last_command
            && self.last_receipt != Some(r)
        {
            self.last_receipt = Some(r);
            if let Some(state_pub) = self.state_publish.get(r.state_seq) {
                self.loop_latency
                    .record_ns(r.received_ns.saturating_sub(state_pub));
            }
            self.controller_to_plant
                .record_ns(r.received_ns.saturating_sub(r.command_publish_ns));
        }
        if let Some(active) = t.active_command_state_seq {
            let age = t.seq.saturating_sub(active);
            self.command_age_sum += age;
            self.command_age_count += 1;
            self.command_age_max = Some(self.command_age_max.map_or(age, |m| m.max(age)));
        }
    }

    /// An estimate.
    pub fn on_estimate(&mut self, e: &Estimate) {
        self.lost_estimate.note(e.header.seq);
        self.estimate_publish
            .insert(e.header.seq, e.header.publish_time_ns);
        self.plant_to_estimator.record_ns(
            e.source
                .received_time_ns
                .saturating_sub(e.source.state_publish_time_ns),
        );
        self.estimator_compute.record_ns(e.source.compute_ns);
    }

    /// A command.
    pub fn on_command(&mut self, c: &Command) {
        if c.header.seq == 0 {
            // A (re)started controller: its numbering starts again.
            self.lost_command = GapCounter {
                next: None,
                ..self.lost_command
            };
        }
        self.lost_command.note(c.header.seq);
        if let Some(est_pub) = self.estimate_publish.get(c.estimate_seq) {
            self.estimator_to_controller
                .record_ns(c.source.received_time_ns.saturating_sub(est_pub));
        }
        self.controller_compute.record_ns(c.source.compute_ns);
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

    fn state(seq: u64, publish_ns: u64) -> StateTiming {
        StateTiming {
            seq,
            sim_time_s: seq as f64 * 0.1,
            publish_ns,
            tick_scheduled_ns: Some(seq * 1_000_000 + 1),
            tick_wake_ns: Some(seq * 1_000_000 + 1 + 20_000 * (seq % 2)),
            last_command: None,
            active_command_state_seq: None,
        }
    }

    #[test]
    fn hops_add_up_to_the_loop_latency_of_a_synthetic_chain() {
        let mut m = TimingMetrics::new(Some(1_000_000));
        let t0 = 5_000_000;
        m.on_state(&state(0, t0));
        let mut e = Estimate::zeroed();
        e.header.seq = 0;
        e.source.state_seq = 0;
        e.source.state_publish_time_ns = t0;
        e.source.received_time_ns = t0 + 10_000;
        e.source.compute_ns = 3_000;
        e.header.publish_time_ns = t0 + 13_000;
        m.on_estimate(&e);
        let mut c = Command::zeroed();
        c.estimate_seq = 0;
        c.source.received_time_ns = t0 + 25_000;
        c.source.compute_ns = 2_000;
        c.header.publish_time_ns = t0 + 27_000;
        m.on_command(&c);
        let mut s1 = state(1, t0 + 1_000_000);
        s1.last_command = Some(CommandReceipt {
            state_seq: 0,
            command_publish_ns: t0 + 27_000,
            received_ns: t0 + 40_000,
        });
        s1.active_command_state_seq = Some(0);
        m.on_state(&s1);
        // The same receipt repeated in the next state is not counted twice.
        let mut s2 = state(2, t0 + 2_000_000);
        s2.last_command = s1.last_command;
        s2.active_command_state_seq = Some(0);
        m.on_state(&s2);
        let us = |h: &LatencyHistogram| h.stat("p50").unwrap();
        assert_eq!(m.loop_latency.len(), 1);
        assert!((us(&m.loop_latency) - 40.0).abs() < 0.05);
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
