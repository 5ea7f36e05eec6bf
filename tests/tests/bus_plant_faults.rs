//! Actuator faults and hold-last through the real plant process (the ledger's event and
//! command branches, which the library tests cover only in process): a stuck tether voltage,
//! a failed thruster and clear-faults at their simulated times; a rejected command (lockstep)
//! and a missed one (realtime) leave the command in force applied. The test itself is the
//! controller, so it knows exactly what each command asked for.

use esail_bus::connect::Ipc;
use esail_bus::connect::{Mode, Stream};
use esail_bus::{Command, ControlKind, PlantState, ProcessKind};
use esail_tests::harness::Harness;
use esail_tests::procs::Proc;
use esail_tests::procs::workspace_root;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use std::time::Duration;

const TIMEOUT: Duration = Duration::from_secs(300);

/// The thrust the test commands in its answer to state `seq`, N (x of each unit): distinct per
/// state and well inside the 0.01 N limit, so an applied force names its command.
fn force_for(seq: u64) -> f64 {
    1e-4 * (1 + seq % 80) as f64
}

/// The voltage the test commands in its answer to state `seq`, V (every tether).
fn voltage_for(seq: u64) -> f64 {
    10e3 + 10.0 * seq as f64
}

/// Starts plant (`plant_args` beside the small sail) and estimator; the test is the controller.
fn start(
    h: &mut Harness,
    plant_args: &[&str],
) -> ([Proc; 2], Publisher<Ipc, Command, ()>, Notifier<Ipc>) {
    let sail = workspace_root()
        .join("configs/sails/small.toml")
        .display()
        .to_string();
    let mut args = vec!["--sail", sail.as_str()];
    args.extend_from_slice(plant_args);
    let plant = h.plant(&args);
    let estimator = h.estimator(&["--units", "1,2,3"]);
    let commands = h.bus.publisher::<Command>().unwrap();
    let command_ready = h.bus.notifier(Stream::Command).unwrap();
    assert!(h.wait_for(Duration::from_secs(60), |h| {
        h.phase(ProcessKind::Plant).is_some() && h.phase(ProcessKind::Estimator).is_some()
    }));
    h.connect_states();
    ([plant, estimator], commands, command_ready)
}

/// The command answering `s`: [`force_for`] on every unit, [`voltage_for`] on every tether.
fn answer(s: &PlantState) -> Command {
    let mut c = Command::zeroed();
    c.header.seq = s.header.seq;
    c.header.run_id = s.header.run_id;
    c.source.state_seq = s.header.seq;
    c.n_main = s.n_main;
    c.actuators = esail_bus::actuators::THRUST | esail_bus::actuators::VOLTAGE;
    let n = s.n_main as usize;
    for f in &mut c.ru_force_n[..n] {
        *f = [force_for(s.header.seq), 0.0, 0.0];
    }
    c.voltage_v[..n].fill(voltage_for(s.header.seq));
    c
}

/// What each state shows as applied in the step before it: (x force per unit, voltage per
/// tether).
type Applied = (Vec<f64>, Vec<f64>);

fn applied(s: &PlantState) -> Applied {
    let n = s.n_main as usize;
    (
        s.ru_force_applied_n[..n].iter().map(|f| f[0]).collect(),
        s.voltage_applied_v[..n].to_vec(),
    )
}

