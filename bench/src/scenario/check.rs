//! The full check of `esail-bench check`: the scenario's own keys, the sail by the plant's
//! parser, the law and its configuration by the controllers' parser, and the program of a
//! `command` (a controller or estimator of your own): it exists and is executable.

use super::load_sail_facts;
use super::{SailFacts, Scenario, ScenarioError};
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};

impl Scenario {
    /// Check everything a run would use; the sail's facts on success.
    pub fn check(&self) -> Result<SailFacts, ScenarioError> {
        let facts = load_sail_facts(&self.sail, &self.file)?;
        self.validate(&facts)?;
        self.guidance()?;
        if self.controller.command.is_none() {
            self.check_law()?;
        } else {
            // A law config given to a command is passed as a file: it must read.
            self.law_config_text()?;
        }
        for (key, command) in [
            ("controller.command", &self.controller.command),
            ("estimator.command", &self.estimator.command),
        ] {
            if let Some(command) = command {
                self.resolve_command(command)
                    .map_err(|found| ScenarioError::Invalid {
                        file: self.file.clone(),
                        key: key.into(),
                        expected: "an executable program (a name on PATH, or a path relative \
                                   to the scenario's directory)"
                            .into(),
                        found,
                    })?;
            }
        }
        Ok(facts)
    }

    /// The directory a `command` runs in (and its relative paths are relative to): the
    /// scenario file's.
    pub fn command_dir(&self) -> PathBuf {
        let dir = self.file.parent().unwrap_or(Path::new("."));
        let dir = if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        };
        std::path::absolute(dir).unwrap_or_else(|_| dir.to_path_buf())
    }

    /// The program of `command` as an absolute path: a name without `/` is looked up on
    /// `PATH`, a path is relative to [`command_dir`](Self::command_dir). When the program is
    /// a Python interpreter and its first argument is not an option, that script must exist
    /// too. The error says what is wrong.
    pub fn resolve_command(&self, command: &[String]) -> Result<PathBuf, String> {
        let dir = self.command_dir();
        let program = command.first().ok_or("an empty command")?;
        let path = if program.contains('/') {
            let p = dir.join(program);
            if !p.exists() {
                return Err(format!("{program:?}: no such file ({})", p.display()));
            }
            p
        } else {
            let paths = std::env::var_os("PATH").unwrap_or_default();
            std::env::split_paths(&paths)
                .map(|d| d.join(program))
                .find(|p| is_executable(p))
                .ok_or_else(|| format!("{program:?}: not found on PATH"))?
        };
        if !is_executable(&path) {
            return Err(format!(
                "{program:?}: not an executable file ({})",
                path.display()
            ));
        }
        let is_python = path
            .file_name()
            .and_then(|n| n.to_str())
            .is_some_and(|n| n.starts_with("python"));
        if is_python
            && let Some(script) = command.get(1)
            && !script.starts_with('-')
            && !dir.join(script).is_file()
        {
            return Err(format!(
                "{program:?} would run {script:?}: no such file ({})",
                dir.join(script).display()
            ));
        }
        Ok(path)
    }

    /// Build the law from `[controller]` exactly as the controller process will.
    pub fn check_law(&self) -> Result<(), ScenarioError> {
        let cfg = match self.law_config_text()? {
            Some((text, origin)) => {
                esail_controllers::LawConfig::from_toml_str(&text, &origin.display().to_string())
                    .map_err(|source| ScenarioError::Law {
                        file: self.file.clone(),
                        key: "controller.law-config",
                        source: Box::new(source),
                    })?
            }
            None => esail_controllers::LawConfig::default(),
        };
        if cfg.guidance_file.is_some() && self.trajectory.is_some() {
            return Err(ScenarioError::invalid(
                &self.file,
                "controller.law-config.guidance-file",
                "no guidance-file when the scenario has `trajectory` (the bench hands that file \
                 to the controller)",
                "both",
            ));
        }
        esail_controllers::law_by_name(&self.controller.law, &cfg)
            .map(drop)
            .map_err(|source| ScenarioError::Law {
                file: self.file.clone(),
                key: match source {
                    esail_controllers::LawError::UnknownLaw { .. } => "controller.law",
                    _ => "controller.law-config",
                },
                source: Box::new(source),
            })
    }
}

fn is_executable(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}
