//! The geometric spin-vector estimator (physics.md §6): one [`Estimate`] from one
//! [`PlantState`], allocation-free.

use crate::config::{ConfigError, EstimatorConfig, Method};
use esail_bus::{Estimate, MAX_MAIN_TETHERS, PlantState};
use esail_geometry::math::{DMat3, DVec3};
use esail_geometry::{frames, shape};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};

/// Relative size of ‖P_ij × P_jk‖ against ‖P_ij‖‖P_jk‖ below which the three units are
/// taken as collinear (sine of the angle between the two chords).
const DEGENERATE_SINE: f64 = 1e-9;

/// Estimates the spin axis, attitude angles, spin rate and shape of the sail from the
/// remote-unit positions and velocities of successive plant states.
///
/// Holds the previous estimate (for the Euler-angle rates and for holding the last good
/// values when a state is degenerate) and the noise generator.
pub struct Estimator {
    config: EstimatorConfig,
    noise: Option<(StdRng, Normal<f64>)>,
    /// Time and Euler angles of the previous valid estimate.
    previous: Option<(f64, DVec3)>,
    /// The last valid estimate: what an invalid update reports, with `valid = 0`.
    last_valid: Estimate,
    pos: [DVec3; MAX_MAIN_TETHERS],
    vel: [DVec3; MAX_MAIN_TETHERS],
}

impl Estimator {
    /// An estimator with these settings, or the reason they are refused.
    pub fn new(config: EstimatorConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let noise = (config.noise_std_m > 0.0).then(|| {
            let normal = Normal::new(0.0, config.noise_std_m).expect("std validated finite, > 0");
            (StdRng::seed_from_u64(config.seed), normal)
        });
        Ok(Estimator {
            config,
            noise,
            previous: None,
            last_valid: Estimate::zeroed(),
            pos: [DVec3::ZERO; MAX_MAIN_TETHERS],
            vel: [DVec3::ZERO; MAX_MAIN_TETHERS],
        })
    }

    /// The settings.
    pub fn config(&self) -> &EstimatorConfig {
        &self.config
    }

    /// Forgets the previous estimate (the next rates are 0) and restarts the noise sequence.
    pub fn reset(&mut self) {
        self.previous = None;
        self.last_valid = Estimate::zeroed();
        if let Some((rng, _)) = &mut self.noise {
            *rng = StdRng::seed_from_u64(self.config.seed);
        }
    }

    /// Fills every field of `out` except `header` and `source` from `state`.
    ///
    /// `out.valid` is 1 when the spin axis is determined: at least three remote units, the
    /// chosen units exist and are not collinear (or, for the plane fit, the units are not
    /// all on a line), every position and velocity is finite and the hub is off the ecliptic poles.
    /// Otherwise `valid` is 0 and the attitude fields repeat the last valid estimate (zeros
    /// before the first), with zero rates.
    ///
    /// Euler-angle rates are finite differences against the previous valid estimate,
    /// with each angle difference wrapped into (−π, π]; 0 on the first estimate and when
    /// the simulated time does not advance.
    pub fn update(&mut self, state: &PlantState, out: &mut Estimate) {
        let count = (state.n_main as usize).min(MAX_MAIN_TETHERS);
        self.read_remote_units(state, count);
        out.n_main = count as u32;
        out.hub_pos_helio_m = state.hub_pos_helio_m;
        out.hub_vel_helio_m_s = state.hub_vel_helio_m_s;
        for i in 0..MAX_MAIN_TETHERS {
            out.ru_pos_rel_hub_m[i] = if i < count {
                self.pos[i].to_array()
            } else {
                [0.0; 3]
            };
        }
        copy_hub(state, out);
        let t = state.header.sim_time_s;
        match self.attitude(state, count) {
            Some((axis_s, c_s_o)) => {
                let n_o = c_s_o.transpose() * axis_s;
                let (alpha, delta) = frames::sail_clock_from_axis(n_o);
                let phase = frames::in_plane_phase(c_s_o.transpose() * self.pos[0], n_o);
                let psi = frames::wrap_angle(phase - self.config.nominal_spin_rate_rad_s * t);
                let euler = frames::euler_from_axis(n_o, psi);
                let rate = match self.previous {
                    Some((t_prev, e_prev)) if t > t_prev => {
                        let d = euler - e_prev;
                        DVec3::new(
                            frames::wrap_angle(d.x),
                            frames::wrap_angle(d.y),
                            frames::wrap_angle(d.z),
                        ) / (t - t_prev)
                    }
                    _ => DVec3::ZERO,
                };
                out.valid = 1;
                out.spin_axis = axis_s.to_array();
                out.spin_axis_orbital = n_o.to_array();
                out.sail_angle_rad = alpha;
                out.clock_angle_rad = delta;
                out.euler_rad = euler.to_array();
                out.euler_rate_rad_s = rate.to_array();
                out.spin_rate_rad_s =
                    shape::spin_rate(&self.pos[..count], &self.vel[..count], axis_s);
                shape::coning_angles(&self.pos[..count], axis_s, &mut out.coning_rad);
                shape::adjacent_angles(&self.pos[..count], axis_s, &mut out.adjacent_angle_rad);
                shape::coplanarity(&self.pos[..count], axis_s, &mut out.coplanarity_m);
                for i in count..MAX_MAIN_TETHERS {
                    out.coning_rad[i] = 0.0;
                    out.adjacent_angle_rad[i] = 0.0;
                    out.coplanarity_m[i] = 0.0;
                }
                if out.hub_rate_valid == 1 {
                    out.nutation_rad = angle_rad(DVec3::from_array(out.hub_axis), axis_s);
                }
                // Finite inputs can still overflow (positions of 1e300 m, a time of NaN):
                // such an estimate is not valid, and does not become the previous one.
                if t.is_finite() && attitude_is_finite(out) {
                    self.previous = Some((t, euler));
                    copy_attitude(out, &mut self.last_valid);
                } else {
                    self.repeat_last_valid(out);
                }
            }
            None => self.repeat_last_valid(out),
        }
    }

