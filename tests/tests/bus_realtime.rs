//! Realtime runs of the three real processes: a run at a high real-time factor with its
//! deadline misses counted, and a controller killed mid-run (watchdog, then a restarted
//! controller resumes control).

use esail_bus::connect::Mode;
use esail_bus::{ControlKind, Phase, PlantCounters, ProcessKind};
use esail_tests::harness::Harness;
use esail_tests::procs::workspace_root;
use std::time::Duration;

const TIMEOUT: Duration = Duration::from_secs(300);
/// Simulated (and, at rtf 1, wall) duration of the run compared with lockstep, s.
const DURATION_S: f64 = 10.0;

fn default_sail_path() -> String {
    workspace_root()
        .join("configs/sails/default.toml")
        .display()
        .to_string()
}

#[test]
fn realtime_run_at_high_rtf_completes_with_misses_counted() {
    let mut h = Harness::new("rt-fast", Mode::Realtime);
    let sail = default_sail_path();
    let mut plant = h.plant(&[
        "--sail",
        &sail,
        "--mode",
        "realtime",
        "--rtf",
        "20",
        "--duration-s",
        "60",
    ]);
    let mut estimator = h.estimator(&[]);
    let mut controller = h.controller(0, &["--law", "spin-rate"]);
    h.wait_ready(Duration::from_secs(60));
    h.send(ControlKind::Start, 0.0, 0, [0.0; 4]);
    let mut last: Option<(u64, f64, PlantCounters)> = None;
    let mut received = 0u64;
    h.collect_until_finished(TIMEOUT, |s| {
        received += 1;
        if let Some((seq, t, _)) = last {
            assert!(
                s.header.seq > seq && s.header.sim_time_s > t,
                "states out of order"
            );
        }
        last = Some((s.header.seq, s.header.sim_time_s, s.counters));
    });
    assert_eq!(h.phase(ProcessKind::Plant), Some(Phase::Finished));
    let (seq, t, c) = last.expect("states received");
    assert_eq!(seq, 600, "last state is control tick 600");
    assert!((t - 60.0).abs() < 1e-9);
    assert_eq!(c.steps, 6000);
    assert!(c.commands_received >= 1, "{c:?}");
    assert_eq!(c.commands_rejected, 0);
    // Each late command missed the tick it was due at first.
    assert!(c.late_commands <= c.deadline_misses, "{c:?}");
    // The bookkeeping adds up whatever the load: with no actuation delay, each of the 600
    // closed ticks 0..599 either had the command answering its state in time or was a miss
    // (the last state's counters are written before any answer to it can come).
    let on_time = c.commands_received - c.late_commands - c.commands_rejected;
    assert_eq!(
        on_time + c.deadline_misses,
        600,
        "on-time commands and misses must cover the 600 ticks: {c:?}"
    );
    eprintln!(
        "realtime rtf 20, default sail, 600 control ticks: {} deadline misses, {} late commands, \
         {} overruns, {} commands received; the test read {received} of 601 states",
        c.deadline_misses, c.late_commands, c.overruns, c.commands_received
    );
    h.stop_and_check_clean(&mut [&mut plant, &mut estimator, &mut controller]);
}

#[test]
fn killed_controller_trips_the_watchdog_and_a_restarted_one_resumes_control() {
    let mut h = Harness::new("rt-kill", Mode::Realtime);
    let sail = default_sail_path();
    let mut plant = h.plant(&[
        "--sail",
        &sail,
        "--mode",
        "realtime",
        "--rtf",
        "10",
        "--duration-s",
        "600",
        "--watchdog-s",
        "3",
        "--actuation-delay-ticks",
        "1",
    ]);
    let mut estimator = h.estimator(&[]);
    let mut first = h.controller(0, &["--law", "spin-rate"]);
    h.wait_ready(Duration::from_secs(60));
    h.send(ControlKind::Start, 0.0, 0, [0.0; 4]);

    // Closed loop running: commands arriving, watchdog quiet. (On a loaded machine the
    // watchdog may already have tripped and resumed: count trips from here.)
    let mut trips_before = 0;
    h.collect_while(TIMEOUT, |s| {
        trips_before = s.counters.watchdog_trips;
        !(s.header.seq >= 100 && s.counters.commands_received >= 50 && s.watchdog_active == 0)
    });
    first.signal(libc::SIGKILL);
    assert!(first.wait_timeout(Duration::from_secs(10)).is_some());

    // The plant keeps integrating on the safe command.
    let mut tripped_at = None;
    h.collect_while(TIMEOUT, |s| {
        if s.watchdog_active == 1
            && s.counters.watchdog_trips > trips_before
            && tripped_at.is_none()
        {
            tripped_at = Some((s.header.sim_time_s, s.counters));
        }
        match tripped_at {
            Some((t, _)) => {
                assert_eq!(s.watchdog_active, 1, "watchdog off with no controller");
                s.header.sim_time_s < t + 3.0
            }
            None => true,
        }
    });
    let (t_trip, at_trip) = tripped_at.unwrap();
    assert_eq!(at_trip.watchdog_trips, trips_before + 1);

    let mut second = h.controller(1, &["--law", "spin-rate"]);
    assert!(h.wait_for(Duration::from_secs(60), |h| {
        h.phase(ProcessKind::Controller)
            .is_some_and(|p| p == Phase::Ready || p == Phase::Running)
            && h.last_status[ProcessKind::Controller as usize]
                .is_some_and(|s| s.pid == second.pid())
    }));
    h.connect_states();
    h.send(ControlKind::Start, 0.0, 0, [0.0; 4]);

    // Control resumes: watchdog off, new commands, the active command answers a recent state.
    // Until then the safe input stays: the watchdog is never cleared without a new command.
    let mut resumed = None;
    h.collect_while(TIMEOUT, |s| {
        let recent = s.active_command_state_seq != u64::MAX
            && s.header.seq.saturating_sub(s.active_command_state_seq) <= 3;
        let new_commands = s.counters.commands_received > at_trip.commands_received;
        assert!(
            s.watchdog_active == 1 || new_commands,
            "watchdog cleared at t = {} s (tripped at {t_trip} s) with no new command: {:?}",
            s.header.sim_time_s,
            s.counters
        );
        if s.watchdog_active == 0 && new_commands && recent {
            resumed = Some(s.counters);
            false
        } else {
            true
        }
    });
    let after = resumed.unwrap();
    assert_eq!(after.watchdog_trips, at_trip.watchdog_trips, "{after:?}");
    // Stop mid-run (the run is long so that a slow restart still lands inside it).
    // The killed controller's node was cleaned when the second one started.
    h.stop_and_check_clean(&mut [&mut plant, &mut estimator, &mut second]);
}

