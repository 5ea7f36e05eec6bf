//! The plant process's bookkeeping between the model and the bus: the commands
//! (`esail_plant::ticks::CommandLedger`, shared with the in-process loop of esail-tests),
//! timed events, the step count, and the state written into a loaned sample. Shared by the
//! lockstep and realtime loops.

use esail_bus::events::TimedEvents;
use esail_bus::schedule::{TickSchedule, Watchdog, WatchdogTransition};
use esail_bus::{BenchControl, Command, ControlKind, PlantState};
use esail_plant::ticks::CommandLedger;
use esail_plant::{Plant, SailConfig};

/// Everything the plant process tracks besides the bus ports.
pub struct Ledger {
    /// The model, or nothing in echo mode.
    pub model: Option<Plant>,
    /// Commands, the command in force, watchdog and counters.
    pub commands: CommandLedger,
    pub dt_s: f64,
    pub n_main: u32,
    pub events: TimedEvents,
    /// Plant steps taken (echo mode counts them too).
    pub step: u64,
    /// Delay injected before each state publish, s (`InjectDelay` on stream 0).
    pub publish_delay_s: f64,
    pub started: bool,
    pub stop_requested: bool,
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
            (Some(cfg), false) => Some(new_plant(cfg)?),
            (None, false) => anyhow::bail!("--sail is required unless --echo"),
            (_, true) => None,
        };
        let dt_s = match (&model, config) {
            (Some(m), _) => m.dt_s(),
            (None, Some(cfg)) => cfg.integrator.dt_s,
            (None, None) => 0.01,
        };
        let n_main = config.map_or(12, |cfg| cfg.mesh.main_tethers as u32);
        let validated = if echo { None } else { config };
        Ok(Ledger {
            model,
            commands: CommandLedger::new(validated, schedule, run_id, watchdog),
            dt_s,
            n_main,
            events: TimedEvents::with_capacity(64),
            step: 0,
            publish_delay_s: 0.0,
            started: false,
            stop_requested: false,
        })
    }

    /// The tick schedule.
    pub fn schedule(&self) -> TickSchedule {
        self.commands.schedule()
    }

    /// Simulated time of the current step, s.
    pub fn time_s(&self) -> f64 {
        match &self.model {
            Some(m) => m.time_s(),
            None => self.step as f64 * self.dt_s,
        }
    }

    /// A control message: Start/Stop at once, everything else queued to its time.
    pub fn handle_control(&mut self, message: &BenchControl) {
        match message.kind() {
            Ok(ControlKind::Start) => {
                self.started = true;
                if message.header.run_id != 0 && self.commands.run_id() == 0 {
                    self.commands.set_run_id(message.header.run_id);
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
                    m.set_solar_wind_override(Some(event.values[0]))
                }
                (Ok(ControlKind::VoltageStuck), Some(m)) => {
                    if let Some(v) = m.faults_mut().voltage_stuck_v.get_mut(index) {
                        *v = Some(event.values[0]);
                    }
                }
                (Ok(ControlKind::ThrusterFailed), Some(m)) => {
                    if let Some(f) = m.faults_mut().thruster_failed.get_mut(index) {
                        *f = true;
                    }
                }
                (Ok(ControlKind::ClearFaults), Some(m)) => m.faults_mut().clear(),
                (Ok(ControlKind::TetherCut), Some(m)) => {
                    if let Err(e) = m.cut_tether(index, event.values[0] as usize) {
                        // The bench validated the cut; a plant started by hand may not have.
                        eprintln!("esail-plant: {e}");
                    }
                }
                _ => {}
            }
        }
    }

    /// A command received at `received_ns` (see `CommandLedger::receive`).
    pub fn receive_command(&mut self, command: &Command, received_ns: u64) {
        self.commands.receive(command, received_ns);
    }

    /// Makes the newest command due at `tick` the one in force.
    pub fn activate_due(&mut self, tick: u64) {
        self.commands.activate_due(tick);
    }

    /// True once the command answering state `tick` (or a later one) has arrived.
    pub fn answered(&self, tick: u64) -> bool {
        self.commands.answered(tick)
    }

    /// Closes control tick `tick`: deadline miss if its command had not come, watchdog.
    pub fn close_tick(&mut self, tick: u64) {
        if self.commands.close_tick(tick) == WatchdogTransition::Tripped {
            eprintln!(
                "esail-plant: watchdog tripped at t = {:.2} s: safe command applied",
                self.time_s()
            );
        }
    }

    /// One plant step with the input in force (events due first).
    pub fn step(&mut self) -> anyhow::Result<()> {
        self.apply_due_events();
        if let (Some(m), Some(input)) = (self.model.as_mut(), self.commands.input()) {
            m.step(input)?;
        }
        self.step += 1;
        self.commands.counters.steps += 1;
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
            m.write_state(out);
        } else {
            out.n_main = self.n_main;
            out.n_nodes = 0;
            out.dt_s = self.dt_s;
        }
        self.commands
            .write_state(out, tick, self.time_s(), self.step);
        out.tick_scheduled_time_ns = scheduled_ns;
        out.tick_wake_time_ns = wake_ns;
    }
}
