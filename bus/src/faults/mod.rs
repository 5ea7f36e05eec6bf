//! Timing faults of a scenario, with no IO: which fault windows a stream has, the decision
//! for each sample (deliver now, hold it, drop it, hand the previous one again), how a
//! receiver realises those decisions ([`FaultedStream`]), and the extra compute time of a
//! slow-compute window ([`SlowCompute`]). Beside them, the sensor faults on a remote unit's
//! position as the estimator reads it ([`PositionFault`]), which travel the same way.
//!
//! Faults act where a stream is received: the estimator's serve loop for `state`, the
//! controller's for `estimate`, the plant's command bookkeeping for `command` (and the
//! in-process loop of esail-tests at the same three places). Every decision is a function of
//! the scenario seed, the stream, the window and the sample's sequence number and simulated
//! time only, so the bench can replay them to count them, and a lockstep run with faults is
//! deterministic.
//!
//! ```
//! use esail_bus::faults::{Decision, FaultKind, FaultStream, FaultWindow, StreamFaults};
//! let mut faults = StreamFaults::new(FaultStream::Command, 42);
//! faults.push(FaultWindow { from_s: 1.0, until_s: 2.0, kind: FaultKind::Delay { delay_ms: 300.0 } });
//! assert_eq!(faults.decide(10, 0.5), Decision::Deliver);
//! assert_eq!(faults.decide(15, 1.5), Decision::Hold { delay_ns: 300_000_000 });
//! ```

mod draw;
mod position;
mod stream;

pub use draw::{Distribution, DrawKey, EMPIRICAL_PROBABILITIES};
pub use position::{PositionFault, PositionFaultKind};
pub use stream::{FaultCounters, FaultedStream, Handed, MAX_HELD_SAMPLES};

use crate::{BenchControl, ControlKind, Header, ProcessKind};

/// A stream a timing fault applies to; the discriminant is its wire index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum FaultStream {
    /// Plant state, received by the estimator.
    State = 0,
    /// Estimate, received by the controller.
    Estimate = 1,
    /// Command, received by the plant.
    Command = 2,
}

impl FaultStream {
    /// The three streams, in wire order.
    pub const ALL: [FaultStream; 3] = [
        FaultStream::State,
        FaultStream::Estimate,
        FaultStream::Command,
    ];

    /// The name in scenarios and reports.
    pub fn name(self) -> &'static str {
        match self {
            FaultStream::State => "state",
            FaultStream::Estimate => "estimate",
            FaultStream::Command => "command",
        }
    }

    fn from_wire(index: u32) -> Option<FaultStream> {
        FaultStream::ALL.into_iter().find(|s| *s as u32 == index)
    }
}

/// What a fault window does to each sample of its stream.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FaultKind {
    /// A fixed delay, ms (wall time in realtime; simulated, rounded up to whole control ticks,
    /// in lockstep).
    Delay {
        /// The delay, ms.
        delay_ms: f64,
    },
    /// A random extra delay per sample, ms.
    Jitter {
        /// Its distribution, ms.
        distribution_ms: Distribution,
    },
    /// Each sample lost with `probability`.
    Drop {
        /// Probability of loss, in [0, 1].
        probability: f64,
    },
    /// `burst` consecutive samples lost in every `every` (by sequence number: sample `seq` is
    /// lost when `seq % every < burst`).
    DropBurst {
        /// Samples lost in a row.
        burst: u32,
        /// Period, samples.
        every: u32,
    },
    /// The receiver is handed the previous sample again, its sequence number and time tag
    /// unchanged.
    Stale,
}

/// A fault on a stream for the samples whose simulated time is in [`from_s`, `until_s`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaultWindow {
    /// Start, simulated s.
    pub from_s: f64,
    /// End (excluded), simulated s; infinite: to the end of the run.
    pub until_s: f64,
    /// What it does.
    pub kind: FaultKind,
}

