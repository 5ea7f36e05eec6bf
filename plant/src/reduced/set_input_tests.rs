//! `ReducedPlant::set_input` (the plant process's path, inputs already validated) drives the
//! disc exactly as `apply` (a bus `Command`) with the same in-limit values, and the solar
//! wind speed override scales the voltage torque.

use super::{ReducedPlant, ReducedPlantConfig};
use crate::math::DVec3;
use esail_bus::{Command, MAX_MAIN_TETHERS, PlantState, actuators};

fn command(n: usize) -> Command {
    let mut c = Command::zeroed();
    c.n_main = n as u32;
    c.actuators = actuators::THRUST | actuators::VOLTAGE | actuators::HUB_TORQUE;
    for i in 0..n {
        let a = i as f64;
        c.ru_force_n[i] = [1e-3 * a.sin(), 2e-3 * a.cos(), 4e-3 * (0.5 * a).sin()];
        c.voltage_v[i] = 20e3 + 5e3 * (2.0 * a).cos();
    }
    c.hub_torque_nm = [1e-3, -2e-3, 5e-4];
    c
}

#[test]
fn set_input_is_bit_identical_to_apply_within_the_limits() {
    let cfg = ReducedPlantConfig::default();
    let n = cfg.model.n_main;
    let c = command(n);
    let mut by_command = ReducedPlant::new(&cfg).unwrap();
    assert!(by_command.apply(&c));
    let mut by_input = ReducedPlant::new(&cfg).unwrap();
    let forces: Vec<DVec3> = (0..n).map(|i| DVec3::from_array(c.ru_force_n[i])).collect();
    by_input.set_input(
        &forces,
        &c.voltage_v[..n],
        DVec3::from_array(c.hub_torque_nm),
    );
    for _ in 0..200 {
        by_command.step().unwrap();
        by_input.step().unwrap();
    }
    assert_eq!(by_command.euler(), by_input.euler());
    assert_eq!(by_command.euler_rate(), by_input.euler_rate());
    // The input really acted: the attitude left its torque-free course.
    let mut free = ReducedPlant::new(&cfg).unwrap();
    for _ in 0..200 {
        free.step().unwrap();
    }
    assert!((free.euler() - by_input.euler()).length() > 1e-9);
}

#[test]
fn missing_tethers_get_no_force_and_the_baseline_voltage() {
    let cfg = ReducedPlantConfig::default();
    let mut plant = ReducedPlant::new(&cfg).unwrap();
    plant.set_input(&[DVec3::new(0.0, 0.0, 1e-3)], &[30e3], DVec3::ZERO);
    let mut state = Box::new(PlantState::zeroed());
    plant.write_state(&mut state);
    assert_eq!(state.ru_force_applied_n[0], [0.0, 0.0, 1e-3]);
    assert_eq!(state.voltage_applied_v[0], 30e3);
    for i in 1..cfg.model.n_main {
        assert_eq!(state.ru_force_applied_n[i], [0.0; 3]);
        assert_eq!(state.voltage_applied_v[i], cfg.model.baseline_voltage_v);
    }
    assert_eq!(state.voltage_applied_v[MAX_MAIN_TETHERS - 1], 0.0);
}

#[test]
fn wind_override_scales_the_voltage_torque_and_clears() {
    let cfg = ReducedPlantConfig::default();
    let n = cfg.model.n_main;
    // A voltage pattern with a net transverse torque (cos of the azimuth).
    let voltages: Vec<f64> = (0..n)
        .map(|i| 20e3 + 10e3 * (std::f64::consts::TAU * i as f64 / n as f64).cos())
        .collect();
    let deflection = |speed: Option<f64>| {
        let mut p = ReducedPlant::new(&cfg).unwrap();
        let mut free = ReducedPlant::new(&cfg).unwrap();
        p.set_solar_wind_speed(speed);
        p.set_input(&[], &voltages, DVec3::ZERO);
        for _ in 0..50 {
            p.step().unwrap();
            free.step().unwrap();
        }
        (p.euler_rate() - free.euler_rate()).length()
    };
    let base = deflection(None);
    let doubled = deflection(Some(2.0 * cfg.model.solar_wind_speed_m_s));
    // The `simplified` force is linear in the wind speed; over 5 s the response is linear.
    assert!(base > 0.0);
    assert!((doubled / base - 2.0).abs() < 1e-3, "{doubled} / {base}");
    let mut p = ReducedPlant::new(&cfg).unwrap();
    p.set_solar_wind_speed(Some(1.0));
    p.set_solar_wind_speed(None);
    let mut state = Box::new(PlantState::zeroed());
    p.write_state(&mut state);
    assert_eq!(state.solar_wind_speed_m_s, cfg.model.solar_wind_speed_m_s);
}
