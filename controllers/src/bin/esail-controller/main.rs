//! esail-controller: hosts one control law (`--law`) on the bus. It wakes on each estimate,
//! writes the command straight into a loaned shared-memory sample and notifies the plant.
//! The command service admits one publisher: a second controller is refused.

use anyhow::Context;
use clap::Parser;
use esail_bus::connect::{Bus, Join, Role, Stream};
use esail_bus::events::TimedEvents;
use esail_bus::process::{GapCounter, Heartbeat, StatusReport, answer_header, loan_in_place};
use esail_bus::runtime::{install_termination_handler, monotonic_ns, termination_requested};
use esail_bus::{BenchControl, Command, ControlKind, Estimate, Phase, ProcessKind, SourceRef};
use esail_controllers::{ControlLaw, LawConfig, Setpoint, law_by_name};
use iceoryx2::prelude::*;
use std::path::PathBuf;
use std::time::Duration;

/// The controller process of esail-bench.
#[derive(Debug, Parser)]
#[command(
    version,
    about,
    after_help = "Examples:\n  \
    esail-controller --prefix demo --law spin-rate --spin-rate-rad-s 0.0045\n  \
    esail-controller --prefix demo --law pd --law-config configs/laws/pd.toml --sail-angle-deg 10\n  \
    esail-controller --prefix demo --echo      # no-work relay (raw bus floor)\n\n\
    Laws: open-loop, spin-rate, pd, smc. It waits for the run's plant (same --prefix) and\n\
    stops on Stop, SIGINT/SIGTERM, or when the plant has gone."
)]
struct Args {
    /// Run prefix (services under esail/<prefix>/).
    #[arg(long)]
    prefix: String,
    /// Control law.
    #[arg(long, default_value = "spin-rate")]
    law: String,
    /// Law settings (TOML, see esail_controllers::LawConfig); defaults otherwise.
    #[arg(long)]
    law_config: Option<PathBuf>,
    /// Desired sail angle, degrees (default: the library's Setpoint default).
    #[arg(long)]
    sail_angle_deg: Option<f64>,
    /// Desired clock angle, degrees.
    #[arg(long)]
    clock_angle_deg: Option<f64>,
    /// Desired spin rate, rad/s.
    #[arg(long)]
    spin_rate_rad_s: Option<f64>,
    /// SCHED_FIFO priority (a warning and SCHED_OTHER if refused).
    #[arg(long)]
    fifo: Option<i32>,
    /// Pin to this CPU.
    #[arg(long)]
    cpu: Option<usize>,
    /// No-work relay: answer each estimate at once with an empty command (same payloads).
    #[arg(long)]
    echo: bool,
}

