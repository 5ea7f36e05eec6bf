//! Synthetic rigid spinning sails at known attitudes, for the estimator's tests.
#![allow(dead_code)]

use esail_bus::{Estimate, PlantState};
use esail_estimator::Estimator;
use esail_geometry::frames::{dcm_from_euler, orbital_frame};
use glam::DVec3;
use std::f64::consts::PI;

pub const AU_M: f64 = 1.495978707e11;
pub const L_M: f64 = 1e4;
pub const OMEGA0: f64 = 0.004;

/// A rigid sail: hub at orbital longitude `lon`, attitude (φ, θ, ψ) in O, spinning at
/// `omega` rad/s, remote unit 1 at phase ψ + Ω·t in the ψ = 0 spin-plane axes.
pub struct Sail {
    pub lon: f64,
    pub euler: DVec3,
    pub omega: f64,
    pub n_units: usize,
}

impl Sail {
    pub fn state(&self, t: f64) -> Box<PlantState> {
        let mut s = Box::new(PlantState::zeroed());
        s.header.sim_time_s = t;
        s.n_main = self.n_units as u32;
        let hub = DVec3::new(self.lon.cos(), self.lon.sin(), 0.0) * AU_M;
        s.hub_pos_helio_m = hub.to_array();
        let c_s_o = orbital_frame(hub).unwrap();
        let c_s_sp = c_s_o * dcm_from_euler(self.euler);
        let n = c_s_sp.col(2);
        for i in 0..self.n_units {
            let a = self.omega * t + 2.0 * PI * i as f64 / self.n_units as f64;
            let b = c_s_sp * DVec3::new(a.cos(), a.sin(), 0.0) * L_M;
            s.ru_pos_rel_hub_m[i] = b.to_array();
            s.ru_vel_rel_hub_m_s[i] = (n * self.omega).cross(b).to_array();
        }
        s
    }
}

pub fn estimate(est: &mut Estimator, state: &PlantState) -> Box<Estimate> {
    let mut out = Box::new(Estimate::zeroed());
    est.update(state, &mut out);
    out
}

pub fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}
