//! Frames and attitude parameters (physics.md §1).
//!
//! - S: heliocentric ecliptic inertial; vectors on the bus are in S.
//! - O: orbital frame at the hub: Z_o = r̂ (Sun → sail), Y_o = (k × r̂)/‖k × r̂‖,
//!   X_o = Y_o × Z_o.
//! - sp: spin-plane frame, Z_sp = n. Its attitude in O is the 1-2-3 Euler sequence
//!   C_o←sp = R_x(φ) R_y(θ) R_z(ψ).
//!
//! Sail angle α ∈ [0, π] and clock angle δ ∈ (−π, π] give
//! n_o = (sin α cos δ, sin α sin δ, cos α). A negative α means (|α|, δ + π).
//!
//! ψ is not fixed by n. Two conventions are used in this project:
//! - for a *setpoint* given as (α, δ), [`euler_from_sail_clock`] takes
//!   C_o←sp = R_z(δ) R_y(α), which reproduces the study's worked values
//!   (α = 45°, δ = 45° ⇒ φ = −35.26°, θ = 30°, ψ = 54.74°);
//! - the *estimator* measures ψ as the in-plane phase of remote unit 1 (see
//!   [`in_plane_phase`]) minus the nominal spin phase Ω₀·t.
//!
//! All angles in radians.

use crate::math::{DMat3, DVec3};
use std::f64::consts::PI;

/// Ecliptic north pole k (the Z axis of S).
pub const ECLIPTIC_NORTH: DVec3 = DVec3::Z;

/// Wraps an angle into (−π, π], rad.
pub fn wrap_angle(angle_rad: f64) -> f64 {
    if angle_rad > -PI && angle_rad <= PI {
        return angle_rad; // exact for angles already in range
    }
    let wrapped = (angle_rad + PI).rem_euclid(2.0 * PI) - PI;
    if wrapped <= -PI {
        wrapped + 2.0 * PI
    } else {
        wrapped
    }
}

/// The orbital frame O at a hub position (heliocentric, m), as the matrix C_s←o whose
/// columns are X_o, Y_o, Z_o in S. `None` at the Sun or above an ecliptic pole, where
/// Y_o is undefined.
pub fn orbital_frame(hub_pos_helio_m: DVec3) -> Option<DMat3> {
    let r = hub_pos_helio_m.length();
    if !(r.is_finite() && r > 0.0) {
        return None;
    }
    let z_o = hub_pos_helio_m / r;
    let k_cross_r = ECLIPTIC_NORTH.cross(z_o);
    let len = k_cross_r.length();
    if len < 1e-12 {
        return None;
    }
    let y_o = k_cross_r / len;
    let x_o = y_o.cross(z_o);
    Some(DMat3::from_cols(x_o, y_o, z_o))
}

/// Normalizes (α, δ) to α ∈ [0, π], δ ∈ (−π, π]: a negative α means (|α|, δ + π).
pub fn normalize_sail_clock(sail_rad: f64, clock_rad: f64) -> (f64, f64) {
    let n = axis_from_sail_clock(sail_rad, clock_rad);
    let (alpha, delta) = sail_clock_from_axis(n);
    if alpha.abs() < 1e-15 || (PI - alpha).abs() < 1e-15 {
        // δ is undefined along ±Z_o: keep the one given.
        let delta_given = if sail_rad < 0.0 {
            clock_rad + PI
        } else {
            clock_rad
        };
        (alpha, wrap_angle(delta_given))
    } else {
        (alpha, delta)
    }
}

/// Spin axis in O from the sail and clock angles (rad); a negative α is accepted.
pub fn axis_from_sail_clock(sail_rad: f64, clock_rad: f64) -> DVec3 {
    let (sa, ca) = sail_rad.sin_cos();
    let (sd, cd) = clock_rad.sin_cos();
    DVec3::new(sa * cd, sa * sd, ca)
}

