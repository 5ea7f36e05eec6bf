//! esail-plant: the E-sail plant process. `run` puts the model on the bus (lockstep or
//! realtime); `simulate` is a batch simulation without IPC; `validate` is the long validation
//! of the model against physics.md 3.3. Exit codes: `esail_bus::exit` (0 success, 1 failed,
//! 2 bad input, 130 interrupted).

mod run;
mod simulate;
mod validate;

use clap::{Parser, Subcommand};
use esail_bus::exit::BadInputExt;

/// The E-sail NPFEM plant of esail-bench.
#[derive(Debug, Parser)]
#[command(
    version,
    about,
    after_help = "Environment:\n  ESAIL_PLANT_SIMD=auto|portable|sse2|avx2|avx2-fma  the SIMD lanes of the \
                  NPFEM kernels (default auto: avx2 where the CPU has it, else sse2). Every path \
                  but avx2-fma computes the same bits on every machine; avx2-fma (fused \
                  multiply-adds, faster) does not, so a run made with it replays identically only \
                  with it."
)]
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
    // A bad ESAIL_PLANT_SIMD is bad input of every subcommand, found before any work.
    let simd = esail_plant::SimdPath::from_env().bad_input();
    let result = simd.and_then(|_| match cli.command {
        Command::Run(args) => run::run(args),
        Command::Simulate(args) => simulate::simulate(args),
        Command::Validate(args) => validate::validate(args).and_then(|passed| {
            anyhow::ensure!(passed, "the validation failed (the checks above)");
            Ok(())
        }),
    });
    esail_bus::exit::finish("esail-plant", result)
}
