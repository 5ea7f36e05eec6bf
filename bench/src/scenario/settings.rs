//! The tables of a scenario file other than the timeline and the assertions. Every default is
//! documented on its field and in docs/scenarios.md.

use serde::{Deserialize, Serialize};

/// How the plant is paced (bench.md, "Timing modes").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TimingMode {
    /// Deterministic: the plant waits for the command of every state (the default).
    #[default]
    Lockstep,
    /// Paced to absolute deadlines at `rtf` times the wall clock.
    Realtime,
}

impl TimingMode {
    /// The name on the plant's command line.
    pub fn as_str(&self) -> &'static str {
        match self {
            TimingMode::Lockstep => "lockstep",
            TimingMode::Realtime => "realtime",
        }
    }
}

/// What the bench does when a child process exits without being asked to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CrashPolicy {
    /// Stop the run, report the exit status, exit 1 (the default).
    #[default]
    Fail,
    /// Start the estimator or controller again (realtime only; a crashed plant always fails).
    Restart,
}

/// Which validation set a scenario belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ScenarioClass {
    /// Runs in under a few minutes of wall time: run in CI (the default).
    #[default]
    Fast,
    /// Simulates hours or days: run by `esail-bench validate --long`.
    Long,
}

/// `[plant]`: settings of the plant process beyond the scenario's top-level keys.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct PlantSettings {
    /// Silence after which the watchdog applies the safe command, s of simulated time
    /// (default 1.0).
    pub watchdog_s: f64,
    /// SCHED_FIFO priority 1..=99 for the plant (default none: normal scheduling).
    pub fifo_priority: Option<u8>,
    /// CPU to pin the plant to (default none).
    pub cpu: Option<u32>,
    /// Lock the plant's memory with mlockall (default false).
    pub mlock: bool,
    /// Busy-poll instead of event wake-ups (default false; burns a core).
    pub busy_poll: bool,
}

impl Default for PlantSettings {
    fn default() -> Self {
        PlantSettings {
            watchdog_s: 1.0,
            fifo_priority: None,
            cpu: None,
            mlock: false,
            busy_poll: false,
        }
    }
}

/// Estimation method (physics.md section 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EstimatorMethod {
    /// The geometric estimate from three remote units (the default).
    #[default]
    ThreePoint,
    /// A least-squares plane through every remote unit.
    PlaneFit,
}

impl EstimatorMethod {
    /// The name on the estimator's command line.
    pub fn as_str(&self) -> &'static str {
        match self {
            EstimatorMethod::ThreePoint => "three-point",
            EstimatorMethod::PlaneFit => "plane-fit",
        }
    }
}

/// `[estimator]`: settings of the estimator process.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct EstimatorSettings {
    /// Remote units used by `three-point`, 1-based (default: three spread evenly,
    /// [1, 1 + N/3, 1 + 2N/3], which is [1, 5, 9] for 12 tethers).
    pub units: Option<Vec<u32>>,
    /// Method (default `three-point`).
    pub method: EstimatorMethod,
    /// Standard deviation of the Gaussian noise added to each remote-unit position, m
    /// (default 0: no noise).
    pub noise_std_m: f64,
    /// Seed of that noise (default 1).
    pub seed: u64,
    /// Threshold of the test that flags a remote unit whose position is inconsistent with the
    /// others' geometry, m, before the allowance of 6 noise standard deviations (default
    /// none: 3e-3 of the median remote-unit radius; `esail_estimator::flags`).
    pub flag_threshold_m: Option<f64>,
    /// SCHED_FIFO priority 1..=99 of the estimator (default none).
    pub fifo_priority: Option<u8>,
    /// CPU to pin the estimator to (default none).
    pub cpu: Option<u32>,
    /// Your own estimator: the program and its arguments (`["python3", "my_estimator.py"]`),
    /// started instead of `esail-estimator` in the scenario's directory with the run's
    /// settings in the environment (docs/your-controller.md). Default none.
    pub command: Option<Vec<String>>,
}

