//! Following a designed transfer (issue 14 part 2, the study's section 7.3): the attitude
//! setpoint is the designed α(t) and δ(t) of the trajectory table at the estimate's time, and
//! the propulsion coefficient τ(t) switches the sail's thrust: on coast arcs (τ = 0) every
//! tether voltage is commanded to 0 V (below the wind potential: no voltage force, hence no
//! thrust and no voltage torque), whatever the law asked. With voltage actuation the attitude
//! is therefore not controlled on a coast arc (the study's law); with remote-unit thrust it is.
//! The table is parsed by the process (`esail_trajectory::guidance::Guidance::from_csv`); no IO
//! here.

use crate::Setpoint;
use esail_bus::{Command, actuators};
use esail_trajectory::guidance::Guidance;

/// The designed attitude and propulsion for the law.
#[derive(Debug, Clone, PartialEq)]
pub struct GuidedSetpoint {
    guidance: Guidance,
}

impl GuidedSetpoint {
    /// Follow `guidance` from simulated time 0 (the departure).
    pub fn new(guidance: Guidance) -> Self {
        GuidedSetpoint { guidance }
    }

    /// The table.
    pub fn guidance(&self) -> &Guidance {
        &self.guidance
    }

    /// The setpoint at `time_s`: the designed signed sail angle at δ = +90° (a negative α is
    /// (|α|, δ = −90°), physics.md §1), the spin rate of `base`; and whether the propulsion is
    /// on.
    pub fn at(&self, time_s: f64, base: &Setpoint) -> (Setpoint, bool) {
        let command = self.guidance.command(time_s);
        let setpoint = Setpoint {
            sail_angle_rad: command.signed_alpha_rad,
            clock_angle_rad: std::f64::consts::FRAC_PI_2,
            spin_rate_rad_s: base.spin_rate_rad_s,
        };
        (setpoint, command.on)
    }

    /// Switches the propulsion off in `out`: every tether of the command at 0 V.
    pub fn propulsion_off(out: &mut Command) {
        out.actuators |= actuators::VOLTAGE;
        let n = (out.n_main as usize).min(out.voltage_v.len());
        out.voltage_v[..n].fill(0.0);
    }
}
