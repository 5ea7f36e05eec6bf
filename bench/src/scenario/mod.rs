//! Scenario files: what a run does, documented key by key in docs/scenarios.md.
//!
//! ```
//! use esail_bench::scenario::{Scenario, SailFacts};
//! let text = r#"
//!     sail = "../sails/default.toml"
//!     duration-s = 60
//!     [controller]
//!     law = "spin-rate"
//!     [[event]]
//!     at-s = 30
//!     kind = "setpoint"
//!     spin-rate-rad-s = 0.0045
//!     [[assert]]
//!     metric = "stability.adjacent_dev_max_deg"
//!     max = 0.1
//! "#;
//! let path = std::path::Path::new("configs/scenarios/example.toml");
//! let scenario = Scenario::from_toml_str(text, path).unwrap();
//! scenario.validate(&SailFacts { plant_rate_hz: 100.0, n_main: 12, voltage_limit_v: 40e3, has_aux: true, elements_per_main: 5, model: "npfem" }).unwrap();
//! assert_eq!(scenario.name, "example");
//! assert_eq!(scenario.setpoints().len(), 2);
//! ```

mod assertion;
mod chaos;
mod check;
mod error;
mod event;
mod faults;
mod sail;
mod settings;
mod validate;

pub use assertion::{Assertion, AssertionOutcome};
pub use chaos::{ChaosFault, ChaosSettings};
pub use error::ScenarioError;
pub use event::{EventAction, ProcessAction, SetpointDeg, TargetProcess, TimedEvent, wrap_deg};
pub use faults::{DistributionKeys, DistributionName, TimingStream, read_profile_us};
pub use sail::{SailFacts, SailSource, load_sail_facts, sail_facts, sail_text};
pub use settings::*;

use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The file as written (tables not yet checked entry by entry).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct ScenarioFile {
    name: Option<String>,
    #[serde(default)]
    description: String,
    #[serde(default)]
    class: ScenarioClass,
    sail: toml::Value,
    duration_s: f64,
    #[serde(default)]
    mode: TimingMode,
    #[serde(default = "default_rtf")]
    rtf: f64,
    #[serde(default = "default_control_hz")]
    control_hz: f64,
    #[serde(default)]
    actuation_delay_ticks: u32,
    #[serde(default)]
    on_crash: CrashPolicy,
    #[serde(default)]
    seed: u64,
    #[serde(default)]
    plant: PlantSettings,
    #[serde(default)]
    estimator: EstimatorSettings,
    controller: ControllerSettings,
    #[serde(default)]
    calibration: CalibrationSettings,
    #[serde(default)]
    record: RecordSettings,
    #[serde(default)]
    metrics: MetricsSettings,
    chaos: Option<ChaosSettings>,
    trajectory: Option<PathBuf>,
    #[serde(default)]
    event: Vec<toml::Value>,
    #[serde(default)]
    assert: Vec<toml::Value>,
}

fn default_rtf() -> f64 {
    1.0
}

fn default_control_hz() -> f64 {
    10.0
}

/// A parsed scenario. Build with [`Scenario::load`] or [`Scenario::from_toml_str`], then check
/// the values against the sail with [`Scenario::validate`].
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The scenario file.
    pub file: PathBuf,
    /// `name` (default: the file's stem).
    pub name: String,
    /// `description` (default empty).
    pub description: String,
    /// `class` (default `fast`).
    pub class: ScenarioClass,
    /// `sail`: a path relative to the scenario, or an inline table.
    pub sail: SailSource,
    /// `duration-s`: simulated time, s (required).
    pub duration_s: f64,
    /// `mode` (default `lockstep`).
    pub mode: TimingMode,
    /// `rtf`: real-time factor of `realtime` mode (default 1).
    pub rtf: f64,
    /// `control-hz`: control rate, Hz of simulated time, a divisor of the plant rate (default 10).
    pub control_hz: f64,
    /// `actuation-delay-ticks` (default 0).
    pub actuation_delay_ticks: u32,
    /// `on-crash` (default `fail`).
    pub on_crash: CrashPolicy,
    /// `seed`: of every random draw of the timing faults (default 0).
    pub seed: u64,
    /// `[plant]`.
    pub plant: PlantSettings,
    /// `[estimator]`.
    pub estimator: EstimatorSettings,
    /// `[controller]`.
    pub controller: ControllerSettings,
    /// `[calibration]`.
    pub calibration: CalibrationSettings,
    /// `[record]`.
    pub record: RecordSettings,
    /// `[metrics]`.
    pub metrics: MetricsSettings,
    /// `[chaos]`, if any (its schedule is already in `events`).
    pub chaos: Option<ChaosSettings>,
    /// `trajectory`: a designed transfer (the CSV of `esail-bench traj design`), resolved
    /// against the scenario's folder; the controller follows it and the report measures the
    /// sail against it (docs/trajectory.md). Default none.
    pub trajectory: Option<PathBuf>,
    /// `[[event]]` and the `[chaos]` schedule, sorted by time (stable: events at the same
    /// time keep their order).
    pub events: Vec<TimedEvent>,
    /// `[[assert]]`.
    pub assertions: Vec<Assertion>,
}

