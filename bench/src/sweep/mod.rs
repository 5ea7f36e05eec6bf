//! Parameter sweeps (docs/sweeps.md): a plan of points over scenario keys set by dotted path,
//! each point's scenario built by setting the keys in the TOML document, and the table of
//! results gathered from the point folders.
//!
//! ```
//! use esail_bench::sweep::{Plan, Setting, keys::point_files};
//! let base: toml::Table = toml::from_str("sail = {}\nduration-s = 600\n[controller]\nlaw = \"spin-rate\"\n").unwrap();
//! let settings = vec![
//!     Setting::parse("duration-s=20,40").unwrap(),
//!     Setting::parse("controller.spin-rate-rad-s=0.004,0.0045").unwrap(),
//! ];
//! let plan = Plan::build("quickstart.toml".into(), settings, vec![], None, 0).unwrap();
//! assert_eq!(plan.points.len(), 4);
//! let p = &plan.points[3];
//! let keys = plan.keys();
//! let set: Vec<_> = keys.iter().copied().zip(&p.values).collect();
//! let files = point_files(&base, "configs/scenarios/quickstart.toml".as_ref(), &set).unwrap();
//! assert!(files.scenario.contains("duration-s = 40"));
//! assert!(files.scenario.contains("spin-rate-rad-s = 0.0045"));
//! ```

pub mod keys;
pub mod plan;
pub mod table;

pub use plan::{Plan, PlannedPoint, Setting, Values};
pub use table::{PointRecord, Row, Status, Table, collect, finished_report};

use crate::scenario::{Scenario, ScenarioError};
use std::path::{Path, PathBuf};

/// A sweep that cannot be planned or written. Every variant but the IO ones is a bad argument.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// `--set` is not `KEY=VALUES` or a value list is malformed.
    #[error("--set {arg}: {why}")]
    BadSet {
        /// The argument.
        arg: String,
        /// What is wrong.
        why: String,
    },
    /// The key's path cannot be followed in the scenario document.
    #[error("--set {key}: {why}")]
    BadKey {
        /// The key.
        key: String,
        /// What is wrong.
        why: String,
    },
    /// The key is neither in the document nor a key the format knows.
    #[error(
        "--set {key}: unknown key `{name}` {where_}: the document has {present}{expected}",
        where_ = if at.is_empty() { "at the top level".to_string() } else { format!("in `{at}`") },
        expected = expected.as_ref().map_or(String::new(), |e| format!("; the format knows {e}"))
    )]
    UnknownKey {
        /// The key as given.
        key: String,
        /// The segment that does not exist.
        name: String,
        /// The table it was looked up in (`""`: top level).
        at: String,
        /// The keys present there in the document.
        present: String,
        /// The keys the format accepts there, from its parser.
        expected: Option<String>,
    },
    /// No `--set`.
    #[error("a sweep needs at least one --set KEY=VALUES")]
    NoSettings,
    /// A file could not be read.
    #[error("{file}: cannot read: {source}")]
    Read {
        /// The file.
        file: PathBuf,
        /// The IO error.
        #[source]
        source: std::io::Error,
    },
    /// A file is not TOML.
    #[error("{file}: {source}")]
    Toml {
        /// The file.
        file: PathBuf,
        /// The parser's error.
        #[source]
        source: Box<toml::de::Error>,
    },
    /// A file could not be written.
    #[error("{file}: cannot write: {source}")]
    Write {
        /// The file.
        file: PathBuf,
        /// The IO error.
        #[source]
        source: std::io::Error,
    },
    /// The output directory holds the plan of a different sweep.
    #[error(
        "{file} holds a different sweep's plan; use another --out, or --collect that directory"
    )]
    OtherPlan {
        /// `sweep-plan.json`.
        file: PathBuf,
    },
}

/// An error and all its sources, `: `-joined.
pub fn error_chain(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut src = e.source();
    while let Some(s) = src {
        let t = s.to_string();
        if !text.contains(&t) {
            text.push_str(": ");
            text.push_str(&t);
        }
        src = s.source();
    }
    text
}

/// Write the point's files into `dir` and check the scenario exactly as `esail-bench check`
/// does; the scenario's path.
pub fn write_and_check(files: &keys::PointFiles, dir: &Path) -> Result<PathBuf, PointError> {
    let path = files.write(dir).map_err(PointError::Sweep)?;
    let scenario = Scenario::load(&path).map_err(PointError::Scenario)?;
    scenario.check().map_err(PointError::Scenario)?;
    Ok(path)
}

/// Why a point cannot run.
#[derive(Debug, thiserror::Error)]
pub enum PointError {
    /// Its files could not be built or written.
    #[error(transparent)]
    Sweep(SweepError),
    /// Its scenario is refused by the validation.
    #[error(transparent)]
    Scenario(ScenarioError),
}

/// The base scenario's TOML document.
pub fn read_base(file: &Path) -> Result<toml::Table, SweepError> {
    let text = std::fs::read_to_string(file).map_err(|source| SweepError::Read {
        file: file.to_path_buf(),
        source,
    })?;
    toml::from_str(&text).map_err(|source| SweepError::Toml {
        file: file.to_path_buf(),
        source: Box::new(source),
    })
}

/// Check that every key of the plan exists: in the document, or (for a key the document lacks)
/// as a key the format's parser accepts. A key is unknown when setting it alone (to its first
/// planned value) makes the parser refuse exactly that name. Probe files go to `scratch`
/// (removed).
pub fn check_keys(plan: &Plan, base: &toml::Table, scratch: &Path) -> Result<(), SweepError> {
    let first = plan.points.first().ok_or(SweepError::NoSettings)?;
    let keys = plan.keys();
    for (i, key) in keys.iter().enumerate() {
        let files = keys::point_files(base, &plan.scenario, &[(key, &first.values[i])])?;
        let Some(missing) = files.missing[0].clone() else {
            continue;
        };
        let dir = scratch.join(format!("probe-{i}"));
        let result = write_and_check(&files, &dir);
        let _ = std::fs::remove_dir_all(&dir);
        let Err(PointError::Scenario(e)) = result else {
            continue;
        };
        let text = error_chain(&e);
        let unknown = missing
            .created
            .iter()
            .find(|(_, name)| text.contains(&format!("unknown field `{name}`")));
        if let Some((at, name)) = unknown {
            let expected = text.find("expected one of").map(|at| {
                let list = &text[at + "expected one of ".len()..];
                let end = list.find([':', '\n']).unwrap_or(list.len());
                list[..end].trim().to_string()
            });
            let present = if *name == missing.name {
                missing.present.clone()
            } else {
                "nothing there (the table is absent: defaults)".into()
            };
            return Err(SweepError::UnknownKey {
                key: key.to_string(),
                name: name.clone(),
                at: at.clone(),
                present,
                expected,
            });
        }
    }
    let _ = std::fs::remove_dir(scratch);
    Ok(())
}
