//! The report of a run: every metric under a stable name ([`keys`], docs/report.md), the
//! assertions with their values and verdicts, the environment, and a terminal summary.
//!
//! ```
//! use esail_bench::report::{complete, nest};
//! let mut values = esail_bench::metrics::MetricValues::new();
//! values.insert("timing.loop_latency_us.p99".into(), Some(42.0));
//! complete(&mut values);
//! let json = nest(&values);
//! assert_eq!(json["timing"]["loop_latency_us"]["p99"], 42.0);
//! assert!(json["control"]["settling_time_s"].is_null());
//! ```

pub mod keys;
mod page;
mod summary;

use crate::metrics::MetricValues;
use crate::metrics::histogram::LatencyHistogram;
use crate::scenario::{AssertionOutcome, Scenario};
use serde::Serialize;
use serde_json::{Map, Value, json};

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// Every assertion held (exit 0).
    Pass,
    /// An assertion failed, or a child crashed under `on-crash = "fail"` (exit 1).
    Fail,
    /// Stopped by SIGINT/SIGTERM (exit 130).
    Interrupted,
}

impl Verdict {
    /// The process exit code of this verdict.
    pub fn exit_code(self) -> i32 {
        match self {
            Verdict::Pass => i32::from(esail_bus::exit::SUCCESS),
            Verdict::Fail => i32::from(esail_bus::exit::FAILED),
            Verdict::Interrupted => i32::from(esail_bus::exit::INTERRUPTED),
        }
    }
}

/// The whole report.
#[derive(Debug, Clone)]
pub struct Report {
    /// The scenario that ran.
    pub scenario: ScenarioInfo,
    /// Run identity, verdict and notes.
    pub run: RunInfo,
    /// The machine (kernel, CPU, governor, what real-time settings were granted).
    pub environment: Value,
    /// Every documented key (see [`complete`]).
    pub metrics: MetricValues,
    /// The assertions, evaluated.
    pub assertions: Vec<AssertionOutcome>,
}

/// What the report says about the scenario.
#[derive(Debug, Clone, Serialize)]
pub struct ScenarioInfo {
    /// `name`.
    pub name: String,
    /// The file.
    pub file: String,
    /// `mode`.
    pub mode: String,
    /// `duration-s`.
    pub duration_s: f64,
    /// `rtf`.
    pub rtf: f64,
    /// `control-hz`.
    pub control_hz: f64,
    /// `actuation-delay-ticks`.
    pub actuation_delay_ticks: u32,
    /// `controller.law` (or `command ...` for a controller of your own).
    pub law: String,
}

impl ScenarioInfo {
    /// The report's view of a scenario.
    pub fn of(s: &Scenario) -> Self {
        ScenarioInfo {
            name: s.name.clone(),
            file: s.file.display().to_string(),
            mode: s.mode.as_str().into(),
            duration_s: s.duration_s,
            rtf: s.rtf,
            control_hz: s.control_hz,
            actuation_delay_ticks: s.actuation_delay_ticks,
            law: s.controller.label(),
        }
    }
}

/// Identity and outcome of a run.
#[derive(Debug, Clone, Serialize)]
pub struct RunInfo {
    /// The iceoryx2 run prefix.
    pub prefix: String,
    /// The run id in every header.
    pub run_id: u64,
    /// The scenario's `seed` (of the timing-fault draws).
    pub seed: u64,
    /// The verdict.
    pub verdict: Verdict,
    /// The exit code of `esail-bench run`.
    pub exit_code: i32,
    /// Crashes, restarts, refused real-time settings, interruptions, in order.
    pub notes: Vec<String>,
}

/// The assertions of `scenario`, evaluated: an assertion with a `window-s` on that window's
/// values (`windows`), else on the whole run's (`values`).
pub fn evaluate_assertions(
    scenario: &Scenario,
    values: &MetricValues,
    windows: &[([f64; 2], MetricValues)],
) -> Vec<AssertionOutcome> {
    scenario
        .assertions
        .iter()
        .map(|a| {
            let window = a
                .window_s
                .and_then(|w| windows.iter().find(|(ww, _)| *ww == w));
            let value = window
                .and_then(|(_, v)| v.get(&a.metric).copied())
                .unwrap_or_else(|| values.get(&a.metric).copied().flatten());
            a.evaluate(value)
        })
        .collect()
}

/// Insert `None` for every documented key that `values` lacks, so a report always holds
/// every key of docs/report.md.
pub fn complete(values: &mut MetricValues) {
    for key in keys::all_keys() {
        values.entry(key).or_insert(None);
    }
}

