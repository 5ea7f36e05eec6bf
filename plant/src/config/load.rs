//! Reading, checking and resolving a [`SailConfig`]: every mistake names the file, the key
//! and what was expected.

use super::{SailConfig, WindProfileKind, WindStep};
use std::path::{Path, PathBuf};

/// A sail configuration that could not be read or is not valid.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("{file}: cannot read the file: {source}")]
    Read {
        /// The file.
        file: String,
        /// The IO error.
        #[source]
        source: std::io::Error,
    },
    /// The TOML is malformed, has an unknown key, or a value of the wrong type.
    #[error("{file}, line {line}, key `{key}`: {reason}")]
    Syntax {
        /// The file (or the origin given to [`SailConfig::from_toml_str`]).
        file: String,
        /// Line of the mistake, from 1.
        line: usize,
        /// Dotted key path of the mistake, as far as it can be told.
        key: String,
        /// What the TOML parser expected.
        reason: String,
        /// The parser's error.
        #[source]
        source: Box<toml::de::Error>,
    },
    /// A value is outside its allowed range, or keys contradict each other.
    #[error("{file}: key `{key}` = {value}: expected {expected}")]
    Invalid {
        /// The file.
        file: String,
        /// Dotted key path.
        key: &'static str,
        /// The value found.
        value: String,
        /// What is allowed.
        expected: String,
    },
    /// The solar-wind CSV file is unreadable or malformed.
    #[error("{file}: key `solar-wind.csv-file` = {csv:?}, line {line}: {problem}")]
    WindCsv {
        /// The config file.
        file: String,
        /// The CSV file (resolved).
        csv: PathBuf,
        /// Line of the CSV file, from 1 (0: the file as a whole).
        line: usize,
        /// What is wrong.
        problem: CsvProblem,
    },
}

