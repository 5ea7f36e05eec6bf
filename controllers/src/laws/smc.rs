//! Sliding-mode attitude control on the Euler angles (physics.md 7.5–7.16).

use super::{begin, finish, realise_torque};
use crate::config::{GyroscopicTerm, LawConfig};
use crate::geometry::SailGeometry;
use crate::mapping;
use crate::math::{DMat2, DVec2, DVec3};
use crate::{ControlLaw, Setpoint};
use esail_bus::{Command, Estimate};
use esail_geometry::{ReducedModel, frames};

/// With the reduced-order model Φ̈ = F(Φ, Φ̇) + G(Φ) τ, sliding surface S = ė + Λ e
/// (e = Φ − Φ_d, angles wrapped) and reaching law Ṡ = −k₁ sgn(S) − k₂ S:
/// τ = G⁻¹ (Φ̈_d − F − Λ ė − k₁ sgn(S) − k₂ S), with Φ_d of the setpoint's (α, δ)
/// ([`frames::euler_from_sail_clock`]) and Φ̇_d = Φ̈_d = 0.
///
/// Options: a boundary layer ε > 0 (sat(S/ε) in place of sgn(S)); `control-psi = false`
/// (τ_z = 0, the φ, θ rows solved alone); `rate-limit-fraction` (**Choice**, default 0.7):
/// the (φ, θ) error entering S is limited to ‖Λ e‖ ≤ fraction · τ_avail / (I_z Ω), the
/// precession rate the actuators can sustain, τ_avail the torque available towards the
/// target ([`mapping::available_torque`]). The torque (sp axes) is realised by the
/// configured actuation, scaled as a whole at a limit ([`crate::mapping`]). With
/// `rate-filter-s` > 0 the estimated Euler rates pass a first-order low-pass filter first.
/// `gyroscopic-term = "reference"` evaluates F at the reference rates Φ̇_r = −Λ e instead of
/// the estimated ones (Slotine–Li form; [`crate::config::GyroscopicTerm`]): the form that
/// converges with voltage modulation on the flexible (NPFEM) sail.
pub struct SlidingModeLaw {
    cfg: LawConfig,
    geom: SailGeometry,
    last_torque_sp_nm: DVec3,
    last_surface: DVec3,
    /// Time and low-pass filtered Euler rates of the previous tick.
    filtered_rate: Option<(f64, DVec3)>,
    saturated_ticks: u64,
}

impl SlidingModeLaw {
    /// The law with the gains, model and limits of `cfg`.
    pub fn new(cfg: &LawConfig) -> Self {
        SlidingModeLaw {
            cfg: cfg.clone(),
            geom: SailGeometry::default(),
            last_torque_sp_nm: DVec3::ZERO,
            last_surface: DVec3::ZERO,
            filtered_rate: None,
            saturated_ticks: 0,
        }
    }

    /// The torque demand of the last tick, before the mapping, sp axes, N·m.
    pub fn last_torque_sp_nm(&self) -> DVec3 {
        self.last_torque_sp_nm
    }

    /// The sliding variable S of the last tick, rad/s.
    pub fn last_surface(&self) -> DVec3 {
        self.last_surface
    }

