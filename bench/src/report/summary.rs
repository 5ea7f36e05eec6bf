//! The short terminal summary of a report.

use super::{Report, Verdict};
use std::fmt::Write;

/// A value for a person: integers whole, very large or small ones in e-notation, `-` for none.
pub(super) fn fmt(v: Option<f64>, unit: &str) -> String {
    match v {
        Some(x) if x.fract() == 0.0 && x.abs() < 1e12 => format!("{x:.0}{unit}"),
        Some(x) if x.abs() >= 1e5 || x.abs() < 1e-2 => format!("{x:.4e}{unit}"),
        Some(x) => format!("{x:.3}{unit}"),
        None => "-".into(),
    }
}

pub(super) fn text(r: &Report) -> String {
    let m = |k: &str| r.metrics.get(k).copied().flatten();
    let mut out = String::new();
    let verdict = match r.run.verdict {
        Verdict::Pass => "PASS",
        Verdict::Fail => "FAIL",
        Verdict::Interrupted => "INTERRUPTED",
    };
    let _ = writeln!(
        out,
        "{verdict}  {} ({}, {} s simulated, law {})",
        r.scenario.name, r.scenario.mode, r.scenario.duration_s, r.scenario.law
    );
    let _ = writeln!(
        out,
        "  run      sim {} s in {} s wall, rtf {}, {} control ticks",
        fmt(m("run.sim_time_s"), ""),
        fmt(m("run.wall_time_s"), ""),
        fmt(m("run.rtf_achieved"), ""),
        fmt(m("run.control_ticks"), ""),
    );
    let _ = writeln!(
        out,
        "  latency  loop p50 {} p99 {} max {}  (floor p50 {} p99 {}; ratio p99 {})",
        fmt(m("timing.loop_latency_us.p50"), " µs"),
        fmt(m("timing.loop_latency_us.p99"), " µs"),
        fmt(m("timing.loop_latency_us.max"), " µs"),
        fmt(m("timing.floor.loop_latency_us.p50"), " µs"),
        fmt(m("timing.floor.loop_latency_us.p99"), " µs"),
        fmt(m("timing.ratio.loop_latency_p99"), ""),
    );
    let _ = writeln!(
        out,
        "  ticks    lateness p99 {} (floor {})  deadline misses {}  watchdog trips {}  lost {}/{}/{}",
        fmt(m("timing.tick_lateness_us.p99"), " µs"),
        fmt(m("timing.floor.tick_lateness_us.p99"), " µs"),
        fmt(m("timing.deadline_misses"), ""),
        fmt(m("timing.watchdog_trips"), ""),
        fmt(m("timing.lost_samples.state"), ""),
        fmt(m("timing.lost_samples.estimate"), ""),
        fmt(m("timing.lost_samples.command"), ""),
    );
    let _ = writeln!(
        out,
        "  shape    adjacent dev max {}  coplanarity max {}  coning {}..{}  min tension {}",
        fmt(m("stability.adjacent_dev_max_deg"), "°"),
        fmt(m("stability.coplanarity_max_m"), " m"),
        fmt(m("stability.coning_min_deg"), "°"),
        fmt(m("stability.coning_max_deg"), "°"),
        fmt(m("stability.tension_main_min_n"), " N"),
    );
    let _ = writeln!(
        out,
        "  control  sail {} (error {}, max {})  clock {}  settling {}  overshoot {}",
        fmt(m("control.sail_angle_deg"), "°"),
        fmt(m("control.sail_angle_error_deg"), "°"),
        fmt(m("control.sail_angle_error_max_deg"), "°"),
        fmt(m("control.clock_angle_deg"), "°"),
        fmt(m("control.settling_time_s"), " s"),
        fmt(m("control.overshoot_deg"), "°"),
    );
    for note in &r.run.notes {
        let _ = writeln!(out, "  note     {note}");
    }
    for a in &r.assertions {
        let window = a
            .assertion
            .window_s
            .map(|[f, t]| format!(" over [{f}, {t}] s"))
            .unwrap_or_default();
        let _ = writeln!(
            out,
            "  {}  {}{window}: {}",
            if a.passed { "ok  " } else { "FAIL" },
            a.assertion.bound_text(),
            fmt(a.value, ""),
        );
    }
    out
}
