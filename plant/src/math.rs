//! Vector types and physical constants used by the plant (physics.md section 2).
//!
//! `glam::DVec3` in the hot loops (fast, `Copy`); nalgebra only for dense checks and the small
//! dense systems of the equilibrium solver.

pub use glam::{DMat3, DVec3};

/// Gravitational parameter of the Sun, m³/s².
pub const MU_SUN_M3_S2: f64 = 1.327_124_400_18e20;
/// Astronomical unit, m.
pub const AU_M: f64 = 1.495_978_707e11;
/// Proton mass, kg.
pub const PROTON_MASS_KG: f64 = 1.672_62e-27;
/// Elementary charge, C.
pub const ELEMENTARY_CHARGE_C: f64 = 1.602_18e-19;
/// Vacuum permittivity, F/m.
pub const VACUUM_PERMITTIVITY_F_M: f64 = 8.854_19e-12;

/// Rotation of `v` by `angle_rad` about the unit axis `axis` (Rodrigues).
pub fn rotate_about(v: DVec3, axis: DVec3, angle_rad: f64) -> DVec3 {
    let (s, c) = angle_rad.sin_cos();
    v * c + axis.cross(v) * s + axis * axis.dot(v) * (1.0 - c)
}
