//! Timing faults (delay, jitter, drop, stale) on each of the three streams, with the three
//! real processes:
//! - lockstep: a run with faults on every stream is bit-identical to a second one and to the
//!   in-process loop with the same faults (and differs from a run without them); a command
//!   delay of N ticks moves the command's activation by N; dropped and stale commands hold the
//!   one in force;
//! - realtime: a wall-time delay on each stream lands in that stream's hop while its window
//!   lasts, and not before or after.

use esail_bus::connect::Mode;
use esail_bus::faults::{Distribution, FaultKind, FaultStream, FaultWindow, encode_stream_fault};
use esail_bus::{BenchControl, ControlKind, Phase, PlantState, ProcessKind};
use esail_plant::SailConfig;
use esail_tests::harness::Harness;
use esail_tests::in_process::{InProcessLoop, LoopConfig, physics_digest};
use esail_tests::procs::workspace_root;
use std::collections::BTreeMap;
use std::time::Duration;

const TIMEOUT: Duration = Duration::from_secs(120);
const CONTROL_HZ: f64 = 10.0;
const SEED: u64 = 42;

fn small_sail() -> String {
    workspace_root()
        .join("configs/sails/small.toml")
        .display()
        .to_string()
}

fn fault(stream: FaultStream, from_s: f64, until_s: f64, kind: FaultKind) -> BenchControl {
    let window = FaultWindow {
        from_s,
        until_s,
        kind,
    };
    encode_stream_fault(stream, &window, SEED)
}

/// Faults on every stream, of every kind, some overlapping. Window edges sit between ticks.
fn every_fault() -> Vec<BenchControl> {
    use FaultStream::{Command, Estimate, State};
    let jitter = |distribution_ms| FaultKind::Jitter { distribution_ms };
    vec![
        fault(State, 1.05, 3.05, FaultKind::Delay { delay_ms: 300.0 }),
        fault(State, 4.05, 5.05, FaultKind::Stale),
        fault(State, 5.55, 6.55, FaultKind::Drop { probability: 0.5 }),
        fault(
            Estimate,
            2.05,
            4.05,
            jitter(Distribution::Exponential { mean: 150.0 }),
        ),
        fault(
            Estimate,
            6.05,
            7.05,
            FaultKind::DropBurst { burst: 2, every: 5 },
        ),
        fault(Estimate, 7.55, 8.05, FaultKind::Stale),
        fault(Command, 0.55, 2.55, FaultKind::Delay { delay_ms: 200.0 }),
        fault(
            Command,
            3.05,
            5.05,
            jitter(Distribution::Normal {
                mean: 100.0,
                std: 100.0,
            }),
        ),
        fault(Command, 5.05, 6.05, FaultKind::Drop { probability: 0.4 }),
        fault(Command, 8.05, 9.05, FaultKind::Stale),
    ]
}

/// A lockstep bus run of the small sail for `duration_s` with `faults` and actuation delay
/// `delay_ticks`: every state it published.
fn lockstep_run(
    tag: &str,
    duration_s: f64,
    delay_ticks: u64,
    faults: &[BenchControl],
) -> Vec<PlantState> {
    let mut h = Harness::new(tag, Mode::Lockstep);
    let (sail, duration, delay) = (
        small_sail(),
        duration_s.to_string(),
        delay_ticks.to_string(),
    );
    let mut plant = h.plant(&[
        "--sail",
        &sail,
        "--duration-s",
        &duration,
        "--actuation-delay-ticks",
        &delay,
    ]);
    let mut estimator = h.estimator(&["--units", "1,2,3"]);
    let mut controller = h.controller(0, &["--law", "spin-rate"]);
    h.wait_ready(Duration::from_secs(60));
    for message in faults {
        h.send_message(*message);
    }
    h.send(ControlKind::Start, 0.0, 0, [0.0; 4]);
    let mut states = Vec::new();
    h.collect_until_finished(TIMEOUT, |s| states.push(*s));
    assert_eq!(
        h.phase(ProcessKind::Plant),
        Some(Phase::Finished),
        "{}",
        plant.log_text()
    );
    let ticks = (duration_s * CONTROL_HZ).round() as usize + 1;
    assert_eq!(
        states.len(),
        ticks,
        "{tag}: every state received\n{}",
        plant.log_text()
    );
    h.stop_and_check_clean(&mut [&mut plant, &mut estimator, &mut controller]);
    states
}

