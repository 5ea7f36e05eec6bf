//! The design config (TOML, every key in docs/trajectory.md): the transfer, the sail (a_c given
//! or from the sail's parameters) and the solver's settings. A pure parser: the caller reads
//! the file and passes its text and name, which every error message starts with.

use crate::indirect::{Problem, ShootingSettings, acceleration_unit_m_s2, time_unit_s};
use crate::thrust::{SailParameters, ThrustModel};
use serde::Deserialize;

/// A bad config: the file, the key and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {message}")]
pub struct ConfigError {
    /// The file's name as given to [`DesignConfig::parse`].
    pub file: String,
    /// What is wrong, naming the key.
    pub message: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct RawConfig {
    name: Option<String>,
    transfer: RawTransfer,
    sail: RawSail,
    #[serde(default)]
    solver: RawSolver,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct RawTransfer {
    departure_radius_au: f64,
    arrival_radius_au: f64,
    max_sail_angle_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct RawSail {
    characteristic_acceleration_mm_s2: Option<f64>,
    main_tethers: Option<i64>,
    tether_length_m: Option<f64>,
    voltage_v: Option<f64>,
    wind_potential_v: Option<f64>,
    hub_kg: Option<f64>,
    remote_unit_kg: Option<f64>,
    main_tether_density_kg_m: Option<f64>,
    aux_tethers: Option<bool>,
    aux_tether_density_kg_m: Option<f64>,
    solar_wind_speed_m_s: Option<f64>,
    electron_density_m3: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct RawSolver {
    #[serde(default = "default_steps")]
    steps: i64,
    #[serde(default = "default_tolerance")]
    tolerance: f64,
    #[serde(default = "default_max_iterations")]
    max_iterations: i64,
    #[serde(default = "default_max_transfer_days")]
    max_transfer_days: f64,
    #[serde(default = "default_starts")]
    starts: i64,
}

impl Default for RawSolver {
    fn default() -> Self {
        Self {
            steps: default_steps(),
            tolerance: default_tolerance(),
            max_iterations: default_max_iterations(),
            max_transfer_days: default_max_transfer_days(),
            starts: default_starts(),
        }
    }
}

fn default_steps() -> i64 {
    2000
}
fn default_tolerance() -> f64 {
    1e-10
}
fn default_max_iterations() -> i64 {
    60
}
fn default_max_transfer_days() -> f64 {
    2000.0
}
fn default_starts() -> i64 {
    8
}

/// Where a_c came from.
#[derive(Debug, Clone, PartialEq)]
pub enum SailSource {
    /// `sail.characteristic-acceleration-mm-s2` given directly.
    Given,
    /// From the sail's parameters through the `simplified` force model.
    Parameters(SailParameters),
}

/// A checked design config.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignConfig {
    /// `name`, or the file's stem.
    pub name: String,
    /// Departure circle radius, au.
    pub departure_radius_au: f64,
    /// Arrival circle radius, au.
    pub arrival_radius_au: f64,
    /// Largest |α|, deg.
    pub max_sail_angle_deg: f64,
    /// The thrust law with its a_c.
    pub thrust: ThrustModel,
    /// Where a_c came from.
    pub sail: SailSource,
    /// Shooting settings.
    pub shooting: ShootingSettings,
    /// Longest transfer the start scan looks at, days.
    pub max_transfer_days: f64,
    /// Scan starts the shooting is tried from.
    pub starts: usize,
}

impl DesignConfig {
    /// Parse and check the TOML `text` of the file called `file` (for messages; its stem is
    /// the default name).
    pub fn parse(file: &str, text: &str) -> Result<Self, ConfigError> {
        let err = |message: String| ConfigError {
            file: file.to_string(),
            message,
        };
        let raw: RawConfig = toml::from_str(text).map_err(|e| err(e.to_string()))?;
        let positive = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(err(format!("{key} must be a finite number > 0 (got {v})")))
            }
        };
        let t = &raw.transfer;
        let r0 = positive("transfer.departure-radius-au", t.departure_radius_au)?;
        let rf = positive("transfer.arrival-radius-au", t.arrival_radius_au)?;
        if rf <= r0 {
            return Err(err(format!(
                "transfer.arrival-radius-au must be larger than transfer.departure-radius-au \
                 (got {rf} and {r0}): only outward transfers are solved"
            )));
        }
        if !(t.max_sail_angle_deg.is_finite()
            && t.max_sail_angle_deg > 0.0
            && t.max_sail_angle_deg < 90.0)
        {
            return Err(err(format!(
                "transfer.max-sail-angle-deg must be in (0, 90) (got {})",
                t.max_sail_angle_deg
            )));
        }
        let s = &raw.sail;
        let parameter_keys = [
            ("main-tethers", s.main_tethers.is_some()),
            ("tether-length-m", s.tether_length_m.is_some()),
            ("voltage-v", s.voltage_v.is_some()),
            ("wind-potential-v", s.wind_potential_v.is_some()),
            ("hub-kg", s.hub_kg.is_some()),
            ("remote-unit-kg", s.remote_unit_kg.is_some()),
            (
                "main-tether-density-kg-m",
                s.main_tether_density_kg_m.is_some(),
            ),
            ("aux-tethers", s.aux_tethers.is_some()),
            (
                "aux-tether-density-kg-m",
                s.aux_tether_density_kg_m.is_some(),
            ),
            ("solar-wind-speed-m-s", s.solar_wind_speed_m_s.is_some()),
            ("electron-density-m3", s.electron_density_m3.is_some()),
        ];
        let (thrust, sail) = if let Some(ac) = s.characteristic_acceleration_mm_s2 {
            if let Some((key, _)) = parameter_keys.iter().find(|(_, given)| *given) {
                return Err(err(format!(
                    "sail.characteristic-acceleration-mm-s2 and sail.{key} are both given: give \
                     a_c directly or the sail's parameters, not both"
                )));
            }
            let ac = positive("sail.characteristic-acceleration-mm-s2", ac)?;
            (
                ThrustModel {
                    characteristic_acceleration_m_s2: ac * 1e-3,
                },
                SailSource::Given,
            )
        } else {
            let n = s.main_tethers.unwrap_or(12);
            if !(3..=1000).contains(&n) {
                return Err(err(format!(
                    "sail.main-tethers must be in 3..=1000 (got {n})"
                )));
            }
            let nonneg = |key: &str, v: f64| {
                if v.is_finite() && v >= 0.0 {
                    Ok(v)
                } else {
                    Err(err(format!("{key} must be a finite number >= 0 (got {v})")))
                }
            };
            let aux = s.aux_tethers.unwrap_or(true);
            if !aux && s.aux_tether_density_kg_m.is_some() {
                return Err(err(
                    "sail.aux-tether-density-kg-m is given but sail.aux-tethers = false".into(),
                ));
            }
            let params = SailParameters {
                main_tethers: n as usize,
                tether_length_m: positive(
                    "sail.tether-length-m",
                    s.tether_length_m.unwrap_or(1e4),
                )?,
                voltage_v: positive("sail.voltage-v", s.voltage_v.unwrap_or(20e3))?,
                wind_potential_v: nonneg(
                    "sail.wind-potential-v",
                    s.wind_potential_v.unwrap_or(1e3),
                )?,
                hub_kg: nonneg("sail.hub-kg", s.hub_kg.unwrap_or(1000.0))?,
                remote_unit_kg: nonneg("sail.remote-unit-kg", s.remote_unit_kg.unwrap_or(1.5))?,
                main_tether_density_kg_m: nonneg(
                    "sail.main-tether-density-kg-m",
                    s.main_tether_density_kg_m.unwrap_or(1.155e-5),
                )?,
                aux_tether_density_kg_m: if aux {
                    Some(nonneg(
                        "sail.aux-tether-density-kg-m",
                        s.aux_tether_density_kg_m.unwrap_or(2.705e-4),
                    )?)
                } else {
                    None
                },
                solar_wind_speed_m_s: positive(
                    "sail.solar-wind-speed-m-s",
                    s.solar_wind_speed_m_s.unwrap_or(400e3),
                )?,
                electron_density_m3: positive(
                    "sail.electron-density-m3",
                    s.electron_density_m3.unwrap_or(7.3e6),
                )?,
            };
            if params.voltage_v <= params.wind_potential_v {
                return Err(err(format!(
                    "sail.voltage-v ({}) must exceed sail.wind-potential-v ({}): no thrust",
                    params.voltage_v, params.wind_potential_v
                )));
            }
            if params.total_mass_kg() <= 0.0 {
                return Err(err("the sail's total mass is 0: give sail.hub-kg".into()));
            }
            (
                ThrustModel {
                    characteristic_acceleration_m_s2: params.characteristic_acceleration_m_s2(),
                },
                SailSource::Parameters(params),
            )
        };
        let o = &raw.solver;
        if !(100..=1_000_000).contains(&o.steps) {
            return Err(err(format!(
                "solver.steps must be in 100..=1000000 (got {})",
                o.steps
            )));
        }
        if !(o.tolerance.is_finite() && o.tolerance > 0.0 && o.tolerance < 1e-3) {
            return Err(err(format!(
                "solver.tolerance must be in (0, 1e-3) (got {})",
                o.tolerance
            )));
        }
        if !(1..=10_000).contains(&o.max_iterations) {
            return Err(err(format!(
                "solver.max-iterations must be in 1..=10000 (got {})",
                o.max_iterations
            )));
        }
        if !(1..=1000).contains(&o.starts) {
            return Err(err(format!(
                "solver.starts must be in 1..=1000 (got {})",
                o.starts
            )));
        }
        let max_days = positive("solver.max-transfer-days", o.max_transfer_days)?;
        let name = raw.name.unwrap_or_else(|| {
            std::path::Path::new(file).file_stem().map_or_else(
                || "trajectory".to_string(),
                |s| s.to_string_lossy().into_owned(),
            )
        });
        Ok(Self {
            name,
            departure_radius_au: r0,
            arrival_radius_au: rf,
            max_sail_angle_deg: t.max_sail_angle_deg,
            thrust,
            sail,
            shooting: ShootingSettings {
                steps: o.steps as usize,
                tolerance: o.tolerance,
                max_iterations: o.max_iterations as usize,
            },
            max_transfer_days: max_days,
            starts: o.starts as usize,
        })
    }

    /// The problem in canonical units.
    pub fn problem(&self) -> Problem {
        Problem {
            acceleration: self.thrust.characteristic_acceleration_m_s2 / acceleration_unit_m_s2(),
            departure_radius: self.departure_radius_au,
            arrival_radius: self.arrival_radius_au,
            max_sail_angle_rad: self.max_sail_angle_deg.to_radians(),
        }
    }

    /// The longest transfer of the scan, time units.
    pub fn max_transfer_time(&self) -> f64 {
        self.max_transfer_days * 86400.0 / time_unit_s()
    }
}
