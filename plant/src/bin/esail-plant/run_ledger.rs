//! The plant process's bookkeeping between the model and the bus: commands received,
//! validated and queued to their activation tick, the watchdog, timed events, counters, and
//! the state written into a loaned sample. Shared by the lockstep and realtime loops.

use esail_bus::events::TimedEvents;
use esail_bus::schedule::{DelayLine, TickSchedule, Watchdog, WatchdogTransition};
use esail_bus::{BenchControl, Command, CommandTiming, ControlKind, PlantCounters, PlantState};
use esail_plant::{ActuationLimits, ActuatorInput, Plant, SailConfig, validate_command};

/// The model with its inputs, or nothing in echo mode.
pub struct Model {
    pub plant: Plant,
    pub limits: ActuationLimits,
    pub safe: ActuatorInput,
    pub active: ActuatorInput,
    pub scratch: ActuatorInput,
}

/// Everything the plant process tracks besides the bus ports.
pub struct Ledger {
    pub model: Option<Model>,
    pub schedule: TickSchedule,
    pub dt_s: f64,
    pub n_main: u32,
    pub run_id: u64,
    pub counters: PlantCounters,
    pub watchdog: Option<Watchdog>,
    pub events: TimedEvents,
    pub last_command: CommandTiming,
    /// `source.state_seq` of the command in force, `u64::MAX` on the safe input.
    pub active_state_seq: u64,
    /// Highest `source.state_seq` among the commands received (valid or not).
    pub newest_answered: Option<u64>,
    /// A valid command arrived since the last closed tick (feeds the watchdog).
    pub received_since_tick: bool,
    /// First control tick not yet closed: a command due before it is late.
    pub next_open_tick: u64,
    /// Plant steps taken (echo mode counts them too).
    pub step: u64,
    /// Delay injected before each state publish, s (`InjectDelay` on stream 0).
    pub publish_delay_s: f64,
    pub started: bool,
    pub stop_requested: bool,
    line: DelayLine<Command>,
}

/// The plant `cfg.model` names; warns once on stderr about each sail-file setting the model
/// cannot honour.
fn new_plant(cfg: &SailConfig) -> anyhow::Result<Plant> {
    let plant = Plant::new(cfg)?;
    for warning in plant.warnings() {
        eprintln!("esail-plant: warning: {warning}");
    }
    Ok(plant)
}

impl Ledger {
    pub fn new(
        config: Option<&SailConfig>,
        echo: bool,
        schedule: TickSchedule,
        run_id: u64,
        watchdog: Option<Watchdog>,
    ) -> anyhow::Result<Ledger> {
        let model = match (config, echo) {
            (Some(cfg), false) => Some(Model {
                plant: new_plant(cfg)?,
                limits: ActuationLimits::from_config(cfg),
                safe: ActuatorInput::safe(cfg),
                active: ActuatorInput::safe(cfg),
                scratch: ActuatorInput::safe(cfg),
            }),
            (None, false) => anyhow::bail!("--sail is required unless --echo"),
            (_, true) => None,
        };
        let dt_s = match (&model, config) {
            (Some(m), _) => m.plant.dt_s(),
            (None, Some(cfg)) => cfg.integrator.dt_s,
            (None, None) => 0.01,
        };
        let n_main = config.map_or(12, |cfg| cfg.mesh.main_tethers as u32);
        Ok(Ledger {
            model,
            schedule,
            dt_s,
            n_main,
            run_id,
            counters: PlantCounters::default(),
            watchdog,
            events: TimedEvents::with_capacity(64),
            last_command: CommandTiming::NONE,
            active_state_seq: u64::MAX,
            newest_answered: None,
            received_since_tick: false,
            next_open_tick: 0,
            step: 0,
            publish_delay_s: 0.0,
            started: false,
            stop_requested: false,
            line: DelayLine::with_capacity(schedule.actuation_delay_ticks() as usize + 8),
        })
    }

    /// Simulated time of the current step, s.
    pub fn time_s(&self) -> f64 {
        match &self.model {
            Some(m) => m.plant.time_s(),
            None => self.step as f64 * self.dt_s,
        }
    }

