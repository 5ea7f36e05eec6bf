//! esail-estimator: wraps `esail_estimator::Estimator` on the bus. The loop is
//! `esail_bus::serve` (stage `EstimatorStage`): it wakes on each plant state, writes the
//! estimate straight into a loaned shared-memory sample and notifies the controller.

use anyhow::Context;
use clap::Parser;
use esail_bus::connect::{Bus, Join, Role};
use esail_bus::exit::BadInputExt;
use esail_bus::runtime::install_termination_handler;
use esail_bus::serve::{AnswerOnly, Echo, EstimatorStage, serve_answering};
use esail_estimator::{Estimator, EstimatorConfig, Method};
use iceoryx2::prelude::{LogLevel, set_log_level_from_env_or};
use std::path::PathBuf;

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
    /// Run prefix (services under esail/PREFIX/).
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
    /// Threshold of the test that flags a remote unit inconsistent with the others' geometry,
    /// m, before the allowance of 6 noise standard deviations (default: 3e-3 of the median
    /// remote-unit radius).
    #[arg(long)]
    flag_threshold_m: Option<f64>,
    /// SCHED_FIFO priority (a warning and SCHED_OTHER if refused).
    #[arg(long)]
    fifo: Option<i32>,
    /// Pin to this CPU.
    #[arg(long)]
    cpu: Option<usize>,
    /// No-work relay: answer each state at once with an empty estimate (same payloads).
    #[arg(long)]
    echo: bool,
    /// Replay: answer only the inputs whose header.seq FILE lists (whole numbers separated by
    /// white space; the bench writes it from the record, docs/replay.md) and drop the others,
    /// as the recorded run's process never answered them.
    #[arg(long, value_name = "FILE")]
    answer_only: Option<PathBuf>,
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
    esail_bus::exit::finish("esail-estimator", run(Args::parse()))
}

/// The estimator the arguments ask for (`None` with `--echo`); every error here is the
/// user's input (exit 2).
fn estimator_from(args: &Args) -> anyhow::Result<Option<Estimator>> {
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
    Ok(if args.echo {
        None
    } else {
        let config = EstimatorConfig {
            units,
            method: args.method,
            noise_std_m: args.noise_std_m,
            seed: args.seed,
            flag_threshold_m: args.flag_threshold_m,
            ..EstimatorConfig::default()
        };
        Some(Estimator::new(config).context("estimator settings")?)
    })
}

fn run(args: Args) -> anyhow::Result<()> {
    let estimator = estimator_from(&args).bad_input()?;
    for warning in esail_bus::runtime::apply_realtime(args.fifo, args.cpu, false).warnings {
        eprintln!("esail-estimator: warning: {warning}");
    }
    let only = AnswerOnly::read_list(args.answer_only.as_deref()).map_err(anyhow::Error::msg)?;
    let bus = Bus::open(&args.prefix, Role::Estimator, Join::existing())?;
    let outcome = match estimator {
        Some(estimator) => serve_answering(&bus, EstimatorStage, estimator, only),
        None => serve_answering(&bus, EstimatorStage, Echo, only),
    }?;
    eprintln!(
        "esail-estimator: {} estimates, {} states lost",
        outcome.answered, outcome.lost
    );
    Ok(())
}
