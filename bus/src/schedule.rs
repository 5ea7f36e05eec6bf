//! The control-tick semantics of docs/architecture.md, with no IO: shared by the plant
//! process and the in-process closed loop so that both apply commands at the same steps.
//!
//! ```
//! use esail_bus::schedule::{DelayLine, TickSchedule};
//! // 100 Hz plant, 10 Hz control, commands applied one control tick after their state.
//! let schedule = TickSchedule::new(0.01, 10.0, 1).unwrap();
//! assert_eq!(schedule.steps_per_control_tick(), 10);
//! assert_eq!(schedule.control_tick_at(20), Some(2));
//! assert_eq!(schedule.control_tick_at(21), None);
//! let mut line = DelayLine::with_capacity(4);
//! line.push(schedule.activation_tick(0), "command answering state 0");
//! assert_eq!(line.pop_due(0), None);
//! assert_eq!(line.pop_due(1), Some("command answering state 0"));
//! ```

use std::collections::VecDeque;

/// Errors in building a [`TickSchedule`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScheduleError {
    /// A rate or step is not finite and positive.
    #[error("plant step {dt_s} s and control rate {control_hz} Hz must be finite and positive")]
    NotPositive {
        /// Plant step, s.
        dt_s: f64,
        /// Control rate, Hz.
        control_hz: f64,
    },
    /// The control rate does not divide the plant rate.
    #[error(
        "control rate {control_hz} Hz does not divide the plant rate {plant_hz} Hz \
         (1/dt): choose a control rate of plant_hz / n"
    )]
    NotADivisor {
        /// Plant rate 1/dt, Hz.
        plant_hz: f64,
        /// Control rate asked for, Hz.
        control_hz: f64,
    },
}

/// When the plant publishes its state and when a command becomes active.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TickSchedule {
    steps_per_control_tick: u64,
    actuation_delay_ticks: u64,
    tick_period_ns: u64,
}

impl TickSchedule {
    /// A schedule for plant step `dt_s` (s), control rate `control_hz` (Hz of simulated time,
    /// a divisor of 1/dt) and `actuation_delay_ticks` (control ticks between a state and the
    /// activation of the command answering it; 0 = from that very state's steps).
    pub fn new(
        dt_s: f64,
        control_hz: f64,
        actuation_delay_ticks: u64,
    ) -> Result<Self, ScheduleError> {
        if !(dt_s.is_finite() && dt_s > 0.0 && control_hz.is_finite() && control_hz > 0.0) {
            return Err(ScheduleError::NotPositive { dt_s, control_hz });
        }
        let plant_hz = 1.0 / dt_s;
        let ratio = plant_hz / control_hz;
        let steps = ratio.round();
        if steps < 1.0 || (ratio - steps).abs() > 1e-9 * ratio {
            return Err(ScheduleError::NotADivisor {
                plant_hz,
                control_hz,
            });
        }
        Ok(TickSchedule {
            steps_per_control_tick: steps as u64,
            actuation_delay_ticks,
            tick_period_ns: (steps * dt_s * 1e9).round() as u64,
        })
    }

    /// Plant steps per control tick.
    pub fn steps_per_control_tick(&self) -> u64 {
        self.steps_per_control_tick
    }

    /// Simulated time of one control tick, ns.
    pub fn tick_period_ns(&self) -> u64 {
        self.tick_period_ns
    }

    /// Control ticks between a state and the activation of its command.
    pub fn actuation_delay_ticks(&self) -> u64 {
        self.actuation_delay_ticks
    }

    /// The control tick index j if step `step` is a control tick.
    pub fn control_tick_at(&self, step: u64) -> Option<u64> {
        step.is_multiple_of(self.steps_per_control_tick)
            .then_some(step / self.steps_per_control_tick)
    }

    /// First plant step of control tick `tick`.
    pub fn first_step_of(&self, tick: u64) -> u64 {
        tick * self.steps_per_control_tick
    }

    /// Control tick at which the command answering state `state_seq` becomes active.
    pub fn activation_tick(&self, state_seq: u64) -> u64 {
        state_seq + self.actuation_delay_ticks
    }

    /// The state whose command is due at control tick `tick` (none in the first
    /// `actuation_delay_ticks` ticks, which run on the safe input).
    pub fn state_due_at(&self, tick: u64) -> Option<u64> {
        tick.checked_sub(self.actuation_delay_ticks)
    }

    /// Number of control ticks in `duration_s` of simulated time at plant step `dt_s`
    /// (states published are ticks 0..=n; the run takes n·steps_per_control_tick steps).
    pub fn control_ticks_in(&self, duration_s: f64, dt_s: f64) -> u64 {
        let steps = (duration_s / dt_s).round().max(0.0) as u64;
        steps / self.steps_per_control_tick
    }
}

/// Commands waiting for their activation tick, in arrival order.
///
/// Pre-allocated: pushing more than the capacity reallocates, so size it for the actuation
/// delay plus the commands that can arrive in one tick.
#[derive(Debug, Clone)]
pub struct DelayLine<T> {
    pending: VecDeque<(u64, T)>,
}

impl<T> DelayLine<T> {
    /// An empty line with room for `capacity` commands.
    pub fn with_capacity(capacity: usize) -> Self {
        DelayLine {
            pending: VecDeque::with_capacity(capacity),
        }
    }

