//! The results of a sweep, gathered from the point folders: `sweep.csv`, `sweep.json` and
//! the terminal table.

use super::SweepError;
use super::plan::Plan;
use crate::report::lookup;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};
use std::path::Path;

/// How a point ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Status {
    /// Every assertion held.
    Pass,
    /// An assertion failed, or a child crashed under `on-crash = "fail"`.
    Fail,
    /// The scenario with the point's values is refused by the validation; never ran.
    Invalid,
    /// `esail-bench run` ended without a finished report (a crash, a failed start).
    Crash,
    /// Stopped by SIGINT/SIGTERM; runs again on resume.
    Interrupted,
    /// Not run (yet).
    Missing,
}

impl Status {
    /// Upper-case, for tables.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Pass => "PASS",
            Status::Fail => "FAIL",
            Status::Invalid => "INVALID",
            Status::Crash => "CRASH",
            Status::Interrupted => "INTERRUPTED",
            Status::Missing => "MISSING",
        }
    }
}

/// `point.json`: what the sweep saw of a point's run (beside the run's own report).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointRecord {
    /// The point's index.
    pub index: usize,
    /// How it ended.
    pub status: Status,
    /// Exit code of `esail-bench run` (`None`: not started, or killed by a signal).
    pub exit_code: Option<i32>,
    /// Wall time of the run, s (`None`: not started).
    pub wall_s: Option<f64>,
    /// The validation error (invalid) or the run's last error line (crash).
    pub error: Option<String>,
}

/// The file name of [`PointRecord`] in a point's folder.
pub const POINT_FILE: &str = "point.json";

/// The report of a finished run in `dir` (verdict pass or fail), if there is one.
pub fn finished_report(dir: &Path) -> Option<Value> {
    let text = std::fs::read_to_string(dir.join("report.json")).ok()?;
    let report: Value = serde_json::from_str(&text).ok()?;
    matches!(report["run"]["verdict"].as_str(), Some("pass" | "fail")).then_some(report)
}

/// One row of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Point index.
    pub index: usize,
    /// The swept values, in the plan's key order.
    pub values: Vec<toml::Value>,
    /// How it ended.
    pub status: Status,
    /// Wall time of its run, s.
    pub wall_s: Option<f64>,
    /// Each assertion: (metric, value, passed).
    pub assertions: Vec<(String, Option<f64>, bool)>,
    /// The `--metric` values.
    pub metrics: Vec<Option<f64>>,
    /// Why it is invalid or crashed.
    pub error: Option<String>,
}

/// The table of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The swept keys.
    pub keys: Vec<String>,
    /// The `--metric` keys.
    pub metrics: Vec<String>,
    /// Assertion columns, `assert[i].<metric>` (from the first finished report).
    pub assertion_columns: Vec<String>,
    /// One row per planned point, in order.
    pub rows: Vec<Row>,
}

/// Gather every planned point of `plan` from `dir`.
pub fn collect(plan: &Plan, dir: &Path) -> Table {
    let mut rows = Vec::with_capacity(plan.points.len());
    for p in &plan.points {
        let folder = dir.join(Plan::folder(p.index));
        let record: Option<PointRecord> = std::fs::read_to_string(folder.join(POINT_FILE))
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok());
        let report = finished_report(&folder);
        let (status, error) = match (&report, &record) {
            (Some(r), _) => {
                let status = if r["run"]["verdict"] == "pass" {
                    Status::Pass
                } else {
                    Status::Fail
                };
                (status, None)
            }
            (None, Some(rec)) => (rec.status, rec.error.clone()),
            (None, None) => (Status::Missing, None),
        };
        let status = match (status, &report) {
            // A record that claims pass or fail without a finished report: the report is gone.
            (Status::Pass | Status::Fail, None) => Status::Missing,
            (s, _) => s,
        };
        let assertions = report
            .as_ref()
            .and_then(|r| r["assertions"].as_array())
            .map(|a| {
                a.iter()
                    .map(|a| {
                        (
                            a["metric"].as_str().unwrap_or("?").to_string(),
                            a["value"].as_f64(),
                            a["passed"] == true,
                        )
                    })
                    .collect()
            })
            .unwrap_or_default();
        let metrics = plan
            .metrics
            .iter()
            .map(|m| report.as_ref().and_then(|r| lookup(r, m)))
            .collect();
        let wall_s = record
            .as_ref()
            .and_then(|r| r.wall_s)
            .or_else(|| report.as_ref().and_then(|r| lookup(r, "run.wall_time_s")));
        rows.push(Row {
            index: p.index,
            values: p.values.clone(),
            status,
            wall_s,
            assertions,
            metrics,
            error,
        });
    }
    let assertion_columns = rows
        .iter()
        .find(|r| !r.assertions.is_empty())
        .map(|r| {
            r.assertions
                .iter()
                .enumerate()
                .map(|(i, (m, _, _))| format!("assert[{i}].{m}"))
                .collect()
        })
        .unwrap_or_default();
    Table {
        keys: plan.keys().iter().map(|k| k.to_string()).collect(),
        metrics: plan.metrics.clone(),
        assertion_columns,
        rows,
    }
}

/// A swept value as table text: strings bare, everything else as TOML writes it.
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x}"))
}

