//! The nodal position finite element (NPFEM) model of an electric solar wind sail
//! (physics.md section 3): a hub, N main tethers ending at remote units, auxiliary tethers
//! joining the remote units in a ring; tension-only elements, consistent mass matrix
//! factored once, Sun gravity in tidal form relative to a reference orbit, the propulsive
//! force of the solar wind, fixed-step RK4.
//!
//! [`Plant`] runs it and the two other models of the bench behind one API, as the sail
//! config's `model` names: `npfem` (lumped hub), `rigid-hub` (the tethers on a rigid hub with
//! attitude dynamics, physics.md §4, [`rigid_hub`]) and `reduced` (the reduced-order rigid disc
//! of §5, [`reduced`]). All three step through one fixed-step RK4 integrator
//! ([`integrator::Rk4`] over the [`integrator::Dynamics`] trait).
//!
//! No IO except reading a config file: the `esail-plant` binary adapts it to the bus.
//!
//! Choices made where physics.md leaves room (each documented in its module):
//! - positions are integrated relative to a reference Keplerian orbit whose heliocentric
//!   state is carried in compensated (double-f64) sums and re-centred on the hub now and
//!   then ([`orbit`], [`plant`]); gravity enters in tidal form ([`tidal::TidalFrame`]);
//! - gravity is by default evaluated at the nodes and interpolated over the elements
//!   (`mesh.gravity = "nodal"`), which equals the Gauss quadrature of 3.42 to 1e-18 m/s²;
//!   `"quadrature"` is the literal element quadrature (a test checks they agree);
//! - the propulsive force law is evaluated once per element at its midpoint and corrected to
//!   first order along the element (the integrand is linear to round-off), integrated
//!   exactly for the default 2-point rule and point by point for other rules ([`forces`]);
//! - the `equilibrium` shape is solved on one N-fold symmetric sector (dynamic relaxation,
//!   then Newton) against the full mesh's residual with the dynamics' own mass matrix
//!   ([`equilibrium`]).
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
pub mod applied;
pub mod config;
pub mod diagnostics;
pub mod dynamics;
pub mod equilibrium;
pub mod forces;
pub mod initial;
pub mod integrator;
pub mod invariants;
pub mod math;
pub mod mesh;
pub mod model;
pub mod orbit;
pub mod plant;
pub mod propulsion;
pub mod reduced;
pub mod rigid_hub;
pub mod simd;
pub mod sparse;
mod state_out;
pub mod ticks;
pub mod tidal;
pub mod validation;
pub mod wind;

pub use actuation::{ActuationLimits, ActuatorInput, CommandVerdict, Faults, validate_command};
pub use config::{ConfigError, SailConfig};
pub use diagnostics::Diagnostics;
pub use plant::{Plant, PlantError};
pub use simd::{SimdError, SimdPath};
