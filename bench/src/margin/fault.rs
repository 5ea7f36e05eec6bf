//! What a margin search varies: one of the timing faults of docs/scenarios.md applied for the
//! whole run, or any numeric scenario key.

use std::fmt;
use std::str::FromStr;

/// A fault applied from t = 0 to the end of the run, at a magnitude.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultKind {
    /// `delay` on the command stream, ms.
    CommandDelay,
    /// `delay` on the estimate stream, ms.
    EstimateDelay,
    /// `delay` on the state stream, ms.
    StateDelay,
    /// `jitter` on the command stream: normal, mean 0, the magnitude its standard deviation, ms.
    Jitter,
    /// `drop` on the command stream: the magnitude the probability a command is lost.
    Drop,
    /// `slow-compute` of the controller: extra µs per tick.
    SlowCompute,
}

impl FaultKind {
    /// Every kind, in `--help` order.
    pub const ALL: [FaultKind; 6] = [
        FaultKind::CommandDelay,
        FaultKind::EstimateDelay,
        FaultKind::StateDelay,
        FaultKind::Jitter,
        FaultKind::Drop,
        FaultKind::SlowCompute,
    ];

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            FaultKind::CommandDelay => "command-delay",
            FaultKind::EstimateDelay => "estimate-delay",
            FaultKind::StateDelay => "state-delay",
            FaultKind::Jitter => "jitter",
            FaultKind::Drop => "drop",
            FaultKind::SlowCompute => "slow-compute",
        }
    }

    /// Unit of the magnitude.
    pub fn unit(self) -> &'static str {
        match self {
            FaultKind::Drop => "probability",
            FaultKind::SlowCompute => "µs",
            _ => "ms",
        }
    }

    /// The `[[event]]` (a TOML table) applying the fault at `magnitude` from t = 0 on.
    pub fn event(self, magnitude: f64) -> toml::Table {
        let mut t = toml::Table::new();
        let mut put = |k: &str, v: toml::Value| {
            t.insert(k.into(), v);
        };
        put("at-s", 0.0.into());
        let stream = |s: &str| toml::Value::String(s.into());
        match self {
            FaultKind::CommandDelay | FaultKind::EstimateDelay | FaultKind::StateDelay => {
                put("kind", stream("delay"));
                let name = match self {
                    FaultKind::CommandDelay => "command",
                    FaultKind::EstimateDelay => "estimate",
                    _ => "state",
                };
                put("stream", stream(name));
                put("delay-ms", magnitude.into());
            }
            FaultKind::Jitter => {
                put("kind", stream("jitter"));
                put("stream", stream("command"));
                put("distribution", stream("normal"));
                put("mean-ms", 0.0.into());
                put("std-ms", magnitude.into());
            }
            FaultKind::Drop => {
                put("kind", stream("drop"));
                put("stream", stream("command"));
                put("probability", magnitude.into());
            }
            FaultKind::SlowCompute => {
                put("kind", stream("slow-compute"));
                put("process", stream("controller"));
                put("extra-us", magnitude.into());
            }
        }
        t
    }

    /// The largest magnitude searched unless `--max` says otherwise.
    pub fn default_max(self, control_hz: f64) -> f64 {
        match self {
            FaultKind::CommandDelay | FaultKind::EstimateDelay | FaultKind::StateDelay => 10_000.0,
            FaultKind::Jitter => 5_000.0,
            FaultKind::Drop => 1.0,
            // A whole control period.
            FaultKind::SlowCompute => 1e6 / control_hz,
        }
    }

    /// The search step unless `--resolution` says otherwise: in lockstep a delay or jitter is
    /// realised in whole control ticks, so one tick (ms); a drop probability of 0.01; in
    /// realtime 1/64 of the maximum.
    pub fn default_resolution(self, lockstep: bool, control_hz: f64, max: f64) -> f64 {
        match self {
            FaultKind::Drop => 0.01,
            FaultKind::CommandDelay
            | FaultKind::EstimateDelay
            | FaultKind::StateDelay
            | FaultKind::Jitter
                if lockstep =>
            {
                1000.0 / control_hz
            }
            _ => max / 64.0,
        }
    }
}

impl fmt::Display for FaultKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for FaultKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        FaultKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                let names: Vec<_> = FaultKind::ALL.iter().map(|k| k.name()).collect();
                format!("unknown fault {s:?}: expected one of {}", names.join(", "))
            })
    }
}

/// What the search varies: a fault, or any numeric scenario key by its dotted path (as
/// `esail-bench sweep --set` takes it), set to the magnitude.
#[derive(Debug, Clone, PartialEq)]
pub enum FaultTarget {
    /// A fault for the whole run.
    Fault(FaultKind),
    /// A scenario key.
    Key(String),
}

impl FaultTarget {
    /// How the target is named in margin.json and the plots.
    pub fn label(&self) -> String {
        match self {
            FaultTarget::Fault(k) => k.name().to_string(),
            FaultTarget::Key(k) => k.clone(),
        }
    }
}

/// `magnitude` as a TOML value: an integer when it is whole and `integral` (the key or the
/// resolution is integral), a float otherwise.
pub fn toml_magnitude(magnitude: f64, integral: bool) -> toml::Value {
    if integral && magnitude.fract() == 0.0 && magnitude.abs() < 9e15 {
        toml::Value::Integer(magnitude as i64)
    } else {
        toml::Value::Float(magnitude)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_names_list_the_known() {
        for k in FaultKind::ALL {
            assert_eq!(k.name().parse::<FaultKind>(), Ok(k));
        }
        let e = "latency".parse::<FaultKind>().unwrap_err();
        assert!(
            e.contains("command-delay") && e.contains("slow-compute"),
            "{e}"
        );
    }

    #[test]
    fn lockstep_delays_step_by_one_control_tick() {
        let r = FaultKind::CommandDelay.default_resolution(true, 10.0, 10_000.0);
        assert_eq!(r, 100.0);
        let r = FaultKind::CommandDelay.default_resolution(false, 10.0, 6400.0);
        assert_eq!(r, 100.0);
        assert_eq!(FaultKind::Drop.default_resolution(true, 10.0, 1.0), 0.01);
    }

    #[test]
    fn the_event_carries_the_magnitude() {
        let e = FaultKind::EstimateDelay.event(300.0);
        assert_eq!(e["kind"].as_str(), Some("delay"));
        assert_eq!(e["stream"].as_str(), Some("estimate"));
        assert_eq!(e["delay-ms"].as_float(), Some(300.0));
        assert_eq!(
            FaultKind::Drop.event(0.25)["probability"].as_float(),
            Some(0.25)
        );
    }

    #[test]
    fn whole_magnitudes_of_integral_keys_are_integers() {
        assert_eq!(toml_magnitude(3.0, true), toml::Value::Integer(3));
        assert_eq!(toml_magnitude(3.0, false), toml::Value::Float(3.0));
        assert_eq!(toml_magnitude(2.5, true), toml::Value::Float(2.5));
    }
}
