//! Torque → thrust and torque → voltage mappings: exact without saturation, scaled as a
//! whole (direction kept) with it.

mod common;

use common::estimate_at;
use esail_bus::{Command, actuators};
use esail_controllers::config::{Limits, SailModel};
use esail_controllers::geometry::SailGeometry;
use esail_controllers::mapping::{
    thrust_torque, torque_to_thrust, torque_to_voltage, voltage_torque,
};
use glam::DVec3;

fn geometry(sail_deg: f64, clock_deg: f64) -> SailGeometry {
    let mut g = SailGeometry::default();
    assert!(g.update(&estimate_at(sail_deg, clock_deg)));
    g
}

fn sp_torque(g: &SailGeometry, tau_sp: DVec3) -> DVec3 {
    g.c_s_sp * tau_sp
}

#[test]
fn thrust_reproduces_the_torque_exactly_and_matches_the_study_formula() {
    let g = geometry(30.0, 90.0);
    let limits = Limits::default();
    for tau_sp in [
        DVec3::new(100.0, 0.0, 0.0),
        DVec3::new(-50.0, 80.0, 0.0),
        DVec3::new(30.0, -20.0, 90.0),
    ] {
        let mut cmd = Box::new(Command::zeroed());
        let m = torque_to_thrust(&g, sp_torque(&g, tau_sp), &limits, &mut cmd);
        assert!(!m.saturated && m.scale == 1.0);
        assert_eq!(cmd.actuators, actuators::THRUST);
        let realised = thrust_torque(g.levers(), &cmd);
        assert!(
            (realised - sp_torque(&g, tau_sp)).length() < 1e-9 * tau_sp.length(),
            "{realised}"
        );
        // F_i = (2/(N L))(τx sin θi − τy cos θi) n + τz/(N L) t̂_i.
        let (nl, l) = (12.0 * 1e4, 1e4);
        for (i, b) in g.levers().iter().enumerate() {
            let b_sp = g.c_s_sp.transpose() * *b;
            let th = b_sp.y.atan2(b_sp.x);
            let f_n = 2.0 / nl * (tau_sp.x * th.sin() - tau_sp.y * th.cos());
            let expected = g.n * f_n + g.tangential(i) * (tau_sp.z / nl);
            assert!(
                (DVec3::from_array(cmd.ru_force_n[i]) - expected).length() < 1e-12,
                "unit {i}"
            );
            assert!((b.length() - l).abs() < 1e-6);
        }
    }
}

#[test]
fn thrust_is_exact_on_an_irregular_measured_geometry() {
    let mut est = estimate_at(45.0, 45.0);
    // Cone some units and move others: the mapping uses the measured lever arms.
    let n = DVec3::from_array(est.spin_axis);
    for (i, b) in est.ru_pos_rel_hub_m[..12].iter_mut().enumerate() {
        let lever = DVec3::from_array(*b)
            + n * (60.0 * i as f64 - 200.0)
            + DVec3::new(30.0, -10.0, 5.0) * i as f64;
        *b = lever.to_array();
    }
    let mut g = SailGeometry::default();
    assert!(g.update(&est));
    let tau = DVec3::new(120.0, -40.0, 300.0);
    let mut cmd = Box::new(Command::zeroed());
    let m = torque_to_thrust(&g, tau, &Limits::default(), &mut cmd);
    assert!(!m.saturated);
    assert!((thrust_torque(g.levers(), &cmd) - tau).length() < 1e-9 * tau.length());
}

#[test]
fn thrust_saturation_scales_the_torque_keeping_its_direction() {
    let g = geometry(30.0, 90.0);
    let limits = Limits::default();
    let tau = sp_torque(&g, DVec3::new(2000.0, -500.0, 300.0)); // beyond N L F_max / 2 = 600 N·m
    let mut cmd = Box::new(Command::zeroed());
    let m = torque_to_thrust(&g, tau, &limits, &mut cmd);
    assert!(m.saturated && m.scale < 1.0);
    let peak = (0..12)
        .map(|i| DVec3::from_array(cmd.ru_force_n[i]).length())
        .fold(0.0, f64::max);
    assert!((peak - limits.ru_force_n).abs() < 1e-15, "peak {peak}");
    let realised = thrust_torque(g.levers(), &cmd);
    assert!((realised - tau * m.scale).length() < 1e-9 * tau.length());
    assert!(realised.normalize().dot(tau.normalize()) > 1.0 - 1e-12);
}

