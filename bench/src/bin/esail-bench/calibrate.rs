//! Calibration: this machine's floor, measured the way cyclictest does (an absolute-deadline
//! timer loop doing no work) and the raw iceoryx2 floor of the plant → estimator → controller →
//! plant hops (the three processes in `--echo` mode).

use crate::children::{Children, Role};
use crate::ports::{BenchPorts, Phases, PollPeriod};
use anyhow::Context;
use esail_bench::metrics::MetricValues;
use esail_bench::metrics::histogram::LatencyHistogram;
use esail_bench::metrics::timing::TimingMetrics;
use esail_bench::scenario::TimingMode;
use esail_bus::connect::Mode;
use esail_bus::runtime::{monotonic_ns, sleep_until_ns, termination_requested};
use esail_bus::{ControlKind, Phase};
use std::path::Path;
use std::time::{Duration, Instant};

/// What a calibration measured.
pub struct Floor {
    /// Timer-loop lateness (wake − deadline).
    pub timer_lateness: LatencyHistogram,
    /// Timer-loop period error.
    pub timer_jitter: LatencyHistogram,
    /// The echo loop's timing (loop latency and hops).
    pub echo: Option<TimingMetrics>,
    /// The raw iceoryx2 chain (crate::raw_floor).
    pub raw: Option<crate::raw_floor::RawFloor>,
    /// Problems met (for the report's notes).
    pub notes: Vec<String>,
}

impl Floor {
    /// The `timing.floor.*` keys.
    pub fn values(&self) -> MetricValues {
        let mut v = MetricValues::new();
        esail_bench::report::histogram_values(
            "timing.floor.tick_lateness_us",
            &self.timer_lateness,
            &mut v,
        );
        esail_bench::report::histogram_values(
            "timing.floor.period_jitter_us",
            &self.timer_jitter,
            &mut v,
        );
        if let Some(raw) = &self.raw {
            let groups = [
                ("timing.floor.raw.loop_latency_us", &raw.loop_latency),
                ("timing.floor.raw.hop.plant_to_estimator_us", &raw.legs[0]),
                (
                    "timing.floor.raw.hop.estimator_to_controller_us",
                    &raw.legs[1],
                ),
                ("timing.floor.raw.hop.controller_to_plant_us", &raw.legs[2]),
            ];
            for (group, hist) in groups {
                esail_bench::report::histogram_values(group, hist, &mut v);
            }
        }
        if let Some(echo) = &self.echo {
            for (group, hist) in echo.histograms().into_iter().skip(2) {
                esail_bench::report::histogram_values(
                    &format!("timing.floor.{group}"),
                    hist,
                    &mut v,
                );
            }
        }
        v
    }
}

/// The absolute-deadline timer loop: `duration_s` of wall time at `tick_hz`, SCHED_FIFO at
/// `fifo` when given and granted (on this thread only).
pub fn timer_floor(
    duration_s: f64,
    tick_hz: f64,
    fifo: Option<u8>,
) -> (LatencyHistogram, LatencyHistogram, Option<String>) {
    let mut lateness = LatencyHistogram::new();
    let mut jitter = LatencyHistogram::new();
    let note = std::thread::scope(|scope| {
        scope
            .spawn(|| {
                let mut note = None;
                // SAFETY: prctl and sched_setscheduler with plain arguments, on this thread.
                unsafe {
                    libc::prctl(libc::PR_SET_TIMERSLACK, 1 as libc::c_ulong);
                    if let Some(p) = fifo {
                        let param = libc::sched_param { sched_priority: i32::from(p) };
                        if libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) != 0 {
                            note = Some(format!(
                                "calibration timer: SCHED_FIFO {p} refused ({}), measured at normal priority",
                                std::io::Error::last_os_error()
                            ));
                        }
                    }
                }
                let period_ns = (1e9 / tick_hz) as u64;
                let ticks = (duration_s * tick_hz).ceil() as u64;
                let start = monotonic_ns() + period_ns;
                let mut last_wake = None;
                for k in 0..ticks {
                    let deadline = start + k * period_ns;
                    if !sleep_until_ns(deadline) || termination_requested() {
                        break;
                    }
                    let wake = monotonic_ns();
                    lateness.record_ns(wake.saturating_sub(deadline));
                    if let Some(last) = last_wake {
                        let period: u64 = wake - last;
                        jitter.record_ns(period.abs_diff(period_ns));
                    }
                    last_wake = Some(wake);
                }
                note
            })
            .join()
            .expect("the timer thread does not panic")
    });
    (lateness, jitter, note)
}

/// How the echo loop runs: the same mode and rates as the run it calibrates.
#[derive(Debug, Clone, Copy)]
pub struct EchoSettings {
    /// Timing mode.
    pub mode: Mode,
    /// Control rate, Hz of simulated time (a divisor of the echo plant's 100 Hz).
    pub control_hz: f64,
    /// Real-time factor (realtime).
    pub rtf: f64,
    /// Realtime: wall time, s. Lockstep: the loop runs as fast as it can for
    /// `LOCKSTEP_ECHO_TICKS` ticks.
    pub duration_s: f64,
}

/// Ticks of a lockstep echo calibration (a few hundred ms on this kind of machine).
const LOCKSTEP_ECHO_TICKS: f64 = 5000.0;

