//! The sail as a rigid spinning disc (physics.md §5): the parameters of the reduced-order
//! model, its inertias, and of the `simplified` tether force model (3.16–3.17) that the
//! controllers' voltage mapping inverts and the reduced plant applies. The `[model]` table of
//! a law or reduced-plant TOML file.

use crate::constants::MU_SUN_M3_S2;
use serde::{Deserialize, Serialize};

/// The rigid-disc sail: tethers, masses, nominal spin, and the solar wind the `simplified`
/// voltage force assumes. Every default is the study's value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct SailModel {
    /// Number of main tethers N. Default 12.
    pub n_main: usize,
    /// Main tether length L, m. Default 10 000.
    pub tether_length_m: f64,
    /// Remote-unit mass, kg. Default 1.5.
    pub remote_unit_mass_kg: f64,
    /// Mass of one auxiliary tether (counted once per remote unit), kg.
    /// Default 1.4001 (5176 m × 2.705e-4 kg/m, Table 4-1 taken literally).
    pub aux_tether_mass_kg: f64,
    /// Main tether linear density, kg/m. Default 1.155e-5.
    pub tether_density_kg_m: f64,
    /// Nominal spin rate Ω₀ of the reduced-order model and of ψ = phase − Ω₀·t, rad/s.
    /// Must equal the estimator's `nominal-spin-rate-rad-s`. Default 0.004.
    pub spin_rate_rad_s: f64,
    /// Gravitational parameter of the Sun, m³/s² (orbital rate √(μ/r³)). Default
    /// [`MU_SUN_M3_S2`] = 1.32712440018e20.
    pub mu_sun_m3_s2: f64,
    /// Solar wind speed of the `simplified` voltage force, m/s. Default 400 000.
    pub solar_wind_speed_m_s: f64,
    /// Electron density at 1 au, m⁻³ (scaled as (au/r)²). Default 7.3e6.
    pub electron_density_1au_m3: f64,
    /// Solar wind potential V_w, V. Default 1000.
    pub wind_potential_v: f64,
    /// Baseline tether voltage V_base, V. Default 20 000.
    pub baseline_voltage_v: f64,
}

impl Default for SailModel {
    fn default() -> Self {
        SailModel {
            n_main: 12,
            tether_length_m: 10e3,
            remote_unit_mass_kg: 1.5,
            aux_tether_mass_kg: 5176.0 * 2.705e-4,
            tether_density_kg_m: 1.155e-5,
            spin_rate_rad_s: 0.004,
            mu_sun_m3_s2: MU_SUN_M3_S2,
            solar_wind_speed_m_s: 400e3,
            electron_density_1au_m3: 7.3e6,
            wind_potential_v: 1e3,
            baseline_voltage_v: 20e3,
        }
    }
}

impl SailModel {
    /// Transverse moment of inertia J = I_x = I_y = (L²/2)(m_re + m_au + ρL/3)·N, kg·m² (3.94).
    pub fn transverse_inertia_kg_m2(&self) -> f64 {
        let l = self.tether_length_m;
        0.5 * l
            * l
            * (self.remote_unit_mass_kg
                + self.aux_tether_mass_kg
                + self.tether_density_kg_m * l / 3.0)
            * self.n_main as f64
    }

    /// Axial moment of inertia I_z = 2J, kg·m².
    pub fn axial_inertia_kg_m2(&self) -> f64 {
        2.0 * self.transverse_inertia_kg_m2()
    }
}
