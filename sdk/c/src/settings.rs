//! The run's settings a C controller starts from ([`Settings`], `esail_Settings` in C): the
//! run prefix, the initial setpoint and the law-config path, read from the environment the
//! bench sets (docs/contract.md, "Processes of your own") or filled in by the program.

use esail_controllers::Setpoint as LawSetpoint;
use std::ffi::c_char;

/// Capacity of [`Settings::prefix`], bytes with the terminating NUL (prefixes have at most
/// 64 characters).
pub const PREFIX_CAPACITY: usize = 72;
/// Capacity of [`Settings::law_config`], bytes with the terminating NUL (PATH_MAX).
pub const PATH_CAPACITY: usize = 4096;

/// The setpoint in force (`esail_Setpoint`): what the law is asked to reach.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setpoint {
    /// Desired sail angle α_d, rad.
    pub sail_angle_rad: f64,
    /// Desired clock angle δ_d, rad.
    pub clock_angle_rad: f64,
    /// Desired spin rate Ω_des, rad/s.
    pub spin_rate_rad_s: f64,
}

impl From<LawSetpoint> for Setpoint {
    fn from(s: LawSetpoint) -> Self {
        Setpoint {
            sail_angle_rad: s.sail_angle_rad,
            clock_angle_rad: s.clock_angle_rad,
            spin_rate_rad_s: s.spin_rate_rad_s,
        }
    }
}

impl From<Setpoint> for LawSetpoint {
    fn from(s: Setpoint) -> Self {
        LawSetpoint {
            sail_angle_rad: s.sail_angle_rad,
            clock_angle_rad: s.clock_angle_rad,
            spin_rate_rad_s: s.spin_rate_rad_s,
        }
    }
}

/// How a C controller joins its run (`esail_Settings`). Plain data: strings are
/// NUL-terminated arrays inside the struct, so a C program can fill one on the stack.
#[repr(C)]
#[derive(Debug, Clone)]
pub struct Settings {
    /// The setpoint until the first timed Setpoint event (`ESAIL_SAIL_ANGLE_DEG`,
    /// `ESAIL_CLOCK_ANGLE_DEG` converted to rad, `ESAIL_SPIN_RATE_RAD_S`; unset: the
    /// built-in controller's default, 55°, 90°, 0.0045 rad/s).
    pub setpoint: Setpoint,
    /// How long to wait for the run's services to appear, s; 0 or less: no limit.
    pub join_timeout_s: f64,
    /// 1: log the join line and the end on stderr (default); 0: silent.
    pub log: u32,
    /// 0.
    pub reserved: u32,
    /// The run prefix (`ESAIL_PREFIX`), NUL-terminated; empty: not set.
    pub prefix: [c_char; PREFIX_CAPACITY],
    /// Absolute path of the law configuration (`ESAIL_LAW_CONFIG`), NUL-terminated; empty
    /// without one.
    pub law_config: [c_char; PATH_CAPACITY],
}

/// A setting that could not be taken: what and why, for stderr.
pub type SettingsError = String;

impl Settings {
    /// The settings of a run started by the bench, from `var` (the environment).
    pub fn from_vars(var: impl Fn(&str) -> Option<String>) -> Result<Settings, SettingsError> {
        let mut setpoint = LawSetpoint::default();
        let number = |name: &str| -> Result<Option<f64>, SettingsError> {
            match var(name).filter(|v| !v.trim().is_empty()) {
                None => Ok(None),
                Some(v) => match v.trim().parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(Some(x)),
                    _ => Err(format!("{name}={v:?}: expected a finite number")),
                },
            }
        };
        // Degrees to radians as esail-controller converts its --sail-angle-deg.
        if let Some(deg) = number("ESAIL_SAIL_ANGLE_DEG")? {
            setpoint.sail_angle_rad = deg.to_radians();
        }
        if let Some(deg) = number("ESAIL_CLOCK_ANGLE_DEG")? {
            setpoint.clock_angle_rad = deg.to_radians();
        }
        if let Some(rate) = number("ESAIL_SPIN_RATE_RAD_S")? {
            setpoint.spin_rate_rad_s = rate;
        }
        let mut settings = Settings {
            setpoint: setpoint.into(),
            join_timeout_s: 0.0,
            log: 1,
            reserved: 0,
            prefix: [0; PREFIX_CAPACITY],
            law_config: [0; PATH_CAPACITY],
        };
        let prefix = var("ESAIL_PREFIX").unwrap_or_default();
        copy_c_string("ESAIL_PREFIX", &prefix, &mut settings.prefix)?;
        let law_config = var("ESAIL_LAW_CONFIG").unwrap_or_default();
        copy_c_string("ESAIL_LAW_CONFIG", &law_config, &mut settings.law_config)?;
        Ok(settings)
    }

    /// The prefix as text; an error naming the field when it is empty or not UTF-8.
    pub fn prefix(&self) -> Result<String, SettingsError> {
        let prefix = c_string("prefix", &self.prefix)?;
        if prefix.is_empty() {
            return Err(
                "no run prefix: set ESAIL_PREFIX (the bench does) or settings.prefix".into(),
            );
        }
        Ok(prefix)
    }

    /// The law-config path, `None` when empty.
    pub fn law_config(&self) -> Result<Option<String>, SettingsError> {
        let path = c_string("law_config", &self.law_config)?;
        Ok((!path.is_empty()).then_some(path))
    }
}

