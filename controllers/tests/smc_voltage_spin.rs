//! The combined law `smc-voltage-spin`: the sliding-mode law on the tether voltages and the
//! spin-rate law on the remote-unit thrusters. The split of the actuators, the direction of
//! the thrust (a torque along the spin axis only), its limits, and on the reduced-order plant
//! that it holds the spin rate where the voltage SMC alone spins the sail up.

mod common;

use common::{Loop, estimate_at, setpoint_deg};
use esail_bus::{Command, Estimate, actuators};
use esail_controllers::config::GyroscopicTerm;
use esail_controllers::{
    Actuation, ControlLaw, LawConfig, LawError, Setpoint, SlidingModeLaw, SmcVoltageSpinLaw,
    law_by_name,
};
use esail_plant::reduced::ReducedPlantConfig;
use glam::DVec3;

/// The shipped voltage SMC options (study-7.2-smc-1-voltage.toml).
fn config() -> LawConfig {
    let mut cfg = LawConfig {
        law: "smc-voltage-spin".into(),
        actuation: Actuation::Voltage,
        ..Default::default()
    };
    cfg.smc.gyroscopic_term = GyroscopicTerm::Reference;
    cfg.smc.control_psi = false;
    cfg.smc.rate_filter_s = 50.0;
    cfg.smc.k2 = [6e-4; 3];
    cfg
}

fn with_spin(spin_rad_s: f64) -> Setpoint {
    Setpoint {
        spin_rate_rad_s: spin_rad_s,
        ..setpoint_deg(55.0, 90.0)
    }
}

/// Σ b_i × F_i of the command's remote-unit forces, N·m, S axes.
fn thrust_torque(estimate: &Estimate, cmd: &Command) -> DVec3 {
    (0..cmd.n_main as usize)
        .map(|i| {
            DVec3::from_array(estimate.ru_pos_rel_hub_m[i])
                .cross(DVec3::from_array(cmd.ru_force_n[i]))
        })
        .sum()
}

fn peak_force(cmd: &Command) -> f64 {
    cmd.ru_force_n[..cmd.n_main as usize]
        .iter()
        .map(|f| DVec3::from_array(*f).length())
        .fold(0.0, f64::max)
}

#[test]
fn voltages_are_the_smc_law_and_the_thrust_a_torque_along_the_spin_axis() {
    let estimate = estimate_at(30.0, 90.0);
    let cfg = config();
    let setpoint = with_spin(estimate.spin_rate_rad_s + 2e-4);
    let mut combined = SmcVoltageSpinLaw::new(&cfg).unwrap();
    let mut smc = SlidingModeLaw::new(&cfg);
    let (mut cmd, mut alone) = (Box::new(Command::zeroed()), Box::new(Command::zeroed()));
    combined.compute(&estimate, &setpoint, &mut cmd);
    smc.compute(&estimate, &setpoint, &mut alone);
    assert_eq!(cmd.actuators, actuators::VOLTAGE | actuators::THRUST);
    assert_eq!(alone.actuators, actuators::VOLTAGE);
    // The attitude actuator is the SMC law's, bit for bit, and far from its baseline.
    assert_eq!(cmd.voltage_v, alone.voltage_v);
    let spread = cmd.voltage_v[..12]
        .iter()
        .fold(0.0f64, |m, v| m.max((v - 20e3).abs()));
    assert!(spread > 1e3, "the SMC modulates the voltages: {spread} V");
    assert_eq!(
        cmd.hub_torque_nm, [0.0; 3],
        "a lumped hub gets no hub torque"
    );
    assert_eq!(cmd.saturated, 0);
    // Every unit: k_t ΔΩ tangentially; the torque is axial, k_t ΔΩ Σ‖b⊥‖.
    let n = DVec3::from_array(estimate.spin_axis);
    let mut radius_sum = 0.0;
    for i in 0..12 {
        let b = DVec3::from_array(estimate.ru_pos_rel_hub_m[i]);
        let f = DVec3::from_array(cmd.ru_force_n[i]);
        let tangent = n.cross(b).normalize();
        assert!((f.dot(tangent) - 10.0 * 2e-4).abs() < 1e-12, "{f}");
        radius_sum += (b - n * b.dot(n)).length();
    }
    let torque = thrust_torque(&estimate, &cmd);
    assert!(
        (torque.dot(n) - 10.0 * 2e-4 * radius_sum).abs() < 1e-9,
        "{torque}"
    );
    assert!((torque - n * torque.dot(n)).length() < 1e-9, "{torque}");
    // Spinning too fast: the torque reverses.
    combined.compute(
        &estimate,
        &with_spin(estimate.spin_rate_rad_s - 2e-4),
        &mut cmd,
    );
    assert!(thrust_torque(&estimate, &cmd).dot(n) < 0.0);
}

