//! The comparison of two runs (`esail-bench diff A B`, and a replay against a changed
//! controller), with no IO: [`RunDiff`] holds everything the diff says — the report metrics
//! side by side, the assertions whose verdict changed, the first divergent control tick per
//! topic, the applied-command schedules, the largest difference of the key signals — as plain
//! serialisable data (`diff.json`), so the terminal table ([`RunDiff::table`]), the overlay
//! plots ([`crate::plots::diff`]) and any later page render the same thing.
//!
//! The record comparison is replay's ([`crate::replay::divergences`]): two runs' physics is
//! identical when every `/state`, `/estimate` and `/command` message is bit-identical.
//!
//! ```
//! use esail_bench::diff::{RunDiff, RunInput};
//! use esail_bench::replay::RunRecord;
//! let mut record = RunRecord::default();
//! record.messages.insert("/state".into(), vec![serde_json::json!(
//!     {"seq": 0, "t_s": 0.0, "sail_angle_deg": 30.0, "clock_angle_deg": 0.0,
//!      "spin_rate_rad_s": 0.004, "tension_main_root_n": [0.36], "voltage_applied_v": [0.0]})]);
//! let a = RunInput { label: "a".into(), record: record.clone(), report: None };
//! let diff = RunDiff::compare(&a, &a, None);
//! assert!(diff.identical && diff.physics_identical);
//! assert!(diff.table().contains("physics identical"));
//! ```

mod table;

use crate::replay::{COMPARED_TOPICS, Divergence, RunRecord, divergences};
use crate::scenario::Assertion;
use esail_plant::applied::{Applied, AppliedSchedule};
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;

/// One side of a comparison: a run's record, and its `report.json` when there is one.
#[derive(Debug, Clone)]
pub struct RunInput {
    /// How the run is named in the output (its path).
    pub label: String,
    /// The decoded `run.mcap`.
    pub record: RunRecord,
    /// The parsed `report.json` beside it, if any (its assertions; metrics come from the
    /// record's `/metrics` message when it has one).
    pub report: Option<Value>,
}

/// What the diff says of one side.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSide {
    /// Its path.
    pub label: String,
    /// Scenario name (metadata `scenario`).
    pub scenario: Option<String>,
    /// `lockstep` or `realtime`.
    pub mode: Option<String>,
    /// The run was a replay (metadata `replay`).
    pub replay: Option<String>,
    /// The verdict of its report (`pass`, `fail`), if it has one.
    pub verdict: Option<String>,
    /// Messages per compared topic (`/state`, `/estimate`, `/command`).
    pub messages: BTreeMap<String, usize>,
}

/// One report metric side by side.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MetricDiff {
    /// The report key (docs/report.md).
    pub key: String,
    /// Its value in A (`None`: null or absent).
    pub a: Option<f64>,
    /// Its value in B.
    pub b: Option<f64>,
    /// B − A, when both have a value.
    pub difference: Option<f64>,
    /// The values differ beyond the tolerance (one null and not the other counts).
    pub changed: bool,
    /// A metric of the physics and the control (`stability.*`, `control.*`, `hub.*`,
    /// `estimator.*`), as opposed to the machine's timing and bookkeeping (`timing.*`,
    /// `run.*`, `record.*`, `commands.*`), which differ between any two realtime runs.
    pub physics: bool,
}

/// One assertion in both runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AssertionDiff {
    /// The metric asserted on.
    pub metric: String,
    /// The bound, `a <= metric <= b`.
    pub bound: String,
    /// Its window, s (`None`: the whole run).
    pub window_s: Option<[f64; 2]>,
    /// The value in A (`None`: null, or A has no such assertion).
    pub a_value: Option<f64>,
    /// Whether it held in A (`None`: A has no such assertion or no verdict for it).
    pub a_passed: Option<bool>,
    /// The value in B.
    pub b_value: Option<f64>,
    /// Whether it held in B.
    pub b_passed: Option<bool>,
    /// The verdicts differ.
    pub changed: bool,
}

