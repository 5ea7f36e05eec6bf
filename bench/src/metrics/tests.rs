//! Metrics on synthetic runs whose answers are known by construction.

use super::*;
use crate::scenario::SetpointDeg;
use truth::synthetic_state;

const AU: f64 = 1.495978707e11;

/// A sail at clock angle 90° whose sail angle follows `alpha_deg(t)`, sampled every second.
fn state_at(t: f64, alpha_deg: f64) -> PlantState {
    let a = alpha_deg.to_radians();
    let axis = DVec3::new(a.cos(), a.sin(), 0.0);
    let mut s = synthetic_state(12, 1e4, axis, 0.004, 0.0, DVec3::new(AU, 0.0, 0.0));
    s.header.sim_time_s = t;
    s.header.seq = t as u64;
    s.counters.deadline_misses = t as u64;
    s.tension_main_root_n[..12].fill(0.3 + 1e-3 * t);
    s
}

/// 30° → 57° linearly over 100 s, back to 55° at 125 s, then constant.
fn alpha(t: f64) -> f64 {
    if t <= 100.0 {
        30.0 + 27.0 * t / 100.0
    } else if t <= 125.0 {
        57.0 - 2.0 * (t - 100.0) / 25.0
    } else {
        55.0
    }
}

fn params() -> MetricsParams {
    let mut p = MetricsParams::example();
    p.control.control_period_s = 1.0;
    p.control.setpoints = vec![(
        0.0,
        SetpointDeg {
            sail_angle_deg: 55.0,
            clock_angle_deg: 90.0,
            spin_rate_rad_s: 0.004,
        },
    )];
    p
}

fn run(window: Option<[f64; 2]>) -> MetricValues {
    let mut m = Metrics::new(params(), window);
    for k in 0..=200 {
        let t = k as f64;
        m.on_state(&state_at(t, alpha(t)));
    }
    m.values()
}

fn get(v: &MetricValues, k: &str) -> f64 {
    v[k].unwrap_or_else(|| panic!("{k} has no value"))
}

#[test]
fn step_response_gives_settling_time_overshoot_and_final_error() {
    let v = run(None);
    assert!((get(&v, "control.overshoot_deg") - 2.0).abs() < 1e-9);
    // The error enters the 1° band at 88.9 s, leaves it at 96.3 s, and stays in from 112.5 s
    // (the first sample in is at 113 s).
    assert!((get(&v, "control.settling_time_s") - 113.0).abs() < 1e-9);
    assert!(get(&v, "control.sail_angle_error_deg") < 1e-9);
    assert!((get(&v, "control.sail_angle_error_max_deg") - 25.0).abs() < 1e-9);
    assert!((get(&v, "control.sail_angle_deg") - 55.0).abs() < 1e-9);
    assert!((get(&v, "control.clock_angle_deg") - 90.0).abs() < 1e-9);
    assert!(get(&v, "control.clock_angle_error_max_deg") < 1e-9);
    assert!((get(&v, "control.sail_angle_change_deg") - 25.0).abs() < 1e-9);
    assert!((get(&v, "control.sail_angle_rate_deg_per_day") - 25.0 / 200.0 * 86400.0).abs() < 1e-6);
    assert_eq!(get(&v, "timing.deadline_misses"), 200.0);
    assert!((get(&v, "stability.tension_main_min_n") - 0.3).abs() < 1e-12);
    assert!((get(&v, "stability.tension_main_max_n") - 0.5).abs() < 1e-12);
    assert!(get(&v, "stability.adjacent_dev_max_deg") < 1e-9);
    assert_eq!(get(&v, "run.control_ticks"), 201.0);
}

#[test]
fn a_window_sees_only_its_samples_and_counts_from_its_start() {
    let v = run(Some([150.0, 200.0]));
    assert_eq!(get(&v, "control.settling_time_s"), 0.0);
    assert!(get(&v, "control.overshoot_deg") < 1e-9);
    assert!(get(&v, "control.sail_angle_error_max_deg") < 1e-9);
    // Cumulative counter 200 at the end, 149 just before the window.
    assert_eq!(get(&v, "timing.deadline_misses"), 51.0);
    assert!((get(&v, "stability.tension_main_min_n") - 0.45).abs() < 1e-12);
    assert_eq!(get(&v, "run.control_ticks"), 51.0);
}

