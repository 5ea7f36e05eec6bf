//! The closed loop in one process, with no IPC: the same plant, estimator and law as the
//! three processes, with the same control-tick bookkeeping as the plant process
//! (`esail_plant::ticks::CommandLedger`, in the lockstep order).
//! Comparing its states with those of a lockstep run on the bus proves that the bus changes
//! no semantics. Timing faults are realised at the same three places as on the bus (the
//! estimator's input, the controller's input, the command ledger) by the same
//! [`esail_bus::faults::FaultedStream`], in the lockstep order of the serve loop.

use esail_bus::faults::{FaultStream, FaultedStream, Handed, StreamFaults};
use esail_bus::schedule::TickSchedule;
use esail_bus::serve::{ControllerStage, EstimatorStage, Stage, sim_time_ns};
use esail_bus::{BenchControl, Command, Estimate, Header, PlantState, SourceRef};
use esail_controllers::{ControlLaw, LawConfig, Setpoint, law_by_name};
use esail_estimator::{Estimator, EstimatorConfig};
use esail_plant::ticks::CommandLedger;
use esail_plant::{Plant, SailConfig};

/// What a closed loop is made of (the processes' command-line defaults).
#[derive(Debug, Clone)]
pub struct LoopConfig {
    /// The sail.
    pub sail: SailConfig,
    /// Control rate, Hz (a divisor of 1/dt). Default 10.
    pub control_hz: f64,
    /// Actuation delay, control ticks. Default 0.
    pub actuation_delay_ticks: u64,
    /// Estimator settings. Default `EstimatorConfig::default()`.
    pub estimator: EstimatorConfig,
    /// Law name. Default `spin-rate`.
    pub law: String,
    /// Law settings. Default `LawConfig::default()`.
    pub law_config: LawConfig,
    /// Setpoint. Default `Setpoint::default()`.
    pub setpoint: Setpoint,
    /// Run id written in every header. Default 0.
    pub run_id: u64,
    /// Timing-fault windows, as the bench sends them (`ControlKind::StreamFault`). Default
    /// none.
    pub faults: Vec<BenchControl>,
}

impl LoopConfig {
    /// The defaults around `sail`.
    pub fn new(sail: SailConfig) -> Self {
        LoopConfig {
            sail,
            control_hz: 10.0,
            actuation_delay_ticks: 0,
            estimator: EstimatorConfig::default(),
            law: "spin-rate".to_string(),
            law_config: LawConfig::default(),
            setpoint: Setpoint::default(),
            run_id: 0,
            faults: Vec::new(),
        }
    }
}

/// Plant → estimator → law → plant, one control tick at a time, in one process.
pub struct InProcessLoop {
    plant: Plant,
    commands: CommandLedger,
    estimator: Estimator,
    law: Box<dyn ControlLaw>,
    setpoint: Setpoint,
    state: Box<PlantState>,
    estimate: Box<Estimate>,
    command: Box<Command>,
    state_faults: FaultedStream<PlantState>,
    estimate_faults: FaultedStream<Estimate>,
    answered_any: bool,
}

impl InProcessLoop {
    /// Builds the plant (equilibrium included), estimator and law.
    pub fn new(config: &LoopConfig) -> anyhow::Result<Self> {
        let plant = Plant::new(&config.sail)?;
        let schedule = TickSchedule::new(
            plant.dt_s(),
            config.control_hz,
            config.actuation_delay_ticks,
        )?;
        let mut commands = CommandLedger::new(Some(&config.sail), schedule, config.run_id, None);
        let mut state_faults = FaultedStream::new(
            StreamFaults::new(FaultStream::State, 0),
            PlantState::zeroed(),
        );
        let mut estimate_faults = FaultedStream::new(
            StreamFaults::new(FaultStream::Estimate, 0),
            Estimate::zeroed(),
        );
        for message in &config.faults {
            let _ = state_faults.take_control(message)
                || estimate_faults.take_control(message)
                || commands.take_fault(message);
        }
        Ok(InProcessLoop {
            commands,
            state_faults,
            estimate_faults,
            answered_any: false,
            estimator: Estimator::new(config.estimator.clone())?,
            law: law_by_name(&config.law, &config.law_config)?,
            setpoint: config.setpoint,
            plant,
            state: Box::new(PlantState::zeroed()),
            estimate: Box::new(Estimate::zeroed()),
            command: Box::new(Command::zeroed()),
        })
    }

    /// The tick schedule.
    pub fn schedule(&self) -> TickSchedule {
        self.commands.schedule()
    }

