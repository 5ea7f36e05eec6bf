//! The reduced-order model as the plant process's model (`model = "reduced"`,
//! configs/sails/reduced.toml): the sliding-mode law with remote-unit thrust, run through the
//! bus in lockstep, drives the sail angle from 30° towards 55° (scenario 1 of physics.md §7)
//! exactly as the same law on `esail_plant::Plant` (the same reduced model) in one process
//! with the bus's tick semantics —
//! the comparison the study makes between its reduced and NPFEM models (Figures 7-17/7-18)
//! needs the reduced model behind the same bus as the NPFEM one.

use esail_bus::connect::Mode;
use esail_bus::schedule::{DelayLine, TickSchedule};
use esail_bus::{
    Command, ControlKind, Estimate, Header, Phase, PlantState, ProcessKind, SourceRef,
};
use esail_controllers::{LawConfig, Setpoint, law_by_name};
use esail_estimator::{Estimator, EstimatorConfig};
use esail_geometry::frames;
use esail_plant::reduced::ReducedPlantConfig;
use esail_plant::{ActuationLimits, ActuatorInput, Plant, SailConfig, validate_command};
use esail_tests::harness::Harness;
use esail_tests::in_process::physics_digest;
use esail_tests::procs::workspace_root;
use std::time::Duration;

/// Simulated duration, s: 18 000 control ticks at 10 Hz, one plant step each.
const DURATION_S: f64 = 1800.0;
const DAY_S: f64 = 86_400.0;

/// Wall-time allowance of a lockstep run (a failure bound, not a performance assertion).
fn timeout_for(duration_s: f64) -> Duration {
    Duration::from_secs_f64(120.0 + duration_s / 100.0)
}

fn sail_path() -> String {
    workspace_root()
        .join("configs/sails/reduced.toml")
        .display()
        .to_string()
}

/// The reduced plant's settings the sail file describes (the library's translation, which
/// the plant process and `esail_plant::Plant` use).
fn reduced_config(sail: &SailConfig) -> ReducedPlantConfig {
    let (cfg, warnings) = ReducedPlantConfig::from_sail(sail);
    assert!(warnings.is_empty(), "{warnings:?}");
    cfg
}

fn setpoint() -> Setpoint {
    Setpoint {
        sail_angle_rad: 55f64.to_radians(),
        clock_angle_rad: 90f64.to_radians(),
        ..Setpoint::default()
    }
}

/// What the test keeps of each state (a whole `PlantState` is tens of kB).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Summary {
    digest: u64,
    sail_angle_deg: f64,
    force_applied: bool,
    nodes_are_ru_plus_hub: bool,
}

fn summary(s: &PlantState) -> Summary {
    Summary {
        digest: physics_digest(s),
        sail_angle_deg: sail_angle_deg(s),
        force_applied: s.ru_force_applied_n[..s.n_main as usize]
            .iter()
            .any(|f| f.iter().any(|x| *x != 0.0)),
        nodes_are_ru_plus_hub: s.n_nodes == s.n_main + 1,
    }
}

/// True sail angle of a state (its angular momentum axis in the orbital frame), deg.
fn sail_angle_deg(s: &PlantState) -> f64 {
    let n = glam::DVec3::from_array(s.spin_axis_true);
    let c_s_o = frames::orbital_frame(glam::DVec3::from_array(s.hub_pos_helio_m)).unwrap();
    frames::sail_clock_from_axis(c_s_o.transpose() * n)
        .0
        .to_degrees()
}

/// Plant → estimator → SMC → plant in one process, with the lockstep tick semantics of the
/// plant process (tests/src/in_process.rs): command of state k in force from tick k.
fn in_process_run(sail: &SailConfig, duration_s: f64) -> Vec<Summary> {
    let mut plant = Plant::new(sail).unwrap();
    assert!(plant.reduced().is_some(), "{sail:?}");
    let schedule = TickSchedule::new(plant.dt_s(), 10.0, 0).unwrap();
    let limits = ActuationLimits::from_config(sail);
    let safe = ActuatorInput::safe(sail);
    let (mut active, mut scratch) = (safe.clone(), safe.clone());
    let mut active_seq = u64::MAX;
    let mut line = DelayLine::<Command>::with_capacity(8);
    let mut estimator = Estimator::new(EstimatorConfig::default()).unwrap();
    let mut law = law_by_name("smc", &LawConfig::default()).unwrap();
    let (mut state, mut estimate, mut command) = (
        Box::new(PlantState::zeroed()),
        Box::new(Estimate::zeroed()),
        Box::new(Command::zeroed()),
    );
    let ticks = schedule.control_ticks_in(duration_s, plant.dt_s());
    let steps = schedule.steps_per_control_tick();
    let mut states = Vec::new();
    for tick in 0..=ticks {
        if let Some(c) = line.pop_due(tick) {
            let _ = validate_command(&c, &limits, &mut active);
            active_seq = c.source.state_seq;
        }
        plant.write_state(&mut state);
        state.header = Header {
            run_id: 0,
            seq: tick,
            sim_time_s: plant.time_s(),
            step: tick * steps,
            publish_time_ns: 0,
        };
        state.active_command_state_seq = active_seq;
        states.push(summary(&state));
        if tick == ticks {
            break;
        }
        estimator.update(&state, &mut estimate);
        estimate.header = Header {
            seq: tick,
            ..state.header
        };
        estimate.source = SourceRef {
            state_seq: tick,
            ..SourceRef::ZERO
        };
        law.compute(&estimate, &setpoint(), &mut command);
        command.header = Header {
            seq: tick,
            ..state.header
        };
        command.source = estimate.source;
        if validate_command(&command, &limits, &mut scratch)
            .rejected
            .is_none()
        {
            line.push(schedule.activation_tick(tick), *command);
        }
        if let Some(c) = line.pop_due(tick) {
            let _ = validate_command(&c, &limits, &mut active);
            active_seq = c.source.state_seq;
        }
        let input = if active_seq == u64::MAX {
            &safe
        } else {
            &active
        };
        for _ in 0..steps {
            plant.step(input).unwrap();
        }
    }
    states
}