fn main() -> std::process::ExitCode {
    install_termination_handler();
    set_log_level_from_env_or(LogLevel::Error);
    match run(Args::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("esail-controller: error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn setpoint_from(args: &Args) -> Setpoint {
    let mut setpoint = Setpoint::default();
    if let Some(a) = args.sail_angle_deg {
        setpoint.sail_angle_rad = a.to_radians();
    }
    if let Some(d) = args.clock_angle_deg {
        setpoint.clock_angle_rad = d.to_radians();
    }
    if let Some(w) = args.spin_rate_rad_s {
        setpoint.spin_rate_rad_s = w;
    }
    setpoint
}

fn law_from(args: &Args) -> anyhow::Result<Option<Box<dyn ControlLaw>>> {
    if args.echo {
        return Ok(None);
    }
    let config = match &args.law_config {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading law config {}", path.display()))?;
            LawConfig::from_toml_str(&text, &path.display().to_string())?
        }
        None => LawConfig::default(),
    };
    Ok(Some(law_by_name(&args.law, &config)?))
}

fn run(args: Args) -> anyhow::Result<()> {
    let mut law = law_from(&args)?;
    let mut setpoint = setpoint_from(&args);
    for warning in esail_bus::runtime::apply_realtime(args.fifo, args.cpu, false).warnings {
        eprintln!("esail-controller: warning: {warning}");
    }
    let bus = Bus::open(&args.prefix, Role::Controller, Join::existing())?;
    let estimates = bus.subscriber::<Estimate>()?;
    let estimate_ready = bus.listener(Stream::Estimate)?;
    let control = bus.subscriber::<BenchControl>()?;
    let control_ready = bus.listener(Stream::Control)?;
    // Last: the plant treats a command publisher as "the controller is connected".
    let commands = bus.publisher::<Command>()?;
    let command_ready = bus.notifier(Stream::Command)?;
    let mut heartbeat = Heartbeat::new(&bus, ProcessKind::Controller)?;
    let mut report = StatusReport::new(Phase::Ready);
    heartbeat.publish(&report);
    eprintln!(
        "esail-controller: joined run {:?} ({} mode), law {}",
        args.prefix,
        bus.mode(),
        law.as_ref().map_or("echo", |l| l.name())
    );

    let waitset = WaitSetBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()?;
    let _estimate_guard = waitset.attach_notification(&estimate_ready)?;
    let _control_guard = waitset.attach_notification(&control_ready)?;
    let mut events = TimedEvents::with_capacity(64);
    let mut gaps = GapCounter::default();
    let mut seq = 0u64;
    let mut delay = Duration::ZERO;
    let mut plant_seen = false;
    let outcome: anyhow::Result<()> = 'run: loop {
        let _ = waitset.wait_and_process_once_with_timeout(
            |_| CallbackProgression::Continue,
            Duration::from_nanos(esail_bus::process::HEARTBEAT_PERIOD_NS),
        );
        if termination_requested() {
            break Ok(());
        }
        let _ = control_ready.try_wait(|_| {});
        let _ = estimate_ready.try_wait(|_| {});
        // Control first: events published before an estimate are queued before it is used.
        while let Some(message) = control.receive()? {
            match message.kind() {
                Ok(ControlKind::Stop) => break 'run Ok(()),
                Ok(ControlKind::Start) => {
                    heartbeat.run_id = message.header.run_id;
                    report.phase = Phase::Running;
                    heartbeat.publish(&report);
                }
                Ok(ControlKind::Setpoint) => events.push(*message),
                Ok(ControlKind::InjectDelay) if message.index == 2 => events.push(*message),
                _ => {}
            }
        }
        while let Some(estimate) = estimates.receive()? {
            let received_ns = monotonic_ns();
            gaps.observe(estimate.header.seq);
            // Timed events take effect at the first estimate of a state at or after their time.
            while let Some(event) = events.pop_due(estimate.header.sim_time_s) {
                match event.kind() {
                    Ok(ControlKind::Setpoint) => {
                        setpoint = Setpoint {
                            sail_angle_rad: event.values[0],
                            clock_angle_rad: event.values[1],
                            spin_rate_rad_s: event.values[2],
                        }
                    }
                    Ok(ControlKind::InjectDelay) => {
                        delay = Duration::from_secs_f64(event.values[0].max(0.0))
                    }
                    _ => {}
                }
            }
            let mut sample = loan_in_place(&commands)?;
            let out = sample.payload_mut();
            if let Some(law) = law.as_mut() {
                law.compute(&estimate, &setpoint, out);
            } else {
                out.n_main = estimate.n_main;
                out.actuators = 0;
                out.saturated = 0;
            }
            out.reserved = 0;
            let compute_ns = monotonic_ns() - received_ns;
            out.source = SourceRef {
                state_seq: estimate.source.state_seq,
                state_publish_time_ns: estimate.source.state_publish_time_ns,
                received_time_ns: received_ns,
                compute_ns,
            };
            out.estimate_seq = estimate.header.seq;
            out.estimate_publish_time_ns = estimate.header.publish_time_ns;
            out.estimator_source = estimate.source;
            if !delay.is_zero() {
                std::thread::sleep(delay);
            }
            out.header = answer_header(&estimate.header, seq);
            sample.send()?;
            command_ready.notify()?;
            seq += 1;
            if report.answered(&estimate.header, seq, gaps.lost) {
                heartbeat.publish(&report);
            }
        }
        let plants = bus.publisher_count(Stream::State);
        plant_seen |= plants > 0;
        if plant_seen && plants == 0 {
            eprintln!("esail-controller: the plant has gone, stopping");
            break Ok(());
        }
        heartbeat.tick(&report);
    };
    heartbeat.finish(&mut report, outcome.is_ok());
    eprintln!(
        "esail-controller: {} commands, {} estimates lost",
        report.handled, report.dropped
    );
    outcome
}