    /// Runs `duration_s` of simulated time, calling `on_state` with the state of every
    /// control tick (ticks 0..=n, as the plant process publishes them).
    pub fn run(
        &mut self,
        duration_s: f64,
        mut on_state: impl FnMut(&PlantState),
    ) -> anyhow::Result<()> {
        let schedule = self.commands.schedule();
        let ticks = schedule.control_ticks_in(duration_s, self.plant.dt_s());
        let steps = schedule.steps_per_control_tick();
        for tick in 0..=ticks {
            self.commands.activate_due(tick);
            self.plant.write_state(&mut self.state);
            self.commands.write_state(
                &mut self.state,
                tick,
                self.plant.time_s(),
                self.plant.step_index(),
            );
            self.state.header.publish_time_ns = 0;
            on_state(&self.state);
            if tick == ticks {
                break;
            }
            // The serve loop's lockstep answers: what the faults hand, else the last output.
            let t_s = self.state.header.sim_time_s;
            let now_ns = sim_time_ns(t_s);
            match self.state_faults.pass(&self.state, tick, t_s, now_ns) {
                Handed::Fresh(s) | Handed::Stale(s) => self.estimator.update(s, &mut self.estimate),
                Handed::Nothing if !self.answered_any => {
                    EstimatorStage::echo(&self.state, &mut self.estimate)
                }
                Handed::Nothing => {}
            }
            self.estimate.header = Header {
                seq: tick,
                ..self.state.header
            };
            self.estimate.source = SourceRef {
                state_seq: tick,
                ..SourceRef::ZERO
            };
            match self.estimate_faults.pass(&self.estimate, tick, t_s, now_ns) {
                Handed::Fresh(e) | Handed::Stale(e) => {
                    self.law.compute(e, &self.setpoint, &mut self.command)
                }
                Handed::Nothing if !self.answered_any => {
                    ControllerStage::echo(&self.estimate, &mut self.command)
                }
                Handed::Nothing => {}
            }
            self.answered_any = true;
            self.command.header = Header {
                seq: tick,
                ..self.state.header
            };
            self.command.source = self.estimate.source;
            self.commands.receive(&self.command, 0);
            self.commands.activate_due(tick);
            self.commands.close_tick(tick);
            let input = self.commands.input().expect("the loop has a model");
            for _ in 0..steps {
                self.plant.step(input)?;
            }
        }
        Ok(())
    }
}

/// A digest of the physics of a state (every meaningful model field, bit for bit, and the
/// tick it belongs to), leaving out wall-clock timing and counters. Equal digests over a run
/// mean bit-identical trajectories.
pub fn physics_digest(state: &PlantState) -> u64 {
    let mut h = Fnv::default();
    let n_main = (state.n_main as usize).min(esail_bus::MAX_MAIN_TETHERS);
    let n_nodes = (state.n_nodes as usize).min(esail_bus::MAX_NODES);
    h.u64(state.header.seq);
    h.u64(state.header.step);
    h.f64(state.header.sim_time_s);
    h.u64(n_main as u64);
    h.u64(n_nodes as u64);
    h.vec3s(&[state.hub_pos_helio_m, state.hub_vel_helio_m_s]);
    h.vec3s(&state.node_pos_rel_hub_m[..n_nodes]);
    h.vec3s(&state.node_vel_rel_hub_m_s[..n_nodes]);
    h.vec3s(&state.ru_pos_rel_hub_m[..n_main]);
    h.vec3s(&state.ru_vel_rel_hub_m_s[..n_main]);
    h.vec3s(&state.ru_force_applied_n[..n_main]);
    for x in state.tension_main_root_n[..n_main]
        .iter()
        .chain(&state.tension_aux_n[..n_main])
        .chain(&state.voltage_applied_v[..n_main])
    {
        h.f64(*x);
    }
    h.vec3s(&[
        state.hub_torque_applied_nm,
        state.thrust_n,
        state.spin_axis_true,
        state.angular_momentum_internal_nms,
    ]);
    h.f64(state.energy_internal_j);
    h.f64(state.solar_wind_speed_m_s);
    h.u64(state.slack_elements as u64);
    h.u64(state.active_command_state_seq);
    h.0
}

/// FNV-1a, 64 bit: stable across builds and platforms (unlike `DefaultHasher`).
struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn u64(&mut self, x: u64) {
        for byte in x.to_le_bytes() {
            self.0 = (self.0 ^ byte as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn f64(&mut self, x: f64) {
        self.u64(x.to_bits());
    }
    fn vec3s(&mut self, v: &[[f64; 3]]) {
        for x in v.iter().flatten() {
            self.f64(*x);
        }
    }
}
