//! Initial attitude: the spin-plane axes from the configured sail, clock and phase angles
//! (physics.md section 1).

use crate::config::SailConfig;
use crate::math::DVec3;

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

/// Axes of the sp frame with Euler angles (φ, θ, ψ) (1-2-3) of the configured α, δ and ψ in
/// the orbital frame of a hub at `hub_pos`, `hub_vel`. A negative α means (|α|, δ + 180°).
pub fn spin_plane_axes(cfg: &SailConfig, hub_pos: DVec3, hub_vel: DVec3) -> SpinPlaneAxes {
    let mut alpha = cfg.initial.sail_angle_deg.to_radians();
    let mut delta = cfg.initial.clock_angle_deg.to_radians();
    if alpha < 0.0 {
        alpha = -alpha;
        delta += std::f64::consts::PI;
    }
    let psi = cfg.initial.spin_phase_deg.to_radians();
    let n_o = esail_estimator_frames::axis_from_sail_clock(alpha, delta);
    let (phi, theta) = esail_estimator_frames::euler_phi_theta(n_o);
    let c = rotation_x(phi) * rotation_y(theta) * rotation_z(psi);
    let o = esail_estimator_frames::orbital_frame(hub_pos, hub_vel);
    let to_s = |v: DVec3| o[0] * v.x + o[1] * v.y + o[2] * v.z;
    SpinPlaneAxes {
        e1: to_s(c.x_axis),
        e2: to_s(c.y_axis),
        n: to_s(c.z_axis),
    }
}

fn rotation_x(a: f64) -> glam::DMat3 {
    glam::DMat3::from_rotation_x(a)
}
fn rotation_y(a: f64) -> glam::DMat3 {
    glam::DMat3::from_rotation_y(a)
}
fn rotation_z(a: f64) -> glam::DMat3 {
    glam::DMat3::from_rotation_z(a)
}

/// Stand-ins until `esail_estimator::frames` lands (then these calls move there).
mod esail_estimator_frames {
    use crate::math::DVec3;

    /// n_o = (sin α cos δ, sin α sin δ, cos α).
    pub fn axis_from_sail_clock(alpha: f64, delta: f64) -> DVec3 {
        DVec3::new(
            alpha.sin() * delta.cos(),
            alpha.sin() * delta.sin(),
            alpha.cos(),
        )
    }

    /// (3.10): θ = asin(n_x), φ = atan2(−n_y, n_z).
    pub fn euler_phi_theta(n_o: DVec3) -> (f64, f64) {
        (f64::atan2(-n_o.y, n_o.z), n_o.x.clamp(-1.0, 1.0).asin())
    }

    /// Orbital frame axes (X_o, Y_o, Z_o) in S: Z_o = r̂, Y_o = k × r̂ normalised, X_o = Y_o × Z_o.
    pub fn orbital_frame(r: DVec3, _v: DVec3) -> [DVec3; 3] {
        let z = r.normalize();
        let y = DVec3::Z.cross(z).normalize();
        [y.cross(z), y, z]
    }
}
