//! Plots of a designed transfer (`esail-bench traj design`): the path in the ecliptic plane
//! with both circular orbits, the sail angle, τ and the distance from the Sun against time.

use super::{PlotError, Series, Swatch, draw_legend, err, legend_column, line_plot};
use esail_geometry::constants::AU_M;
use esail_trajectory::design::Design;
use plotters::prelude::*;

const DAY_S: f64 = 86400.0;

/// The transfer seen from ecliptic north, au: departure and arrival circles, thrust arcs in
/// black, coast arcs in grey.
pub fn transfer_plane(design: &Design) -> Result<String, PlotError> {
    let plot = "transfer.svg";
    let e = err(plot);
    let extent = 1.1
        * design
            .samples
            .iter()
            .map(|s| s.radius_au())
            .fold(design.arrival_radius_au, f64::max);
    let mut svg = String::new();
    {
        // A square plot and the legend column beside it.
        let root = SVGBackend::with_string(&mut svg, (1000, 760)).into_drawing_area();
        root.fill(&WHITE).map_err(&e)?;
        let (area, column) = legend_column(&root);
        let grey = RGBColor(150, 150, 150);
        let mut legend = vec![
            (
                format!("departure orbit ({} au)", design.departure_radius_au),
                Swatch::Line(BLUE.to_rgba(), 1),
            ),
            (
                format!("arrival orbit ({} au)", design.arrival_radius_au),
                Swatch::Line(RED.to_rgba(), 1),
            ),
        ];
        for (tau, label, color) in [(1, "thrust (τ = 1)", BLACK), (0, "coast (τ = 0)", grey)] {
            if design.arcs.iter().any(|a| a.tau == tau) {
                legend.push((label.into(), Swatch::Line(color.to_rgba(), 2)));
            }
        }
        draw_legend(&column, &legend).map_err(&e)?;
        let mut chart = ChartBuilder::on(&area)
            .caption(
                format!(
                    "{}: {:.1} days, a_c = {:.3} mm/s²",
                    design.name,
                    design.transfer_time_days,
                    design.characteristic_acceleration_mm_s2
                ),
                ("sans-serif", 20),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(-extent..extent, -extent..extent)
            .map_err(&e)?;
        chart
            .configure_mesh()
            .x_desc("x, au (ecliptic)")
            .y_desc("y, au")
            .draw()
            .map_err(&e)?;
        let circle = |r: f64| {
            (0..=360).map(move |k| {
                let a = (k as f64).to_radians();
                (r * a.cos(), r * a.sin())
            })
        };
        let orbits = [
            (design.departure_radius_au, BLUE),
            (design.arrival_radius_au, RED),
        ];
        for (r, color) in orbits {
            chart
                .draw_series(LineSeries::new(circle(r), color.stroke_width(1)))
                .map_err(&e)?;
        }
        for arc in &design.arcs {
            let pts: Vec<(f64, f64)> = design
                .samples
                .iter()
                .filter(|s| {
                    s.tau == arc.tau
                        && s.t_s / DAY_S >= arc.start_day
                        && s.t_s / DAY_S <= arc.end_day
                })
                .map(|s| (s.position_m[0] / AU_M, s.position_m[1] / AU_M))
                .collect();
            let color = if arc.tau == 1 { BLACK } else { grey };
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                .map_err(&e)?;
        }
        chart
            .draw_series(std::iter::once(Circle::new((0.0, 0.0), 5, YELLOW.filled())))
            .map_err(&e)?;
        root.present().map_err(&e)?;
    }
    Ok(svg)
}

/// Every plot of a design: `(file name, SVG)`.
pub fn render_design(design: &Design) -> Result<Vec<(&'static str, String)>, PlotError> {
    let series = |f: &dyn Fn(&esail_trajectory::design::Sample) -> f64| -> Vec<(f64, f64)> {
        design
            .samples
            .iter()
            .map(|s| (s.t_s / DAY_S, f(s)))
            .collect()
    };
    let days = "days after departure";
    let end = design.transfer_time_days;
    let bound = design.max_sail_angle_bound_deg;
    let alpha: Vec<Series> = vec![
        (
            "α (signed: + at δ = 90°, − at δ = −90°)".into(),
            series(&|s| s.signed_alpha_deg()),
        ),
        (
            format!("+α_max = {bound}°"),
            vec![(0.0, bound), (end, bound)],
        ),
        (
            format!("−α_max = −{bound}°"),
            vec![(0.0, -bound), (end, -bound)],
        ),
    ];
    let radius: Vec<Series> = vec![
        ("r".into(), series(&|s| s.radius_au())),
        (
            "arrival orbit".into(),
            vec![
                (0.0, design.arrival_radius_au),
                (end, design.arrival_radius_au),
            ],
        ),
    ];
    Ok(vec![
        ("transfer.svg", transfer_plane(design)?),
        (
            "sail_angle.svg",
            line_plot(
                "sail_angle.svg",
                "Sail angle α(t)",
                days,
                "degrees",
                &alpha,
                false,
            )?,
        ),
        (
            "propulsion.svg",
            line_plot(
                "propulsion.svg",
                "Propulsion coefficient τ(t)",
                days,
                "τ",
                &[("τ".into(), series(&|s| f64::from(s.tau)))],
                false,
            )?,
        ),
        (
            "radius.svg",
            line_plot(
                "radius.svg",
                "Distance from the Sun r(t)",
                days,
                "au",
                &radius,
                false,
            )?,
        ),
    ])
}
