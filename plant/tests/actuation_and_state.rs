//! Commands to inputs (rejection, clamping, actuator bits), faults, the bus state written by
//! the plant, non-finite detection, and lockstep determinism of the model.

use esail_bus::{Command, PlantState, actuators};
use esail_plant::actuation::{ActuationLimits, Rejection};
use esail_plant::{ActuatorInput, Plant, PlantError, SailConfig, validate_command};
use glam::DVec3;

fn small() -> SailConfig {
    SailConfig::from_toml_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/sails/small.toml"
    ))
    .unwrap()
}

fn command(n: u32, bits: u32) -> Command {
    let mut c = Command::zeroed();
    c.n_main = n;
    c.actuators = bits;
    c
}

#[test]
fn non_finite_command_is_rejected_whole() {
    let cfg = small();
    let limits = ActuationLimits::from_config(&cfg);
    let mut input = ActuatorInput::safe(&cfg);
    input.voltage_v[0] = 12_345.0;
    let before = input.clone();
    let mut cmd = command(4, actuators::THRUST | actuators::VOLTAGE);
    cmd.voltage_v[..4].copy_from_slice(&[1e4; 4]);
    cmd.ru_force_n[2] = [0.0, f64::NAN, 0.0];
    let verdict = validate_command(&cmd, &limits, &mut input);
    assert_eq!(
        verdict.rejected,
        Some(Rejection::NonFinite {
            field: "ru_force_n",
            index: 2
        })
    );
    assert_eq!(input, before, "a rejected command changes nothing");
    cmd.ru_force_n[2] = [0.0; 3];
    cmd.voltage_v[1] = f64::INFINITY;
    let verdict = validate_command(&cmd, &limits, &mut input);
    assert_eq!(
        verdict.rejected,
        Some(Rejection::NonFinite {
            field: "voltage_v",
            index: 1
        })
    );
    // A non-finite value in a field whose bit is clear is ignored.
    let mut cmd = command(4, actuators::THRUST);
    cmd.voltage_v[1] = f64::NAN;
    assert_eq!(validate_command(&cmd, &limits, &mut input).rejected, None);
}

#[test]
fn command_for_another_sail_is_rejected() {
    let cfg = small();
    let mut input = ActuatorInput::safe(&cfg);
    let verdict = validate_command(
        &command(12, actuators::THRUST),
        &ActuationLimits::from_config(&cfg),
        &mut input,
    );
    assert_eq!(
        verdict.rejected,
        Some(Rejection::WrongTetherCount {
            got: 12,
            expected: 4
        })
    );
}

#[test]
fn values_beyond_the_limits_are_clamped_and_counted() {
    let cfg = small();
    let limits = ActuationLimits::from_config(&cfg);
    let mut input = ActuatorInput::safe(&cfg);
    let mut cmd = command(
        4,
        actuators::THRUST | actuators::VOLTAGE | actuators::HUB_TORQUE,
    );
    cmd.ru_force_n[0] = [0.03, 0.04, 0.0]; // 0.05 N → 0.01 N, same direction
    cmd.ru_force_n[1] = [0.001, 0.0, 0.0]; // within the limit
    cmd.voltage_v[..4].copy_from_slice(&[50e3, -10.0, 20e3, 40e3]);
    cmd.hub_torque_nm = [0.0, 0.0, 1.0];
    let verdict = validate_command(&cmd, &limits, &mut input);
    assert_eq!(verdict.rejected, None);
    assert_eq!(
        verdict.clamped_values, 4,
        "one force, two voltages, the torque"
    );
    assert!((input.ru_force_n[0] - DVec3::new(0.006, 0.008, 0.0)).length() < 1e-15);
    assert_eq!(input.ru_force_n[1], DVec3::new(0.001, 0.0, 0.0));
    assert_eq!(input.voltage_v, vec![40e3, 0.0, 20e3, 40e3]);
    assert!((input.hub_torque_nm.length() - 0.01).abs() < 1e-15);
}

