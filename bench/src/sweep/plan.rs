//! The plan of a sweep: the points, each a value for every swept key, deterministic from the
//! arguments (`sweep-plan.json`), so one point can run alone and the results be collected
//! later.

use super::SweepError;
use super::keys::{parse_value, split_list};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// What `--set KEY=...` gives a key.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Values {
    /// `V1,V2,...`: a grid axis.
    List {
        /// The values in order.
        values: Vec<toml::Value>,
    },
    /// `uniform:A:B`: uniform in [A, B).
    Uniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// `normal:M:S`: Gaussian of mean M, standard deviation S.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        std: f64,
    },
    /// `choice:a,b,c`: one of the values, each equally likely.
    Choice {
        /// The choices.
        values: Vec<toml::Value>,
    },
}

/// One `--set`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Setting {
    /// The dotted key.
    pub key: String,
    /// Its values.
    pub values: Values,
}

impl Setting {
    /// Parse `KEY=V1,V2` / `KEY=uniform:A:B` / `KEY=normal:M:S` / `KEY=choice:a,b`.
    pub fn parse(arg: &str) -> Result<Setting, SweepError> {
        let bad = |why: String| SweepError::BadSet {
            arg: arg.to_string(),
            why,
        };
        let (key, rhs) = arg
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=VALUES".into()))?;
        let key = key.trim().to_string();
        super::keys::parse_key(&key)?;
        let num = |s: &str| {
            s.trim()
                .parse::<f64>()
                .map_err(|_| bad(format!("`{s}` is not a number")))
        };
        let values = if let Some(r) = rhs.strip_prefix("uniform:") {
            let (a, b) = r
                .split_once(':')
                .ok_or_else(|| bad("expected uniform:A:B".into()))?;
            let (low, high) = (num(a)?, num(b)?);
            if !(low.is_finite() && high.is_finite() && low <= high) {
                return Err(bad("uniform:A:B needs finite A <= B".into()));
            }
            Values::Uniform { low, high }
        } else if let Some(r) = rhs.strip_prefix("normal:") {
            let (m, s) = r
                .split_once(':')
                .ok_or_else(|| bad("expected normal:M:S".into()))?;
            let (mean, std) = (num(m)?, num(s)?);
            if !(mean.is_finite() && std.is_finite() && std >= 0.0) {
                return Err(bad("normal:M:S needs a finite M and S >= 0".into()));
            }
            Values::Normal { mean, std }
        } else if let Some(r) = rhs.strip_prefix("choice:") {
            Values::Choice {
                values: split_list(r).iter().map(|v| parse_value(v)).collect(),
            }
        } else {
            Values::List {
                values: split_list(rhs).iter().map(|v| parse_value(v)).collect(),
            }
        };
        if let Values::List { values } | Values::Choice { values } = &values
            && values
                .iter()
                .any(|v| matches!(v, toml::Value::String(s) if s.is_empty()))
        {
            return Err(bad("an empty value".into()));
        }
        Ok(Setting { key, values })
    }

    fn is_random(&self) -> bool {
        !matches!(self.values, Values::List { .. })
    }
}

/// One point: a value for each key of the plan, in the plan's key order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannedPoint {
    /// 0-based index (`--point K`, folder `point-KKKK`).
    pub index: usize,
    /// The values, one per key.
    pub values: Vec<toml::Value>,
}

/// `sweep-plan.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The base scenario, absolute.
    pub scenario: PathBuf,
    /// The settings as given.
    pub settings: Vec<Setting>,
    /// `--metric` keys reported per point.
    pub metrics: Vec<String>,
    /// `--samples` (Monte Carlo draws per grid point; 1 without random keys).
    pub samples: u32,
    /// `--seed`.
    pub seed: u64,
    /// The points.
    pub points: Vec<PlannedPoint>,
}

/// SplitMix64 (Steele, Lea, Flood 2014): a small generator whose output is fixed by its
/// definition, so a plan is reproducible across versions of any crate.
struct SplitMix(u64);