#[test]
fn no_thrust_at_the_target_spin_rate() {
    let estimate = estimate_at(30.0, 90.0);
    let mut law = SmcVoltageSpinLaw::new(&config()).unwrap();
    let mut cmd = Box::new(Command::zeroed());
    law.compute(&estimate, &with_spin(estimate.spin_rate_rad_s), &mut cmd);
    assert_eq!(cmd.actuators & actuators::VOLTAGE, actuators::VOLTAGE);
    assert!(cmd.ru_force_n.iter().flatten().all(|f| *f == 0.0));
    assert_eq!(law.saturated_ticks(), 0);
}

#[test]
fn the_torque_stays_axial_when_the_tethers_cone_unevenly() {
    // Units lifted by different heights along n: tangential forces alone (the study's 6.2)
    // would leave a transverse torque Σ (b_i·n)(n × t_i) F that tilts the sail.
    let mut estimate = estimate_at(30.0, 90.0);
    let n = DVec3::from_array(estimate.spin_axis);
    for i in 0..12 {
        let lift = 150.0 * (i as f64 * 0.7).sin() + 40.0;
        let b = DVec3::from_array(estimate.ru_pos_rel_hub_m[i]) + n * lift;
        estimate.ru_pos_rel_hub_m[i] = b.to_array();
    }
    let mut law = SmcVoltageSpinLaw::new(&config()).unwrap();
    let mut cmd = Box::new(Command::zeroed());
    law.compute(
        &estimate,
        &with_spin(estimate.spin_rate_rad_s + 3e-4),
        &mut cmd,
    );
    let torque = thrust_torque(&estimate, &cmd);
    let axial = torque.dot(n);
    assert!(axial > 30.0, "{axial}");
    assert!((torque - n * axial).length() < 1e-9 * axial, "{torque}");
    let leak: DVec3 = (0..12)
        .map(|i| {
            let b = DVec3::from_array(estimate.ru_pos_rel_hub_m[i]);
            b.cross(n.cross(b).normalize() * 3e-3)
        })
        .sum();
    assert!(
        (leak - n * leak.dot(n)).length() > 1.0,
        "the uncorrected form would leak: {leak}"
    );
}

#[test]
fn the_thrust_saturates_at_the_force_limit_keeping_its_direction() {
    let estimate = estimate_at(30.0, 90.0);
    let mut cfg = config();
    cfg.limits.ru_force_n = 0.004;
    let mut law = SmcVoltageSpinLaw::new(&cfg).unwrap();
    let mut cmd = Box::new(Command::zeroed());
    let n = DVec3::from_array(estimate.spin_axis);
    for k in 1..=2 {
        // 10 × 1e-3 = 0.01 N wanted per unit.
        law.compute(
            &estimate,
            &with_spin(estimate.spin_rate_rad_s + 1e-3),
            &mut cmd,
        );
        assert_eq!((cmd.saturated, law.saturated_ticks()), (1, k));
        assert!(
            (peak_force(&cmd) - 0.004).abs() < 1e-15,
            "{}",
            peak_force(&cmd)
        );
        let torque = thrust_torque(&estimate, &cmd);
        assert!((torque - n * torque.dot(n)).length() < 1e-9, "{torque}");
    }
    assert!(cmd.voltage_v[..12].iter().all(|v| (0.0..=40e3).contains(v)));
    law.compute(
        &estimate,
        &with_spin(estimate.spin_rate_rad_s + 1e-4),
        &mut cmd,
    );
    assert_eq!((cmd.saturated, law.saturated_ticks()), (0, 2));
}

