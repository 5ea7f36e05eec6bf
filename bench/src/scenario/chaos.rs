//! The `[chaos]` table: a seeded schedule of faults on the estimator and the controller,
//! expanded into ordinary `[[event]]`s when the scenario is loaded, so a chaos run is a normal
//! run (same validation, report, record and verdict). Faults never overlap: each starts after
//! the previous one has ended, so every outage has its own recovery to check.

use super::event::{EventAction, TargetProcess, TimedEvent};
use super::faults::TimingStream;
use super::validate::MAX_TIMED_EVENTS;
use esail_bus::faults::DrawKey;
use serde::{Deserialize, Serialize};

/// A fault the chaos schedule may inject (key `chaos.faults`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ChaosFault {
    /// SIGKILL, and a restart `outage` later.
    Kill,
    /// SIGSTOP, and SIGCONT `outage` later.
    Pause,
    /// Kill and start again at once.
    Restart,
    /// `slow-compute-us` extra per answer for `outage`.
    SlowCompute,
    /// `delay-ms` on the process's output stream for `outage`.
    Delay,
    /// Each sample of the process's output stream lost with `drop-probability` for `outage`.
    Drop,
}

impl ChaosFault {
    /// Whether the processes apply it (a timed event, counted against the control service's
    /// capacity) rather than the bench.
    fn is_timed(self) -> bool {
        matches!(
            self,
            ChaosFault::SlowCompute | ChaosFault::Delay | ChaosFault::Drop
        )
    }
}

/// `[chaos]`, documented in docs/scenarios.md.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct ChaosSettings {
    /// Seed of the schedule (default: the scenario's `seed`).
    pub seed: Option<u64>,
    /// No fault starts before this simulated time, s (default 20).
    pub from_s: f64,
    /// Every fault has ended by this simulated time, s (default: 30 s before the end, so the
    /// run ends with the loop closed again).
    pub until_s: Option<f64>,
    /// Mean quiet time between two faults, simulated s (exponential; default 20).
    pub mean_gap_s: f64,
    /// Range of a fault's length, simulated s (uniform; default [3, 12]).
    pub outage_s: [f64; 2],
    /// The faults to draw from (default all six).
    pub faults: Vec<ChaosFault>,
    /// The processes to hit (default both).
    pub processes: Vec<TargetProcess>,
    /// Delay of a `delay` fault, ms (default 50).
    pub delay_ms: f64,
    /// Loss probability of a `drop` fault (default 0.5).
    pub drop_probability: f64,
    /// Extra compute time of a `slow-compute` fault, µs (default 20 000).
    pub slow_compute_us: f64,
}

impl Default for ChaosSettings {
    fn default() -> Self {
        ChaosSettings {
            seed: None,
            from_s: 20.0,
            until_s: None,
            mean_gap_s: 20.0,
            outage_s: [3.0, 12.0],
            faults: vec![
                ChaosFault::Kill,
                ChaosFault::Pause,
                ChaosFault::Restart,
                ChaosFault::SlowCompute,
                ChaosFault::Delay,
                ChaosFault::Drop,
            ],
            processes: vec![TargetProcess::Estimator, TargetProcess::Controller],
            delay_ms: 50.0,
            drop_probability: 0.5,
            slow_compute_us: 20_000.0,
        }
    }
}

/// Draw tag of the chaos schedule (apart from the stream and process tags of the faults).
const CHAOS_TAG: u64 = 0xC4A0_5000;

