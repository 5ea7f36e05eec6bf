//! The command bookkeeping of the control ticks (docs/architecture.md "Control tick
//! semantics"), with no IO: which command is in force at each tick (actuation delay through
//! [`esail_bus::schedule`]), validation on receipt, the watchdog, late commands and deadline
//! misses, the plant counters and the command timeline a state carries. The plant process
//! and the in-process closed loop (esail-tests) both drive it, so that both apply the same
//! command at the same step.
//!
//! Timing faults on the command stream ([`esail_bus::faults`]) are realised here, so the
//! plant process and the in-process loop realise them alike: in lockstep a command held N
//! ticks becomes active N ticks later than it would have (on top of the actuation delay), a
//! dropped one is never taken (the command in force is held, the watchdog counts the
//! silence), a stale one is the previous command taken again; the tick still counts as
//! answered, so the lockstep plant goes on. In realtime a held command is taken when its
//! wall-time hold ends ([`release_held`](CommandLedger::release_held)), stamped then.
//!
//! Per control tick `tick`, in this order:
//! 1. [`receive`](CommandLedger::receive) each command as it arrives;
//! 2. [`activate_due`](CommandLedger::activate_due)`(tick)` before the state of `tick` is
//!    written ([`write_state`](CommandLedger::write_state)) and again once the command
//!    answering it may have come;
//! 3. [`close_tick`](CommandLedger::close_tick)`(tick)`, then step the model with
//!    [`input`](CommandLedger::input) until the next tick.
//!
//! ```
//! use esail_bus::schedule::TickSchedule;
//! use esail_bus::{Command, PlantState};
//! use esail_plant::ticks::CommandLedger;
//! // No model (echo): commands are counted and scheduled, not validated.
//! let schedule = TickSchedule::new(0.01, 10.0, 1).unwrap();
//! let mut ledger = CommandLedger::new(None, schedule, 0, None);
//! let mut command = Command::zeroed();
//! command.source.state_seq = 0;
//! ledger.receive(&command, 123);
//! ledger.activate_due(0);
//! assert!(ledger.on_safe_input()); // one tick of actuation delay
//! ledger.close_tick(0);
//! ledger.activate_due(1);
//! let mut state = PlantState::zeroed();
//! ledger.write_state(&mut state, 1, 0.1, 10);
//! assert_eq!(state.active_command_state_seq, 0);
//! assert_eq!(state.last_command.plant_received_ns, 123);
//! ```

use crate::applied::{Applied, AppliedSchedule};
use crate::{ActuationLimits, ActuatorInput, SailConfig, validate_command};
use esail_bus::faults::{FaultCounters, FaultStream, FaultedStream, Handed, StreamFaults};
use esail_bus::schedule::{DelayLine, TickSchedule, Watchdog, WatchdogTransition};
use esail_bus::{BenchControl, Command, CommandTiming, PlantCounters, PlantState};
use std::collections::{BTreeMap, BTreeSet};

/// The actuator inputs of a model: limits, the safe input, the one in force, and scratch
/// for validating on receipt.
#[derive(Debug, Clone)]
struct Actuation {
    limits: ActuationLimits,
    safe: ActuatorInput,
    active: ActuatorInput,
    scratch: ActuatorInput,
}

/// Commands received, queued to their activation tick and in force, with the counters.
#[derive(Debug, Clone)]
pub struct CommandLedger {
    actuation: Option<Actuation>,
    schedule: TickSchedule,
    run_id: u64,
    /// Counters since the start of the run (the caller counts `steps` and `overruns`).
    pub counters: PlantCounters,
    watchdog: Option<Watchdog>,
    last_command: CommandTiming,
    active_state_seq: u64,
    newest_answered: Option<u64>,
    received_since_tick: bool,
    next_open_tick: u64,
    line: DelayLine<Command>,
    faults: FaultedStream<Command>,
    realtime: bool,
    last_receive_ns: u64,
    /// A command came while the watchdog may be active: it resumes at the next
    /// `activate_due`, so the input stays constant within a control tick.
    resume_pending: bool,
    forced: Option<Forced>,
}