#[test]
fn an_invalid_estimate_commands_nothing() {
    let mut estimate = estimate_at(30.0, 90.0);
    estimate.valid = 0;
    let mut law = SmcVoltageSpinLaw::new(&config()).unwrap();
    let mut cmd = Box::new(Command::zeroed());
    law.compute(&estimate, &with_spin(0.0045), &mut cmd);
    assert_eq!(cmd.actuators, 0);
    let mut estimate = estimate_at(30.0, 90.0);
    estimate.spin_rate_rad_s = f64::NAN;
    law.compute(&estimate, &with_spin(0.0045), &mut cmd);
    assert_eq!(
        cmd.actuators & actuators::THRUST,
        0,
        "no thrust from a NaN rate"
    );
}

#[test]
fn thrust_actuation_is_refused_with_the_key_named() {
    let err = law_by_name("smc-voltage-spin", &LawConfig::default())
        .err()
        .expect("refused");
    assert!(
        matches!(
            err,
            LawError::Incompatible {
                key: "actuation",
                ..
            }
        ),
        "{err:?}"
    );
    let text = err.to_string();
    assert!(
        text.contains("actuation") && text.contains("voltage"),
        "{text}"
    );
    let toml = "law = \"smc-voltage-spin\"\nactuation = \"voltage\"\n[spin-rate]\nk-t = 20.0\n";
    let cfg = LawConfig::from_toml_str(toml, "inline").unwrap();
    assert_eq!(cfg.build().unwrap().name(), "smc-voltage-spin");
}

/// The reduced plant's spin rate at the start and its largest deviation from it (rad/s) over `hours` of scenario 1 (30° → 55°, δ 90°, 1 Hz control), and the final α (deg).
fn spin_over(law: &str, hours: f64) -> (f64, f64, f64) {
    let plant = ReducedPlantConfig {
        dt_s: 0.5,
        initial_sail_angle_deg: 30.0,
        initial_clock_angle_deg: 90.0,
        ..Default::default()
    };
    let cfg = LawConfig {
        law: law.into(),
        ..config()
    };
    let mut lp = Loop::new(&plant, cfg.build().unwrap(), 2);
    let sp = setpoint_deg(55.0, 90.0);
    lp.tick(&sp);
    // The estimator's rate: the remote units' rate about the axis (exact on the rigid disc).
    let start = lp.estimate.spin_rate_rad_s;
    let mut deviation: f64 = 0.0;
    while lp.plant.time_s() < hours * 3600.0 {
        lp.tick(&sp);
        deviation = deviation.max((lp.estimate.spin_rate_rad_s - start).abs());
    }
    (start, deviation, lp.plant.sail_clock().0.to_degrees())
}

#[test]
fn on_the_reduced_plant_the_spin_rate_holds_where_the_voltage_smc_alone_spins_up() {
    let (start, alone, alpha_alone) = spin_over("smc", 6.0);
    let (_, combined, alpha_combined) = spin_over("smc-voltage-spin", 6.0);
    println!(
        "Ω₀ {start:.6} rad/s; max |Ω − Ω₀| over 6 h: SMC alone {alone:.3e} (α {alpha_alone:.2}°), \
         combined {combined:.3e} (α {alpha_combined:.2}°)"
    );
    assert!(
        alone > 0.04 * start,
        "the voltage SMC spins the sail up: {alone}"
    );
    // k_t = 10: the axial by-product of the turn (I_z Ω tan α α̇) is met at an error of
    // I_z Ω̇ / (k_t Σ‖b⊥‖), about 1 % here.
    assert!(combined < 0.02 * start, "held within 2 %: {combined}");
    assert!(combined < alone / 5.0, "{combined} vs {alone}");
    // The thrust leaves the attitude to the voltages: the sail turns as with the SMC alone.
    assert!(alpha_alone > 33.0, "{alpha_alone}");
    assert!(
        (alpha_combined - alpha_alone).abs() < 0.5,
        "{alpha_combined}"
    );
}
