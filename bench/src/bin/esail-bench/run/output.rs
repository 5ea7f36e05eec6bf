//! The end of a run: metrics to report keys, assertions, report.json, plots, report.html, the MCAP footer,
//! the terminal summary and the exit code.

use super::session::{Ending, Session};
use crate::calibrate::Floor;
use esail_bench::files::write_atomic;
use esail_bench::metrics::MetricValues;
use esail_bench::plots::render_all;
use esail_bench::record::RecordMessage;
use esail_bench::report::{self, Report, RunInfo, ScenarioInfo, Verdict};
use esail_bench::scenario::Scenario;
use serde_json::Value;
use std::path::Path;

/// What `finish` needs.
pub struct Finish<'a> {
    pub scenario: &'a Scenario,
    pub session: Session<'a>,
    pub floor: Option<Floor>,
    pub environment: Value,
    pub ending: Ending,
    pub out: &'a Path,
    pub prefix: &'a str,
    pub run_id: u64,
    pub restarts: u64,
    /// Wall time from the command's start to Start, s (calibration included).
    pub startup_s: f64,
    /// Wall time of the calibration, s (`None`: not calibrated).
    pub calibration_s: Option<f64>,
}

/// Write everything and return the exit code.
pub fn finish(f: Finish<'_>) -> anyhow::Result<i32> {
    let Finish {
        scenario,
        mut session,
        floor,
        environment,
        ending,
        out,
        prefix,
        run_id,
        restarts,
        startup_s,
        calibration_s,
    } = f;
    let mut notes = std::mem::take(&mut session.notes);
    let mut values: MetricValues = session.metrics[0].values();
    if let Some(floor) = &floor {
        values.extend(floor.values());
        notes.extend(floor.notes.iter().cloned());
    }
    values.extend(session.run_values());
    values.insert("run.restarts".into(), Some(restarts as f64));
    values.insert("run.startup_s".into(), Some(startup_s));
    values.insert("run.calibration_s".into(), calibration_s);
    report::add_ratios(&mut values);
    let leftovers = esail_bus::connect::run_resources(prefix);
    if !leftovers.is_empty() {
        let _ = esail_bus::connect::cleanup_dead_nodes();
        notes.push(format!(
            "iceoryx2 resources left by the run were cleaned: {leftovers:?}"
        ));
    }
    let mut recorder = session.recorder.take();
    report::complete(&mut values);
    let windows: Vec<_> = session.metrics[1..]
        .iter()
        .filter_map(|m| Some((m.window_s()?, m.values())))
        .collect();
    let assertions = report::evaluate_assertions(scenario, &values, &windows);
    let (verdict, ending_note) = match &ending {
        Ending::Interrupted(sig) => (
            Verdict::Interrupted,
            Some(format!("interrupted by signal {sig}")),
        ),
        Ending::Failed(why) => (Verdict::Fail, Some(format!("run failed: {why}"))),
        Ending::Completed if assertions.iter().all(|a| a.passed) => (Verdict::Pass, None),
        Ending::Completed => (Verdict::Fail, None),
    };
    notes.extend(ending_note);
    // Plant warnings (refused SCHED_FIFO, mlock...) belong in the report.
    if let Ok(log) = std::fs::read_to_string(out.join("plant.log")) {
        notes.extend(
            log.lines()
                .filter(|l| l.contains("warning"))
                .map(str::to_string),
        );
    }
    if let Some(r) = recorder.as_mut() {
        let flat: serde_json::Map<String, Value> = values
            .iter()
            .map(|(k, v)| (k.clone(), v.map_or(Value::Null, |x| serde_json::json!(x))))
            .collect();
        r.record(RecordMessage::Metrics(Value::Object(flat)));
    }
    let record_summary = recorder.map(|r| r.finish()).transpose();
    // Every output that could not be written, each naming its file.
    let mut failures: Vec<anyhow::Error> = Vec::new();
    let messages = match record_summary {
        Ok(Some(s)) => Some(s.messages as f64),
        Ok(None) => None,
        Err(e) => {
            let e = anyhow::Error::new(e)
                .context(format!("writing {}", out.join("run.mcap").display()));
            notes.push(format!("the MCAP recorder failed: {e:#}"));
            failures.push(e);
            None
        }
    };
    values.insert("record.messages".into(), messages);
    let report = Report {
        scenario: ScenarioInfo::of(scenario),
        run: RunInfo {
            prefix: prefix.into(),
            run_id,
            seed: scenario.seed,
            verdict,
            exit_code: verdict.exit_code(),
            notes,
        },
        environment,
        metrics: values,
        assertions,
    };
    // The verdict and the summary reach stdout whatever happens to the files.
    let summary = report.summary_text();
    print!("{summary}");
    println!("  output   {}", out.display());
    let report_json = serde_json::to_string_pretty(&report.to_json())?;
    for (name, text) in [
        ("report.json", report_json.as_str()),
        ("summary.txt", &summary),
    ] {
        if let Err(e) = write_atomic(&out.join(name), text) {
            failures.push(e);
        }
    }
    let floor_timing = floor.as_ref().and_then(|f| f.echo.as_ref());
    let floor_timer = floor.as_ref().map(|f| &f.timer_lateness);
    let plots = match render_all(
        &session.history,
        &session.metrics[0].timing,
        floor_timing,
        floor_timer,
    )
    .and_then(|mut plots| {
        if let Some(t) = session.metrics[0].trajectory() {
            plots.extend(esail_bench::plots::tracking::render(t.track())?);
        }
        Ok(plots)
    }) {
        Ok(plots) => plots,
        Err(e) => {
            eprintln!("esail-bench: warning: {e}");
            Vec::new()
        }
    };
    if !plots.is_empty() {
        let plots_dir = out.join("plots");
        match std::fs::create_dir_all(&plots_dir) {
            Ok(()) => {
                for (name, svg) in &plots {
                    if let Err(e) = write_atomic(&plots_dir.join(name), svg) {
                        failures.push(e);
                    }
                }
            }
            Err(e) => failures
                .push(anyhow::Error::new(e).context(format!("creating {}", plots_dir.display()))),
        }
    }
    // The page embeds the plots, so it opens alone (mailed, attached to a ticket).
    let page = report.to_page(&plots).render();
    if let Err(e) = write_atomic(&out.join("report.html"), page) {
        failures.push(e);
    }
    if failures.is_empty() {
        return Ok(verdict.exit_code());
    }
    // A run whose outputs are lost failed, whatever its verdict said.
    let list: Vec<String> = failures.iter().map(|e| format!("{e:#}")).collect();
    anyhow::bail!(
        "{} output(s) not written (the verdict above stands, its files do not):\n  {}",
        list.len(),
        list.join("\n  ")
    )
}