/// Sail angle α ∈ [0, π] and clock angle δ ∈ (−π, π] of a spin axis in O (need not be
/// unit length; δ = 0 along ±Z_o).
pub fn sail_clock_from_axis(n_o: DVec3) -> (f64, f64) {
    let n = n_o.normalize_or_zero();
    let alpha = n.z.clamp(-1.0, 1.0).acos();
    let delta = if n.x == 0.0 && n.y == 0.0 {
        0.0
    } else {
        wrap_angle(n.y.atan2(n.x))
    };
    (alpha, delta)
}

/// Direction cosine matrix C_o←sp = R_x(φ) R_y(θ) R_z(ψ) of Euler angles (φ, θ, ψ), rad.
pub fn dcm_from_euler(euler_rad: DVec3) -> DMat3 {
    DMat3::from_rotation_x(euler_rad.x)
        * DMat3::from_rotation_y(euler_rad.y)
        * DMat3::from_rotation_z(euler_rad.z)
}

/// Euler angles (φ, θ, ψ) of C_o←sp; θ ∈ [−π/2, π/2], φ and ψ in (−π, π].
pub fn euler_from_dcm(c_o_sp: &DMat3) -> DVec3 {
    // glam is column-major: element (row i, column j) is col(j)[i].
    let c = |i: usize, j: usize| c_o_sp.col(j)[i];
    let theta = c(0, 2).clamp(-1.0, 1.0).asin();
    let phi = (-c(1, 2)).atan2(c(2, 2));
    let psi = (-c(0, 1)).atan2(c(0, 0));
    DVec3::new(wrap_angle(phi), theta, wrap_angle(psi))
}

/// Spin axis in O of Euler angles: n_o = (sin θ, −sin φ cos θ, cos φ cos θ).
pub fn axis_from_euler(euler_rad: DVec3) -> DVec3 {
    let (sphi, cphi) = euler_rad.x.sin_cos();
    let (sth, cth) = euler_rad.y.sin_cos();
    DVec3::new(sth, -sphi * cth, cphi * cth)
}

/// φ and θ of a spin axis in O (3.10), with the ψ given: (φ, θ, ψ).
pub fn euler_from_axis(n_o: DVec3, psi_rad: f64) -> DVec3 {
    let n = n_o.normalize_or_zero();
    let theta = n.x.clamp(-1.0, 1.0).asin();
    let phi = (-n.y).atan2(n.z);
    DVec3::new(wrap_angle(phi), theta, wrap_angle(psi_rad))
}

/// Euler angles of the setpoint attitude C_o←sp = R_z(δ) R_y(α) (the study's convention
/// for targets given as sail and clock angles).
pub fn euler_from_sail_clock(sail_rad: f64, clock_rad: f64) -> DVec3 {
    euler_from_dcm(&(DMat3::from_rotation_z(clock_rad) * DMat3::from_rotation_y(sail_rad)))
}

/// Sail and clock angles of an attitude given by Euler angles.
pub fn sail_clock_from_euler(euler_rad: DVec3) -> (f64, f64) {
    sail_clock_from_axis(axis_from_euler(euler_rad))
}

/// Phase (rad, (−π, π]) of a vector about the spin axis, measured in the spin-plane frame
/// with ψ = 0, i.e. in the axes of R_x(φ) R_y(θ) where (φ, θ) are those of `n_o`.
/// Both vectors are in O. The out-of-plane part of `v_o` is ignored.
pub fn in_plane_phase(v_o: DVec3, n_o: DVec3) -> f64 {
    let e = euler_from_axis(n_o, 0.0);
    let c0 = DMat3::from_rotation_x(e.x) * DMat3::from_rotation_y(e.y);
    let v = c0.transpose() * v_o;
    v.y.atan2(v.x)
}

/// Orbital angular rate √(μ/r³) of a circular orbit of radius `radius_m`, rad/s.
pub fn orbital_rate_rad_s(mu_m3_s2: f64, radius_m: f64) -> f64 {
    (mu_m3_s2 / radius_m.powi(3)).sqrt()
}
