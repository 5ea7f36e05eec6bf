//! A control law as the work of the bus serve loop (`esail_bus::serve`, stage
//! `ControllerStage`): each estimate is answered with the law's command for the setpoint in
//! force; a timed `Setpoint` event replaces the setpoint when its time comes.

use crate::{ControlLaw, Setpoint};
use esail_bus::serve::Responder;
use esail_bus::{BenchControl, Command, ControlKind, Estimate};

/// A law and its setpoint, answering estimates.
pub struct LawResponder {
    law: Box<dyn ControlLaw>,
    setpoint: Setpoint,
    label: String,
}

impl LawResponder {
    /// `law` aiming at `setpoint` until a `Setpoint` event changes it.
    pub fn new(law: Box<dyn ControlLaw>, setpoint: Setpoint) -> Self {
        let label = format!("law {}", law.name());
        LawResponder {
            law,
            setpoint,
            label,
        }
    }

    /// The setpoint in force.
    pub fn setpoint(&self) -> Setpoint {
        self.setpoint
    }

    /// The law.
    pub fn law(&self) -> &dyn ControlLaw {
        self.law.as_ref()
    }
}

impl Responder<Estimate, Command> for LawResponder {
    fn respond(&mut self, estimate: &Estimate, out: &mut Command) {
        self.law.compute(estimate, &self.setpoint, out);
    }

    fn handles(&self, kind: ControlKind) -> bool {
        kind == ControlKind::Setpoint
    }

    fn on_event(&mut self, event: &BenchControl) {
        if let Ok(ControlKind::Setpoint) = event.kind() {
            self.setpoint = Setpoint {
                sail_angle_rad: event.values[0],
                clock_angle_rad: event.values[1],
                spin_rate_rad_s: event.values[2],
            };
        }
    }

    fn label(&self) -> &str {
        &self.label
    }
}
