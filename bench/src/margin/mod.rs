//! The margin search (docs/timing-budget.md): the largest magnitude of one fault at which
//! every assertion of a scenario still holds, by bracketing and bisection on a grid of whole
//! resolution steps. No IO: the `esail-bench margin` command runs the points this asks for.
//!
//! ```
//! use esail_bench::margin::{Search, SearchEnd};
//! // The scenario holds up to 13 steps of the fault (and fails from 14), 100 steps at most.
//! let mut search = Search::new(100);
//! while let Some(steps) = search.next() {
//!     search.record(steps, steps <= 13);
//! }
//! assert_eq!(search.end(), Some(SearchEnd::Margin { last_pass: 13, first_fail: 14 }));
//! ```

mod fault;

pub use fault::{FaultKind, FaultTarget, toml_magnitude};

use serde::{Deserialize, Serialize};

/// Where the search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "end")]
pub enum SearchEnd {
    /// The scenario fails with no fault at all: there is no margin to find.
    FailsWithoutFault,
    /// Every magnitude up to the maximum passed: the margin is at least the maximum.
    HoldsUpToMax {
        /// The maximum, steps.
        max: u64,
    },
    /// The edge: passes at `last_pass`, fails at `first_fail = last_pass + 1`, steps.
    Margin {
        /// Largest passing magnitude, steps.
        last_pass: u64,
        /// Smallest failing magnitude found, steps.
        first_fail: u64,
    },
}

/// Bracketing (0, then 1, 2, 4, ... steps up to the maximum) until a magnitude fails, then
/// bisection between the last pass and the first failure down to one step. It assumes the
/// verdict is monotone in the magnitude (passes below the edge, fails above); a pass above a
/// recorded failure is kept in the trail but does not move the edge.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Search {
    max: u64,
    last_pass: Option<u64>,
    first_fail: Option<u64>,
    baseline_failed: bool,
}

impl Search {
    /// A search over 0..=`max` steps.
    pub fn new(max: u64) -> Self {
        Search {
            max,
            last_pass: None,
            first_fail: None,
            baseline_failed: false,
        }
    }

    /// The magnitude to run next, steps; `None` when the search has ended.
    pub fn next(&self) -> Option<u64> {
        if self.baseline_failed {
            return None;
        }
        let Some(lo) = self.last_pass else {
            return Some(0);
        };
        match self.first_fail {
            None if lo >= self.max => None,
            None => Some(if lo == 0 { 1 } else { (lo * 2).min(self.max) }),
            Some(hi) if hi - lo <= 1 => None,
            Some(hi) => Some(lo + (hi - lo) / 2),
        }
    }

    /// The verdict of a run at `steps`.
    pub fn record(&mut self, steps: u64, passed: bool) {
        if steps == 0 && !passed {
            self.baseline_failed = true;
        } else if passed {
            if self.first_fail.is_none_or(|hi| steps < hi) {
                self.last_pass = Some(self.last_pass.map_or(steps, |lo| lo.max(steps)));
            }
        } else if self.last_pass.is_none_or(|lo| steps > lo) {
            self.first_fail = Some(self.first_fail.map_or(steps, |hi| hi.min(steps)));
        }
    }

    /// How the search ended (`None`: not yet).
    pub fn end(&self) -> Option<SearchEnd> {
        if self.baseline_failed {
            return Some(SearchEnd::FailsWithoutFault);
        }
        if self.next().is_some() {
            return None;
        }
        let lo = self.last_pass.expect("the baseline passed");
        Some(match self.first_fail {
            None => SearchEnd::HoldsUpToMax { max: lo },
            Some(hi) => SearchEnd::Margin {
                last_pass: lo,
                first_fail: hi,
            },
        })
    }
}

/// Whether a magnitude passes given its repeated runs: at least `pass_fraction` of them
/// passed (realtime runs differ from run to run; lockstep ones repeat once).
pub fn passes(passed: usize, runs: usize, pass_fraction: f64) -> bool {
    runs > 0 && passed as f64 >= pass_fraction * runs as f64 - 1e-9
}

#[cfg(test)]
mod tests {
    use super::*;

    fn search_with_edge(edge: Option<u64>, max: u64) -> (Option<SearchEnd>, usize) {
        let mut s = Search::new(max);
        let mut runs = 0;
        while let Some(steps) = s.next() {
            runs += 1;
            assert!(steps <= max);
            s.record(steps, edge.is_none_or(|e| steps <= e));
            assert!(runs < 100, "the search does not end");
        }
        (s.end(), runs)
    }

    #[test]
    fn finds_every_edge_exactly_in_logarithmic_runs() {
        for max in [1, 2, 7, 100, 1000] {
            for edge in 0..max {
                let (end, runs) = search_with_edge(Some(edge), max);
                assert_eq!(
                    end,
                    Some(SearchEnd::Margin {
                        last_pass: edge,
                        first_fail: edge + 1
                    }),
                    "max {max} edge {edge}"
                );
                let bound = 2 * (64 - max.leading_zeros()) as usize + 2;
                assert!(
                    runs <= bound,
                    "max {max} edge {edge}: {runs} runs > {bound}"
                );
            }
        }
    }

    #[test]
    fn a_scenario_that_never_fails_holds_up_to_the_maximum() {
        assert_eq!(
            search_with_edge(None, 50).0,
            Some(SearchEnd::HoldsUpToMax { max: 50 })
        );
    }

    #[test]
    fn a_failing_baseline_ends_the_search_at_once() {
        let mut s = Search::new(10);
        assert_eq!(s.next(), Some(0));
        s.record(0, false);
        assert_eq!(s.next(), None);
        assert_eq!(s.end(), Some(SearchEnd::FailsWithoutFault));
    }

    #[test]
    fn a_pass_above_a_failure_does_not_move_the_edge() {
        let mut s = Search::new(16);
        s.record(0, true);
        s.record(1, true);
        s.record(2, false);
        s.record(8, true);
        assert_eq!(
            s.end(),
            Some(SearchEnd::Margin {
                last_pass: 1,
                first_fail: 2
            })
        );
    }

    #[test]
    fn pass_fraction() {
        assert!(passes(3, 3, 1.0));
        assert!(!passes(2, 3, 1.0));
        assert!(passes(2, 3, 2.0 / 3.0));
        assert!(!passes(0, 0, 0.0));
    }
}