    /// An invalid estimate: the last valid attitude, zero rates, `valid` 0.
    fn repeat_last_valid(&self, out: &mut Estimate) {
        copy_attitude(&self.last_valid, out);
        out.valid = 0;
        out.euler_rate_rad_s = [0.0; 3];
    }

    /// Copies the remote units' positions (with noise) and velocities into scratch.
    fn read_remote_units(&mut self, state: &PlantState, count: usize) {
        for i in 0..count {
            let mut p = DVec3::from_array(state.ru_pos_rel_hub_m[i]);
            if let Some((rng, normal)) = &mut self.noise {
                p += DVec3::new(normal.sample(rng), normal.sample(rng), normal.sample(rng));
            }
            self.pos[i] = p;
            self.vel[i] = DVec3::from_array(state.ru_vel_rel_hub_m_s[i]);
        }
    }

    /// The spin axis in S and the orbital frame C_s←o, or `None` when undetermined.
    fn attitude(&self, state: &PlantState, count: usize) -> Option<(DVec3, DMat3)> {
        let pos = &self.pos[..count];
        // Velocities too: a non-finite one made a "valid" estimate with a NaN spin rate.
        let vel = &self.vel[..count];
        if count < 3 || !pos.iter().chain(vel).all(|p| p.is_finite()) {
            return None;
        }
        let c_s_o = frames::orbital_frame(DVec3::from_array(state.hub_pos_helio_m))?;
        let h: DVec3 = pos
            .iter()
            .zip(&self.vel[..count])
            .map(|(b, v)| b.cross(*v))
            .sum();
        let mut axis = match self.config.method {
            Method::ThreePoint => {
                let [i, j, k] = self.config.units;
                if i.max(j).max(k) >= count {
                    return None;
                }
                let p_ij = pos[j] - pos[i];
                let p_jk = pos[k] - pos[j];
                let cross = p_ij.cross(p_jk);
                let scale = p_ij.length() * p_jk.length();
                if cross.length().partial_cmp(&(DEGENERATE_SINE * scale))
                    != Some(std::cmp::Ordering::Greater)
                {
                    return None;
                }
                cross.normalize()
            }
            Method::PlaneFit => {
                let orient = if h.is_finite() { h } else { DVec3::ZERO };
                shape::fit_plane(pos, orient)?.normal
            }
        };
        // Orient along the spin angular momentum; with no usable velocities keep the
        // counter-clockwise order of the units.
        if h.is_finite() && axis.dot(h) < 0.0 {
            axis = -axis;
        }
        Some((axis, c_s_o))
    }
}

/// Passes the rigid hub's gyro and attitude through from the state (a hub sensor, not a
/// geometric estimate); the nutation is set once the spin axis is known.
/// Every float of the attitude fields (those [`copy_attitude`] copies and the rates) is finite.
fn attitude_is_finite(e: &Estimate) -> bool {
    let vectors = [
        e.spin_axis,
        e.spin_axis_orbital,
        e.euler_rad,
        e.euler_rate_rad_s,
    ];
    let scalars = [
        e.spin_rate_rad_s,
        e.sail_angle_rad,
        e.clock_angle_rad,
        e.nutation_rad,
    ];
    vectors
        .iter()
        .flatten()
        .chain(&scalars)
        .chain(&e.coning_rad)
        .chain(&e.adjacent_angle_rad)
        .chain(&e.coplanarity_m)
        .all(|x| x.is_finite())
}

fn copy_hub(state: &PlantState, out: &mut Estimate) {
    let valid = state.rigid_hub == 1
        && state.hub_axis.iter().all(|c| c.is_finite())
        && state
            .hub_angular_velocity_hub_rad_s
            .iter()
            .all(|c| c.is_finite());
    out.hub_rate_valid = valid as u32;
    out.reserved_hub = 0;
    out.nutation_rad = 0.0;
    if valid {
        out.hub_axis = state.hub_axis;
        out.hub_angular_velocity_hub_rad_s = state.hub_angular_velocity_hub_rad_s;
    } else {
        out.hub_axis = [0.0; 3];
        out.hub_angular_velocity_hub_rad_s = [0.0; 3];
    }
}

/// Angle between two vectors, rad, accurate for tiny angles (atan2 of |a × b| and a · b).
fn angle_rad(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

/// Copies every field an estimate carries about the sail (not header, source, positions).
fn copy_attitude(from: &Estimate, to: &mut Estimate) {
    to.valid = from.valid;
    to.spin_axis = from.spin_axis;
    to.spin_axis_orbital = from.spin_axis_orbital;
    to.spin_rate_rad_s = from.spin_rate_rad_s;
    to.sail_angle_rad = from.sail_angle_rad;
    to.clock_angle_rad = from.clock_angle_rad;
    to.euler_rad = from.euler_rad;
    to.euler_rate_rad_s = from.euler_rate_rad_s;
    to.coning_rad = from.coning_rad;
    to.adjacent_angle_rad = from.adjacent_angle_rad;
    to.coplanarity_m = from.coplanarity_m;
}