fn in_process_run(duration_s: f64, delay_ticks: u64, faults: &[BenchControl]) -> Vec<PlantState> {
    let mut config = LoopConfig::new(SailConfig::from_toml_file(small_sail()).unwrap());
    config.estimator.units = [0, 1, 2];
    config.actuation_delay_ticks = delay_ticks;
    config.faults = faults.to_vec();
    let mut states = Vec::new();
    InProcessLoop::new(&config)
        .unwrap()
        .run(duration_s, |s| states.push(*s))
        .unwrap();
    states
}

fn digests(states: &[PlantState]) -> Vec<u64> {
    states.iter().map(physics_digest).collect()
}

#[test]
fn lockstep_faults_on_every_stream_are_bit_identical_across_runs_and_to_the_in_process_loop() {
    const DURATION_S: f64 = 10.0;
    let faults = every_fault();
    let first = digests(&lockstep_run("faults-a", DURATION_S, 0, &faults));
    let second = digests(&lockstep_run("faults-b", DURATION_S, 0, &faults));
    assert_eq!(
        first, second,
        "two lockstep runs with the same faults differ"
    );
    let in_process = digests(&in_process_run(DURATION_S, 0, &faults));
    let mismatch = first.iter().zip(&in_process).position(|(a, b)| a != b);
    assert_eq!(
        mismatch, None,
        "bus and in-process loops diverge at this tick"
    );
    assert_eq!(first.len(), in_process.len());
    // The faults changed the run: without them the trajectory is another one.
    let clean = digests(&in_process_run(DURATION_S, 0, &[]));
    let first_change = clean.iter().zip(&first).position(|(a, b)| a != b);
    assert!(
        first_change.is_some_and(|tick| (5..=7).contains(&tick)),
        "the first fault (command delay from 0.55 s) shows from tick 6: {first_change:?}"
    );
}

/// Active command (the state it answers) at each tick.
fn active_commands(states: &[PlantState]) -> Vec<u64> {
    states.iter().map(|s| s.active_command_state_seq).collect()
}

#[test]
fn a_lockstep_command_delay_of_n_ticks_moves_the_activation_by_n() {
    use FaultStream::Command;
    // 300 ms = 3 ticks from t = 2 s (state 20) to 4 s, on top of one tick of actuation delay;
    // the commands of states 45..=47 dropped; from 5.05 s to 5.55 s the previous command again.
    let faults = [
        fault(Command, 1.95, 3.95, FaultKind::Delay { delay_ms: 300.0 }),
        fault(
            Command,
            4.45,
            4.75,
            FaultKind::DropBurst { burst: 1, every: 1 },
        ),
        fault(Command, 5.05, 5.55, FaultKind::Stale),
    ];
    let states = lockstep_run("faults-activation", 7.0, 1, &faults);
    let active = active_commands(&states);
    let expected: Vec<u64> = (0..active.len() as u64)
        .map(|j| match j {
            0 => u64::MAX,    // the safe input before the first command is due
            21..=23 => 19,    // commands 20, 21, 22 are held: 19 stays in force
            24..=40 => j - 4, // command k activates at k + 1 + 3
            // 41: command 40 comes at once (38, 39 are overtaken and discarded);
            // 46..=48: 45, 46, 47 dropped, 44 held; 51..=56: stale, 50 again.
            46..=48 => 44,
            51..=56 => 50,
            _ => j - 1,
        })
        .collect();
    assert_eq!(active, expected);
    // The in-process loop realises the same.
    assert_eq!(active_commands(&in_process_run(7.0, 1, &faults)), expected);
}

/// Injected delay in the realtime test, s: half a control tick of wall time at rtf 1.
const DELAY_S: f64 = 0.05;
/// Delay from this simulated time (between control ticks 20 and 21)...
const FROM_S: f64 = 2.05;
/// ...until this one.
const UNTIL_S: f64 = 3.05;