#[test]
fn actuators_whose_bit_is_clear_keep_their_safe_value() {
    let cfg = small();
    let limits = ActuationLimits::from_config(&cfg);
    let mut input = ActuatorInput::safe(&cfg);
    input.ru_force_n[0] = DVec3::X * 0.005;
    input.voltage_v[0] = 1.0;
    let mut cmd = command(4, actuators::VOLTAGE);
    cmd.ru_force_n[0] = [0.005, 0.0, 0.0];
    cmd.voltage_v[..4].copy_from_slice(&[30e3; 4]);
    cmd.hub_torque_nm = [0.001, 0.0, 0.0];
    validate_command(&cmd, &limits, &mut input);
    assert!(input.ru_force_n.iter().all(|f| *f == DVec3::ZERO));
    assert_eq!(input.voltage_v, vec![30e3; 4]);
    assert_eq!(input.hub_torque_nm, DVec3::ZERO);
    validate_command(&command(4, 0), &limits, &mut input);
    assert_eq!(input, ActuatorInput::safe(&cfg));
}

#[test]
fn faults_change_what_is_applied() {
    let cfg = small();
    let mut plant = Plant::new(&cfg).unwrap();
    let mut input = ActuatorInput::safe(&cfg);
    input.ru_force_n = vec![DVec3::Z * 0.01; 4];
    plant.faults_mut().voltage_stuck_v[1] = Some(5e3);
    plant.faults_mut().thruster_failed[2] = true;
    plant.step(&input).unwrap();
    let applied = plant.applied_input();
    assert_eq!(applied.voltage_v, vec![20e3, 5e3, 20e3, 20e3]);
    assert_eq!(applied.ru_force_n[2], DVec3::ZERO);
    assert_eq!(applied.ru_force_n[3], DVec3::Z * 0.01);
    let mut state = PlantState::zeroed();
    plant.write_state(&mut state);
    assert_eq!(state.voltage_applied_v[1], 5e3);
    assert_eq!(state.ru_force_applied_n[2], [0.0; 3]);
    plant.faults_mut().clear();
    plant.step(&input).unwrap();
    assert_eq!(plant.applied_input(), &input);
}

#[test]
fn write_state_fills_the_payload_consistently() {
    let cfg = SailConfig::default();
    let mut plant = Plant::new(&cfg).unwrap();
    let input = ActuatorInput::safe(&cfg);
    for _ in 0..100 {
        plant.step(&input).unwrap();
    }
    let mut state = PlantState::zeroed();
    plant.write_state(&mut state);
    let d = plant.diagnostics();
    assert_eq!((state.n_main, state.n_nodes), (12, 85));
    assert_eq!(state.dt_s, 0.01);
    assert_eq!(state.node_pos_rel_hub_m[0], [0.0; 3]);
    let mesh = &plant.model().unwrap().mesh;
    for t in 0..12 {
        assert_eq!(
            state.ru_pos_rel_hub_m[t],
            state.node_pos_rel_hub_m[mesh.remote_unit(t)]
        );
        assert_eq!(
            state.ru_vel_rel_hub_m_s[t],
            state.node_vel_rel_hub_m_s[mesh.remote_unit(t)]
        );
        assert!((DVec3::from_array(state.ru_pos_rel_hub_m[t]).length() - 10_010.0).abs() < 20.0);
        assert_eq!(state.tension_main_root_n[t], d.tension_main_root_n[t]);
        assert_eq!(state.tension_aux_n[t], d.tension_aux_n[t]);
        assert_eq!(state.voltage_applied_v[t], 20e3);
    }
    assert_eq!(DVec3::from_array(state.thrust_n), d.thrust_n);
    assert_eq!(state.energy_internal_j, d.energy_internal_j);
    assert_eq!(DVec3::from_array(state.spin_axis_true), d.spin_axis);
    let r = DVec3::from_array(state.hub_pos_helio_m);
    assert!((r.length() - esail_plant::math::AU_M).abs() < 10.0);
    // α = 0: the spin axis is the Sun line.
    assert!(DVec3::from_array(state.spin_axis_true).angle_between(r) < 1e-6);
    assert_eq!(state.solar_wind_speed_m_s, 400e3);
    assert_eq!(state.slack_elements, 0);
}

