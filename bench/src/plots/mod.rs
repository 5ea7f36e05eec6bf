//! SVG plots of a run, rendered to strings with plotters' SVG backend (text is written as SVG
//! `<text>` with a generic font family: no font files or fontconfig are needed).
//!
//! Legends sit in a column right of the plot area ([`draw_legend`]), never over the data. The
//! per-tether signals are drawn as their envelope over every tether and the mean, with tether 1
//! zoomed on the last spin periods below ([`tether_plot`], [`History`] says why that cannot
//! alias).
//!
//! ```
//! use esail_bench::plots::{History, render_all};
//! use esail_bench::metrics::timing::TimingMetrics;
//! let plots = render_all(&History::new(), &TimingMetrics::new(None), None, None).unwrap();
//! assert!(plots.iter().all(|(_, svg)| svg.starts_with("<svg")));
//! ```

pub mod deployment;
pub mod diff;
mod history;
pub mod sweep;
pub mod tracking;
pub mod trajectory;

pub use history::{Envelope, History, HistoryPoint, TetherSignal, TetherWindow, Zoom};

use crate::metrics::histogram::LatencyHistogram;
use crate::metrics::timing::TimingMetrics;
use plotters::coord::Shift;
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

/// How a legend entry is drawn.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Swatch {
    /// A line of this colour and width (px).
    Line(RGBAColor, u32),
    /// A filled band.
    Band(RGBAColor),
    /// A filled dot.
    Dot(RGBAColor),
    /// A cross.
    Cross(RGBAColor),
}

/// Width of the legend column, px.
const LEGEND_WIDTH: u32 = 240;

/// `root` split into the plot area (left) and the legend column (right).
pub(crate) fn legend_column<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
) -> (DrawingArea<DB, Shift>, DrawingArea<DB, Shift>) {
    let (width, _) = root.dim_in_pixel();
    root.split_horizontally(width.saturating_sub(LEGEND_WIDTH))
}

/// The legend, one entry a row from the top of `column` (see [`legend_column`]): the one
/// legend style of every plot of the bench.
pub(crate) fn draw_legend<DB: DrawingBackend>(
    column: &DrawingArea<DB, Shift>,
    entries: &[(String, Swatch)],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let font = ("sans-serif", 14).into_font().color(&BLACK);
    for (i, (label, swatch)) in entries.iter().enumerate() {
        // Below the caption's height, so the first row lines up with the plot's top.
        let y = 56 + 24 * i as i32;
        let (x0, x1) = (6, 30);
        match *swatch {
            Swatch::Line(c, w) => {
                column.draw(&PathElement::new(vec![(x0, y), (x1, y)], c.stroke_width(w)))?
            }
            Swatch::Band(c) => {
                column.draw(&Rectangle::new([(x0, y - 6), (x1, y + 6)], c.filled()))?
            }
            Swatch::Dot(c) => column.draw(&Circle::new((18, y), 5, c.filled()))?,
            Swatch::Cross(c) => column.draw(&Cross::new((18, y), 5, c.stroke_width(2)))?,
        }
        column.draw(&Text::new(label.as_str(), (x1 + 8, y - 8), font.clone()))?;
    }
    Ok(())
}