impl EstimatorSettings {
    /// The units to use for a sail of `n_main` tethers.
    pub fn resolved_units(&self, n_main: u32) -> Vec<u32> {
        self.units
            .clone()
            .unwrap_or_else(|| vec![1, 1 + n_main / 3, 1 + 2 * n_main / 3])
    }
}

impl Default for EstimatorSettings {
    fn default() -> Self {
        EstimatorSettings {
            units: None,
            method: EstimatorMethod::ThreePoint,
            noise_std_m: 0.0,
            seed: 1,
            flag_threshold_m: None,
            fifo_priority: None,
            cpu: None,
            command: None,
        }
    }
}

/// `[controller]`: the law, its configuration and the initial setpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct ControllerSettings {
    /// Law name as `esail-controller --law` takes it (required unless `command` is given;
    /// with `command` it only names the law in the report).
    #[serde(default)]
    pub law: String,
    /// The law's configuration: a TOML file relative to the scenario, or an inline table
    /// (default: the law's built-in defaults).
    #[serde(default)]
    pub law_config: Option<toml::Value>,
    /// Initial sail-angle setpoint α, degrees (default 0).
    #[serde(default)]
    pub sail_angle_deg: f64,
    /// Initial clock-angle setpoint δ, degrees (default 0).
    #[serde(default)]
    pub clock_angle_deg: f64,
    /// Initial spin-rate setpoint Ω, rad/s (default 0.004, the study's Ω₀).
    #[serde(default = "default_spin_rate")]
    pub spin_rate_rad_s: f64,
    /// SCHED_FIFO priority 1..=99 of the controller (default none).
    #[serde(default)]
    pub fifo_priority: Option<u8>,
    /// CPU to pin the controller to (default none).
    #[serde(default)]
    pub cpu: Option<u32>,
    /// Your own controller: the program and its arguments (`["python3", "my_law.py",
    /// "--gain", "2"]`), started instead of `esail-controller` in the scenario's directory
    /// with the run's settings in the environment (docs/your-controller.md). Default none.
    #[serde(default)]
    pub command: Option<Vec<String>>,
}

impl ControllerSettings {
    /// What controls the sail, for reports: the law's name, else the command's program.
    pub fn label(&self) -> String {
        match (&self.command, self.law.trim().is_empty()) {
            (Some(cmd), true) => format!("command {}", cmd.join(" ")),
            _ => self.law.clone(),
        }
    }
}

fn default_spin_rate() -> f64 {
    0.004
}

/// `[calibration]`: the floor measured in the same invocation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct CalibrationSettings {
    /// Run the calibration before the scenario (default true).
    pub enabled: bool,
    /// Wall time of each of the two calibration parts (timer loop, echo loop), s (default 2).
    pub duration_s: f64,
    /// Tick rate of both parts, Hz of wall time (default 100, the plant rate).
    pub tick_hz: f64,
}

impl Default for CalibrationSettings {
    fn default() -> Self {
        CalibrationSettings {
            enabled: true,
            duration_s: 2.0,
            tick_hz: 100.0,
        }
    }
}

/// `[record]`: the MCAP file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct RecordSettings {
    /// Write `run.mcap` (default true).
    pub enabled: bool,
    /// Record one plant state in this many (default 1: every state). Estimates, commands,
    /// timing and events are always recorded in full.
    pub state_every: u32,
}

impl Default for RecordSettings {
    fn default() -> Self {
        RecordSettings {
            enabled: true,
            state_every: 1,
        }
    }
}

/// `[metrics]`: parameters of the metrics that need one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct MetricsSettings {
    /// Half-width of the band the sail-angle error must stay in to count as settled, degrees
    /// (default 1.0).
    pub settle_band_deg: f64,
    /// A tether voltage within this of 0 V or of the sail's limit counts as saturated, V
    /// (default 1.0).
    pub saturation_margin_v: f64,
}

impl Default for MetricsSettings {
    fn default() -> Self {
        MetricsSettings {
            settle_band_deg: 1.0,
            saturation_margin_v: 1.0,
        }
    }
}
