//! Physical constants (physics.md §2), SI units in the names. The one definition used by the
//! plant's force law and orbit, the controllers' voltage mapping and the reduced model.

/// Gravitational parameter of the Sun, m³/s².
pub const MU_SUN_M3_S2: f64 = 1.327_124_400_18e20;
/// Astronomical unit, m.
pub const AU_M: f64 = 1.495_978_707e11;
/// Proton mass, kg.
pub const PROTON_MASS_KG: f64 = 1.672_62e-27;
/// Elementary charge, C.
pub const ELEMENTARY_CHARGE_C: f64 = 1.602_18e-19;
/// Vacuum permittivity ε₀, F/m.
pub const VACUUM_PERMITTIVITY_F_M: f64 = 8.854_19e-12;
