//! Seeded random draws for the fault decisions: a counter-based generator (the draw for sample
//! `seq` of a stream is a hash of the seed, the stream, the fault window, the sample and the
//! draw number, so it depends on nothing else: not on wall time, other streams or the order
//! in which samples arrive) and the delay distributions the scenarios name.

/// SplitMix64's finaliser: a bijective 64-bit mix with full avalanche.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Where a draw belongs: the scenario seed, a tag of the stream or process, the fault window
/// (its place among the windows of that stream), the sample and the draw number within it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DrawKey {
    /// The scenario's `seed`.
    pub seed: u64,
    /// The stream (0 state, 1 estimate, 2 command) or 16 + the process kind for slow-compute.
    pub tag: u64,
    /// The window's index among those of its tag.
    pub window: u64,
    /// The sample's sequence number on its stream (or the input's, for slow-compute).
    pub seq: u64,
}

impl DrawKey {
    /// A uniform draw in [0, 1) (53 bits), the `draw`-th for this key.
    pub fn unit(&self, draw: u64) -> f64 {
        let mut h = mix(self.seed ^ 0x9e37_79b9_7f4a_7c15);
        for part in [self.tag, self.window, self.seq, draw] {
            h = mix(h ^ part.wrapping_mul(0x9e37_79b9_7f4a_7c15));
        }
        (h >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// A distribution of an extra delay or compute time (the unit is the caller's: ms on a
/// stream, µs for slow-compute). Every draw is at least 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Distribution {
    /// Always `value`.
    Constant {
        /// The value.
        value: f64,
    },
    /// Uniform in [min, max].
    Uniform {
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// Normal with `mean` and `std`, truncated at 0 (a negative draw is 0).
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        std: f64,
    },
    /// Exponential with `mean`.
    Exponential {
        /// Mean.
        mean: f64,
    },
    /// A measured profile given by its percentiles (a report.json histogram): the inverse
    /// distribution function through (0.5, p50), (0.9, p90), (0.99, p99), (0.999, p999),
    /// linear between them, p50 below the median (the report holds no shape there) and p999
    /// above the 99.9th percentile.
    Empirical {
        /// Percentiles 50, 90, 99 and 99.9, non-decreasing.
        percentiles: [f64; 4],
    },
}

/// The cumulative probabilities of [`Distribution::Empirical`]'s percentiles.
pub const EMPIRICAL_PROBABILITIES: [f64; 4] = [0.5, 0.9, 0.99, 0.999];

impl Distribution {
    /// A draw from uniform draws `u1`, `u2` in [0, 1).
    pub fn sample(&self, u1: f64, u2: f64) -> f64 {
        let x = match *self {
            Distribution::Constant { value } => value,
            Distribution::Uniform { min, max } => min + (max - min) * u1,
            Distribution::Normal { mean, std } => {
                // Box–Muller: 1 − u1 is in (0, 1], so the logarithm is finite.
                let radius = (-2.0 * (1.0 - u1).ln()).sqrt();
                mean + std * radius * (std::f64::consts::TAU * u2).cos()
            }
            Distribution::Exponential { mean } => -mean * (1.0 - u1).ln(),
            Distribution::Empirical { percentiles } => empirical(&percentiles, u1),
        };
        x.max(0.0)
    }

    /// The parameters on the wire (see [`crate::ControlKind::StreamFault`]) and the code of
    /// the distribution.
    pub fn to_wire(&self) -> (u32, [f64; 4]) {
        match *self {
            Distribution::Constant { value } => (0, [value, 0.0, 0.0, 0.0]),
            Distribution::Uniform { min, max } => (1, [min, max, 0.0, 0.0]),
            Distribution::Normal { mean, std } => (2, [mean, std, 0.0, 0.0]),
            Distribution::Exponential { mean } => (3, [mean, 0.0, 0.0, 0.0]),
            Distribution::Empirical { percentiles } => (4, percentiles),
        }
    }

    /// The distribution of wire code `code` with parameters `p`.
    pub fn from_wire(code: u32, p: [f64; 4]) -> Option<Distribution> {
        Some(match code {
            0 => Distribution::Constant { value: p[0] },
            1 => Distribution::Uniform {
                min: p[0],
                max: p[1],
            },
            2 => Distribution::Normal {
                mean: p[0],
                std: p[1],
            },
            3 => Distribution::Exponential { mean: p[0] },
            4 => Distribution::Empirical { percentiles: p },
            _ => return None,
        })
    }
}

fn empirical(percentiles: &[f64; 4], u: f64) -> f64 {
    let p = EMPIRICAL_PROBABILITIES;
    if u <= p[0] {
        return percentiles[0];
    }
    for i in 1..p.len() {
        if u <= p[i] {
            let f = (u - p[i - 1]) / (p[i] - p[i - 1]);
            return percentiles[i - 1] + f * (percentiles[i] - percentiles[i - 1]);
        }
    }
    percentiles[3]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn draws(d: Distribution, n: u64) -> Vec<f64> {
        (0..n)
            .map(|seq| {
                let key = DrawKey {
                    seed: 42,
                    tag: 2,
                    window: 0,
                    seq,
                };
                d.sample(key.unit(0), key.unit(1))
            })
            .collect()
    }

    fn mean_std(x: &[f64]) -> (f64, f64) {
        let n = x.len() as f64;
        let mean = x.iter().sum::<f64>() / n;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
        (mean, var.sqrt())
    }

    const N: u64 = 200_000;

    #[test]
    fn unit_draws_are_uniform_and_depend_on_every_part_of_the_key() {
        let key = DrawKey {
            seed: 1,
            tag: 0,
            window: 0,
            seq: 0,
        };
        let u: Vec<f64> = (0..N).map(|seq| DrawKey { seq, ..key }.unit(0)).collect();
        let (mean, std) = mean_std(&u);
        // Uniform [0, 1): mean 1/2, std 1/√12; the standard error of the mean is 0.29/√N.
        assert!(
            (mean - 0.5).abs() < 5.0 * 0.2887 / (N as f64).sqrt(),
            "{mean}"
        );
        assert!((std - 0.2887).abs() < 0.002, "{std}");
        assert!(u.iter().all(|x| (0.0..1.0).contains(x)));
        let base = key.unit(0);
        for other in [
            DrawKey { seed: 2, ..key },
            DrawKey { tag: 1, ..key },
            DrawKey { window: 1, ..key },
            DrawKey { seq: 1, ..key },
        ] {
            assert_ne!(other.unit(0), base);
        }
        assert_ne!(key.unit(1), base);
        assert_eq!(key.unit(0), base, "the same key draws the same value");
    }

    #[test]
    fn uniform_has_its_mean_and_bounds() {
        let x = draws(Distribution::Uniform { min: 2.0, max: 6.0 }, N);
        let (mean, std) = mean_std(&x);
        assert!(
            (mean - 4.0).abs() < 5.0 * 1.155 / (N as f64).sqrt(),
            "{mean}"
        );
        assert!((std - 4.0 / 12f64.sqrt()).abs() < 0.01, "{std}");
        assert!(x.iter().all(|v| (2.0..=6.0).contains(v)));
    }

    #[test]
    fn normal_has_its_mean_and_std_and_is_truncated_at_zero() {
        let x = draws(
            Distribution::Normal {
                mean: 50.0,
                std: 5.0,
            },
            N,
        );
        let (mean, std) = mean_std(&x);
        assert!(
            (mean - 50.0).abs() < 5.0 * 5.0 / (N as f64).sqrt(),
            "{mean}"
        );
        assert!((std - 5.0).abs() < 0.05, "{std}");
        // Mean 0: half the draws are negative and truncated to 0.
        let x = draws(
            Distribution::Normal {
                mean: 0.0,
                std: 1.0,
            },
            N,
        );
        let zeros = x.iter().filter(|v| **v == 0.0).count() as f64 / N as f64;
        assert!((zeros - 0.5).abs() < 0.01, "{zeros}");
        assert!(x.iter().all(|v| *v >= 0.0));
    }

    #[test]
    fn exponential_has_its_mean_and_std() {
        let x = draws(Distribution::Exponential { mean: 20.0 }, N);
        let (mean, std) = mean_std(&x);
        assert!(
            (mean - 20.0).abs() < 5.0 * 20.0 / (N as f64).sqrt(),
            "{mean}"
        );
        assert!((std - 20.0).abs() < 0.3, "{std}");
    }

    #[test]
    fn empirical_reproduces_the_percentiles_it_was_given() {
        let percentiles = [100.0, 200.0, 1000.0, 5000.0];
        let mut x = draws(Distribution::Empirical { percentiles }, N);
        x.sort_by(f64::total_cmp);
        let at = |q: f64| x[((q * N as f64) as usize).min(x.len() - 1)];
        // Below the median every draw is p50; above, the percentiles come back within the
        // sampling error of the quantile.
        assert_eq!(at(0.25), 100.0);
        assert!((at(0.9) - 200.0).abs() < 5.0, "{}", at(0.9));
        assert!((at(0.99) - 1000.0).abs() < 30.0, "{}", at(0.99));
        assert!((at(0.7) - 150.0).abs() < 3.0, "{}", at(0.7));
        assert_eq!(*x.last().unwrap(), 5000.0);
    }

    #[test]
    fn wire_form_round_trips() {
        for d in [
            Distribution::Constant { value: 3.0 },
            Distribution::Uniform { min: 1.0, max: 2.0 },
            Distribution::Normal {
                mean: 1.0,
                std: 2.0,
            },
            Distribution::Exponential { mean: 4.0 },
            Distribution::Empirical {
                percentiles: [1.0, 2.0, 3.0, 4.0],
            },
        ] {
            let (code, p) = d.to_wire();
            assert_eq!(Distribution::from_wire(code, p), Some(d));
        }
        assert_eq!(Distribution::from_wire(9, [0.0; 4]), None);
    }
}
