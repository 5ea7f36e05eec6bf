//! The keys of the timing-fault events (`delay`, `jitter`, `drop`, `stale`, `slow-compute`):
//! the streams, the delay distributions and the measured profiles read from an earlier
//! run's report.json, turned into the [`esail_bus::faults`] windows the processes realise.

use super::ScenarioError;
use esail_bus::faults::{Distribution, FaultStream};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A stream a timing fault applies to (key `stream`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TimingStream {
    /// Plant state (faults realised at the estimator's input).
    State,
    /// Estimate (at the controller's input).
    Estimate,
    /// Command (at the plant's input).
    Command,
}

impl TimingStream {
    /// The bus's name of the stream.
    pub fn bus(self) -> FaultStream {
        match self {
            TimingStream::State => FaultStream::State,
            TimingStream::Estimate => FaultStream::Estimate,
            TimingStream::Command => FaultStream::Command,
        }
    }
}

/// A distribution of a random delay (key `distribution`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DistributionName {
    /// `min-*`, `max-*`.
    Uniform,
    /// `mean-*`, `std-*` (truncated at 0).
    Normal,
    /// `mean-*`.
    Exponential,
    /// `from-report`, `hop`: the percentiles of a latency histogram of an earlier run.
    Empirical,
}

/// The keys of a distribution as written, in the unit `unit` ("ms" or "us").
#[derive(Debug, Clone, Copy)]
pub struct DistributionKeys<'a> {
    /// `distribution`.
    pub name: DistributionName,
    /// `min-<unit>`.
    pub min: Option<f64>,
    /// `max-<unit>`.
    pub max: Option<f64>,
    /// `mean-<unit>`.
    pub mean: Option<f64>,
    /// `std-<unit>`.
    pub std: Option<f64>,
    /// The percentiles p50, p90, p99, p999 read from `from-report` (in `unit`).
    pub profile: Option<[f64; 4]>,
    /// "ms" or "us".
    pub unit: &'a str,
}

/// A key of an event that is wrong: the key (relative to the event), what it must hold and
/// what it holds.
pub type KeyProblem = (String, String, String);

impl DistributionKeys<'_> {
    /// The distribution, or the first key that is wrong.
    pub fn resolve(&self) -> Result<Distribution, KeyProblem> {
        let u = self.unit;
        let given = [
            (format!("min-{u}"), self.min),
            (format!("max-{u}"), self.max),
            (format!("mean-{u}"), self.mean),
            (format!("std-{u}"), self.std),
        ];
        let (needed, name): (&[usize], &str) = match self.name {
            DistributionName::Uniform => (&[0, 1], "uniform"),
            DistributionName::Normal => (&[2, 3], "normal"),
            DistributionName::Exponential => (&[2], "exponential"),
            DistributionName::Empirical => (&[], "empirical"),
        };
        for (i, (key, value)) in given.iter().enumerate() {
            match (needed.contains(&i), value) {
                (true, None) => {
                    return Err((
                        key.clone(),
                        format!("a value (distribution {name} needs it)"),
                        "nothing".into(),
                    ));
                }
                (false, Some(v)) => {
                    return Err((
                        key.clone(),
                        format!("no such key for distribution {name}"),
                        v.to_string(),
                    ));
                }
                (true, Some(v)) if !v.is_finite() || (*v < 0.0 && i != 2) => {
                    return Err((
                        key.clone(),
                        format!("a finite value >= 0, {u}"),
                        v.to_string(),
                    ));
                }
                _ => {}
            }
        }
        let v = |i: usize| given[i].1.unwrap_or(0.0);
        Ok(match self.name {
            DistributionName::Uniform => {
                if v(0) > v(1) {
                    return Err((
                        given[1].0.clone(),
                        format!("max-{u} >= min-{u} = {}", v(0)),
                        v(1).to_string(),
                    ));
                }
                Distribution::Uniform {
                    min: v(0),
                    max: v(1),
                }
            }
            DistributionName::Normal => Distribution::Normal {
                mean: v(2),
                std: v(3),
            },
            DistributionName::Exponential => {
                if v(2) <= 0.0 {
                    return Err((
                        given[2].0.clone(),
                        format!("a mean > 0, {u}"),
                        v(2).to_string(),
                    ));
                }
                Distribution::Exponential { mean: v(2) }
            }
            DistributionName::Empirical => match self.profile {
                Some(percentiles) => Distribution::Empirical { percentiles },
                None => {
                    return Err((
                        "from-report".into(),
                        "a report.json and a `hop` (distribution empirical)".into(),
                        "nothing".into(),
                    ));
                }
            },
        })
    }
}

/// The percentiles p50, p90, p99, p999 (µs) of the latency histogram `hop` (a report key such
/// as `timing.hop.controller_to_plant_us`) of the report at `report` (relative to the
/// scenario's directory). `key` names the event in errors.
pub fn read_profile_us(
    scenario: &Path,
    key: &str,
    report: &str,
    hop: Option<&str>,
) -> Result<[f64; 4], ScenarioError> {
    let dir = scenario.parent().unwrap_or(Path::new("."));
    let path = dir.join(report);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        ScenarioError::invalid(
            scenario,
            format!("{key}.from-report"),
            "a readable report.json of an earlier run",
            format!("{}: {e}", path.display()),
        )
    })?;
    let json: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        ScenarioError::invalid(
            scenario,
            format!("{key}.from-report"),
            "a report.json (JSON)",
            format!("{}: {e}", path.display()),
        )
    })?;
    let Some(hop) = hop else {
        return Err(ScenarioError::invalid(
            scenario,
            format!("{key}.hop"),
            "a latency histogram key of the report, e.g. \"timing.hop.controller_to_plant_us\"",
            "nothing",
        ));
    };
    let group = hop.split('.').try_fold(&json, |v, part| v.get(part));
    let mut percentiles = [0.0; 4];
    for (p, stat) in percentiles.iter_mut().zip(["p50", "p90", "p99", "p999"]) {
        match group.and_then(|g| g.get(stat)).and_then(|x| x.as_f64()) {
            Some(x) if x.is_finite() && x >= 0.0 => *p = x,
            _ => {
                return Err(ScenarioError::invalid(
                    scenario,
                    format!("{key}.hop"),
                    format!(
                        "a latency histogram of {} with a value for {stat}",
                        path.display()
                    ),
                    format!("{hop:?}"),
                ));
            }
        }
    }
    // HDR percentiles never decrease; a hand-made file might.
    for i in 1..4 {
        percentiles[i] = percentiles[i].max(percentiles[i - 1]);
    }
    Ok(percentiles)
}