impl FaultWindow {
    /// True for a sample of simulated time `t_s`.
    pub fn covers(&self, t_s: f64) -> bool {
        self.from_s <= t_s && t_s < self.until_s
    }
}

/// What happens to one sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decision {
    /// Handed to the receiver at once.
    Deliver,
    /// Handed `delay_ns` later (wall ns in realtime, simulated ns in lockstep).
    Hold {
        /// The hold, ns.
        delay_ns: u64,
    },
    /// Lost: the receiver gets nothing new.
    Drop,
    /// The receiver is handed the previous sample again instead.
    Stale,
}

/// Most fault windows on one stream (the bench sends at most 48 timed events in all).
pub const MAX_WINDOWS: usize = 48;

/// The fault windows of one stream and the seed of their draws.
#[derive(Debug, Clone)]
pub struct StreamFaults {
    stream: FaultStream,
    seed: u64,
    windows: Vec<FaultWindow>,
}

impl StreamFaults {
    /// No fault yet on `stream`, draws seeded by `seed`.
    pub fn new(stream: FaultStream, seed: u64) -> Self {
        StreamFaults {
            stream,
            seed,
            windows: Vec::new(),
        }
    }

    /// The stream.
    pub fn stream(&self) -> FaultStream {
        self.stream
    }

    /// Adds a window (in the order the scenario lists them: a window's draws are keyed by its
    /// place); one equal to a window already there is ignored (a restarted process's timeline
    /// is sent to every process again).
    pub fn push(&mut self, window: FaultWindow) {
        if self.windows.contains(&window) {
            return;
        }
        if self.windows.is_empty() {
            self.windows.reserve_exact(MAX_WINDOWS);
        }
        self.windows.push(window);
    }

    /// Sets the seed (every fault message carries it; they all carry the scenario's).
    pub fn set_seed(&mut self, seed: u64) {
        self.seed = seed;
    }

    /// True when the stream has no fault window.
    pub fn is_empty(&self) -> bool {
        self.windows.is_empty()
    }

    /// True when some window hands stale samples (the receiver must keep the previous one).
    pub fn has_stale(&self) -> bool {
        self.windows.iter().any(|w| w.kind == FaultKind::Stale)
    }

    /// The decision for sample `seq` of simulated time `t_s`. A drop wins over a stale
    /// window, which wins over the delays; the delays of overlapping windows add up.
    pub fn decide(&self, seq: u64, t_s: f64) -> Decision {
        let mut delay_ms = 0.0;
        let mut stale = false;
        for (i, w) in self.windows.iter().enumerate() {
            if !w.covers(t_s) {
                continue;
            }
            let key = DrawKey {
                seed: self.seed,
                tag: self.stream as u64,
                window: i as u64,
                seq,
            };
            match w.kind {
                FaultKind::Delay { delay_ms: d } => delay_ms += d.max(0.0),
                FaultKind::Jitter { distribution_ms } => {
                    delay_ms += distribution_ms.sample(key.unit(0), key.unit(1))
                }
                FaultKind::Drop { probability } => {
                    if key.unit(0) < probability {
                        return Decision::Drop;
                    }
                }
                FaultKind::DropBurst { burst, every } => {
                    if every > 0 && seq % u64::from(every) < u64::from(burst) {
                        return Decision::Drop;
                    }
                }
                FaultKind::Stale => stale = true,
            }
        }
        let delay_ns = (delay_ms * 1e6).round();
        if stale {
            Decision::Stale
        } else if delay_ns >= 1.0 {
            Decision::Hold {
                delay_ns: delay_ns.min(u64::MAX as f64) as u64,
            }
        } else {
            Decision::Deliver
        }
    }

    /// Adds the window of a [`ControlKind::StreamFault`] message for this stream (others are
    /// ignored). True when it was one.
    pub fn take_control(&mut self, message: &BenchControl) -> bool {
        match decode_stream_fault(message) {
            Some((stream, window, seed)) if stream == self.stream => {
                self.seed = seed;
                self.push(window);
                true
            }
            _ => false,
        }
    }
}

