//! Errors in reading and validating a scenario file.

use std::path::PathBuf;

/// A scenario that cannot be used. Every variant names the file; the display names the key and
/// what was expected.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The scenario file could not be read.
    #[error("{file}: cannot read: {source}")]
    Read {
        /// The file.
        file: PathBuf,
        /// The IO error.
        #[source]
        source: std::io::Error,
    },
    /// A file a key of the scenario refers to (`sail`, `controller.law-config`) could not be
    /// read.
    #[error("{file}: key `{key}`: cannot read {referenced}: {source}")]
    ReadReferenced {
        /// The scenario.
        file: PathBuf,
        /// The key that names the file.
        key: &'static str,
        /// The file named, resolved against the scenario's folder.
        referenced: PathBuf,
        /// The IO error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not TOML of the scenario's shape (unknown key, wrong type, missing key).
    /// The TOML error names the line, the key and what was expected.
    #[error("{file}: {source}")]
    Parse {
        /// The file.
        file: PathBuf,
        /// The TOML error.
        #[source]
        source: Box<toml::de::Error>,
    },
    /// One entry of a list (`event[i]`, `assert[i]`, `sail`, `controller.law-config`) has the
    /// wrong shape.
    #[error("{file}: key `{key}`: {source}")]
    Entry {
        /// The file.
        file: PathBuf,
        /// The key of the entry, for example `event[2]`.
        key: String,
        /// The TOML error.
        #[source]
        source: Box<toml::de::Error>,
    },
    /// The sail definition is refused by the plant's parser (its message names the key).
    #[error("sail of {file}: {source}")]
    Sail {
        /// The scenario (for an inline sail) or the sail file.
        file: PathBuf,
        /// The plant's error.
        #[source]
        source: Box<esail_plant::ConfigError>,
    },
    /// The law or its configuration is refused by the controllers' parser.
    #[error("{file}: key `{key}`: {source}")]
    Law {
        /// The scenario.
        file: PathBuf,
        /// `controller.law-config` (its configuration) or `controller.law` (the law).
        key: &'static str,
        /// The controllers' error.
        #[source]
        source: Box<esail_controllers::LawError>,
    },
    /// A key holds a value of the right type but outside what is allowed.
    #[error("{file}: key `{key}`: expected {expected}, found {found}")]
    Invalid {
        /// The file.
        file: PathBuf,
        /// The key, with its table path (`controller.law`, `event[3].at-s`).
        key: String,
        /// What the key must hold.
        expected: String,
        /// What it holds.
        found: String,
    },
}

impl ScenarioError {
    /// An [`ScenarioError::Invalid`] error.
    pub fn invalid(
        file: &std::path::Path,
        key: impl Into<String>,
        expected: impl Into<String>,
        found: impl std::fmt::Display,
    ) -> Self {
        ScenarioError::Invalid {
            file: file.to_path_buf(),
            key: key.into(),
            expected: expected.into(),
            found: found.to_string(),
        }
    }
}
