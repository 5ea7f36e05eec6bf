//! The nodal position finite element (NPFEM) model of an electric solar wind sail
//! (physics.md section 3): a hub, N main tethers ending at remote units, auxiliary tethers
//! joining the remote units in a ring; tension-only elements, consistent mass matrix
//! factored once, Sun gravity in tidal form relative to a reference orbit, the propulsive
//! force of the solar wind, fixed-step RK4.
//!
//! No IO except reading a config file: the `esail-plant` binary adapts it to the bus.
//!
//! ```
//! use esail_plant::{ActuatorInput, Plant, SailConfig};
//! let cfg = SailConfig::from_toml_str(
//!     "[mesh]\nmain-tethers = 4\nelements-per-main-tether = 2\nelements-per-aux-tether = 1",
//!     "example.toml",
//! )
//! .unwrap();
//! let mut plant = Plant::new(&cfg).unwrap(); // mesh, mass factor, equilibrium shape
//! let input = ActuatorInput::safe(&cfg); // no thrust, baseline voltages
//! for _ in 0..100 {
//!     plant.step(&input).unwrap();
//! }
//! assert!((plant.time_s() - 1.0).abs() < 1e-12);
//! let mut state = esail_bus::PlantState::zeroed();
//! plant.write_state(&mut state);
//! assert_eq!(state.n_main, 4);
//! ```
#![warn(missing_docs)]

pub mod actuation;
pub mod config;
pub mod diagnostics;
pub mod dynamics;
pub mod equilibrium;
pub mod forces;
pub mod initial;
pub mod invariants;
pub mod math;
pub mod mesh;
pub mod orbit;
pub mod plant;
pub mod propulsion;
pub mod rigid_hub;
pub mod sparse;
mod state_out;
pub mod validation;
pub mod wind;

pub use actuation::{ActuationLimits, ActuatorInput, CommandVerdict, Faults, validate_command};
pub use config::{ConfigError, SailConfig};
pub use diagnostics::Diagnostics;
pub use plant::{Plant, PlantError};
