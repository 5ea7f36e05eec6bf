//! Solar-wind speed as a function of simulated time (physics.md 3.1): constant, steps, or an
//! interpolated time series.

use crate::config::{SolarWindConfig, WindProfileKind, WindStep};

/// A solar-wind speed profile, ready to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub enum SolarWind {
    /// One speed, m/s.
    Constant(f64),
    /// Piecewise-constant steps (sorted by `from_s`).
    Steps(Vec<WindStep>),
    /// Samples interpolated linearly in time, held constant outside (sorted by `from_s`).
    Series(Vec<WindStep>),
}

impl SolarWind {
    /// The profile a config describes (its CSV already read).
    pub fn from_config(cfg: &SolarWindConfig) -> SolarWind {
        match cfg.profile {
            WindProfileKind::Constant => SolarWind::Constant(cfg.speed_m_s),
            WindProfileKind::Steps => SolarWind::Steps(cfg.steps.clone()),
            WindProfileKind::Csv => SolarWind::Series(cfg.csv_samples.clone()),
        }
    }

    /// Speed at simulated time `t_s`, m/s.
    pub fn speed_m_s(&self, t_s: f64) -> f64 {
        match self {
            SolarWind::Constant(u) => *u,
            SolarWind::Steps(steps) => {
                let after = steps.partition_point(|s| s.from_s <= t_s);
                steps[after.saturating_sub(1)].speed_m_s
            }
            SolarWind::Series(samples) => {
                let after = samples.partition_point(|s| s.from_s <= t_s);
                if after == 0 {
                    return samples[0].speed_m_s;
                }
                if after == samples.len() {
                    return samples[after - 1].speed_m_s;
                }
                let (a, b) = (samples[after - 1], samples[after]);
                let w = (t_s - a.from_s) / (b.from_s - a.from_s);
                a.speed_m_s + w * (b.speed_m_s - a.speed_m_s)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(from_s: f64, speed_m_s: f64) -> WindStep {
        WindStep { from_s, speed_m_s }
    }

    #[test]
    fn steps_hold_until_the_next_step() {
        let w = SolarWind::Steps(vec![step(0.0, 400e3), step(86400.0, 800e3)]);
        assert_eq!(w.speed_m_s(-1.0), 400e3);
        assert_eq!(w.speed_m_s(86399.9), 400e3);
        assert_eq!(w.speed_m_s(86400.0), 800e3);
        assert_eq!(w.speed_m_s(1e9), 800e3);
    }

    #[test]
    fn series_interpolates_linearly_and_holds_outside() {
        let w = SolarWind::Series(vec![step(10.0, 400e3), step(20.0, 600e3)]);
        assert_eq!(w.speed_m_s(0.0), 400e3);
        assert!((w.speed_m_s(12.5) - 450e3).abs() < 1e-9);
        assert_eq!(w.speed_m_s(30.0), 600e3);
    }
}
