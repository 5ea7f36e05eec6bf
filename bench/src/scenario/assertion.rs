//! `[[assert]]`: a bound on a documented report key, over the whole run or a window.

use serde::{Deserialize, Serialize};

/// One assertion of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct Assertion {
    /// A documented report key (docs/report.md), for example `control.sail_angle_error_deg`.
    pub metric: String,
    /// The metric must be at most this (default: no upper bound).
    #[serde(default)]
    pub max: Option<f64>,
    /// The metric must be at least this (default: no lower bound).
    #[serde(default)]
    pub min: Option<f64>,
    /// `[from, to]` of simulated time, s: the metric is computed from the samples in this
    /// window only, and "final" values are those at its end (default: the whole run).
    #[serde(default)]
    pub window_s: Option<[f64; 2]>,
    /// Why the bound holds, for the report (default empty).
    #[serde(default)]
    pub why: String,
}

/// What an assertion found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AssertionOutcome {
    /// The assertion.
    #[serde(flatten)]
    pub assertion: Assertion,
    /// The value of the metric (`None` when the run gives it no value, for example a settling
    /// time when the error never settled).
    pub value: Option<f64>,
    /// Whether the bound holds (a missing value never holds).
    pub passed: bool,
}

impl Assertion {
    /// Evaluate against the metric's value.
    pub fn evaluate(&self, value: Option<f64>) -> AssertionOutcome {
        let passed = match value {
            Some(v) if v.is_finite() => {
                self.max.is_none_or(|max| v <= max) && self.min.is_none_or(|min| v >= min)
            }
            _ => false,
        };
        AssertionOutcome {
            assertion: self.clone(),
            value,
            passed,
        }
    }

    /// The bound as text, `a <= metric <= b`.
    pub fn bound_text(&self) -> String {
        match (self.min, self.max) {
            (Some(lo), Some(hi)) => format!("{lo} <= {} <= {hi}", self.metric),
            (Some(lo), None) => format!("{} >= {lo}", self.metric),
            (None, Some(hi)) => format!("{} <= {hi}", self.metric),
            (None, None) => self.metric.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assertion(min: Option<f64>, max: Option<f64>) -> Assertion {
        Assertion {
            metric: "control.sail_angle_error_deg".into(),
            max,
            min,
            window_s: None,
            why: String::new(),
        }
    }

    #[test]
    fn bounds_are_inclusive_and_missing_values_fail() {
        let a = assertion(Some(1.0), Some(2.0));
        assert!(a.evaluate(Some(1.0)).passed);
        assert!(a.evaluate(Some(2.0)).passed);
        assert!(!a.evaluate(Some(2.0001)).passed);
        assert!(!a.evaluate(Some(0.5)).passed);
        assert!(!a.evaluate(None).passed);
        assert!(!a.evaluate(Some(f64::NAN)).passed);
        assert!(assertion(None, Some(3.0)).evaluate(Some(-1e9)).passed);
    }
}
