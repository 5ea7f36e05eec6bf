//! What the timing faults did, counted by the bench: it replays the decisions of every fault
//! window (the same [`esail_bus::faults`] code the receivers run, keyed by the same sequence
//! numbers and times) on the samples it receives, so the counts need no extra wire field.
//! In lockstep they are exactly what the receivers did; in realtime the decisions are, and
//! `reordered` is estimated with the samples' publish times.

use esail_bus::faults::{FaultCounters, FaultStream, FaultedStream, SlowCompute, StreamFaults};
use esail_bus::serve::sim_time_ns;
use esail_bus::{BenchControl, Command, Estimate, PlantState, ProcessKind};

/// The replayed faults of the three streams and the slow-compute windows.
#[derive(Debug, Clone)]
pub struct FaultMetrics {
    lockstep: bool,
    streams: [FaultedStream<()>; 3],
    slow: [SlowCompute; 2],
    /// Answers of the estimator and the controller that a slow-compute window slowed.
    pub slowed: [u64; 2],
}

impl FaultMetrics {
    /// The faults of the control messages `faults` (as sent to the processes), in lockstep
    /// (simulated time) or realtime (publish times).
    pub fn new(faults: &[BenchControl], lockstep: bool) -> Self {
        let stream = |s| FaultedStream::new(StreamFaults::new(s, 0), ());
        let mut m = FaultMetrics {
            lockstep,
            streams: FaultStream::ALL.map(stream),
            slow: [
                SlowCompute::new(ProcessKind::Estimator),
                SlowCompute::new(ProcessKind::Controller),
            ],
            slowed: [0; 2],
        };
        for message in faults {
            for s in m.streams.iter_mut() {
                s.take_control(message);
            }
            for s in m.slow.iter_mut() {
                s.take_control(message);
            }
        }
        m
    }

    fn pass(&mut self, stream: FaultStream, seq: u64, t_s: f64, publish_ns: u64) {
        let now_ns = if self.lockstep {
            sim_time_ns(t_s)
        } else {
            publish_ns
        };
        let _ = self.streams[stream as usize].pass(&(), seq, t_s, now_ns);
    }

    /// A state the bench received.
    pub fn on_state(&mut self, s: &PlantState) {
        self.pass(
            FaultStream::State,
            s.header.seq,
            s.header.sim_time_s,
            s.header.publish_time_ns,
        );
    }

    /// An estimate.
    pub fn on_estimate(&mut self, e: &Estimate) {
        let h = &e.header;
        self.pass(
            FaultStream::Estimate,
            h.seq,
            h.sim_time_s,
            h.publish_time_ns,
        );
        // The estimator's busy time is keyed by the state it answers.
        if self.slow[0].extra_ns(e.source.state_seq, h.sim_time_s) > 0 {
            self.slowed[0] += 1;
        }
    }

    /// A command.
    pub fn on_command(&mut self, c: &Command) {
        let h = &c.header;
        self.pass(FaultStream::Command, h.seq, h.sim_time_s, h.publish_time_ns);
        if self.slow[1].extra_ns(c.estimate_seq, h.sim_time_s) > 0 {
            self.slowed[1] += 1;
        }
    }

    /// The counters of `stream`.
    pub fn counters(&self, stream: FaultStream) -> FaultCounters {
        self.streams[stream as usize].counters
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use esail_bus::faults::{FaultKind, FaultWindow, encode_stream_fault};

    #[test]
    fn counts_what_the_windows_did_to_the_samples_received() {
        let window = |from_s, until_s, kind| FaultWindow {
            from_s,
            until_s,
            kind,
        };
        let faults = [
            encode_stream_fault(
                FaultStream::Command,
                &window(1.0, 2.0, FaultKind::Delay { delay_ms: 200.0 }),
                1,
            ),
            encode_stream_fault(
                FaultStream::Command,
                &window(3.0, 4.0, FaultKind::DropBurst { burst: 2, every: 5 }),
                1,
            ),
            encode_stream_fault(FaultStream::State, &window(0.0, 0.5, FaultKind::Stale), 1),
        ];
        let mut m = FaultMetrics::new(&faults, true);
        for k in 0..50u64 {
            let mut c = Command::zeroed();
            c.header.seq = k;
            c.header.sim_time_s = k as f64 * 0.1;
            m.on_command(&c);
            let mut s = PlantState::zeroed();
            s.header = c.header;
            m.on_state(&s);
        }
        let c = m.counters(FaultStream::Command);
        assert_eq!(c.delayed, 10);
        // Samples 30..40: seq % 5 < 2 → 30, 31, 35, 36.
        assert_eq!(c.dropped, 4);
        assert_eq!(
            c.reordered, 2,
            "the last two held ones are overtaken when the window ends"
        );
        assert_eq!(m.counters(FaultStream::State).repeated, 5);
        assert_eq!(m.counters(FaultStream::Estimate), FaultCounters::default());
    }
}
