//! `esail-plant run`: the plant on the bus, in lockstep or in real time
//! (docs/architecture.md "Control tick semantics" and "Process command lines").

#[path = "run_ledger.rs"]
mod ledger;
#[path = "run_loops.rs"]
mod loops;

use anyhow::Context;
use clap::Args;
use esail_bus::connect::{Bus, Ipc, Join, Mode, Role, Stream};
use esail_bus::exit::BadInputExt;
use esail_bus::process::{Heartbeat, StatusReport, loan_in_place};
use esail_bus::runtime::{apply_realtime, monotonic_ns};
use esail_bus::schedule::{TickSchedule, Watchdog};
use esail_bus::{BenchControl, Command, Phase, PlantState, ProcessKind};
use esail_plant::SailConfig;
use esail_plant::applied::AppliedSchedule;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use std::path::PathBuf;

/// Arguments of `esail-plant run`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    esail-plant run --prefix demo --sail configs/sails/small.toml --duration-s 600\n  \
    esail-plant run --prefix demo --sail configs/sails/default.toml --mode realtime --rtf 10 \\\n      \
    --watchdog-s 2 --fifo 80 --cpu 1 --mlock\n  \
    esail-plant run --prefix floor --mode realtime --echo      # raw bus floor, no model\n\n\
    Without --wait-for-start the plant starts once an estimator subscribes to its state and a\n\
    controller publishes commands on the same --prefix.")]
pub struct RunArgs {
    /// Run prefix (services under esail/PREFIX/).
    #[arg(long)]
    pub prefix: String,
    /// Sail definition (TOML). Optional with --echo.
    #[arg(long)]
    pub sail: Option<PathBuf>,
    /// Run id written in every header (the bench uses a random one).
    #[arg(long, default_value_t = 0)]
    pub run_id: u64,
    /// Timing mode: lockstep or realtime.
    #[arg(long, default_value = "lockstep")]
    pub mode: Mode,
    /// Real-time factor in realtime mode (simulated s per wall s).
    #[arg(long, default_value_t = 1.0)]
    pub rtf: f64,
    /// Control rate, Hz of simulated time (a divisor of the plant rate 1/dt).
    #[arg(long, default_value_t = 10.0)]
    pub control_hz: f64,
    /// Control ticks between a state and the activation of its command (0: from that
    /// state's steps; in realtime the command then has one plant step of wall time).
    #[arg(long, default_value_t = 0)]
    pub actuation_delay_ticks: u64,
    /// Simulated duration, s.
    #[arg(long, default_value_t = 60.0)]
    pub duration_s: f64,
    /// Realtime: simulated seconds without a valid command before the safe command applies.
    #[arg(long, default_value_t = 1.0)]
    pub watchdog_s: f64,
    /// Wait for Start on the control stream (the bench sends it).
    #[arg(long)]
    pub wait_for_start: bool,
    /// SCHED_FIFO priority (realtime; a warning and SCHED_OTHER if refused).
    #[arg(long)]
    pub fifo: Option<i32>,
    /// Pin to this CPU.
    #[arg(long)]
    pub cpu: Option<usize>,
    /// Lock memory (mlockall).
    #[arg(long)]
    pub mlock: bool,
    /// Spin on the command queue instead of sleeping (realtime; burns a core).
    #[arg(long)]
    pub busy_poll: bool,
    /// No-work relay: publish states without stepping the model (raw bus floor).
    #[arg(long)]
    pub echo: bool,
    /// Write the applied-command schedule to FILE: one line per control tick, what the plant
    /// applied after it (docs/replay.md). The bench keeps it in the run's MCAP.
    #[arg(long, value_name = "FILE")]
    pub schedule_out: Option<PathBuf>,
    /// Replay: apply the commands at the ticks FILE (a schedule written by --schedule-out)
    /// names instead of deciding from their timing. Lockstep only; the schedule must cover
    /// --duration-s.
    #[arg(long, value_name = "FILE")]
    pub forced_schedule: Option<PathBuf>,
}

/// The plant's bus ports.
pub struct Ports {
    pub bus: Bus,
    pub states: Publisher<Ipc, PlantState, ()>,
    pub state_ready: Notifier<Ipc>,
    pub commands: Subscriber<Ipc, Command, ()>,
    pub command_ready: Listener<Ipc>,
    pub control: Subscriber<Ipc, BenchControl, ()>,
    pub control_ready: Listener<Ipc>,
    pub heartbeat: Heartbeat,
}

impl Ports {
    fn open(prefix: &str, mode: Mode) -> anyhow::Result<Ports> {
        let bus = Bus::open(prefix, Role::Plant, Join::Create(mode))?;
        Ok(Ports {
            states: bus.publisher::<PlantState>()?,
            state_ready: bus.notifier(Stream::State)?,
            commands: bus.subscriber::<Command>()?,
            command_ready: bus.listener(Stream::Command)?,
            control: bus.subscriber::<BenchControl>()?,
            control_ready: bus.listener(Stream::Control)?,
            heartbeat: Heartbeat::new(&bus, ProcessKind::Plant)?,
            bus,
        })
    }

    /// Receives every command and control message waiting.
    pub fn drain(&self, core: &mut ledger::Ledger) -> anyhow::Result<()> {
        let _ = self.control_ready.try_wait(|_| {});
        while let Some(message) = self.control.receive()? {
            core.handle_control(&message);
        }
        self.drain_commands(core)
    }

