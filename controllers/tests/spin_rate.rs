//! The spin-rate law (physics.md §7): tangential forces, saturation, closed loop.

mod common;

use common::Loop;
use esail_bus::{Command, actuators};
use esail_controllers::{ControlLaw, LawConfig, Setpoint, SpinRateLaw, law_by_name};
use esail_plant::reduced::ReducedPlantConfig;
use glam::DVec3;

fn setpoint(spin: f64) -> Setpoint {
    Setpoint {
        spin_rate_rad_s: spin,
        ..Setpoint::default()
    }
}

/// An estimate of the reduced plant's initial state (α = 30°, δ = 90°, Ω = 0.004 rad/s).
fn first_estimate() -> Loop {
    let law = law_by_name("spin-rate", &LawConfig::default()).unwrap();
    let mut lp = Loop::new(&ReducedPlantConfig::default(), law, 10);
    lp.tick(&setpoint(0.004));
    lp
}

#[test]
fn forces_are_tangential_and_proportional_to_the_rate_error() {
    let mut lp = first_estimate();
    let mut law = SpinRateLaw::new(&LawConfig::default());
    let mut cmd = Box::new(Command::zeroed());
    law.compute(&lp.estimate, &setpoint(0.0042), &mut cmd);
    assert_eq!(cmd.actuators, actuators::THRUST);
    assert_eq!(cmd.n_main, 12);
    assert_eq!(cmd.saturated, 0);
    let n = DVec3::from_array(lp.estimate.spin_axis);
    let mut torque = DVec3::ZERO;
    for i in 0..12 {
        let f = DVec3::from_array(cmd.ru_force_n[i]);
        let b = DVec3::from_array(lp.estimate.ru_pos_rel_hub_m[i]);
        assert!(
            (f.length() - 10.0 * 0.0002).abs() < 1e-12,
            "k_t ΔΩ: {}",
            f.length()
        );
        assert!(
            f.dot(n).abs() < 1e-15 && f.dot(b).abs() < 1e-9,
            "tangential"
        );
        torque += b.cross(f);
    }
    // Spin-up: the torque is along +n, magnitude N L F.
    assert!(
        (torque.dot(n) - 12.0 * 1e4 * 0.002).abs() < 1e-6,
        "{torque}"
    );
    assert!((torque - n * torque.dot(n)).length() < 1e-6);
    // Spin-down reverses the forces.
    law.compute(&lp.estimate, &setpoint(0.0038), &mut cmd);
    assert!(
        DVec3::from_array(cmd.ru_force_n[0])
            .dot(DVec3::from_array(lp.estimate.ru_pos_rel_hub_m[1]))
            < 0.0
    );
    lp.tick(&setpoint(0.004));
}

#[test]
fn saturates_at_the_force_limit_and_counts() {
    let lp = first_estimate();
    let mut law = SpinRateLaw::new(&LawConfig::default());
    let mut cmd = Box::new(Command::zeroed());
    law.compute(&lp.estimate, &setpoint(0.0045), &mut cmd); // 10 × 5e-4 = 0.005 N: inside
    assert_eq!((cmd.saturated, law.saturated_ticks()), (0, 0));
    for k in 1..=3 {
        law.compute(&lp.estimate, &setpoint(0.006), &mut cmd); // 0.02 N wanted
        assert_eq!(cmd.saturated, 1);
        assert_eq!(law.saturated_ticks(), k);
        for i in 0..12 {
            assert!((DVec3::from_array(cmd.ru_force_n[i]).length() - 0.01).abs() < 1e-15);
        }
    }
    law.reset();
    assert_eq!(law.saturated_ticks(), 0);
}

#[test]
fn hub_torque_term_when_the_estimate_carries_a_hub_rate() {
    let lp = first_estimate();
    let mut law = SpinRateLaw::new(&LawConfig::default());
    let mut cmd = Box::new(Command::zeroed());
    law.compute(&lp.estimate, &setpoint(0.0045), &mut cmd);
    assert_eq!(
        cmd.actuators & actuators::HUB_TORQUE,
        0,
        "lumped hub: no hub torque"
    );
    let mut estimate = lp.estimate;
    estimate.hub_rate_valid = 1;
    let tilted = DVec3::new(0.0, 0.6, 0.8);
    estimate.hub_axis = tilted.to_array();
    estimate.hub_angular_velocity_hub_rad_s = [1e-5, -2e-5, 0.0044];
    law.compute(&estimate, &setpoint(0.0045), &mut cmd);
    assert_eq!(cmd.actuators, actuators::THRUST | actuators::HUB_TORQUE);
    let torque = DVec3::from_array(cmd.hub_torque_nm);
    assert!(
        (torque - tilted * (10.0 * 1e-4)).length() < 1e-15,
        "k_c (Ω_des − Ω_hub) about the hub axis, transverse rates ignored: {torque}"
    );
    estimate.hub_angular_velocity_hub_rad_s = [0.0; 3];
    law.compute(&estimate, &setpoint(0.0045), &mut cmd);
    let torque = DVec3::from_array(cmd.hub_torque_nm);
    assert!(
        (torque - tilted * 0.01).length() < 1e-15,
        "saturated at 0.01 N·m"
    );
    assert_eq!(cmd.saturated, 1);
    // A corrupt hub reading disables the hub term; the thrust term still acts.
    estimate.hub_angular_velocity_hub_rad_s = [0.0, 0.0, f64::NAN];
    law.compute(&estimate, &setpoint(0.0045), &mut cmd);
    assert_eq!(cmd.actuators, actuators::THRUST);
}

#[test]
fn invalid_estimate_commands_nothing() {
    let mut lp = first_estimate();
    lp.estimate.valid = 0;
    let mut law = SpinRateLaw::new(&LawConfig::default());
    let mut cmd = Box::new(Command::zeroed());
    cmd.ru_force_n[0] = [1.0; 3];
    law.compute(&lp.estimate, &setpoint(0.0045), &mut cmd);
    assert_eq!(cmd.actuators, 0);
    assert_eq!(cmd.ru_force_n[0], [0.0; 3]);
}

#[test]
fn closed_loop_reaches_the_study_spin_rate() {
    // Time constant I_z / (k_t N L) ≈ 3.5e9 / 1.2e6 ≈ 2900 s; 6 h is about 7 of them.
    let law = law_by_name("spin-rate", &LawConfig::default()).unwrap();
    let mut lp = Loop::new(&ReducedPlantConfig::default(), law, 10);
    let target = setpoint(0.0045);
    let mut last = 0.0;
    for _ in 0..(6 * 3600) {
        lp.tick(&target);
        assert!(
            lp.estimate.spin_rate_rad_s >= last - 1e-12,
            "monotone spin-up"
        );
        last = lp.estimate.spin_rate_rad_s;
    }
    assert!((last - 0.0045).abs() < 1e-5, "spin rate {last}");
    // Spin-up about n leaves the spin axis where it was: sail angle drifts only with the
    // orbit (−0.9856°/day at δ = 90°).
    let (alpha, _) = lp.plant.sail_clock();
    assert!(
        (alpha.to_degrees() - (30.0 - 0.9856 / 4.0)).abs() < 0.02,
        "{}",
        alpha.to_degrees()
    );
}
