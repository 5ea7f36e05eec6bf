//! `esail-bench replay RUN.mcap`: run the three processes again in lockstep with the record's
//! applied-command schedule forced and the inputs each process answered, then compare every
//! state, estimate and command with the record (docs/replay.md). With a changed controller
//! (`--law-config`, `--law`, `--controller`) the same schedule applies the new controller's
//! answer to each state at the tick the recorded answer to it applied; the run is judged by
//! the scenario's assertions and compared with the original by `diff`.

use crate::run::{ReplayInputs, RunArgs, drive};
use crate::{Failure, children::binary_dir};
use anyhow::Context;
use clap::Args;
use esail_bench::replay::{ReceiverFaults, ReplayPlan, RunRecord, divergences, first_divergence};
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
    and logs into the output directory, the record's inputs into DIR/replay-input/.\n\n\
    Against a changed controller (the recorded timing, a new law):\n  \
    esail-bench replay out/night/run.mcap --law-config my-gains.toml\n  \
    esail-bench replay out/night/run.mcap --law smc --law-config smc.toml\n  \
    esail-bench replay out/night/run.mcap --controller ./my_controller --controller-arg=--fast\n\
    Each state's command is the new controller's answer, applied at the tick the recorded\n\
    answer was (or the safe input where the record has it). Exit status: the replay's verdict\n\
    by the scenario's assertions (0 pass, 1 fail), 2 bad input; the diff against the original\n\
    is printed and written to DIR/diff.json.")]
pub struct ReplayArgs {
    /// The record (run.mcap of a run, or a run folder holding one).
    pub record: PathBuf,
    /// Output directory (default: replay-<unix time> beside the record).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// A changed law configuration for the controller (a law-config TOML file, docs/scenarios.md
    /// `[controller] law-config`) instead of the recorded one.
    #[arg(long, conflicts_with = "controller")]
    pub law_config: Option<PathBuf>,
    /// Another shipped law (`esail_controllers::LAW_NAMES`) instead of the recorded one; the
    /// recorded law config goes with it unless --law-config is given.
    #[arg(long, conflicts_with = "controller")]
    pub law: Option<String>,
    /// A controller of your own instead (a program that speaks the bus contract,
    /// docs/your-controller.md), started as a scenario's `[controller] command`: a name on
    /// PATH or a path from the current directory.
    #[arg(long)]
    pub controller: Option<PathBuf>,
    /// An argument of --controller (repeat for more, in order); one naming an existing file
    /// is made absolute, as the program runs in DIR/replay-input/.
    #[arg(long, requires = "controller", allow_hyphen_values = true)]
    pub controller_arg: Vec<String>,
}

/// The controller a replay runs instead of the recorded one (`None` in a bit-for-bit replay).
#[derive(Debug, Clone, PartialEq)]
enum ChangedController {
    /// The shipped controller with another law and/or law config (absolute path).
    Law {
        law: Option<String>,
        law_config: Option<PathBuf>,
    },
    /// A program of the user's: `[controller] command`.
    Command(Vec<String>),
}

impl ReplayArgs {
    fn changed_controller(&self) -> anyhow::Result<Option<ChangedController>> {
        let absolute =
            |p: &Path| std::path::absolute(p).with_context(|| format!("resolving {}", p.display()));
        if let Some(program) = &self.controller {
            let program = if program.components().count() > 1 {
                absolute(program)?.display().to_string()
            } else {
                program.display().to_string()
            };
            let mut command = vec![program];
            for arg in &self.controller_arg {
                let p = Path::new(arg);
                command.push(if p.is_relative() && p.exists() {
                    absolute(p)?.display().to_string()
                } else {
                    arg.clone()
                });
            }
            return Ok(Some(ChangedController::Command(command)));
        }
        if self.law.is_none() && self.law_config.is_none() {
            return Ok(None);
        }
        let law_config = match &self.law_config {
            None => None,
            Some(p) => {
                anyhow::ensure!(p.is_file(), "--law-config {}: no such file", p.display());
                Some(absolute(p)?)
            }
        };
        Ok(Some(ChangedController::Law {
            law: self.law.clone(),
            law_config,
        }))
    }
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
fn prepare(
    plan: &ReplayPlan,
    dir: &Path,
    changed: Option<&ChangedController>,
) -> anyhow::Result<(Scenario, ReplayInputs)> {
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
        receiver_faults: if plan.receiver_faults.realised_again() {
            ReceiverFaults::Ticks
        } else {
            ReceiverFaults::AnswerLists
        },
    };
    let mut scenario = Scenario::from_toml_str(&plan.scenario, &scenario_path)?;
    scenario.sail = SailSource::File(std::path::absolute(&sail_path)?);
    if let Some(law) = &plan.law {
        let p = std::path::absolute(write("law.toml", law)?)?;
        scenario.controller.law_config = Some(toml::Value::String(p.display().to_string()));
    }
    match changed {
        None => {}
        Some(ChangedController::Law { law, law_config }) => {
            if let Some(law) = law {
                scenario.controller.law = law.clone();
                scenario.controller.command = None;
            }
            if let Some(p) = law_config {
                scenario.controller.law_config = Some(toml::Value::String(p.display().to_string()));
            }
        }
        Some(ChangedController::Command(command)) => {
            scenario.controller.command = Some(command.clone());
            scenario.controller.law = String::new();
        }
    }
    anyhow::ensure!(
        scenario.estimator.command.is_none(),
        "the run used an estimator of its own ([estimator] command): a replay runs the \
         shipped estimator only"
    );
    anyhow::ensure!(
        scenario.controller.command.is_none()
            || matches!(changed, Some(ChangedController::Command(_))),
        "the run used a controller of its own ([controller] command): replay it against a \
         shipped law (--law) or a controller given by --controller"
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
    let original_run = crate::diff::read_run(&args.record)?;
    let original = &original_run.record;
    let plan = ReplayPlan::from_record(original)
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
    let changed = args.changed_controller().map_err(Failure::Config)?;
    let (scenario, inputs) =
        prepare(&plan, &out.join("replay-input"), changed.as_ref()).map_err(Failure::Config)?;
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
        "esail-bench: replaying {} in lockstep ({} control ticks forced{}) into {}",
        path.display(),
        plan.schedule.lines().count(),
        if changed.is_some() {
            format!(", controller {}", scenario.controller.label())
        } else {
            String::new()
        },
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
    // The replay's own record is a failure of the run if it is not readable, not bad input.
    let as_run_failure = |f: Failure| match f {
        Failure::Config(e) | Failure::Run(e) => Failure::Run(e),
    };
    if changed.is_some() {
        let replayed = crate::diff::read_run(&out).map_err(as_run_failure)?;
        let (_, table) = crate::diff::write_diff(&original_run, &replayed, None, false, &out)
            .map_err(Failure::Run)?;
        println!(
            "replay with the changed controller: assertions {}; its diff against the original \
             (A the record, B the replay):\n{table}",
            if verdict == 0 { "pass" } else { "fail" }
        );
        return Ok(verdict);
    }
    let replayed = read_record(&out.join("run.mcap")).map_err(as_run_failure)?;
    let counts: Vec<String> = esail_bench::replay::COMPARED_TOPICS
        .iter()
        .map(|t| format!("{} {}", original.topic(t).len(), t))
        .collect();
    match first_divergence(original, &replayed) {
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
            for d in divergences(original, &replayed).into_iter().flatten() {
                println!(
                    "  first on {}: control tick {}, field {}",
                    d.topic, d.tick, d.field
                );
            }
            Ok(1)
        }
    }
}