impl ChaosSettings {
    /// The key, what it must hold and what it holds, of the first bad value, if any.
    pub fn problem(
        &self,
        duration_s: f64,
        realtime: bool,
    ) -> Option<(&'static str, String, String)> {
        let until = self.until(duration_s);
        let [lo, hi] = self.outage_s;
        if !(self.from_s.is_finite() && self.from_s >= 0.0 && self.from_s < until) {
            return Some((
                "chaos.from-s",
                format!("a time ≥ 0 before chaos.until-s ({until} s)"),
                self.from_s.to_string(),
            ));
        }
        if !(until.is_finite() && until <= duration_s) {
            return Some((
                "chaos.until-s",
                "a time within duration-s".into(),
                until.to_string(),
            ));
        }
        if !(self.mean_gap_s.is_finite() && self.mean_gap_s > 0.0) {
            return Some((
                "chaos.mean-gap-s",
                "a positive time, s".into(),
                self.mean_gap_s.to_string(),
            ));
        }
        if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo <= hi) {
            return Some((
                "chaos.outage-s",
                "[min, max] with 0 < min ≤ max, s".into(),
                format!("{:?}", self.outage_s),
            ));
        }
        if self.faults.is_empty() {
            return Some(("chaos.faults", "at least one fault".into(), "[]".into()));
        }
        if !realtime && self.faults.iter().any(|f| !f.is_timed()) {
            return Some((
                "chaos.faults",
                "in lockstep only slow-compute, delay and drop (the plant waits for every \
                 command: killing, pausing or restarting a process needs mode = \"realtime\")"
                    .into(),
                format!("{:?}", self.faults),
            ));
        }
        if self.processes.is_empty() {
            return Some((
                "chaos.processes",
                "at least one process".into(),
                "[]".into(),
            ));
        }
        if !(self.delay_ms.is_finite() && self.delay_ms > 0.0) {
            return Some((
                "chaos.delay-ms",
                "a positive delay, ms".into(),
                self.delay_ms.to_string(),
            ));
        }
        if !(0.0..=1.0).contains(&self.drop_probability) {
            return Some((
                "chaos.drop-probability",
                "a probability in [0, 1]".into(),
                self.drop_probability.to_string(),
            ));
        }
        if !(self.slow_compute_us.is_finite() && self.slow_compute_us > 0.0) {
            return Some((
                "chaos.slow-compute-us",
                "a positive time, µs".into(),
                self.slow_compute_us.to_string(),
            ));
        }
        None
    }

    fn until(&self, duration_s: f64) -> f64 {
        self.until_s.unwrap_or(duration_s - 30.0)
    }

    /// The schedule as events, for a run of `duration_s` with scenario seed `seed`;
    /// `timed_budget`: how many more events the processes may apply (the timed faults stop
    /// being drawn when it is spent, the bench's own then fill the schedule). Call only when
    /// [`problem`](Self::problem) is `None`.
    pub fn expand(&self, duration_s: f64, seed: u64, mut timed_budget: usize) -> Vec<TimedEvent> {
        let until = self.until(duration_s);
        let key = |window: u64| DrawKey {
            seed: self.seed.unwrap_or(seed),
            tag: CHAOS_TAG,
            window,
            seq: 0,
        };
        let bench_faults: Vec<ChaosFault> = self
            .faults
            .iter()
            .copied()
            .filter(|f| !f.is_timed())
            .collect();
        let mut events = Vec::new();
        let mut t = self.from_s;
        for n in 0.. {
            let k = key(n);
            t += -self.mean_gap_s * (1.0 - k.unit(0)).ln();
            let [lo, hi] = self.outage_s;
            let outage = lo + (hi - lo) * k.unit(1);
            if t + outage > until {
                break;
            }
            let pick = |options: &[ChaosFault], u: f64| {
                options[((u * options.len() as f64) as usize).min(options.len() - 1)]
            };
            let fault = if timed_budget > 0 {
                pick(&self.faults, k.unit(2))
            } else if bench_faults.is_empty() {
                break;
            } else {
                pick(&bench_faults, k.unit(2))
            };
            let which = (k.unit(3) * self.processes.len() as f64) as usize;
            let process = self.processes[which.min(self.processes.len() - 1)];
            let stream = match process {
                TargetProcess::Estimator => TimingStream::Estimate,
                TargetProcess::Controller => TimingStream::Command,
            };
            let at = |at_s: f64, until_s: Option<f64>, action: EventAction| TimedEvent {
                at_s,
                until_s,
                action,
            };
            let end = Some(t + outage);
            match fault {
                ChaosFault::Kill => {
                    events.push(at(t, None, EventAction::Kill { process }));
                    events.push(at(t + outage, None, EventAction::Restart { process }));
                }
                ChaosFault::Pause => {
                    events.push(at(t, None, EventAction::Pause { process }));
                    events.push(at(t + outage, None, EventAction::Resume { process }));
                }
                ChaosFault::Restart => events.push(at(t, None, EventAction::Restart { process })),
                ChaosFault::SlowCompute => events.push(at(
                    t,
                    end,
                    EventAction::SlowCompute {
                        process,
                        extra_us: Some(self.slow_compute_us),
                        distribution: None,
                        min_us: None,
                        max_us: None,
                        mean_us: None,
                        std_us: None,
                        from_report: None,
                        hop: None,
                        profile_us: None,
                    },
                )),
                ChaosFault::Delay => events.push(at(
                    t,
                    end,
                    EventAction::Delay {
                        stream,
                        delay_ms: self.delay_ms,
                    },
                )),
                ChaosFault::Drop => events.push(at(
                    t,
                    end,
                    EventAction::Drop {
                        stream,
                        probability: Some(self.drop_probability),
                        burst: None,
                        every: None,
                    },
                )),
            }
            if fault.is_timed() {
                timed_budget -= 1;
            }
            t += outage;
        }
        events
    }
}

