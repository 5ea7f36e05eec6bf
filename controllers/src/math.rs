//! The vector types this crate uses (glam, as esail-geometry).

pub use glam::{DMat2, DMat3, DVec2, DVec3};
