//! The estimator as the work of the bus serve loop (`esail_bus::serve`, stage
//! `EstimatorStage`): each plant state is answered with the estimate written in place; the
//! position faults of the scenario arrive as timed events, taken at their start.

use crate::Estimator;
use esail_bus::faults::PositionFault;
use esail_bus::serve::Responder;
use esail_bus::{BenchControl, ControlKind, Estimate, PlantState};

impl Responder<PlantState, Estimate> for Estimator {
    fn respond(&mut self, state: &PlantState, out: &mut Estimate) {
        self.update(state, out);
    }

    fn handles(&self, kind: ControlKind) -> bool {
        kind == ControlKind::PositionFault
    }

    fn on_event(&mut self, event: &BenchControl) {
        if let Some(fault) = PositionFault::decode(event) {
            self.add_position_fault(fault);
        }
    }

    fn label(&self) -> &str {
        "estimator"
    }
}
