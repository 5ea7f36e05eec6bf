//! esail-bench: the harness that runs scripted scenarios against the plant, estimator and
//! controller processes, measures timing and stability, records MCAP and writes a report.
//!
//! The library holds everything that is not IO, so it is tested on synthetic data:
//!
//! | module | what |
//! |---|---|
//! | [`scenario`] | scenario files (docs/scenarios.md): parsing, validation, the timeline |
//! | [`metrics`] | HDR timing histograms and hops, truth geometry, stability, control, windows |
//! | [`record`] | the MCAP recorder thread (JSON schema + JSON, zstd chunks) |
//! | [`report`] | the report keys (docs/report.md), `report.json`, the terminal summary |
//! | [`plots`] | SVG plots (plotters; no system fonts needed) |
//! | [`html`] | self-contained HTML pages (`report.html`): sections of tables and SVG images |
//! | [`sweep`] | parameter sweeps: keys set by dotted path, the plan, the table of results |
//! | [`margin`] | the margin search: bracketing and bisection of one fault's magnitude |
//! | [`replay`] | reading a record back, what a replay needs, the bit-for-bit comparison |
//! | [`diff`] | the comparison of two runs (`esail-bench diff`, `diff.json`) |
//!
//! The `esail-bench` binary wires it to the processes: `check`, `run`, `calibrate`, `validate`,
//! `sweep`, `margin`, `budget`, `replay`, `diff`, `traj design` (trajectory plots: [`plots::trajectory`]).
//!
//! ```
//! use esail_bench::metrics::{Metrics, MetricsParams, truth::synthetic_state};
//! use esail_bench::report::{complete, keys, nest};
//! use glam::DVec3;
//! // Feed plant states (here a synthetic flat sail) to the metrics...
//! let mut metrics = Metrics::new(MetricsParams::example(), None);
//! let state = synthetic_state(12, 1e4, DVec3::X, 0.004, 0.0, DVec3::new(1.5e11, 0.0, 0.0));
//! metrics.on_state(&state);
//! // ...and read every documented report key.
//! let mut values = metrics.values();
//! complete(&mut values);
//! assert_eq!(values.len(), keys::all_keys().len());
//! let report = nest(&values);
//! assert!(report["stability"]["adjacent_dev_max_deg"].as_f64().unwrap() < 1e-9);
//! ```
#![warn(missing_docs)]

pub mod diff;
pub mod files;
pub mod html;
pub mod margin;
pub mod metrics;
pub mod plots;
pub mod record;
pub mod replay;
pub mod report;
pub mod scenario;
pub mod sweep;
