//! The full check of `esail-bench check`: the scenario's own keys, the sail by the plant's
//! parser, and the law and its configuration by the controllers' parser.

use super::{SailFacts, Scenario, ScenarioError, load_sail_facts};

impl Scenario {
    /// Check everything a run would use; the sail's facts on success.
    pub fn check(&self) -> Result<SailFacts, ScenarioError> {
        let facts = load_sail_facts(&self.sail, &self.file)?;
        self.validate(&facts)?;
        self.check_law()?;
        Ok(facts)
    }

    /// Build the law from `[controller]` exactly as the controller process will.
    pub fn check_law(&self) -> Result<(), ScenarioError> {
        let cfg = match self.law_config_text()? {
            Some((text, origin)) => {
                esail_controllers::LawConfig::from_toml_str(&text, &origin.display().to_string())
                    .map_err(|source| ScenarioError::Law {
                        file: self.file.clone(),
                        source: Box::new(source),
                    })?
            }
            None => esail_controllers::LawConfig::default(),
        };
        esail_controllers::law_by_name(&self.controller.law, &cfg)
            .map(drop)
            .map_err(|source| ScenarioError::Law {
                file: self.file.clone(),
                source: Box::new(source),
            })
    }
}
