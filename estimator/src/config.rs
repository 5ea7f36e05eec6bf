//! Estimator configuration (serde + TOML).

use serde::{Deserialize, Serialize};

/// How the spin axis is estimated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// physics.md §6 (3.7): n = (P_ij × P_jk)/‖P_ij × P_jk‖ from three remote units.
    #[default]
    ThreePoint,
    /// Normal of the least-squares plane through every remote unit.
    PlaneFit,
}

/// Settings of the [`Estimator`](crate::Estimator). Every field has a default
/// (`EstimatorConfig::default()`), so a TOML file may give only what it changes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct EstimatorConfig {
    /// The three remote units of the three-point estimate, 0-based indices, in
    /// counter-clockwise order about the spin axis. Default `[0, 4, 8]` (units 1, 5, 9 of 12).
    pub units: [usize; 3],
    /// Spin-axis method. Default `three-point`.
    pub method: Method,
    /// Standard deviation of the Gaussian noise added to each component of each remote-unit
    /// position read, m. Default 0 (no noise).
    pub noise_std_m: f64,
    /// Seed of the noise generator (the noise sequence is a function of the seed only).
    /// Default 0.
    pub seed: u64,
    /// Nominal spin rate Ω₀ used to define ψ = phase of remote unit 1 − Ω₀·t, rad/s.
    /// Default 0.004 (the study's initial spin rate).
    pub nominal_spin_rate_rad_s: f64,
    /// Threshold of the test that flags a remote unit whose reading is inconsistent with the
    /// others' geometry, m, before the noise allowance ([`crate::flags`]). Default none: 3e-3
    /// of the median remote-unit radius (30 m on the 10 km default sail).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flag_threshold_m: Option<f64>,
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        EstimatorConfig {
            units: [0, 4, 8],
            method: Method::ThreePoint,
            noise_std_m: 0.0,
            seed: 0,
            nominal_spin_rate_rad_s: 0.004,
            flag_threshold_m: None,
        }
    }
}

/// A configuration the estimator refuses.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// Two of the three units are the same.
    #[error("estimator units must be three different remote units, got {units:?} (0-based)")]
    RepeatedUnits {
        /// The units given.
        units: [usize; 3],
    },
    /// A unit index beyond the payload capacity.
    #[error("estimator unit index {index} is beyond the largest sail ({max} remote units)")]
    UnitOutOfRange {
        /// The index given (0-based).
        index: usize,
        /// Payload capacity.
        max: usize,
    },
    /// Noise standard deviation negative or not finite.
    #[error("noise-std-m must be a finite value >= 0 m, got {value}")]
    BadNoise {
        /// The value given.
        value: f64,
    },
    /// Flag threshold not a finite value > 0.
    #[error("flag-threshold-m must be a finite distance > 0 m, got {value}")]
    BadFlagThreshold {
        /// The value given.
        value: f64,
    },
    /// Nominal spin rate not finite.
    #[error("nominal-spin-rate-rad-s must be finite, got {value}")]
    BadSpinRate {
        /// The value given.
        value: f64,
    },
}

impl EstimatorConfig {
    /// Checks the values (the unit indices against the payload capacity; against the
    /// actual sail at each update, see [`Estimator::update`](crate::Estimator::update)).
    pub fn validate(&self) -> Result<(), ConfigError> {
        let [i, j, k] = self.units;
        if i == j || j == k || i == k {
            return Err(ConfigError::RepeatedUnits { units: self.units });
        }
        if let Some(&index) = self
            .units
            .iter()
            .find(|&&u| u >= esail_bus::MAX_MAIN_TETHERS)
        {
            return Err(ConfigError::UnitOutOfRange {
                index,
                max: esail_bus::MAX_MAIN_TETHERS,
            });
        }
        if !(self.noise_std_m.is_finite() && self.noise_std_m >= 0.0) {
            return Err(ConfigError::BadNoise {
                value: self.noise_std_m,
            });
        }
        if let Some(value) = self.flag_threshold_m
            && !(value.is_finite() && value > 0.0)
        {
            return Err(ConfigError::BadFlagThreshold { value });
        }
        if !self.nominal_spin_rate_rad_s.is_finite() {
            return Err(ConfigError::BadSpinRate {
                value: self.nominal_spin_rate_rad_s,
            });
        }
        Ok(())
    }
}