impl Scenario {
    /// Read and parse a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            file: path.to_path_buf(),
            source,
        })?;
        Scenario::from_toml_str(&text, path)
    }

    /// Parse scenario text; `path` names the file in errors and anchors relative paths.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
        let file = path.to_path_buf();
        let raw: ScenarioFile = toml::from_str(text).map_err(|source| ScenarioError::Parse {
            file: file.clone(),
            source: Box::new(source),
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let sail = match raw.sail {
            toml::Value::String(rel) => SailSource::File(dir.join(rel)),
            toml::Value::Table(table) => SailSource::Inline(table),
            other => {
                return Err(ScenarioError::invalid(
                    path,
                    "sail",
                    "a file path (string) or an inline table",
                    other.type_str(),
                ));
            }
        };
        let mut events = Vec::with_capacity(raw.event.len());
        for (i, value) in raw.event.into_iter().enumerate() {
            events.push(parse_event(value, path, i)?);
        }
        if let Some(chaos) = &raw.chaos {
            if let Some((key, expected, found)) =
                chaos.problem(raw.duration_s, raw.mode == TimingMode::Realtime)
            {
                return Err(ScenarioError::invalid(path, key, expected, found));
            }
            let budget = chaos::timed_budget(&events);
            events.extend(chaos.expand(raw.duration_s, raw.seed, budget));
        }
        events.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
        let mut assertions = Vec::with_capacity(raw.assert.len());
        for (i, value) in raw.assert.into_iter().enumerate() {
            assertions.push(parse_entry(value, path, &format!("assert[{i}]"))?);
        }
        let name = raw.name.unwrap_or_else(|| {
            path.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scenario".into())
        });
        Ok(Scenario {
            file,
            name,
            description: raw.description,
            class: raw.class,
            sail,
            duration_s: raw.duration_s,
            mode: raw.mode,
            rtf: raw.rtf,
            control_hz: raw.control_hz,
            actuation_delay_ticks: raw.actuation_delay_ticks,
            on_crash: raw.on_crash,
            seed: raw.seed,
            plant: raw.plant,
            estimator: raw.estimator,
            controller: raw.controller,
            calibration: raw.calibration,
            record: raw.record,
            metrics: raw.metrics,
            chaos: raw.chaos,
            trajectory: raw.trajectory.map(|rel| dir.join(rel)),
            events,
            assertions,
        })
    }

    /// The initial setpoint (`[controller]`).
    pub fn initial_setpoint(&self) -> SetpointDeg {
        SetpointDeg {
            sail_angle_deg: self.controller.sail_angle_deg,
            clock_angle_deg: self.controller.clock_angle_deg,
            spin_rate_rad_s: self.controller.spin_rate_rad_s,
        }
    }

    /// The setpoint timeline: `(from time s, setpoint)`, starting at 0 with the initial one.
    pub fn setpoints(&self) -> Vec<(f64, SetpointDeg)> {
        let mut current = self.initial_setpoint();
        let mut out = vec![(0.0, current)];
        for ev in &self.events {
            if let EventAction::Setpoint {
                sail_angle_deg,
                clock_angle_deg,
                spin_rate_rad_s,
            } = ev.action
            {
                current = current.updated(sail_angle_deg, clock_angle_deg, spin_rate_rad_s);
                out.push((ev.at_s, current));
            }
        }
        out
    }

    /// Plant steps per control tick for a plant rate, when the control rate divides it.
    pub fn steps_per_control_tick(&self, plant_rate_hz: f64) -> Option<u32> {
        let ratio = plant_rate_hz / self.control_hz;
        let rounded = ratio.round();
        ((ratio - rounded).abs() < 1e-9 && rounded >= 1.0).then_some(rounded as u32)
    }

    /// The designed transfer of `trajectory`, read and parsed (`None` without the key); a
    /// missing or bad file is an error of the key that names the file and its line.
    pub fn guidance(&self) -> Result<Option<esail_trajectory::guidance::Guidance>, ScenarioError> {
        let Some(path) = &self.trajectory else {
            return Ok(None);
        };
        let text =
            std::fs::read_to_string(path).map_err(|source| ScenarioError::ReadReferenced {
                file: self.file.clone(),
                key: "trajectory",
                referenced: path.clone(),
                source,
            })?;
        esail_trajectory::guidance::Guidance::from_csv(&text)
            .map(Some)
            .map_err(|e| {
                ScenarioError::invalid(
                    &self.file,
                    "trajectory",
                    "a trajectory CSV of `esail-bench traj design`",
                    format!("{}: {e}", path.display()),
                )
            })
    }

    /// The law configuration as TOML text (`None`: the law's defaults) and the file its
    /// errors refer to.
    pub fn law_config_text(&self) -> Result<Option<(String, PathBuf)>, ScenarioError> {
        let dir = self.file.parent().unwrap_or(Path::new("."));
        match &self.controller.law_config {
            None => Ok(None),
            Some(toml::Value::String(rel)) => {
                let path = dir.join(rel);
                std::fs::read_to_string(&path)
                    .map(|text| Some((text, path.clone())))
                    .map_err(|source| ScenarioError::ReadReferenced {
                        file: self.file.clone(),
                        key: "controller.law-config",
                        referenced: path,
                        source,
                    })
            }
            Some(toml::Value::Table(table)) => Ok(Some((
                toml::to_string(table).expect("a TOML table serializes"),
                self.file.clone(),
            ))),
            Some(other) => Err(ScenarioError::invalid(
                &self.file,
                "controller.law-config",
                "a file path (string) or an inline table",
                other.type_str(),
            )),
        }
    }
}