/// Runs the small sail's closed loop in real time with a delay on `stream` from [`FROM_S`]
/// to [`UNTIL_S`], and returns, per state the loop answered, its simulated time and the hop
/// the delay lands in (the wire time from the stream's publisher to its receiver), s.
fn realtime_run_with_delay(tag: &str, stream: FaultStream) -> BTreeMap<u64, (f64, f64)> {
    let mut h = Harness::new(tag, Mode::Realtime);
    let (sail, control_hz) = (small_sail(), CONTROL_HZ.to_string());
    let mut plant = h.plant(&[
        "--sail",
        &sail,
        "--mode",
        "realtime",
        "--rtf",
        "1",
        "--duration-s",
        "4",
        "--control-hz",
        &control_hz,
        "--actuation-delay-ticks",
        "1",
        "--watchdog-s",
        "1000",
    ]);
    let mut estimator = h.estimator(&["--units", "1,2,3"]);
    let mut controller = h.controller(0, &["--law", "spin-rate"]);
    h.wait_ready(Duration::from_secs(60));
    let delay = FaultKind::Delay {
        delay_ms: DELAY_S * 1e3,
    };
    h.send_message(fault(stream, FROM_S, UNTIL_S, delay));
    h.send(ControlKind::Start, 0.0, 0, [0.0; 4]);
    let mut hops = BTreeMap::new();
    h.collect_until_finished(TIMEOUT, |s: &PlantState| {
        let c = &s.last_command;
        if c.valid == 0 {
            return;
        }
        let (published, received) = match stream {
            FaultStream::State => (c.state_publish_time_ns, c.estimator_received_ns),
            FaultStream::Estimate => (c.estimate_publish_time_ns, c.controller_received_ns),
            FaultStream::Command => (c.command_publish_time_ns, c.plant_received_ns),
        };
        let hop_s = received.saturating_sub(published) as f64 * 1e-9;
        hops.insert(c.state_seq, (c.state_seq as f64 / CONTROL_HZ, hop_s));
    });
    assert_eq!(
        h.phase(ProcessKind::Plant),
        Some(Phase::Finished),
        "{}",
        plant.log_text()
    );
    h.stop_and_check_clean(&mut [&mut plant, &mut estimator, &mut controller]);
    hops
}

/// Every hop of a state in the window holds the delay; every other one is below it.
fn assert_delay_in_window(stream: FaultStream, hops: &BTreeMap<u64, (f64, f64)>) {
    let name = stream.name();
    let table = || {
        hops.iter()
            .map(|(seq, (t, hop))| format!("{seq}: t {t:.2} s, {:.3} ms", hop * 1e3))
            .collect::<Vec<_>>()
            .join("\n")
    };
    let window = |t: f64| (FROM_S..UNTIL_S).contains(&t);
    let count = |f: &dyn Fn(f64) -> bool| hops.values().filter(|(t, _)| f(*t)).count();
    let (before, during, after) = (
        count(&|t| t < FROM_S),
        count(&|t| window(t)),
        count(&|t| t >= UNTIL_S),
    );
    // The plant reads most commands (a few may be overwritten on a loaded machine).
    assert!(
        before >= 10 && during >= 5 && after >= 5,
        "{name}: too few samples ({before} before, {during} during, {after} after)\n{}",
        table()
    );
    for (seq, (t, hop)) in hops {
        assert_eq!(
            *hop >= DELAY_S,
            window(*t),
            "{name}: state {seq} at t = {t} s (delay from {FROM_S} s to {UNTIL_S} s) took {hop} s\n{}",
            table()
        );
    }
}

#[test]
fn a_realtime_delay_on_the_state_stream_lasts_its_window() {
    let stream = FaultStream::State;
    assert_delay_in_window(stream, &realtime_run_with_delay("delay-state", stream));
}

#[test]
fn a_realtime_delay_on_the_estimate_stream_lasts_its_window() {
    let stream = FaultStream::Estimate;
    assert_delay_in_window(stream, &realtime_run_with_delay("delay-estimate", stream));
}

#[test]
fn a_realtime_delay_on_the_command_stream_lasts_its_window() {
    let stream = FaultStream::Command;
    assert_delay_in_window(stream, &realtime_run_with_delay("delay-command", stream));
}