    /// A control message: Start/Stop at once, everything else queued to its time.
    pub fn handle_control(&mut self, message: &BenchControl) {
        match message.kind() {
            Ok(ControlKind::Start) => {
                self.started = true;
                if message.header.run_id != 0 && self.run_id == 0 {
                    self.run_id = message.header.run_id;
                }
            }
            Ok(ControlKind::Stop) => self.stop_requested = true,
            Ok(ControlKind::Nop) | Ok(ControlKind::Setpoint) | Err(_) => {}
            Ok(_) => self.events.push(*message),
        }
    }

    /// Applies the timed events due at the current time.
    pub fn apply_due_events(&mut self) {
        let t = self.time_s();
        while let Some(event) = self.events.pop_due(t) {
            let index = event.index as usize;
            match (event.kind(), self.model.as_mut()) {
                (Ok(ControlKind::InjectDelay), _) if event.index == 0 => {
                    self.publish_delay_s = event.values[0].max(0.0);
                }
                (Ok(ControlKind::SolarWind), Some(m)) => {
                    m.plant.set_solar_wind_override(Some(event.values[0]))
                }
                (Ok(ControlKind::VoltageStuck), Some(m)) => {
                    if let Some(v) = m.plant.faults_mut().voltage_stuck_v.get_mut(index) {
                        *v = Some(event.values[0]);
                    }
                }
                (Ok(ControlKind::ThrusterFailed), Some(m)) => {
                    if let Some(f) = m.plant.faults_mut().thruster_failed.get_mut(index) {
                        *f = true;
                    }
                }
                (Ok(ControlKind::ClearFaults), Some(m)) => m.plant.faults_mut().clear(),
                _ => {}
            }
        }
    }

    /// A command received at `received_ns`: counted, validated (rejected ones are dropped,
    /// the command in force is held), queued to its activation tick.
    pub fn receive_command(&mut self, command: &Command, received_ns: u64) {
        self.counters.commands_received += 1;
        let seq = command.source.state_seq;
        let due = self.schedule.activation_tick(seq);
        let late = due < self.next_open_tick;
        self.last_command = CommandTiming::from_command(command, received_ns, late);
        self.newest_answered = Some(self.newest_answered.map_or(seq, |n| n.max(seq)));
        if command.header.run_id != self.run_id {
            self.counters.commands_rejected += 1;
            return;
        }
        if let Some(m) = self.model.as_mut() {
            let verdict = validate_command(command, &m.limits, &mut m.scratch);
            if verdict.rejected.is_some() {
                self.counters.commands_rejected += 1;
                return;
            }
            self.counters.values_clamped += verdict.clamped_values as u64;
        }
        if late {
            self.counters.late_commands += 1;
        }
        self.received_since_tick = true;
        if let Some(w) = self.watchdog.as_mut() {
            w.command_received();
        }
        // A late command is the freshest the plant has: it applies from the next open tick.
        self.line.push(due.max(self.next_open_tick), *command);
    }

    /// Makes the newest command due at `tick` the one in force.
    pub fn activate_due(&mut self, tick: u64) {
        if let Some(command) = self.line.pop_due(tick) {
            if let Some(m) = self.model.as_mut() {
                // Validated on receipt: this only converts it (counted once, on receipt).
                let _ = validate_command(&command, &m.limits, &mut m.active);
            }
            self.active_state_seq = command.source.state_seq;
        }
    }

    /// Closes control tick `tick`: deadline miss if its command had not come, watchdog.
    pub fn close_tick(&mut self, tick: u64) {
        if let Some(due) = self.schedule.state_due_at(tick)
            && self.newest_answered.is_none_or(|n| n < due)
        {
            self.counters.deadline_misses += 1;
        }
        if let Some(w) = self.watchdog.as_mut()
            && w.control_tick(self.received_since_tick) == WatchdogTransition::Tripped
        {
            self.counters.watchdog_trips += 1;
            eprintln!(
                "esail-plant: watchdog tripped at t = {:.2} s: safe command applied",
                self.time_s()
            );
        }
        self.received_since_tick = false;
        self.next_open_tick = tick + 1;
    }

