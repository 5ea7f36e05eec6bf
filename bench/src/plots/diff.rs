//! Overlay plots of two runs (`esail-bench diff`): each key signal of
//! [`crate::diff::SIGNALS`] of run A and run B against simulated time, from their records.
//! A per-tether signal is drawn as its mean over the tethers (the diff's table names the
//! tether whose difference is largest); a long record is thinned to at most
//! [`MAX_POINTS`] points per line, every k-th control tick.

use super::{PlotError, line_plot};
use crate::diff::{SIGNALS, Signal};
use crate::replay::RunRecord;

/// Most points drawn per line.
pub const MAX_POINTS: usize = 2000;

fn line(signal: &Signal, record: &RunRecord) -> (Vec<(f64, f64)>, bool) {
    let samples = signal.samples(record);
    let stride = samples.len().div_ceil(MAX_POINTS).max(1);
    let per_tether = samples.values().any(|s| s.values.len() > 1);
    let points = samples
        .values()
        .step_by(stride)
        .map(|s| (s.t_s, s.values.iter().sum::<f64>() / s.values.len() as f64))
        .collect();
    (points, per_tether)
}

/// The overlay plots of runs `a` and `b` (legend labels `label_a`, `label_b`):
/// `(file name, SVG)`, one per key signal either record has.
pub fn overlay_plots(
    a: &RunRecord,
    b: &RunRecord,
    label_a: &str,
    label_b: &str,
) -> Result<Vec<(&'static str, String)>, PlotError> {
    let mut out = Vec::new();
    for signal in &SIGNALS {
        let ((pa, tether_a), (pb, tether_b)) = (line(signal, a), line(signal, b));
        if pa.is_empty() && pb.is_empty() {
            continue;
        }
        let what = if tether_a || tether_b {
            format!("{}, mean over the tethers", signal.name)
        } else {
            signal.name.to_string()
        };
        let svg = line_plot(
            signal.plot,
            &format!("{what}: A against B"),
            "simulated time, s",
            signal.unit,
            &[(format!("A {label_a}"), pa), (format!("B {label_b}"), pb)],
            false,
        )?;
        out.push((signal.plot, svg));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn both_runs_are_drawn_with_their_labels() {
        let mut a = RunRecord::default();
        let states = (0..10)
            .map(|i| {
                json!({"seq": i, "t_s": i as f64, "sail_angle_deg": 30.0 + i as f64,
                       "tension_main_root_n": [0.3, 0.4]})
            })
            .collect();
        a.messages.insert("/state".into(), states);
        let plots = overlay_plots(&a, &a, "run", "replay").unwrap();
        let names: Vec<_> = plots.iter().map(|p| p.0).collect();
        assert_eq!(names, ["sail_angle.svg", "tensions.svg"]);
        let svg = &plots[1].1;
        assert!(svg.contains("mean over the tethers") && svg.contains("B replay"));
        assert_eq!(svg.matches("<polyline").count(), 2, "two lines");
    }
}
