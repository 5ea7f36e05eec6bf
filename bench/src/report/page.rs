//! The report as an HTML page (`report.html`): the verdict, the assertions, the run, every
//! metric section of `report.json` as tables, the environment and the plots.

use super::summary::fmt;
use super::{Report, Verdict, keys};
use crate::html::{Block, Cell, Image, Page, Section, Table, Tone};
use serde_json::Value;

/// The metric sections, in the order of the page: `(first key part, heading)`.
const METRIC_SECTIONS: &[(&str, &str)] = &[
    ("control", "Control"),
    ("stability", "Stability"),
    ("estimator", "Estimator"),
    ("timing", "Timing"),
    ("commands", "Commands"),
    ("record", "Record"),
    ("run", "Run metrics"),
];

impl Report {
    /// The page of this report with `plots` (`(file name, SVG)`, as
    /// [`crate::plots::render_all`] returns them) at its end.
    pub fn to_page(&self, plots: &[(&str, String)]) -> Page {
        let verdict = match self.run.verdict {
            Verdict::Pass => ("PASS", Tone::Pass),
            Verdict::Fail => ("FAIL", Tone::Fail),
            Verdict::Interrupted => ("INTERRUPTED", Tone::Warn),
        };
        let mut sections = vec![self.assertions_section(), self.run_section()];
        sections.extend(self.metric_sections());
        sections.push(environment_section(&self.environment));
        if !plots.is_empty() {
            sections.push(Section {
                heading: "Plots".into(),
                blocks: plots
                    .iter()
                    .map(|(name, svg)| {
                        Block::Image(Image {
                            caption: (*name).into(),
                            svg: svg.clone(),
                        })
                    })
                    .collect(),
            });
        }
        Page {
            title: format!("{} — esail-bench report", self.scenario.name),
            verdict: Some((verdict.0.into(), verdict.1)),
            sections,
        }
    }

    fn assertions_section(&self) -> Section {
        let blocks = if self.assertions.is_empty() {
            vec![Block::Paragraph("The scenario has no assertions.".into())]
        } else {
            let rows = self
                .assertions
                .iter()
                .map(|a| {
                    let s = &a.assertion;
                    let bound = |b: Option<f64>| b.map_or("-".into(), |v| v.to_string());
                    vec![
                        Cell::plain(&s.metric),
                        Cell::plain(bound(s.min)),
                        Cell::plain(bound(s.max)),
                        Cell::plain(
                            s.window_s
                                .map_or("whole run".into(), |[f, t]| format!("[{f}, {t}] s")),
                        ),
                        Cell::plain(fmt(a.value, "")),
                        if a.passed {
                            Cell::toned("pass", Tone::Pass)
                        } else {
                            Cell::toned("FAIL", Tone::Fail)
                        },
                        Cell::plain(&s.why),
                    ]
                })
                .collect();
            vec![Block::Table(Table {
                columns: ["metric", "min", "max", "window", "value", "verdict", "why"]
                    .map(String::from)
                    .to_vec(),
                rows,
            })]
        };
        Section {
            heading: "Assertions".into(),
            blocks,
        }
    }

    fn run_section(&self) -> Section {
        let s = &self.scenario;
        let r = &self.run;
        let rows = [
            ("scenario", s.name.clone()),
            ("file", s.file.clone()),
            ("mode", s.mode.clone()),
            ("duration", format!("{} s", s.duration_s)),
            ("rtf", s.rtf.to_string()),
            ("control rate", format!("{} Hz", s.control_hz)),
            (
                "actuation delay",
                format!("{} ticks", s.actuation_delay_ticks),
            ),
            ("law", s.law.clone()),
            ("prefix", r.prefix.clone()),
            ("run id", r.run_id.to_string()),
            ("seed", r.seed.to_string()),
            ("exit code", r.exit_code.to_string()),
        ];
        let mut blocks = vec![key_value_table(
            rows.into_iter().map(|(k, v)| (k.to_string(), v)).collect(),
        )];
        blocks.extend(
            r.notes
                .iter()
                .map(|n| Block::Paragraph(format!("note: {n}"))),
        );
        Section {
            heading: "Run".into(),
            blocks,
        }
    }

