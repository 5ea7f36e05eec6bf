//! A minimal bench for end-to-end tests and the loop benchmark: it creates the run's bus,
//! starts the real processes, sends Start/Stop and events, and reads every state and status.

use crate::procs::{Proc, binaries, unique_prefix};
use esail_bus::connect::{Bus, Ipc, Join, Mode, Role, Stream, run_resources};
use esail_bus::{BenchControl, ControlKind, Phase, PlantState, ProcessKind, Status};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use std::time::{Duration, Instant};

/// The test's side of one run.
pub struct Harness {
    /// Run prefix.
    pub prefix: String,
    /// The run's bus, created by the harness in its mode.
    pub bus: Bus,
    states: Subscriber<Ipc, PlantState, ()>,
    /// Woken by each state; `None` when the harness polls ([`Harness::polling`]).
    state_ready: Option<Listener<Ipc>>,
    /// Sleep between drains of the state queue when polling.
    poll: Duration,
    status: Subscriber<Ipc, Status, ()>,
    control: Publisher<Ipc, BenchControl, ()>,
    control_ready: Notifier<Ipc>,
    /// Last status of each process kind (index = ProcessKind as usize).
    pub last_status: [Option<Status>; 5],
    /// Process logs.
    pub log_dir: tempfile::TempDir,
}

impl Harness {
    /// Creates the run `<tag>-<pid>-<n>` in `mode`.
    pub fn new(tag: &str, mode: Mode) -> Harness {
        let prefix = unique_prefix(tag);
        let bus = Bus::open(&prefix, Role::Tool, Join::Create(mode)).expect("open bus");
        Harness {
            states: bus.subscriber::<PlantState>().unwrap(),
            state_ready: Some(bus.listener(Stream::State).unwrap()),
            poll: Duration::ZERO,
            status: bus.subscriber::<Status>().unwrap(),
            control: bus.publisher::<BenchControl>().unwrap(),
            control_ready: bus.notifier(Stream::Control).unwrap(),
            last_status: [None; 5],
            log_dir: tempfile::tempdir().unwrap(),
            bus,
            prefix,
        }
    }

    /// Like [`Harness::new`], but the harness is not woken by each state: it drains a
    /// recorder-deep state queue (32 states) every `poll`, as `esail-bench` does, so that a
    /// benchmark's reader is not a fourth process woken at every control tick. `poll` must
    /// be shorter than 32 control ticks of wall time in realtime (states are overwritten)
    /// and is the plant's longest wait in lockstep.
    pub fn polling(tag: &str, mode: Mode, poll: Duration) -> Harness {
        let mut h = Harness::new(tag, mode);
        h.states = h.bus.recording_subscriber::<PlantState>().unwrap();
        h.state_ready = None;
        h.poll = poll;
        h
    }

    /// Waits for states: on the state event (at most 10 ms) or one poll period.
    fn wait_for_states(&self) {
        match &self.state_ready {
            Some(listener) => {
                let _ = listener.timed_wait(|_| {}, Duration::from_millis(10));
            }
            None => std::thread::sleep(self.poll),
        }
    }

    /// Ends the run on the test's side: drops the harness's ports and asserts that nothing
    /// of the run is left in iceoryx2 (its nodes and services), so call it once every
    /// process has exited.
    pub fn assert_cleaned_up(self) {
        let prefix = self.prefix.clone();
        drop(self);
        let left = run_resources(&prefix);
        assert!(left.is_empty(), "run {prefix} left {left:?}");
    }

    /// Sends Stop, expects each of `procs` to exit with success within 20 s, then
    /// [`Harness::assert_cleaned_up`].
    pub fn stop_and_check_clean(self, procs: &mut [&mut Proc]) {
        self.send(ControlKind::Stop, 0.0, 0, [0.0; 4]);
        for p in procs.iter_mut() {
            p.expect_success(Duration::from_secs(20));
        }
        self.assert_cleaned_up();
    }

    /// Starts `esail-plant run --prefix P --wait-for-start <args>`.
    pub fn plant(&self, args: &[&str]) -> Proc {
        let mut all = vec!["run", "--prefix", &self.prefix, "--wait-for-start"];
        all.extend_from_slice(args);
        self.spawn("plant", &binaries().plant, &all)
    }

    /// Starts `esail-estimator --prefix P <args>`.
    pub fn estimator(&self, args: &[&str]) -> Proc {
        let mut all = vec!["--prefix", &self.prefix];
        all.extend_from_slice(args);
        self.spawn("estimator", &binaries().estimator, &all)
    }

