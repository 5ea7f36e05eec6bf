//! Control laws of the E-sail study (physics.md §7) and the torque → actuator mappings (the
//! reduced-order attitude model of §5 the laws are derived from, its sail parameters and the
//! frames are `esail_geometry`'s; the plant built on that model is `esail_plant::reduced`,
//! which the closed-loop tests of this crate run the laws on). No IO: the `esail-controller` process wires a law to
//! the bus, and the in-process closed loop runs exactly the same code.
//!
//! ```
//! use esail_bus::{Command, Estimate};
//! use esail_controllers::{LawConfig, Setpoint, law_by_name};
//! let cfg = LawConfig::default(); // the study's gains and limits, thrust actuation
//! let mut law = law_by_name("spin-rate", &cfg).unwrap();
//! let estimate = Box::new(Estimate::zeroed()); // not valid: the law commands nothing
//! let mut command = Box::new(Command::zeroed());
//! law.compute(&estimate, &Setpoint::default(), &mut command);
//! assert_eq!(command.actuators, 0);
//! ```
//!
//! Laws by name ([`LAW_NAMES`]): `open-loop` ([`OpenLoopLaw`]), `spin-rate`
//! ([`SpinRateLaw`]), `pd` ([`SailAnglePdLaw`]), `smc` ([`SlidingModeLaw`]),
//! `smc-voltage-spin` ([`SmcVoltageSpinLaw`]: the sliding-mode law on the voltages and the
//! spin-rate law on the thrusters). Every law
//! saturates at the configured limits, flags the command (`Command::saturated`) and counts
//! the ticks it spent at a limit ([`ControlLaw::saturated_ticks`]). A law given an invalid
//! estimate commands nothing (`actuators = 0`: the plant applies its safe input).
#![warn(missing_docs)]

pub mod config;
pub mod geometry;
pub mod guidance;
mod laws;
pub mod mapping;
pub mod math;
mod serve;
pub use serve::LawResponder;

pub use config::{Actuation, LawConfig, LawError};
pub use laws::{OpenLoopLaw, SailAnglePdLaw, SlidingModeLaw, SmcVoltageSpinLaw, SpinRateLaw};

use esail_bus::{Command, Estimate};

/// What the laws are asked to reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setpoint {
    /// Desired sail angle α_d, rad (negative: see physics.md §1).
    pub sail_angle_rad: f64,
    /// Desired clock angle δ_d, rad.
    pub clock_angle_rad: f64,
    /// Desired spin rate Ω_des, rad/s.
    pub spin_rate_rad_s: f64,
}

impl Default for Setpoint {
    /// The study's scenario-1 target (α = 55°, δ = 90°) and spin-rate target 0.0045 rad/s.
    fn default() -> Self {
        Setpoint {
            sail_angle_rad: 55f64.to_radians(),
            clock_angle_rad: 90f64.to_radians(),
            spin_rate_rad_s: 0.0045,
        }
    }
}

/// A control law: one command per estimate.
pub trait ControlLaw: Send {
    /// The law's name, as [`law_by_name`] knows it.
    fn name(&self) -> &'static str;
    /// Fills `out` (forces, voltages, hub torque, actuator bits, `saturated`, `n_main`) from
    /// the estimate; leaves header, source and estimate links to the caller. Allocation-free.
    fn compute(&mut self, estimate: &Estimate, setpoint: &Setpoint, out: &mut Command);
    /// Control ticks so far at which some output sat at a limit.
    fn saturated_ticks(&self) -> u64;
    /// Forgets the law's memory (previous errors, counters).
    fn reset(&mut self);
}

/// The names [`law_by_name`] accepts.
pub const LAW_NAMES: [&str; 5] = ["open-loop", "spin-rate", "pd", "smc", "smc-voltage-spin"];

/// The law called `name`, with the gains, limits and actuation of `cfg`.
pub fn law_by_name(name: &str, cfg: &LawConfig) -> Result<Box<dyn ControlLaw>, LawError> {
    cfg.validate()?;
    Ok(match name {
        "open-loop" => Box::new(OpenLoopLaw::new(cfg)),
        "spin-rate" => Box::new(SpinRateLaw::new(cfg)),
        "pd" => Box::new(SailAnglePdLaw::new(cfg)),
        "smc" => Box::new(SlidingModeLaw::new(cfg)),
        "smc-voltage-spin" => Box::new(SmcVoltageSpinLaw::new(cfg)?),
        _ => {
            return Err(LawError::UnknownLaw {
                name: name.to_string(),
                known: "open-loop, spin-rate, pd, smc, smc-voltage-spin",
            });
        }
    })
}

impl LawConfig {
    /// The law named by the `law` key.
    pub fn build(&self) -> Result<Box<dyn ControlLaw>, LawError> {
        law_by_name(&self.law, self)
    }
}