/// The applied-command schedules of both runs (docs/replay.md): which command each control
/// tick applied, so also which ticks ran on the safe input and how late each command came.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScheduleDiff {
    /// Control ticks in A's schedule.
    pub a_ticks: usize,
    /// Control ticks in B's.
    pub b_ticks: usize,
    /// Ticks that applied the safe input in A.
    pub a_safe_ticks: usize,
    /// In B.
    pub b_safe_ticks: usize,
    /// The first tick whose entry (`TICK WATCHDOG APPLIED`) differs, with both entries.
    pub first_difference: Option<(u64, String, String)>,
    /// Every entry is the same: the same timing in both runs.
    pub identical: bool,
}

/// The largest difference of one key signal over the control ticks both runs recorded.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SignalDiff {
    /// The signal ([`SIGNALS`]).
    pub signal: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// Control ticks both records have a value at.
    pub compared_ticks: usize,
    /// Largest |B − A| (for a per-tether signal, over the tethers too; a clock angle is
    /// wrapped to ±180°), `None` with no tick to compare.
    pub max_abs_difference: Option<f64>,
    /// The control tick where it is largest.
    pub at_tick: Option<u64>,
    /// Its simulated time, s.
    pub at_t_s: Option<f64>,
    /// A's value there (the tether's, for a per-tether signal).
    pub a: Option<f64>,
    /// B's value there.
    pub b: Option<f64>,
    /// The tether (1-based) where it is largest, for a per-tether signal.
    pub tether: Option<usize>,
}

/// The comparison of two runs: what `diff.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunDiff {
    /// Run A.
    pub a: RunSide,
    /// Run B.
    pub b: RunSide,
    /// `--tolerance`: the relative difference |B − A| / max(|A|, |B|) up to which a metric
    /// counts as unchanged (`None`: exact).
    pub tolerance: Option<f64>,
    /// Every `/state`, `/estimate` and `/command` message is bit-identical.
    pub physics_identical: bool,
    /// The exit-0 verdict: the physics is identical, or, with a tolerance, every physics
    /// metric agrees within it.
    pub identical: bool,
    /// The earliest divergence over the compared topics.
    pub first_divergence: Option<Divergence>,
    /// The first divergence of each compared topic, `None` where it is identical.
    pub divergences: BTreeMap<String, Option<Divergence>>,
    /// The applied-command schedules (`None` when a record has none).
    pub schedule: Option<ScheduleDiff>,
    /// The key signals.
    pub signals: Vec<SignalDiff>,
    /// The assertions of both runs.
    pub assertions: Vec<AssertionDiff>,
    /// Every report metric of either run, in the documented order.
    pub metrics: Vec<MetricDiff>,
    /// The overlay plots written beside `diff.json` (file names in `diff-plots/`).
    pub plots: Vec<String>,
}

/// A key signal: where it is in the record and how it is named.
#[derive(Debug, Clone, Copy)]
pub struct Signal {
    /// Name in the diff.
    pub name: &'static str,
    /// Unit of its values.
    pub unit: &'static str,
    /// The topic it is read from (`/state` or `/timing`, by `seq`).
    pub topic: &'static str,
    /// The field.
    pub field: &'static str,
    /// Multiplies the recorded value (V to kV).
    pub scale: f64,
    /// Differences wrap at ±180° (an angle in degrees).
    pub wraps: bool,
    /// The overlay plot's file name.
    pub plot: &'static str,
}

