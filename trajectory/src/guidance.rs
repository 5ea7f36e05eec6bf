//! The guidance table: a designed trajectory read back from its CSV text (the format of
//! [`crate::design::Design::to_csv`]), split into arcs of constant τ and interpolated in time.
//! The open-loop check flies it; a controller follows its α(t), δ(t), τ(t) (esail-controllers'
//! `LawResponder::with_guidance`) and the bench measures the sail's distance from its position
//! at the same time ([`Guidance::state_at`]).

use crate::design::{CSV_HEADER, Sample};
use esail_geometry::math::DVec3;

/// A bad guidance file: the line and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GuidanceError {
    /// The header is not [`CSV_HEADER`].
    #[error("line 1: the header must be `{CSV_HEADER}`")]
    Header,
    /// A row that does not parse or breaks the rules.
    #[error("line {line}: {message}")]
    Row {
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// Fewer than two rows.
    #[error("the table has fewer than two rows")]
    TooShort,
}

/// The commanded attitude and propulsion at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Signed in-plane sail angle, rad (positive prograde: clock angle +90°).
    pub signed_alpha_rad: f64,
    /// τ: propulsion on.
    pub on: bool,
}

/// Arcs of constant τ, each a run of samples in time order.
#[derive(Debug, Clone, PartialEq)]
pub struct Guidance {
    arcs: Vec<Vec<Sample>>,
    /// Every sample in time order (the arcs joined): the orbit is continuous across a switch.
    samples: Vec<Sample>,
}

