//! The sail-angle PD law (physics.md 7.1–7.4) on the reduced-order model.

mod common;

use common::{Loop, estimate_at, run_attitude, setpoint_deg};
use esail_bus::{Command, actuators};
use esail_controllers::mapping::thrust_torque;
use esail_controllers::{ControlLaw, LawConfig, SailAnglePdLaw, law_by_name};
use esail_geometry::frames;
use esail_plant::reduced::ReducedPlantConfig;
use glam::DVec3;

const DAY_S: f64 = 86_400.0;

#[test]
fn forces_are_normal_signed_by_side_and_tilt_towards_the_target() {
    let est = estimate_at(30.0, 90.0);
    let mut law = SailAnglePdLaw::new(&LawConfig::default());
    let mut cmd = Box::new(Command::zeroed());
    law.compute(&est, &setpoint_deg(10.0, 90.0), &mut cmd);
    assert_eq!(cmd.actuators, actuators::THRUST);
    let n = DVec3::from_array(est.spin_axis);
    let u = 0.01 * 20f64.to_radians(); // k_p e
    let (mut plus, mut minus) = (0, 0);
    for i in 0..12 {
        let f = DVec3::from_array(cmd.ru_force_n[i]);
        assert!(
            (f.length() - u).abs() < 1e-9 || f.length() == 0.0,
            "unit {i}: {f}"
        );
        assert!((f - n * f.dot(n)).length() < 1e-15, "along n");
        plus += (f.dot(n) > 0.0) as usize;
        minus += (f.dot(n) < 0.0) as usize;
    }
    assert_eq!(plus, minus, "as many units push each way");
    assert!(plus >= 5);
    // dh/dt = τ must move n towards n_d.
    let c_s_o = frames::orbital_frame(DVec3::from_array(est.hub_pos_helio_m)).unwrap();
    let n_d = c_s_o * frames::axis_from_sail_clock(10f64.to_radians(), 90f64.to_radians());
    let levers: Vec<DVec3> = (0..12)
        .map(|i| DVec3::from_array(est.ru_pos_rel_hub_m[i]))
        .collect();
    let tau = thrust_torque(&levers, &cmd);
    assert!(tau.dot(n_d - n * n.dot(n_d)) > 0.99 * tau.length() * (n_d - n * n.dot(n_d)).length());
}

#[test]
fn saturates_at_the_force_limit() {
    let est = estimate_at(30.0, 90.0);
    let mut cfg = LawConfig::default();
    cfg.pd.k_p = 1.0; // 0.35 N wanted
    let mut law = SailAnglePdLaw::new(&cfg);
    let mut cmd = Box::new(Command::zeroed());
    law.compute(&est, &setpoint_deg(10.0, 90.0), &mut cmd);
    assert_eq!(cmd.saturated, 1);
    assert_eq!(law.saturated_ticks(), 1);
    assert!((DVec3::from_array(cmd.ru_force_n[3]).length() - 0.01).abs() < 1e-15);
}

fn run(k_p: f64, k_d: f64, damping: f64) -> common::Outcome {
    let mut cfg = LawConfig::default();
    cfg.pd.k_p = k_p;
    cfg.pd.k_d = k_d;
    cfg.pd.nutation_damping_nms = damping;
    let plant = ReducedPlantConfig {
        dt_s: 0.5,
        ..Default::default()
    };
    let mut lp = Loop::new(&plant, law_by_name("pd", &cfg).unwrap(), 2);
    let out = run_attitude(&mut lp, &setpoint_deg(10.0, 90.0), 2.0 * DAY_S, 0.5);
    println!("PD ({k_p}, {k_d}, c = {damping}): {out:?}");
    out
}

#[test]
fn pd_takes_the_sail_from_30_to_10_degrees_and_higher_gain_is_faster() {
    // The study's two gain sets (tethers uncharged, remote-unit thrust).
    let slow = run(0.01, 0.015, 2e6);
    let fast = run(0.015, 0.015, 2e6);
    for out in [slow, fast] {
        assert!(out.settle_time_s.is_some(), "{out:?}");
        assert!((out.final_sail_deg - 10.0).abs() < 0.5);
        assert!(out.overshoot_deg < 0.5);
        assert!((out.final_clock_deg - 90.0).abs() < 2.0);
    }
    assert!(fast.settle_time_s.unwrap() < slow.settle_time_s.unwrap());
}

#[test]
fn without_nutation_damping_the_pointing_law_lets_nutation_grow() {
    // The study's law as written on a rigid sail: the nutation mode grows at K/h, the rate
    // at which the axis converges, and takes over before the target is held.
    let undamped = run(0.01, 0.015, 0.0);
    assert!(
        undamped.settle_time_s.is_none() || undamped.overshoot_deg > 1.0,
        "{undamped:?}"
    );
}