/// The key signals the diff compares and plots.
pub const SIGNALS: [Signal; 6] = [
    Signal {
        name: "sail angle",
        unit: "deg",
        topic: "/state",
        field: "sail_angle_deg",
        scale: 1.0,
        wraps: false,
        plot: "sail_angle.svg",
    },
    Signal {
        name: "clock angle",
        unit: "deg",
        topic: "/state",
        field: "clock_angle_deg",
        scale: 1.0,
        wraps: true,
        plot: "clock_angle.svg",
    },
    Signal {
        name: "spin rate",
        unit: "rad/s",
        topic: "/state",
        field: "spin_rate_rad_s",
        scale: 1.0,
        wraps: false,
        plot: "spin_rate.svg",
    },
    Signal {
        name: "main tether root tension",
        unit: "N",
        topic: "/state",
        field: "tension_main_root_n",
        scale: 1.0,
        wraps: false,
        plot: "tensions.svg",
    },
    Signal {
        name: "applied voltage",
        unit: "kV",
        topic: "/state",
        field: "voltage_applied_v",
        scale: 1e-3,
        wraps: false,
        plot: "voltages.svg",
    },
    Signal {
        name: "loop latency",
        unit: "µs",
        topic: "/timing",
        field: "loop_latency_us",
        scale: 1.0,
        wraps: false,
        plot: "loop_latency.svg",
    },
];

/// One control tick of a signal: its simulated time, s, and its values (one, or one per
/// tether).
#[derive(Debug, Clone, PartialEq)]
pub struct SignalSample {
    /// Simulated time, s.
    pub t_s: f64,
    /// The values, in the signal's unit.
    pub values: Vec<f64>,
}

impl Signal {
    /// The signal's samples in `record` by control tick (ticks where it is null are left out).
    pub fn samples(&self, record: &RunRecord) -> BTreeMap<u64, SignalSample> {
        let mut out = BTreeMap::new();
        for m in record.topic(self.topic) {
            let (Some(seq), Some(t_s)) = (
                m.get("seq").and_then(Value::as_u64),
                m.get("t_s").and_then(Value::as_f64),
            ) else {
                continue;
            };
            let values: Vec<f64> = match m.get(self.field) {
                Some(Value::Array(a)) => a.iter().filter_map(Value::as_f64).collect(),
                Some(v) => v.as_f64().into_iter().collect(),
                None => Vec::new(),
            };
            if !values.is_empty() {
                let values = values.into_iter().map(|v| v * self.scale).collect();
                out.insert(seq, SignalSample { t_s, values });
            }
        }
        out
    }

    fn difference(&self, a: f64, b: f64) -> f64 {
        let d = b - a;
        if self.wraps {
            (d + 180.0).rem_euclid(360.0) - 180.0
        } else {
            d
        }
    }

    fn compare(&self, a: &RunRecord, b: &RunRecord) -> SignalDiff {
        let (x, y) = (self.samples(a), self.samples(b));
        let mut diff = SignalDiff {
            signal: self.name,
            unit: self.unit,
            compared_ticks: 0,
            max_abs_difference: None,
            at_tick: None,
            at_t_s: None,
            a: None,
            b: None,
            tether: None,
        };
        for (tick, p) in &x {
            let Some(q) = y.get(tick) else { continue };
            diff.compared_ticks += 1;
            for (i, (&u, &v)) in p.values.iter().zip(&q.values).enumerate() {
                let d = self.difference(u, v).abs();
                if diff.max_abs_difference.is_none_or(|m| d > m) {
                    diff.max_abs_difference = Some(d);
                    diff.at_tick = Some(*tick);
                    diff.at_t_s = Some(p.t_s);
                    diff.a = Some(u);
                    diff.b = Some(v);
                    diff.tether = (p.values.len() > 1).then_some(i + 1);
                }
            }
        }
        diff
    }
}

/// The physics and control metrics (they decide a loose comparison); the rest is timing and
/// bookkeeping of the machine.
pub fn is_physics_metric(key: &str) -> bool {
    ["stability.", "control.", "hub.", "estimator."]
        .iter()
        .any(|p| key.starts_with(p))
}

/// The metrics of a run by report key: the record's `/metrics` message, or its report's
/// (flattened) when the record has none.
fn metrics_of(run: &RunInput) -> BTreeMap<String, Option<f64>> {
    let mut out = BTreeMap::new();
    if let Some(Value::Object(m)) = run.record.topic("/metrics").last() {
        for (k, v) in m {
            out.insert(k.clone(), v.as_f64());
        }
    } else if let Some(report) = &run.report {
        for key in crate::report::keys::all_keys() {
            let value = crate::report::lookup(report, &key);
            out.insert(key, value);
        }
    }
    out
}

