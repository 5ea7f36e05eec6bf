//! esail-plant: the E-sail plant process. `run` puts the model on the bus (lockstep or
//! realtime); `simulate` is a batch simulation without IPC; `validate` is the long validation
//! of the model against physics.md 3.3. Exit codes: `esail_bus::exit` (0 success, 1 failed,
//! 2 bad input, 130 interrupted).

mod run;
mod simulate;
mod validate;

use clap::{Parser, Subcommand};

/// The E-sail NPFEM plant of esail-bench.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run the plant on the bus with the estimator and controller processes.
    Run(run::RunArgs),
    /// Batch simulation without IPC: timeseries.csv and summary.json in an output folder.
    Simulate(simulate::SimulateArgs),
    /// Long validation of the model against the analytic results of physics.md 3.3.
    Validate(validate::ValidateArgs),
}

fn main() -> std::process::ExitCode {
    esail_bus::runtime::install_termination_handler();
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => run::run(args),
        Command::Simulate(args) => simulate::simulate(args),
        Command::Validate(args) => validate::validate(args).and_then(|passed| {
            anyhow::ensure!(passed, "the validation failed (the checks above)");
            Ok(())
        }),
    };
    esail_bus::exit::finish("esail-plant", result)
}