const KIND_DELAY: u32 = 1;
const KIND_JITTER: u32 = 2;
const KIND_DROP: u32 = 3;
const KIND_DROP_BURST: u32 = 4;
const KIND_STALE: u32 = 5;

fn until_ns(until_s: f64) -> u64 {
    if until_s.is_finite() {
        (until_s * 1e9).round().max(0.0) as u64
    } else {
        u64::MAX
    }
}

fn until_s(until_ns: u64) -> f64 {
    if until_ns == u64::MAX {
        f64::INFINITY
    } else {
        until_ns as f64 * 1e-9
    }
}

fn fault_message(
    kind: ControlKind,
    index: u32,
    from_s: f64,
    until: f64,
    seed: u64,
    values: [f64; 4],
) -> BenchControl {
    let mut msg = BenchControl::new(kind);
    msg.header = Header {
        seq: seed,
        sim_time_s: from_s,
        step: until_ns(until),
        ..Header::ZERO
    };
    msg.index = index;
    msg.values = values;
    msg
}

/// The [`ControlKind::StreamFault`] message of `window` on `stream`, draws seeded by `seed`.
pub fn encode_stream_fault(stream: FaultStream, window: &FaultWindow, seed: u64) -> BenchControl {
    let (code, distribution, values) = match window.kind {
        FaultKind::Delay { delay_ms } => (KIND_DELAY, 0, [delay_ms, 0.0, 0.0, 0.0]),
        FaultKind::Jitter { distribution_ms } => {
            let (d, p) = distribution_ms.to_wire();
            (KIND_JITTER, d, p)
        }
        FaultKind::Drop { probability } => (KIND_DROP, 0, [probability, 0.0, 0.0, 0.0]),
        FaultKind::DropBurst { burst, every } => {
            (KIND_DROP_BURST, 0, [burst as f64, every as f64, 0.0, 0.0])
        }
        FaultKind::Stale => (KIND_STALE, 0, [0.0; 4]),
    };
    let index = stream as u32 | code << 8 | distribution << 16;
    fault_message(
        ControlKind::StreamFault,
        index,
        window.from_s,
        window.until_s,
        seed,
        values,
    )
}

/// The stream, window and seed of a [`ControlKind::StreamFault`] message (`None` for any
/// other message or an unknown code).
pub fn decode_stream_fault(message: &BenchControl) -> Option<(FaultStream, FaultWindow, u64)> {
    if message.kind() != Ok(ControlKind::StreamFault) {
        return None;
    }
    let stream = FaultStream::from_wire(message.index & 0xff)?;
    let p = message.values;
    let kind = match (message.index >> 8) & 0xff {
        KIND_DELAY => FaultKind::Delay { delay_ms: p[0] },
        KIND_JITTER => FaultKind::Jitter {
            distribution_ms: Distribution::from_wire(message.index >> 16, p)?,
        },
        KIND_DROP => FaultKind::Drop { probability: p[0] },
        KIND_DROP_BURST => FaultKind::DropBurst {
            burst: p[0] as u32,
            every: p[1] as u32,
        },
        KIND_STALE => FaultKind::Stale,
        _ => return None,
    };
    let window = FaultWindow {
        from_s: message.header.sim_time_s,
        until_s: until_s(message.header.step),
        kind,
    };
    Some((stream, window, message.header.seq))
}

/// Most extra compute time per answer, µs: longer draws are cut to it (a busy wait this long
/// already silences the process's heartbeat for ten periods).
pub const MAX_SLOW_COMPUTE_US: f64 = 1e6;

/// Slow-compute windows of one process: an extra busy time per answer (at most
/// [`MAX_SLOW_COMPUTE_US`]).
#[derive(Debug, Clone)]
pub struct SlowCompute {
    process: ProcessKind,
    seed: u64,
    windows: Vec<(f64, f64, Distribution)>,
}

impl SlowCompute {
    /// No window yet for `process` (estimator or controller).
    pub fn new(process: ProcessKind) -> Self {
        SlowCompute {
            process,
            seed: 0,
            windows: Vec::new(),
        }
    }