/// Forced-schedule mode (a replay): what applies at each tick comes from a recorded
/// [`AppliedSchedule`], not from the commands' timing.
#[derive(Debug, Clone)]
struct Forced {
    schedule: AppliedSchedule,
    /// Valid commands received and not yet superseded, by `source.state_seq`.
    received: BTreeMap<u64, Command>,
    /// `source.state_seq` of rejected commands not yet superseded: a replay against a changed
    /// controller whose answer the plant refuses holds the command in force there, as a run
    /// does, instead of waiting for a valid one that never comes.
    rejected: BTreeSet<u64>,
    /// The tick of the last `activate_due`.
    tick: u64,
}

impl Forced {
    fn applied(&self, tick: u64) -> Applied {
        self.schedule
            .entries
            .get(tick as usize)
            .map_or(Applied::End, |e| e.applied)
    }
}

impl CommandLedger {
    /// The ledger of a run of the sail `config` (`None`: no model, commands are not
    /// validated), on `schedule`, accepting commands of `run_id`, with `watchdog` if any.
    pub fn new(
        config: Option<&SailConfig>,
        schedule: TickSchedule,
        run_id: u64,
        watchdog: Option<Watchdog>,
    ) -> Self {
        CommandLedger {
            actuation: config.map(|cfg| Actuation {
                limits: ActuationLimits::from_config(cfg),
                safe: ActuatorInput::safe(cfg),
                active: ActuatorInput::safe(cfg),
                scratch: ActuatorInput::safe(cfg),
            }),
            schedule,
            run_id,
            counters: PlantCounters::default(),
            watchdog,
            last_command: CommandTiming::NONE,
            active_state_seq: u64::MAX,
            newest_answered: None,
            received_since_tick: false,
            next_open_tick: 0,
            line: DelayLine::with_capacity(schedule.actuation_delay_ticks() as usize + 8),
            faults: FaultedStream::new(
                StreamFaults::new(FaultStream::Command, 0),
                Command::zeroed(),
            ),
            realtime: false,
            last_receive_ns: 0,
            resume_pending: false,
            forced: None,
        }
    }

    /// Forced-schedule mode (a replay): from now on the command applied at each control
    /// tick is the one `schedule` names, whenever it arrived, and the safe input where it
    /// says `safe`; the watchdog flag of each state is the recorded one. Commands are still
    /// received, validated and counted; the actuation delay, the watchdog and the
    /// command-stream faults no longer decide anything. The caller waits for [`ready_to_step`](Self::ready_to_step) before stepping.
    pub fn force(&mut self, schedule: AppliedSchedule) {
        self.forced = Some(Forced {
            schedule,
            received: BTreeMap::new(),
            rejected: BTreeSet::new(),
            tick: 0,
        });
    }

    /// True in forced-schedule mode.
    pub fn is_forced(&self) -> bool {
        self.forced.is_some()
    }

    /// True once the plant may step past control tick `tick`: the command answering state
    /// `tick` has arrived (lockstep), or in forced-schedule mode the command the schedule
    /// applies at `tick` has (at once where it applies the safe input).
    pub fn ready_to_step(&self, tick: u64) -> bool {
        match &self.forced {
            None => self.answered(tick),
            Some(f) => match f.applied(tick) {
                Applied::Command(seq) => {
                    self.active_state_seq == seq
                        || f.received.contains_key(&seq)
                        || f.rejected.contains(&seq)
                }
                Applied::Safe | Applied::End => true,
            },
        }
    }

    /// Realises the command-stream faults in wall time (realtime mode) instead of control
    /// ticks (lockstep, the default).
    pub fn set_realtime(&mut self, realtime: bool) {
        self.realtime = realtime;
    }

    /// Takes a [`esail_bus::ControlKind::StreamFault`] message for the command stream (call
    /// before the run starts). True when it was one.
    pub fn take_fault(&mut self, message: &BenchControl) -> bool {
        self.faults.take_control(message)
    }

    /// What the command-stream faults did so far.
    pub fn fault_counters(&self) -> FaultCounters {
        self.faults.counters
    }

    /// The tick schedule.
    pub fn schedule(&self) -> TickSchedule {
        self.schedule
    }

