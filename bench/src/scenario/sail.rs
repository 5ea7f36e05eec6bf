//! The sail of a scenario: a file beside the scenario or an inline table, checked by the
//! plant's own config parser.

use super::ScenarioError;
use std::path::{Path, PathBuf};

/// Where the sail definition comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum SailSource {
    /// A sail TOML file (the path is resolved relative to the scenario file).
    File(PathBuf),
    /// An inline `[sail]` table of the scenario.
    Inline(toml::Table),
}

/// What the bench needs to know about the sail to validate and measure a scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SailFacts {
    /// Plant rate 1/dt, Hz.
    pub plant_rate_hz: f64,
    /// Number of main tethers N.
    pub n_main: u32,
    /// Upper limit of a tether voltage, V.
    pub voltage_limit_v: f64,
    /// Whether the sail has auxiliary tethers.
    pub has_aux: bool,
    /// Elements of each main tether.
    pub elements_per_main: u32,
    /// The plant model: `npfem`, `rigid-hub` or `reduced`.
    pub model: &'static str,
}

/// The sail's TOML text and the path its errors are reported against.
pub fn sail_text(source: &SailSource, scenario: &Path) -> Result<(String, PathBuf), ScenarioError> {
    match source {
        SailSource::File(path) => std::fs::read_to_string(path)
            .map(|text| (text, path.clone()))
            .map_err(|source| ScenarioError::ReadReferenced {
                file: scenario.to_path_buf(),
                key: "sail",
                referenced: path.clone(),
                source,
            }),
        SailSource::Inline(table) => Ok((
            toml::to_string(table).expect("a TOML table serializes"),
            scenario.to_path_buf(),
        )),
    }
}

/// Validate the sail with the plant's own parser and read the facts the bench needs.
pub fn sail_facts(text: &str, origin: &Path) -> Result<SailFacts, ScenarioError> {
    let cfg = esail_plant::SailConfig::from_toml_str(text, origin).map_err(|source| {
        ScenarioError::Sail {
            file: origin.to_path_buf(),
            source: Box::new(source),
        }
    })?;
    Ok(SailFacts {
        plant_rate_hz: 1.0 / cfg.integrator.dt_s,
        n_main: cfg.mesh.main_tethers as u32,
        voltage_limit_v: cfg.actuators.max_voltage_v,
        has_aux: cfg.mesh.aux_tethers,
        elements_per_main: cfg.mesh.elements_per_main_tether as u32,
        model: cfg.model.name(),
    })
}

/// Read the scenario's sail, validate it and return its facts.
pub fn load_sail_facts(source: &SailSource, scenario: &Path) -> Result<SailFacts, ScenarioError> {
    let (text, origin) = sail_text(source, scenario)?;
    sail_facts(&text, &origin)
}
