//! The reduced-order attitude model (physics.md §5), exact axisymmetric form: the rigid
//! spinning disc the sliding-mode law is derived from and the reduced plant integrates.
//!
//! State: Euler angles Φ = (φ, θ, ψ) of the spin-plane frame sp in the orbital frame O and
//! their rates. With E(Φ) = [[cθ cψ, sψ, 0], [−cθ sψ, cψ, 0], [sθ, 0, 1]]:
//! ω_sp/o = E Φ̇, the sp frame's angular velocity ω_f = Cᵀ ω_o/s + E Φ̇ (Cᵀ = C_sp←o,
//! ω_o/s = ω_orb k, k = −X_o on a circular ecliptic orbit), the body's ω = ω_f + Ω e_z.
//! In the non-spinning sp frame, I ω̇ + ω_f × (I ω) = τ. Differentiating ω_f
//! (d(Cᵀ w)/dt = −ω_sp/o × Cᵀ w) gives Φ̈ = F(Φ, Φ̇) + G(Φ) τ with
//! F = E⁻¹[−I⁻¹ (ω_f × I ω) + ω_sp/o × Cᵀ w − Ė Φ̇] and G = E⁻¹ I⁻¹, singular at θ = ±90°.

use crate::frames;
use crate::math::{DMat3, DVec3};
use crate::sail::SailModel;

/// The rigid axisymmetric sail: inertia, nominal spin and orbital rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReducedModel {
    /// Transverse inertia J = I_x = I_y, kg·m².
    pub transverse_inertia_kg_m2: f64,
    /// Axial inertia I_z, kg·m².
    pub axial_inertia_kg_m2: f64,
    /// Spin rate Ω of the body relative to the sp frame, rad/s.
    pub spin_rate_rad_s: f64,
    /// Orbital rate ω_orb, rad/s.
    pub orbital_rate_rad_s: f64,
}

impl ReducedModel {
    /// The model of a sail at `sun_distance_m` (circular orbit).
    pub fn new(model: &SailModel, sun_distance_m: f64) -> Self {
        ReducedModel {
            transverse_inertia_kg_m2: model.transverse_inertia_kg_m2(),
            axial_inertia_kg_m2: model.axial_inertia_kg_m2(),
            spin_rate_rad_s: model.spin_rate_rad_s,
            orbital_rate_rad_s: frames::orbital_rate_rad_s(model.mu_sun_m3_s2, sun_distance_m),
        }
    }

    /// Inertia tensor in sp axes, kg·m².
    pub fn inertia(&self) -> DMat3 {
        let j = self.transverse_inertia_kg_m2;
        DMat3::from_diagonal(DVec3::new(j, j, self.axial_inertia_kg_m2))
    }

    /// E(Φ): ω_sp/o = E Φ̇.
    pub fn rate_matrix(euler: DVec3) -> DMat3 {
        let (sth, cth) = euler.y.sin_cos();
        let (sps, cps) = euler.z.sin_cos();
        // Columns of [[cθ cψ, sψ, 0], [−cθ sψ, cψ, 0], [sθ, 0, 1]].
        DMat3::from_cols(
            DVec3::new(cth * cps, -cth * sps, sth),
            DVec3::new(sps, cps, 0.0),
            DVec3::Z,
        )
    }

    /// dE/dt · Φ̇.
    fn rate_matrix_dot_times(euler: DVec3, rate: DVec3) -> DVec3 {
        let (sth, cth) = euler.y.sin_cos();
        let (sps, cps) = euler.z.sin_cos();
        let d_theta = DMat3::from_cols(
            DVec3::new(-sth * cps, sth * sps, cth),
            DVec3::ZERO,
            DVec3::ZERO,
        );
        let d_psi = DMat3::from_cols(
            DVec3::new(-cth * sps, -cth * cps, 0.0),
            DVec3::new(cps, -sps, 0.0),
            DVec3::ZERO,
        );
        (d_theta * rate.y + d_psi * rate.z) * rate
    }

    /// ω_o/s in O: ω_orb k with k = −X_o.
    fn orbit_rate_o(&self) -> DVec3 {
        DVec3::new(-self.orbital_rate_rad_s, 0.0, 0.0)
    }

    /// Angular velocity ω_f of the sp frame relative to S, in sp axes, rad/s.
    pub fn frame_rate(&self, euler: DVec3, rate: DVec3) -> DVec3 {
        frames::dcm_from_euler(euler).transpose() * self.orbit_rate_o()
            + Self::rate_matrix(euler) * rate
    }

    /// The body's angular velocity ω = ω_f + Ω e_z, sp axes, rad/s.
    pub fn body_rate(&self, euler: DVec3, rate: DVec3) -> DVec3 {
        self.frame_rate(euler, rate) + DVec3::Z * self.spin_rate_rad_s
    }

    /// The Euler rates at which the sp frame does not rotate in inertial space (ω_f = 0):
    /// Φ̇ = −E⁻¹ Cᵀ ω_o/s. The spin axis is then fixed in S and h = I_z Ω n.
    pub fn inertially_fixed_rate(&self, euler: DVec3) -> DVec3 {
        -(Self::rate_matrix(euler).inverse()
            * (frames::dcm_from_euler(euler).transpose() * self.orbit_rate_o()))
    }

    /// Φ̈ under the torque `torque_sp_nm` (sp axes), rad/s².
    pub fn euler_accel(&self, euler: DVec3, rate: DVec3, torque_sp_nm: DVec3) -> DVec3 {
        let inertia = self.inertia();
        let w_f = self.frame_rate(euler, rate);
        let w = w_f + DVec3::Z * self.spin_rate_rad_s;
        let w_dot = inertia.inverse() * (torque_sp_nm - w_f.cross(inertia * w));
        let w_sp_o = Self::rate_matrix(euler) * rate;
        let orbit_sp = frames::dcm_from_euler(euler).transpose() * self.orbit_rate_o();
        let rhs = w_dot + w_sp_o.cross(orbit_sp) - Self::rate_matrix_dot_times(euler, rate);
        Self::rate_matrix(euler).inverse() * rhs
    }

    /// F(Φ, Φ̇): Φ̈ with no torque.
    pub fn drift(&self, euler: DVec3, rate: DVec3) -> DVec3 {
        self.euler_accel(euler, rate, DVec3::ZERO)
    }

    /// G(Φ) = E⁻¹ I⁻¹.
    pub fn input_matrix(&self, euler: DVec3) -> DMat3 {
        Self::rate_matrix(euler).inverse() * self.inertia().inverse()
    }

    /// G(Φ)⁻¹ = I E.
    pub fn input_matrix_inverse(&self, euler: DVec3) -> DMat3 {
        self.inertia() * Self::rate_matrix(euler)
    }
}
