//! `esail-bench margin`: the largest magnitude of one fault (or value of one key) at which every
//! assertion of a scenario still holds, by bracketing and bisection over whole resolution steps
//! (esail_bench::margin), each magnitude a full run (crate::point) (docs/timing-budget.md).

use crate::Failure;
use anyhow::Context;
use esail_bench::margin::{FaultKind, FaultTarget, Search, SearchEnd, passes, toml_magnitude};
use esail_bench::plots::sweep::{SweptAxis, metric_against_key};
use esail_bench::scenario::{Scenario, TimingMode};
use esail_bench::sweep::keys::{PointFiles, point_files};
use esail_bench::sweep::{Status, error_chain, finished_report, read_base};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `esail-bench margin`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:\n  \
    esail-bench margin configs/scenarios/margin-spin-rate-reduced.toml --fault command-delay\n  \
    esail-bench margin S.toml --key actuation-delay-ticks --max 100\n  \
    esail-bench margin S.toml --fault drop --resolution 0.05\n  \
    esail-bench margin REALTIME.toml --fault jitter --max 200 --repeats 5 --pass-fraction 0.8\n\n\
    The magnitude goes 0, 1, 2, 4, ... resolution steps up to --max until a run fails, then\n\
    bisects between the last pass and the first failure down to one step. A fault applies from\n\
    t = 0 to the end of the run (an [[event]] added to the scenario); --key sets any numeric\n\
    scenario key by its dotted path (as sweep --set) to the magnitude. Lockstep runs are\n\
    deterministic, so one run per magnitude and the margin exact to one step (a control tick\n\
    for delays and jitter); realtime runs repeat --repeats times and a magnitude passes when\n\
    at least --pass-fraction of them pass. The verdict is assumed monotone in the magnitude.\n\n\
    Writes DIR/margin.json, DIR/plots/*.svg (each assertion's value against the magnitude),\n\
    and keeps the runs of the last passing and the first failing magnitude in DIR/runs/\n\
    (all runs with --keep-runs).\n\n\
    Exit status: 0 margin found (and >= --min-margin), 1 the scenario fails without the fault,\n\
    or the margin is below --min-margin, or a run crashed, 2 bad arguments or an invalid\n\
    scenario, 130 interrupted.")]
pub struct MarginArgs {
    /// The scenario file.
    pub(crate) scenario: PathBuf,
    /// The fault to grow: command-delay, estimate-delay, state-delay (ms), jitter (normal
    /// jitter std on the command stream, ms), drop (probability a command is lost),
    /// slow-compute (extra controller compute, µs).
    #[arg(long, conflicts_with = "key", required_unless_present = "key")]
    pub(crate) fault: Option<FaultKind>,
    /// Grow this numeric scenario key instead (for example actuation-delay-ticks).
    #[arg(long)]
    pub(crate) key: Option<String>,
    /// Largest magnitude tried (default: 10000 ms for delays, 5000 ms for jitter, 1 for drop,
    /// one control period for slow-compute; required with --key).
    #[arg(long)]
    pub(crate) max: Option<f64>,
    /// Step of the search (default: one control tick for lockstep delays and jitter, 0.01 for
    /// drop, 1 for an integer --key, else max/64).
    #[arg(long)]
    pub(crate) resolution: Option<f64>,
    /// Runs per magnitude (default 1 in lockstep, 3 in realtime).
    #[arg(long)]
    pub(crate) repeats: Option<usize>,
    /// Fraction of a magnitude's runs that must pass (default 1: all).
    #[arg(long, default_value_t = 1.0)]
    pub(crate) pass_fraction: f64,
    /// Exit 1 when the margin found is below this magnitude.
    #[arg(long)]
    pub(crate) min_margin: Option<f64>,
    /// Keep every run's folder, not only those of the edge.
    #[arg(long)]
    pub(crate) keep_runs: bool,
    /// Output directory (default out/margin-<scenario name>-<fault or key>).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
}

/// Everything the search needs to build a run at a magnitude.
struct Setup {
    base: toml::Table,
    scenario_file: PathBuf,
    target: FaultTarget,
    resolution: f64,
    integral: bool,
}

impl Setup {
    /// The run's files at `steps` resolution steps (0: the scenario as it is for a fault; the
    /// key set to 0 for a key).
    fn files(&self, steps: u64) -> anyhow::Result<PointFiles> {
        let magnitude = magnitude_of(steps, self.resolution);
        Ok(match &self.target {
            FaultTarget::Fault(kind) => {
                let mut doc = self.base.clone();
                if steps > 0 {
                    let events = doc
                        .entry("event")
                        .or_insert_with(|| toml::Value::Array(Vec::new()));
                    let toml::Value::Array(events) = events else {
                        anyhow::bail!("`event` of the scenario is not an array of tables");
                    };
                    events.push(toml::Value::Table(kind.event(magnitude)));
                }
                point_files(&doc, &self.scenario_file, &[])?
            }
            FaultTarget::Key(key) => {
                let value = toml_magnitude(magnitude, self.integral);
                point_files(&self.base, &self.scenario_file, &[(key, &value)])?
            }
        })
    }
}

/// One run of the search.
#[derive(Debug, Clone, serde::Serialize)]
struct RunEntry {
    magnitude: f64,
    steps: u64,
    repeat: usize,
    status: Status,
    wall_s: Option<f64>,
    dir: PathBuf,
    /// Each assertion's value, `assert[i].<metric>`.
    assertions: Vec<(String, Option<f64>, bool)>,
}

fn config(e: impl Into<anyhow::Error>) -> Failure {
    Failure::Config(e.into())
}

/// Run the search; the exit code.
pub fn margin(a: MarginArgs) -> Result<i32, Failure> {
    search(&a).map(|(code, _)| code)
}

/// Run the search, print its table and write margin.json; the exit code and margin.json.
pub fn search(a: &MarginArgs) -> Result<(i32, Value), Failure> {
    let started = Instant::now();
    let scenario_file = std::path::absolute(&a.scenario).unwrap_or(a.scenario.clone());
    let scenario = Scenario::load(&scenario_file).map_err(config)?;
    scenario.check().map_err(config)?;
    let base = read_base(&scenario_file).map_err(config)?;
    let lockstep = scenario.mode == TimingMode::Lockstep;
    let target = match (&a.fault, &a.key) {
        (Some(kind), _) => FaultTarget::Fault(*kind),
        (None, Some(key)) => FaultTarget::Key(key.clone()),
        (None, None) => unreachable!("clap requires one"),
    };
    let max = match (&target, a.max) {
        (_, Some(m)) => m,
        (FaultTarget::Fault(kind), None) => kind.default_max(scenario.control_hz),
        (FaultTarget::Key(key), None) => {
            return Err(config(anyhow::anyhow!(
                "--key {key} needs --max (the largest value to try)"
            )));
        }
    };
    let integral_key =
        matches!(&target, FaultTarget::Key(_)) && a.resolution.is_none_or(|r| r.fract() == 0.0);
    let resolution = match (&target, a.resolution) {
        (_, Some(r)) => r,
        (FaultTarget::Fault(kind), None) => {
            kind.default_resolution(lockstep, scenario.control_hz, max)
        }
        (FaultTarget::Key(_), None) if max.fract() == 0.0 => 1.0,
        (FaultTarget::Key(_), None) => max / 64.0,
    };
    if !(max.is_finite() && max > 0.0) {
        return Err(config(anyhow::anyhow!(
            "--max {max}: must be finite and > 0"
        )));
    }
    if !(resolution.is_finite() && resolution > 0.0 && resolution <= max) {
        return Err(config(anyhow::anyhow!(
            "--resolution {resolution}: must be > 0 and at most --max ({max})"
        )));
    }
    let max_steps = (max / resolution + 1e-9).floor() as u64;
    if max_steps > 1_000_000 {
        return Err(config(anyhow::anyhow!(
            "--max / --resolution = {max_steps} steps: at most 1000000"
        )));
    }
    if !(a.pass_fraction > 0.0 && a.pass_fraction <= 1.0) {
        return Err(config(anyhow::anyhow!(
            "--pass-fraction {}: must be in (0, 1]",
            a.pass_fraction
        )));
    }
    let repeats = a.repeats.unwrap_or(if lockstep { 1 } else { 3 });
    if repeats == 0 {
        return Err(config(anyhow::anyhow!("--repeats 0: at least one run")));
    }
    let setup = Setup {
        base,
        scenario_file: scenario_file.clone(),
        target: target.clone(),
        resolution,
        integral: integral_key,
    };
    let label = target.label();
    let out = a.out.clone().unwrap_or_else(|| {
        PathBuf::from("out").join(format!(
            "margin-{}-{}",
            scenario.name,
            crate::point::file_name(&label)
        ))
    });
    let runs_dir = out.join("runs");
    std::fs::create_dir_all(&runs_dir)
        .with_context(|| format!("creating {}", runs_dir.display()))
        .map_err(config)?;
    // The fault or key at one step must make a valid scenario: an unknown key or a fault the
    // scenario cannot take is a usage error before anything runs.
    let probe = setup.files(1).map_err(config)?;
    let probe_dir = out.join(".probe");
    let checked = esail_bench::sweep::write_and_check(&probe, &probe_dir);
    let _ = std::fs::remove_dir_all(&probe_dir);
    if let Err(e) = checked {
        return Err(config(anyhow::anyhow!(
            "{label} = {}: {}",
            with_unit(resolution, &target),
            error_chain(&e)
        )));
    }

    let exe = std::env::current_exe().map_err(config)?;
    esail_bus::runtime::install_termination_handler();
    eprintln!(
        "esail-bench margin: {label} from 0 to {} in steps of {}, {repeats} run(s) per \
         magnitude, {} mode, into {}",
        with_unit(max, &target),
        with_unit(resolution, &target),
        scenario.mode.as_str(),
        out.display()
    );
    let mut search = Search::new(max_steps);
    let mut runs: Vec<RunEntry> = Vec::new();
    while let Some(steps) = search.next() {
        let magnitude = magnitude_of(steps, resolution);
        let files = setup.files(steps).map_err(Failure::Run)?;
        let mut passed = 0;
        for repeat in 0..repeats {
            let dir = runs_dir.join(run_folder(magnitude, repeat, repeats));
            let prefix = format!("mg{:x}s{steps}r{repeat}", std::process::id());
            let outcome =
                crate::point::run(&exe, &files, &dir, &prefix, runs.len()).map_err(Failure::Run)?;
            match outcome.status {
                Status::Interrupted => {
                    eprintln!("esail-bench margin: interrupted");
                    return Ok((130, Value::Null));
                }
                Status::Invalid => {
                    let record = dir.join("point.json");
                    let why = std::fs::read_to_string(&record)
                        .ok()
                        .and_then(|t| serde_json::from_str::<Value>(&t).ok())
                        .and_then(|v| v["error"].as_str().map(str::to_string))
                        .unwrap_or_else(|| format!("see {}", record.display()));
                    return Err(config(anyhow::anyhow!(
                        "{label} = {}: the scenario is invalid: {why}",
                        with_unit(magnitude, &target)
                    )));
                }
                _ => {}
            }
            passed += usize::from(outcome.status == Status::Pass);
            let assertions = finished_report(&dir)
                .and_then(|r| r["assertions"].as_array().cloned())
                .unwrap_or_default()
                .iter()
                .enumerate()
                .map(|(i, a)| {
                    (
                        format!("assert[{i}].{}", a["metric"].as_str().unwrap_or("?")),
                        a["value"].as_f64(),
                        a["passed"] == true,
                    )
                })
                .collect();
            eprintln!(
                "esail-bench margin: {label} = {}: {}{}",
                with_unit(magnitude, &target),
                outcome.status.as_str(),
                if repeats > 1 {
                    format!(" (run {} of {repeats})", repeat + 1)
                } else {
                    String::new()
                }
            );
            runs.push(RunEntry {
                magnitude,
                steps,
                repeat,
                status: outcome.status,
                wall_s: outcome.wall_s,
                dir,
                assertions,
            });
        }
        search.record(steps, passes(passed, repeats, a.pass_fraction));
    }
    let end = search.end().expect("the loop ran the search to its end");
    let edge = |steps: u64| -> Vec<PathBuf> {
        runs.iter()
            .filter(|r| r.steps == steps)
            .map(|r| r.dir.clone())
            .collect()
    };
    let (margin, kept) = match end {
        SearchEnd::FailsWithoutFault => (None, edge(0)),
        SearchEnd::HoldsUpToMax { max } => (Some(magnitude_of(max, resolution)), edge(max)),
        SearchEnd::Margin {
            last_pass,
            first_fail,
        } => (
            Some(magnitude_of(last_pass, resolution)),
            [edge(last_pass), edge(first_fail)].concat(),
        ),
    };
    if !a.keep_runs {
        for r in &runs {
            if !kept.contains(&r.dir) {
                let _ = std::fs::remove_dir_all(&r.dir);
            }
        }
    }
    let crashed = runs.iter().any(|r| r.status == Status::Crash);
    let report = json!({
        "scenario": scenario_file,
        "target": label,
        "fault": a.fault.map(|k| k.name()),
        "key": a.key.clone(),
        "unit": unit(&target),
        "mode": scenario.mode.as_str(),
        "control_hz": scenario.control_hz,
        "resolution": resolution,
        "max": max,
        "repeats": repeats,
        "pass_fraction": a.pass_fraction,
        "end": end,
        "margin": margin,
        "last_pass": edge_json(&runs, &end, true, resolution),
        "first_fail": edge_json(&runs, &end, false, resolution),
        "runs": runs.iter().map(|r| json!({
            "magnitude": r.magnitude,
            "repeat": r.repeat,
            "status": r.status,
            "wall_s": r.wall_s,
            // Removed folders are not named.
            "dir": (a.keep_runs || kept.contains(&r.dir)).then(|| r.dir.clone()),
            "assertions": r.assertions.iter().map(|(k, v, p)| json!({"key": k, "value": v, "passed": p})).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "wall_s": started.elapsed().as_secs_f64(),
    });
    let file = out.join("margin.json");
    std::fs::write(&file, serde_json::to_string_pretty(&report).expect("JSON"))
        .with_context(|| format!("writing {}", file.display()))
        .map_err(Failure::Run)?;
    write_plots(&runs, &label, &out.join("plots")).map_err(Failure::Run)?;
    print_summary(&end, margin, &target, resolution, &runs, &out);
    let below = matches!((margin, a.min_margin), (Some(m), Some(min)) if m < min);
    if below {
        println!(
            "FAIL  margin {} < --min-margin {}",
            with_unit(margin.unwrap_or(0.0), &target),
            a.min_margin.unwrap_or(0.0)
        );
    }
    let code = if matches!(end, SearchEnd::FailsWithoutFault) || below || crashed {
        1
    } else {
        0
    };
    Ok((code, report))
}

/// `{magnitude, dirs}` of the last pass (`pass`) or first failure.
fn edge_json(runs: &[RunEntry], end: &SearchEnd, pass: bool, res: f64) -> Value {
    let steps = match (end, pass) {
        (SearchEnd::Margin { last_pass, .. }, true) => Some(*last_pass),
        (SearchEnd::Margin { first_fail, .. }, false) => Some(*first_fail),
        (SearchEnd::HoldsUpToMax { max }, true) => Some(*max),
        (SearchEnd::FailsWithoutFault, false) => Some(0),
        _ => None,
    };
    match steps {
        None => Value::Null,
        Some(s) => json!({
            "magnitude": magnitude_of(s, res),
            "runs": runs.iter().filter(|r| r.steps == s).map(|r| json!({
                "dir": r.dir, "status": r.status
            })).collect::<Vec<_>>(),
        }),
    }
}

/// `steps` × `resolution`, rounded to 12 significant digits (82 × 0.01 is 0.82, not
/// 0.8200000000000001, in files, folder names and tables).
fn magnitude_of(steps: u64, resolution: f64) -> f64 {
    let m = steps as f64 * resolution;
    if m == 0.0 {
        return 0.0;
    }
    let scale = 10f64.powi(11 - m.abs().log10().floor() as i32);
    (m * scale).round() / scale
}

/// `value` and its unit, if any.
fn with_unit(value: f64, target: &FaultTarget) -> String {
    match unit(target) {
        "" => format!("{value}"),
        u => format!("{value} {u}"),
    }
}

fn unit(target: &FaultTarget) -> &'static str {
    match target {
        FaultTarget::Fault(k) => k.unit(),
        FaultTarget::Key(_) => "",
    }
}

/// `<magnitude>` (and `-r<k>` when repeated), safe as a folder name.
fn run_folder(magnitude: f64, repeat: usize, repeats: usize) -> String {
    let m = crate::point::file_name(&format!("{magnitude}"));
    if repeats > 1 {
        format!("m{m}-r{repeat}")
    } else {
        format!("m{m}")
    }
}

fn print_summary(
    end: &SearchEnd,
    margin: Option<f64>,
    target: &FaultTarget,
    resolution: f64,
    runs: &[RunEntry],
    out: &Path,
) {
    let label = target.label();
    let u = |v: f64| with_unit(v, target);
    println!("{:>14}  {:<8}  assertions failed", label, "verdict");
    let mut seen: Vec<(u64, usize)> = Vec::new();
    let mut sorted: Vec<&RunEntry> = runs.iter().collect();
    sorted.sort_by(|a, b| a.magnitude.total_cmp(&b.magnitude));
    for r in sorted {
        if seen.contains(&(r.steps, r.repeat)) {
            continue;
        }
        seen.push((r.steps, r.repeat));
        let failed: Vec<&str> = r
            .assertions
            .iter()
            .filter(|(_, _, p)| !p)
            .map(|(k, _, _)| k.as_str())
            .collect();
        println!(
            "{:>14}  {:<8}  {}",
            format!("{}", r.magnitude),
            r.status.as_str(),
            failed.join(", ")
        );
    }
    match (end, margin) {
        (SearchEnd::FailsWithoutFault, _) => {
            println!("no margin: the scenario fails without the fault")
        }
        (SearchEnd::HoldsUpToMax { .. }, Some(m)) => {
            println!("margin  >= {} (every magnitude up to --max passed)", u(m))
        }
        (SearchEnd::Margin { first_fail, .. }, Some(m)) => println!(
            "margin  {} ({label}: passes at {m}, fails at {}; exact to {})",
            u(m),
            magnitude_of(*first_fail, resolution),
            u(resolution)
        ),
        _ => {}
    }
    println!("  output   {}", out.display());
}

/// Each assertion's value against the magnitude, pass and fail marked.
fn write_plots(runs: &[RunEntry], label: &str, dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let values: Vec<toml::Value> = runs.iter().map(|r| r.magnitude.into()).collect();
    let axis = SweptAxis::of(label, &values);
    let passed: Vec<bool> = runs.iter().map(|r| r.status == Status::Pass).collect();
    let Some(first) = runs.iter().find(|r| !r.assertions.is_empty()) else {
        return Ok(());
    };
    for (i, (key, _, _)) in first.assertions.iter().enumerate() {
        let ys: Vec<Option<f64>> = runs
            .iter()
            .map(|r| r.assertions.get(i).and_then(|a| a.1))
            .collect();
        let svg = metric_against_key(&axis, key, &ys, &passed)?;
        let file = dir.join(format!("{}.svg", crate::point::file_name(key)));
        std::fs::write(&file, svg).with_context(|| format!("writing {}", file.display()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::magnitude_of;

    #[test]
    fn magnitudes_are_the_decimal_multiples_of_the_step() {
        assert_eq!(magnitude_of(82, 0.01), 0.82);
        assert_eq!(magnitude_of(95, 0.01), 0.95);
        assert_eq!(magnitude_of(0, 0.01), 0.0);
        assert_eq!(magnitude_of(15, 100.0), 1500.0);
        assert_eq!(magnitude_of(3, 1.0 / 3.0), 1.0);
    }
}
