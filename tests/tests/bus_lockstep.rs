//! Lockstep runs of the three real processes on the bus: determinism against a second run and
//! against the in-process loop, bad commands, a second command publisher, another payload
//! layout, clean stops and no leftovers.

use esail_bus::connect::{ConnectError, Mode, Stream, run_resources};
use esail_bus::{Command, ControlKind, Phase, PlantState, ProcessKind};
use esail_plant::SailConfig;
use esail_tests::harness::Harness;
use esail_tests::in_process::{InProcessLoop, LoopConfig, physics_digest};
use esail_tests::procs::workspace_root;
use iceoryx2::prelude::ZeroCopySend;
use std::time::Duration;

const DURATION_S: f64 = 600.0;
const TIMEOUT: Duration = Duration::from_secs(300);

fn default_sail_path() -> String {
    workspace_root()
        .join("configs/sails/default.toml")
        .display()
        .to_string()
}

/// One lockstep run of plant + estimator + spin-rate controller: the digest of every state
/// (asserted to be one per control tick, 0..=6000, naming the sequence numbers missed).
fn bus_run(tag: &str) -> Vec<u64> {
    let mut h = Harness::new(tag, Mode::Lockstep);
    let duration = DURATION_S.to_string();
    let sail = default_sail_path();
    let mut plant = h.plant(&["--sail", &sail, "--duration-s", &duration]);
    let mut estimator = h.estimator(&[]);
    let mut controller = h.controller(0, &["--law", "spin-rate"]);
    h.wait_ready(Duration::from_secs(60));
    h.send(ControlKind::Start, 0.0, 0, [0.0; 4]);
    let mut digests = Vec::new();
    let mut seqs = Vec::new();
    h.collect_until_finished(TIMEOUT, |s| {
        digests.push(physics_digest(s));
        seqs.push(s.header.seq);
    });
    assert_eq!(
        h.phase(ProcessKind::Plant),
        Some(Phase::Finished),
        "{}",
        plant.log_text()
    );
    let missing: Vec<u64> = (0..=6000)
        .filter(|q| seqs.binary_search(q).is_err())
        .collect();
    assert!(
        missing.is_empty() && seqs.len() == 6001,
        "{tag}: {} states received, sequence numbers missed: {missing:?}\nplant log:\n{}",
        seqs.len(),
        plant.log_text()
    );
    h.stop_and_check_clean(&mut [&mut plant, &mut estimator, &mut controller]);
    digests
}

#[test]
fn lockstep_closed_loop_is_bit_identical_across_runs_and_to_the_in_process_loop() {
    let first = bus_run("lockstep-a");
    let second = bus_run("lockstep-b");
    assert_eq!(first, second, "two lockstep runs differ");

    let sail = SailConfig::from_toml_file(default_sail_path()).unwrap();
    let mut in_process = Vec::new();
    let mut forces_applied = false;
    let mut spin_axis_z = Vec::new();
    InProcessLoop::new(&LoopConfig::new(sail))
        .unwrap()
        .run(DURATION_S, |s| {
            in_process.push(physics_digest(s));
            forces_applied |= s.ru_force_applied_n[..s.n_main as usize]
                .iter()
                .any(|f| f.iter().any(|x| *x != 0.0));
            spin_axis_z.push(s.angular_momentum_internal_nms);
        })
        .unwrap();
    // The loop really closed: the law's forces reached the sail (the spin-rate law pushes
    // from 0.004 rad/s towards 0.0045 rad/s).
    assert!(forces_applied, "no command force was ever applied");
    let h0 = spin_axis_z[0];
    let h1 = *spin_axis_z.last().unwrap();
    let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    assert!(
        norm(h1) > norm(h0),
        "spin angular momentum did not grow: {h0:?} -> {h1:?}"
    );
    let first_mismatch = first.iter().zip(&in_process).position(|(a, b)| a != b);
    assert_eq!(
        first_mismatch, None,
        "bus and in-process loops diverge at this tick"
    );
    assert_eq!(first.len(), in_process.len());
}

