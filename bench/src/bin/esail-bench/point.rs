//! One point of a sweep or a margin search: a scenario with some keys set, written into its
//! own folder and run as `esail-bench run` in a child process (crate::child_run), so a crash,
//! hang or leaked state of one run cannot touch the others.

use anyhow::Context;
use esail_bench::sweep::keys::PointFiles;
use esail_bench::sweep::table::POINT_FILE;
use esail_bench::sweep::write_and_check;
use esail_bench::sweep::{PointError, PointRecord, Status, error_chain, finished_report};
use std::path::Path;

/// How one point's run ended.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Pass, fail, invalid (never ran), crash or interrupted.
    pub status: Status,
    /// Wall time of its run, s (`None`: it did not run).
    pub wall_s: Option<f64>,
}

/// Write `files` into `dir`, check the scenario, run it under `prefix` and classify the end;
/// `point.json` (index `index`) records what was seen. An invalid scenario is an outcome, not
/// an error: the error is for what stops the caller (an unwritable folder, no binary).
pub fn run(
    exe: &Path,
    files: &PointFiles,
    dir: &Path,
    prefix: &str,
    index: usize,
) -> anyhow::Result<Outcome> {
    let record = |status, exit_code, wall_s, error: Option<String>| -> anyhow::Result<()> {
        let rec = PointRecord {
            index,
            status,
            exit_code,
            wall_s,
            error,
        };
        std::fs::create_dir_all(dir)?;
        std::fs::write(dir.join(POINT_FILE), serde_json::to_string_pretty(&rec)?)
            .with_context(|| format!("writing {}", dir.join(POINT_FILE).display()))
    };
    let scenario = match write_and_check(files, dir) {
        Ok(path) => path,
        Err(PointError::Scenario(e)) => {
            record(Status::Invalid, None, None, Some(error_chain(&e)))?;
            return Ok(Outcome {
                status: Status::Invalid,
                wall_s: None,
            });
        }
        Err(PointError::Sweep(e)) => return Err(e.into()),
    };
    // A stale report (interrupted run) must not be taken for this run's.
    let _ = std::fs::remove_file(dir.join("report.json"));
    let log = std::fs::File::create(dir.join("run.log"))
        .with_context(|| format!("creating {}", dir.join("run.log").display()))?;
    let ended = crate::child_run::run(exe, &scenario, dir, Some(prefix), Some(log))
        .context("starting esail-bench run")?;
    let code = ended.status.code();
    let last_error = || {
        std::fs::read_to_string(dir.join("run.log"))
            .ok()
            .and_then(|t| {
                t.lines()
                    .rev()
                    .find(|l| l.contains("error"))
                    .map(str::to_string)
            })
    };
    let (status, error) = match (code, finished_report(dir)) {
        (_, Some(r)) if r["run"]["verdict"] == "pass" => (Status::Pass, None),
        (_, Some(_)) => (Status::Fail, None),
        (Some(2), None) => (Status::Invalid, last_error()),
        (Some(130), None) => (Status::Interrupted, None),
        (_, None) => (
            Status::Crash,
            Some(
                last_error()
                    .unwrap_or_else(|| format!("esail-bench run ended with {}", ended.status)),
            ),
        ),
    };
    record(status, code, Some(ended.wall_s), error)?;
    Ok(Outcome {
        status,
        wall_s: Some(ended.wall_s),
    })
}

/// `s` as a file or folder name: ASCII letters, digits, `-` and `.` kept, the rest `_`.
pub fn file_name(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect()
}