    /// Run id the commands must carry (and the states are written with).
    pub fn run_id(&self) -> u64 {
        self.run_id
    }

    /// Sets the run id (Start of a bench-driven run).
    pub fn set_run_id(&mut self, run_id: u64) {
        self.run_id = run_id;
    }

    /// Highest `source.state_seq` among the commands received (valid or not).
    pub fn newest_answered(&self) -> Option<u64> {
        self.newest_answered
    }

    /// True once a command answering state `tick` (or a later one) has arrived.
    pub fn answered(&self, tick: u64) -> bool {
        self.newest_answered.is_some_and(|n| n >= tick)
    }

    /// `source.state_seq` of the command in force, `u64::MAX` on the safe input.
    pub fn active_command_state_seq(&self) -> u64 {
        if self.on_safe_input() {
            u64::MAX
        } else {
            self.active_state_seq
        }
    }

    /// A command received at `received_ns`: through the command-stream faults, then counted,
    /// validated (rejected ones are dropped, the command in force is held), queued to its
    /// activation tick.
    pub fn receive(&mut self, command: &Command, received_ns: u64) {
        // Forced: what the faults did is in the schedule already (which command applied
        // when); holding a command here again would stall the replay waiting for it.
        if self.faults.is_empty() || self.forced.is_some() {
            self.take(command, received_ns, None);
            return;
        }
        self.last_receive_ns = received_ns;
        let (seq, t_s) = (command.header.seq, command.header.sim_time_s);
        if self.realtime {
            if let Handed::Fresh(c) | Handed::Stale(c) =
                self.faults.pass(command, seq, t_s, received_ns)
            {
                let c = *c;
                self.take(&c, received_ns, None);
            }
            return;
        }
        // Lockstep: this state is answered whatever the faults do, so the plant goes on.
        self.note_answered(command.source.state_seq);
        let tick = self.next_open_tick;
        let now_ns = tick * self.schedule.tick_period_ns();
        if let Handed::Fresh(c) | Handed::Stale(c) = self.faults.pass(command, seq, t_s, now_ns) {
            let c = *c;
            self.take(&c, received_ns, Some(tick));
        }
    }

    /// Realtime: takes the held commands whose hold has ended by `now_ns` (call at every
    /// wake-up); they count as received then.
    pub fn release_held(&mut self, now_ns: u64) {
        while self.realtime && self.faults.next_release_ns().is_some() {
            let Handed::Fresh(c) = self.faults.release(now_ns) else {
                return;
            };
            let c = *c;
            self.take(&c, now_ns, None);
        }
    }

    /// Realtime: when the next held command is due, CLOCK_MONOTONIC ns.
    pub fn next_held_release_ns(&self) -> Option<u64> {
        self.faults.next_release_ns().filter(|_| self.realtime)
    }

    fn note_answered(&mut self, state_seq: u64) {
        self.newest_answered = Some(self.newest_answered.map_or(state_seq, |n| n.max(state_seq)));
    }

    /// Takes `command` as received at `received_ns`; `handed_tick`: the lockstep tick the
    /// faults handed it at (it activates no earlier than that tick plus the actuation delay).
    fn take(&mut self, command: &Command, received_ns: u64, handed_tick: Option<u64>) {
        self.counters.commands_received += 1;
        let seq = command.source.state_seq;
        let due = self
            .schedule
            .activation_tick(handed_tick.map_or(seq, |tick| seq.max(tick)));
        let late = due < self.next_open_tick;
        self.last_command = CommandTiming::from_command(command, received_ns, late);
        self.note_answered(seq);
        let mut rejected = command.header.run_id != self.run_id;
        if !rejected && let Some(a) = self.actuation.as_mut() {
            let verdict = validate_command(command, &a.limits, &mut a.scratch);
            rejected = verdict.rejected.is_some();
            if !rejected {
                self.counters.values_clamped += verdict.clamped_values as u64;
            }
        }
        if rejected {
            self.counters.commands_rejected += 1;
            if let Some(f) = self.forced.as_mut() {
                f.rejected.insert(seq);
            }
            return;
        }
        if late {
            self.counters.late_commands += 1;
        }
        if let Some(f) = self.forced.as_mut() {
            f.received.insert(seq, *command);
            return;
        }
        self.received_since_tick = true;
        self.resume_pending = true;
        // A late command is the freshest there is: it applies from the next open tick.
        self.line.push(due.max(self.next_open_tick), *command);
    }