fn changed(a: Option<f64>, b: Option<f64>, tolerance: Option<f64>) -> bool {
    match (a, b) {
        (None, None) => false,
        (Some(x), Some(y)) if x.is_nan() && y.is_nan() => false,
        (Some(x), Some(y)) => match tolerance {
            None => x != y,
            Some(tol) => x != y && !((y - x).abs() <= tol * x.abs().max(y.abs())),
        },
        _ => true,
    }
}

/// A run's assertions with their values and verdicts: its report's, or, without a report,
/// the whole-run assertions of the attached scenario evaluated on the record's metrics
/// (windowed ones then have no verdict).
fn assertions_of(
    run: &RunInput,
    metrics: &BTreeMap<String, Option<f64>>,
) -> Vec<(Assertion, Option<f64>, Option<bool>)> {
    let from_report = run
        .report
        .as_ref()
        .and_then(|r| r.get("assertions"))
        .and_then(Value::as_array);
    if let Some(list) = from_report {
        return list
            .iter()
            .filter_map(|v| {
                let assertion = Assertion {
                    metric: v.get("metric")?.as_str()?.to_string(),
                    min: v.get("min").and_then(Value::as_f64),
                    max: v.get("max").and_then(Value::as_f64),
                    window_s: serde_json::from_value(v.get("window_s")?.clone()).ok()?,
                    why: String::new(),
                };
                let value = v.get("value").and_then(Value::as_f64);
                Some((assertion, value, v.get("passed").and_then(Value::as_bool)))
            })
            .collect();
    }
    let Some(text) = run.record.text("scenario.toml") else {
        return Vec::new();
    };
    #[derive(serde::Deserialize)]
    struct Asserts {
        #[serde(default, rename = "assert")]
        assertions: Vec<Assertion>,
    }
    let Ok(parsed) = toml::from_str::<Asserts>(&text) else {
        return Vec::new();
    };
    parsed
        .assertions
        .into_iter()
        .map(|a| {
            if a.window_s.is_some() {
                (a, None, None)
            } else {
                let value = metrics.get(&a.metric).copied().flatten();
                let passed = a.evaluate(value).passed;
                (a, value, Some(passed))
            }
        })
        .collect()
}

fn compare_assertions(
    a: Vec<(Assertion, Option<f64>, Option<bool>)>,
    b: Vec<(Assertion, Option<f64>, Option<bool>)>,
) -> Vec<AssertionDiff> {
    let same = |x: &Assertion, y: &Assertion| {
        x.metric == y.metric && x.min == y.min && x.max == y.max && x.window_s == y.window_s
    };
    let mut out: Vec<AssertionDiff> = a
        .iter()
        .map(|(assertion, value, passed)| {
            let other = b.iter().find(|(y, _, _)| same(assertion, y));
            let (b_value, b_passed) = other.map_or((None, None), |(_, v, p)| (*v, *p));
            AssertionDiff {
                metric: assertion.metric.clone(),
                bound: assertion.bound_text(),
                window_s: assertion.window_s,
                a_value: *value,
                a_passed: *passed,
                b_value,
                b_passed,
                changed: *passed != b_passed,
            }
        })
        .collect();
    for (assertion, value, passed) in &b {
        if !a.iter().any(|(x, _, _)| same(x, assertion)) {
            out.push(AssertionDiff {
                metric: assertion.metric.clone(),
                bound: assertion.bound_text(),
                window_s: assertion.window_s,
                a_value: None,
                a_passed: None,
                b_value: *value,
                b_passed: *passed,
                changed: true,
            });
        }
    }
    out
}

