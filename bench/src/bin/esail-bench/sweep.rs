//! `esail-bench sweep`: run a scenario over a grid (or Monte Carlo samples) of key values,
//! each point a full `esail-bench run` in its own folder, and gather the table (docs/sweeps.md).

use crate::Failure;
use anyhow::Context;
use esail_bench::plots::sweep::{SweptAxis, metric_against_key, pass_fail_map};
use esail_bench::sweep::keys::point_files;
use esail_bench::sweep::{
    Plan, Setting, Status, SweepError, Table, check_keys, collect, finished_report, read_base,
};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Arguments of `esail-bench sweep`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:\n  \
    esail-bench sweep configs/scenarios/quickstart.toml --set duration-s=20 \\\n      \
    --set controller.spin-rate-rad-s=0.004,0.0041 --set actuation-delay-ticks=0,1,2\n  \
    esail-bench sweep S.toml --set 'controller.law-config.smc.k2=[1,1,1],[2,2,2]' --metric control.sail_angle_error_deg\n  \
    esail-bench sweep S.toml --samples 32 --seed 7 --set sail.propulsion.voltage-v=normal:20e3:1e3\n  \
    esail-bench sweep S.toml --set event[0].at-s=50,100 --out out/sw --point 1   # one point (array job)\n  \
    esail-bench sweep --collect out/sw                                         # gather the points\n\n\
    KEY is any scenario key by its dotted path; `sail.<key>` and `controller.law-config.<key>`\n\
    reach into the files the scenario names. Values are TOML values (a bare word is a string);\n\
    V1,V2,... is a grid axis (the product of all axes is swept); uniform:A:B, normal:M:S and\n\
    choice:a,b,c are drawn --samples times per grid point from --seed.\n\n\
    Writes DIR/sweep-plan.json, DIR/point-NNNN/ (scenario.toml, report.json, run.log,\n\
    point.json...), DIR/sweep.csv, DIR/sweep.json, DIR/plots/*.svg. Run again with the same\n\
    arguments to resume: points with a finished report are skipped.\n\n\
    Exit status: 0 every point passes, 1 one fails, is invalid, crashed or is missing, 2 bad\n\
    arguments (an unknown KEY names the key and what exists there).")]
pub struct SweepArgs {
    /// The base scenario file, or the directory of a plan written before (its
    /// sweep-plan.json: the points are taken from it, with no --set).
    #[arg(required_unless_present = "collect", value_name = "SCENARIO|DIR")]
    scenario: Option<PathBuf>,
    /// KEY=V1,V2,... | KEY=uniform:A:B | KEY=normal:M:S | KEY=choice:a,b,c (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUES")]
    set: Vec<String>,
    /// Monte Carlo draws per grid point (needed by the distributions).
    #[arg(long)]
    samples: Option<u32>,
    /// Seed of the Monte Carlo draws.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// A report key (docs/report.md) to put in the table and plot against each swept key
    /// (repeatable).
    #[arg(long = "metric", value_name = "KEY")]
    metric: Vec<String>,
    /// Runs in parallel (default: the available CPUs when every point is lockstep, 1 when any
    /// point is realtime: parallel realtime runs spoil each other's timing).
    #[arg(long)]
    jobs: Option<usize>,
    /// Output directory (default out/sweep-<scenario name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Run point K of the plan only (0-based); gather later with --collect. Without K, the
    /// index of an array job: $SLURM_ARRAY_TASK_ID, else $JOB_COMPLETION_INDEX (Kubernetes).
    #[arg(long, value_name = "K", num_args = 0..=1, conflicts_with = "collect")]
    point: Option<Option<usize>>,
    /// Write the plan (sweep-plan.json) and print the number of points; run nothing.
    #[arg(long, conflicts_with_all = ["collect", "point"])]
    plan_only: bool,
    /// Gather the finished points of DIR (from its sweep-plan.json) into sweep.csv, sweep.json
    /// and plots, and print the table.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["scenario", "set"])]
    collect: Option<PathBuf>,
}

const PLAN_FILE: &str = "sweep-plan.json";

fn config(e: SweepError) -> Failure {
    Failure::Config(e.into())
}

/// Run the sweep; the exit code.
pub fn sweep(a: SweepArgs) -> Result<i32, Failure> {
    let started = Instant::now();
    if let Some(dir) = &a.collect {
        let plan = read_plan(dir)?;
        return finish(&plan, dir, None, started);
    }
    let given = a
        .scenario
        .clone()
        .expect("clap requires it without --collect");
    let (plan, out) = if given.is_dir() {
        if !a.set.is_empty() || a.samples.is_some() {
            return Err(Failure::Config(anyhow::anyhow!(
                "{} is a plan directory: its points are in {PLAN_FILE}; --set and --samples \
                 belong to the command that wrote it",
                given.display()
            )));
        }
        (read_plan(&given)?, given.clone())
    } else {
        let scenario = std::path::absolute(&given).unwrap_or(given);
        let settings = a
            .set
            .iter()
            .map(|s| Setting::parse(s))
            .collect::<Result<Vec<_>, _>>()
            .map_err(config)?;
        let plan = Plan::build(
            scenario.clone(),
            settings,
            a.metric.clone(),
            a.samples,
            a.seed,
        )
        .map_err(config)?;
        let out = a.out.clone().unwrap_or_else(|| {
            let stem = scenario
                .file_stem()
                .map_or("scenario".into(), |s| s.to_string_lossy().into_owned());
            PathBuf::from("out").join(format!("sweep-{stem}"))
        });
        (plan, out)
    };
    let base = read_base(&plan.scenario).map_err(config)?;
    std::fs::create_dir_all(&out)
        .with_context(|| format!("creating {}", out.display()))
        .map_err(Failure::Config)?;
    check_keys(&plan, &base, &out.join(".probe")).map_err(config)?;
    write_plan(&plan, &out).map_err(config)?;
    let realtime = plan.points.iter().any(|p| {
        let set: Vec<_> = plan.keys().into_iter().zip(&p.values).collect();
        point_files(&base, &plan.scenario, &set).is_ok_and(|f| f.realtime)
    });
    if a.plan_only {
        println!(
            "{} points ({}), plan in {}",
            plan.points.len(),
            if realtime { "realtime" } else { "lockstep" },
            out.join(PLAN_FILE).display()
        );
        return Ok(0);
    }
    let exe = std::env::current_exe().map_err(|e| Failure::Config(e.into()))?;
    esail_bus::runtime::install_termination_handler();
    if let Some(k) = a.point {
        let k = match k {
            Some(k) => k,
            None => array_index().map_err(Failure::Config)?,
        };
        if k >= plan.points.len() {
            return Err(Failure::Config(anyhow::anyhow!(
                "--point {k}: the plan has {} points (0..={})",
                plan.points.len(),
                plan.points.len().saturating_sub(1)
            )));
        }
        let (status, _) = run_point(&exe, &plan, &base, &out, k).map_err(Failure::Run)?;
        println!("point {k}: {}", status.as_str());
        return Ok(if status == Status::Pass { 0 } else { 1 });
    }
    let jobs = a
        .jobs
        .unwrap_or_else(|| {
            if realtime {
                1
            } else {
                std::thread::available_parallelism().map_or(1, |n| n.get())
            }
        })
        .clamp(1, plan.points.len().max(1));
    eprintln!(
        "esail-bench sweep: {} points, {jobs} at a time{}, into {}",
        plan.points.len(),
        if a.jobs.is_none() && realtime {
            " (realtime points run one at a time)"
        } else {
            ""
        },
        out.display()
    );
    let stats = run_all(&exe, &plan, &base, &out, jobs).map_err(Failure::Run)?;
    finish(&plan, &out, Some((stats, jobs)), started)
}

/// The plan of the sweep directory `dir`.
fn read_plan(dir: &Path) -> Result<Plan, Failure> {
    let file = dir.join(PLAN_FILE);
    let text = std::fs::read_to_string(&file)
        .with_context(|| format!("{}: no sweep plan", file.display()))
        .map_err(Failure::Config)?;
    serde_json::from_str(&text)
        .with_context(|| format!("{}", file.display()))
        .map_err(Failure::Config)
}

/// The point index of an array job: `$SLURM_ARRAY_TASK_ID` (Slurm), else
/// `$JOB_COMPLETION_INDEX` (a Kubernetes Indexed Job).
fn array_index() -> anyhow::Result<usize> {
    for var in ["SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"] {
        if let Ok(v) = std::env::var(var) {
            return v
                .trim()
                .parse()
                .with_context(|| format!("--point: ${var} = {v:?} is not a point index"));
        }
    }
    anyhow::bail!(
        "--point without K reads the array job's index from $SLURM_ARRAY_TASK_ID or \
         $JOB_COMPLETION_INDEX, and neither is set"
    )
}

/// Write `sweep-plan.json`, or check that the one there has the same points (resume; other
/// `--metric` keys only rewrite it).
fn write_plan(plan: &Plan, out: &Path) -> Result<(), SweepError> {
    let file = out.join(PLAN_FILE);
    if let Ok(text) = std::fs::read_to_string(&file) {
        match serde_json::from_str::<Plan>(&text) {
            Ok(old) if old == *plan => return Ok(()),
            Ok(old)
                if Plan {
                    metrics: plan.metrics.clone(),
                    ..old.clone()
                } == *plan => {}
            _ => return Err(SweepError::OtherPlan { file }),
        }
    }
    // Array jobs start together: write beside and rename, so no reader sees half a plan.
    let tmp = out.join(format!(".{PLAN_FILE}.{}", std::process::id()));
    let text = serde_json::to_string_pretty(plan).expect("JSON");
    std::fs::write(&tmp, text).map_err(|source| SweepError::Write {
        file: tmp.clone(),
        source,
    })?;
    std::fs::rename(&tmp, &file).map_err(|source| SweepError::Write { file, source })
}

/// What the runs of this invocation took.
#[derive(Debug, Default, Clone, Copy)]
struct RunStats {
    ran: usize,
    skipped: usize,
    runs_wall_s: f64,
}

fn run_all(
    exe: &Path,
    plan: &Plan,
    base: &toml::Table,
    out: &Path,
    jobs: usize,
) -> anyhow::Result<RunStats> {
    let bar = if std::io::stderr().is_terminal() {
        let bar = ProgressBar::new(plan.points.len() as u64);
        bar.set_style(
            ProgressStyle::with_template("{bar:30} {pos}/{len} points  {elapsed} ETA {eta}  {msg}")
                .expect("valid template"),
        );
        bar
    } else {
        ProgressBar::hidden()
    };
    let next = AtomicUsize::new(0);
    let stats = Mutex::new(RunStats::default());
    let first_error: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| {
                loop {
                    if esail_bus::runtime::termination_requested() {
                        return;
                    }
                    let k = next.fetch_add(1, Ordering::SeqCst);
                    if k >= plan.points.len() {
                        return;
                    }
                    match run_point(exe, plan, base, out, k) {
                        Ok((status, wall)) => {
                            let mut st = stats.lock().expect("not poisoned");
                            match wall {
                                Some(w) => {
                                    st.ran += 1;
                                    st.runs_wall_s += w;
                                }
                                None => st.skipped += 1,
                            }
                            let line = format!(
                                "point {k}: {}{}",
                                status.as_str(),
                                if wall.is_none() && status != Status::Invalid {
                                    " (finished before, skipped)"
                                } else {
                                    ""
                                }
                            );
                            if bar.is_hidden() {
                                eprintln!("esail-bench sweep: {line}");
                            } else {
                                bar.set_message(line);
                            }
                        }
                        Err(e) => {
                            first_error.lock().expect("not poisoned").get_or_insert(e);
                            return;
                        }
                    }
                    bar.inc(1);
                }
            });
        }
    });
    bar.finish_and_clear();
    if let Some(e) = first_error.into_inner().expect("not poisoned") {
        return Err(e);
    }
    Ok(stats.into_inner().expect("not poisoned"))
}

/// Run point `k` unless it has a finished report; its status and the wall time of its run
/// (`None`: not run now).
fn run_point(
    exe: &Path,
    plan: &Plan,
    base: &toml::Table,
    out: &Path,
    k: usize,
) -> anyhow::Result<(Status, Option<f64>)> {
    let dir = out.join(Plan::folder(k));
    if let Some(report) = finished_report(&dir) {
        let status = if report["run"]["verdict"] == "pass" {
            Status::Pass
        } else {
            Status::Fail
        };
        return Ok((status, None));
    }
    let point = &plan.points[k];
    let set: Vec<_> = plan.keys().into_iter().zip(&point.values).collect();
    let files = point_files(base, &plan.scenario, &set)?;
    let prefix = format!("sw{:x}p{k}", std::process::id());
    let outcome = crate::point::run(exe, &files, &dir, &prefix, k)?;
    Ok((outcome.status, outcome.wall_s))
}

/// Collect, write sweep.csv / sweep.json / plots, print the table; the exit code.
fn finish(
    plan: &Plan,
    dir: &Path,
    run: Option<(RunStats, usize)>,
    started: Instant,
) -> Result<i32, Failure> {
    let table = collect(plan, dir);
    let plots = dir.join("plots");
    std::fs::create_dir_all(&plots)
        .with_context(|| format!("creating {}", plots.display()))
        .map_err(Failure::Run)?;
    write_plots(&table, &plots).map_err(Failure::Run)?;
    print!("{}", table.text());
    let missing: Vec<String> = table
        .rows
        .iter()
        .filter(|r| matches!(r.status, Status::Missing | Status::Interrupted))
        .map(|r| r.index.to_string())
        .collect();
    if !missing.is_empty() {
        println!(
            "missing points: {} (run each with --point K, or the array job again; then --collect)",
            missing.join(", ")
        );
    }
    let wall_s = started.elapsed().as_secs_f64();
    let extra = match run {
        Some((st, jobs)) => {
            let overhead = wall_s - st.runs_wall_s / jobs as f64;
            println!(
                "sweep: {} points ({} run now, {} skipped) in {wall_s:.1} s with --jobs {jobs}; \
                 the runs took {:.1} s of wall time in sum{}",
                table.rows.len(),
                st.ran,
                st.skipped,
                st.runs_wall_s,
                if jobs == 1 && st.ran > 0 {
                    format!(
                        "; overhead {overhead:.2} s = {:.1} % of the runs",
                        100.0 * overhead / st.runs_wall_s
                    )
                } else {
                    String::new()
                }
            );
            serde_json::json!({"scenario": plan.scenario, "timing": {
                "wall_s": wall_s, "jobs": jobs, "ran": st.ran, "skipped": st.skipped,
                "runs_wall_s_sum": st.runs_wall_s,
            }})
        }
        None => serde_json::json!({"scenario": plan.scenario}),
    };
    table
        .write(dir, extra)
        .map_err(|e| Failure::Run(e.into()))?;
    println!("  output   {}", dir.display());
    Ok(if table.all_pass() { 0 } else { 1 })
}

fn write_plots(table: &Table, plots: &Path) -> anyhow::Result<()> {
    let passed: Vec<bool> = table
        .rows
        .iter()
        .map(|r| r.status == Status::Pass)
        .collect();
    let axes: Vec<SweptAxis> = table
        .keys
        .iter()
        .enumerate()
        .map(|(i, k)| {
            let values: Vec<toml::Value> = table.rows.iter().map(|r| r.values[i].clone()).collect();
            SweptAxis::of(k, &values)
        })
        // A key held at one value has nothing to plot against.
        .filter(|a| a.positions.iter().any(|p| *p != a.positions[0]))
        .collect();
    for (m, metric) in table.metrics.iter().enumerate() {
        let values: Vec<Option<f64>> = table.rows.iter().map(|r| r.metrics[m]).collect();
        for axis in &axes {
            let svg = metric_against_key(axis, metric, &values, &passed)?;
            let name = format!(
                "{}-vs-{}.svg",
                crate::point::file_name(metric),
                crate::point::file_name(&axis.key)
            );
            std::fs::write(plots.join(name), svg)?;
        }
    }
    if let [x, y, ..] = axes.as_slice() {
        let svg = pass_fail_map(x, y, &passed)?;
        let name = format!(
            "pass-fail-{}-{}.svg",
            crate::point::file_name(&x.key),
            crate::point::file_name(&y.key)
        );
        std::fs::write(plots.join(name), svg)?;
    }
    Ok(())
}