/// What is wrong with a solar-wind CSV file.
#[derive(Debug, thiserror::Error)]
pub enum CsvProblem {
    /// It could not be read.
    #[error("cannot read it: {0}")]
    Read(#[source] std::io::Error),
    /// A row is not two numbers `t_s,speed_m_s`.
    #[error("expected two numbers `t_s,speed_m_s`")]
    NotTwoNumbers,
    /// Times must increase, speeds be finite and ≥ 0.
    #[error("expected increasing times and finite speeds ≥ 0 m/s")]
    BadValue,
    /// No data rows.
    #[error("expected at least one data row after the header")]
    Empty,
}

impl SailConfig {
    /// Read and check a TOML file. A relative `solar-wind.csv-file` is resolved against the
    /// file's folder.
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<SailConfig, ConfigError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            file: path.display().to_string(),
            source,
        })?;
        SailConfig::from_toml_str(&text, path)
    }

    /// Parse and check TOML text; `origin` names it in errors and is the base of a relative
    /// CSV path (its parent folder).
    pub fn from_toml_str(text: &str, origin: impl AsRef<Path>) -> Result<SailConfig, ConfigError> {
        let origin = origin.as_ref();
        let file = origin.display().to_string();
        let mut cfg: SailConfig = toml::from_str(text).map_err(|source| {
            let (line, key) = locate(text, source.span().map(|s| s.start));
            ConfigError::Syntax {
                file: file.clone(),
                line,
                key,
                reason: source.message().to_string(),
                source: Box::new(source),
            }
        })?;
        cfg.check(&file)?;
        if cfg.solar_wind.profile == WindProfileKind::Csv {
            let rel = cfg.solar_wind.csv_file.clone().unwrap_or_default();
            let csv = origin.parent().unwrap_or(Path::new(".")).join(rel);
            cfg.solar_wind.csv_samples =
                read_wind_csv(&csv).map_err(|(line, problem)| ConfigError::WindCsv {
                    file,
                    csv,
                    line,
                    problem,
                })?;
        }
        Ok(cfg)
    }

    /// Check every value against its range; `file` names the origin in errors.
    pub fn check(&self, file: &str) -> Result<(), ConfigError> {
        let c = Checker { file };
        let m = &self.mesh;
        c.int(
            "mesh.main-tethers",
            m.main_tethers,
            3,
            esail_bus::MAX_MAIN_TETHERS,
        )?;
        c.int(
            "mesh.elements-per-main-tether",
            m.elements_per_main_tether,
            1,
            20,
        )?;
        c.int(
            "mesh.elements-per-aux-tether",
            m.elements_per_aux_tether,
            1,
            20,
        )?;
        c.int("mesh.quadrature-points", m.quadrature_points, 1, 5)?;
        c.positive("masses.hub-kg", self.masses.hub_kg)?;
        c.positive("masses.remote-unit-kg", self.masses.remote_unit_kg)?;
        let t = &self.main_tether;
        c.positive("main-tether.length-m", t.length_m)?;
        c.positive("main-tether.youngs-modulus-pa", t.youngs_modulus_pa)?;
        c.positive("main-tether.linear-density-kg-m", t.linear_density_kg_m)?;
        c.positive("main-tether.radius-m", t.radius_m)?;
        c.non_negative("main-tether.kelvin-voigt-s", t.kelvin_voigt_s)?;
        let a = &self.aux_tether;
        if let Some(len) = a.length_m {
            c.positive("aux-tether.length-m", len)?;
        }
        c.positive("aux-tether.youngs-modulus-pa", a.youngs_modulus_pa)?;
        c.positive("aux-tether.linear-density-kg-m", a.linear_density_kg_m)?;
        c.positive("aux-tether.radius-m", a.radius_m)?;
        c.non_negative("aux-tether.kelvin-voigt-s", a.kelvin_voigt_s)?;
        let hub = &self.hub;
        c.positive("hub.radius-m", hub.radius_m)?;
        c.positive("hub.height-m", hub.height_m)?;
        c.range_to_key(
            "hub.attachment-radius-m",
            hub.attachment_radius_m,
            (None, f64::MIN_POSITIVE),
            (Some("hub.radius-m"), hub.radius_m),
        )?;
        let i = &self.initial;
        c.non_negative("initial.spin-rate-rad-s", i.spin_rate_rad_s)?;
        c.range("initial.sail-angle-deg", i.sail_angle_deg, -180.0, 180.0)?;
        c.range("initial.clock-angle-deg", i.clock_angle_deg, -360.0, 360.0)?;
        c.range("initial.spin-phase-deg", i.spin_phase_deg, -360.0, 360.0)?;
        c.range("initial.coning-deg", i.coning_deg, -10.0, 10.0)?;
        c.range("initial.orbit-radius-au", i.orbit_radius_au, 0.05, 100.0)?;
        let p = &self.propulsion;
        c.positive("propulsion.pic-k", p.pic_k.value())?;
        let lim = &self.actuators;
        c.non_negative("actuators.max-thrust-n", lim.max_thrust_n)?;
        c.non_negative("actuators.max-hub-torque-nm", lim.max_hub_torque_nm)?;
        c.non_negative("actuators.min-voltage-v", lim.min_voltage_v)?;
        c.range_to_key(
            "actuators.max-voltage-v",
            lim.max_voltage_v,
            (Some("actuators.min-voltage-v"), lim.min_voltage_v),
            (None, 1e6),
        )?;
        c.range_to_key(
            "propulsion.voltage-v",
            p.voltage_v,
            (Some("actuators.min-voltage-v"), lim.min_voltage_v),
            (Some("actuators.max-voltage-v"), lim.max_voltage_v),
        )?;
        c.non_negative("propulsion.wind-potential-v", p.wind_potential_v)?;
        c.positive("propulsion.electron-density-m3", p.electron_density_m3)?;
        c.positive(
            "propulsion.electron-temperature-ev",
            p.electron_temperature_ev,
        )?;
        self.check_wind(&c)?;
        // The rigid disc has no fast modes (its fastest is the 2Ω nutation, a period of 785 s
        // at the default spin): a transfer of months runs it at seconds a step.
        let max_dt_s = if self.model == super::PlantModel::Reduced {
            60.0
        } else {
            1.0
        };
        c.range("integrator.dt-s", self.integrator.dt_s, 1e-6, max_dt_s)?;
        c.positive(
            "integrator.recenter-distance-m",
            self.integrator.recenter_distance_m,
        )?;
        self.check_deployment(&c)
    }

    /// The `[deployment]` keys (docs/deployment.md), when a profile is set.
    fn check_deployment(&self, c: &Checker) -> Result<(), ConfigError> {
        let d = &self.deployment;
        if d.is_off() {
            return Ok(());
        }
        if self.model != super::PlantModel::RigidHub {
            return Err(c.invalid(
                "deployment.profile",
                &format!("{:?} with model = \"{}\"", d.profile, self.model.name()),
                "model = \"rigid-hub\": deployment needs a hub that rotates (the wrap \
                 angle between hub and tethers is what deployment must keep bounded), \
                 so the lumped and reduced models refuse it",
            ));
        }
        c.range("deployment.split-factor", d.split_factor, 1.2, 3.0)?;
        let full = self.main_tether.length_m;
        let split_m = d.split_factor * full / self.mesh.elements_per_main_tether as f64;
        match d.profile {
            super::DeploymentProfile::ConstantSpeed => {
                c.range("deployment.start-length-m", d.start_length_m, 1e-3, split_m)?;
                c.positive("deployment.reel-speed-m-s", d.reel_speed_m_s)?;
                c.non_negative("deployment.start-time-s", d.start_time_s)?;
                if !d.schedule.is_empty() {
                    return Err(c.invalid(
                        "deployment.schedule",
                        "[..]",
                        "a schedule only with profile = \"schedule\"",
                    ));
                }
            }
            _ => {
                let s = &d.schedule;
                let ok = s.len() >= 2
                    && s.iter().all(|p| p[0].is_finite() && p[1].is_finite())
                    && s.windows(2)
                        .all(|w| w[1][0] > w[0][0] && w[1][1] >= w[0][1])
                    && s[0][1] >= 1e-3
                    && s[0][1] <= split_m
                    && s[s.len() - 1][1] <= full;
                if !ok {
                    return Err(c.invalid(
                        "deployment.schedule",
                        &format!("{s:?}"),
                        &format!(
                            "at least two [time-s, length-m] points, times increasing, \
                             lengths non-decreasing, the first length in [1e-3, {split_m}] \
                             m (split-factor × the target element length) and the last at \
                             most main-tether.length-m = {full} m"
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    fn check_wind(&self, c: &Checker) -> Result<(), ConfigError> {
        let w = &self.solar_wind;
        c.non_negative("solar-wind.speed-m-s", w.speed_m_s)?;
        let steps_ok = w.steps.windows(2).all(|p| p[1].from_s > p[0].from_s)
            && w.steps.iter().all(|s| s.from_s.is_finite())
            && w.steps
                .iter()
                .all(|s| s.speed_m_s.is_finite() && s.speed_m_s >= 0.0);
        if !steps_ok {
            return Err(c.invalid(
                "solar-wind.steps",
                "[..]",
                "increasing from-s, speed-m-s ≥ 0",
            ));
        }
        match w.profile {
            WindProfileKind::Steps if w.steps.is_empty() => Err(c.invalid(
                "solar-wind.steps",
                "[]",
                "at least one step with profile = \"steps\"",
            )),
            WindProfileKind::Csv if w.csv_file.is_none() => Err(c.invalid(
                "solar-wind.csv-file",
                "(absent)",
                "a CSV file with profile = \"csv\"",
            )),
            WindProfileKind::Constant | WindProfileKind::Csv if !w.steps.is_empty() => Err(c
                .invalid(
                    "solar-wind.steps",
                    "[..]",
                    "steps only with profile = \"steps\"",
                )),
            WindProfileKind::Constant | WindProfileKind::Steps if w.csv_file.is_some() => Err(c
                .invalid(
                    "solar-wind.csv-file",
                    &format!("{:?}", w.csv_file.as_ref().unwrap()),
                    "a CSV file only with profile = \"csv\"",
                )),
            _ => Ok(()),
        }
    }
}

struct Checker<'a> {
    file: &'a str,
}

impl Checker<'_> {
    fn invalid(&self, key: &'static str, value: &str, expected: &str) -> ConfigError {
        ConfigError::Invalid {
            file: self.file.to_string(),
            key,
            value: value.to_string(),
            expected: expected.to_string(),
        }
    }

    fn int(&self, key: &'static str, v: usize, lo: usize, hi: usize) -> Result<(), ConfigError> {
        if (lo..=hi).contains(&v) {
            return Ok(());
        }
        Err(self.invalid(key, &v.to_string(), &format!("an integer in {lo}..={hi}")))
    }

    fn positive(&self, key: &'static str, v: f64) -> Result<(), ConfigError> {
        if v.is_finite() && v > 0.0 {
            return Ok(());
        }
        Err(self.invalid(key, &v.to_string(), "a finite number > 0"))
    }

    fn non_negative(&self, key: &'static str, v: f64) -> Result<(), ConfigError> {
        if v.is_finite() && v >= 0.0 {
            return Ok(());
        }
        Err(self.invalid(key, &v.to_string(), "a finite number ≥ 0"))
    }

    fn range(&self, key: &'static str, v: f64, lo: f64, hi: f64) -> Result<(), ConfigError> {
        if v.is_finite() && (lo..=hi).contains(&v) {
            return Ok(());
        }
        Err(self.invalid(key, &v.to_string(), &format!("a number in [{lo}, {hi}]")))
    }

    /// [`range`](Self::range) where a bound is another key's value: the message names that
    /// key, so that an edit of either key is found from the error.
    fn range_to_key(
        &self,
        key: &'static str,
        v: f64,
        (lo_key, lo): (Option<&str>, f64),
        (hi_key, hi): (Option<&str>, f64),
    ) -> Result<(), ConfigError> {
        if v.is_finite() && (lo..=hi).contains(&v) {
            return Ok(());
        }
        let bound = |k: Option<&str>, b: f64| k.map_or(b.to_string(), |k| format!("{k} = {b}"));
        Err(self.invalid(
            key,
            &v.to_string(),
            &format!("a number in [{}, {}]", bound(lo_key, lo), bound(hi_key, hi)),
        ))
    }
}

/// Line (from 1) and dotted key of a byte offset in TOML text: the key before `=` on that
/// line, prefixed by the last `[table]` header above it.
fn locate(text: &str, offset: Option<usize>) -> (usize, String) {
    let Some(offset) = offset else {
        return (0, "(unknown)".to_string());
    };
    let offset = offset.min(text.len());
    let line_no = text[..offset].matches('\n').count() + 1;
    let mut table = String::new();
    let mut key = String::new();
    for (i, raw) in text.lines().enumerate().take(line_no) {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.starts_with('[') {
            table = line
                .trim_matches(|c| c == '[' || c == ']')
                .trim()
                .to_string();
            key.clear();
        } else if i + 1 == line_no {
            key = line.split('=').next().unwrap_or("").trim().to_string();
        }
    }
    let full = match (table.is_empty(), key.is_empty()) {
        (true, _) => key,
        (false, true) => table,
        (false, false) => format!("{table}.{key}"),
    };
    (line_no, full)
}

fn read_wind_csv(path: &Path) -> Result<Vec<WindStep>, (usize, CsvProblem)> {
    let text = std::fs::read_to_string(path).map_err(|e| (0, CsvProblem::Read(e)))?;
    let mut samples: Vec<WindStep> = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        if line.trim().is_empty() {
            continue;
        }
        let mut parts = line.split(',').map(|p| p.trim().parse::<f64>());
        let (Some(Ok(t)), Some(Ok(u)), None) = (parts.next(), parts.next(), parts.next()) else {
            return Err((i + 1, CsvProblem::NotTwoNumbers));
        };
        let increasing = samples.last().is_none_or(|last| t > last.from_s);
        if !(t.is_finite() && u.is_finite() && u >= 0.0 && increasing) {
            return Err((i + 1, CsvProblem::BadValue));
        }
        samples.push(WindStep {
            from_s: t,
            speed_m_s: u,
        });
    }
    if samples.is_empty() {
        return Err((0, CsvProblem::Empty));
    }
    Ok(samples)
}
