//! The control laws. Each is allocation-free in `compute`.

mod open_loop;
mod pd;
mod smc;
mod smc_voltage_spin;
mod spin_rate;

pub use open_loop::OpenLoopLaw;
pub use pd::SailAnglePdLaw;
pub use smc::SlidingModeLaw;
pub use smc_voltage_spin::SmcVoltageSpinLaw;
pub use spin_rate::SpinRateLaw;

use crate::config::{Actuation, LawConfig};
use crate::geometry::SailGeometry;
use crate::mapping::{self, Mapped};
use crate::math::DVec3;
use esail_bus::{Command, Estimate, MAX_MAIN_TETHERS};

/// Clears the actuator fields of `out` (header, source and estimate links are the
/// process's): no actuator commanded, zero forces and torque, baseline voltages.
pub(crate) fn begin(estimate: &Estimate, baseline_voltage_v: f64, out: &mut Command) {
    out.n_main = estimate.n_main.min(MAX_MAIN_TETHERS as u32);
    out.actuators = 0;
    out.saturated = 0;
    out.ru_force_n = [[0.0; 3]; MAX_MAIN_TETHERS];
    out.voltage_v = [baseline_voltage_v; MAX_MAIN_TETHERS];
    out.hub_torque_nm = [0.0; 3];
}

/// Realises a torque demand (S axes) with the configured actuation.
pub(crate) fn realise_torque(
    cfg: &LawConfig,
    geom: &SailGeometry,
    torque_s_nm: DVec3,
    out: &mut Command,
) -> Mapped {
    match cfg.actuation {
        Actuation::Thrust => mapping::torque_to_thrust(geom, torque_s_nm, &cfg.limits, out),
        Actuation::Voltage => {
            mapping::torque_to_voltage(geom, torque_s_nm, &cfg.model, &cfg.limits, out)
        }
    }
}

/// Counts a tick at a limit and flags the command.
pub(crate) fn finish(saturated: bool, counter: &mut u64, out: &mut Command) {
    if saturated {
        out.saturated = 1;
        *counter += 1;
    }
}
