//! The `simplified` tether force model (physics.md 3.16–3.17) in the forward direction:
//! force per unit length and volt of a tether normal to the solar wind, and the torque a
//! straight tether produces per volt above the wind potential. The reduced plant applies
//! it; the controllers' voltage mapping inverts it.

use crate::constants::{AU_M, PROTON_MASS_KG, VACUUM_PERMITTIVITY_F_M};
use crate::math::DVec3;
use crate::sail::SailModel;

/// Force per unit length and volt of the `simplified` model for a wind normal to the
/// tether, N/(m·V): 0.18·√(ε₀ m_p n)·u, n = n₀ (au/r)², at `sun_distance_m` from the Sun.
pub fn simplified_force_per_volt(model: &SailModel, sun_distance_m: f64) -> f64 {
    let density = model.electron_density_1au_m3 * (AU_M / sun_distance_m).powi(2);
    0.18 * (VACUUM_PERMITTIVITY_F_M * PROTON_MASS_KG * density).sqrt() * model.solar_wind_speed_m_s
}

/// Torque of a straight tether along `lever_m` (hub → remote unit, m) per volt above V_w,
/// N·m/V, in the axes of `lever_m` and the unit vector `sun_to_hub`: (L²/2)·k·(ê × r̂), with
/// k = `force_per_volt` (N/(m·V), from [`simplified_force_per_volt`]). Zero for a zero lever.
pub fn torque_per_volt(lever_m: DVec3, sun_to_hub: DVec3, force_per_volt: f64) -> DVec3 {
    let l = lever_m.length();
    if l == 0.0 {
        return DVec3::ZERO;
    }
    (lever_m / l).cross(sun_to_hub) * (0.5 * l * l * force_per_volt)
}