/// The lines of data in a plot's SVG: its polylines of more than two points (an axis, a
/// tick or a legend swatch is a polyline of two).
pub fn data_lines(svg: &str) -> usize {
    svg.split("<polyline")
        .skip(1)
        .filter_map(|l| l.split("points=\"").nth(1)?.split('"').next())
        .filter(|points| points.split_whitespace().count() > 2)
        .count()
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
        let color = |i: usize| Palette99::pick(i).to_rgba();
        let area = if series.len() > 1 {
            let (area, column) = legend_column(&root);
            let entries: Vec<_> = series
                .iter()
                .enumerate()
                .map(|(i, (label, _))| (label.clone(), Swatch::Line(color(i), 2)))
                .collect();
            draw_legend(&column, &entries).map_err(&e)?;
            area
        } else {
            root.clone()
        };
        let mut builder = ChartBuilder::on(&area);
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
                    .x_label_formatter(&|v| tick_label(*v, x1 - x0))
                    .y_label_formatter(&|v| tick_label(*v, y1 - y0))
                    .draw()
                    .map_err(&e)?;
                for (i, (_, pts)) in series.iter().enumerate() {
                    let pts = pts
                        .iter()
                        .copied()
                        .filter(|p| p.0.is_finite() && p.1.is_finite() && (!log_y || p.1 > 0.0));
                    chart
                        .draw_series(LineSeries::new(pts, color(i).stroke_width(2)))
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

/// Seconds per unit of a time axis spanning `span_s`, and the axis label: s, h or days.
fn time_axis(span_s: f64) -> (f64, &'static str) {
    if span_s > 2.0 * 86_400.0 {
        (86_400.0, "simulated time, days")
    } else if span_s > 3.0 * 3_600.0 {
        (3_600.0, "simulated time, h")
    } else {
        (1.0, "simulated time, s")
    }
}

/// The band `min..max` of `windows` as a closed outline (upper edge, then the lower back).
fn band(windows: &[(f64, Envelope)], scale_s: f64) -> Vec<(f64, f64)> {
    let upper = windows.iter().map(|(t, e)| (t / scale_s, e.max));
    let lower = windows.iter().rev().map(|(t, e)| (t / scale_s, e.min));
    upper.chain(lower).collect()
}

fn envelope_bounds(windows: &[&[(f64, Envelope)]], scale_s: f64) -> ((f64, f64), (f64, f64)) {
    let series: Vec<Series> = windows
        .iter()
        .map(|w| (String::new(), band(w, scale_s)))
        .collect();
    bounds(&series, false)
}

const BAND: RGBColor = RGBColor(110, 150, 210);
const MEAN: RGBColor = RGBColor(20, 50, 120);
const TETHER_1: RGBColor = RGBColor(220, 90, 20);

/// A per-tether signal: above, over the whole run, the band from the smallest to the largest
/// value of any tether in each window, and their mean; below, the last spin periods of the run
/// ([`Zoom`]) with tether 1 in the band of all.
pub fn tether_plot(
    plot: &'static str,
    title: &str,
    y_desc: &str,
    history: &History,
    signal: TetherSignal,
) -> Result<String, PlotError> {
    let k = signal as usize;
    let whole: Vec<(f64, Envelope)> = history
        .points
        .iter()
        .map(|p| (p.tethers.mid_s(), p.tethers.all[k]))
        .filter(|(_, e)| e.count() > 0)
        .collect();
    let zoom = &history.zoom.windows;
    let zoom_all: Vec<(f64, Envelope)> = zoom
        .iter()
        .map(|w| (w.mid_s(), w.all[k]))
        .filter(|(_, e)| e.count() > 0)
        .collect();
    let zoom_first: Vec<(f64, Envelope)> = zoom
        .iter()
        .map(|w| (w.mid_s(), w.first[k]))
        .filter(|(_, e)| e.count() > 0)
        .collect();
    // A window's length: from one window's first state to the next one's.
    let window_s = match history.points.as_slice() {
        [a, b, ..] => b.t_s - a.t_s,
        _ => 0.0,
    };
    let window_s = (window_s * 1e3).round() / 1e3;
    let mut svg = String::new();
    {
        let e = err(plot);
        let root = SVGBackend::with_string(&mut svg, (SIZE.0, 760)).into_drawing_area();
        root.fill(&WHITE).map_err(&e)?;
        let (area, column) = legend_column(&root);
        draw_legend(
            &column,
            &[
                (
                    "min–max of all tethers".into(),
                    Swatch::Band(BAND.mix(0.45)),
                ),
                (
                    "mean of all tethers".into(),
                    Swatch::Line(MEAN.to_rgba(), 2),
                ),
                (
                    "tether 1 (zoom)".into(),
                    Swatch::Line(TETHER_1.to_rgba(), 2),
                ),
            ],
        )
        .map_err(&e)?;
        let (top, bottom) = area.split_vertically(430);
        let panels = [
            (
                top,
                format!(
                    "{title}: whole run, windows of {} states ({window_s} s)",
                    history.stride()
                ),
                false,
            ),
            (
                bottom,
                format!(
                    "zoom: last {:.0} s (3 spin periods), tether 1",
                    history.zoom.span_s.unwrap_or(0.0)
                ),
                true,
            ),
        ];
        for (panel, caption, zoomed) in panels {
            let sets: Vec<&[(f64, Envelope)]> = if zoomed {
                vec![zoom_all.as_slice(), zoom_first.as_slice()]
            } else {
                vec![whole.as_slice()]
            };
            let span = sets
                .iter()
                .flat_map(|w| w.first().zip(w.last()))
                .map(|(a, b)| b.0 - a.0)
                .fold(0.0, f64::max);
            let (scale_s, x_desc) = time_axis(span);
            let ((x0, x1), (y0, y1)) = envelope_bounds(&sets, scale_s);
            let mut chart = ChartBuilder::on(&panel)
                .caption(caption, ("sans-serif", if zoomed { 16 } else { 20 }))
                .margin(10)
                .x_label_area_size(36)
                .y_label_area_size(70)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(&e)?;
            chart
                .configure_mesh()
                .x_desc(x_desc)
                .y_desc(y_desc)
                .x_label_formatter(&|v| tick_label(*v, x1 - x0))
                .y_label_formatter(&|v| tick_label(*v, y1 - y0))
                .draw()
                .map_err(&e)?;
            let all = sets[0];
            if !all.is_empty() {
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        band(all, scale_s),
                        BAND.mix(0.45).filled(),
                    )))
                    .map_err(&e)?;
            }
            let mean = |w: &[(f64, Envelope)]| -> Vec<(f64, f64)> {
                w.iter()
                    .filter_map(|(t, e)| e.mean().map(|m| (t / scale_s, m)))
                    .collect()
            };
            chart
                .draw_series(LineSeries::new(mean(all), MEAN.stroke_width(2)))
                .map_err(&e)?;
            if zoomed {
                let first = sets[1];
                if !first.is_empty() {
                    chart
                        .draw_series(std::iter::once(Polygon::new(
                            band(first, scale_s),
                            TETHER_1.mix(0.35).filled(),
                        )))
                        .map_err(&e)?;
                }
                chart
                    .draw_series(LineSeries::new(mean(first), TETHER_1.stroke_width(2)))
                    .map_err(&e)?;
            }
        }
        root.present().map_err(&e)?;
    }
    Ok(svg)
}