/// One `[[event]]` or `[[assert]]` table as `T`. A refusal names the entry and, where it can
/// be told, its key: serde's messages for a value of the wrong type or range do not say which
/// field held it, so the key is the first field (but the `kind` tag) without which the entry
/// parses or lacks only that field.
fn parse_entry<T: serde::de::DeserializeOwned>(
    value: toml::Value,
    path: &Path,
    key: &str,
) -> Result<T, ScenarioError> {
    let error = match value.clone().try_into::<T>() {
        Ok(entry) => return Ok(entry),
        Err(error) => error,
    };
    let culprit = |table: &toml::Table, field: &str| {
        let mut without = table.clone();
        without.remove(field);
        match toml::Value::Table(without).try_into::<T>() {
            Ok(_) => true,
            Err(e) => e.message().starts_with(&format!("missing field `{field}`")),
        }
    };
    let field = value.as_table().and_then(|table| {
        table
            .keys()
            .filter(|f| *f != "kind")
            .find(|f| culprit(table, f))
            .cloned()
    });
    Err(ScenarioError::Entry {
        file: path.to_path_buf(),
        key: field.map_or_else(|| key.to_owned(), |f| format!("{key}.{f}")),
        source: Box::new(error),
    })
}

fn parse_event(value: toml::Value, path: &Path, i: usize) -> Result<TimedEvent, ScenarioError> {
    let key = format!("event[{i}]");
    let toml::Value::Table(mut table) = value else {
        return Err(ScenarioError::invalid(
            path,
            key,
            "a table",
            value.type_str(),
        ));
    };
    let at_s = match table.remove("at-s") {
        Some(toml::Value::Float(t)) => t,
        Some(toml::Value::Integer(t)) => t as f64,
        Some(other) => {
            return Err(ScenarioError::invalid(
                path,
                format!("{key}.at-s"),
                "a time in seconds",
                other.type_str(),
            ));
        }
        None => {
            return Err(ScenarioError::invalid(
                path,
                format!("{key}.at-s"),
                "the simulated time of the event, s",
                "nothing",
            ));
        }
    };
    if table.get("kind").and_then(|k| k.as_str()) == Some("inject-delay") {
        return Err(ScenarioError::invalid(
            path,
            format!("{key}.kind"),
            "`delay` (kind `inject-delay` was folded into `delay`: same `stream` and \
             `delay-ms`, with `until-s` or `duration-s` instead of a second event of 0 ms)",
            "\"inject-delay\"",
        ));
    }
    let time = |table: &mut toml::Table, name: &str| match table.remove(name) {
        Some(toml::Value::Float(t)) => Ok(Some(t)),
        Some(toml::Value::Integer(t)) => Ok(Some(t as f64)),
        Some(other) => Err(ScenarioError::invalid(
            path,
            format!("{key}.{name}"),
            "a time in seconds",
            other.type_str(),
        )),
        None => Ok(None),
    };
    let until_s = match (
        time(&mut table, "until-s")?,
        time(&mut table, "duration-s")?,
    ) {
        (Some(_), Some(_)) => {
            return Err(ScenarioError::invalid(
                path,
                format!("{key}.duration-s"),
                "either until-s or duration-s, not both",
                "both",
            ));
        }
        (Some(until), None) => Some(until),
        (None, Some(duration)) => Some(at_s + duration),
        (None, None) => None,
    };
    let mut action: EventAction = parse_entry(toml::Value::Table(table), path, &key)?;
    // A measured profile is read now, so that a missing report is an error of this file.
    match &mut action {
        EventAction::Jitter {
            distribution: DistributionName::Empirical,
            from_report: Some(report),
            hop,
            profile_ms,
            ..
        } => {
            let us = read_profile_us(path, &key, report, hop.as_deref())?;
            *profile_ms = Some(us.map(|x| x * 1e-3));
        }
        EventAction::SlowCompute {
            distribution: Some(DistributionName::Empirical),
            from_report: Some(report),
            hop,
            profile_us,
            ..
        } => {
            *profile_us = Some(read_profile_us(path, &key, report, hop.as_deref())?);
        }
        _ => {}
    }
    Ok(TimedEvent {
        at_s,
        until_s,
        action,
    })
}
