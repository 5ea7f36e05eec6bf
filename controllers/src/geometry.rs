//! The sail geometry a law works with, read from an [`Estimate`]: spin axis, lever arms,
//! frames. Kept inside each law (fixed capacity, no allocation per tick).

use crate::math::{DMat3, DVec3};
use esail_bus::{Estimate, MAX_MAIN_TETHERS};
use esail_geometry::frames;

/// Spin axis, remote-unit lever arms and frames of one estimate. All vectors in S.
#[derive(Debug, Clone)]
pub struct SailGeometry {
    /// Number of remote units.
    pub count: usize,
    /// Spin axis n (unit).
    pub n: DVec3,
    /// Hub → remote unit i, m.
    pub lever_m: [DVec3; MAX_MAIN_TETHERS],
    /// C_s←o (columns X_o, Y_o, Z_o in S).
    pub c_s_o: DMat3,
    /// C_s←sp = C_s←o · C_o←sp(φ, θ, ψ) of the estimate.
    pub c_s_sp: DMat3,
    /// Unit vector from the Sun to the hub.
    pub sun_to_hub: DVec3,
    /// Distance from the Sun, m.
    pub sun_distance_m: f64,
}

impl Default for SailGeometry {
    fn default() -> Self {
        SailGeometry {
            count: 0,
            n: DVec3::Z,
            lever_m: [DVec3::ZERO; MAX_MAIN_TETHERS],
            c_s_o: DMat3::IDENTITY,
            c_s_sp: DMat3::IDENTITY,
            sun_to_hub: DVec3::X,
            sun_distance_m: 0.0,
        }
    }
}

impl SailGeometry {
    /// Reads the geometry of `estimate`; false (and the geometry unusable) when the estimate
    /// is invalid, non-finite or the hub position defines no orbital frame.
    pub fn update(&mut self, estimate: &Estimate) -> bool {
        let count = (estimate.n_main as usize).min(MAX_MAIN_TETHERS);
        self.count = count;
        if estimate.valid == 0 || count < 3 {
            return false;
        }
        let hub = DVec3::from_array(estimate.hub_pos_helio_m);
        let Some(c_s_o) = frames::orbital_frame(hub) else {
            return false;
        };
        let n = DVec3::from_array(estimate.spin_axis);
        let euler = DVec3::from_array(estimate.euler_rad);
        if !(n.is_finite() && (n.length() - 1.0).abs() < 1e-6 && euler.is_finite()) {
            return false;
        }
        for i in 0..count {
            self.lever_m[i] = DVec3::from_array(estimate.ru_pos_rel_hub_m[i]);
        }
        if !self.lever_m[..count].iter().all(|b| b.is_finite()) {
            return false;
        }
        self.n = n;
        self.c_s_o = c_s_o;
        self.c_s_sp = c_s_o * frames::dcm_from_euler(euler);
        self.sun_distance_m = hub.length();
        self.sun_to_hub = hub / self.sun_distance_m;
        true
    }

    /// The remote units' lever arms in use.
    pub fn levers(&self) -> &[DVec3] {
        &self.lever_m[..self.count]
    }

    /// Unit tangential direction n × b_i / ‖n × b_i‖ at remote unit i (zero if b_i ∥ n).
    pub fn tangential(&self, i: usize) -> DVec3 {
        self.n.cross(self.lever_m[i]).normalize_or_zero()
    }

    /// Two unit vectors completing n to a right-handed basis (e1, e2, n).
    pub fn plane_basis(&self) -> (DVec3, DVec3) {
        let e1 = self.n.any_orthonormal_vector();
        (e1, self.n.cross(e1))
    }
}
