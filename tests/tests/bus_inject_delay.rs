//! A timed `inject-delay` on each of the three streams (state, estimate, command), in a
//! realtime run of the three real processes: it takes effect at its simulated time T, not
//! before, and a second event clears it. Read from the timelines the plant publishes: the
//! state's own publish lag (publish − wake) for the state stream, and for the other two the
//! hop of the process in `last_command` (publish − receive of the estimator or controller),
//! keyed by the simulated time of the state the command answers.
//!
//! The delay is a sleep before each publication, so "at least the delay from T on" holds
//! whatever the load; "before T" and "after it is cleared" ask that most hops (three in four,
//! and the median by a factor 5) stay below the delay (each hop takes microseconds on an idle
//! machine, a host stall on a loaded one may stretch a few).

use esail_bus::connect::Mode;
use esail_bus::{ControlKind, Phase, PlantState, ProcessKind};
use esail_tests::harness::Harness;
use esail_tests::procs::workspace_root;
use std::collections::BTreeMap;
use std::time::Duration;

const TIMEOUT: Duration = Duration::from_secs(120);
/// Injected delay, s: half a control tick of wall time at rtf 1 and 10 Hz control.
const DELAY_S: f64 = 0.05;
/// Delay from this simulated time (between control ticks 20 and 21, so that the float
/// time of a tick never sits on it)...
const FROM_S: f64 = 2.05;
/// ...until this one.
const UNTIL_S: f64 = 3.05;
const DURATION_S: f64 = 4.0;
const CONTROL_HZ: f64 = 10.0;

/// Runs the small sail's closed loop in real time with an `inject-delay` on `stream` (wire
/// index 0 state, 1 estimate, 2 command) from [`FROM_S`] to [`UNTIL_S`], and returns, per
/// state the loop answered, its simulated time and the hop the delay lands in, s.
fn run_with_delay(tag: &str, stream: u32) -> BTreeMap<u64, (f64, f64)> {
    let mut h = Harness::new(tag, Mode::Realtime);
    let sail = workspace_root()
        .join("configs/sails/small.toml")
        .display()
        .to_string();
    let duration = DURATION_S.to_string();
    let control_hz = CONTROL_HZ.to_string();
    let mut plant = h.plant(&[
        "--sail",
        &sail,
        "--mode",
        "realtime",
        "--rtf",
        "1",
        "--duration-s",
        &duration,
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
    h.send(
        ControlKind::InjectDelay,
        FROM_S,
        stream,
        [DELAY_S, 0.0, 0.0, 0.0],
    );
    h.send(ControlKind::InjectDelay, UNTIL_S, stream, [0.0; 4]);
    h.send(ControlKind::Start, 0.0, 0, [0.0; 4]);
    let mut hops = BTreeMap::new();
    h.collect_until_finished(TIMEOUT, |s: &PlantState| {
        if stream == 0 {
            let lag_ns = s.header.publish_time_ns.saturating_sub(s.tick_wake_time_ns);
            hops.insert(s.header.seq, (s.header.sim_time_s, lag_ns as f64 * 1e-9));
            return;
        }
        let c = &s.last_command;
        if c.valid == 0 {
            return;
        }
        let (received, published) = if stream == 1 {
            (c.estimator_received_ns, c.estimate_publish_time_ns)
        } else {
            (c.controller_received_ns, c.command_publish_time_ns)
        };
        let hop_s = published.saturating_sub(received) as f64 * 1e-9;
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

/// Every hop of a state at or after [`FROM_S`] and before [`UNTIL_S`] holds the delay; every
/// other one is below it, most far below.
fn assert_delay_from_t(stream: &str, hops: &BTreeMap<u64, (f64, f64)>) {
    let table = || {
        hops.iter()
            .map(|(seq, (t, hop))| format!("{seq}: t {t:.2} s, {:.3} ms", hop * 1e3))
            .collect::<Vec<_>>()
            .join("\n")
    };
    let window = |t: f64| (FROM_S..UNTIL_S).contains(&t);
    let before: Vec<f64> = hops
        .values()
        .filter(|(t, _)| *t < FROM_S)
        .map(|h| h.1)
        .collect();
    let during: Vec<f64> = hops
        .values()
        .filter(|(t, _)| window(*t))
        .map(|h| h.1)
        .collect();
    let after: Vec<f64> = hops
        .values()
        .filter(|(t, _)| *t >= UNTIL_S)
        .map(|h| h.1)
        .collect();
    // The test reads most states (a few may be overwritten on a loaded machine).
    assert!(
        before.len() >= 10 && during.len() >= 5 && after.len() >= 5,
        "{stream}: too few samples ({} before, {} during, {} after)\n{}",
        before.len(),
        during.len(),
        after.len(),
        table()
    );
    for (seq, (t, hop)) in hops {
        if window(*t) {
            assert!(
                *hop >= DELAY_S,
                "{stream}: state {seq} at t = {t} s (delay from {FROM_S} s) took {hop} s\n{}",
                table()
            );
        }
    }
    // Outside the window a host stall may stretch a hop past the delay on a loaded machine
    // (load 10 on 2 cores: 50 ms of run queue happen); the delay itself would stretch all.
    let stalled = before
        .iter()
        .chain(&after)
        .filter(|hop| **hop >= DELAY_S)
        .count();
    assert!(
        stalled * 4 <= before.len() + after.len(),
        "{stream}: {stalled} of {} hops outside the delay's window took the delay or more\n{}",
        before.len() + after.len(),
        table()
    );
    let mut quiet: Vec<f64> = before.iter().chain(&after).copied().collect();
    quiet.sort_by(f64::total_cmp);
    let median = quiet[quiet.len() / 2];
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    eprintln!(
        "{stream}: {} hops before {FROM_S} s (max {:.3} ms), {} during (min {:.3} ms), {} after \
         {UNTIL_S} s (max {:.3} ms); median without delay {:.3} ms",
        before.len(),
        max(&before) * 1e3,
        during.len(),
        min(&during) * 1e3,
        after.len(),
        max(&after) * 1e3,
        median * 1e3
    );
    assert!(
        median < DELAY_S / 5.0,
        "{stream}: median hop without delay {median} s\n{}",
        table()
    );
}

#[test]
fn inject_delay_on_the_state_stream_takes_effect_at_its_time() {
    let hops = run_with_delay("delay-state", 0);
    assert_delay_from_t("state", &hops);
}

#[test]
fn inject_delay_on_the_estimate_stream_takes_effect_at_its_time() {
    let hops = run_with_delay("delay-estimate", 1);
    assert_delay_from_t("estimate", &hops);
}

#[test]
fn inject_delay_on_the_command_stream_takes_effect_at_its_time() {
    let hops = run_with_delay("delay-command", 2);
    assert_delay_from_t("command", &hops);
}