/// The test itself is the controller: it answers each state, once with a NaN force and
/// once with a force 100 times the thruster limit.
#[test]
fn nan_commands_are_rejected_and_oversized_ones_clamped_and_counted() {
    let mut h = Harness::new("badcmd", Mode::Lockstep);
    let sail = default_sail_path();
    let mut plant = h.plant(&["--sail", &sail, "--duration-s", "3"]);
    let mut estimator = h.estimator(&[]);
    let commands = h.bus.publisher::<Command>().unwrap();
    let command_ready = h.bus.notifier(Stream::Command).unwrap();
    assert!(h.wait_for(
        Duration::from_secs(60),
        |h| h.phase(ProcessKind::Plant).is_some() && h.phase(ProcessKind::Estimator).is_some()
    ));
    h.connect_states();
    h.send(ControlKind::Start, 0.0, 0, [0.0; 4]);
    let mut last = None;
    h.collect_until_finished(TIMEOUT, |s| {
        let mut c = Command::zeroed();
        c.header.seq = s.header.seq;
        c.source.state_seq = s.header.seq;
        c.n_main = s.n_main;
        c.actuators = esail_bus::actuators::THRUST;
        match s.header.seq {
            5 => c.ru_force_n[2] = [f64::NAN, 0.0, 0.0],
            8 => c.ru_force_n[0] = [1.0, 0.0, 0.0],
            _ => {}
        }
        commands.send_copy(c).unwrap();
        command_ready.notify().unwrap();
        last = Some((s.header.seq, s.counters));
    });
    let (seq, counters) = last.unwrap();
    assert_eq!(seq, 30);
    assert_eq!(counters.commands_received, 30);
    assert_eq!(counters.commands_rejected, 1, "{counters:?}");
    assert_eq!(counters.values_clamped, 1, "{counters:?}");
    h.send(ControlKind::Stop, 0.0, 0, [0.0; 4]);
    plant.expect_success(Duration::from_secs(20));
    estimator.expect_success(Duration::from_secs(20));
    drop((commands, command_ready));
    h.assert_cleaned_up();
}

/// What a process built with another payload layout would use for the state.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("esail.PlantState.v0-test")]
#[repr(C)]
struct OtherLayoutState {
    seq: u64,
    sim_time_s: f64,
}

#[test]
fn second_controller_and_other_payload_layout_are_refused() {
    let mut h = Harness::new("refuse", Mode::Lockstep);
    let sail = default_sail_path();
    let mut plant = h.plant(&["--sail", &sail, "--duration-s", "1"]);
    let mut estimator = h.estimator(&[]);
    let mut controller = h.controller(0, &[]);
    h.wait_ready(Duration::from_secs(60));

    // In this process: the command service admits one publisher and it is taken.
    let refused = h.bus.publisher::<Command>();
    assert!(
        matches!(
            refused,
            Err(ConnectError::PublisherRefused {
                max_publishers: 1,
                ..
            })
        ),
        "{refused:?}"
    );
    // A second controller process (a fifth process on the run's services) fails with the
    // reason, naming the service.
    let mut second = h.controller(1, &[]);
    let status = second
        .wait_timeout(Duration::from_secs(30))
        .expect("second controller exits");
    assert!(!status.success());
    assert!(
        second.log_text().contains(&format!(
            "service \"esail/{}/state\" admits the 4 processes of one run",
            h.prefix
        )),
        "{}",
        second.log_text()
    );

    // Another payload layout on the state service is refused with a clear error.
    let err = h
        .bus
        .open_stream_as::<OtherLayoutState>(Stream::State)
        .unwrap_err();
    assert!(
        matches!(err, ConnectError::LayoutMismatch { .. }),
        "{err:?}"
    );
    let text = err.to_string();
    assert!(
        text.contains(&format!("payload layout v{}", esail_bus::LAYOUT_VERSION))
            && text.contains("the run uses another"),
        "{text}"
    );

    h.send(ControlKind::Start, 0.0, 0, [0.0; 4]);
    h.collect_until_finished(TIMEOUT, |_| {});
    h.stop_and_check_clean(&mut [&mut plant, &mut estimator, &mut controller]);
}

#[test]
fn sigterm_and_sigint_stop_every_process_cleanly_mid_run() {
    let mut h = Harness::new("signal", Mode::Lockstep);
    let sail = default_sail_path();
    let mut plant = h.plant(&["--sail", &sail, "--duration-s", "100000"]);
    let mut estimator = h.estimator(&[]);
    let mut controller = h.controller(0, &[]);
    h.wait_ready(Duration::from_secs(60));
    h.send(ControlKind::Start, 0.0, 0, [0.0; 4]);
    h.collect_while(TIMEOUT, |s: &PlantState| s.header.seq < 50);
    // Interrupted: exit 130 (esail_bus::exit), after a clean shutdown.
    controller.signal(libc::SIGINT);
    controller.expect_exit_code(esail_bus::exit::INTERRUPTED, Duration::from_secs(20));
    plant.signal(libc::SIGTERM);
    plant.expect_exit_code(esail_bus::exit::INTERRUPTED, Duration::from_secs(20));
    estimator.signal(libc::SIGTERM);
    estimator.expect_exit_code(esail_bus::exit::INTERRUPTED, Duration::from_secs(20));
    h.assert_cleaned_up();
}

