//! SVG plots of a run, rendered to strings with plotters' SVG backend (text is written as SVG
//! `<text>` with a generic font family: no font files or fontconfig are needed).
//!
//! ```
//! use esail_bench::plots::{History, render_all};
//! use esail_bench::metrics::timing::TimingMetrics;
//! let plots = render_all(&History::new(), &TimingMetrics::new(None), None, None).unwrap();
//! assert!(plots.iter().all(|(_, svg)| svg.starts_with("<svg")));
//! ```

pub mod deployment;
mod history;
pub mod sweep;
pub mod trajectory;

pub use history::{History, HistoryPoint};

use crate::metrics::histogram::LatencyHistogram;
use crate::metrics::timing::TimingMetrics;
use plotters::prelude::*;

/// A plot that could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("plot {plot}: {message}")]
pub struct PlotError {
    /// The plot's file name.
    pub plot: &'static str,
    /// The backend's message.
    pub message: String,
}

const SIZE: (u32, u32) = (960, 540);

fn err<E: std::fmt::Display>(plot: &'static str) -> impl Fn(E) -> PlotError {
    move |e| PlotError {
        plot,
        message: e.to_string(),
    }
}

/// A named line series: `(label, points)`.
type Series = (String, Vec<(f64, f64)>);

fn bounds(series: &[Series], log_y: bool) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    for (_, pts) in series {
        for &(px, py) in pts {
            if !(px.is_finite() && py.is_finite()) || (log_y && py <= 0.0) {
                continue;
            }
            x = (x.0.min(px), x.1.max(px));
            y = (y.0.min(py), y.1.max(py));
        }
    }
    if !x.0.is_finite() {
        return ((0.0, 1.0), if log_y { (1.0, 10.0) } else { (0.0, 1.0) });
    }
    if x.1 <= x.0 {
        x.1 = x.0 + 1.0;
    }
    if log_y {
        y = (y.0 / 1.5, y.1 * 1.5);
    } else {
        let pad = ((y.1 - y.0) * 0.05).max(1e-9 * y.1.abs().max(1.0));
        y = (y.0 - pad, y.1 + pad);
    }
    (x, y)
}

/// A y tick label with enough digits to tell ticks `span` apart (plotters' default prints
/// 0.004 for every tick of a spin rate that moves by 1e-5 rad/s).
fn tick_label(v: f64, span: f64) -> String {
    let step = span.abs() / 10.0;
    if v != 0.0 && (v.abs() >= 1e5 || v.abs() < 1e-3 && step < 1e-4) {
        let digits = ((v.abs() / step.max(f64::MIN_POSITIVE))
            .log10()
            .ceil()
            .max(1.0) as usize)
            .min(10);
        return format!("{v:.digits$e}");
    }
    let decimals = if step > 0.0 {
        (-step.log10().floor()).max(0.0) as usize
    } else {
        0
    };
    format!("{v:.decimals$}", decimals = decimals.min(12))
}

/// Lines against a linear x axis and a linear (or logarithmic) y axis.
fn line_plot(
    plot: &'static str,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[Series],
    log_y: bool,
) -> Result<String, PlotError> {
    let mut svg = String::new();
    {
        let e = err(plot);
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(&e)?;
        let ((x0, x1), (y0, y1)) = bounds(series, log_y);
        let mut builder = ChartBuilder::on(&root);
        builder
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70);
        macro_rules! draw {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc(x_desc)
                    .y_desc(y_desc)
                    .y_label_formatter(&|v| tick_label(*v, y1 - y0))
                    .draw()
                    .map_err(&e)?;
                for (i, (label, pts)) in series.iter().enumerate() {
                    let color = Palette99::pick(i).to_rgba();
                    let pts = pts
                        .iter()
                        .copied()
                        .filter(|p| p.0.is_finite() && p.1.is_finite() && (!log_y || p.1 > 0.0));
                    chart
                        .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                        .map_err(&e)?
                        .label(label.as_str())
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                        });
                }
                if series.len() > 1 && series.len() <= 16 {
                    chart
                        .configure_series_labels()
                        .background_style(WHITE.mix(0.8))
                        .border_style(BLACK)
                        .draw()
                        .map_err(&e)?;
                }
            }};
        }
        if log_y {
            draw!(
                builder
                    .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
                    .map_err(&e)?
            );
        } else {
            draw!(builder.build_cartesian_2d(x0..x1, y0..y1).map_err(&e)?);
        }
        root.present().map_err(&e)?;
    }
    Ok(svg)
}

