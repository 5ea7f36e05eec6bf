//! `esail-bench replay RUN.mcap`: run the three processes again in lockstep with the record's
//! applied-command schedule forced and the inputs each process answered, then compare every
//! state, estimate and command with the record (docs/replay.md).

use crate::run::{ReplayInputs, RunArgs, drive};
use crate::{Failure, children::binary_dir};
use anyhow::Context;
use clap::Args;
use esail_bench::replay::{ReplayPlan, RunRecord, divergences, first_divergence};
use esail_bench::scenario::{SailSource, Scenario, TimingMode};
use std::path::{Path, PathBuf};

/// Arguments of `esail-bench replay`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    esail-bench replay out/quickstart-1766000000/run.mcap\n  \
    esail-bench replay out/night/run.mcap --out out/night-replay\n\n\
    The record must come from a run with record.state-every = 1 (the default) that reached its\n\
    end. Exit status: 0 every state, estimate and command is bit-identical to the record, 1 the\n\
    replay diverges (the first divergent control tick, topic, field and both values are\n\
    printed) or it failed, 2 the record cannot be replayed (older layout, decimated states,\n\
    lost messages, a restarted process) or bad arguments. Writes its own report.json, run.mcap\n\
    and logs into the output directory, the record's inputs into DIR/replay-input/.")]
pub struct ReplayArgs {
    /// The record (run.mcap of a run, or a run folder holding one).
    pub record: PathBuf,
    /// Output directory (default: replay-<unix time> beside the record).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

fn record_path(p: &Path) -> PathBuf {
    if p.is_dir() {
        p.join("run.mcap")
    } else {
        p.to_path_buf()
    }
}

/// Reads and decodes a record (exit 2 on failure).
pub fn read_record(path: &Path) -> Result<RunRecord, Failure> {
    let bytes = std::fs::read(path)
        .with_context(|| format!("reading {}", path.display()))
        .map_err(Failure::Config)?;
    RunRecord::parse(&bytes)
        .with_context(|| path.display().to_string())
        .map_err(Failure::Config)
}

/// Writes the plan's files into `dir`; the scenario to run, with its sail and law files the
/// written ones, in lockstep, without calibration, without the process events (their effect
/// is in the schedule and the answer lists).
fn prepare(plan: &ReplayPlan, dir: &Path) -> anyhow::Result<(Scenario, ReplayInputs)> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let write = |name: &str, text: &str| -> anyhow::Result<PathBuf> {
        let p = dir.join(name);
        std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))?;
        Ok(p)
    };
    let list = |seqs: &[u64]| {
        let mut s = String::with_capacity(seqs.len() * 6);
        for q in seqs {
            s.push_str(&q.to_string());
            s.push('\n');
        }
        s
    };
    let scenario_path = write("scenario.toml", &plan.scenario)?;
    let sail_path = write("sail.toml", &plan.sail)?;
    let inputs = ReplayInputs {
        schedule: write("schedule.txt", &plan.schedule)?,
        estimator_answers: write("estimator.answers", &list(&plan.estimator_answers))?,
        controller_answers: write("controller.answers", &list(&plan.controller_answers))?,
    };
    let mut scenario = Scenario::from_toml_str(&plan.scenario, &scenario_path)?;
    scenario.sail = SailSource::File(std::path::absolute(&sail_path)?);
    if let Some(law) = &plan.law {
        let p = std::path::absolute(write("law.toml", law)?)?;
        scenario.controller.law_config = Some(toml::Value::String(p.display().to_string()));
    }
    anyhow::ensure!(
        scenario.estimator.command.is_none() && scenario.controller.command.is_none(),
        "the run used a process of its own ([estimator] or [controller] command): a replay \
         runs the shipped processes only"
    );
    scenario.mode = TimingMode::Lockstep;
    scenario.calibration.enabled = false;
    scenario
        .events
        .retain(|e| e.action.process_action().is_none());
    Ok((scenario, inputs))
}

/// Replay a record; the exit code.
pub fn replay(args: ReplayArgs) -> Result<i32, Failure> {
    let path = record_path(&args.record);
    let original = read_record(&path)?;
    let plan = ReplayPlan::from_record(&original)
        .with_context(|| path.display().to_string())
        .map_err(Failure::Config)?;
    let out = args.out.clone().unwrap_or_else(|| {
        let secs = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        path.parent()
            .unwrap_or(Path::new("."))
            .join(format!("replay-{secs}"))
    });
    let (scenario, inputs) = prepare(&plan, &out.join("replay-input")).map_err(Failure::Config)?;
    let facts = scenario.check().map_err(|e| Failure::Config(e.into()))?;
    let bin_dir = binary_dir().map_err(Failure::Config)?;
    let prefix = format!(
        "r{}-{:x}",
        std::process::id(),
        esail_bus::runtime::monotonic_ns() & 0xff_ffff
    );
    esail_bus::runtime::install_termination_handler();
    let run_args = RunArgs {
        scenario: scenario.file.clone(),
        out: Some(out.clone()),
        prefix: Some(prefix.clone()),
        attach: false,
        no_calibration: true,
    };
    eprintln!(
        "esail-bench: replaying {} in lockstep ({} control ticks forced) into {}",
        path.display(),
        plan.schedule.lines().count(),
        out.display()
    );
    let verdict = drive(
        &scenario,
        &facts,
        Some(&bin_dir),
        &out,
        &prefix,
        &run_args,
        std::time::Instant::now(),
        Some(&inputs),
    )
    .map_err(Failure::Run)?;
    if verdict == 130 {
        return Ok(130);
    }
    let replayed = read_record(&out.join("run.mcap")).map_err(|f| match f {
        Failure::Config(e) | Failure::Run(e) => Failure::Run(e),
    })?;
    let counts: Vec<String> = esail_bench::replay::COMPARED_TOPICS
        .iter()
        .map(|t| format!("{} {}", original.topic(t).len(), t))
        .collect();
    match first_divergence(&original, &replayed) {
        None => {
            println!(
                "replay identical: {} bit for bit (assertions of the replay: {})",
                counts.join(", "),
                if verdict == 0 { "pass" } else { "fail" }
            );
            Ok(0)
        }
        Some(first) => {
            println!("replay diverges at {first}");
            for d in divergences(&original, &replayed).into_iter().flatten() {
                println!(
                    "  first on {}: control tick {}, field {}",
                    d.topic, d.tick, d.field
                );
            }
            Ok(1)
        }
    }
}
