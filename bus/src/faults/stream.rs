//! The receiving end of a stream with faults: realises each sample's [`Decision`] with a
//! fixed pool of held copies (allocated once, when the first window arrives), so the hot
//! loop allocates nothing.
//!
//! Time is the caller's, in ns: the simulated time of the current control tick in lockstep
//! (so a hold is realised in whole ticks: a sample is handed at the first tick at or after
//! its hold's end), CLOCK_MONOTONIC in realtime. Out-of-order samples: the newest by sequence
//! number wins; a held sample released after a newer one was handed is discarded and counted
//! in [`FaultCounters::reordered`].

use super::{Decision, FaultWindow, StreamFaults};

/// Most samples held at once on one stream; a hold that finds the pool full loses the sample
/// (counted as dropped).
pub const MAX_HELD_SAMPLES: usize = 128;

/// A hold ends this much early at most: float simulated times of ticks are within it of
/// whole ticks.
const RELEASE_TOLERANCE_NS: u64 = 1_000;

/// What the faults did on a stream.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FaultCounters {
    /// Samples held back (delay or jitter).
    pub delayed: u64,
    /// Samples lost (drop, or no room to hold them).
    pub dropped: u64,
    /// Times the previous sample was handed again (stale).
    pub repeated: u64,
    /// Held samples discarded because a newer one had been handed first.
    pub reordered: u64,
}

