//! Tether deployment (`[deployment]`, docs/deployment.md): how the main tethers are reeled
//! out of the rigid hub during a run.

use serde::{Deserialize, Serialize};

/// The deployment profile of every main tether (`[deployment]`; off by default).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct DeploymentConfig {
    /// `none` (default: fixed-length tethers), `constant-speed` or `schedule`.
    pub profile: DeploymentProfile,
    /// Deployed (unstretched) length of every main tether at the start, exit point to
    /// remote unit, m; default 100. At most `split-factor` × the target element length
    /// (`main-tether.length-m` / `mesh.elements-per-main-tether`): the run starts with one
    /// element per tether. `constant-speed` only (a schedule starts at its first length).
    pub start_length_m: f64,
    /// Reel-out speed of `constant-speed`, m/s; default 1, > 0. The tethers stop at
    /// `main-tether.length-m`.
    pub reel_speed_m_s: f64,
    /// Time at which `constant-speed` starts reeling out, s; default 0, ≥ 0.
    pub start_time_s: f64,
    /// The `schedule` profile: `[time-s, length-m]` points, times increasing, lengths
    /// non-decreasing (reel-in is not supported), linear in between, held before the first
    /// and after the last point; the last length at most `main-tether.length-m`.
    pub schedule: Vec<[f64; 2]>,
    /// A root element longer than this many target element lengths splits; default 1.5,
    /// range [1.2, 3].
    pub split_factor: f64,
}

/// How the deployed length follows time.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DeploymentProfile {
    /// Fixed-length tethers (no deployment).
    #[default]
    None,
    /// From `start-length-m` at `reel-speed-m-s` up to the full length.
    ConstantSpeed,
    /// Piecewise-linear `schedule`.
    Schedule,
}

impl Default for DeploymentConfig {
    fn default() -> Self {
        DeploymentConfig {
            profile: DeploymentProfile::None,
            start_length_m: 100.0,
            reel_speed_m_s: 1.0,
            start_time_s: 0.0,
            schedule: Vec::new(),
            split_factor: 1.5,
        }
    }
}

impl DeploymentConfig {
    /// Whether the tethers have a fixed length (the default).
    pub fn is_off(&self) -> bool {
        self.profile == DeploymentProfile::None
    }

    /// Deployed length at time `t_s`, m, capped at `full_length_m`.
    pub fn length_at_m(&self, t_s: f64, full_length_m: f64) -> f64 {
        let l = match self.profile {
            DeploymentProfile::None => full_length_m,
            DeploymentProfile::ConstantSpeed => {
                self.start_length_m + self.reel_speed_m_s * (t_s - self.start_time_s).max(0.0)
            }
            DeploymentProfile::Schedule => {
                let s = &self.schedule;
                match s.iter().position(|p| p[0] > t_s) {
                    Some(0) => s[0][1],
                    None => s[s.len() - 1][1],
                    Some(i) => {
                        let ([t0, l0], [t1, l1]) = (s[i - 1], s[i]);
                        l0 + (l1 - l0) * (t_s - t0) / (t1 - t0)
                    }
                }
            }
        };
        l.min(full_length_m)
    }

    /// Deployed length at the start, m.
    pub fn initial_length_m(&self, full_length_m: f64) -> f64 {
        match self.profile {
            DeploymentProfile::Schedule => self.length_at_m(f64::NEG_INFINITY, full_length_m),
            _ => self.start_length_m.min(full_length_m),
        }
    }

    /// Time at which the tethers reach `full_length_m`, s (infinite if never).
    pub fn end_time_s(&self, full_length_m: f64) -> f64 {
        match self.profile {
            DeploymentProfile::None => 0.0,
            DeploymentProfile::ConstantSpeed => {
                self.start_time_s + (full_length_m - self.start_length_m) / self.reel_speed_m_s
            }
            DeploymentProfile::Schedule => self
                .schedule
                .iter()
                .find(|p| p[1] >= full_length_m)
                .map_or(f64::INFINITY, |p| p[0]),
        }
    }
}