/// The same loop through the three processes on the bus.
fn bus_run(tag: &str, duration_s: f64) -> Vec<Summary> {
    let mut h = Harness::new(tag, Mode::Lockstep);
    let duration = duration_s.to_string();
    let sail = sail_path();
    let mut plant = h.plant(&["--sail", &sail, "--duration-s", &duration]);
    let mut estimator = h.estimator(&[]);
    let mut controller = h.controller(
        0,
        &[
            "--law",
            "smc",
            "--sail-angle-deg",
            "55",
            "--clock-angle-deg",
            "90",
        ],
    );
    h.wait_ready(Duration::from_secs(60));
    h.send(ControlKind::Start, 0.0, 0, [0.0; 4]);
    let mut states = Vec::new();
    h.collect_until_finished(timeout_for(duration_s), |s| states.push(summary(s)));
    assert_eq!(
        h.phase(ProcessKind::Plant),
        Some(Phase::Finished),
        "{}",
        plant.log_text()
    );
    h.stop_and_check_clean(&mut [&mut plant, &mut estimator, &mut controller]);
    states
}

#[test]
fn smc_on_the_reduced_plant_process_turns_the_sail_as_the_in_process_reduced_loop() {
    let sail = SailConfig::from_toml_file(sail_path()).unwrap();
    let expected = in_process_run(&sail, DURATION_S);
    let got = bus_run("reduced-smc", DURATION_S);
    assert_eq!(got.len(), 18_001, "one state per control tick, 0..=18000");
    assert_eq!(got.len(), expected.len());

    // The bus changes no semantics: the same trajectory, bit for bit, as in process.
    let first_mismatch = got
        .iter()
        .zip(&expected)
        .position(|(a, b)| a.digest != b.digest);
    assert_eq!(
        first_mismatch, None,
        "bus and in-process reduced loops diverge at this tick"
    );
    // The loop really closed and turns the sail the right way: from 30° towards 55°, with
    // remote-unit thrust on the rigid disc (N + 1 nodes: hub and remote units).
    assert!(
        got.iter().all(|s| s.nodes_are_ru_plus_hub),
        "the reduced model's nodes"
    );
    assert!(
        got.iter().any(|s| s.force_applied),
        "no command force was ever applied"
    );
    let (a0, a1) = (got[0].sail_angle_deg, got.last().unwrap().sail_angle_deg);
    assert!((a0 - 30.0).abs() < 1e-6, "initial sail angle {a0}°");
    // Thrust-limited: no faster than the largest transverse torque, every remote unit at
    // full force at full lever, N·L·F_max, precessing the spin axis at τ/(I_z Ω) (physics.md §5).
    let model = reduced_config(&sail).model;
    let tau_max_nm = model.n_main as f64 * model.tether_length_m * sail.actuators.max_thrust_n;
    let bound_deg = (tau_max_nm / (model.axial_inertia_kg_m2() * model.spin_rate_rad_s))
        .to_degrees()
        * DURATION_S;
    assert!(
        a1 > a0 + 0.05 && a1 - a0 < bound_deg,
        "sail angle {a0}° -> {a1}° in {DURATION_S} s (thrust-limited bound +{bound_deg}°)"
    );

    // The figures (equal, the trajectories being identical).
    let rate =
        |s: &[Summary]| (s.last().unwrap().sail_angle_deg - s[0].sail_angle_deg) / DURATION_S;
    eprintln!(
        "sail angle {a0:.4}° -> {a1:.4}° in {DURATION_S} s: {:.4e} °/s on the bus, {:.4e} °/s in process",
        rate(&got),
        rate(&expected)
    );
}

/// The validation run: scenario 1 to its end through the bus, 0.5 simulated days (432 000
/// control ticks, about a minute of wall time):
/// `cargo test --release -p esail-tests --test reduced_on_bus -- --ignored --nocapture`.
/// The sail angle reaches 55 ± 0.5° within 0.5 days without more than 0.5° overshoot
/// (issue 4's criterion for the reduced-order closed loop).
#[test]
#[ignore = "validation run, about a minute"]
fn smc_on_the_reduced_plant_process_reaches_55_degrees_within_half_a_day() {
    let got = bus_run("reduced-smc-long", 0.5 * DAY_S);
    let dt_tick_s = 0.1;
    let peak = got
        .iter()
        .map(|s| s.sail_angle_deg)
        .fold(f64::MIN, f64::max);
    let settled_from = got
        .iter()
        .rposition(|s| (s.sail_angle_deg - 55.0).abs() > 0.5)
        .map_or(0, |i| i + 1);
    let last = got.last().unwrap().sail_angle_deg;
    eprintln!(
        "reduced plant on the bus, SMC thrust: final {last:.3}°, peak {peak:.3}°, within 0.5° from \
         t = {:.0} s",
        settled_from as f64 * dt_tick_s
    );
    assert!(
        settled_from < got.len(),
        "never within 0.5° of 55° (final {last}°)"
    );
    assert!(peak < 55.5, "overshoot: peak {peak}°");
}