/// How many events of `events` the processes apply (what [`MAX_TIMED_EVENTS`] bounds).
pub fn timed_events(events: &[TimedEvent]) -> usize {
    events
        .iter()
        .filter(|e| {
            e.action.process_action().is_none() && !matches!(e.action, EventAction::CpuHog { .. })
        })
        .count()
}

/// What is left of [`MAX_TIMED_EVENTS`] after `events`.
pub fn timed_budget(events: &[TimedEvent]) -> usize {
    MAX_TIMED_EVENTS.saturating_sub(timed_events(events))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_schedule_is_seeded_non_overlapping_and_inside_its_window() {
        let chaos = ChaosSettings::default();
        let a = chaos.expand(600.0, 1, 20);
        assert_eq!(a, chaos.expand(600.0, 1, 20), "same seed, same schedule");
        assert_ne!(
            a,
            chaos.expand(600.0, 2, 20),
            "another seed, another schedule"
        );
        assert!(a.len() > 10, "{} events", a.len());
        let timed = timed_events(&a);
        assert!(timed <= 20 && timed > 0, "{timed} timed");
        let mut last_end = 0.0;
        for e in &a {
            assert!(e.at_s >= 20.0 && e.at_s <= 570.0, "{e:?}");
            assert!(e.at_s >= last_end - 1e-9, "overlap at {e:?}");
            if let Some(until) = e.until_s {
                last_end = until;
            }
        }
        // Every kill has its restart, every pause its resume.
        let count = |f: fn(&EventAction) -> bool| a.iter().filter(|e| f(&e.action)).count();
        assert_eq!(
            count(|a| matches!(a, EventAction::Kill { .. })),
            count(|a| matches!(a, EventAction::Restart { .. })) - count_restarts_alone(&a)
        );
        assert_eq!(
            count(|a| matches!(a, EventAction::Pause { .. })),
            count(|a| matches!(a, EventAction::Resume { .. }))
        );
    }

    /// Restarts that follow no kill (the `restart` fault itself).
    fn count_restarts_alone(events: &[TimedEvent]) -> usize {
        let mut alone = 0;
        let mut killed = Vec::new();
        for e in events {
            match e.action {
                EventAction::Kill { process } => killed.push(process),
                EventAction::Restart { process } => {
                    if let Some(i) = killed.iter().position(|&p| p == process) {
                        killed.remove(i);
                    } else {
                        alone += 1;
                    }
                }
                _ => {}
            }
        }
        alone
    }

    #[test]
    fn with_the_timed_budget_spent_only_the_bench_faults_are_drawn() {
        let events = ChaosSettings::default().expand(3600.0, 3, 0);
        assert!(events.len() > 50);
        assert_eq!(timed_events(&events), 0);
    }

    #[test]
    fn bad_values_name_their_key() {
        let bad = ChaosSettings {
            outage_s: [5.0, 1.0],
            ..ChaosSettings::default()
        };
        assert_eq!(bad.problem(600.0, true).unwrap().0, "chaos.outage-s");
        assert_eq!(
            ChaosSettings::default().problem(40.0, true).unwrap().0,
            "chaos.from-s"
        );
        assert_eq!(
            ChaosSettings::default().problem(600.0, false).unwrap().0,
            "chaos.faults"
        );
    }
}
