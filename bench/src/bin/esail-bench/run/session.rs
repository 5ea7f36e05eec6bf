//! The loop of a run: receive every stream, feed the metrics, history and recorder, perform
//! process events, watch the children, stop on Finished, a crash or Ctrl-C.

use crate::children::{Children, Role};
use crate::cpu_hog::CpuHog;
use crate::ports::{BenchPorts, Phases, PollPeriod};
use esail_bench::metrics::Metrics;
use esail_bench::metrics::truth::Truth;
use esail_bench::plots::History;
use esail_bench::record::{
    Checkpoint, EventRecord, RecordMessage, Recorder, StateRecord, TimingRecord, WindowValues,
};
use esail_bench::scenario::{
    CrashPolicy, EventAction, ProcessAction, Scenario, SetpointDeg, TargetProcess, TimedEvent,
};
use esail_bus::runtime::{monotonic_ns, termination_requested, termination_signal};
use esail_bus::{ControlKind, Phase, ProcessKind};
use indicatif::ProgressBar;
use std::time::{Duration, Instant};

/// How the loop ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Ending {
    /// The plant reached the end of the scenario.
    Completed,
    /// A child crashed (under `on-crash = "fail"`, or the plant), or the run stalled.
    Failed(String),
    /// SIGINT or SIGTERM.
    Interrupted(i32),
}

/// A restarted process the bench waits to hear from, to send it the timeline again.
struct AwaitingRestart {
    kind: ProcessKind,
    pid: u32,
}

/// Everything the loop accumulates.
pub struct Session<'a> {
    scenario: &'a Scenario,
    setpoints: Vec<(f64, SetpointDeg)>,
    /// Metrics: index 0 the whole run, then one per distinct assertion window.
    pub metrics: Vec<Metrics>,
    /// History for the plots.
    pub history: History,
    /// The recorder, if recording.
    pub recorder: Option<Recorder>,
    /// Notes for the report.
    pub notes: Vec<String>,
    /// Last simulated time seen, s.
    pub sim_time_s: f64,
    states_seen: u64,
    last_state_seq: Option<u64>,
    last_estimate_state_seq: Option<u64>,
    last_command_state_seq: Option<u64>,
    next_process_event: usize,
    awaiting: Vec<AwaitingRestart>,
    resend_pending: bool,
    progress: ProgressBar,
    started: Instant,
    last_state_at: Instant,
    /// Running cpu-hog children: the event's index, its end (simulated s) and the child.
    hogs: Vec<(usize, f64, CpuHog)>,
    /// Events whose hog was started (or failed to start).
    hogs_started: Vec<usize>,
    hog_wall_s: f64,
    /// Simulated time of the next metrics checkpoint in the record, s.
    next_checkpoint_s: f64,
    last_checkpoint_at: Instant,
}

fn role_of(p: TargetProcess) -> (Role, ProcessKind) {
    match p {
        TargetProcess::Estimator => (Role::Estimator, ProcessKind::Estimator),
        TargetProcess::Controller => (Role::Controller, ProcessKind::Controller),
    }
}

/// Simulated time between two metrics checkpoints in the record, s...
const CHECKPOINT_EVERY_S: f64 = 1.0;
/// ...and the least wall time between them: a checkpoint costs about four states' metrics
/// (`values()`, ~80 µs), so a fast lockstep run (rtf 100+) checkpoints 20 times a wall second
/// instead of at every simulated second. A killed run's recovered report covers its record up
/// to the later of the two before the cut.
const CHECKPOINT_MIN_WALL: Duration = Duration::from_millis(50);

/// Wall time without a new state after which a running plant counts as stalled.
const STALL: Duration = Duration::from_secs(60);

impl<'a> Session<'a> {
    /// A session over `metrics` (whole run first), recording into `recorder`.
    pub fn new(
        scenario: &'a Scenario,
        metrics: Vec<Metrics>,
        recorder: Option<Recorder>,
        progress: ProgressBar,
    ) -> Self {
        Session {
            scenario,
            setpoints: scenario.setpoints(),
            metrics,
            history: History::new(),
            recorder,
            notes: Vec::new(),
            sim_time_s: 0.0,
            states_seen: 0,
            last_state_seq: None,
            last_estimate_state_seq: None,
            last_command_state_seq: None,
            next_process_event: 0,
            awaiting: Vec::new(),
            resend_pending: false,
            progress,
            started: Instant::now(),
            last_state_at: Instant::now(),
            hogs: Vec::new(),
            hogs_started: Vec::new(),
            hog_wall_s: 0.0,
            next_checkpoint_s: CHECKPOINT_EVERY_S,
            last_checkpoint_at: Instant::now(),
        }
    }