/// What the receiver is handed.
#[derive(Debug)]
pub enum Handed<'a, T> {
    /// A sample to act on, new to the receiver.
    Fresh(&'a T),
    /// The previous sample again (stale), its header unchanged.
    Stale(&'a T),
    /// Nothing new (dropped, held, or stale before any sample).
    Nothing,
}

#[derive(Debug, Clone, Copy)]
struct Held {
    release_ns: u64,
    seq: u64,
    slot: usize,
}

/// A stream's faults and the samples they hold.
#[derive(Debug, Clone)]
pub struct FaultedStream<T: Copy> {
    faults: StreamFaults,
    blank: Box<T>,
    slots: Vec<T>,
    free: Vec<usize>,
    held: Vec<Held>,
    previous: Option<usize>,
    newest_handed: Option<u64>,
    /// What the faults did so far.
    pub counters: FaultCounters,
}

impl<T: Copy> FaultedStream<T> {
    /// A stream with `faults` (maybe none yet); `blank` fills the pool.
    pub fn new(faults: StreamFaults, blank: T) -> Self {
        let mut stream = FaultedStream {
            faults: StreamFaults::new(faults.stream(), 0),
            blank: Box::new(blank),
            slots: Vec::new(),
            free: Vec::new(),
            held: Vec::new(),
            previous: None,
            newest_handed: None,
            counters: FaultCounters::default(),
        };
        stream.faults = faults;
        if !stream.faults.is_empty() {
            stream.allocate();
        }
        stream
    }

    fn allocate(&mut self) {
        if self.slots.is_empty() {
            // One slot per held sample, one for the previous sample and one being swapped in.
            self.slots = vec![*self.blank; MAX_HELD_SAMPLES + 2];
            self.free = (0..self.slots.len()).collect();
            self.held = Vec::with_capacity(MAX_HELD_SAMPLES + 2);
        }
    }

    /// The windows.
    pub fn faults(&self) -> &StreamFaults {
        &self.faults
    }

    /// Adds a window (allocates the pool on the first one: call before the run starts).
    pub fn push(&mut self, window: FaultWindow) {
        self.faults.push(window);
        self.allocate();
    }

    /// Adds the window of a `StreamFault` control message for this stream. True when it was
    /// one.
    pub fn take_control(&mut self, message: &crate::BenchControl) -> bool {
        let taken = self.faults.take_control(message);
        if taken {
            self.allocate();
        }
        taken
    }

    /// True when the stream has no fault: [`pass`](Self::pass) hands every sample at once.
    pub fn is_empty(&self) -> bool {
        self.faults.is_empty()
    }

    /// Sample `sample` (sequence number `seq` on its stream, simulated time `t_s`) arrives at
    /// `now_ns`: what the receiver is handed now.
    pub fn pass<'a>(&'a mut self, sample: &'a T, seq: u64, t_s: f64, now_ns: u64) -> Handed<'a, T> {
        if self.faults.is_empty() {
            return Handed::Fresh(sample);
        }
        match self.faults.decide(seq, t_s) {
            Decision::Deliver => {
                // Held samples due now are older than this one: overtaken (their slots
                // go back to the pool).
                while let Some(h) = self.pop_due(now_ns) {
                    self.counters.reordered += 1;
                    self.free.push(h.slot);
                }
                let slot = self.take_slot();
                self.slots[slot] = *sample;
                self.hand(slot, seq);
                Handed::Fresh(sample)
            }
            Decision::Hold { delay_ns } => {
                self.counters.delayed += 1;
                if self.held.len() >= MAX_HELD_SAMPLES {
                    self.counters.dropped += 1;
                } else {
                    let slot = self.take_slot();
                    self.slots[slot] = *sample;
                    let release_ns = now_ns.saturating_add(delay_ns);
                    let at = self.held.partition_point(|h| h.release_ns <= release_ns);
                    self.held.insert(
                        at,
                        Held {
                            release_ns,
                            seq,
                            slot,
                        },
                    );
                }
                self.release(now_ns)
            }
            Decision::Drop => {
                self.counters.dropped += 1;
                self.release(now_ns)
            }
            Decision::Stale => {
                self.counters.repeated += 1;
                match self.previous {
                    Some(slot) => Handed::Stale(&self.slots[slot]),
                    None => Handed::Nothing,
                }
            }
        }
    }

    /// The newest held sample whose hold has ended by `now_ns`, if it is newer than every
    /// sample handed so far (older ones are discarded and counted).
    pub fn release(&mut self, now_ns: u64) -> Handed<'_, T> {
        let mut newest: Option<Held> = None;
        while let Some(h) = self.pop_due(now_ns) {
            match newest {
                Some(n) if n.seq > h.seq => {
                    self.counters.reordered += 1;
                    self.free.push(h.slot);
                }
                _ => {
                    if let Some(n) = newest.replace(h) {
                        self.counters.reordered += 1;
                        self.free.push(n.slot);
                    }
                }
            }
        }
        match newest {
            Some(h) if self.newest_handed.is_none_or(|n| h.seq > n) => {
                self.hand(h.slot, h.seq);
                Handed::Fresh(&self.slots[h.slot])
            }
            Some(h) => {
                self.counters.reordered += 1;
                self.free.push(h.slot);
                Handed::Nothing
            }
            None => Handed::Nothing,
        }
    }

    /// When the next held sample is due, ns (`None`: none held).
    pub fn next_release_ns(&self) -> Option<u64> {
        self.held.first().map(|h| h.release_ns)
    }

    fn pop_due(&mut self, now_ns: u64) -> Option<Held> {
        if self
            .held
            .first()
            .is_some_and(|h| h.release_ns <= now_ns.saturating_add(RELEASE_TOLERANCE_NS))
        {
            Some(self.held.remove(0))
        } else {
            None
        }
    }

    fn take_slot(&mut self) -> usize {
        self.free
            .pop()
            .expect("the pool has a slot per held sample and two more")
    }

    /// `slot` (sample `seq`) is handed: it becomes the previous sample.
    fn hand(&mut self, slot: usize, seq: u64) {
        if let Some(old) = self.previous.replace(slot) {
            self.free.push(old);
        }
        self.newest_handed = Some(seq);
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Distribution, FaultKind, FaultStream};
    use super::*;

    const TICK_NS: u64 = 100_000_000;

    fn stream(kinds: &[(f64, f64, FaultKind)]) -> FaultedStream<u64> {
        let mut s = FaultedStream::new(StreamFaults::new(FaultStream::State, 3), 0u64);
        for &(from_s, until_s, kind) in kinds {
            s.push(FaultWindow {
                from_s,
                until_s,
                kind,
            });
        }
        s
    }

    /// Runs ticks 0..n (sample k = k, at 0.1·k s) and returns what was handed at each tick:
    /// Some(sample), with `stale` marked by adding 1000.
    fn run(s: &mut FaultedStream<u64>, n: u64) -> Vec<Option<u64>> {
        (0..n)
            .map(|k| match s.pass(&k, k, k as f64 * 0.1, k * TICK_NS) {
                Handed::Fresh(x) => Some(*x),
                Handed::Stale(x) => Some(*x + 1000),
                Handed::Nothing => None,
            })
            .collect()
    }

    #[test]
    fn a_delay_of_three_ticks_hands_sample_k_minus_3() {
        let mut s = stream(&[(0.0, f64::INFINITY, FaultKind::Delay { delay_ms: 300.0 })]);
        let handed = run(&mut s, 8);
        assert_eq!(
            handed,
            [
                None,
                None,
                None,
                Some(0),
                Some(1),
                Some(2),
                Some(3),
                Some(4)
            ]
        );
        assert_eq!(s.counters.delayed, 8);
        // A delay that is not a whole number of ticks is rounded up.
        let mut s = stream(&[(0.0, f64::INFINITY, FaultKind::Delay { delay_ms: 250.0 })]);
        assert_eq!(run(&mut s, 5), [None, None, None, Some(0), Some(1)]);
    }

    #[test]
    fn a_delay_window_ending_overtakes_the_held_samples() {
        let mut s = stream(&[(0.2, 0.45, FaultKind::Delay { delay_ms: 200.0 })]);
        // Samples 2, 3, 4 held two ticks; 5 comes at once and overtakes 3 and 4.
        let handed = run(&mut s, 7);
        assert_eq!(
            handed,
            [Some(0), Some(1), None, None, Some(2), Some(5), Some(6)]
        );
        assert_eq!(s.counters.delayed, 3);
        assert_eq!(s.counters.reordered, 2);
    }

    #[test]
    fn drop_hands_nothing_and_stale_hands_the_previous_sample() {
        let mut s = stream(&[
            (0.2, 0.35, FaultKind::DropBurst { burst: 1, every: 1 }),
            (0.45, 0.65, FaultKind::Stale),
        ]);
        let handed = run(&mut s, 8);
        assert_eq!(
            handed,
            [
                Some(0),
                Some(1),
                None,
                None,
                Some(4),
                Some(1004),
                Some(1004),
                Some(7)
            ]
        );
        assert_eq!(s.counters.dropped, 2);
        assert_eq!(s.counters.repeated, 2);
        // Stale before any sample: nothing.
        let mut s = stream(&[(0.0, 0.15, FaultKind::Stale)]);
        assert_eq!(run(&mut s, 3), [None, None, Some(2)]);
    }

    #[test]
    fn jitter_is_deterministic_and_newest_wins() {
        let jitter = FaultKind::Jitter {
            distribution_ms: Distribution::Uniform {
                min: 0.0,
                max: 400.0,
            },
        };
        let mut a = stream(&[(0.0, f64::INFINITY, jitter)]);
        let mut b = stream(&[(0.0, f64::INFINITY, jitter)]);
        let handed = run(&mut a, 200);
        assert_eq!(handed, run(&mut b, 200));
        // Handed samples only ever increase.
        let fresh: Vec<u64> = handed.iter().flatten().copied().collect();
        assert!(fresh.windows(2).all(|w| w[0] < w[1]), "{fresh:?}");
        assert!(a.counters.reordered > 0);
        assert!(a.counters.delayed > 150);
        let lost = a.counters.reordered as usize + fresh.len() + a.held.len();
        assert_eq!(lost, 200, "every sample is handed, discarded or still held");
    }

    #[test]
    fn realtime_holds_release_by_wall_time() {
        let mut s = stream(&[(0.0, f64::INFINITY, FaultKind::Delay { delay_ms: 5.0 })]);
        assert!(matches!(s.pass(&7, 0, 0.0, 1_000_000), Handed::Nothing));
        assert_eq!(s.next_release_ns(), Some(6_000_000));
        assert!(matches!(s.release(5_000_000), Handed::Nothing));
        assert!(matches!(s.release(6_000_000), Handed::Fresh(7)));
        assert_eq!(s.next_release_ns(), None);
    }

    #[test]
    fn a_full_pool_loses_the_sample() {
        let mut s = stream(&[(0.0, f64::INFINITY, FaultKind::Delay { delay_ms: 1e6 })]);
        for k in 0..(MAX_HELD_SAMPLES as u64 + 5) {
            let _ = s.pass(&k, k, k as f64 * 0.1, k * TICK_NS);
        }
        assert_eq!(s.counters.dropped, 5);
        assert_eq!(s.held.len(), MAX_HELD_SAMPLES);
    }
}