/// Every plot of a run: `(file name, SVG)`.
pub fn render_all(
    history: &History,
    timing: &TimingMetrics,
    floor_timing: Option<&TimingMetrics>,
    floor_timer: Option<&LatencyHistogram>,
) -> Result<Vec<(&'static str, String)>, PlotError> {
    let span_s = history
        .points
        .first()
        .zip(history.points.last())
        .map_or(0.0, |(a, b)| b.tethers.t_end_s - a.t_s);
    let (scale_s, t) = time_axis(span_s);
    let series = |f: fn(&HistoryPoint) -> f64| -> Vec<(f64, f64)> {
        history
            .points
            .iter()
            .map(|p| (p.t_s / scale_s, f(p)))
            .collect()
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
            .filter_map(|p| p.hub.map(|h| (p.t_s / scale_s, h.0)))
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
            .filter_map(|p| p.hub.map(|h| (p.t_s / scale_s, h.1)))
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
    for (name, title, unit, signal) in [
        (
            "coning.svg",
            "Coning angle of the main tethers",
            "degrees",
            TetherSignal::ConingDeg,
        ),
        (
            "tensions.svg",
            "Root tension of the main tethers",
            "N",
            TetherSignal::TensionMainN,
        ),
        (
            "voltages.svg",
            "Applied tether voltages",
            "kV",
            TetherSignal::VoltageKv,
        ),
        (
            "thrust.svg",
            "Applied remote-unit thrust",
            "mN",
            TetherSignal::ThrustMn,
        ),
    ] {
        out.push((name, tether_plot(name, title, unit, history, signal)?));
    }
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
        assert_eq!(data_lines(sail), 2, "true and setpoint drawn");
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

    /// A two-day record at 1 Hz whose twelve tethers swing at the spin period.
    #[test]
    fn a_long_run_plots_as_envelopes_with_the_legend_beside_the_data() {
        let mut h = History::new();
        let sp = SetpointDeg {
            sail_angle_deg: 30.0,
            clock_angle_deg: 90.0,
            spin_rate_rad_s: 0.004,
        };
        let mut s = synthetic_state(12, 1e4, DVec3::X, 0.004, 0.3, DVec3::new(1.5e11, 0.0, 0.0));
        for k in 0..172_800u64 {
            let t = k as f64;
            s.header.sim_time_s = t;
            for i in 0..12 {
                let phase = 0.004 * t + i as f64 * std::f64::consts::TAU / 12.0;
                s.voltage_applied_v[i] = 20e3 + 10e3 * phase.sin();
                s.tension_main_root_n[i] = 0.36 + 0.05 * phase.cos();
            }
            h.offer(&s, &Truth::of(&s), &sp);
        }
        let timing = TimingMetrics::new(None);
        let plots = render_all(&h, &timing, None, None).unwrap();
        let voltages = &plots.iter().find(|p| p.0 == "voltages.svg").unwrap().1;
        // One band and one mean a panel (and tether 1 in the zoom), not twelve traces.
        assert_eq!(voltages.matches("<polygon").count(), 3, "bands");
        // Lines: the means above and below and the legend's swatch; tether 1 and its swatch.
        let lines = |c: RGBColor| {
            let stroke = format!("stroke=\"#{:02X}{:02X}{:02X}\"", c.0, c.1, c.2);
            voltages
                .split("<polyline")
                .skip(1)
                .filter(|l| l.contains(&stroke))
                .count()
        };
        assert_eq!((lines(MEAN), lines(TETHER_1)), (3, 2), "lines");
        if let Ok(dir) = std::env::var("ESAIL_PLOTS_OUT") {
            for (name, svg) in &plots {
                std::fs::write(std::path::Path::new(&dir).join(name), svg).unwrap();
            }
        }
        assert!(voltages.contains("simulated time, h"), "48 h in hours");
        assert!(voltages.contains("3 spin periods"));
        // The legend's text stands right of the plot area.
        let legend_x = |svg: &str, label: &str| -> f64 {
            let at = svg.find(&format!("\n{label}\n</text>")).expect(label);
            let tag = &svg[svg[..at].rfind("<text").unwrap()..at];
            let x = tag.split("x=\"").nth(1).unwrap().split('"').next().unwrap();
            x.parse().unwrap()
        };
        assert!(legend_x(voltages, "mean of all tethers") > (SIZE.0 - LEGEND_WIDTH) as f64);
        let sail = &plots.iter().find(|p| p.0 == "sail_angle.svg").unwrap().1;
        assert!(legend_x(sail, "setpoint") > (SIZE.0 - LEGEND_WIDTH) as f64);
        for (name, svg) in &plots {
            assert!(
                svg.len() > 1000 && svg.trim_end().ends_with("</svg>"),
                "{name}"
            );
        }
        // Files on disk, non-empty (as `esail-bench run` writes them).
        let dir = tempfile::tempdir().unwrap();
        for (name, svg) in &plots {
            crate::files::write_atomic(&dir.path().join(name), svg).unwrap();
            assert!(std::fs::metadata(dir.path().join(name)).unwrap().len() > 1000);
        }
    }
}
