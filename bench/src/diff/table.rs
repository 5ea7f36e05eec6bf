//! The terminal form of a [`RunDiff`]: the verdict, the first divergences, the schedules, the
//! key signals, the assertions whose verdict changed and the changed metrics side by side.

use super::{MetricDiff, RunDiff};
use std::fmt::Write as _;

fn num(v: Option<f64>) -> String {
    match v {
        None => "null".into(),
        Some(x) if x == 0.0 || (1e-3..1e6).contains(&x.abs()) => format!("{x:.6}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string(),
        Some(x) => format!("{x:.4e}"),
    }
}

fn verdict(p: Option<bool>) -> &'static str {
    match p {
        Some(true) => "pass",
        Some(false) => "FAIL",
        None => "-",
    }
}

impl RunDiff {
    /// The diff as text (what `esail-bench diff` prints; `all_metrics`: every metric, not only
    /// the changed ones).
    pub fn table_with(&self, all_metrics: bool) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "A: {}", self.a.label);
        let _ = writeln!(s, "B: {}", self.b.label);
        let counts = |m: &std::collections::BTreeMap<String, usize>| {
            m.iter()
                .map(|(t, n)| format!("{n} {t}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(
            s,
            "   A has {}; B has {}",
            counts(&self.a.messages),
            counts(&self.b.messages)
        );
        match &self.first_divergence {
            None => {
                let _ = writeln!(
                    s,
                    "physics identical: every state, estimate and command bit for bit"
                );
            }
            Some(d) => {
                let _ = writeln!(
                    s,
                    "physics differs from control tick {} (t = {} s): {} field {}: A {}, B {}",
                    d.tick, d.t_s, d.topic, d.field, d.first, d.second
                );
                for (topic, d) in &self.divergences {
                    match d {
                        Some(d) => {
                            let _ = writeln!(
                                s,
                                "  first on {topic}: control tick {} (t = {} s), field {}",
                                d.tick, d.t_s, d.field
                            );
                        }
                        None => {
                            let _ = writeln!(s, "  {topic}: identical");
                        }
                    }
                }
            }
        }
        if let Some(tol) = self.tolerance {
            let _ = writeln!(
                s,
                "tolerance {tol}: physics metrics {}",
                if self.metrics.iter().any(|m| m.physics && m.changed) {
                    "differ beyond it"
                } else {
                    "agree within it"
                }
            );
        }
        match &self.schedule {
            None => {
                let _ = writeln!(s, "applied-command schedule: not in both records");
            }
            Some(sch) => {
                let _ = write!(
                    s,
                    "applied-command schedule: {} / {} ticks, {} / {} on the safe input",
                    sch.a_ticks, sch.b_ticks, sch.a_safe_ticks, sch.b_safe_ticks
                );
                match &sch.first_difference {
                    None => {
                        let _ = writeln!(s, ", identical (the same timing)");
                    }
                    Some((tick, a, b)) => {
                        let _ = writeln!(s, ", first differs at tick {tick}: A `{a}`, B `{b}`");
                    }
                }
            }
        }
        let _ = writeln!(
            s,
            "\nlargest difference of the key signals (B - A, over the ticks both recorded):"
        );
        let _ = writeln!(
            s,
            "  {:<36} {:>6} {:>14} {:>7} {:>10} {:>14} {:>14}",
            "signal", "unit", "max |B-A|", "tick", "t, s", "A", "B"
        );
        for g in &self.signals {
            let name = match g.tether {
                Some(i) => format!("{} (tether {i})", g.signal),
                None => g.signal.to_string(),
            };
            let _ = writeln!(
                s,
                "  {:<36} {:>6} {:>14} {:>7} {:>10} {:>14} {:>14}",
                name,
                g.unit,
                num(g.max_abs_difference),
                g.at_tick.map_or("-".into(), |t| t.to_string()),
                num(g.at_t_s),
                num(g.a),
                num(g.b)
            );
        }
        let changed: Vec<_> = self.assertions.iter().filter(|a| a.changed).collect();
        let _ = writeln!(
            s,
            "\nassertions: {} in A / B, {} changed verdict",
            self.assertions.len(),
            changed.len()
        );
        for a in changed {
            let window = a
                .window_s
                .map_or(String::new(), |w| format!(" over [{}, {}] s", w[0], w[1]));
            let _ = writeln!(
                s,
                "  {}{window}: A {} ({}), B {} ({})",
                a.bound,
                verdict(a.a_passed),
                num(a.a_value),
                verdict(a.b_passed),
                num(a.b_value)
            );
        }
        // The physics and control metrics first; the timing and bookkeeping ones (which any
        // two realtime runs, or a run and its replay, differ in) only with `all_metrics`.
        let physics_changed = self.changed_metrics().filter(|m| m.physics).count();
        let other_changed = self.changed_metrics().count() - physics_changed;
        let _ = writeln!(
            s,
            "\nmetrics: {} changed of {}: {physics_changed} of physics and control, \
             {other_changed} of timing and bookkeeping{}",
            self.changed_metrics().count(),
            self.metrics.len(),
            if all_metrics {
                ""
            } else {
                " (those listed with --all, all in diff.json)"
            }
        );
        let rows: Vec<&MetricDiff> = self
            .metrics
            .iter()
            .filter(|m| all_metrics || (m.changed && m.physics))
            .collect();
        if !rows.is_empty() {
            let _ = writeln!(
                s,
                "  {:<48} {:>14} {:>14} {:>14}",
                "metric", "A", "B", "B - A"
            );
        }
        for m in rows {
            let _ = writeln!(
                s,
                "  {:<48} {:>14} {:>14} {:>14}{}",
                m.key,
                num(m.a),
                num(m.b),
                num(m.difference),
                if m.changed && all_metrics { "  *" } else { "" }
            );
        }
        if !self.plots.is_empty() {
            let _ = writeln!(s, "\noverlay plots: {}", self.plots.join(", "));
        }
        s
    }

    /// [`table_with`](Self::table_with) the changed metrics only.
    pub fn table(&self) -> String {
        self.table_with(false)
    }
}
