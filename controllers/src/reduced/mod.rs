//! The reduced-order attitude model (physics.md §5): the model the sliding-mode law is
//! derived from ([`ReducedModel`]) and a plant built on it ([`ReducedPlant`]).

mod model;
mod plant;
#[cfg(test)]
mod set_input_tests;

pub use model::ReducedModel;
pub use plant::{ReducedPlant, ReducedPlantConfig, ReducedPlantError};
