//! The contract between the esail-bench processes.
//!
//! Every type that crosses a process boundary lives here, and nothing else does: the plant,
//! estimator, controller and bench processes depend on this crate, never on each other.
//!
//! | stream | payload | publisher → subscribers |
//! |---|---|---|
//! | [`services::STATE`] | [`PlantState`] | plant → estimator, controller, bench |
//! | [`services::ESTIMATE`] | [`Estimate`] | estimator → controller, bench |
//! | [`services::COMMAND`] | [`Command`] | controller (exactly one) → plant, bench |
//! | [`services::CONTROL`] | [`BenchControl`] | bench → plant, estimator, controller |
//! | [`services::STATUS`] | [`Status`] | every process → bench |
//!
//! All payloads are `#[repr(C)]`, [`ZeroCopySend`](iceoryx2::prelude::ZeroCopySend) and of
//! fixed capacity ([`MAX_MAIN_TETHERS`], [`MAX_NODES`]), so they are written in place in shared
//! memory and never serialized. **Field order is part of the protocol**: a change to any
//! payload's layout must bump [`LAYOUT_VERSION`] and the `type_name` of every payload, so that
//! a process built against another layout is refused at connection time
//! (see the `connect` module).
//!
//! Vectors are `[f64; 3]` in the heliocentric ecliptic inertial frame S unless a field says
//! otherwise; units are SI and named in each field.
//!
//! ```
//! use esail_bus::{PlantState, services::ServiceNames};
//! let names = ServiceNames::new("run42").unwrap();
//! assert_eq!(names.state.as_str(), "esail/run42/state");
//! let state = PlantState::zeroed();
//! assert_eq!(state.header.seq, 0);
//! ```
#![warn(missing_docs)]

pub mod connect;
pub mod events;
pub mod exit;
pub mod faults;
pub mod payload;
pub mod process;
pub mod runtime;
pub mod schedule;
pub mod serve;
pub mod services;

pub use payload::*;

/// Largest number of main tethers (and remote units) a payload can carry.
pub const MAX_MAIN_TETHERS: usize = 48;
/// Largest number of finite-element nodes (hub included) a [`PlantState`] can carry:
/// enough for 48 main tethers of 20 elements with 48 auxiliary tethers of 20 elements
/// (1 + 48·20 + 48·19 = 1873).
pub const MAX_NODES: usize = 2048;
/// Version of the payload layout. Part of every payload's `type_name`.
pub const LAYOUT_VERSION: u32 = 5;
