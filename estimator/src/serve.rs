//! The estimator as the work of the bus serve loop (`esail_bus::serve`, stage
//! `EstimatorStage`): each plant state is answered with the estimate written in place.

use crate::Estimator;
use esail_bus::serve::Responder;
use esail_bus::{Estimate, PlantState};

impl Responder<PlantState, Estimate> for Estimator {
    fn respond(&mut self, state: &PlantState, out: &mut Estimate) {
        self.update(state, out);
    }

    fn label(&self) -> &str {
        "estimator"
    }
}
