//! A control law as the work of the bus serve loop (`esail_bus::serve`, stage
//! `ControllerStage`): each estimate is answered with the law's command for the setpoint in
//! force; a timed `Setpoint` event replaces the setpoint when its time comes. With a guidance
//! table ([`LawResponder::with_guidance`]) the angles come from the table at the estimate's
//! time (a `Setpoint` event then only changes the spin rate) and coast arcs switch the
//! voltages off.

use crate::guidance::GuidedSetpoint;
use crate::{ControlLaw, Setpoint};
use esail_bus::serve::Responder;
use esail_bus::{BenchControl, Command, ControlKind, Estimate};

/// A law and its setpoint, answering estimates.
pub struct LawResponder {
    law: Box<dyn ControlLaw>,
    setpoint: Setpoint,
    guidance: Option<GuidedSetpoint>,
    label: String,
}

impl LawResponder {
    /// `law` aiming at `setpoint` until a `Setpoint` event changes it.
    pub fn new(law: Box<dyn ControlLaw>, setpoint: Setpoint) -> Self {
        let label = format!("law {}", law.name());
        LawResponder {
            law,
            setpoint,
            guidance: None,
            label,
        }
    }

    /// The same, following a designed transfer: the angles and the propulsion from
    /// `guidance` at each estimate's time.
    pub fn with_guidance(mut self, guidance: GuidedSetpoint) -> Self {
        self.label = format!("{} following a trajectory", self.label);
        self.guidance = Some(guidance);
        self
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
        match &self.guidance {
            None => self.law.compute(estimate, &self.setpoint, out),
            Some(guidance) => {
                let (setpoint, on) = guidance.at(estimate.header.sim_time_s, &self.setpoint);
                self.law.compute(estimate, &setpoint, out);
                if !on {
                    GuidedSetpoint::propulsion_off(out);
                }
            }
        }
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