    /// The torque demand (sp axes, N·m) for an attitude, its rates and a target, with the
    /// (φ, θ) error limited so that ‖Λ e‖ ≤ `max_rate_rad_s` (∞ = no limit).
    pub fn torque_demand(
        &mut self,
        euler: DVec3,
        rate: DVec3,
        target: DVec3,
        sun_distance_m: f64,
        max_rate_rad_s: f64,
    ) -> DVec3 {
        let g = &self.cfg.smc;
        let lambda = DVec3::from_array(g.lambda);
        let d = euler - target;
        let mut error = DVec3::new(
            frames::wrap_angle(d.x),
            frames::wrap_angle(d.y),
            frames::wrap_angle(d.z),
        );
        let transverse_rate = DVec2::new(lambda.x * error.x, lambda.y * error.y).length();
        // d(e)/dt as the surface sees it: a limited error has a constant magnitude, so its
        // rate is (nearly) zero; keeping −Λ ė there would brake the precession to half the
        // limit.
        let mut error_rate = rate;
        if transverse_rate > max_rate_rad_s {
            let k = max_rate_rad_s / transverse_rate;
            error.x *= k;
            error.y *= k;
            error_rate.x = 0.0;
            error_rate.y = 0.0;
        }
        let surface = rate + lambda * error;
        self.last_surface = surface;
        let switch = |s: f64| {
            if g.boundary_layer > 0.0 {
                (s / g.boundary_layer).clamp(-1.0, 1.0)
            } else {
                sgn(s)
            }
        };
        let switching = DVec3::new(switch(surface.x), switch(surface.y), switch(surface.z));
        let accel = -lambda * error_rate
            - DVec3::from_array(g.k1) * switching
            - DVec3::from_array(g.k2) * surface;
        let model = ReducedModel::new(&self.cfg.model, sun_distance_m);
        let drift_rate = match g.gyroscopic_term {
            GyroscopicTerm::Measured => rate,
            // Φ̇_r = Φ̇ − S = −Λ e (Φ̇_d = 0); ψ not controlled: its measured rate (the real
            // spin excess, which sets h).
            GyroscopicTerm::Reference => {
                let r = -lambda * error;
                DVec3::new(r.x, r.y, if g.control_psi { r.z } else { rate.z })
            }
        };
        let want = accel - model.drift(euler, drift_rate);
        if g.control_psi {
            model.input_matrix_inverse(euler) * want
        } else {
            // τ_z = 0: the φ, θ rows of Φ̈ = F + G τ with the first two columns of G.
            let gm = model.input_matrix(euler);
            let g2 = DMat2::from_cols(gm.col(0).truncate(), gm.col(1).truncate());
            if g2.determinant().abs() < 1e-300 {
                return DVec3::ZERO;
            }
            let t = g2.inverse() * DVec2::new(want.x, want.y);
            DVec3::new(t.x, t.y, 0.0)
        }
    }

    /// The precession rate the actuators sustain towards `n_d`, times the configured
    /// fraction, rad/s (∞ when the limit is off).
    fn max_rate(&self, n_d: DVec3, spin_rate_rad_s: f64) -> f64 {
        let fraction = self.cfg.smc.rate_limit_fraction;
        if fraction <= 0.0 {
            return f64::INFINITY;
        }
        let n = self.geom.n;
        // Torque towards n_d: dh/dt = τ moves n along τ.
        let toward = n_d - n * n.dot(n_d);
        let direction = if toward.length() > 1e-12 {
            toward.normalize()
        } else {
            self.geom.plane_basis().0
        };
        let tau = mapping::available_torque(
            self.cfg.actuation,
            &self.geom,
            direction,
            &self.cfg.model,
            &self.cfg.limits,
        );
        let spin = if spin_rate_rad_s.abs() > 0.0 {
            spin_rate_rad_s.abs()
        } else {
            self.cfg.model.spin_rate_rad_s
        };
        fraction * tau / (self.cfg.model.axial_inertia_kg_m2() * spin)
    }
}

/// sgn with sgn(0) = 0.
fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl ControlLaw for SlidingModeLaw {
    fn name(&self) -> &'static str {
        "smc"
    }

    fn compute(&mut self, estimate: &Estimate, setpoint: &Setpoint, out: &mut Command) {
        begin(estimate, self.cfg.model.baseline_voltage_v, out);
        let euler = DVec3::from_array(estimate.euler_rad);
        let mut rate = DVec3::from_array(estimate.euler_rate_rad_s);
        if !self.geom.update(estimate) || !rate.is_finite() {
            return;
        }
        let tau_f = self.cfg.smc.rate_filter_s;
        if tau_f > 0.0 {
            let t = estimate.header.sim_time_s;
            rate = match self.filtered_rate {
                Some((t_prev, r_prev)) if t > t_prev => {
                    let dt = t - t_prev;
                    r_prev + (rate - r_prev) * (dt / (tau_f + dt))
                }
                Some((_, r_prev)) => r_prev,
                None => rate,
            };
            self.filtered_rate = Some((t, rate));
        }
        let target =
            frames::euler_from_sail_clock(setpoint.sail_angle_rad, setpoint.clock_angle_rad);
        let n_d = self.geom.c_s_o
            * frames::axis_from_sail_clock(setpoint.sail_angle_rad, setpoint.clock_angle_rad);
        let max_rate = self.max_rate(n_d, estimate.spin_rate_rad_s);
        let torque_sp = self.torque_demand(euler, rate, target, self.geom.sun_distance_m, max_rate);
        self.last_torque_sp_nm = torque_sp;
        if !torque_sp.is_finite() {
            return;
        }
        let mapped = realise_torque(&self.cfg, &self.geom, self.geom.c_s_sp * torque_sp, out);
        finish(mapped.saturated, &mut self.saturated_ticks, out);
    }

    fn saturated_ticks(&self) -> u64 {
        self.saturated_ticks
    }

    fn reset(&mut self) {
        self.saturated_ticks = 0;
        self.filtered_rate = None;
    }
}