fn compare_schedules(a: &RunRecord, b: &RunRecord) -> Option<ScheduleDiff> {
    let parse = |r: &RunRecord| AppliedSchedule::parse(&r.text("schedule.txt")?, "schedule").ok();
    let (x, y) = (parse(a)?, parse(b)?);
    let safe = |s: &AppliedSchedule| {
        s.entries
            .iter()
            .filter(|e| e.applied == Applied::Safe)
            .count()
    };
    let longest = x.entries.len().max(y.entries.len());
    let first_difference = (0..longest).find_map(|i| {
        let (p, q) = (x.entries.get(i), y.entries.get(i));
        (p != q).then(|| {
            let show = |e: Option<&esail_plant::applied::TickEntry>| {
                e.map_or_else(|| "missing".to_string(), ToString::to_string)
            };
            (i as u64, show(p), show(q))
        })
    });
    Some(ScheduleDiff {
        a_ticks: x.entries.len(),
        b_ticks: y.entries.len(),
        a_safe_ticks: safe(&x),
        b_safe_ticks: safe(&y),
        identical: first_difference.is_none(),
        first_difference,
    })
}

fn side(run: &RunInput) -> RunSide {
    let meta = |k: &str| run.record.metadata.get(k).cloned();
    RunSide {
        label: run.label.clone(),
        scenario: meta("scenario"),
        mode: meta("mode"),
        replay: meta("replay"),
        verdict: run
            .report
            .as_ref()
            .and_then(|r| r.get("run")?.get("verdict")?.as_str().map(str::to_string)),
        messages: COMPARED_TOPICS
            .iter()
            .map(|t| (t.to_string(), run.record.topic(t).len()))
            .collect(),
    }
}

impl RunDiff {
    /// Compares run `b` with run `a`; `tolerance`: see [`RunDiff::tolerance`].
    pub fn compare(a: &RunInput, b: &RunInput, tolerance: Option<f64>) -> RunDiff {
        let per_topic = divergences(&a.record, &b.record);
        let first_divergence = per_topic
            .iter()
            .flatten()
            .min_by_key(|d| (d.tick, COMPARED_TOPICS.iter().position(|t| *t == d.topic)))
            .cloned();
        let physics_identical = first_divergence.is_none();
        let (ma, mb) = (metrics_of(a), metrics_of(b));
        let mut keys = crate::report::keys::all_keys();
        for k in ma.keys().chain(mb.keys()) {
            if !keys.contains(k) {
                keys.push(k.clone());
            }
        }
        let metrics: Vec<MetricDiff> = keys
            .into_iter()
            .filter(|k| ma.contains_key(k) || mb.contains_key(k))
            .map(|key| {
                let (x, y) = (
                    ma.get(&key).copied().flatten(),
                    mb.get(&key).copied().flatten(),
                );
                MetricDiff {
                    changed: changed(x, y, tolerance),
                    difference: x.zip(y).map(|(x, y)| y - x),
                    physics: is_physics_metric(&key),
                    a: x,
                    b: y,
                    key,
                }
            })
            .collect();
        let loose_same = tolerance.is_some() && !metrics.iter().any(|m| m.physics && m.changed);
        RunDiff {
            a: side(a),
            b: side(b),
            tolerance,
            physics_identical,
            identical: physics_identical || loose_same,
            first_divergence,
            divergences: COMPARED_TOPICS
                .iter()
                .zip(per_topic)
                .map(|(t, d)| (t.to_string(), d))
                .collect(),
            schedule: compare_schedules(&a.record, &b.record),
            signals: SIGNALS
                .iter()
                .map(|s| s.compare(&a.record, &b.record))
                .collect(),
            assertions: compare_assertions(assertions_of(a, &ma), assertions_of(b, &mb)),
            metrics,
            plots: Vec::new(),
        }
    }

    /// The exit status of `esail-bench diff`: 0 identical, 1 different.
    pub fn exit_code(&self) -> i32 {
        i32::from(if self.identical {
            esail_bus::exit::SUCCESS
        } else {
            esail_bus::exit::FAILED
        })
    }

    /// The metrics whose values changed.
    pub fn changed_metrics(&self) -> impl Iterator<Item = &MetricDiff> {
        self.metrics.iter().filter(|m| m.changed)
    }
}

#[cfg(test)]
mod tests;