    /// True when there is no window.
    pub fn is_empty(&self) -> bool {
        self.windows.is_empty()
    }

    /// The extra compute time for the answer to input `seq` of simulated time `t_s`, ns (the
    /// sum over the windows covering it).
    pub fn extra_ns(&self, seq: u64, t_s: f64) -> u64 {
        let mut extra_us = 0.0;
        for (i, (from_s, until_s, distribution_us)) in self.windows.iter().enumerate() {
            if *from_s <= t_s && t_s < *until_s {
                let key = DrawKey {
                    seed: self.seed,
                    tag: 16 + self.process as u64,
                    window: i as u64,
                    seq,
                };
                extra_us += distribution_us.sample(key.unit(0), key.unit(1));
            }
        }
        (extra_us.min(MAX_SLOW_COMPUTE_US) * 1e3).round() as u64
    }

    /// Adds the window of a [`ControlKind::SlowCompute`] message for this process. True when
    /// it was one.
    pub fn take_control(&mut self, message: &BenchControl) -> bool {
        match decode_slow_compute(message) {
            Some((process, from_s, until, distribution, seed)) if process == self.process => {
                self.seed = seed;
                if self.windows.is_empty() {
                    self.windows.reserve_exact(MAX_WINDOWS);
                }
                if !self.windows.contains(&(from_s, until, distribution)) {
                    self.windows.push((from_s, until, distribution));
                }
                true
            }
            _ => false,
        }
    }
}

/// The [`ControlKind::SlowCompute`] message: `process` spends an extra time drawn from
/// `distribution_us` (µs) per answer for the inputs of simulated time in [from, until).
pub fn encode_slow_compute(
    process: ProcessKind,
    from_s: f64,
    until_s: f64,
    distribution_us: Distribution,
    seed: u64,
) -> BenchControl {
    let (code, p) = distribution_us.to_wire();
    fault_message(
        ControlKind::SlowCompute,
        process as u32 | code << 16,
        from_s,
        until_s,
        seed,
        p,
    )
}