    /// Makes the newest command due at `tick` the one in force (in lockstep, commands held by
    /// faults until this tick are taken first).
    pub fn activate_due(&mut self, tick: u64) {
        if let Some(f) = self.forced.as_mut() {
            f.tick = tick;
            if let Applied::Command(seq) = f.applied(tick) {
                // A refused answer holds the command in force until a newer one applies.
                f.rejected.retain(|&s| s >= seq);
            }
            if let Applied::Command(seq) = f.applied(tick)
                && let Some(command) = f.received.remove(&seq)
            {
                // The schedule never goes back to an older command: drop those.
                f.received.retain(|&s, _| s > seq);
                if let Some(a) = self.actuation.as_mut() {
                    let _ = validate_command(&command, &a.limits, &mut a.active);
                }
                self.active_state_seq = seq;
            }
            return;
        }
        if !self.realtime && self.faults.next_release_ns().is_some() {
            let now_ns = tick * self.schedule.tick_period_ns();
            if let Handed::Fresh(c) = self.faults.release(now_ns) {
                let c = *c;
                self.take(&c, self.last_receive_ns, Some(tick));
            }
        }
        if std::mem::take(&mut self.resume_pending)
            && let Some(w) = self.watchdog.as_mut()
        {
            w.command_received();
        }
        if let Some(command) = self.line.pop_due(tick) {
            if let Some(a) = self.actuation.as_mut() {
                // Validated on receipt: this only converts it (counted once, on receipt).
                let _ = validate_command(&command, &a.limits, &mut a.active);
            }
            self.active_state_seq = command.source.state_seq;
        }
    }

    /// Closes control tick `tick`: a deadline miss if its command had not come, the
    /// watchdog's tick (its transition is returned; a trip is counted).
    pub fn close_tick(&mut self, tick: u64) -> WatchdogTransition {
        if let Some(due) = self.schedule.state_due_at(tick)
            && self.newest_answered.is_none_or(|n| n < due)
        {
            self.counters.deadline_misses += 1;
        }
        let transition = match self.watchdog.as_mut() {
            Some(w) => w.control_tick(self.received_since_tick),
            None => WatchdogTransition::None,
        };
        if transition == WatchdogTransition::Tripped {
            self.counters.watchdog_trips += 1;
        }
        self.received_since_tick = false;
        self.next_open_tick = tick + 1;
        transition
    }

    /// True while the safe input replaces the commands (none in force yet, or the watchdog
    /// tripped).
    pub fn on_safe_input(&self) -> bool {
        if let Some(f) = &self.forced {
            return !matches!(f.applied(f.tick), Applied::Command(_));
        }
        self.active_state_seq == u64::MAX || self.watchdog.is_some_and(|w| w.is_active())
    }

    /// The input in force (`None` without a model).
    pub fn input(&self) -> Option<&ActuatorInput> {
        let safe = self.on_safe_input();
        self.actuation
            .as_ref()
            .map(|a| if safe { &a.safe } else { &a.active })
    }

