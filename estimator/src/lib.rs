//! The E-sail's geometric spin-vector estimator (physics.md §6) and the frames and shape
//! measures it is built on. No IO: the `esail-estimator` process wires it to the bus.
//!
//! ```
//! use esail_estimator::frames;
//! use glam::DVec3;
//! // The study's initial attitude: sail angle 30°, clock angle 90°.
//! let n_o = frames::axis_from_sail_clock(30f64.to_radians(), 90f64.to_radians());
//! let euler = frames::euler_from_axis(n_o, 90f64.to_radians());
//! assert!((euler.x.to_degrees() + 30.0).abs() < 1e-12);
//! let o = frames::orbital_frame(DVec3::new(1.495978707e11, 0.0, 0.0)).unwrap();
//! assert_eq!(o.col(0), DVec3::new(0.0, 0.0, -1.0)); // X_o
//! ```
#![warn(missing_docs)]

pub mod frames;
pub mod math;
pub mod shape;