/// The keys of a histogram group: `<group>.<stat>` for each statistic.
pub fn histogram_values(group: &str, hist: &LatencyHistogram, into: &mut MetricValues) {
    for (stat, value) in hist.stats() {
        into.insert(format!("{group}.{stat}"), value);
    }
}

/// Add the `timing.ratio.*` keys: the run's statistic over the floor's.
pub fn add_ratios(values: &mut MetricValues) {
    let ratio = |v: &MetricValues, run: &str, floor: &str| match (v.get(run), v.get(floor)) {
        (Some(Some(r)), Some(Some(f))) if *f > 0.0 => Some(r / f),
        _ => None,
    };
    let pairs = [
        (
            "timing.ratio.tick_lateness_p99",
            "timing.tick_lateness_us.p99",
            "timing.floor.tick_lateness_us.p99",
        ),
        (
            "timing.ratio.loop_latency_p50",
            "timing.loop_latency_us.p50",
            "timing.floor.loop_latency_us.p50",
        ),
        (
            "timing.ratio.loop_latency_p99",
            "timing.loop_latency_us.p99",
            "timing.floor.loop_latency_us.p99",
        ),
        (
            "timing.ratio.loop_latency_raw_p50",
            "timing.loop_latency_us.p50",
            "timing.floor.raw.loop_latency_us.p50",
        ),
        (
            "timing.ratio.loop_latency_raw_p99",
            "timing.loop_latency_us.p99",
            "timing.floor.raw.loop_latency_us.p99",
        ),
        (
            "timing.ratio.echo_raw_p50",
            "timing.floor.loop_latency_us.p50",
            "timing.floor.raw.loop_latency_us.p50",
        ),
    ];
    for (key, run, floor) in pairs {
        let r = ratio(values, run, floor);
        values.insert(key.into(), r);
    }
}

/// Dotted keys to nested JSON objects (`None` becomes `null`).
pub fn nest(values: &MetricValues) -> Value {
    let mut root = Map::new();
    for (key, value) in values {
        let mut parts = key.split('.').peekable();
        let mut node = &mut root;
        while let Some(part) = parts.next() {
            if parts.peek().is_none() {
                node.insert(part.to_string(), value.map_or(Value::Null, |v| json!(v)));
            } else {
                let child = node
                    .entry(part.to_string())
                    .or_insert_with(|| Value::Object(Map::new()));
                node = child
                    .as_object_mut()
                    .expect("no key is a prefix of another");
            }
        }
    }
    Value::Object(root)
}

/// The value of `key` in a nested report (`None` when absent or null).
pub fn lookup(report: &Value, key: &str) -> Option<f64> {
    key.split('.')
        .try_fold(report, |node, part| node.get(part))
        .and_then(Value::as_f64)
}

impl Report {
    /// `report.json`: `scenario`, `run`, `environment`, `assertions`, then every metric
    /// section (`timing`, `stability`, `control`, ...) nested by the dots of its key.
    pub fn to_json(&self) -> Value {
        let mut root = match nest(&self.metrics) {
            Value::Object(m) => m,
            _ => unreachable!("nest returns an object"),
        };
        root.insert("scenario".into(), json!(self.scenario));
        root.insert("run".into(), {
            let mut run = serde_json::to_value(&self.run).expect("serializable");
            if let (Value::Object(run), Some(Value::Object(metrics))) = (&mut run, root.get("run"))
            {
                run.extend(metrics.clone());
            }
            run
        });
        root.insert("environment".into(), self.environment.clone());
        root.insert("assertions".into(), json!(self.assertions));
        Value::Object(root)
    }

    /// The short terminal summary.
    pub fn summary_text(&self) -> String {
        summary::text(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_documented_key_nests_without_conflict_and_reads_back() {
        let mut values = MetricValues::new();
        for (i, key) in keys::all_keys().into_iter().enumerate() {
            values.insert(key, Some(i as f64));
        }
        let json = nest(&values);
        for (i, key) in keys::all_keys().iter().enumerate() {
            assert_eq!(lookup(&json, key), Some(i as f64), "{key}");
        }
    }

    #[test]
    fn ratios_divide_the_run_by_the_floor() {
        let mut v = MetricValues::new();
        v.insert("timing.loop_latency_us.p99".into(), Some(60.0));
        v.insert("timing.floor.loop_latency_us.p99".into(), Some(40.0));
        v.insert("timing.tick_lateness_us.p99".into(), Some(10.0));
        v.insert("timing.floor.tick_lateness_us.p99".into(), Some(0.0));
        add_ratios(&mut v);
        assert_eq!(v["timing.ratio.loop_latency_p99"], Some(1.5));
        assert_eq!(v["timing.ratio.tick_lateness_p99"], None);
        assert_eq!(v["timing.ratio.loop_latency_p50"], None);
    }
}
