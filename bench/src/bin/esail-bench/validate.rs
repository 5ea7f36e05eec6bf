//! `esail-bench validate`: run the shipped scenarios (each in its own `esail-bench run`
//! process) and print a table of verdicts. Lockstep scenarios run `--jobs` at a time: their
//! verdicts cannot depend on the machine's load, and a lockstep run keeps about one core busy
//! (its processes take turns). Realtime scenarios run afterwards, one at a time, with nothing
//! else of ours running, because their timing is what they measure.

use crate::Failure;
use esail_bench::scenario::{Scenario, ScenarioClass, TimingMode};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Arguments of `esail-bench validate`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:\n  \
    esail-bench validate                       # the fast (CI) scenarios\n  \
    esail-bench validate --long                # the long (study validation) ones too\n  \
    esail-bench validate --long --filter coning --out out/validation\n  \
    esail-bench validate --jobs 1              # one scenario at a time, output on the terminal\n\n\
    With --jobs above 1 each run's output goes to OUT/<scenario>/run.log.\n\
    Exit status 0 when every scenario run passes, 1 otherwise, 2 for a bad directory,\n\
    130 when interrupted.")]
pub struct ValidateArgs {
    /// Directory of scenarios.
    #[arg(long, default_value = "configs/scenarios")]
    dir: PathBuf,
    /// Only scenarios whose file name contains this.
    #[arg(long)]
    filter: Option<String>,
    /// Also run the scenarios of class `long`.
    #[arg(long)]
    long: bool,
    /// Only the scenarios of class `long`.
    #[arg(long, conflicts_with = "long")]
    only_long: bool,
    /// Output directory (one subdirectory per scenario).
    #[arg(long, default_value = "out/validate")]
    out: PathBuf,
    /// Lockstep scenarios run at once [default: the number of CPUs]. Realtime scenarios
    /// always run alone.
    #[arg(long, short = 'j', value_parser = clap::value_parser!(u32).range(1..=64))]
    jobs: Option<u32>,
}

/// One scenario to run, or one that could not be loaded.
struct Entry {
    file: PathBuf,
    name: String,
    mode: TimingMode,
}

/// One row of the verdict table.
struct Row {
    name: String,
    verdict: &'static str,
    wall_s: f64,
    failed: String,
}

/// Run them; exit 0 when all pass.
pub fn validate(a: ValidateArgs) -> Result<i32, Failure> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(&a.dir)
        .map_err(|e| Failure::Config(anyhow::anyhow!("{}: {e}", a.dir.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .filter(|p| {
            a.filter.as_ref().is_none_or(|f| {
                p.file_name()
                    .is_some_and(|n| n.to_string_lossy().contains(f.as_str()))
            })
        })
        .collect();
    files.sort();
    let mut rows: Vec<(usize, Row)> = Vec::new();
    let mut entries = Vec::new();
    for (index, file) in files.into_iter().enumerate() {
        match Scenario::load(&file) {
            Ok(s) => {
                let wanted = match s.class {
                    ScenarioClass::Fast => !a.only_long,
                    ScenarioClass::Long => a.long || a.only_long,
                };
                if wanted {
                    entries.push((
                        index,
                        Entry {
                            file,
                            name: s.name,
                            mode: s.mode,
                        },
                    ));
                }
            }
            Err(e) => rows.push((
                index,
                Row {
                    name: file.display().to_string(),
                    verdict: "INVALID",
                    wall_s: 0.0,
                    failed: e.to_string(),
                },
            )),
        }
    }
    let exe = std::env::current_exe().map_err(|e| Failure::Config(e.into()))?;
    let jobs = a
        .jobs
        .map(|j| j as usize)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let (lockstep, realtime): (Vec<_>, Vec<_>) = entries
        .into_iter()
        .partition(|(_, e)| e.mode == TimingMode::Lockstep);
    let interrupted = AtomicBool::new(false);
    let finished = Mutex::new(Vec::new());
    let run_one = |index: usize, entry: &Entry, to_log: bool| -> Result<(), Failure> {
        if interrupted.load(Ordering::SeqCst) {
            return Ok(());
        }
        eprintln!("esail-bench validate: {} ({:?})", entry.name, entry.mode);
        let row = run_scenario(&exe, entry, &a.out, to_log)?;
        if row.verdict == "INTERRUPTED" {
            interrupted.store(true, Ordering::SeqCst);
        }
        finished.lock().unwrap().push((index, row));
        Ok(())
    };
    // Lockstep first, `jobs` at a time, each worker taking the next scenario in file order.
    let next = AtomicUsize::new(0);
    let to_log = jobs > 1 && lockstep.len() > 1;
    std::thread::scope(|scope| -> Result<(), Failure> {
        let workers: Vec<_> = (0..jobs.min(lockstep.len()))
            .map(|_| {
                scope.spawn(|| -> Result<(), Failure> {
                    while let Some((index, entry)) =
                        lockstep.get(next.fetch_add(1, Ordering::SeqCst))
                    {
                        run_one(*index, entry, to_log)?;
                    }
                    Ok(())
                })
            })
            .collect();
        for w in workers {
            w.join().expect("a validate worker panicked")?;
        }
        Ok(())
    })?;
    for (index, entry) in &realtime {
        run_one(*index, entry, false)?;
    }
    rows.extend(finished.into_inner().unwrap());
    rows.sort_by_key(|(index, _)| *index);
    println!(
        "{:<36} {:<8} {:>9}  failed assertions",
        "scenario", "verdict", "wall s"
    );
    for (_, r) in &rows {
        println!(
            "{:<36} {:<8} {:>9.1}  {}",
            r.name, r.verdict, r.wall_s, r.failed
        );
    }
    Ok(if interrupted.into_inner() {
        i32::from(esail_bus::exit::INTERRUPTED)
    } else if rows.iter().all(|(_, r)| r.verdict == "PASS") {
        0
    } else {
        1
    })
}

/// Run one scenario in a child `esail-bench run` and read its verdict and failed assertions.
/// With `to_log` the child's output goes to `OUT/<scenario>/run.log` instead of the terminal.
fn run_scenario(exe: &Path, entry: &Entry, out: &Path, to_log: bool) -> Result<Row, Failure> {
    let out = out.join(&entry.name);
    let log = if to_log {
        std::fs::create_dir_all(&out)
            .map_err(|e| Failure::Run(anyhow::anyhow!("{}: {e}", out.display())))?;
        let path = out.join("run.log");
        Some(
            std::fs::File::create(&path)
                .map_err(|e| Failure::Run(anyhow::anyhow!("{}: {e}", path.display())))?,
        )
    } else {
        None
    };
    let ended = crate::child_run::run(exe, &entry.file, &out, None, log)
        .map_err(|e| Failure::Run(e.into()))?;
    let verdict = match ended.status.code() {
        Some(0) => "PASS",
        Some(1) => "FAIL",
        Some(2) => "CONFIG",
        Some(130) => "INTERRUPTED",
        _ => "CRASH",
    };
    let mut failed: Vec<String> = std::fs::read_to_string(out.join("report.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|r| r["assertions"].as_array().cloned())
        .unwrap_or_default()
        .iter()
        .filter(|a| a["passed"] == false)
        .map(|a| format!("{}={}", a["metric"].as_str().unwrap_or("?"), a["value"]))
        .collect();
    if to_log && verdict != "PASS" {
        failed.push(format!("(log: {})", out.join("run.log").display()));
    }
    Ok(Row {
        name: entry.name.clone(),
        verdict,
        wall_s: ended.wall_s,
        failed: failed.join(", "),
    })
}