#[test]
fn faults_apply_and_clear_at_their_time_and_a_rejected_command_holds_the_last() {
    const STUCK_TETHER: usize = 1;
    const STUCK_V: f64 = 25e3;
    const FAILED_UNIT: usize = 2;
    const REJECTED: u64 = 15;
    let mut h = Harness::new("faults", Mode::Lockstep);
    let (mut procs, commands, command_ready) = start(&mut h, &["--duration-s", "6"]);
    // Between control ticks (every 0.1 s): on at 2.05 / 3.05 s, cleared at 4.05 s.
    h.send(
        ControlKind::VoltageStuck,
        2.05,
        STUCK_TETHER as u32,
        [STUCK_V, 0.0, 0.0, 0.0],
    );
    h.send(
        ControlKind::ThrusterFailed,
        3.05,
        FAILED_UNIT as u32,
        [0.0; 4],
    );
    h.send(ControlKind::ClearFaults, 4.05, 0, [0.0; 4]);
    h.send(ControlKind::Start, 0.0, 0, [0.0; 4]);
    let mut seen = Vec::new();
    h.collect_until_finished(TIMEOUT, |s| {
        let mut c = answer(s);
        if s.header.seq == REJECTED {
            c.ru_force_n[0] = [f64::NAN, 0.0, 0.0];
        }
        commands.send_copy(c).unwrap();
        command_ready.notify().unwrap();
        seen.push((s.header.seq, applied(s), s.counters));
    });
    assert_eq!(seen.len(), 61, "lockstep: every state 0..=60");
    let last = seen.last().unwrap().2;
    assert_eq!(last.commands_rejected, 1, "{last:?}");
    for (seq, (force, voltage), _) in &seen[1..] {
        // Lockstep, no actuation delay: the steps before state j applied the answer to j − 1,
        // or, when that one was rejected, the command in force before it.
        let source = if seq - 1 == REJECTED {
            seq - 2
        } else {
            seq - 1
        };
        let t_s = *seq as f64 * 0.1;
        let stuck = (2.15..4.05).contains(&t_s);
        let failed = (3.15..4.05).contains(&t_s);
        // The state after an event's tick may or may not show it (the event applies from the
        // first step at or after its time, and a state shows its tick's last step): skip it.
        if [21, 31, 41].contains(seq) {
            continue;
        }
        for (unit, f) in force.iter().enumerate() {
            let want = if failed && unit == FAILED_UNIT {
                0.0
            } else {
                force_for(source)
            };
            assert_eq!(*f, want, "state {seq}: unit {unit} force");
        }
        for (tether, v) in voltage.iter().enumerate() {
            let want = if stuck && tether == STUCK_TETHER {
                STUCK_V
            } else {
                voltage_for(source)
            };
            assert_eq!(*v, want, "state {seq}: tether {tether} voltage");
        }
    }
    // The faults and the clearing really happened in between.
    let at = |seq: u64| &seen[seq as usize].1;
    assert_eq!(at(35).1[STUCK_TETHER], STUCK_V);
    assert_eq!(at(35).0[FAILED_UNIT], 0.0);
    assert_eq!(at(45).1[STUCK_TETHER], voltage_for(44));
    assert_eq!(at(45).0[FAILED_UNIT], force_for(44));
    h.send(ControlKind::Stop, 0.0, 0, [0.0; 4]);
    for p in &mut procs {
        p.expect_success(Duration::from_secs(20));
    }
    drop((commands, command_ready));
    h.assert_cleaned_up();
}

#[test]
fn a_missed_command_holds_the_last_one_in_realtime() {
    const SKIPPED: u64 = 10;
    let mut h = Harness::new("holdlast", Mode::Realtime);
    // rtf 1 and one tick of actuation delay: 100 ms of wall time for each command.
    let (mut procs, commands, command_ready) = start(
        &mut h,
        &[
            "--mode",
            "realtime",
            "--rtf",
            "1",
            "--duration-s",
            "3",
            "--actuation-delay-ticks",
            "1",
            "--watchdog-s",
            "1000",
        ],
    );
    h.send(ControlKind::Start, 0.0, 0, [0.0; 4]);
    let mut seen = Vec::new();
    h.collect_until_finished(TIMEOUT, |s| {
        if s.header.seq != SKIPPED {
            commands.send_copy(answer(s)).unwrap();
            command_ready.notify().unwrap();
        }
        seen.push((s.header.seq, applied(s), s.counters, s.watchdog_active));
    });
    // The answer to state 10 was due at tick 11: its steps (shown by state 12) applied the
    // command in force before, one answering an earlier state — not the safe input, not zero.
    let (_, (force, voltage), counters, watchdog) = seen
        .iter()
        .find(|s| s.0 == SKIPPED + 2)
        .expect("state 12 read")
        .clone();
    assert!(counters.deadline_misses >= 1, "{counters:?}");
    assert_eq!(watchdog, 0);
    let source = (0..SKIPPED)
        .find(|q| force_for(*q) == force[0])
        .unwrap_or_else(|| panic!("state 12 applied {force:?}: no earlier command's force"));
    assert!(force.iter().all(|f| *f == force_for(source)), "{force:?}");
    assert!(
        voltage.iter().all(|v| *v == voltage_for(source)),
        "{voltage:?}"
    );
    eprintln!(
        "the missed tick applied the answer to state {source}; {} deadline misses in the run",
        seen.last().unwrap().2.deadline_misses
    );
    h.send(ControlKind::Stop, 0.0, 0, [0.0; 4]);
    for p in &mut procs {
        p.expect_success(Duration::from_secs(20));
    }
    drop((commands, command_ready));
    h.assert_cleaned_up();
}
