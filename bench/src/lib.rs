//! esail-bench: the harness that runs scripted scenarios against the plant, estimator and
//! controller processes, measures timing and stability, records MCAP and writes a report.
//!
//! The library holds everything that is not IO: scenario files ([`scenario`]), the report's
//! metric names ([`report::keys`]). The `esail-bench` binary wires it to the processes.
//!
//! ```
//! use esail_bench::report::keys;
//! assert!(keys::is_documented("timing.loop_latency_us.p99"));
//! ```
#![warn(missing_docs)]

pub mod metrics;
pub mod plots;
pub mod record;
pub mod report;
pub mod scenario;
