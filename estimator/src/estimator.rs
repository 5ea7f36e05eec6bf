//! The geometric spin-vector estimator (physics.md §6): one [`Estimate`] from one
//! [`PlantState`], allocation-free. Remote units with no reading or an inconsistent one are
//! flagged ([`crate::flags`]) and left out; the estimate says which, and which method it
//! fell back to ([`EstimateMethod`]).

use crate::config::{ConfigError, EstimatorConfig, Method};
use crate::flags::{self, bit};
use esail_bus::faults::{PositionFault, PositionFaultKind};
use esail_bus::{Estimate, EstimateMethod, MAX_MAIN_TETHERS, PlantState};
use esail_geometry::math::{DMat3, DVec3};
use esail_geometry::{frames, shape};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};

/// Relative size of ‖P_ij × P_jk‖ against ‖P_ij‖‖P_jk‖ below which the three units are
/// taken as collinear (sine of the angle between the two chords).
const DEGENERATE_SINE: f64 = 1e-9;

/// Most position-fault windows the estimator keeps (the bench sends at most 48 timed events).
pub const MAX_POSITION_FAULTS: usize = 48;

/// Estimates the spin axis, attitude angles, spin rate and shape of the sail from the
/// remote-unit positions and velocities of successive plant states.
///
/// Holds the previous estimate (for the Euler-angle rates and for holding the last good
/// values when a state is degenerate), the noise generator, the position-fault windows of
/// the run and each unit's last trusted reading.
pub struct Estimator {
    config: EstimatorConfig,
    noise: Option<(StdRng, Normal<f64>)>,
    /// Time and Euler angles of the previous valid estimate.
    previous: Option<(f64, DVec3)>,
    /// The last valid estimate: what an invalid update reports, with `valid = 0`.
    last_valid: Estimate,
    /// Position-fault windows, in the order received.
    position_faults: Vec<PositionFault>,
    /// Units with no reading in this update (bit i for unit i + 1).
    missing: u64,
    /// Threshold of the consistency test in the last update, m.
    last_threshold_m: f64,
    /// Each unit's last trusted reading and its time, s (for a flagged unit's lever arm).
    last_trusted: [Option<(f64, DVec3)>; MAX_MAIN_TETHERS],
    pos: [DVec3; MAX_MAIN_TETHERS],
    vel: [DVec3; MAX_MAIN_TETHERS],
    /// The trusted units' positions and velocities, packed (plane fit, spin rate).
    trusted_pos: [DVec3; MAX_MAIN_TETHERS],
    trusted_vel: [DVec3; MAX_MAIN_TETHERS],
}

