//! End-to-end support for esail-bench: the closed loop in one process (no IPC) that the bus
//! runs are compared with, a state digest, and a harness that starts the real processes.
//!
//! ```no_run
//! use esail_tests::in_process::{InProcessLoop, LoopConfig, physics_digest};
//! let sail = esail_plant::SailConfig::from_toml_file("configs/sails/default.toml").unwrap();
//! let mut digests = Vec::new();
//! InProcessLoop::new(&LoopConfig::new(sail)).unwrap()
//!     .run(600.0, |state| digests.push(physics_digest(state))).unwrap();
//! assert_eq!(digests.len(), 6001); // 10 Hz control, ticks 0..=6000
//! ```
//!
//! The tests in `tests/` start the binaries built from this workspace
//! ([`procs::binaries`] builds them first), each run under its own prefix, and check that no
//! process or iceoryx2 resource is left behind.
#![warn(missing_docs)]

pub mod harness;
pub mod in_process;
pub mod procs;
