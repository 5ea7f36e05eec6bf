//! The vector types this crate uses (glam, as the estimator).

pub use glam::{DMat2, DMat3, DVec2, DVec3};
