//! `esail-bench`: run scripted scenarios against the plant, estimator and controller processes.

mod budget;
mod calibrate;
mod child_run;
mod children;
mod cpu_hog;
mod diff;
mod environment;
mod margin;
mod point;
mod ports;
mod raw_floor;
mod recover;
mod replay;
mod run;
mod sweep;
mod traj;
mod validate;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// The E-sail controller test bench.
#[derive(Debug, Parser)]
#[command(
    version,
    about,
    after_help = "Examples:\n  \
    esail-bench run configs/scenarios/quickstart.toml\n  \
    esail-bench replay out/quickstart-1766000000/run.mcap\n  \
    esail-bench recover out/quickstart-1766000000/run.mcap   # after the bench was killed\n  \
    esail-bench replay out/night/run.mcap --law-config my-gains.toml --out out/night-gains\n  \
    esail-bench diff out/night out/night-gains\n  \
    esail-bench check configs/scenarios/*.toml\n  \
    esail-bench calibrate --duration-s 10\n  \
    esail-bench validate                 # every fast scenario, a table of verdicts\n  \
    esail-bench validate --long --filter solar-wind\n  \
    esail-bench sweep configs/scenarios/quickstart.toml --set duration-s=20 --set actuation-delay-ticks=0,1,2\n  \
    esail-bench margin configs/scenarios/margin-spin-rate-reduced.toml --fault command-delay\n  \
    esail-bench traj design configs/trajectories/earth-mars-table-7-4.toml --out out/em"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a scenario: start the processes, drive the timeline, record, report, judge.
    Run(run::RunArgs),
    /// Run a recorded run again in lockstep with its recorded timing forced and check that
    /// every state, estimate and command is bit-identical (docs/replay.md).
    Replay(replay::ReplayArgs),
    /// Rewrite the record of a run whose bench was killed into a complete MCAP, and write the
    /// report it holds (verdict "interrupted"; docs/reliability.md).
    Recover(recover::RecoverArgs),
    /// Compare two runs: metrics side by side, changed assertions, the first divergent tick
    /// per topic, schedules, key signals, overlay plots (docs/replay.md).
    Diff(diff::DiffArgs),
    /// Validate scenario files without running them (exit 0 valid, 2 not).
    #[command(after_help = "Example:\n  esail-bench check configs/scenarios/quickstart.toml")]
    Check {
        /// Scenario files.
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
    },
    /// Measure this machine's timing floor (timer loop and raw iceoryx2 hops).
    Calibrate(CalibrateArgs),
    /// Run every shipped scenario (or those matching --filter) and print a table of verdicts.
    Validate(validate::ValidateArgs),
    /// Run a scenario over a grid or Monte Carlo samples of key values, one run per point, and
    /// gather a table of verdicts and metrics (docs/sweeps.md).
    Sweep(sweep::SweepArgs),
    /// A busy loop pinned to one CPU (the child a `cpu-hog` event starts).
    #[command(hide = true)]
    CpuHog {
        /// The CPU to spin on.
        #[arg(long)]
        cpu: usize,
    },
    /// Find the largest magnitude of a fault (delay, jitter, drop, slow compute) or value of a
    /// key at which every assertion of a scenario holds (docs/timing-budget.md).
    Margin(margin::MarginArgs),
    /// The timing budget of scenarios' laws: a margin search per fault and this machine's
    /// loop latency, as one table (docs/timing-budget.md).
    Budget(budget::BudgetArgs),
    /// Trajectory design: the minimum-time E-sail transfer between circular orbits
    /// (docs/trajectory.md).
    Traj(traj::TrajArgs),
    /// One relay of the raw iceoryx2 floor (started by the calibration itself).
    #[command(hide = true)]
    RawRelay(raw_floor::RelayArgs),
}

