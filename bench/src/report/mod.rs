//! The report of a run: every metric under a stable name, the assertions and their verdicts.

pub mod keys;
