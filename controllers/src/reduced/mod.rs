//! A plant built on the reduced-order attitude model of physics.md §5
//! ([`esail_geometry::ReducedModel`], the model the sliding-mode law is derived from):
//! [`ReducedPlant`].

mod plant;
#[cfg(test)]
mod set_input_tests;

pub use plant::{ReducedPlant, ReducedPlantConfig, ReducedPlantError};
