//! `esail-bench budget`: the timing budget of one or more scenarios' laws — a margin search
//! (crate::margin) per fault, and this machine's loop latency p99.9 from a realtime run of the
//! same scenario — as one table (docs/timing-budget.md).

use crate::Failure;
use crate::margin::MarginArgs;
use anyhow::Context;
use esail_bench::margin::FaultKind;
use esail_bench::report::lookup;
use esail_bench::scenario::Scenario;
use esail_bench::sweep::keys::point_files;
use esail_bench::sweep::{finished_report, read_base};
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `esail-bench budget`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:\n  \
    esail-bench budget configs/scenarios/margin-spin-rate-reduced.toml\n  \
    esail-bench budget configs/scenarios/margin-*-reduced.toml --fault command-delay --latency-s 600\n\n\
    For each scenario: `esail-bench margin` for each --fault (default command-delay, jitter and\n\
    drop, each with its default --max and --resolution), then one realtime run of the scenario\n\
    at --rtf for --latency-s simulated seconds, whose timing.loop_latency_us.p999 is this\n\
    machine's loop latency. The headroom is the delay margin over that latency.\n\n\
    Writes DIR/budget.json, DIR/budget.md (the table) and each search under DIR/<scenario>/.\n\n\
    Exit status: 0 every search ended, 1 a scenario fails without faults or a run crashed,\n\
    2 bad arguments, 130 interrupted.")]
pub struct BudgetArgs {
    /// Scenario files (lockstep, so that each margin is exact).
    #[arg(required = true)]
    scenarios: Vec<PathBuf>,
    /// Faults to search (repeatable; default command-delay, jitter, drop).
    #[arg(long = "fault")]
    faults: Vec<FaultKind>,
    /// Simulated seconds of the realtime latency run (0: skip it).
    #[arg(long, default_value_t = 300.0)]
    latency_s: f64,
    /// Real-time factor of the latency run.
    #[arg(long, default_value_t = 10.0)]
    rtf: f64,
    /// Output directory.
    #[arg(long, default_value = "out/budget")]
    out: PathBuf,
}

/// One row of the table.
struct Row {
    scenario: String,
    law: String,
    margins: Vec<(FaultKind, Value)>,
    latency_p999_us: Option<f64>,
}

/// Run the searches; the exit code.
pub fn budget(a: BudgetArgs) -> Result<i32, Failure> {
    let faults = if a.faults.is_empty() {
        vec![FaultKind::CommandDelay, FaultKind::Jitter, FaultKind::Drop]
    } else {
        a.faults.clone()
    };
    if !(a.latency_s >= 0.0 && a.rtf > 0.0) {
        return Err(Failure::Config(anyhow::anyhow!(
            "--latency-s must be >= 0 and --rtf > 0"
        )));
    }
    let mut rows = Vec::new();
    let mut code = 0;
    for file in &a.scenarios {
        let scenario = Scenario::load(file).map_err(|e| Failure::Config(e.into()))?;
        let dir = a.out.join(&scenario.name);
        let mut margins = Vec::new();
        for &fault in &faults {
            let args = MarginArgs {
                scenario: file.clone(),
                fault: Some(fault),
                key: None,
                max: None,
                resolution: None,
                repeats: None,
                pass_fraction: 1.0,
                min_margin: None,
                keep_runs: false,
                out: Some(dir.join(fault.name())),
            };
            let (c, report) = crate::margin::search(&args)?;
            if c == 130 {
                return Ok(130);
            }
            code = code.max(c);
            margins.push((fault, report));
        }
        let latency_p999_us = if a.latency_s > 0.0 {
            latency_run(file, &scenario, a.latency_s, a.rtf, &dir.join("latency"))
                .map_err(Failure::Run)?
        } else {
            None
        };
        rows.push(Row {
            scenario: scenario.name.clone(),
            law: scenario.controller.law.clone(),
            margins,
            latency_p999_us,
        });
    }
    let table = table_text(&rows, &faults);
    print!("{table}");
    let json = json!({
        "faults": faults.iter().map(|f| f.name()).collect::<Vec<_>>(),
        "rtf": a.rtf,
        "latency_s": a.latency_s,
        "rows": rows.iter().map(|r| json!({
            "scenario": r.scenario,
            "law": r.law,
            "loop_latency_p999_us": r.latency_p999_us,
            "margins": r.margins.iter().map(|(f, m)| (f.name().to_string(), json!({
                "margin": m["margin"], "unit": m["unit"], "end": m["end"],
            }))).collect::<serde_json::Map<_, _>>(),
        })).collect::<Vec<_>>(),
    });
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("creating {}", a.out.display()))
        .map_err(Failure::Run)?;
    for (name, text) in [
        (
            "budget.json",
            serde_json::to_string_pretty(&json).expect("JSON"),
        ),
        ("budget.md", table),
    ] {
        let file = a.out.join(name);
        std::fs::write(&file, text)
            .with_context(|| format!("writing {}", file.display()))
            .map_err(Failure::Run)?;
    }
    println!("  output   {}", a.out.display());
    Ok(code)
}

/// The scenario in realtime at `rtf` for `duration_s`: its loop latency p99.9, µs.
fn latency_run(
    file: &std::path::Path,
    scenario: &Scenario,
    duration_s: f64,
    rtf: f64,
    dir: &std::path::Path,
) -> anyhow::Result<Option<f64>> {
    // Only its timing is read: without the assertions, whose windows may end after the
    // shortened run.
    let mut base = read_base(file)?;
    base.remove("assert");
    let mode = toml::Value::String("realtime".into());
    let rtf = toml::Value::Float(rtf);
    let duration = toml::Value::Float(duration_s.min(scenario.duration_s));
    let files = point_files(
        &base,
        file,
        &[("mode", &mode), ("rtf", &rtf), ("duration-s", &duration)],
    )?;
    let exe = std::env::current_exe()?;
    let prefix = format!("bg{:x}", std::process::id());
    crate::point::run(&exe, &files, dir, &prefix, 0)?;
    Ok(finished_report(dir).and_then(|r| lookup(&r, "timing.loop_latency_us.p999")))
}

/// The markdown table: one row per scenario, a column per fault, the latency and headroom.
fn table_text(rows: &[Row], faults: &[FaultKind]) -> String {
    let mut t = String::from("| scenario | law |");
    for f in faults {
        let _ = write!(t, " {} margin ({}) |", f.name(), f.unit());
    }
    t.push_str(" loop latency p99.9 (µs) | delay headroom |\n|---|---|");
    for _ in faults {
        t.push_str("---|");
    }
    t.push_str("---|---|\n");
    for r in rows {
        let _ = write!(t, "| {} | {} |", r.scenario, r.law);
        let mut delay_ms = None;
        for (f, m) in &r.margins {
            let text = match (m["margin"].as_f64(), m["end"]["end"].as_str()) {
                (Some(v), Some("holds-up-to-max")) => format!("≥ {v}"),
                (Some(v), _) => format!("{v}"),
                (None, _) => "fails without it".into(),
            };
            if *f == FaultKind::CommandDelay {
                delay_ms = m["margin"].as_f64();
            }
            let _ = write!(t, " {text} |");
        }
        let latency = r.latency_p999_us.map_or("-".into(), |l| format!("{l:.0}"));
        let headroom = match (delay_ms, r.latency_p999_us) {
            (Some(d), Some(l)) if l > 0.0 => format!("{:.0}×", d * 1e3 / l),
            _ => "-".into(),
        };
        let _ = writeln!(t, " {latency} | {headroom} |");
    }
    t
}