    /// Starts `esail-controller --prefix P <args>` (log `controller-<n>.log` for the n-th).
    pub fn controller(&self, n: usize, args: &[&str]) -> Proc {
        let mut all = vec!["--prefix", &self.prefix];
        all.extend_from_slice(args);
        self.spawn(&format!("controller-{n}"), &binaries().controller, &all)
    }

    fn spawn(&self, name: &str, program: &std::path::Path, args: &[&str]) -> Proc {
        let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        Proc::spawn(name, program, &args, self.log_dir.path())
    }

    /// Polls `condition` every ms (reading statuses) until it holds or `timeout` passes.
    pub fn wait_for(
        &mut self,
        timeout: Duration,
        mut condition: impl FnMut(&mut Harness) -> bool,
    ) -> bool {
        let start = Instant::now();
        while start.elapsed() < timeout {
            self.read_status();
            if condition(self) {
                return true;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        false
    }

    /// Waits until the plant, estimator and controller report Ready (or later), i.e. their
    /// subscriptions exist. Panics after `timeout`.
    pub fn wait_ready(&mut self, timeout: Duration) {
        let ok = self.wait_for(timeout, |h| {
            [
                ProcessKind::Plant,
                ProcessKind::Estimator,
                ProcessKind::Controller,
            ]
            .iter()
            .all(|&k| h.last_status[k as usize].is_some())
        });
        assert!(
            ok,
            "processes not ready within {timeout:?}: {:?}",
            self.last_status.map(|s| s.map(|s| s.phase))
        );
        // The plant's state publisher exists now: connect before Start, lose nothing.
        self.connect_states();
    }

    /// Connects the harness's state subscriber to the plant's publisher (see
    /// [`Bus::connect_to_publishers`]); [`Harness::wait_ready`] does it.
    pub fn connect_states(&self) {
        self.bus
            .connect_to_publishers(&self.states)
            .expect("connect to the state publisher");
    }

    /// Publishes a control message of `kind` taking effect at `sim_time_s`.
    pub fn send(&self, kind: ControlKind, sim_time_s: f64, index: u32, values: [f64; 4]) {
        let mut message = BenchControl::new(kind);
        message.header.sim_time_s = sim_time_s;
        message.index = index;
        message.values = values;
        self.control.send_copy(message).expect("send control");
        self.control_ready.notify().expect("notify control");
    }

    /// Publishes a control message as it is (a fault window, say).
    pub fn send_message(&self, message: BenchControl) {
        self.control.send_copy(message).expect("send control");
        self.control_ready.notify().expect("notify control");
    }

    /// Reads every status waiting.
    pub fn read_status(&mut self) {
        while let Some(status) = self.status.receive().expect("status") {
            if let Some(slot) = self.last_status.get_mut(status.process as usize) {
                *slot = Some(*status);
            }
        }
    }

    /// Phase of the last status of `process`.
    pub fn phase(&self, process: ProcessKind) -> Option<Phase> {
        self.last_status[process as usize].and_then(|s| Phase::try_from(s.phase).ok())
    }

    /// Calls `on_state` for every state until the plant reports Finished or Failed (or
    /// `timeout` passes: panics), waking on the state event.
    pub fn collect_until_finished(
        &mut self,
        timeout: Duration,
        mut on_state: impl FnMut(&PlantState),
    ) {
        let start = Instant::now();
        loop {
            self.wait_for_states();
            while let Some(state) = self.states.receive().expect("state") {
                on_state(&state);
            }
            self.read_status();
            if matches!(
                self.phase(ProcessKind::Plant),
                Some(Phase::Finished | Phase::Failed)
            ) {
                // Last states published before the status.
                while let Some(state) = self.states.receive().expect("state") {
                    on_state(&state);
                }
                return;
            }
            assert!(
                start.elapsed() < timeout,
                "plant did not finish within {timeout:?}"
            );
        }
    }

    /// Like [`collect_until_finished`](Self::collect_until_finished) but returns after
    /// `on_state` returns false.
    pub fn collect_while(
        &mut self,
        timeout: Duration,
        mut on_state: impl FnMut(&PlantState) -> bool,
    ) {
        let start = Instant::now();
        loop {
            self.wait_for_states();
            while let Some(state) = self.states.receive().expect("state") {
                if !on_state(&state) {
                    return;
                }
            }
            self.read_status();
            assert!(
                start.elapsed() < timeout,
                "condition not reached within {timeout:?}"
            );
        }
    }
}