impl Table {
    /// Every point passed.
    pub fn all_pass(&self) -> bool {
        self.rows.iter().all(|r| r.status == Status::Pass)
    }

    /// `sweep.csv`: point, status, wall_s, the swept keys, each assertion's value, each
    /// `--metric`, error.
    pub fn to_csv(&self) -> String {
        let mut header = vec!["point".to_string(), "status".into(), "wall_s".into()];
        header.extend(self.keys.iter().cloned());
        header.extend(self.assertion_columns.iter().cloned());
        header.extend(self.metrics.iter().cloned());
        header.push("error".into());
        let mut out = header
            .iter()
            .map(|h| csv_field(h))
            .collect::<Vec<_>>()
            .join(",");
        out.push('\n');
        for r in &self.rows {
            let mut f = vec![
                r.index.to_string(),
                r.status.as_str().to_string(),
                r.wall_s.map_or(String::new(), |w| format!("{w:.3}")),
            ];
            f.extend(r.values.iter().map(value_text));
            for i in 0..self.assertion_columns.len() {
                f.push(opt(r.assertions.get(i).and_then(|a| a.1)));
            }
            f.extend(r.metrics.iter().map(|m| opt(*m)));
            f.push(r.error.clone().unwrap_or_default());
            out.push_str(&f.iter().map(|x| csv_field(x)).collect::<Vec<_>>().join(","));
            out.push('\n');
        }
        out
    }

    /// `sweep.json`: `keys`, `metrics`, `summary` (counts), `points` (each with its folder,
    /// values by key, status, wall time, assertions, metrics, error), plus `extra`'s entries.
    pub fn to_json(&self, extra: Value) -> Value {
        let points: Vec<Value> = self
            .rows
            .iter()
            .map(|r| {
                let values: serde_json::Map<String, Value> = self
                    .keys
                    .iter()
                    .zip(&r.values)
                    .map(|(k, v)| (k.clone(), serde_json::to_value(v).unwrap_or(Value::Null)))
                    .collect();
                let metrics: serde_json::Map<String, Value> = self
                    .metrics
                    .iter()
                    .zip(&r.metrics)
                    .map(|(k, v)| (k.clone(), json!(v)))
                    .collect();
                let assertions: Vec<Value> = r
                    .assertions
                    .iter()
                    .map(|(m, v, p)| json!({"metric": m, "value": v, "passed": p}))
                    .collect();
                json!({
                    "point": r.index,
                    "folder": Plan::folder(r.index),
                    "values": values,
                    "status": r.status,
                    "wall_s": r.wall_s,
                    "assertions": assertions,
                    "metrics": metrics,
                    "error": r.error,
                })
            })
            .collect();
        let count = |s: Status| self.rows.iter().filter(|r| r.status == s).count();
        let mut root = json!({
            "keys": self.keys,
            "metrics": self.metrics,
            "summary": {
                "points": self.rows.len(),
                "pass": count(Status::Pass),
                "fail": count(Status::Fail),
                "invalid": count(Status::Invalid),
                "crash": count(Status::Crash),
                "interrupted": count(Status::Interrupted),
                "missing": count(Status::Missing),
            },
            "points": points,
        });
        if let (Value::Object(root), Value::Object(extra)) = (&mut root, extra) {
            root.extend(extra);
        }
        root
    }

    /// The terminal table: point, status, wall time, the swept values, the `--metric` values,
    /// then the failed assertions or the error.
    pub fn text(&self) -> String {
        let mut head = format!("{:<6} {:<11} {:>8}", "point", "status", "wall s");
        for k in self.keys.iter().chain(&self.metrics) {
            head.push_str(&format!(" {k:>14}"));
        }
        head.push_str("  failed assertions / error\n");
        let mut out = head;
        for r in &self.rows {
            out.push_str(&format!(
                "{:<6} {:<11} {:>8}",
                r.index,
                r.status.as_str(),
                r.wall_s.map_or("-".into(), |w| format!("{w:.1}"))
            ));
            let w = |k: &String| k.len().max(14);
            for (k, v) in self.keys.iter().zip(&r.values) {
                out.push_str(&format!(" {:>w$}", value_text(v), w = w(k)));
            }
            for (k, m) in self.metrics.iter().zip(&r.metrics) {
                let t = m.map_or("-".into(), |x| format!("{x:.6}"));
                out.push_str(&format!(" {t:>w$}", w = w(k)));
            }
            let failed: Vec<String> = r
                .assertions
                .iter()
                .filter(|a| !a.2)
                .map(|(m, v, _)| format!("{m}={}", v.map_or("none".into(), |v| v.to_string())))
                .collect();
            let tail = r.error.clone().unwrap_or_else(|| failed.join(", "));
            out.push_str(&format!("  {tail}\n"));
        }
        out
    }

    /// Write `sweep.csv` and `sweep.json` into `dir`.
    pub fn write(&self, dir: &Path, extra: Value) -> Result<(), SweepError> {
        let io = |file: std::path::PathBuf| move |source| SweepError::Write { file, source };
        let csv = dir.join("sweep.csv");
        std::fs::write(&csv, self.to_csv()).map_err(io(csv.clone()))?;
        let js = dir.join("sweep.json");
        let text = serde_json::to_string_pretty(&self.to_json(extra)).expect("JSON");
        std::fs::write(&js, text).map_err(io(js.clone()))?;
        Ok(())
    }
}
