//! Attitude by tether voltages and spin rate by remote-unit thrust, in one law: the sliding
//! mode law of physics.md 7.5–7.16 realised with voltages (7.20–7.22, 7.45) together with the
//! spin-rate law of 6.2–6.3 on the thrusters (issue 14: voltage steering alone spins the sail
//! up, docs/findings/smc-voltage-spin-on-npfem.md).

use super::{SlidingModeLaw, finish};
use crate::config::{Actuation, LawConfig, LawError};
use crate::geometry::SailGeometry;
use crate::mapping;
use crate::{ControlLaw, Setpoint};
use esail_bus::{Command, Estimate};

/// The voltages are those of [`SlidingModeLaw`] with `actuation = "voltage"` (every option of
/// `[smc]` applies); the remote-unit thrust holds the spin rate.
///
/// **Thrust direction.** The spin law asks for a torque along the estimated spin axis n only,
/// τ = k_t (Ω_des − Ω) Σ‖b_i⊥‖ n (b_i⊥: lever arm i normal to n), realised by
/// [`mapping::torque_to_thrust`]: every remote unit gets the same tangential force
/// k_t (Ω_des − Ω) along n × b_i/‖n × b_i‖ (the study's 6.2), plus the minimum-norm forces
/// along n that cancel the transverse torque those tangential forces make when the tethers
/// cone unevenly (b_i·n differs between units). The torque is then parallel to n for the
/// measured geometry: it changes |h| (the spin rate) and not the direction of h (the
/// attitude). At the force limit `limits.ru-force-n` all forces are scaled by one factor, so
/// the torque stays along n.
///
/// A rigid hub with a rate gyro (`hub_rate_valid`) also gets the spin-rate law's hub torque
/// k_c (Ω_des − Ω_hub) about its axis, as in [`super::SpinRateLaw`].
pub struct SmcVoltageSpinLaw {
    attitude: SlidingModeLaw,
    cfg: LawConfig,
    geom: SailGeometry,
    saturated_ticks: u64,
}

impl SmcVoltageSpinLaw {
    /// The law with the gains and limits of `cfg`; `cfg.actuation` must be `voltage` (the
    /// thrusters belong to the spin law).
    pub fn new(cfg: &LawConfig) -> Result<Self, LawError> {
        if cfg.actuation != Actuation::Voltage {
            return Err(LawError::Incompatible {
                key: "actuation",
                law: "smc-voltage-spin",
                expected: "\"voltage\" (the attitude is steered by tether voltages, the thrusters hold the spin rate)",
            });
        }
        Ok(SmcVoltageSpinLaw {
            attitude: SlidingModeLaw::new(cfg),
            cfg: cfg.clone(),
            geom: SailGeometry::default(),
            saturated_ticks: 0,
        })
    }

    /// The sliding-mode law that sets the voltages.
    pub fn attitude(&self) -> &SlidingModeLaw {
        &self.attitude
    }
}

impl ControlLaw for SmcVoltageSpinLaw {
    fn name(&self) -> &'static str {
        "smc-voltage-spin"
    }

    fn compute(&mut self, estimate: &Estimate, setpoint: &Setpoint, out: &mut Command) {
        // Clears the command and writes the voltages (and nothing else).
        self.attitude.compute(estimate, setpoint, out);
        let mut saturated = out.saturated != 0;
        out.saturated = 0;
        if !self.geom.update(estimate) || !estimate.spin_rate_rad_s.is_finite() {
            finish(saturated, &mut self.saturated_ticks, out);
            return;
        }
        let error = setpoint.spin_rate_rad_s - estimate.spin_rate_rad_s;
        let n = self.geom.n;
        let radius_sum: f64 = self
            .geom
            .levers()
            .iter()
            .map(|b| (*b - n * b.dot(n)).length())
            .sum();
        let axial_torque_nm = self.cfg.spin_rate.k_t * error * radius_sum;
        let thrust =
            mapping::torque_to_thrust(&self.geom, n * axial_torque_nm, &self.cfg.limits, out);
        saturated |= thrust.saturated;
        if let Some(hub_saturated) =
            super::spin_rate::hub_torque(&self.cfg, estimate, setpoint, out)
        {
            saturated |= hub_saturated;
        }
        finish(saturated, &mut self.saturated_ticks, out);
    }

    fn saturated_ticks(&self) -> u64 {
        self.saturated_ticks
    }

    fn reset(&mut self) {
        self.attitude.reset();
        self.saturated_ticks = 0;
    }
}
