//! Sail-angle PD control with normal remote-unit forces (physics.md 7.1–7.4).

use super::{begin, finish};
use crate::config::LawConfig;
use crate::geometry::SailGeometry;
use crate::mapping;
use crate::math::DVec3;
use crate::{ControlLaw, Setpoint};
use esail_bus::{Command, Estimate, MAX_MAIN_TETHERS, actuators};
use esail_geometry::frames;

/// F_i = σ_i (k_p e + k_d ė) n on every remote unit, where e ≥ 0 is the angle between the
/// spin axis n and the desired axis n_d (of the setpoint's sail and clock angles; e = |α − α_d|
/// when only α differs, as in the study) and σ_i = ±1 is the side of the rotation axis
/// â = n × n_d/‖n × n_d‖ that remote unit i is on (sign of b_i·â), so that every force tilts
/// the spin plane towards n_d. ė is the finite difference of e between ticks.
///
/// Added (**Choice**, `nutation-damping-nms`): the minimum-norm normal forces of the torque
/// −c (n × ṅ), ṅ the finite difference of n, which damps the nutation that pointing-only
/// feedback excites (see [`crate::config::PdGains`]). If a unit's total force exceeds the
/// limit, every force is scaled by one factor.
pub struct SailAnglePdLaw {
    cfg: LawConfig,
    geom: SailGeometry,
    /// Time, pointing error and spin axis of the previous tick.
    previous: Option<(f64, f64, DVec3)>,
    scratch: [DVec3; MAX_MAIN_TETHERS],
    saturated_ticks: u64,
}

impl SailAnglePdLaw {
    /// The law with the gains and limits of `cfg`.
    pub fn new(cfg: &LawConfig) -> Self {
        SailAnglePdLaw {
            cfg: cfg.clone(),
            geom: SailGeometry::default(),
            previous: None,
            scratch: [DVec3::ZERO; MAX_MAIN_TETHERS],
            saturated_ticks: 0,
        }
    }
}

impl ControlLaw for SailAnglePdLaw {
    fn name(&self) -> &'static str {
        "pd"
    }

    fn compute(&mut self, estimate: &Estimate, setpoint: &Setpoint, out: &mut Command) {
        begin(estimate, self.cfg.model.baseline_voltage_v, out);
        if !self.geom.update(estimate) {
            return;
        }
        let n = self.geom.n;
        let n_d = self.geom.c_s_o
            * frames::axis_from_sail_clock(setpoint.sail_angle_rad, setpoint.clock_angle_rad);
        let axis = n.cross(n_d);
        let error = axis.length().atan2(n.dot(n_d));
        let t = estimate.header.sim_time_s;
        let (error_rate, axis_rate) = match self.previous {
            Some((t_prev, e_prev, n_prev)) if t > t_prev => {
                ((error - e_prev) / (t - t_prev), (n - n_prev) / (t - t_prev))
            }
            _ => (0.0, DVec3::ZERO),
        };
        self.previous = Some((t, error, n));
        let pd = &self.cfg.pd;
        let magnitude = pd.k_p * error + pd.k_d * error_rate;
        let a_hat = axis.normalize_or_zero();
        let count = self.geom.count;
        // Nutation damping torque −c (n × ṅ), as minimum-norm normal forces.
        let damping = -n.cross(axis_rate) * pd.nutation_damping_nms;
        let damping_ok = mapping::thrust_distribution(&self.geom, damping, &mut self.scratch);
        let mut peak: f64 = 0.0;
        for (i, b) in self.geom.levers().iter().enumerate() {
            let side = b.normalize_or_zero().dot(a_hat);
            let sigma = if side.abs() < 1e-9 {
                0.0
            } else {
                side.signum()
            };
            let damp = if damping_ok {
                self.scratch[i]
            } else {
                DVec3::ZERO
            };
            let f = n * (sigma * magnitude) + damp;
            peak = peak.max(f.length());
            out.ru_force_n[i] = f.to_array();
        }
        let limit = self.cfg.limits.ru_force_n;
        let saturated = peak > limit;
        if saturated {
            for f in out.ru_force_n[..count].iter_mut() {
                *f = (DVec3::from_array(*f) * (limit / peak)).to_array();
            }
        }
        out.actuators |= actuators::THRUST;
        finish(saturated, &mut self.saturated_ticks, out);
    }

    fn saturated_ticks(&self) -> u64 {
        self.saturated_ticks
    }

    fn reset(&mut self) {
        self.saturated_ticks = 0;
        self.previous = None;
    }
}
