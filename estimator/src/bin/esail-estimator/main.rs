//! esail-estimator: wraps `esail_estimator::Estimator` on the bus. It wakes on each plant
//! state, writes the estimate straight into a loaned shared-memory sample and notifies the
//! controller.

use anyhow::Context;
use clap::Parser;
use esail_bus::connect::{Bus, Join, Role, Stream};
use esail_bus::process::{GapCounter, Heartbeat, StatusReport, answer_header, loan_in_place};
use esail_bus::runtime::{install_termination_handler, monotonic_ns, termination_requested};
use esail_bus::{BenchControl, ControlKind, Estimate, Phase, PlantState, ProcessKind, SourceRef};
use esail_estimator::{Estimator, EstimatorConfig, Method};
use iceoryx2::prelude::*;
use std::time::Duration;

/// The geometric spin-vector estimator process of esail-bench.
#[derive(Debug, Parser)]
#[command(
    version,
    about,
    after_help = "Examples:\n  \
    esail-estimator --prefix demo\n  \
    esail-estimator --prefix demo --units 1,5,9 --method plane-fit --noise-std-m 0.5 --seed 7\n  \
    esail-estimator --prefix demo --echo      # no-work relay (raw bus floor)\n\n\
    It waits for the plant of the run (same --prefix) and stops on Stop, SIGINT/SIGTERM, or\n\
    when the plant has gone."
)]
struct Args {
    /// Run prefix (services under esail/<prefix>/).
    #[arg(long)]
    prefix: String,
    /// Three remote units of the three-point estimate, 1-based, counter-clockwise.
    #[arg(long, value_delimiter = ',', default_values_t = [1usize, 5, 9])]
    units: Vec<usize>,
    /// Spin-axis method.
    #[arg(long, default_value = "three-point", value_parser = parse_method)]
    method: Method,
    /// Standard deviation of Gaussian noise on each remote-unit coordinate read, m.
    #[arg(long, default_value_t = 0.0)]
    noise_std_m: f64,
    /// Seed of the noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// SCHED_FIFO priority (a warning and SCHED_OTHER if refused).
    #[arg(long)]
    fifo: Option<i32>,
    /// Pin to this CPU.
    #[arg(long)]
    cpu: Option<usize>,
    /// No-work relay: answer each state at once with an empty estimate (same payloads).
    #[arg(long)]
    echo: bool,
}

fn parse_method(text: &str) -> Result<Method, String> {
    match text {
        "three-point" => Ok(Method::ThreePoint),
        "plane-fit" => Ok(Method::PlaneFit),
        _ => Err(format!("expected three-point or plane-fit, got {text:?}")),
    }
}

fn main() -> std::process::ExitCode {
    install_termination_handler();
    set_log_level_from_env_or(LogLevel::Error);
    match run(Args::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("esail-estimator: error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run(args: Args) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.units.len() == 3,
        "--units takes three remote units, e.g. 1,5,9; got {:?}",
        args.units
    );
    let mut units = [0usize; 3];
    for (slot, &unit) in units.iter_mut().zip(&args.units) {
        anyhow::ensure!(unit >= 1, "--units are 1-based, got {unit}");
        *slot = unit - 1;
    }
    let mut estimator = if args.echo {
        None
    } else {
        let config = EstimatorConfig {
            units,
            method: args.method,
            noise_std_m: args.noise_std_m,
            seed: args.seed,
            ..EstimatorConfig::default()
        };
        Some(Estimator::new(config).context("estimator settings")?)
    };
    for warning in esail_bus::runtime::apply_realtime(args.fifo, args.cpu, false).warnings {
        eprintln!("esail-estimator: warning: {warning}");
    }
    let bus = Bus::open(&args.prefix, Role::Estimator, Join::existing())?;
    let states = bus.subscriber::<PlantState>()?;
    let state_ready = bus.listener(Stream::State)?;
    let control = bus.subscriber::<BenchControl>()?;
    let control_ready = bus.listener(Stream::Control)?;
    let estimates = bus.publisher::<Estimate>()?;
    let estimate_ready = bus.notifier(Stream::Estimate)?;
    let mut heartbeat = Heartbeat::new(&bus, ProcessKind::Estimator)?;
    let mut report = StatusReport::new(Phase::Ready);
    heartbeat.publish(&report);
    eprintln!(
        "esail-estimator: joined run {:?} ({} mode){}",
        args.prefix,
        bus.mode(),
        if args.echo { ", echo" } else { "" }
    );

    let waitset = WaitSetBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()?;
    let _state_guard = waitset.attach_notification(&state_ready)?;
    let _control_guard = waitset.attach_notification(&control_ready)?;
    let mut gaps = GapCounter::default();
    let mut seq = 0u64;
    let mut delay = Duration::ZERO;
    let mut plant_seen = false;
    let outcome: anyhow::Result<()> = 'run: loop {
        // Wakes on a state or control event, or after one heartbeat period.
        let _ = waitset.wait_and_process_once_with_timeout(
            |_| CallbackProgression::Continue,
            Duration::from_nanos(esail_bus::process::HEARTBEAT_PERIOD_NS),
        );
        if termination_requested() {
            break Ok(());
        }
        let _ = control_ready.try_wait(|_| {});
        let _ = state_ready.try_wait(|_| {});
        // Control first: events published before a state are handled before it.
        while let Some(message) = control.receive()? {
            match message.kind() {
                Ok(ControlKind::Stop) => break 'run Ok(()),
                Ok(ControlKind::Start) => {
                    heartbeat.run_id = message.header.run_id;
                    report.phase = Phase::Running;
                    heartbeat.publish(&report);
                }
                Ok(ControlKind::InjectDelay) if message.index == 1 => {
                    delay = Duration::from_secs_f64(message.values[0].max(0.0));
                }
                _ => {}
            }
        }
        while let Some(state) = states.receive()? {
            let received_ns = monotonic_ns();
            gaps.observe(state.header.seq);
            let mut sample = loan_in_place(&estimates)?;
            let out = sample.payload_mut();
            if let Some(estimator) = estimator.as_mut() {
                estimator.update(&state, out);
            } else {
                out.n_main = state.n_main;
                out.valid = 0;
            }
            let compute_ns = monotonic_ns() - received_ns;
            out.source = SourceRef {
                state_seq: state.header.seq,
                state_publish_time_ns: state.header.publish_time_ns,
                received_time_ns: received_ns,
                compute_ns,
            };
            if !delay.is_zero() {
                std::thread::sleep(delay);
            }
            out.header = answer_header(&state.header, seq);
            sample.send()?;
            estimate_ready.notify()?;
            seq += 1;
            if report.answered(&state.header, seq, gaps.lost) {
                heartbeat.publish(&report);
            }
        }
        // A plant that has gone ends the run (started by hand, the plant finishes alone).
        let plants = bus.publisher_count(Stream::State);
        plant_seen |= plants > 0;
        if plant_seen && plants == 0 {
            eprintln!("esail-estimator: the plant has gone, stopping");
            break Ok(());
        }
        heartbeat.tick(&report);
    };
    heartbeat.finish(&mut report, outcome.is_ok());
    eprintln!(
        "esail-estimator: {} estimates, {} states lost",
        report.handled, report.dropped
    );
    outcome
}