    /// Receives every command waiting, stamping each with its receive time.
    pub fn drain_commands(&self, core: &mut ledger::Ledger) -> anyhow::Result<()> {
        let _ = self.command_ready.try_wait(|_| {});
        while let Some(command) = self.commands.receive()? {
            core.receive_command(&command, monotonic_ns());
        }
        core.commands.release_held(monotonic_ns());
        Ok(())
    }

    /// Publishes the state of control tick `tick`, written in place, and notifies.
    pub fn publish_state(
        &self,
        core: &mut ledger::Ledger,
        tick: u64,
        scheduled_ns: u64,
        wake_ns: u64,
    ) -> anyhow::Result<()> {
        let mut sample = loan_in_place(&self.states)?;
        let out = sample.payload_mut();
        core.write_state(out, tick, scheduled_ns, wake_ns);
        out.header.publish_time_ns = monotonic_ns();
        sample.send()?;
        self.state_ready.notify()?;
        Ok(())
    }

    pub fn report(&self, core: &ledger::Ledger, phase: esail_bus::Phase) -> StatusReport {
        StatusReport {
            phase,
            sim_time_s: core.time_s(),
            step: core.step,
            handled: core.commands.counters.commands_received,
            dropped: core.commands.counters.deadline_misses,
            error_code: 0,
            plant: core.commands.counters,
        }
    }
}

/// The checked arguments: the sail, the tick schedule and the plant with its bookkeeping
/// (every error here is the user's input: exit 2).
fn inputs(args: &RunArgs) -> anyhow::Result<(Option<SailConfig>, TickSchedule, ledger::Ledger)> {
    anyhow::ensure!(
        args.rtf.is_finite() && args.rtf > 0.0,
        "--rtf must be > 0, got {}",
        args.rtf
    );
    anyhow::ensure!(
        args.duration_s.is_finite() && args.duration_s >= 0.0,
        "--duration-s must be >= 0, got {}",
        args.duration_s
    );
    let config = match &args.sail {
        Some(path) => Some(
            SailConfig::from_toml_file(path)
                .with_context(|| format!("sail file {}", path.display()))?,
        ),
        None => None,
    };
    let dt_s = config.as_ref().map_or(0.01, |c| c.integrator.dt_s);
    let schedule = TickSchedule::new(dt_s, args.control_hz, args.actuation_delay_ticks)?;
    let watchdog = (args.mode == Mode::Realtime)
        .then(|| Watchdog::new((args.watchdog_s * args.control_hz).ceil().max(1.0) as u64));
    let mut core = ledger::Ledger::new(config.as_ref(), args.echo, schedule, args.run_id, watchdog)
        .context("building the plant")?;
    core.commands.set_realtime(args.mode == Mode::Realtime);
    if let Some(path) = &args.forced_schedule {
        anyhow::ensure!(
            args.mode == Mode::Lockstep,
            "--forced-schedule needs --mode lockstep (a replay), got {}",
            args.mode
        );
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("reading --forced-schedule {}", path.display()))?;
        let forced = AppliedSchedule::parse(&text, &path.display().to_string())?;
        let ticks = schedule.control_ticks_in(args.duration_s, dt_s);
        anyhow::ensure!(
            forced.entries.len() as u64 == ticks + 1 && forced.complete(),
            "--forced-schedule {}: {} entries, but --duration-s {} at --control-hz {} has {} \
             control ticks and a last state (the schedule is of another run?)",
            path.display(),
            forced.entries.len(),
            args.duration_s,
            args.control_hz,
            ticks
        );
        core.commands.force(forced);
    }
    if let Some(path) = &args.schedule_out {
        core.write_schedule_to(path)?;
    }
    Ok((config, schedule, core))
}

/// Runs the plant on the bus until `--duration-s`, Stop or SIGINT/SIGTERM.
pub fn run(args: RunArgs) -> anyhow::Result<()> {
    let (config, schedule, mut core) = inputs(&args).bad_input()?;
    let dt_s = config.as_ref().map_or(0.01, |c| c.integrator.dt_s);
    if args.mode == Mode::Realtime || args.fifo.is_some() || args.cpu.is_some() || args.mlock {
        for warning in apply_realtime(args.fifo, args.cpu, args.mlock).warnings {
            eprintln!("esail-plant: warning: {warning}");
        }
    }
    let mut ports = Ports::open(&args.prefix, args.mode)?;
    eprintln!(
        "esail-plant: run {:?} in {} mode{}, {} control ticks of {} steps",
        args.prefix,
        args.mode,
        if args.echo { " (echo)" } else { "" },
        schedule.control_ticks_in(args.duration_s, dt_s),
        schedule.steps_per_control_tick()
    );
    let outcome = loops::run_loops(&args, &mut ports, &mut core, dt_s);
    let mut report = ports.report(
        &core,
        if outcome.is_ok() {
            Phase::Finished
        } else {
            Phase::Failed
        },
    );
    report.error_code = outcome.is_err() as u32;
    ports.heartbeat.publish(&report);
    let c = core.commands.counters;
    eprintln!(
        "esail-plant: t = {:.2} s, {} steps, commands {} received / {} rejected / {} values clamped, \
         {} deadline misses, {} late, {} watchdog trips, {} overruns",
        core.time_s(),
        c.steps,
        c.commands_received,
        c.commands_rejected,
        c.values_clamped,
        c.deadline_misses,
        c.late_commands,
        c.watchdog_trips,
        c.overruns
    );
    core.end_schedule()?;
    if outcome.is_ok() && args.wait_for_start {
        loops::linger_for_stop(&ports, &mut core);
    }
    outcome
}