/// Copies `value` into `out` with a terminating NUL; an error when it does not fit.
fn copy_c_string(name: &str, value: &str, out: &mut [c_char]) -> Result<(), SettingsError> {
    let bytes = value.as_bytes();
    if bytes.len() >= out.len() || bytes.contains(&0) {
        return Err(format!(
            "{name}: {} bytes, at most {} without NUL fit",
            bytes.len(),
            out.len() - 1
        ));
    }
    for (o, &b) in out.iter_mut().zip(bytes) {
        *o = b as c_char;
    }
    out[bytes.len()] = 0;
    Ok(())
}

/// The NUL-terminated text of `field`; an error when it has no NUL or is not UTF-8.
fn c_string(name: &str, field: &[c_char]) -> Result<String, SettingsError> {
    let bytes: Vec<u8> = field.iter().map(|&c| c as u8).collect();
    let end = bytes
        .iter()
        .position(|&b| b == 0)
        .ok_or_else(|| format!("settings.{name}: not NUL-terminated"))?;
    String::from_utf8(bytes[..end].to_vec()).map_err(|_| format!("settings.{name}: not UTF-8"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn from(vars: &[(&str, &str)]) -> Result<Settings, SettingsError> {
        let map: HashMap<String, String> = vars
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        Settings::from_vars(|k| map.get(k).cloned())
    }

    #[test]
    fn the_environment_gives_prefix_setpoint_and_law_config() {
        let s = from(&[
            ("ESAIL_PREFIX", "demo"),
            ("ESAIL_SAIL_ANGLE_DEG", "30"),
            ("ESAIL_CLOCK_ANGLE_DEG", "-45"),
            ("ESAIL_SPIN_RATE_RAD_S", "0.004"),
            ("ESAIL_LAW_CONFIG", "/tmp/law.toml"),
        ])
        .unwrap();
        assert_eq!(s.prefix().unwrap(), "demo");
        assert_eq!(s.setpoint.sail_angle_rad, 30f64.to_radians());
        assert_eq!(s.setpoint.clock_angle_rad, (-45f64).to_radians());
        assert_eq!(s.setpoint.spin_rate_rad_s, 0.004);
        assert_eq!(s.law_config().unwrap().as_deref(), Some("/tmp/law.toml"));
        assert_eq!(s.log, 1);
    }

    #[test]
    fn unset_values_take_the_built_in_defaults_and_no_prefix_is_an_error_at_use() {
        let s = from(&[]).unwrap();
        assert_eq!(LawSetpoint::from(s.setpoint), LawSetpoint::default());
        assert_eq!(s.law_config().unwrap(), None);
        assert!(s.prefix().unwrap_err().contains("ESAIL_PREFIX"));
    }

    #[test]
    fn a_bad_number_or_an_overlong_prefix_names_the_variable() {
        let e = from(&[("ESAIL_SPIN_RATE_RAD_S", "fast")]).unwrap_err();
        assert!(e.contains("ESAIL_SPIN_RATE_RAD_S=\"fast\""), "{e}");
        let e = from(&[("ESAIL_SAIL_ANGLE_DEG", "NaN")]).unwrap_err();
        assert!(e.contains("finite"), "{e}");
        let long = "p".repeat(PREFIX_CAPACITY);
        let e = from(&[("ESAIL_PREFIX", &long)]).unwrap_err();
        assert!(e.starts_with("ESAIL_PREFIX"), "{e}");
    }
}
