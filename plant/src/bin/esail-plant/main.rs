//! esail-plant: the E-sail plant process. `run` puts the model on the bus (lockstep or
//! realtime).

mod run;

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
}

fn main() -> std::process::ExitCode {
    esail_bus::runtime::install_termination_handler();
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => run::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("esail-plant: error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