impl Guidance {
    /// Parse the CSV text of a trajectory. Times must not decrease; a switch of τ repeats the
    /// time; α in [0, 90) deg, δ ±90 deg, τ 0 or 1.
    pub fn from_csv(text: &str) -> Result<Self, GuidanceError> {
        let mut lines = text.lines();
        if lines.next().map(str::trim) != Some(CSV_HEADER) {
            return Err(GuidanceError::Header);
        }
        let mut arcs: Vec<Vec<Sample>> = Vec::new();
        let mut last_t = f64::NEG_INFINITY;
        for (i, line) in lines.enumerate() {
            let line_no = i + 2;
            if line.trim().is_empty() {
                continue;
            }
            let row_err = |message: String| GuidanceError::Row {
                line: line_no,
                message,
            };
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != 12 {
                return Err(row_err(format!("{} fields, expected 12", fields.len())));
            }
            let mut v = [0.0; 12];
            for (k, f) in fields.iter().enumerate() {
                v[k] = f
                    .trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        row_err(format!("field {} `{f}` is not a finite number", k + 1))
                    })?;
            }
            let tau = match v[11] {
                0.0 => 0,
                1.0 => 1,
                x => return Err(row_err(format!("tau must be 0 or 1 (got {x})"))),
            };
            if v[0] < last_t {
                return Err(row_err(format!(
                    "time {} s goes back from {last_t} s",
                    v[0]
                )));
            }
            if !(0.0..90.0).contains(&v[9]) {
                return Err(row_err(format!(
                    "alpha_deg must be in [0, 90) (got {})",
                    v[9]
                )));
            }
            if v[10].abs() != 90.0 {
                return Err(row_err(format!(
                    "delta_deg must be 90 or -90 (got {})",
                    v[10]
                )));
            }
            last_t = v[0];
            let sample = Sample {
                t_s: v[0],
                position_m: [v[2], v[3], v[4]],
                velocity_m_s: [v[5], v[6], v[7]],
                alpha_deg: v[9],
                delta_deg: v[10],
                tau,
            };
            match arcs.last_mut() {
                Some(arc) if arc[0].tau == tau => arc.push(sample),
                _ => arcs.push(vec![sample]),
            }
        }
        if arcs.iter().map(Vec::len).sum::<usize>() < 2 {
            return Err(GuidanceError::TooShort);
        }
        let samples = arcs.iter().flatten().copied().collect();
        Ok(Self { arcs, samples })
    }

    /// Start and end time of each arc, s, with its τ.
    pub fn arcs(&self) -> Vec<(f64, f64, bool)> {
        self.arcs
            .iter()
            .map(|a| (a[0].t_s, a[a.len() - 1].t_s, a[0].tau == 1))
            .collect()
    }

    /// The first sample (departure).
    pub fn first(&self) -> &Sample {
        &self.arcs[0][0]
    }

    /// Time of the last sample, s.
    pub fn end_s(&self) -> f64 {
        let last = &self.arcs[self.arcs.len() - 1];
        last[last.len() - 1].t_s
    }

    /// The command at `t_s` on arc `arc` (index into [`Self::arcs`]): α by cubic Lagrange
    /// interpolation through the four samples of that arc around `t_s` (fewer near a short
    /// arc's ends), clamped to the arc's time span.
    pub fn command_on_arc(&self, arc: usize, t_s: f64) -> Command {
        let a = &self.arcs[arc.min(self.arcs.len() - 1)];
        let t = t_s.clamp(a[0].t_s, a[a.len() - 1].t_s);
        let k = a
            .partition_point(|s| s.t_s <= t)
            .clamp(1, a.len().max(2) - 1);
        let lo = k.saturating_sub(2);
        let hi = (lo + 4).min(a.len());
        let lo = hi.saturating_sub(4);
        let pts = &a[lo..hi];
        let mut alpha = 0.0;
        for (i, pi) in pts.iter().enumerate() {
            let mut w = 1.0;
            for (j, pj) in pts.iter().enumerate() {
                if i != j {
                    let d = pi.t_s - pj.t_s;
                    // Repeated times (a switch row) carry no extra information.
                    if d == 0.0 {
                        w = f64::NAN;
                        break;
                    }
                    w *= (t - pj.t_s) / d;
                }
            }
            if w.is_nan() {
                return self.linear(a, t);
            }
            alpha += w * pi.signed_alpha_deg();
        }
        Command {
            signed_alpha_rad: alpha.to_radians(),
            on: a[0].tau == 1,
        }
    }

    fn linear(&self, a: &[Sample], t: f64) -> Command {
        let k = a.partition_point(|s| s.t_s <= t).clamp(1, a.len() - 1);
        let (p, q) = (&a[k - 1], &a[k]);
        let w = if q.t_s > p.t_s {
            (t - p.t_s) / (q.t_s - p.t_s)
        } else {
            0.0
        };
        Command {
            signed_alpha_rad: (p.signed_alpha_deg()
                + w * (q.signed_alpha_deg() - p.signed_alpha_deg()))
            .to_radians(),
            on: a[0].tau == 1,
        }
    }

    /// The command at `t_s` (the later arc at a switch time), for a controller.
    pub fn command(&self, t_s: f64) -> Command {
        let arc = self.arcs.iter().rposition(|a| a[0].t_s <= t_s).unwrap_or(0);
        self.command_on_arc(arc, t_s)
    }

    /// Position (heliocentric, m) and velocity (m/s) of the designed trajectory at `t_s`
    /// (clamped to the table's span): cubic Hermite interpolation between the two samples
    /// around `t_s` from their positions and velocities (the orbit is smooth between samples;
    /// a switch of τ sits on a sample). Error on the shipped 2000-row tables: below 1 m.
    pub fn state_at(&self, t_s: f64) -> (DVec3, DVec3) {
        let t = t_s.clamp(self.first().t_s, self.end_s());
        let samples = &self.samples;
        let k = samples
            .partition_point(|s| s.t_s <= t)
            .clamp(1, samples.len() - 1);
        let (a, b) = (&samples[k - 1], &samples[k]);
        let h = b.t_s - a.t_s;
        let (p0, v0) = (
            DVec3::from_array(a.position_m),
            DVec3::from_array(a.velocity_m_s),
        );
        let (p1, v1) = (
            DVec3::from_array(b.position_m),
            DVec3::from_array(b.velocity_m_s),
        );
        if h <= 0.0 {
            return (p1, v1);
        }
        let s = (t - a.t_s) / h;
        let (s2, s3) = (s * s, s * s * s);
        let position = p0 * (2.0 * s3 - 3.0 * s2 + 1.0)
            + v0 * (h * (s3 - 2.0 * s2 + s))
            + p1 * (3.0 * s2 - 2.0 * s3)
            + v1 * (h * (s3 - s2));
        let velocity = (p0 - p1) * ((6.0 * s2 - 6.0 * s) / h)
            + v0 * (3.0 * s2 - 4.0 * s + 1.0)
            + v1 * (3.0 * s2 - 2.0 * s);
        (position, velocity)
    }
}