/// The echo loop: the three processes as no-work relays, on the run prefix `prefix`. Logs go
/// to `log_dir`.
pub fn echo_floor(
    bin_dir: &Path,
    log_dir: &Path,
    prefix: &str,
    e: EchoSettings,
) -> anyhow::Result<TimingMetrics> {
    let (mode_name, sim_s) = match e.mode {
        Mode::Realtime => ("realtime", e.duration_s * e.rtf),
        Mode::Lockstep => ("lockstep", LOCKSTEP_ECHO_TICKS / e.control_hz),
    };
    let (rtf, tick_hz) = (e.rtf, e.control_hz * e.rtf);
    let duration_s = match e.mode {
        Mode::Realtime => e.duration_s,
        Mode::Lockstep => 30.0,
    };
    let mut ports = BenchPorts::open(prefix, e.mode, 1, false)?;
    let mut children = Children::default();
    let s = |x: &str| x.to_string();
    children.spawn(
        bin_dir,
        Role::Plant,
        vec![
            s("run"),
            s("--prefix"),
            s(prefix),
            s("--echo"),
            s("--mode"),
            s(mode_name),
            s("--control-hz"),
            e.control_hz.to_string(),
            s("--rtf"),
            rtf.to_string(),
            s("--duration-s"),
            sim_s.to_string(),
            s("--wait-for-start"),
            s("--run-id"),
            s("1"),
        ],
        log_dir.join("calibration-plant.log"),
    )?;
    children.spawn(
        bin_dir,
        Role::Estimator,
        vec![s("--prefix"), s(prefix), s("--echo")],
        log_dir.join("calibration-estimator.log"),
    )?;
    children.spawn(
        bin_dir,
        Role::Controller,
        vec![s("--prefix"), s(prefix), s("--echo")],
        log_dir.join("calibration-controller.log"),
    )?;
    ports
        .wait_ready(&mut children, Duration::from_secs(30))
        .context("starting the echo processes")?;
    ports.send_kind(ControlKind::Start)?;
    let period = (e.mode == Mode::Realtime).then_some((1e9 / tick_hz) as u64);
    let mut timing = TimingMetrics::new(period);
    let mut phases = Phases::default();
    let end = Instant::now() + Duration::from_secs_f64(duration_s * 2.0 + 10.0);
    // As in a run: the bench drains its queues between sleeps, not woken by each state.
    let timing_mode = match e.mode {
        Mode::Lockstep => TimingMode::Lockstep,
        Mode::Realtime => TimingMode::Realtime,
    };
    let mut poll = PollPeriod::new(timing_mode, e.control_hz, e.rtf);
    loop {
        std::thread::sleep(poll.period());
        let mut states = 0;
        while let Some(state) = ports.states.receive()? {
            timing.on_state(&state);
            states += 1;
        }
        poll.after_drain(states);
        while ports.estimates.receive()?.is_some() {}
        while ports.commands.receive()?.is_some() {}
        ports.read_status(&mut phases)?;
        if phases.plant == Some(Phase::Finished) || termination_requested() || Instant::now() > end
        {
            break;
        }
        if let Some(crash) = children.poll_crashes().first() {
            anyhow::bail!("during the echo calibration, {}", crash.describe());
        }
    }
    while let Some(state) = ports.states.receive()? {
        timing.on_state(&state);
    }
    ports.send_kind(ControlKind::Stop)?;
    children.wait_all(Duration::from_secs(5));
    drop(ports);
    Ok(timing)
}

/// Both parts (the echo loop only with the process binaries), and notes on what could not be
/// done. The timer loop runs `timer_s` of wall time at `timer_hz`.
pub fn measure(
    bin_dir: Option<&Path>,
    log_dir: &Path,
    prefix: &str,
    timer_s: f64,
    timer_hz: f64,
    fifo: Option<u8>,
    echo: EchoSettings,
) -> Floor {
    let (timer_lateness, timer_jitter, note) = timer_floor(timer_s, timer_hz, fifo);
    let mut notes: Vec<String> = note.into_iter().collect();
    let raw = raw_floor(log_dir, prefix, echo).unwrap_or_else(|e| {
        notes.push(format!("raw iceoryx2 floor failed: {e:#}"));
        None
    });
    let echo = match bin_dir {
        Some(dir) => match echo_floor(dir, log_dir, prefix, echo) {
            Ok(t) => Some(t),
            Err(e) => {
                notes.push(format!("echo calibration failed: {e:#}"));
                None
            }
        },
        None => None,
    };
    Floor {
        timer_lateness,
        timer_jitter,
        echo,
        raw,
        notes,
    }
}

/// The raw chain with the echo loop's pacing: realtime at the tick rate for its wall time,
/// lockstep back to back for as many round trips as the echo's ticks.
fn raw_floor(
    log_dir: &Path,
    prefix: &str,
    e: EchoSettings,
) -> anyhow::Result<Option<crate::raw_floor::RawFloor>> {
    let exe = std::env::current_exe()?;
    let (tick_hz, trips) = match e.mode {
        Mode::Realtime => {
            let hz = e.control_hz * e.rtf;
            (Some(hz), (e.duration_s * hz).ceil().max(1.0) as u64)
        }
        Mode::Lockstep => (None, LOCKSTEP_ECHO_TICKS as u64),
    };
    crate::raw_floor::measure(&exe, log_dir, prefix, tick_hz, trips).map(Some)
}
