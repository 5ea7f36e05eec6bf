//! The reduced-order attitude model (physics.md §5): the model the sliding-mode law is
//! derived from ([`ReducedModel`]). The plant built on it is `esail_plant::reduced::ReducedPlant`
//! (and `esail_plant::Plant` with `model = "reduced"`).

mod model;

pub use model::ReducedModel;