    /// True while the safe input replaces the commands.
    pub fn on_safe_input(&self) -> bool {
        self.active_state_seq == u64::MAX || self.watchdog.is_some_and(|w| w.is_active())
    }

    /// One plant step with the input in force (events due first).
    pub fn step(&mut self) -> anyhow::Result<()> {
        self.apply_due_events();
        let safe = self.on_safe_input();
        if let Some(m) = self.model.as_mut() {
            let input = if safe { &m.safe } else { &m.active };
            m.plant.step(input)?;
        }
        self.step += 1;
        self.counters.steps += 1;
        Ok(())
    }

    /// Fills `out` with the state of control tick `tick` (everything but `publish_time_ns`).
    pub fn write_state(
        &mut self,
        out: &mut PlantState,
        tick: u64,
        scheduled_ns: u64,
        wake_ns: u64,
    ) {
        if let Some(m) = self.model.as_mut() {
            m.plant.write_state(out);
        } else {
            out.n_main = self.n_main;
            out.n_nodes = 0;
            out.dt_s = self.dt_s;
        }
        out.header.run_id = self.run_id;
        out.header.seq = tick;
        out.header.sim_time_s = self.time_s();
        out.header.step = self.step;
        out.counters = self.counters;
        out.watchdog_active = self.watchdog.is_some_and(|w| w.is_active()) as u32;
        out.tick_scheduled_time_ns = scheduled_ns;
        out.tick_wake_time_ns = wake_ns;
        out.active_command_state_seq = if self.on_safe_input() {
            u64::MAX
        } else {
            self.active_state_seq
        };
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

    fn ledger(delay: u64, watchdog_ticks: Option<u64>) -> Ledger {
        let schedule = TickSchedule::new(0.01, 10.0, delay).unwrap();
        Ledger::new(None, true, schedule, 0, watchdog_ticks.map(Watchdog::new)).unwrap()
    }

    #[test]
    fn command_activates_delay_ticks_after_its_state() {
        let mut l = ledger(2, None);
        l.receive_command(&command_for(0), 1);
        for tick in 0..2 {
            l.activate_due(tick);
            assert!(l.on_safe_input(), "tick {tick}");
            l.close_tick(tick);
        }
        l.activate_due(2);
        assert_eq!(l.active_state_seq, 0);
        // No command for state 1 arrived by tick 3: a miss, the command of state 0 is held.
        l.close_tick(2);
        l.activate_due(3);
        l.close_tick(3);
        assert_eq!(l.counters.deadline_misses, 1);
        assert_eq!(l.active_state_seq, 0);
        // It arrives now: late, recorded, applied from the next open tick.
        l.receive_command(&command_for(1), 2);
        assert_eq!(l.counters.late_commands, 1);
        assert_eq!(l.last_command.late, 1);
        l.activate_due(4);
        assert_eq!(l.active_state_seq, 1);
    }

    #[test]
    fn wrong_run_id_is_rejected_and_counted() {
        let mut l = ledger(0, None);
        let mut c = command_for(0);
        c.header.run_id = 7;
        l.receive_command(&c, 1);
        assert_eq!(l.counters.commands_received, 1);
        assert_eq!(l.counters.commands_rejected, 1);
        l.activate_due(0);
        assert!(l.on_safe_input());
    }

    #[test]
    fn watchdog_trips_after_silence_and_resumes_on_a_command() {
        let mut l = ledger(0, Some(3));
        l.receive_command(&command_for(0), 1);
        l.activate_due(0);
        l.close_tick(0);
        for tick in 1..4 {
            l.activate_due(tick);
            l.close_tick(tick);
        }
        assert_eq!(l.counters.watchdog_trips, 1);
        assert!(l.on_safe_input());
        l.receive_command(&command_for(4), 2);
        l.activate_due(4);
        l.close_tick(4);
        assert!(!l.on_safe_input());
        assert_eq!(l.active_state_seq, 4);
        assert_eq!(l.counters.watchdog_trips, 1);
    }
}
