//! Diagnostics computed from the plant's state (physics.md 3.3 and section 4.2): orbit,
//! attitude, spin, shape, tensions, invariants and thrust. Frames and shape measures come
//! from `esail_geometry`, the one definition the estimator uses too (the plant's truth does
//! not depend on the estimator's code).

use crate::math::DVec3;
use crate::plant::Npfem;
use esail_geometry::{frames, shape};

/// Everything the plant can tell about its current state. Allocates (one Vec per
/// per-tether measure): for logs and checks, not for the hot loop.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostics {
    /// Simulated time, s.
    pub time_s: f64,
    /// Distance of the hub from the Sun, m.
    pub orbit_radius_m: f64,
    /// Spin axis: unit vector along the internal angular momentum, S axes.
    pub spin_axis: DVec3,
    /// Sail angle α of the spin axis, deg, in [0, 180].
    pub sail_angle_deg: f64,
    /// Clock angle δ of the spin axis, deg, in (−180, 180].
    pub clock_angle_deg: f64,
    /// Spin rate about the spin axis from the remote units, rad/s.
    pub spin_rate_rad_s: f64,
    /// Coning angle of each main tether (hub → remote unit against the spin plane), deg.
    pub coning_deg: Vec<f64>,
    /// Angle between main tether i and i+1 about the spin axis, deg.
    pub adjacent_deg: Vec<f64>,
    /// Largest |adjacent angle − 360°/N|, deg.
    pub adjacent_dev_max_deg: f64,
    /// Signed distance of each remote unit to the reference plane (physics.md §6), m.
    pub coplanarity_m: Vec<f64>,
    /// Largest |coplanarity distance|, m.
    pub coplanarity_max_m: f64,
    /// Tension of the root element of each main tether, N.
    pub tension_main_root_n: Vec<f64>,
    /// Largest element tension of each auxiliary tether, N (empty without them).
    pub tension_aux_n: Vec<f64>,
    /// Number of slack elements.
    pub slack_elements: u32,
    /// Internal energy (kinetic about the centre of mass + strain), J.
    pub energy_internal_j: f64,
    /// Strain energy alone, J.
    pub strain_energy_j: f64,
    /// Angular momentum about the centre of mass, N·m·s, S axes.
    pub angular_momentum_internal_nms: DVec3,
    /// Total propulsive force, N, S axes.
    pub thrust_n: DVec3,
    /// Angle between the thrust and the Sun → sail direction, deg (0 with no thrust).
    pub thrust_angle_deg: f64,
    /// Solar-wind speed, m/s.
    pub solar_wind_speed_m_s: f64,
}

/// What [`Diagnostics`] are computed from, for any model.
pub(crate) struct Parts {
    pub time_s: f64,
    pub hub_helio_m: DVec3,
    /// Remote units relative to the hub, m, m/s (S axes).
    pub ru_pos: Vec<DVec3>,
    pub ru_vel: Vec<DVec3>,
    pub angular_momentum_nms: DVec3,
    pub energy_internal_j: f64,
    pub strain_energy_j: f64,
    pub tension_main_root_n: Vec<f64>,
    pub tension_aux_n: Vec<f64>,
    pub slack_elements: u32,
    pub thrust_n: DVec3,
    pub solar_wind_speed_m_s: f64,
}

impl Diagnostics {
    /// The orbit, attitude, spin and shape measures of a state's parts.
    pub(crate) fn from_parts(p: Parts) -> Diagnostics {
        let n = p.ru_pos.len();
        let hub = p.hub_helio_m;
        let h = p.angular_momentum_nms;
        let axis = h.normalize_or_zero();
        let c_s_o = frames::orbital_frame(hub).unwrap_or(glam::DMat3::IDENTITY);
        let (alpha, delta) = frames::sail_clock_from_axis(c_s_o.transpose() * axis);
        let (ru_pos, ru_vel) = (&p.ru_pos, &p.ru_vel);
        let mut coning = vec![0.0; n];
        shape::coning_angles(ru_pos, axis, &mut coning);
        let mut adjacent = vec![0.0; n];
        shape::adjacent_angles(ru_pos, axis, &mut adjacent);
        let mut coplanarity = vec![0.0; n];
        shape::coplanarity(ru_pos, axis, &mut coplanarity);
        let nominal = 2.0 * std::f64::consts::PI / n as f64;
        let adjacent_dev_max = adjacent
            .iter()
            .map(|a| (a - nominal).abs())
            .fold(0.0, f64::max);
        let thrust = p.thrust_n;
        let thrust_angle_deg = if thrust.length() > 0.0 {
            thrust.angle_between(hub).to_degrees()
        } else {
            0.0
        };
        Diagnostics {
            time_s: p.time_s,
            orbit_radius_m: hub.length(),
            spin_axis: axis,
            sail_angle_deg: alpha.to_degrees(),
            clock_angle_deg: delta.to_degrees(),
            spin_rate_rad_s: shape::spin_rate(ru_pos, ru_vel, axis),
            coning_deg: coning.iter().map(|c| c.to_degrees()).collect(),
            adjacent_deg: adjacent.iter().map(|a| a.to_degrees()).collect(),
            adjacent_dev_max_deg: adjacent_dev_max.to_degrees(),
            coplanarity_max_m: coplanarity.iter().map(|c| c.abs()).fold(0.0, f64::max),
            coplanarity_m: coplanarity,
            tension_main_root_n: p.tension_main_root_n,
            tension_aux_n: p.tension_aux_n,
            slack_elements: p.slack_elements,
            energy_internal_j: p.energy_internal_j,
            strain_energy_j: p.strain_energy_j,
            angular_momentum_internal_nms: h,
            thrust_n: thrust,
            thrust_angle_deg,
            solar_wind_speed_m_s: p.solar_wind_speed_m_s,
        }
    }
}

impl Npfem {
    /// The diagnostics of the current state (re-evaluates the forces, hence `&mut`).
    pub fn diagnostics(&mut self) -> Diagnostics {
        let totals = self.evaluate_now();
        let mesh = &self.model.mesh;
        let n = mesh.n_main;
        let mut inv = self.model.invariants(&self.pos, &self.vel);
        self.include_rigid_hub(&mut inv); // no-op for the lumped hub
        let ru_pos: Vec<DVec3> = (0..n)
            .map(|t| self.pos[mesh.remote_unit(t)] - self.pos[0])
            .collect();
        let ru_vel: Vec<DVec3> = (0..n)
            .map(|t| self.vel[mesh.remote_unit(t)] - self.vel[0])
            .collect();
        let tension = &self.scratch.buffers.tension_n;
        let tension_aux_n = if mesh.per_aux > 0 {
            (0..n)
                .map(|t| {
                    (0..mesh.per_aux)
                        .map(|j| tension[mesh.aux_element(t, j)])
                        .fold(0.0, f64::max)
                })
                .collect()
        } else {
            Vec::new()
        };
        Diagnostics::from_parts(Parts {
            time_s: self.time_s(),
            hub_helio_m: self.hub_position_helio_m(),
            ru_pos,
            ru_vel,
            angular_momentum_nms: inv.angular_momentum_nms,
            energy_internal_j: inv.energy_j(),
            strain_energy_j: inv.strain_j,
            tension_main_root_n: (0..n).map(|t| tension[mesh.root_element(t)]).collect(),
            tension_aux_n,
            slack_elements: totals.slack_elements,
            thrust_n: totals.thrust_n,
            solar_wind_speed_m_s: self.solar_wind_speed_m_s(),
        })
    }
}
