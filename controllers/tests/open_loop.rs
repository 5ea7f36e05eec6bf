//! The open-loop law: schedules, limits, and a constant torque on the reduced-order model.

mod common;

use common::{Loop, estimate_at, setpoint_deg};
use esail_bus::{Command, actuators};
use esail_controllers::config::OpenLoopSegment;
use esail_controllers::mapping::thrust_torque;
use esail_controllers::{ControlLaw, LawConfig, OpenLoopLaw, law_by_name};
use esail_plant::reduced::ReducedPlantConfig;
use glam::DVec3;

fn schedule() -> LawConfig {
    let text = r#"
law = "open-loop"
[[open-loop]]
start-s = 100.0
tangential-force-n = 0.002
voltage-v = 25000.0
[[open-loop]]
start-s = 200.0
torque-sp-nm = [100.0, 0.0, 0.0]
hub-torque-nm = [0.0, 0.0, 0.5]
"#;
    LawConfig::from_toml_str(text, "inline").unwrap()
}

#[test]
fn segments_switch_at_their_start_times() {
    let mut est = estimate_at(30.0, 90.0);
    let mut law = OpenLoopLaw::new(&schedule());
    let mut cmd = Box::new(Command::zeroed());
    est.header.sim_time_s = 50.0;
    law.compute(&est, &setpoint_deg(30.0, 90.0), &mut cmd);
    assert_eq!(cmd.actuators, 0, "before the first segment: nothing");

    est.header.sim_time_s = 150.0;
    law.compute(&est, &setpoint_deg(30.0, 90.0), &mut cmd);
    assert_eq!(cmd.actuators, actuators::THRUST | actuators::VOLTAGE);
    assert!(cmd.voltage_v[..12].iter().all(|v| *v == 25e3));
    let n = DVec3::from_array(est.spin_axis);
    for i in 0..12 {
        let f = DVec3::from_array(cmd.ru_force_n[i]);
        let b = DVec3::from_array(est.ru_pos_rel_hub_m[i]);
        assert!((f.length() - 0.002).abs() < 1e-15 && f.dot(b).abs() < 1e-9);
        assert!(b.cross(f).dot(n) > 0.0, "counter-clockwise");
    }

    est.header.sim_time_s = 250.0;
    law.compute(&est, &setpoint_deg(30.0, 90.0), &mut cmd);
    assert_eq!(cmd.actuators, actuators::THRUST | actuators::HUB_TORQUE);
    assert_eq!(cmd.hub_torque_nm, [0.0, 0.0, 0.01], "clamped to 0.01 N·m");
    assert_eq!(cmd.saturated, 1);
    let levers: Vec<DVec3> = (0..12)
        .map(|i| DVec3::from_array(est.ru_pos_rel_hub_m[i]))
        .collect();
    let tau = thrust_torque(&levers, &cmd);
    assert!((tau.length() - 100.0).abs() < 1e-6, "{tau}");
    assert_eq!(law.saturated_ticks(), 1);
}

#[test]
fn bad_schedules_are_refused_with_the_key() {
    let err = LawConfig::from_toml_str(
        "[[open-loop]]\nstart-s = 10.0\n[[open-loop]]\nstart-s = 5.0\n",
        "f.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("open-loop.start-s"), "{err}");
    let err = LawConfig::from_toml_str("[[open-loop]]\nvoltage = 1.0\n", "f.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("f.toml") && err.contains("voltage"), "{err}");
}

#[test]
fn constant_open_loop_torque_precesses_the_reduced_sail_at_tau_over_iz_omega() {
    let cfg = LawConfig {
        open_loop: vec![OpenLoopSegment {
            torque_sp_nm: Some([100.0, 0.0, 0.0]),
            ..Default::default()
        }],
        ..Default::default()
    };
    let plant = ReducedPlantConfig {
        dt_s: 0.5,
        ..Default::default()
    };
    let mut lp = Loop::new(&plant, law_by_name("open-loop", &cfg).unwrap(), 2);
    let sp = setpoint_deg(30.0, 90.0);
    lp.tick(&sp);
    let n0 = lp.plant.spin_axis_s();
    while lp.plant.time_s() < 4.0 * 3600.0 {
        lp.tick(&sp);
    }
    let rate = n0.angle_between(lp.plant.spin_axis_s()) / (lp.plant.time_s() - 1.0);
    let m = lp.plant.model();
    let expected = 100.0 / (m.axial_inertia_kg_m2 * m.spin_rate_rad_s);
    assert!((rate / expected - 1.0).abs() < 0.01, "{rate} vs {expected}");
}