/// Arguments of `esail-bench calibrate`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Examples:\n  esail-bench calibrate\n  esail-bench calibrate --duration-s 30 --fifo 80 --out out/floor.json"
)]
struct CalibrateArgs {
    /// Wall time of each part, s.
    #[arg(long, default_value_t = 10.0)]
    duration_s: f64,
    /// Tick rate, Hz (the plant rate by default).
    #[arg(long, default_value_t = 100.0)]
    tick_hz: f64,
    /// SCHED_FIFO priority of the timer loop.
    #[arg(long)]
    fifo: Option<u8>,
    /// Mode of the echo loop (lockstep: back to back; realtime: paced at --tick-hz).
    #[arg(long, default_value = "realtime")]
    mode: esail_bus::connect::Mode,
    /// Also write the figures as JSON to this file.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Why a command failed: a usage or configuration problem (exit 2) or a failure while running
/// (exit 1); the contract of every binary is `esail_bus::exit`.
#[derive(Debug)]
pub enum Failure {
    /// Bad scenario, missing binaries, bad arguments.
    Config(anyhow::Error),
    /// Anything that went wrong while running.
    Run(anyhow::Error),
}

fn check(paths: &[PathBuf]) -> i32 {
    let mut code = 0;
    for path in paths {
        match esail_bench::scenario::Scenario::load(path).and_then(|s| s.check().map(|_| s)) {
            Ok(s) => println!(
                "ok  {} ({}: {} mode, {} s, {} events, {} assertions, {:?})",
                path.display(),
                s.name,
                s.mode.as_str(),
                s.duration_s,
                s.events.len(),
                s.assertions.len(),
                s.class
            ),
            Err(e) => {
                eprintln!("error: {e}");
                code = 2;
            }
        }
    }
    code
}

fn calibrate_command(a: CalibrateArgs) -> Result<i32, Failure> {
    if !(a.duration_s > 0.0 && a.tick_hz > 0.0) {
        return Err(Failure::Config(anyhow::anyhow!(
            "--duration-s and --tick-hz must be > 0"
        )));
    }
    esail_bus::runtime::install_termination_handler();
    let bin_dir = children::binary_dir().map_err(Failure::Config)?;
    let log_dir = std::env::temp_dir();
    let prefix = format!("cal{}", std::process::id());
    let env = environment::record();
    // The echo plant steps at 100 Hz; --tick-hz sets its control rate (rtf 1) up to 100 Hz,
    // and the real-time factor beyond.
    let echo = calibrate::EchoSettings {
        mode: a.mode,
        control_hz: a.tick_hz.min(100.0),
        rtf: (a.tick_hz / 100.0).max(1.0),
        duration_s: a.duration_s,
    };
    let floor = calibrate::measure(
        Some(&bin_dir),
        &log_dir,
        &prefix,
        a.duration_s,
        a.tick_hz,
        a.fifo,
        echo,
    );
    let values = floor.values();
    println!(
        "environment: {}",
        serde_json::to_string(&env).unwrap_or_default()
    );
    println!(
        "{:<52} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "floor (µs)", "p50", "p99", "p99.9", "max", "count"
    );
    let groups: Vec<String> = values
        .keys()
        .filter_map(|k| k.strip_suffix(".count").map(str::to_string))
        .collect();
    for g in groups {
        let v = |s: &str| values.get(&format!("{g}.{s}")).copied().flatten();
        let f = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.1}"));
        println!(
            "{g:<52} {:>10} {:>10} {:>10} {:>10} {:>10}",
            f(v("p50")),
            f(v("p99")),
            f(v("p999")),
            f(v("max")),
            f(v("count"))
        );
    }
    for n in &floor.notes {
        println!("note: {n}");
    }
    if let Some(path) = a.out {
        let json =
            serde_json::json!({"environment": env, "floor": esail_bench::report::nest(&values)});
        esail_bench::files::write_atomic(
            &path,
            serde_json::to_string_pretty(&json).unwrap_or_default(),
        )
        .map_err(Failure::Run)?;
        println!("written: {}", path.display());
    }
    Ok(0)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let result = match cli.command {
        Command::Run(args) => run::run(args),
        Command::Replay(args) => replay::replay(args),
        Command::Recover(args) => recover::recover(args),
        Command::Diff(args) => diff::diff(args),
        Command::Check { scenarios } => Ok(check(&scenarios)),
        Command::Calibrate(args) => calibrate_command(args),
        Command::Validate(args) => validate::validate(args),
        Command::Sweep(args) => sweep::sweep(args),
        Command::CpuHog { cpu } => cpu_hog::run_hog(cpu),
        Command::Margin(args) => margin::margin(args),
        Command::Budget(args) => budget::budget(args),
        Command::Traj(args) => traj::traj(args),
        Command::RawRelay(args) => Ok(raw_floor::relay(args)),
    };
    let code = match result {
        Ok(code) => code,
        Err(Failure::Config(e)) => {
            eprintln!("error: {e:#}");
            i32::from(esail_bus::exit::BAD_INPUT)
        }
        Err(Failure::Run(e)) => {
            eprintln!("error: {e:#}");
            i32::from(esail_bus::exit::FAILED)
        }
    };
    ExitCode::from(code as u8)
}