/// Tick lateness of the run against the calibration floor: share of ticks per log₂ bucket.
pub fn lateness_histogram(
    run: &LatencyHistogram,
    floor: Option<&LatencyHistogram>,
) -> Result<String, PlotError> {
    let share = |h: &LatencyHistogram| -> Vec<(f64, f64)> {
        let total = h.len().max(1) as f64;
        h.log_buckets()
            .into_iter()
            .map(|(edge_us, count)| (edge_us.max(1e-3).log10(), count as f64 / total))
            .collect()
    };
    let mut series = vec![("run".to_string(), share(run))];
    if let Some(f) = floor {
        series.push(("floor (timer loop, no work)".to_string(), share(f)));
    }
    line_plot(
        "lateness_histogram.svg",
        "Tick lateness: run against the machine's floor",
        "log10(lateness bucket upper edge, µs)",
        "share of ticks",
        &series,
        false,
    )
}

/// Latency percentile curves: loop latency of the run and of the floor, and each hop.
pub fn latency_distribution(
    run: &TimingMetrics,
    floor: Option<&TimingMetrics>,
) -> Result<String, PlotError> {
    let nines = |h: &LatencyHistogram| -> Vec<(f64, f64)> {
        (0..=60)
            .filter_map(|i| {
                let x = i as f64 * 0.05;
                let q = 1.0 - 10f64.powf(-x);
                h.quantile_us(q).map(|v| (x, v))
            })
            .collect()
    };
    let mut series: Vec<Series> = Vec::new();
    for (name, h) in run.histograms().into_iter().skip(2) {
        series.push((name.trim_end_matches("_us").to_string(), nines(h)));
    }
    if let Some(f) = floor {
        series.push(("floor loop_latency".to_string(), nines(&f.loop_latency)));
    }
    series.retain(|(_, p)| !p.is_empty());
    line_plot(
        "latency_distribution.svg",
        "Loop latency and hops by percentile",
        "nines (0 = p0, 1 = p90, 2 = p99, 3 = p99.9)",
        "latency, µs",
        &series,
        true,
    )
}

fn per_tether(h: &History, pick: fn(&HistoryPoint) -> &Vec<f64>, label: &str) -> Vec<Series> {
    let n = h.points.first().map_or(0, |p| pick(p).len());
    (0..n)
        .map(|i| {
            let pts = h.points.iter().map(|p| (p.t_s, pick(p)[i])).collect();
            (format!("{label} {}", i + 1), pts)
        })
        .collect()
}

