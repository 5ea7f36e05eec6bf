//! Internal energy and angular momentum of the sail about its centre of mass (physics.md
//! 3.3 item 2), with the same mass matrix as the dynamics: for linear elements
//! ∫ρ x × v ds = Σ_ij M_ij x_i × v_j and ∫ρ v²/2 ds = ½ Σ_ij M_ij v_i · v_j exactly.

use crate::math::DVec3;
use crate::model::Model;

/// Centre of mass and the internal invariants of a state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Invariants {
    /// Centre of mass relative to the coordinates' origin, m.
    pub centre_of_mass_m: DVec3,
    /// Velocity of the centre of mass, m/s.
    pub centre_of_mass_vel_m_s: DVec3,
    /// Kinetic energy relative to the centre of mass, J.
    pub kinetic_j: f64,
    /// Strain energy, J.
    pub strain_j: f64,
    /// Angular momentum about the centre of mass, N·m·s.
    pub angular_momentum_nms: DVec3,
}

impl Invariants {
    /// Internal energy (kinetic about the centre of mass + strain), J.
    pub fn energy_j(&self) -> f64 {
        self.kinetic_j + self.strain_j
    }
}

impl Model {
    /// The invariants of positions `pos` and velocities `vel` (any common origin).
    /// Allocation-free.
    pub fn invariants(&self, pos: &[DVec3], vel: &[DVec3]) -> Invariants {
        let m = self.total_mass_kg;
        let mut cm = DVec3::ZERO;
        let mut vcm = DVec3::ZERO;
        for i in 0..pos.len() {
            cm += self.node_mass_kg[i] * (pos[i] - pos[0]);
            vcm += self.node_mass_kg[i] * (vel[i] - vel[0]);
        }
        cm /= m;
        vcm /= m;
        let (x0, v0) = (pos[0] + cm, vel[0] + vcm);
        let a = &self.mass;
        let mut kinetic = 0.0;
        let mut h = DVec3::ZERO;
        for i in 0..a.n {
            let (xi, vi) = (pos[i] - x0, vel[i] - v0);
            for k in a.row_start[i]..a.row_start[i + 1] {
                let j = a.col[k];
                let vj = vel[j] - v0;
                kinetic += a.val[k] * vi.dot(vj);
                h += a.val[k] * xi.cross(vj);
            }
        }
        Invariants {
            centre_of_mass_m: x0,
            centre_of_mass_vel_m_s: v0,
            kinetic_j: 0.5 * kinetic,
            strain_j: self.strain_energy_j(pos),
            angular_momentum_nms: h,
        }
    }
}