/// The spin axis found and how.
struct Attitude {
    axis_s: DVec3,
    c_s_o: DMat3,
    method: EstimateMethod,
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
            position_faults: Vec::with_capacity(MAX_POSITION_FAULTS),
            missing: 0,
            last_threshold_m: 0.0,
            last_trusted: [None; MAX_MAIN_TETHERS],
            pos: [DVec3::ZERO; MAX_MAIN_TETHERS],
            vel: [DVec3::ZERO; MAX_MAIN_TETHERS],
            trusted_pos: [DVec3::ZERO; MAX_MAIN_TETHERS],
            trusted_vel: [DVec3::ZERO; MAX_MAIN_TETHERS],
        })
    }

    /// Adds a position-fault window (the `position-bias` and `position-dropout` events); one
    /// equal to a window already there is ignored (a restarted process is sent every window
    /// again), and beyond [`MAX_POSITION_FAULTS`] windows the rest are ignored.
    pub fn add_position_fault(&mut self, fault: PositionFault) {
        if !self.position_faults.contains(&fault)
            && self.position_faults.len() < MAX_POSITION_FAULTS
        {
            self.position_faults.push(fault);
        }
    }

    /// The threshold of the consistency test in the last update, m ([`crate::flags`]).
    pub fn last_flag_threshold_m(&self) -> f64 {
        self.last_threshold_m
    }

    /// The settings.
    pub fn config(&self) -> &EstimatorConfig {
        &self.config
    }

    /// Forgets the previous estimate (the next rates are 0) and restarts the noise sequence.
    /// The position-fault windows are kept.
    pub fn reset(&mut self) {
        self.previous = None;
        self.last_valid = Estimate::zeroed();
        self.last_trusted = [None; MAX_MAIN_TETHERS];
        if let Some((rng, _)) = &mut self.noise {
            *rng = StdRng::seed_from_u64(self.config.seed);
        }
    }

    /// Fills every field of `out` except `header` and `source` from `state`.
    ///
    /// Remote units with no reading (a `position-dropout` window, a non-finite position) or
    /// whose reading fails the consistency test of [`crate::flags`] are flagged
    /// (`out.flagged_units`) and left out: the spin axis comes from the configured method
    /// when it needs none of them, else from another triple of trusted units (three-point),
    /// else from the plane through the trusted units, else the last estimate is held;
    /// `out.method` says which. A flagged unit's position in the estimate is its last trusted
    /// reading turned about the axis by the spin since (the controllers' lever arm), or its
    /// reading as it is when it had none; the spin rate uses the trusted units only.
    ///
    /// `out.valid` is 1 when the spin axis is determined: at least three remote units, the
    /// units used exist and are not collinear, every position used is finite and the hub is
    /// off the ecliptic poles. Otherwise `valid` is 0, `method` is `Held` and the attitude
    /// fields repeat the last valid estimate (zeros before the first), with zero rates.
    ///
    /// Euler-angle rates are finite differences against the previous valid estimate,
    /// with each angle difference wrapped into (−π, π]; 0 on the first estimate and when
    /// the simulated time does not advance.
    pub fn update(&mut self, state: &PlantState, out: &mut Estimate) {
        let count = (state.n_main as usize).min(MAX_MAIN_TETHERS);
        let t = state.header.sim_time_s;
        self.read_remote_units(state, count);
        let pos = &self.pos[..count];
        self.last_threshold_m = flags::threshold_m(
            pos,
            self.missing,
            self.config.flag_threshold_m,
            self.config.noise_std_m,
        );
        let flagged = flags::flag_units(pos, self.missing, self.last_threshold_m);
        let trusted = self.pack_trusted(count, flagged);
        out.n_main = count as u32;
        out.hub_pos_helio_m = state.hub_pos_helio_m;
        out.hub_vel_helio_m_s = state.hub_vel_helio_m_s;
        out.flagged_units = flagged;
        out.reserved_method = 0;
        copy_hub(state, out);
        match self.attitude(state, count, flagged, trusted) {
            Some(Attitude {
                axis_s,
                c_s_o,
                method,
            }) => {
                let spin_rate = shape::spin_rate(
                    &self.trusted_pos[..trusted],
                    &self.trusted_vel[..trusted],
                    axis_s,
                );
                self.stand_in_for_flagged(count, flagged, t, axis_s, spin_rate);
                let pos = &self.pos[..count];
                let n_o = c_s_o.transpose() * axis_s;
                let (alpha, delta) = frames::sail_clock_from_axis(n_o);
                let phase = frames::in_plane_phase(c_s_o.transpose() * pos[0], n_o);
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
                self.previous = Some((t, euler));
                out.valid = 1;
                out.method = method as u32;
                out.spin_axis = axis_s.to_array();
                out.spin_axis_orbital = n_o.to_array();
                out.sail_angle_rad = alpha;
                out.clock_angle_rad = delta;
                out.euler_rad = euler.to_array();
                out.euler_rate_rad_s = rate.to_array();
                out.spin_rate_rad_s = spin_rate;
                shape::coning_angles(pos, axis_s, &mut out.coning_rad);
                shape::adjacent_angles(pos, axis_s, &mut out.adjacent_angle_rad);
                shape::coplanarity(pos, axis_s, &mut out.coplanarity_m);
                for i in count..MAX_MAIN_TETHERS {
                    out.coning_rad[i] = 0.0;
                    out.adjacent_angle_rad[i] = 0.0;
                    out.coplanarity_m[i] = 0.0;
                }
                if out.hub_rate_valid == 1 {
                    out.nutation_rad = angle_rad(DVec3::from_array(out.hub_axis), axis_s);
                }
                copy_attitude(out, &mut self.last_valid);
            }
            None => {
                copy_attitude(&self.last_valid, out);
                out.valid = 0;
                out.method = EstimateMethod::Held as u32;
                out.euler_rate_rad_s = [0.0; 3];
            }
        }
        for i in 0..MAX_MAIN_TETHERS {
            out.ru_pos_rel_hub_m[i] = if i < count {
                self.pos[i].to_array()
            } else {
                [0.0; 3]
            };
        }
    }

    /// Copies the remote units' positions (with noise and the position faults of this time)
    /// and velocities into scratch; the units with no reading go to `missing` (position
    /// zero).
    fn read_remote_units(&mut self, state: &PlantState, count: usize) {
        let t = state.header.sim_time_s;
        self.missing = 0;
        for i in 0..count {
            let mut p = DVec3::from_array(state.ru_pos_rel_hub_m[i]);
            if let Some((rng, normal)) = &mut self.noise {
                // Drawn for every unit, read or not: the noise sequence does not depend on
                // the faults.
                p += DVec3::new(normal.sample(rng), normal.sample(rng), normal.sample(rng));
            }
            let mut v = DVec3::from_array(state.ru_vel_rel_hub_m_s[i]);
            for fault in &self.position_faults {
                if fault.unit as usize != i || !fault.covers(t) {
                    continue;
                }
                match fault.kind {
                    PositionFaultKind::Bias { bias_m } => p += DVec3::from_array(bias_m),
                    PositionFaultKind::Dropout => self.missing |= bit(i),
                }
            }
            if self.missing & bit(i) != 0 || !(p.is_finite() && v.is_finite()) {
                self.missing |= bit(i);
                p = DVec3::ZERO;
                v = DVec3::ZERO;
            }
            self.pos[i] = p;
            self.vel[i] = v;
        }
    }

    /// Packs the units not `flagged` into `trusted_pos`/`trusted_vel` and remembers their
    /// readings; their number.
    fn pack_trusted(&mut self, count: usize, flagged: u64) -> usize {
        let mut n = 0;
        for i in 0..count {
            if flagged & bit(i) == 0 {
                self.trusted_pos[n] = self.pos[i];
                self.trusted_vel[n] = self.vel[i];
                n += 1;
            }
        }
        n
    }

    /// Puts a stand-in in `pos` for each flagged unit (its last trusted reading turned about
    /// `axis_s` by the spin since; its reading as it is when it had none), and remembers the
    /// trusted units' readings.
    fn stand_in_for_flagged(
        &mut self,
        count: usize,
        flagged: u64,
        t: f64,
        axis_s: DVec3,
        spin_rate: f64,
    ) {
        for i in 0..count {
            if flagged & bit(i) == 0 {
                self.last_trusted[i] = Some((t, self.pos[i]));
            } else if let Some((t_read, p)) = self.last_trusted[i] {
                self.pos[i] = DMat3::from_axis_angle(axis_s, spin_rate * (t - t_read)) * p;
            }
        }
    }

    /// The spin axis in S, the orbital frame C_s←o and the method used, or `None` when
    /// undetermined (hold).
    fn attitude(
        &self,
        state: &PlantState,
        count: usize,
        flagged: u64,
        trusted: usize,
    ) -> Option<Attitude> {
        if count < 3 || trusted < 3 {
            return None;
        }
        let c_s_o = frames::orbital_frame(DVec3::from_array(state.hub_pos_helio_m))?;
        let h: DVec3 = self.trusted_pos[..trusted]
            .iter()
            .zip(&self.trusted_vel[..trusted])
            .map(|(b, v)| b.cross(*v))
            .sum();
        let orient = if h.is_finite() { h } else { DVec3::ZERO };
        let plane_fit = || shape::fit_plane(&self.trusted_pos[..trusted], orient);
        let (mut axis, method) = match self.config.method {
            Method::ThreePoint => {
                let [i, j, k] = self.config.units;
                if i.max(j).max(k) >= count {
                    return None;
                }
                let usable = |u: [usize; 3]| u.iter().all(|&x| flagged & bit(x) == 0);
                if usable(self.config.units) {
                    (
                        three_point(&self.pos, self.config.units)?,
                        EstimateMethod::ThreePoint,
                    )
                } else if let Some(axis) = (1..count)
                    .map(|s| [(i + s) % count, (j + s) % count, (k + s) % count])
                    .filter(|&u| usable(u))
                    .find_map(|u| three_point(&self.pos, u))
                {
                    (axis, EstimateMethod::OtherTriple)
                } else {
                    (plane_fit()?.normal, EstimateMethod::PlaneFitWithoutFlagged)
                }
            }
            Method::PlaneFit => {
                let method = if flagged == 0 {
                    EstimateMethod::PlaneFit
                } else {
                    EstimateMethod::PlaneFitWithoutFlagged
                };
                (plane_fit()?.normal, method)
            }
        };
        // Orient along the spin angular momentum; with no usable velocities keep the
        // counter-clockwise order of the units.
        if h.is_finite() && axis.dot(h) < 0.0 {
            axis = -axis;
        }
        Some(Attitude {
            axis_s: axis,
            c_s_o,
            method,
        })
    }
}

/// The normal (P_ij × P_jk)/‖P_ij × P_jk‖ of units `[i, j, k]` (physics.md §6, 3.7), or
/// `None` when they are (nearly) collinear.
fn three_point(pos: &[DVec3], [i, j, k]: [usize; 3]) -> Option<DVec3> {
    let p_ij = pos[j] - pos[i];
    let p_jk = pos[k] - pos[j];
    let cross = p_ij.cross(p_jk);
    let scale = p_ij.length() * p_jk.length();
    (cross.length().partial_cmp(&(DEGENERATE_SINE * scale)) == Some(std::cmp::Ordering::Greater))
        .then(|| cross.normalize())
}

/// Passes the rigid hub's gyro and attitude through from the state (a hub sensor, not a
/// geometric estimate); the nutation is set once the spin axis is known.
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
