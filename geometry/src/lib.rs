//! The geometric truth shared by the E-sail plant, the estimator and the controllers, in one
//! crate below all three so that the plant's truth does not depend on the system under test
//! (a bug here moves them together, but no longer by way of the estimator's code):
//!
//! - [`frames`]: the frames S (heliocentric ecliptic), O (orbital) and sp (spin plane), and
//!   the sail/clock/Euler-angle conversions (physics.md §1);
//! - [`shape`]: shape measures of the sail from remote-unit positions: coning, adjacent
//!   angles, coplanarity, spin rate (physics.md §6);
//! - [`constants`]: the physical constants (physics.md §2), defined once;
//! - [`sail`], [`reduced`], [`voltage_force`]: the reduced-order rigid-disc model
//!   (physics.md §5): its parameters [`SailModel`], the attitude dynamics [`ReducedModel`]
//!   and the forward `simplified` voltage force (3.16–3.17);
//! - [`math`]: the vector types (glam).
//!
//! Pure functions and plain values: no IO, no bus, no allocation in the per-step functions.
//!
//! ```
//! use esail_geometry::{constants::AU_M, frames};
//! use glam::DVec3;
//! // The study's initial attitude: sail angle 30°, clock angle 90°.
//! let n_o = frames::axis_from_sail_clock(30f64.to_radians(), 90f64.to_radians());
//! let euler = frames::euler_from_axis(n_o, 90f64.to_radians());
//! assert!((euler.x.to_degrees() + 30.0).abs() < 1e-12);
//! let o = frames::orbital_frame(DVec3::new(AU_M, 0.0, 0.0)).unwrap();
//! assert_eq!(o.col(0), DVec3::new(0.0, 0.0, -1.0)); // X_o
//! ```
//!
//! The reduced model of the default sail at 1 au:
//!
//! ```
//! use esail_geometry::{ReducedModel, SailModel, constants::AU_M};
//! let model = ReducedModel::new(&SailModel::default(), AU_M);
//! assert_eq!(model.axial_inertia_kg_m2, 2.0 * model.transverse_inertia_kg_m2);
//! assert!((model.orbital_rate_rad_s - 1.99e-7).abs() < 1e-9);
//! ```
#![warn(missing_docs)]

pub mod constants;
pub mod frames;
pub mod math;
pub mod reduced;
pub mod sail;
pub mod shape;
pub mod voltage_force;

pub use reduced::ReducedModel;
pub use sail::SailModel;