    /// Queues `item` to become active at control tick `activation_tick`. Items must come in
    /// non-decreasing activation order (one publisher, in order).
    pub fn push(&mut self, activation_tick: u64, item: T) {
        debug_assert!(
            self.pending
                .back()
                .is_none_or(|(t, _)| *t <= activation_tick)
        );
        self.pending.push_back((activation_tick, item));
    }

    /// Removes every item due at `tick` (activation ≤ tick) and returns the newest of them:
    /// the one to apply from this tick on.
    pub fn pop_due(&mut self, tick: u64) -> Option<T> {
        let mut due = None;
        while self.pending.front().is_some_and(|(t, _)| *t <= tick) {
            due = self.pending.pop_front().map(|(_, item)| item);
        }
        due
    }

    /// Items waiting.
    pub fn len(&self) -> usize {
        self.pending.len()
    }

    /// True when nothing waits.
    pub fn is_empty(&self) -> bool {
        self.pending.is_empty()
    }
}

/// Switches to the safe command after a silence, and back when commands resume.
///
/// Counted in control ticks of simulated time: in realtime mode they are paced to the wall
/// clock, so `timeout_ticks` ticks are `timeout_ticks / control_hz / rtf` s of wall time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Watchdog {
    timeout_ticks: u64,
    silent_ticks: u64,
    active: bool,
    trips: u64,
}

/// What a [`Watchdog`] did at a control tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WatchdogTransition {
    /// Nothing changed.
    None,
    /// The silence reached the timeout: apply the safe command from now on.
    Tripped,
    /// A command arrived while tripped: the controller's commands apply again.
    Resumed,
}

impl Watchdog {
    /// A watchdog that trips after `timeout_ticks` control ticks without a command (≥ 1).
    pub fn new(timeout_ticks: u64) -> Self {
        Watchdog {
            timeout_ticks: timeout_ticks.max(1),
            silent_ticks: 0,
            active: false,
            trips: 0,
        }
    }

    /// A command was received (call before [`control_tick`](Self::control_tick) of the tick).
    pub fn command_received(&mut self) -> WatchdogTransition {
        self.silent_ticks = 0;
        if self.active {
            self.active = false;
            WatchdogTransition::Resumed
        } else {
            WatchdogTransition::None
        }
    }

    /// One control tick passed with or without commands (after their `command_received`).
    pub fn control_tick(&mut self, received_this_tick: bool) -> WatchdogTransition {
        if received_this_tick {
            return WatchdogTransition::None;
        }
        self.silent_ticks += 1;
        if !self.active && self.silent_ticks >= self.timeout_ticks {
            self.active = true;
            self.trips += 1;
            WatchdogTransition::Tripped
        } else {
            WatchdogTransition::None
        }
    }

    /// True while the safe command replaces the controller's.
    pub fn is_active(&self) -> bool {
        self.active
    }

    /// Times it tripped.
    pub fn trips(&self) -> u64 {
        self.trips
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_rate_must_divide_plant_rate() {
        assert!(TickSchedule::new(0.01, 10.0, 0).is_ok());
        assert!(TickSchedule::new(0.01, 100.0, 0).is_ok());
        assert!(matches!(
            TickSchedule::new(0.01, 30.0, 0),
            Err(ScheduleError::NotADivisor { .. })
        ));
        assert!(matches!(
            TickSchedule::new(0.01, 200.0, 0),
            Err(ScheduleError::NotADivisor { .. })
        ));
        assert!(matches!(
            TickSchedule::new(f64::NAN, 10.0, 0),
            Err(ScheduleError::NotPositive { .. })
        ));
    }

    #[test]
    fn delay_zero_activates_at_its_own_tick() {
        let s = TickSchedule::new(0.01, 10.0, 0).unwrap();
        assert_eq!(s.activation_tick(5), 5);
        assert_eq!(s.state_due_at(5), Some(5));
        let s = TickSchedule::new(0.01, 10.0, 3).unwrap();
        assert_eq!(s.state_due_at(2), None);
        assert_eq!(s.state_due_at(3), Some(0));
        assert_eq!(s.first_step_of(3), 30);
        assert_eq!(s.control_ticks_in(600.0, 0.01), 6000);
    }

    #[test]
    fn delay_line_returns_newest_due_item() {
        let mut line = DelayLine::with_capacity(4);
        line.push(2, 'a');
        line.push(3, 'b');
        line.push(3, 'c');
        assert_eq!(line.pop_due(1), None);
        assert_eq!(line.pop_due(2), Some('a'));
        assert_eq!(line.pop_due(5), Some('c'));
        assert!(line.is_empty());
    }

    #[test]
    fn watchdog_trips_once_and_resumes() {
        let mut w = Watchdog::new(3);
        assert_eq!(w.control_tick(false), WatchdogTransition::None);
        assert_eq!(w.control_tick(false), WatchdogTransition::None);
        assert_eq!(w.control_tick(false), WatchdogTransition::Tripped);
        assert_eq!(w.control_tick(false), WatchdogTransition::None);
        assert!(w.is_active());
        assert_eq!(w.command_received(), WatchdogTransition::Resumed);
        assert_eq!(w.control_tick(true), WatchdogTransition::None);
        assert!(!w.is_active());
        assert_eq!(w.trips(), 1);
    }
}