#[test]
fn a_setpoint_change_restarts_settling() {
    let mut p = params();
    p.control.settle_band_deg = 0.95;
    p.control.setpoints.push((
        150.0,
        SetpointDeg {
            sail_angle_deg: 50.0,
            clock_angle_deg: 90.0,
            spin_rate_rad_s: 0.004,
        },
    ));
    let mut m = Metrics::new(p, None);
    for k in 0..=200 {
        let t = k as f64;
        let a = if t < 150.0 {
            alpha(t)
        } else {
            (55.0 - (t - 150.0) / 10.0).max(50.0)
        };
        m.on_state(&state_at(t, a));
    }
    let v = m.values();
    // 55 → 50 at 0.1°/s: within 0.95° of 50 from t = 190.5 s (first sample 191 s), 41 s
    // after the change.
    assert!((get(&v, "control.settling_time_s") - 41.0).abs() < 1e-9);
    assert!(get(&v, "control.overshoot_deg") < 1e-9);
}

#[test]
fn a_sail_that_never_settles_has_no_settling_time() {
    let mut m = Metrics::new(params(), None);
    for k in 0..=50 {
        m.on_state(&state_at(k as f64, 30.0));
    }
    assert_eq!(m.values()["control.settling_time_s"], None);
}

#[test]
fn estimate_errors_are_measured_against_the_state_they_answer() {
    let mut m = Metrics::new(params(), None);
    let s = state_at(0.0, 30.0);
    m.on_state(&s);
    let mut e = Estimate::zeroed();
    e.valid = 1;
    e.source.state_seq = 0;
    let a = 31f64.to_radians();
    e.spin_axis = [a.cos(), a.sin(), 0.0];
    e.sail_angle_rad = a;
    e.spin_rate_rad_s = 0.0041;
    m.on_estimate(&e);
    let v = m.values();
    assert!((get(&v, "estimator.axis_error_max_deg") - 1.0).abs() < 1e-9);
    assert!((get(&v, "estimator.sail_angle_error_max_deg") - 1.0).abs() < 1e-9);
    assert!((get(&v, "estimator.spin_rate_error_max_rad_s") - 1e-4).abs() < 1e-12);
    assert_eq!(get(&v, "estimator.valid_fraction"), 1.0);
}

#[test]
fn energy_and_momentum_drift_are_relative_to_the_first_state() {
    let mut m = Metrics::new(params(), None);
    for (k, (e, l)) in [(100.0, 10.0), (100.1, 10.0), (99.8, 10.02)]
        .iter()
        .enumerate()
    {
        let mut s = state_at(k as f64, 30.0);
        s.energy_internal_j = *e;
        s.angular_momentum_internal_nms = [0.0, 0.0, *l];
        m.on_state(&s);
    }
    let v = m.values();
    assert!((get(&v, "stability.energy_drift_rel") - 2e-3).abs() < 1e-12);
    assert!((get(&v, "stability.momentum_drift_rel") - 2e-3).abs() < 1e-12);
}

#[test]
fn an_estimate_that_overtakes_its_state_is_judged_when_the_state_comes() {
    let mut m = Metrics::new(params(), None);
    let mut e = Estimate::zeroed();
    e.valid = 1;
    e.source.state_seq = 0;
    let a = 32f64.to_radians();
    e.spin_axis = [a.cos(), a.sin(), 0.0];
    e.sail_angle_rad = a;
    e.spin_rate_rad_s = 0.004;
    m.on_estimate(&e);
    assert_eq!(m.values()["estimator.axis_error_max_deg"], Some(0.0));
    m.on_state(&state_at(0.0, 30.0));
    let v = m.values();
    assert!((get(&v, "estimator.axis_error_max_deg") - 2.0).abs() < 1e-9);
    assert!((get(&v, "estimator.sail_angle_error_max_deg") - 2.0).abs() < 1e-9);
}

/// What a report checkpoint costs the bench's loop (`values()` once a simulated second, with
/// the state's cost for scale). A measurement, not a test:
/// `cargo test --release -p esail-bench --lib metrics::tests::values_cost -- --ignored --nocapture`.
#[test]
#[ignore]
fn values_cost() {
    let mut m = Metrics::new(params(), None);
    let started = std::time::Instant::now();
    for k in 0..=2000 {
        let t = k as f64;
        m.on_state(&state_at(t, alpha(t)));
    }
    let per_state = started.elapsed().as_secs_f64() / 2001.0;
    let started = std::time::Instant::now();
    let mut keys = 0;
    for _ in 0..200 {
        keys += m.values().len();
    }
    let per_values = started.elapsed().as_secs_f64() / 200.0;
    println!(
        "on_state {:.2} µs, values() {:.1} µs ({} keys)",
        per_state * 1e6,
        per_values * 1e6,
        keys / 200
    );
}
