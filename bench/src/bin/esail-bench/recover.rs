//! `esail-bench recover`: the record of a run whose bench was killed (SIGKILL, OOM, power of
//! the terminal) rewritten into a complete MCAP, and the report its last metrics checkpoint
//! gives, marked `"verdict": "interrupted"` (docs/reliability.md).

use crate::Failure;
use anyhow::{Context, anyhow};
use esail_bench::files::write_atomic;
use esail_bench::metrics::MetricValues;
use esail_bench::record::recover::{Salvaged, is_complete, salvage, write_salvaged};
use esail_bench::report::{self, Report, RunInfo, ScenarioInfo, Verdict};
use esail_bench::scenario::Scenario;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Arguments of `esail-bench recover`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Example:\n  esail-bench recover out/quickstart-1766000000/run.mcap\n\n\
    Reads the record with a streaming reader up to its first damaged record (a killed bench \
    leaves its open chunk unfinished: at most 1 s of simulated time or 64 KiB of messages), \
    rewrites it in place as a complete MCAP (summary, chunk and message indexes), and writes \
    report.json and summary.txt beside it from the last metrics checkpoint, with \
    \"verdict\": \"interrupted\". A complete record is left as it is.\n\n\
    Exit status: 0 recovered (or nothing to recover), 1 the files could not be written, 2 \
    not a readable esail-bench record."
)]
pub struct RecoverArgs {
    /// The record of the killed run (`run.mcap` in its output directory).
    pub record: PathBuf,
}

/// Runs `esail-bench recover`; the exit code.
pub fn recover(args: RecoverArgs) -> Result<i32, Failure> {
    // A killed bench leaves its own node's iceoryx2 files behind; recovering its run is the
    // moment to remove them (dead nodes only: a live run is never touched).
    for node in esail_bus::connect::cleanup_dead_nodes() {
        println!("removed the iceoryx2 resources of dead node {node}");
    }
    let path = &args.record;
    let bytes = std::fs::read(path)
        .with_context(|| format!("reading {}", path.display()))
        .map_err(Failure::Config)?;
    if is_complete(&bytes) {
        println!(
            "{}: complete (summary and footer written): nothing to recover",
            path.display()
        );
        return Ok(0);
    }
    let salvaged = salvage(&bytes);
    let metadata = salvaged.metadata();
    if metadata.is_empty() {
        return Err(Failure::Config(anyhow!(
            "{}: not an esail-bench record, or cut before its metadata ({})",
            path.display(),
            salvaged
                .cut
                .as_deref()
                .unwrap_or("no esail metadata record")
        )));
    }
    let report = interrupted_report(&salvaged, &metadata, path).map_err(Failure::Config)?;
    let mut rewritten = std::io::Cursor::new(Vec::new());
    write_salvaged(&salvaged, &mut rewritten)
        .with_context(|| format!("rewriting {}", path.display()))
        .map_err(Failure::Run)?;
    write_atomic(path, rewritten.into_inner()).map_err(Failure::Run)?;
    let summary = report.summary_text();
    print!("{summary}");
    let last_s = salvaged.last_log_time_ns.unwrap_or(0) as f64 / 1e9;
    println!(
        "  recovered {} ({} messages up to t = {last_s:.1} s)",
        path.display(),
        salvaged.messages
    );
    let dir = path.parent().unwrap_or(Path::new("."));
    let json =
        serde_json::to_string_pretty(&report.to_json()).map_err(|e| Failure::Run(e.into()))?;
    write_atomic(&dir.join("report.json"), json).map_err(Failure::Run)?;
    write_atomic(&dir.join("summary.txt"), summary).map_err(Failure::Run)?;
    println!("  report   {}", dir.join("report.json").display());
    Ok(0)
}

/// The report of the last checkpoint of `salvaged`, verdict interrupted.
fn interrupted_report(
    salvaged: &Salvaged,
    metadata: &std::collections::BTreeMap<String, String>,
    path: &Path,
) -> anyhow::Result<Report> {
    let meta = |k: &str| {
        metadata
            .get(k)
            .with_context(|| format!("{}: the record's metadata lacks {k:?}", path.display()))
    };
    let scenario_file = PathBuf::from(meta("scenario_file")?);
    let scenario = Scenario::from_toml_str(meta("file.scenario.toml")?, &scenario_file)
        .with_context(|| format!("the scenario recorded in {}", path.display()))?;
    let checkpoint = salvaged.topic_json("/checkpoint").pop();
    let parse_values = |v: Option<&Value>| -> MetricValues {
        v.and_then(|v| serde_json::from_value(v.clone()).ok())
            .unwrap_or_default()
    };
    let mut values = parse_values(checkpoint.as_ref().and_then(|c| c.get("values")));
    let windows: Vec<([f64; 2], MetricValues)> = checkpoint
        .as_ref()
        .and_then(|c| c.get("windows")?.as_array().cloned())
        .unwrap_or_default()
        .iter()
        .filter_map(|w| {
            let window: [f64; 2] = serde_json::from_value(w.get("window_s")?.clone()).ok()?;
            Some((window, parse_values(w.get("values"))))
        })
        .collect();
    let mut notes: Vec<String> = checkpoint
        .as_ref()
        .and_then(|c| serde_json::from_value(c.get("notes")?.clone()).ok())
        .unwrap_or_default();
    let last_s = salvaged.last_log_time_ns.unwrap_or(0) as f64 / 1e9;
    notes.push(format!(
        "recovered by esail-bench recover: the bench stopped without finishing its record \
         (killed?); {} messages kept, up to t = {last_s:.2} s; what followed is lost ({})",
        salvaged.messages,
        salvaged.cut.as_deref().unwrap_or("no damage found")
    ));
    notes.push(match &checkpoint {
        Some(c) => format!(
            "the metrics are those of the last checkpoint in the record, t = {:.2} s",
            c.get("t_s").and_then(Value::as_f64).unwrap_or(0.0)
        ),
        None => "the record holds no metrics checkpoint (cut before 1 s of simulated time): \
                 the metrics are empty"
            .into(),
    });
    values.insert("record.messages".into(), Some(salvaged.messages as f64));
    report::add_ratios(&mut values);
    report::complete(&mut values);
    let assertions = report::evaluate_assertions(&scenario, &values, &windows);
    let verdict = Verdict::Interrupted;
    let number = |k: &str| metadata.get(k).and_then(|v| v.parse().ok()).unwrap_or(0);
    Ok(Report {
        scenario: ScenarioInfo::of(&scenario),
        run: RunInfo {
            prefix: metadata.get("prefix").cloned().unwrap_or_default(),
            run_id: number("run_id"),
            seed: number("seed"),
            verdict,
            exit_code: verdict.exit_code(),
            notes,
        },
        environment: metadata
            .get("environment")
            .and_then(|e| serde_json::from_str(e).ok())
            .unwrap_or(Value::Null),
        metrics: values,
        assertions,
    })
}
