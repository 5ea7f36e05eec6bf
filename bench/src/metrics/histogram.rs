//! Latency histograms (HDR, 3 significant digits, 1 ns to 100 s) and their report statistics.

use crate::report::keys::HIST_STATS;
use hdrhistogram::Histogram;

/// Highest value a histogram holds, ns; larger values are recorded as this (and still count
/// in `over_10ms`).
const HIGHEST_NS: u64 = 100_000_000_000;

/// A histogram of durations in nanoseconds, reported in microseconds.
#[derive(Debug, Clone)]
pub struct LatencyHistogram {
    hist: Histogram<u64>,
    over_100us: u64,
    over_1ms: u64,
    over_10ms: u64,
}

impl Default for LatencyHistogram {
    fn default() -> Self {
        LatencyHistogram::new()
    }
}

impl LatencyHistogram {
    /// An empty histogram (allocates once; recording never allocates).
    pub fn new() -> Self {
        LatencyHistogram {
            hist: Histogram::new_with_bounds(1, HIGHEST_NS, 3).expect("valid histogram bounds"),
            over_100us: 0,
            over_1ms: 0,
            over_10ms: 0,
        }
    }

    /// Record one duration, ns (values above 100 s are recorded as 100 s).
    pub fn record_ns(&mut self, value_ns: u64) {
        self.hist.saturating_record(value_ns.max(1));
        self.over_100us += u64::from(value_ns > 100_000);
        self.over_1ms += u64::from(value_ns > 1_000_000);
        self.over_10ms += u64::from(value_ns > 10_000_000);
    }

    /// Number of values recorded.
    pub fn len(&self) -> u64 {
        self.hist.len()
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.hist.is_empty()
    }

    /// The value at a quantile in [0, 1], µs (`None` when empty).
    pub fn quantile_us(&self, q: f64) -> Option<f64> {
        (!self.is_empty()).then(|| self.hist.value_at_quantile(q) as f64 / 1e3)
    }

    /// The statistic `stat` (one of [`HIST_STATS`]); durations in µs, counts as numbers.
    /// `None` for a duration statistic of an empty histogram.
    pub fn stat(&self, stat: &str) -> Option<f64> {
        match stat {
            "count" => Some(self.len() as f64),
            "over_100us" => Some(self.over_100us as f64),
            "over_1ms" => Some(self.over_1ms as f64),
            "over_10ms" => Some(self.over_10ms as f64),
            "mean" => (!self.is_empty()).then(|| self.hist.mean() / 1e3),
            "max" => (!self.is_empty()).then(|| self.hist.max() as f64 / 1e3),
            "p50" => self.quantile_us(0.5),
            "p90" => self.quantile_us(0.9),
            "p99" => self.quantile_us(0.99),
            "p999" => self.quantile_us(0.999),
            _ => None,
        }
    }

    /// Every statistic of [`HIST_STATS`] as `(stat, value)`.
    pub fn stats(&self) -> impl Iterator<Item = (&'static str, Option<f64>)> + '_ {
        HIST_STATS.iter().map(|&s| (s, self.stat(s)))
    }

    /// `(upper edge µs, count)` of log-spaced buckets (factor 2 from 1 µs), for plots.
    pub fn log_buckets(&self) -> Vec<(f64, u64)> {
        if self.is_empty() {
            return Vec::new();
        }
        self.hist
            .iter_log(1000, 2.0)
            .map(|v| {
                (
                    v.value_iterated_to() as f64 / 1e3,
                    v.count_since_last_iteration(),
                )
            })
            .collect()
    }

    /// Add every value of another histogram.
    pub fn merge(&mut self, other: &LatencyHistogram) {
        self.hist.add(&other.hist).expect("same bounds");
        self.over_100us += other.over_100us;
        self.over_1ms += other.over_1ms;
        self.over_10ms += other.over_10ms;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_of_a_uniform_ramp() {
        let mut h = LatencyHistogram::new();
        for us in 1..=1000u64 {
            h.record_ns(us * 1000);
        }
        assert_eq!(h.stat("count"), Some(1000.0));
        let p50 = h.stat("p50").unwrap();
        let p99 = h.stat("p99").unwrap();
        assert!((p50 - 500.0).abs() <= 1.0, "{p50}");
        assert!((p99 - 990.0).abs() <= 1.0, "{p99}");
        assert!((h.stat("max").unwrap() - 1000.0).abs() <= 1.0);
        assert_eq!(h.stat("over_100us"), Some(900.0));
        assert_eq!(h.stat("over_1ms"), Some(0.0));
        let total: u64 = h.log_buckets().iter().map(|b| b.1).sum();
        assert_eq!(total, 1000);
    }

    #[test]
    fn empty_histogram_has_counts_but_no_durations() {
        let h = LatencyHistogram::new();
        assert_eq!(h.stat("count"), Some(0.0));
        assert_eq!(h.stat("p99"), None);
        assert_eq!(h.stat("mean"), None);
        assert!(h.log_buckets().is_empty());
    }

    #[test]
    fn huge_values_saturate_and_still_count() {
        let mut h = LatencyHistogram::new();
        h.record_ns(u64::MAX);
        assert_eq!(h.stat("over_10ms"), Some(1.0));
        assert!(h.stat("max").unwrap() >= 99e6);
    }
}
