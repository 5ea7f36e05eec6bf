//! Initial attitude: the spin-plane axes from the configured sail, clock and phase angles
//! (physics.md section 1).

use crate::config::SailConfig;
use crate::math::{DMat3, DVec3};
use esail_geometry::frames;

/// Spin-plane axes at t = 0, S components: remote unit 1 lies along `e1`, the sail spins
/// counter-clockwise about `n`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpinPlaneAxes {
    /// Direction of remote unit 1.
    pub e1: DVec3,
    /// n × e1.
    pub e2: DVec3,
    /// Spin axis.
    pub n: DVec3,
}

/// Axes of the sp frame at t = 0 in S. Its attitude in the orbital frame of a hub at
/// `hub_pos` is the study's C_o←sp = R_z(δ) R_y(α) (so α = 30°, δ = 90° gives (φ, θ, ψ) =
/// (−30°, 0°, 90°), physics.md §1), turned by the configured spin phase about n. A negative
/// α means (|α|, δ + 180°).
pub fn spin_plane_axes(cfg: &SailConfig, hub_pos: DVec3) -> SpinPlaneAxes {
    let (alpha, delta) = frames::normalize_sail_clock(
        cfg.initial.sail_angle_deg.to_radians(),
        cfg.initial.clock_angle_deg.to_radians(),
    );
    let mut euler = frames::euler_from_sail_clock(alpha, delta);
    euler.z += cfg.initial.spin_phase_deg.to_radians();
    let c_o_sp = frames::dcm_from_euler(euler);
    let c_s_o = frames::orbital_frame(hub_pos).unwrap_or(DMat3::IDENTITY);
    let c = c_s_o * c_o_sp;
    SpinPlaneAxes {
        e1: c.x_axis,
        e2: c.y_axis,
        n: c.z_axis,
    }
}
