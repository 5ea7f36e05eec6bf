//! Plots of a run that follows a designed transfer (scenario key `trajectory`): true against
//! designed sail angle, clock angle and distance from the Sun, and the distance from the
//! designed position at the same time, against simulated time.

use super::{PlotError, Series, line_plot, time_axis};
use crate::metrics::trajectory::TrackPoint;

/// `tracking_sail_angle.svg`, `tracking_clock_angle.svg`, `tracking_radius.svg` and
/// `tracking_distance.svg`; none for an empty track.
pub fn render(track: &[TrackPoint]) -> Result<Vec<(&'static str, String)>, PlotError> {
    let (Some(first), Some(last)) = (track.first(), track.last()) else {
        return Ok(Vec::new());
    };
    let (scale_s, x_desc) = time_axis(last.t_s - first.t_s);
    let series = |label: &str, f: &dyn Fn(&TrackPoint) -> f64| -> Series {
        (
            label.to_string(),
            track.iter().map(|p| (p.t_s / scale_s, f(p))).collect(),
        )
    };
    let pair = |f: fn(&TrackPoint) -> (f64, f64)| -> [Series; 2] {
        [series("true", &|p| f(p).0), series("designed", &|p| f(p).1)]
    };
    Ok(vec![
        (
            "tracking_sail_angle.svg",
            line_plot(
                "tracking_sail_angle.svg",
                "Sail angle α: true and designed",
                x_desc,
                "degrees",
                &pair(|p| p.sail_angle_deg),
                false,
            )?,
        ),
        (
            "tracking_clock_angle.svg",
            line_plot(
                "tracking_clock_angle.svg",
                "Clock angle δ: true and designed",
                x_desc,
                "degrees",
                &pair(|p| p.clock_angle_deg),
                false,
            )?,
        ),
        (
            "tracking_radius.svg",
            line_plot(
                "tracking_radius.svg",
                "Distance from the Sun r: true and designed",
                x_desc,
                "au",
                &pair(|p| p.radius_au),
                false,
            )?,
        ),
        (
            "tracking_distance.svg",
            line_plot(
                "tracking_distance.svg",
                "Distance from the designed position at the same time",
                x_desc,
                "km",
                &[series("distance", &|p| p.distance_km)],
                false,
            )?,
        ),
    ])
}