    /// Wall time the cpu-hog children ran, s (those still running count until now).
    pub fn cpu_hog_s(&self) -> f64 {
        self.hog_wall_s
    }

    /// Starts the cpu-hog windows that have begun and stops those that have ended.
    fn cpu_hogs(&mut self, children: &mut Children) {
        let now = self.sim_time_s;
        let mut i = 0;
        while i < self.hogs.len() {
            if self.hogs[i].1 <= now {
                let (_, _, hog) = self.hogs.swap_remove(i);
                let (cpu, pid) = (hog.cpu, hog.pid());
                self.hog_wall_s += hog.stop();
                self.event("cpu-hog-end", format!("pid {pid} on CPU {cpu}"), false);
            } else {
                i += 1;
            }
        }
        for (index, ev) in self.scenario.events.iter().enumerate() {
            let EventAction::CpuHog { process } = ev.action else {
                continue;
            };
            if ev.at_s > now || ev.end_s() <= now || self.hogs_started.contains(&index) {
                continue;
            }
            self.hogs_started.push(index);
            let (role, _) = role_of(process);
            let started = children
                .pid(role)
                .ok_or_else(|| anyhow::anyhow!("{} is not running", children.name(role)))
                .and_then(CpuHog::start);
            let detail = match started {
                Ok(hog) => {
                    let detail = format!(
                        "pid {} on CPU {} of {}",
                        hog.pid(),
                        hog.cpu,
                        children.name(role)
                    );
                    self.hogs.push((index, ev.end_s(), hog));
                    detail
                }
                Err(e) => format!("not started: {e:#}"),
            };
            self.event("cpu-hog", detail, true);
        }
    }

    /// Stops every cpu-hog child (the end of the run, whatever ended it).
    pub fn stop_cpu_hogs(&mut self) {
        for (_, _, hog) in self.hogs.drain(..) {
            self.hog_wall_s += hog.stop();
        }
    }

