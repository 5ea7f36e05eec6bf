//! The E-sail's geometric spin-vector estimator (physics.md §6). No IO: the
//! `esail-estimator` process wires it to the bus. The frames and shape measures it is built
//! on are those of `esail_geometry`, shared with the plant and the controllers.
//!
//! The estimator turns plant states into estimates, in place (a process writes straight into
//! a loaned shared-memory sample):
//!
//! ```
//! use esail_bus::{Estimate, PlantState};
//! use esail_estimator::{Estimator, EstimatorConfig};
//! let mut est = Estimator::new(EstimatorConfig::default()).unwrap(); // units 1, 5, 9
//! let mut state = Box::new(PlantState::zeroed());
//! state.n_main = 12;
//! state.hub_pos_helio_m = [1.495978707e11, 0.0, 0.0];
//! for i in 0..12 {
//!     // A sail facing the Sun (α = 0), spinning counter-clockwise about Z_o = X_s.
//!     let a = i as f64 * std::f64::consts::PI / 6.0;
//!     state.ru_pos_rel_hub_m[i] = [0.0, 1e4 * a.cos(), 1e4 * a.sin()];
//!     state.ru_vel_rel_hub_m_s[i] = [0.0, -40.0 * a.sin(), 40.0 * a.cos()];
//! }
//! let mut estimate = Box::new(Estimate::zeroed());
//! est.update(&state, &mut estimate);
//! assert_eq!(estimate.valid, 1);
//! assert!(estimate.sail_angle_rad.abs() < 1e-9);
//! assert!((estimate.spin_rate_rad_s - 0.004).abs() < 1e-12);
//! ```
#![warn(missing_docs)]

mod config;
mod estimator;
pub mod flags;
mod serve;

pub use config::{ConfigError, EstimatorConfig, Method};
pub use estimator::{Estimator, MAX_POSITION_FAULTS};