    /// One section per first key part: the histogram groups as one table (a row per group, a
    /// column per statistic), then the other metrics as key/value rows.
    fn metric_sections(&self) -> Vec<Section> {
        let value = |k: &str| self.metrics.get(k).copied().flatten();
        let groups: Vec<&str> = keys::RUN_HIST_GROUPS
            .iter()
            .chain(keys::FLOOR_HIST_GROUPS)
            .copied()
            .collect();
        let known: Vec<&str> = METRIC_SECTIONS.iter().map(|s| s.0).collect();
        // A section the page does not name yet still shows, under its own key.
        let mut extra: Vec<String> = self
            .metrics
            .keys()
            .filter_map(|k| k.split('.').next())
            .filter(|p| !known.contains(p))
            .map(String::from)
            .collect();
        extra.dedup(); // the keys are sorted
        let mut sections: Vec<(String, String)> = METRIC_SECTIONS
            .iter()
            .map(|(p, h)| (p.to_string(), h.to_string()))
            .collect();
        sections.extend(extra.into_iter().map(|p| (p.clone(), p)));
        let mut out = Vec::new();
        for (part, heading) in sections {
            let prefix = format!("{part}.");
            let mut blocks = Vec::new();
            let hist: Vec<&str> = groups
                .iter()
                .copied()
                .filter(|g| g.starts_with(&prefix))
                .collect();
            if !hist.is_empty() {
                let mut columns = vec!["histogram (µs)".to_string()];
                columns.extend(keys::HIST_STATS.iter().map(|s| s.to_string()));
                let rows = hist
                    .iter()
                    .map(|g| {
                        let mut row = vec![Cell::plain(*g)];
                        row.extend(
                            keys::HIST_STATS
                                .iter()
                                .map(|s| Cell::plain(fmt(value(&format!("{g}.{s}")), ""))),
                        );
                        row
                    })
                    .collect();
                blocks.push(Block::Table(Table { columns, rows }));
            }
            let in_group = |k: &str| {
                k.rsplit_once('.')
                    .is_some_and(|(g, s)| keys::HIST_STATS.contains(&s) && groups.contains(&g))
            };
            let scalars: Vec<(String, String)> = self
                .metrics
                .iter()
                .filter(|(k, _)| k.starts_with(&prefix) && !in_group(k))
                .map(|(k, v)| (k.clone(), fmt(*v, "")))
                .collect();
            if !scalars.is_empty() {
                blocks.push(key_value_table(scalars));
            }
            if !blocks.is_empty() {
                out.push(Section { heading, blocks });
            }
        }
        out
    }
}

fn key_value_table(rows: Vec<(String, String)>) -> Block {
    Block::Table(Table {
        columns: vec!["key".into(), "value".into()],
        rows: rows
            .into_iter()
            .map(|(k, v)| vec![Cell::plain(k), Cell::plain(v)])
            .collect(),
    })
}

fn environment_section(environment: &Value) -> Section {
    let mut rows = Vec::new();
    flatten("", environment, &mut rows);
    Section {
        heading: "Environment".into(),
        blocks: vec![key_value_table(rows)],
    }
}

/// Dotted key/value rows of a JSON value.
fn flatten(prefix: &str, v: &Value, into: &mut Vec<(String, String)>) {
    match v {
        Value::Object(m) => {
            for (k, child) in m {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, child, into);
            }
        }
        Value::String(s) => into.push((prefix.into(), s.clone())),
        Value::Null => into.push((prefix.into(), "-".into())),
        other => into.push((prefix.into(), other.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::MetricValues;
    use crate::report::{RunInfo, ScenarioInfo, complete};
    use crate::scenario::Assertion;
    use serde_json::json;

    fn report() -> Report {
        let mut metrics = MetricValues::new();
        metrics.insert("timing.loop_latency_us.p99".into(), Some(42.5));
        metrics.insert("control.sail_angle_deg".into(), Some(30.25));
        complete(&mut metrics);
        let a = |max: f64, value: f64| {
            Assertion {
                metric: "control.sail_angle_deg".into(),
                min: None,
                max: Some(max),
                window_s: Some([10.0, 20.0]),
                why: "a <why>".into(),
            }
            .evaluate(Some(value))
        };
        Report {
            scenario: ScenarioInfo {
                name: "demo".into(),
                file: "scenarios/demo.toml".into(),
                mode: "lockstep".into(),
                duration_s: 60.0,
                rtf: 1.0,
                control_hz: 1.0,
                actuation_delay_ticks: 0,
                law: "pd".into(),
            },
            run: RunInfo {
                prefix: "p".into(),
                run_id: 7,
                seed: 1,
                verdict: Verdict::Fail,
                exit_code: 1,
                notes: vec!["controller restarted".into()],
            },
            environment: json!({"kernel": "6.1", "cpu": {"model": "x"}}),
            metrics,
            assertions: vec![a(40.0, 30.25), a(20.0, 30.25)],
        }
    }

    #[test]
    fn the_page_holds_the_verdict_each_assertion_and_every_metric() {
        let r = report();
        let page = r.to_page(&[("sail_angle.svg", "<svg></svg>".into())]);
        assert_eq!(page.verdict, Some(("FAIL".into(), Tone::Fail)));
        let html = page.render();
        assert!(html.contains("class=\"verdict fail\">FAIL<"));
        assert!(html.contains("<td class=\"pass\">pass</td>"));
        assert!(html.contains("<td class=\"fail\">FAIL</td>"));
        assert!(html.contains("[10, 20] s") && html.contains("a &lt;why&gt;"));
        assert!(html.contains("<td>42.500</td>") && html.contains("<td>30.250</td>"));
        assert!(html.contains("cpu.model") && html.contains("note: controller restarted"));
        assert!(html.contains("<figcaption>sail_angle.svg</figcaption>"));
        // Every documented key shows on the page: as a row, or as a histogram group's cell.
        for key in keys::all_keys() {
            let shown = html.contains(&format!("<td>{key}</td>"))
                || key
                    .rsplit_once('.')
                    .is_some_and(|(g, _)| html.contains(&format!("<td>{g}</td>")));
            assert!(shown, "{key} is not on the page");
        }
    }
}