    /// The run-level values the report adds to the metrics' own, as far as the loop knows them.
    pub fn run_values(&self) -> esail_bench::metrics::MetricValues {
        let wall_s = self.wall_s();
        let dropped = self.recorder.as_ref().map_or(0, Recorder::dropped);
        [
            ("run.sim_time_s", self.sim_time_s),
            ("run.wall_time_s", wall_s),
            ("run.rtf_achieved", self.sim_time_s / wall_s.max(1e-9)),
            ("timing.faults.cpu_hog_s", self.cpu_hog_s()),
            ("record.dropped", dropped as f64),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), Some(v)))
        .collect()
    }

    /// Records the report's values so far once a checkpoint's simulated time has come.
    fn checkpoint(&mut self) {
        if self.sim_time_s < self.next_checkpoint_s
            || self.last_checkpoint_at.elapsed() < CHECKPOINT_MIN_WALL
            || self.recorder.is_none()
        {
            return;
        }
        self.last_checkpoint_at = Instant::now();
        self.next_checkpoint_s = (self.sim_time_s / CHECKPOINT_EVERY_S).floor()
            * CHECKPOINT_EVERY_S
            + CHECKPOINT_EVERY_S;
        let mut values = self.metrics[0].values();
        values.extend(self.run_values());
        let windows = self.metrics[1..]
            .iter()
            .filter_map(|m| {
                m.window_s().map(|window_s| WindowValues {
                    window_s,
                    values: m.values(),
                })
            })
            .collect();
        let checkpoint = Checkpoint {
            t_s: self.sim_time_s,
            values,
            windows,
            notes: self.notes.clone(),
        };
        if let Some(r) = &mut self.recorder {
            r.record(RecordMessage::Checkpoint(Box::new(checkpoint)));
        }
    }

    /// Wall time since the session started, s.
    pub fn wall_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Record an event in the MCAP file (and the notes when `note`).
    pub fn event(&mut self, kind: &str, detail: String, note: bool) {
        if note {
            self.notes
                .push(format!("t = {:.1} s: {kind}: {detail}", self.sim_time_s));
        }
        if let Some(r) = &mut self.recorder {
            r.record(RecordMessage::Event(EventRecord {
                t_s: self.sim_time_s,
                wall_ns: monotonic_ns(),
                kind: kind.into(),
                detail,
            }));
        }
    }

    fn setpoint_at(&self, t: f64) -> SetpointDeg {
        let i = self.setpoints.partition_point(|(from, _)| *from <= t);
        self.setpoints[i.saturating_sub(1)].1.normalized()
    }

    /// Drain every stream once.
    fn drain(&mut self, ports: &BenchPorts, phases: &mut Phases) -> anyhow::Result<()> {
        while let Some(sample) = ports.states.receive()? {
            let s = &*sample;
            for m in &mut self.metrics {
                m.on_state(s);
            }
            let truth = Truth::of(s);
            let sp = self.setpoint_at(s.header.sim_time_s);
            self.history.offer(s, &truth, &sp);
            if let Some(r) = &mut self.recorder {
                r.record(RecordMessage::Timing(TimingRecord::of(s)));
                if self
                    .states_seen
                    .is_multiple_of(u64::from(self.scenario.record.state_every))
                {
                    r.record(RecordMessage::State(Box::new(StateRecord::of(s, &truth))));
                }
            }
            self.states_seen += 1;
            self.sim_time_s = s.header.sim_time_s;
            self.last_state_seq = Some(s.header.seq);
            self.last_state_at = Instant::now();
        }
        while let Some(sample) = ports.estimates.receive()? {
            self.last_estimate_state_seq = Some(sample.source.state_seq);
            for m in &mut self.metrics {
                m.on_estimate(&sample);
            }
            if let Some(r) = &mut self.recorder {
                r.record(RecordMessage::Estimate(Box::new(*sample)));
            }
        }
        while let Some(sample) = ports.commands.receive()? {
            self.last_command_state_seq = Some(sample.source.state_seq);
            for m in &mut self.metrics {
                m.on_command(&sample);
            }
            if let Some(r) = &mut self.recorder {
                r.record(RecordMessage::Command(Box::new(*sample)));
            }
        }
        while let Some(s) = ports.status.receive()? {
            phases.note(&s);
            if Phase::try_from(s.phase) == Ok(Phase::Failed) {
                let kind =
                    ProcessKind::try_from(s.process).map_or("?".into(), |k| format!("{k:?}"));
                self.event(
                    "failed",
                    format!("{kind} reported Failed, error code {}", s.error_code),
                    true,
                );
            }
            if let Some(i) = self
                .awaiting
                .iter()
                .position(|a| ProcessKind::try_from(s.process) == Ok(a.kind) && s.pid == a.pid)
            {
                self.awaiting.remove(i);
                self.resend_pending = true;
            }
        }
        Ok(())
    }

    /// Send a restarted process the setpoint in force, the events still to come, and Start
    /// (it missed the timeline sent before the first Start). The other processes receive them
    /// too, which changes nothing for them: every timed event sets a value (a setpoint, a
    /// speed, a fault), so applying it twice is applying it once, and a fault window received
    /// twice is kept once.
    fn resend_timeline(&mut self, ports: &mut BenchPorts) -> anyhow::Result<()> {
        let now = self.sim_time_s;
        let sp = self.setpoint_at(now);
        let current = TimedEvent {
            at_s: now,
            until_s: None,
            action: EventAction::Setpoint {
                sail_angle_deg: Some(sp.sail_angle_deg),
                clock_angle_deg: Some(sp.clock_angle_deg),
                spin_rate_rad_s: Some(sp.spin_rate_rad_s),
            },
        };
        let seed = self.scenario.seed;
        let mut messages = vec![current.to_control(ports.run_id, &sp, seed)];
        // Every fault window again, ended ones too: a window's draws are keyed by its place
        // among its stream's windows, and a receiver keeps one copy of each.
        let windows = |e: &&TimedEvent| e.at_s > now || e.action.is_window();
        for ev in self.scenario.events.iter().filter(windows) {
            messages.push(ev.to_control(ports.run_id, &self.setpoint_at(ev.at_s), seed));
        }
        for msg in messages.into_iter().flatten() {
            ports.send(msg)?;
        }
        ports.send_kind(ControlKind::Start)?;
        self.event("timeline-resent", "to the restarted process".into(), false);
        Ok(())
    }

    /// After the plant's last state, the estimator and controller still answer it: wait for
    /// those answers (up to 2 s) so that every run records and judges the same samples.
    fn drain_the_last_answers(
        &mut self,
        ports: &BenchPorts,
        phases: &mut Phases,
    ) -> anyhow::Result<()> {
        let end = Instant::now() + Duration::from_secs(2);
        loop {
            self.drain(ports, phases)?;
            let last = self.last_state_seq;
            let answered = |seq: Option<u64>| last.is_none() || seq >= last;
            if (answered(self.last_estimate_state_seq) && answered(self.last_command_state_seq))
                || Instant::now() > end
            {
                return Ok(());
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    /// Perform the process events whose time has come.
    fn process_events(&mut self, children: &mut Children) -> anyhow::Result<()> {
        let events = &self.scenario.events;
        while self.next_process_event < events.len() {
            let ev = &events[self.next_process_event];
            let Some((action, target)) = ev.action.process_action() else {
                self.next_process_event += 1;
                continue;
            };
            if ev.at_s > self.sim_time_s {
                break;
            }
            self.next_process_event += 1;
            let (role, kind) = role_of(target);
            let result = match action {
                ProcessAction::Kill => children.signal(role, libc::SIGKILL),
                ProcessAction::Pause => children.signal(role, libc::SIGSTOP),
                ProcessAction::Resume => children.signal(role, libc::SIGCONT),
                ProcessAction::Restart => children.restart(role).map(|()| {
                    if let Some(pid) = children.pid(role) {
                        self.awaiting.push(AwaitingRestart { kind, pid });
                    }
                }),
            };
            let detail = match result {
                Ok(()) => children.name(role),
                Err(e) => format!("{}: {e:#}", children.name(role)),
            };
            self.event(ev.action.kind_name(), detail, true);
        }
        Ok(())
    }

    /// Run until the end of the scenario, a failure or an interruption.
    pub fn drive(
        &mut self,
        ports: &mut BenchPorts,
        children: &mut Children,
        phases: &mut Phases,
    ) -> anyhow::Result<Ending> {
        let duration = self.scenario.duration_s;
        let mut last_progress = Instant::now();
        // Without a terminal (CI, logs), a line every tenth of the run instead of a bar.
        let mut next_line = 0.1;
        let mut poll = PollPeriod::new(
            self.scenario.mode,
            self.scenario.control_hz,
            self.scenario.rtf,
        );
        loop {
            std::thread::sleep(poll.period());
            let states_before = self.states_seen;
            self.drain(ports, phases)?;
            poll.after_drain(self.states_seen - states_before);
            if let Some(r) = &mut self.recorder {
                r.flush_stale();
            }
            self.checkpoint();
            if std::mem::take(&mut self.resend_pending) {
                self.resend_timeline(ports)?;
            }
            self.process_events(children)?;
            self.cpu_hogs(children);
            if termination_requested() {
                return Ok(Ending::Interrupted(termination_signal()));
            }
            if phases.plant == Some(Phase::Finished) {
                self.drain_the_last_answers(ports, phases)?;
                return Ok(Ending::Completed);
            }
            for crash in children.poll_crashes() {
                let what = crash.describe();
                self.event("crash", what.clone(), true);
                let restartable = crash.role != Role::Plant;
                if restartable && self.scenario.on_crash == CrashPolicy::Restart {
                    children.restart(crash.role)?;
                    let kind = if crash.role == Role::Estimator {
                        ProcessKind::Estimator
                    } else {
                        ProcessKind::Controller
                    };
                    if let Some(pid) = children.pid(crash.role) {
                        self.awaiting.push(AwaitingRestart { kind, pid });
                    }
                    self.event("restart", crash.name.clone(), true);
                } else if crash.role == Role::Plant
                    && crash.status.success()
                    && self.sim_time_s >= duration - 1.0 / self.scenario.control_hz
                {
                    // The plant's exit can be seen before its Finished status: the last
                    // answers still count, or two runs would judge different samples.
                    self.drain_the_last_answers(ports, phases)?;
                    return Ok(Ending::Completed);
                } else {
                    return Ok(Ending::Failed(what));
                }
            }
            if phases.plant == Some(Phase::Running) && self.last_state_at.elapsed() > STALL {
                return Ok(Ending::Failed(format!(
                    "no plant state for {} s of wall time",
                    STALL.as_secs()
                )));
            }
            if self.progress.is_hidden()
                && self.sim_time_s >= next_line * duration
                && self.wall_s() > 5.0
            {
                eprintln!(
                    "esail-bench: {:>3.0}%  sim {:.0} s  wall {:.1} s  rtf {:.0}",
                    next_line * 100.0,
                    self.sim_time_s,
                    self.wall_s(),
                    self.sim_time_s / self.wall_s().max(1e-9)
                );
                next_line += 0.1;
            }
            if last_progress.elapsed() > Duration::from_millis(100) {
                last_progress = Instant::now();
                let wall = self.wall_s();
                self.progress
                    .set_position((self.sim_time_s * 1000.0) as u64);
                self.progress.set_message(format!(
                    "sim {:.0}/{:.0} s  wall {:.1} s  rtf {:.0}",
                    self.sim_time_s,
                    duration,
                    wall,
                    self.sim_time_s / wall.max(1e-9)
                ));
            }
        }
    }
}
