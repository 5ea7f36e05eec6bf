//! Plots of a sweep: a metric against a swept key, and the pass/fail map of two keys. Passing
//! points are green circles, the others red crosses.

use super::{PlotError, SIZE, Swatch, draw_legend, err, legend_column, tick_label};
use plotters::prelude::*;

/// An axis of swept values: numbers, or categories (strings, booleans...) at 0, 1, 2...
#[derive(Debug, Clone, PartialEq)]
pub struct SweptAxis {
    /// The key, for the axis title.
    pub key: String,
    /// Position of each point on the axis.
    pub positions: Vec<f64>,
    /// The category names when the values are not numbers.
    pub categories: Option<Vec<String>>,
}

impl SweptAxis {
    /// The axis of `values` (TOML numbers are numeric; anything else is a category).
    pub fn of(key: &str, values: &[toml::Value]) -> SweptAxis {
        let numbers: Option<Vec<f64>> = values
            .iter()
            .map(|v| match v {
                toml::Value::Integer(i) => Some(*i as f64),
                toml::Value::Float(f) => Some(*f),
                _ => None,
            })
            .collect();
        if let Some(positions) = numbers {
            return SweptAxis {
                key: key.into(),
                positions,
                categories: None,
            };
        }
        let text = |v: &toml::Value| match v {
            toml::Value::String(s) => s.clone(),
            o => o.to_string(),
        };
        let mut cats: Vec<String> = Vec::new();
        let positions = values
            .iter()
            .map(|v| {
                let t = text(v);
                let i = cats.iter().position(|c| *c == t).unwrap_or_else(|| {
                    cats.push(t);
                    cats.len() - 1
                });
                i as f64
            })
            .collect();
        SweptAxis {
            key: key.into(),
            positions,
            categories: Some(cats),
        }
    }

    fn range(&self) -> (f64, f64) {
        if let Some(c) = &self.categories {
            return (-0.5, c.len() as f64 - 0.5);
        }
        range(self.positions.iter().copied())
    }

    fn label(&self, v: f64) -> String {
        match &self.categories {
            Some(c) => {
                let i = v.round();
                if (v - i).abs() < 1e-6 && i >= 0.0 {
                    c.get(i as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            }
            None => {
                let (a, b) = self.range();
                tick_label(v, b - a)
            }
        }
    }
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(1e-9 * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}

fn scatter(
    title: &str,
    x: &SweptAxis,
    y: &SweptAxis,
    y_values: &[f64],
    passed: &[bool],
) -> Result<String, PlotError> {
    let mut svg = String::new();
    {
        let e = err("sweep");
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(&e)?;
        let green = RGBColor(20, 140, 60);
        let (area, column) = legend_column(&root);
        draw_legend(
            &column,
            &[
                ("pass".into(), Swatch::Dot(green.to_rgba())),
                ("fail / invalid".into(), Swatch::Cross(RED.to_rgba())),
            ],
        )
        .map_err(&e)?;
        let (x0, x1) = x.range();
        let (y0, y1) = if y.categories.is_some() {
            y.range()
        } else {
            range(y_values.iter().copied())
        };
        let mut chart = ChartBuilder::on(&area)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(&e)?;
        let ycats = y.categories.as_ref().map_or(10, |c| c.len() + 1);
        let xcats = x.categories.as_ref().map_or(10, |c| c.len() + 1);
        chart
            .configure_mesh()
            .x_desc(x.key.as_str())
            .y_desc(y.key.as_str())
            .x_labels(xcats.max(2))
            .y_labels(ycats.max(2))
            .x_label_formatter(&|v| x.label(*v))
            .y_label_formatter(&|v| {
                if y.categories.is_some() {
                    y.label(*v)
                } else {
                    tick_label(*v, y1 - y0)
                }
            })
            .draw()
            .map_err(&e)?;
        let pts = || {
            x.positions
                .iter()
                .zip(y_values)
                .zip(passed)
                .filter(|((a, b), _)| a.is_finite() && b.is_finite())
                .map(|((a, b), p)| ((*a, *b), *p))
        };
        chart
            .draw_series(
                pts()
                    .filter(|(_, p)| *p)
                    .map(|(c, _)| Circle::new(c, 6, green.filled())),
            )
            .map_err(&e)?;
        chart
            .draw_series(
                pts()
                    .filter(|(_, p)| !*p)
                    .map(|(c, _)| Cross::new(c, 6, RED.stroke_width(2))),
            )
            .map_err(&e)?;
        root.present().map_err(&e)?;
    }
    Ok(svg)
}

/// `metric` of each point against the swept key `x`; points without a value are left out.
pub fn metric_against_key(
    x: &SweptAxis,
    metric: &str,
    values: &[Option<f64>],
    passed: &[bool],
) -> Result<String, PlotError> {
    let y = SweptAxis {
        key: metric.into(),
        positions: Vec::new(),
        categories: None,
    };
    let ys: Vec<f64> = values.iter().map(|v| v.unwrap_or(f64::NAN)).collect();
    scatter(&format!("{metric} against {}", x.key), x, &y, &ys, passed)
}

/// Pass/fail of each point over two swept keys.
pub fn pass_fail_map(x: &SweptAxis, y: &SweptAxis, passed: &[bool]) -> Result<String, PlotError> {
    scatter(
        &format!("pass/fail over {} and {}", x.key, y.key),
        x,
        y,
        &y.positions,
        passed,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_categories_both_plot() {
        let x = SweptAxis::of("a", &[toml::Value::Integer(1), toml::Value::Float(2.5)]);
        assert!(x.categories.is_none());
        let y = SweptAxis::of("m", &["p".into(), "q".into()]);
        assert_eq!(y.categories.as_deref().unwrap(), ["p", "q"]);
        let svg = metric_against_key(&x, "v", &[Some(1.0), None], &[true, false]).unwrap();
        assert!(svg.starts_with("<svg"));
        assert!(pass_fail_map(&x, &y, &[true, false]).unwrap().contains("q"));
    }
}