#[test]
fn initial_attitude_follows_the_sail_and_clock_angles() {
    for (alpha, delta, want_alpha, want_delta) in [
        (30.0, 90.0, 30.0, 90.0),
        (-30.0, -90.0, 30.0, 90.0),
        (45.0, 45.0, 45.0, 45.0),
    ] {
        let mut cfg = small();
        cfg.initial.sail_angle_deg = alpha;
        cfg.initial.clock_angle_deg = delta;
        let d = Plant::new(&cfg).unwrap().diagnostics();
        assert!(
            (d.sail_angle_deg - want_alpha).abs() < 1e-9,
            "{alpha},{delta}: {d:?}"
        );
        assert!(
            (d.clock_angle_deg - want_delta).abs() < 1e-9,
            "{alpha},{delta}: {d:?}"
        );
    }
}

#[test]
fn non_finite_state_is_reported_with_step_and_element_and_not_kept() {
    let cfg = small();
    let mut plant = Plant::new(&cfg).unwrap();
    let mut input = ActuatorInput::safe(&cfg);
    for _ in 0..5 {
        plant.step(&input).unwrap();
    }
    let mut before = PlantState::zeroed();
    plant.write_state(&mut before);
    input.ru_force_n[1] = DVec3::new(f64::NAN, 0.0, 0.0); // bypasses validate_command
    match plant.step(&input) {
        Err(PlantError::NonFinite {
            step,
            node,
            element,
            ..
        }) => {
            assert_eq!(step, 5);
            let mesh = &plant.model().unwrap().mesh;
            assert!(node < mesh.n_nodes);
            assert!(mesh.node_a[element] as usize == node || mesh.node_b[element] as usize == node);
            let msg = plant.step(&input).unwrap_err().to_string();
            assert!(msg.contains("step 5") && msg.contains("element"), "{msg}");
        }
        other => panic!("expected a non-finite error, got {other:?}"),
    }
    assert_eq!(plant.step_index(), 5, "the failed step is not taken");
    let mut after = PlantState::zeroed();
    plant.write_state(&mut after);
    assert_eq!(
        after.node_pos_rel_hub_m[..13],
        before.node_pos_rel_hub_m[..13]
    );
}

#[test]
fn two_runs_of_the_model_are_bit_identical() {
    let run = || {
        let cfg = SailConfig::default();
        let mut plant = Plant::new(&cfg).unwrap();
        let mut input = ActuatorInput::safe(&cfg);
        let mut state = PlantState::zeroed();
        for k in 0..3000u32 {
            // A changing input, as a controller would give.
            let phase = f64::from(k) * 1e-3;
            input.ru_force_n[k as usize % 12] = DVec3::new(phase.sin(), phase.cos(), 0.5) * 0.005;
            input.voltage_v[(k as usize + 5) % 12] = 20e3 + 1e4 * phase.sin();
            plant.step(&input).unwrap();
        }
        plant.write_state(&mut state);
        state
    };
    let (a, b) = (run(), run());
    let bits = |s: &PlantState| -> Vec<u64> {
        s.node_pos_rel_hub_m[..85]
            .iter()
            .chain(&s.node_vel_rel_hub_m_s[..85])
            .flatten()
            .chain(&s.hub_pos_helio_m)
            .chain(&s.thrust_n)
            .map(|v| v.to_bits())
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.energy_internal_j.to_bits(), b.energy_internal_j.to_bits());
}

#[test]
fn input_for_another_sail_is_refused_by_step() {
    let mut plant = Plant::new(&small()).unwrap();
    let input = ActuatorInput::safe(&SailConfig::default());
    assert!(matches!(
        plant.step(&input),
        Err(PlantError::InputSize {
            expected: 4,
            got: 12
        })
    ));
}