/// Timed events published before Start take effect at the first step at or after their
/// simulated time, in the plant (solar wind) and in the controller (setpoint); Stop ends the
/// run mid-way with exit code 0.
#[test]
fn timed_events_apply_at_their_simulated_time_and_stop_ends_the_run() {
    let mut h = Harness::new("events", Mode::Lockstep);
    let sail = default_sail_path();
    let mut plant = h.plant(&["--sail", &sail, "--duration-s", "100000"]);
    let mut estimator = h.estimator(&[]);
    let mut controller = h.controller(0, &["--law", "spin-rate", "--spin-rate-rad-s", "0.004"]);
    h.wait_ready(Duration::from_secs(60));
    // 2.05 s lies between the steps of 2.04 s and 2.06 s... of a 0.01 s plant: the first
    // step at or after it is the one starting at 2.05 s, inside control tick 20.
    h.send(ControlKind::SolarWind, 2.05, 0, [8.0e5, 0.0, 0.0, 0.0]);
    h.send(ControlKind::Setpoint, 3.0, 0, [0.0, 0.0, 0.0045, 0.0]);
    h.send(ControlKind::Start, 0.0, 0, [0.0; 4]);
    let mut wind = Vec::new();
    let mut force = Vec::new();
    h.collect_while(TIMEOUT, |s| {
        wind.push((s.header.sim_time_s, s.solar_wind_speed_m_s));
        let largest = s.ru_force_applied_n[..s.n_main as usize]
            .iter()
            .map(|f| (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt())
            .fold(0.0, f64::max);
        force.push(largest);
        s.header.seq < 50
    });
    h.send(ControlKind::Stop, 0.0, 0, [0.0; 4]);
    for p in [&mut plant, &mut estimator, &mut controller] {
        p.expect_success(Duration::from_secs(20));
    }
    let speed_at = |t: f64| wind.iter().find(|(ts, _)| (ts - t).abs() < 1e-9).unwrap().1;
    assert_ne!(speed_at(2.0), 8.0e5, "wind changed too early");
    assert_eq!(speed_at(2.1), 8.0e5, "wind not changed at 2.05 s");
    // At the setpoint of the initial spin rate the law asks for (almost) nothing; from the
    // estimate of the state at 3.0 s (tick 30) it pushes towards 0.0045 rad/s. The state of
    // tick k shows the force applied in the step before it.
    let before = force[1..=30].iter().cloned().fold(0.0, f64::max);
    let after = force[32..].iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(
        before < 0.1 * after,
        "force {before} N before the setpoint, {after} N after"
    );
    h.assert_cleaned_up();
}

/// A run whose state service was created by a process of another payload layout: the real
/// estimator process refuses to join it and says why.
#[test]
fn estimator_refuses_a_run_of_another_payload_layout() {
    use iceoryx2::prelude::*;
    let prefix = esail_tests::procs::unique_prefix("foreign");
    let node = NodeBuilder::new().create::<ipc::Service>().unwrap();
    let name = ServiceName::new(&format!("esail/{prefix}/state")).unwrap();
    let foreign = node
        .service_builder(&name)
        .publish_subscribe::<OtherLayoutState>()
        .create()
        .unwrap();
    let log_dir = tempfile::tempdir().unwrap();
    let mut estimator = esail_tests::procs::Proc::spawn(
        "estimator",
        &esail_tests::procs::binaries().estimator,
        &["--prefix".to_string(), prefix.clone()],
        log_dir.path(),
    );
    let status = estimator
        .wait_timeout(Duration::from_secs(60))
        .expect("estimator exits");
    assert!(!status.success());
    let log = estimator.log_text();
    assert!(
        log.contains(&format!("payload layout v{}", esail_bus::LAYOUT_VERSION))
            && log.contains(&format!("esail/{prefix}/state")),
        "{log}"
    );
    drop(foreign);
    drop(node);
    assert!(
        run_resources(&prefix).is_empty(),
        "{:?}",
        run_resources(&prefix)
    );
}