    /// Writes the bookkeeping of the state of control tick `tick` at simulated time
    /// `sim_time_s` after `step` steps: the header (but `publish_time_ns`), counters,
    /// watchdog flag, command in force and the last command's timeline.
    pub fn write_state(&self, out: &mut PlantState, tick: u64, sim_time_s: f64, step: u64) {
        out.header.run_id = self.run_id;
        out.header.seq = tick;
        out.header.sim_time_s = sim_time_s;
        out.header.step = step;
        out.counters = self.counters;
        out.watchdog_active = match &self.forced {
            Some(f) => f
                .schedule
                .entries
                .get(tick as usize)
                .is_some_and(|e| e.watchdog_at_publish) as u32,
            None => self.watchdog.is_some_and(|w| w.is_active()) as u32,
        };
        out.active_command_state_seq = self.active_command_state_seq();
        out.last_command = self.last_command;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn command_for(state_seq: u64) -> Command {
        let mut c = Command::zeroed();
        c.source.state_seq = state_seq;
        c.header.seq = state_seq;
        c
    }

    fn ledger(delay: u64, watchdog_ticks: Option<u64>) -> CommandLedger {
        let schedule = TickSchedule::new(0.01, 10.0, delay).unwrap();
        CommandLedger::new(None, schedule, 0, watchdog_ticks.map(Watchdog::new))
    }

    #[test]
    fn command_activates_delay_ticks_after_its_state() {
        let mut l = ledger(2, None);
        l.receive(&command_for(0), 1);
        for tick in 0..2 {
            l.activate_due(tick);
            assert!(l.on_safe_input(), "tick {tick}");
            l.close_tick(tick);
        }
        l.activate_due(2);
        assert_eq!(l.active_command_state_seq(), 0);
        // No command for state 1 arrived by tick 3: a miss, the command of state 0 is held.
        l.close_tick(2);
        l.activate_due(3);
        l.close_tick(3);
        assert_eq!(l.counters.deadline_misses, 1);
        assert_eq!(l.active_command_state_seq(), 0);
        // It arrives now: late, recorded, applied from the next open tick.
        l.receive(&command_for(1), 2);
        assert_eq!(l.counters.late_commands, 1);
        assert_eq!(l.last_command.late, 1);
        l.activate_due(4);
        assert_eq!(l.active_command_state_seq(), 1);
    }

    #[test]
    fn forced_schedule_applies_the_recorded_commands_whenever_they_came() {
        let schedule =
            AppliedSchedule::parse("0 0 safe\n1 0 0\n2 0 0\n3 1 safe\n4 0 2\n5 0 end\n", "test")
                .unwrap();
        let mut l = ledger(0, None);
        l.force(schedule);
        let mut state = PlantState::zeroed();
        let mut applied = Vec::new();
        for tick in 0..5 {
            l.activate_due(tick);
            l.write_state(&mut state, tick, 0.0, 0);
            // Every state is answered at once, as in a lockstep replay.
            l.receive(&command_for(tick), tick);
            assert!(l.ready_to_step(tick), "tick {tick}");
            l.activate_due(tick);
            l.close_tick(tick);
            applied.push((l.active_command_state_seq(), state.watchdog_active));
        }
        assert_eq!(
            applied,
            [(u64::MAX, 0), (0, 0), (0, 0), (u64::MAX, 1), (2, 0)]
        );
        assert!(l.ready_to_step(5));
    }

    #[test]
    fn forced_schedule_waits_for_the_command_it_applies() {
        let schedule = AppliedSchedule::parse("0 0 0\n1 0 end\n", "test").unwrap();
        let mut l = ledger(0, None);
        l.force(schedule);
        l.activate_due(0);
        assert!(!l.ready_to_step(0));
        l.receive(&command_for(0), 1);
        assert!(l.ready_to_step(0));
        l.activate_due(0);
        assert_eq!(l.active_command_state_seq(), 0);
    }

    #[test]
    fn forced_schedule_holds_the_command_in_force_where_the_one_it_names_is_rejected() {
        // A replay against a changed controller: its answer to state 1 is refused.
        let schedule = AppliedSchedule::parse("0 0 0\n1 0 1\n2 0 2\n3 0 end\n", "t").unwrap();
        let mut l = ledger(0, None);
        l.force(schedule);
        let mut applied = Vec::new();
        for tick in 0..3 {
            l.activate_due(tick);
            let mut c = command_for(tick);
            if tick == 1 {
                c.header.run_id = 99;
            }
            l.receive(&c, tick);
            assert!(l.ready_to_step(tick), "tick {tick} waits for nothing");
            l.activate_due(tick);
            l.close_tick(tick);
            applied.push(l.active_command_state_seq());
        }
        assert_eq!(applied, [0, 0, 2]);
        assert_eq!(l.counters.commands_rejected, 1);
    }

    #[test]
    fn forced_schedule_is_not_held_again_by_the_command_faults_it_recorded() {
        use esail_bus::faults::{FaultKind, FaultStream, FaultWindow, encode_stream_fault};
        let schedule = AppliedSchedule::parse("0 0 safe\n1 0 0\n2 0 end\n", "t").unwrap();
        let mut l = ledger(1, None);
        let window = FaultWindow {
            from_s: 0.0,
            until_s: f64::INFINITY,
            kind: FaultKind::Delay { delay_ms: 500.0 },
        };
        assert!(l.take_fault(&encode_stream_fault(FaultStream::Command, &window, 0)));
        l.force(schedule);
        l.activate_due(0);
        l.receive(&command_for(0), 1);
        l.close_tick(0);
        l.activate_due(1);
        assert!(
            l.ready_to_step(1),
            "the command the schedule applies is not held"
        );
        assert_eq!(l.active_command_state_seq(), 0);
    }

    #[test]
    fn a_realtime_command_hold_ends_in_wall_time_and_is_stamped_then() {
        use esail_bus::faults::{FaultKind, FaultStream, FaultWindow, encode_stream_fault};
        let mut l = ledger(1, Some(10));
        l.set_realtime(true);
        let window = FaultWindow {
            from_s: 0.0,
            until_s: f64::INFINITY,
            kind: FaultKind::Delay { delay_ms: 5.0 },
        };
        assert!(l.take_fault(&encode_stream_fault(FaultStream::Command, &window, 0)));
        l.receive(&command_for(0), 1_000_000);
        assert!(!l.answered(0), "held: not received yet");
        assert_eq!(l.next_held_release_ns(), Some(6_000_000));
        l.release_held(5_990_000);
        assert_eq!(l.counters.commands_received, 0);
        l.release_held(6_000_000);
        assert!(l.answered(0));
        assert_eq!(l.counters.commands_received, 1);
        assert_eq!(l.last_command.plant_received_ns, 6_000_000);
        assert_eq!(l.fault_counters().delayed, 1);
    }

    #[test]
    fn wrong_run_id_is_rejected_and_counted() {
        let mut l = ledger(0, None);
        let mut c = command_for(0);
        c.header.run_id = 7;
        l.receive(&c, 1);
        assert_eq!(l.counters.commands_received, 1);
        assert_eq!(l.counters.commands_rejected, 1);
        l.activate_due(0);
        assert!(l.on_safe_input());
    }

    #[test]
    fn watchdog_trips_after_silence_and_resumes_on_a_command() {
        let mut l = ledger(0, Some(3));
        l.receive(&command_for(0), 1);
        l.activate_due(0);
        l.close_tick(0);
        let mut transitions = Vec::new();
        for tick in 1..4 {
            l.activate_due(tick);
            transitions.push(l.close_tick(tick));
        }
        assert_eq!(transitions.last(), Some(&WatchdogTransition::Tripped));
        assert_eq!(l.counters.watchdog_trips, 1);
        assert!(l.on_safe_input());
        assert_eq!(l.active_command_state_seq(), u64::MAX);
        l.receive(&command_for(4), 2);
        l.activate_due(4);
        l.close_tick(4);
        assert!(!l.on_safe_input());
        assert_eq!(l.active_command_state_seq(), 4);
        assert_eq!(l.counters.watchdog_trips, 1);
    }

    #[test]
    fn a_rejected_command_holds_the_one_in_force() {
        let cfg = SailConfig::from_toml_str(
            "[mesh]\nmain-tethers = 4\nelements-per-main-tether = 2\nelements-per-aux-tether = 1",
            "ticks.rs",
        )
        .unwrap();
        let schedule = TickSchedule::new(cfg.integrator.dt_s, 10.0, 0).unwrap();
        let mut l = CommandLedger::new(Some(&cfg), schedule, 0, None);
        let mut good = command_for(0);
        good.n_main = 4;
        l.receive(&good, 1);
        l.activate_due(0);
        assert_eq!(l.active_command_state_seq(), 0);
        l.close_tick(0);
        let mut bad = command_for(1);
        bad.n_main = 4;
        bad.voltage_v[0] = f64::NAN;
        bad.actuators = u32::MAX;
        l.receive(&bad, 2);
        l.activate_due(1);
        assert_eq!(l.counters.commands_rejected, 1);
        assert_eq!(l.active_command_state_seq(), 0);
        assert!(l.input().is_some());
    }
}