/// The process, window and seed of a [`ControlKind::SlowCompute`] message.
pub fn decode_slow_compute(
    message: &BenchControl,
) -> Option<(ProcessKind, f64, f64, Distribution, u64)> {
    if message.kind() != Ok(ControlKind::SlowCompute) {
        return None;
    }
    let process = ProcessKind::try_from(message.index & 0xff).ok()?;
    let distribution = Distribution::from_wire(message.index >> 16, message.values)?;
    Some((
        process,
        message.header.sim_time_s,
        until_s(message.header.step),
        distribution,
        message.header.seq,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn faults(kind: FaultKind) -> StreamFaults {
        let mut f = StreamFaults::new(FaultStream::Estimate, 7);
        f.push(FaultWindow {
            from_s: 1.0,
            until_s: 3.0,
            kind,
        });
        f
    }

    #[test]
    fn a_window_acts_from_its_start_to_its_end_only() {
        let f = faults(FaultKind::Stale);
        assert_eq!(f.decide(0, 0.999), Decision::Deliver);
        assert_eq!(f.decide(1, 1.0), Decision::Stale);
        assert_eq!(f.decide(2, 2.999), Decision::Stale);
        assert_eq!(f.decide(3, 3.0), Decision::Deliver);
    }

    #[test]
    fn drop_probability_and_bursts() {
        let f = faults(FaultKind::Drop { probability: 0.2 });
        let n = 100_000;
        let dropped = (0..n)
            .filter(|seq| f.decide(*seq, 2.0) == Decision::Drop)
            .count() as f64;
        // Binomial: std √(n p (1 − p)) = 126.
        assert!((dropped - 0.2 * n as f64).abs() < 5.0 * 126.5, "{dropped}");
        let f = faults(FaultKind::DropBurst {
            burst: 3,
            every: 10,
        });
        let lost: Vec<u64> = (0..25)
            .filter(|s| f.decide(*s, 2.0) == Decision::Drop)
            .collect();
        assert_eq!(lost, [0, 1, 2, 10, 11, 12, 20, 21, 22]);
        assert!(faults(FaultKind::Drop { probability: 0.0 }).decide(5, 2.0) == Decision::Deliver);
        assert!(faults(FaultKind::Drop { probability: 1.0 }).decide(5, 2.0) == Decision::Drop);
    }

    #[test]
    fn delays_add_up_and_drops_win() {
        let mut f = faults(FaultKind::Delay { delay_ms: 100.0 });
        f.push(FaultWindow {
            from_s: 0.0,
            until_s: f64::INFINITY,
            kind: FaultKind::Delay { delay_ms: 50.0 },
        });
        assert_eq!(
            f.decide(0, 2.0),
            Decision::Hold {
                delay_ns: 150_000_000
            }
        );
        assert_eq!(
            f.decide(0, 5.0),
            Decision::Hold {
                delay_ns: 50_000_000
            }
        );
        f.push(FaultWindow {
            from_s: 4.0,
            until_s: 6.0,
            kind: FaultKind::DropBurst { burst: 1, every: 1 },
        });
        assert_eq!(f.decide(0, 5.0), Decision::Drop);
    }

    #[test]
    fn seeded_jitter_is_reproducible_and_per_stream() {
        let jitter = FaultKind::Jitter {
            distribution_ms: Distribution::Exponential { mean: 20.0 },
        };
        let a = faults(jitter);
        let b = faults(jitter);
        let mut other_stream = StreamFaults::new(FaultStream::Command, 7);
        other_stream.push(FaultWindow {
            from_s: 1.0,
            until_s: 3.0,
            kind: jitter,
        });
        let seq_a: Vec<Decision> = (0..50).map(|s| a.decide(s, 2.0)).collect();
        let seq_b: Vec<Decision> = (0..50).map(|s| b.decide(s, 2.0)).collect();
        let seq_c: Vec<Decision> = (0..50).map(|s| other_stream.decide(s, 2.0)).collect();
        assert_eq!(seq_a, seq_b);
        assert_ne!(seq_a, seq_c);
        let mut reseeded = faults(jitter);
        reseeded.set_seed(8);
        assert_ne!(
            (0..50).map(|s| reseeded.decide(s, 2.0)).collect::<Vec<_>>(),
            seq_a
        );
    }

    #[test]
    fn control_messages_round_trip() {
        let windows = [
            FaultKind::Delay { delay_ms: 50.0 },
            FaultKind::Jitter {
                distribution_ms: Distribution::Normal {
                    mean: 1.0,
                    std: 2.0,
                },
            },
            FaultKind::Drop { probability: 0.25 },
            FaultKind::DropBurst {
                burst: 3,
                every: 10,
            },
            FaultKind::Stale,
        ];
        for (i, kind) in windows.into_iter().enumerate() {
            let w = FaultWindow {
                from_s: 1.5,
                until_s: if i % 2 == 0 { 4.25 } else { f64::INFINITY },
                kind,
            };
            let msg = encode_stream_fault(FaultStream::Command, &w, 99);
            assert_eq!(
                decode_stream_fault(&msg),
                Some((FaultStream::Command, w, 99))
            );
            let mut on_state = StreamFaults::new(FaultStream::State, 0);
            assert!(!on_state.take_control(&msg));
            assert!(on_state.is_empty());
        }
        let msg = encode_slow_compute(
            ProcessKind::Controller,
            2.0,
            3.0,
            Distribution::Constant { value: 300.0 },
            5,
        );
        let mut slow = SlowCompute::new(ProcessKind::Controller);
        assert!(!SlowCompute::new(ProcessKind::Estimator).take_control(&msg));
        assert!(slow.take_control(&msg));
        assert_eq!(slow.extra_ns(0, 1.9), 0);
        assert_eq!(slow.extra_ns(0, 2.5), 300_000);
    }
}