impl SplitMix {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Standard normal (Box–Muller).
    fn gauss(&mut self) -> f64 {
        let u1 = 1.0 - self.unit();
        let u2 = self.unit();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

impl Plan {
    /// The plan: the product of the grid keys' values (the first key varies slowest), each
    /// combination drawn `samples` times for the random keys from one generator seeded by
    /// `seed`, in point order.
    pub fn build(
        scenario: PathBuf,
        settings: Vec<Setting>,
        metrics: Vec<String>,
        samples: Option<u32>,
        seed: u64,
    ) -> Result<Plan, SweepError> {
        if settings.is_empty() {
            return Err(SweepError::NoSettings);
        }
        for (i, s) in settings.iter().enumerate() {
            if settings[..i].iter().any(|o| o.key == s.key) {
                return Err(SweepError::BadSet {
                    arg: s.key.clone(),
                    why: "the key is set twice".into(),
                });
            }
        }
        let random = settings.iter().any(Setting::is_random);
        if random && samples.is_none() {
            return Err(SweepError::BadSet {
                arg: settings
                    .iter()
                    .find(|s| s.is_random())
                    .map(|s| s.key.clone())
                    .unwrap_or_default(),
                why: "a distribution needs --samples K".into(),
            });
        }
        let samples = samples.unwrap_or(1);
        if samples == 0 {
            return Err(SweepError::BadSet {
                arg: "--samples".into(),
                why: "at least 1".into(),
            });
        }
        let axes: Vec<&[toml::Value]> = settings
            .iter()
            .filter_map(|s| match &s.values {
                Values::List { values } => Some(values.as_slice()),
                _ => None,
            })
            .collect();
        let combos: usize = axes.iter().map(|a| a.len()).product();
        let mut rng = SplitMix(seed);
        let mut points = Vec::with_capacity(combos * samples as usize);
        for c in 0..combos {
            // Mixed radix, the first axis slowest.
            let mut digits = vec![0; axes.len()];
            let mut rest = c;
            for (d, axis) in digits.iter_mut().zip(&axes).rev() {
                *d = rest % axis.len();
                rest /= axis.len();
            }
            for _ in 0..samples {
                let mut grid = digits.iter().zip(&axes).map(|(d, a)| a[*d].clone());
                let values = settings
                    .iter()
                    .map(|s| match &s.values {
                        Values::List { .. } => grid.next().expect("one per axis"),
                        Values::Uniform { low, high } => {
                            toml::Value::Float(low + (high - low) * rng.unit())
                        }
                        Values::Normal { mean, std } => {
                            toml::Value::Float(mean + std * rng.gauss())
                        }
                        Values::Choice { values } => {
                            let i = (rng.unit() * values.len() as f64) as usize;
                            values[i.min(values.len() - 1)].clone()
                        }
                    })
                    .collect();
                points.push(PlannedPoint {
                    index: points.len(),
                    values,
                });
            }
        }
        Ok(Plan {
            scenario,
            settings,
            metrics,
            samples,
            seed,
            points,
        })
    }

    /// The swept keys in order.
    pub fn keys(&self) -> Vec<&str> {
        self.settings.iter().map(|s| s.key.as_str()).collect()
    }

    /// The folder name of point `index`.
    pub fn folder(index: usize) -> String {
        format!("point-{index:04}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(args: &[&str], samples: Option<u32>, seed: u64) -> Plan {
        let settings = args.iter().map(|a| Setting::parse(a).unwrap()).collect();
        Plan::build("s.toml".into(), settings, vec![], samples, seed).unwrap()
    }

    #[test]
    fn a_grid_is_the_product_first_key_slowest() {
        let p = plan(&["a=1,2", "b=x,y,z"], None, 0);
        assert_eq!(p.points.len(), 6);
        assert_eq!(p.points[1].values[0], toml::Value::Integer(1));
        assert_eq!(p.points[1].values[1], toml::Value::String("y".into()));
        assert_eq!(p.points[3].values[0], toml::Value::Integer(2));
    }

    #[test]
    fn monte_carlo_is_reproducible_and_within_bounds() {
        let args = ["a=uniform:1:2", "b=normal:0:1", "c=choice:p,q", "d=7,8"];
        let p1 = plan(&args, Some(50), 42);
        assert_eq!(p1, plan(&args, Some(50), 42));
        assert_ne!(p1, plan(&args, Some(50), 43));
        assert_eq!(p1.points.len(), 100);
        for pt in &p1.points {
            let a = pt.values[0].as_float().unwrap();
            assert!((1.0..2.0).contains(&a));
        }
        let json = serde_json::to_string(&p1).unwrap();
        assert_eq!(serde_json::from_str::<Plan>(&json).unwrap(), p1);
    }

    #[test]
    fn distributions_need_samples() {
        let s = vec![Setting::parse("a=uniform:1:2").unwrap()];
        assert!(Plan::build("s".into(), s, vec![], None, 0).is_err());
        assert!(Setting::parse("a=uniform:2:1").is_err());
        assert!(Setting::parse("novalue").is_err());
    }
}