/// With no deadline missed, a realtime run applies every command at the same step as
/// lockstep: its states equal those of the in-process loop bit for bit.
#[test]
fn realtime_run_without_misses_matches_the_in_process_loop() {
    use esail_tests::in_process::{InProcessLoop, LoopConfig, physics_digest};
    let sail_path = workspace_root().join("configs/sails/small.toml");
    let mut config = LoopConfig::new(esail_plant::SailConfig::from_toml_file(&sail_path).unwrap());
    // Two ticks at rtf 1 give each command 200 ms of wall time: no miss even on a loaded
    // machine, as a rule; a miss only shortens the compared stretch (below).
    config.actuation_delay_ticks = 2;
    config.estimator.units = [0, 1, 2];
    let mut expected = Vec::new();
    InProcessLoop::new(&config)
        .unwrap()
        .run(DURATION_S, |s| expected.push(physics_digest(s)))
        .unwrap();

    let mut h = Harness::new("rt-equal", Mode::Realtime);
    let sail = sail_path.display().to_string();
    let mut plant = h.plant(&[
        "--sail",
        &sail,
        "--mode",
        "realtime",
        "--rtf",
        "1",
        "--duration-s",
        &DURATION_S.to_string(),
        "--actuation-delay-ticks",
        "2",
        "--watchdog-s",
        "1000",
    ]);
    let mut estimator = h.estimator(&["--units", "1,2,3"]);
    let mut controller = h.controller(0, &["--law", "spin-rate"]);
    h.wait_ready(Duration::from_secs(60));
    h.send(ControlKind::Start, 0.0, 0, [0.0; 4]);
    // Per state: its seq, its digest, the deadline misses before it and the command in force
    // for its tick's steps (`source.state_seq`).
    let mut got = Vec::new();
    h.collect_until_finished(TIMEOUT, |s| {
        got.push((
            s.header.seq,
            physics_digest(s),
            s.counters.deadline_misses,
            s.active_command_state_seq,
        ));
    });
    h.send(ControlKind::Stop, 0.0, 0, [0.0; 4]);
    for p in [&mut plant, &mut estimator, &mut controller] {
        p.expect_success(Duration::from_secs(20));
    }
    let ticks = (DURATION_S * 10.0) as u64;
    assert_eq!(got.last().map(|g| g.0), Some(ticks));
    // A miss at tick j holds the previous command through tick j, and so does a lost answer
    // (a newer one arriving in time hides it from the miss count): the states up to the
    // first tick that counted a miss or ran a command other than the answer to its state
    // minus two ticks must equal lockstep's; with neither, all of them.
    let mut compared = 0;
    for (seq, digest, misses, active) in &got {
        if *misses > 0 {
            break;
        }
        assert_eq!(
            *digest, expected[*seq as usize],
            "state {seq} differs from lockstep (every command before it applied on time)"
        );
        compared += 1;
        if *seq >= 2 && *active != seq - 2 {
            break;
        }
    }
    let misses = got.last().map_or(0, |g| g.2);
    eprintln!(
        "realtime run: {compared} of {} states compared with lockstep, all equal; {misses} \
         deadline misses",
        got.len()
    );
    assert!(
        compared >= 2,
        "a deadline missed at once: nothing to compare"
    );
    h.assert_cleaned_up();
}