/// Every plot of a run: `(file name, SVG)`.
pub fn render_all(
    history: &History,
    timing: &TimingMetrics,
    floor_timing: Option<&TimingMetrics>,
    floor_timer: Option<&LatencyHistogram>,
) -> Result<Vec<(&'static str, String)>, PlotError> {
    let series = |f: fn(&HistoryPoint) -> f64| -> Vec<(f64, f64)> {
        history.points.iter().map(|p| (p.t_s, f(p))).collect()
    };
    let floor_lateness = floor_timer.or(floor_timing.map(|f| &f.tick_lateness));
    let mut out = vec![
        (
            "lateness_histogram.svg",
            lateness_histogram(&timing.tick_lateness, floor_lateness)?,
        ),
        (
            "latency_distribution.svg",
            latency_distribution(timing, floor_timing)?,
        ),
    ];
    let t = "simulated time, s";
    out.push((
        "sail_angle.svg",
        line_plot(
            "sail_angle.svg",
            "Sail angle α",
            t,
            "degrees",
            &[
                ("true".into(), series(|p| p.sail_angle_deg)),
                ("setpoint".into(), series(|p| p.sail_setpoint_deg)),
            ],
            false,
        )?,
    ));
    out.push((
        "clock_angle.svg",
        line_plot(
            "clock_angle.svg",
            "Clock angle δ",
            t,
            "degrees",
            &[
                ("true".into(), series(|p| p.clock_angle_deg)),
                ("setpoint".into(), series(|p| p.clock_setpoint_deg)),
            ],
            false,
        )?,
    ));
    let has_hub = history.points.iter().any(|p| p.hub.is_some());
    let mut spin_series = vec![
        ("true".into(), series(|p| p.spin_rate_rad_s)),
        ("setpoint".into(), series(|p| p.spin_setpoint_rad_s)),
    ];
    if has_hub {
        let hub = history
            .points
            .iter()
            .filter_map(|p| p.hub.map(|h| (p.t_s, h.0)))
            .collect();
        spin_series.push(("hub".into(), hub));
    }
    out.push((
        "spin_rate.svg",
        line_plot(
            "spin_rate.svg",
            "Spin rate Ω",
            t,
            "rad/s",
            &spin_series,
            false,
        )?,
    ));
    if has_hub {
        let nutation = history
            .points
            .iter()
            .filter_map(|p| p.hub.map(|h| (p.t_s, h.1)))
            .collect();
        out.push((
            "hub_nutation.svg",
            line_plot(
                "hub_nutation.svg",
                "Nutation of the rigid hub (hub axis against the spin axis)",
                t,
                "degrees",
                &[("nutation".into(), nutation)],
                false,
            )?,
        ));
    }
    out.push((
        "coning.svg",
        line_plot(
            "coning.svg",
            "Coning angle of each main tether",
            t,
            "degrees",
            &per_tether(history, |p| &p.coning_deg, "tether"),
            false,
        )?,
    ));
    out.push((
        "tensions.svg",
        line_plot(
            "tensions.svg",
            "Root tension of each main tether",
            t,
            "N",
            &per_tether(history, |p| &p.tension_main_n, "tether"),
            false,
        )?,
    ));
    out.push((
        "voltages.svg",
        line_plot(
            "voltages.svg",
            "Applied tether voltages",
            t,
            "kV",
            &per_tether(history, |p| &p.voltage_kv, "tether"),
            false,
        )?,
    ));
    out.push((
        "thrust.svg",
        line_plot(
            "thrust.svg",
            "Applied remote-unit thrust",
            t,
            "mN",
            &per_tether(history, |p| &p.thrust_mn, "unit"),
            false,
        )?,
    ));
    out.extend(deployment::render(history)?);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::truth::{Truth, synthetic_state};
    use crate::scenario::SetpointDeg;
    use glam::DVec3;

    #[test]
    fn plots_carry_their_data_and_labels() {
        let mut h = History::new();
        let sp = SetpointDeg {
            sail_angle_deg: 10.0,
            clock_angle_deg: 90.0,
            spin_rate_rad_s: 0.004,
        };
        for k in 0..50 {
            let a = (30.0 - k as f64 * 0.4f64).to_radians();
            let mut s = synthetic_state(
                12,
                1e4,
                DVec3::new(a.cos(), a.sin(), 0.0),
                0.004,
                0.3,
                DVec3::new(1.5e11, 0.0, 0.0),
            );
            s.header.sim_time_s = k as f64;
            s.tension_main_root_n[..12].fill(0.36);
            h.offer(&s, &Truth::of(&s), &sp);
        }
        let mut timing = TimingMetrics::new(Some(10_000_000));
        for ns in [20_000u64, 30_000, 45_000, 2_000_000] {
            timing.tick_lateness.record_ns(ns);
            timing.loop_latency.record_ns(ns);
        }
        let mut floor = LatencyHistogram::new();
        floor.record_ns(15_000);
        let plots = render_all(&h, &timing, None, Some(&floor)).unwrap();
        let names: Vec<_> = plots.iter().map(|p| p.0).collect();
        for want in [
            "lateness_histogram.svg",
            "latency_distribution.svg",
            "sail_angle.svg",
            "clock_angle.svg",
            "spin_rate.svg",
            "coning.svg",
            "tensions.svg",
            "voltages.svg",
            "thrust.svg",
        ] {
            assert!(names.contains(&want), "{want} missing");
        }
        let sail = &plots.iter().find(|p| p.0 == "sail_angle.svg").unwrap().1;
        assert!(sail.contains("<text") && sail.contains("Sail angle"));
        assert!(sail.contains("<polyline"), "no line drawn");
        let lateness = &plots[0].1;
        assert!(lateness.contains("floor"));
        assert!(
            !names.contains(&"hub_nutation.svg"),
            "no rigid hub, no hub plot"
        );
        // With a rigid hub: its rate joins the spin-rate plot and its nutation gets a plot.
        let mut s = synthetic_state(12, 1e4, DVec3::X, 0.004, 0.0, DVec3::new(1.5e11, 0.0, 0.0));
        s.rigid_hub = 1;
        s.hub_angular_velocity_hub_rad_s = [0.0, 0.0, 0.0042];
        s.nutation_rad = 0.001;
        for k in 50..60 {
            s.header.sim_time_s = k as f64;
            h.offer(&s, &Truth::of(&s), &sp);
        }
        let plots = render_all(&h, &timing, None, Some(&floor)).unwrap();
        let spin = &plots.iter().find(|p| p.0 == "spin_rate.svg").unwrap().1;
        let labels: Vec<&str> = spin
            .split("</text>")
            .filter_map(|t| t.rsplit('>').next())
            .map(str::trim)
            .collect();
        assert!(
            labels.contains(&"hub") && labels.contains(&"setpoint"),
            "legend: {labels:?}"
        );
        assert!(plots.iter().any(|p| p.0 == "hub_nutation.svg"));
    }
}