#[test]
fn voltage_reproduces_the_transverse_torque_with_a_sinusoid_about_20_kv() {
    let model = SailModel::default();
    let limits = Limits::default();
    for (sail, clock) in [(30.0, 90.0), (45.0, 45.0), (0.0, 0.0)] {
        let g = geometry(sail, clock);
        let tau = sp_torque(&g, DVec3::new(40.0, -25.0, 0.0));
        let mut cmd = Box::new(Command::zeroed());
        let m = torque_to_voltage(&g, tau, &model, &limits, &mut cmd);
        assert!(!m.saturated, "{sail}/{clock}");
        assert_eq!(cmd.actuators, actuators::VOLTAGE);
        let sun = DVec3::from_array(estimate_at(sail, clock).hub_pos_helio_m);
        let realised = voltage_torque(g.levers(), &cmd, &model, sun);
        let transverse = realised - g.n * realised.dot(g.n);
        assert!(
            (transverse - tau).length() < 1e-9 * tau.length(),
            "{sail}/{clock}: {transverse} vs {tau}"
        );
        // Sinusoidal: ΔV_i = a sin θ_i + b cos θ_i, mean zero, about the 20 kV baseline.
        let dv: Vec<f64> = cmd.voltage_v[..12].iter().map(|v| v - 20e3).collect();
        assert!(dv.iter().sum::<f64>().abs() < 1e-6);
        let theta: Vec<f64> = (0..12)
            .map(|i| {
                let b = g.c_s_sp.transpose() * g.lever_m[i];
                b.y.atan2(b.x)
            })
            .collect();
        let a: f64 = dv.iter().zip(&theta).map(|(v, t)| v * t.sin()).sum::<f64>() / 6.0;
        let b: f64 = dv.iter().zip(&theta).map(|(v, t)| v * t.cos()).sum::<f64>() / 6.0;
        for (v, t) in dv.iter().zip(&theta) {
            assert!((v - (a * t.sin() + b * t.cos())).abs() < 1e-6 * (a.abs() + b.abs()));
        }
        assert!(cmd.voltage_v[..12].iter().all(|v| *v > 1e3 && *v < 40e3));
    }
}

#[test]
fn voltage_saturation_keeps_the_direction_and_reaches_one_limit() {
    let model = SailModel::default();
    let limits = Limits::default();
    let g = geometry(30.0, 90.0);
    let tau = sp_torque(&g, DVec3::new(400.0, 300.0, 0.0));
    let mut cmd = Box::new(Command::zeroed());
    let m = torque_to_voltage(&g, tau, &model, &limits, &mut cmd);
    assert!(m.saturated && m.scale < 1.0);
    let v = &cmd.voltage_v[..12];
    let (lo, hi) = v
        .iter()
        .fold((f64::MAX, f64::MIN), |(lo, hi), x| (lo.min(*x), hi.max(*x)));
    // Symmetric sinusoid about 20 kV: the low side reaches V_w = 1 kV first (19 kV below).
    assert!((lo - 1e3).abs() < 1e-6 && hi < 40e3 + 1e-9, "{lo} {hi}");
    let sun = DVec3::from_array(estimate_at(30.0, 90.0).hub_pos_helio_m);
    let realised = voltage_torque(g.levers(), &cmd, &model, sun);
    let transverse = realised - g.n * realised.dot(g.n);
    assert!((transverse - tau * m.scale).length() < 1e-9 * tau.length());
}

#[test]
fn voltage_cannot_tilt_a_sail_edge_on_to_the_wind() {
    // The transverse torque per volt is ∝ cos α: near α = 90° no voltage within the limits
    // meets the demand; the mapping saturates and stays within the limits.
    let g = geometry(89.999, 90.0);
    let mut cmd = Box::new(Command::zeroed());
    let m = torque_to_voltage(
        &g,
        sp_torque(&g, DVec3::new(10.0, 0.0, 0.0)),
        &SailModel::default(),
        &Limits::default(),
        &mut cmd,
    );
    assert!(m.saturated);
    assert!(cmd.voltage_v[..12].iter().all(|v| (v - 20e3).abs() <= 20e3));
}
