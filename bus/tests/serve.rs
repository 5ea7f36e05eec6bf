//! The serve loop of the estimator and controller, run on a thread of the test process
//! against a bus under a unique prefix; the test plays the plant (or the estimator) and the
//! bench: it publishes the inputs and control messages and reads the answers and statuses.

use esail_bus::connect::{Bus, Ipc, Join, Mode, Role, Stream, run_resources};
use esail_bus::faults::{
    Distribution, FaultKind, FaultStream, FaultWindow, encode_slow_compute, encode_stream_fault,
};
use esail_bus::process::loan_in_place;
use esail_bus::serve::{
    ControllerStage, Echo, EstimatorStage, Responder, ServeEnd, ServeOptions, ServeOutcome, Stage,
    serve,
};
use esail_bus::{BenchControl, Command, ControlKind, Estimate, Phase, ProcessKind, Status};
use iceoryx2::port::subscriber::Subscriber;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

const DELAY_S: f64 = 0.03;
const OPTIONS: ServeOptions = ServeOptions {
    stop_when_plant_gone: false,
    log: false,
};

fn prefix(test: &str) -> String {
    format!("serve-{test}-{}", std::process::id())
}

/// The test's side of the run: the upstream publisher of `S::In`, the subscriber of
/// `S::Out` and the control publisher.
struct Upstream<S: Stage> {
    bus: Bus,
    inputs: iceoryx2::port::publisher::Publisher<Ipc, S::In, ()>,
    input_ready: iceoryx2::port::notifier::Notifier<Ipc>,
    outputs: Subscriber<Ipc, S::Out, ()>,
    control: iceoryx2::port::publisher::Publisher<Ipc, BenchControl, ()>,
    control_ready: iceoryx2::port::notifier::Notifier<Ipc>,
}

impl<S: Stage> Upstream<S> {
    fn new(prefix: &str) -> Self {
        let bus = Bus::open(prefix, Role::Tool, Join::Create(Mode::Lockstep)).unwrap();
        Upstream {
            inputs: bus.publisher::<S::In>().unwrap(),
            input_ready: bus
                .notifier(<S::In as esail_bus::connect::Payload>::STREAM)
                .unwrap(),
            outputs: bus.subscriber::<S::Out>().unwrap(),
            control: bus.publisher::<BenchControl>().unwrap(),
            control_ready: bus.notifier(Stream::Control).unwrap(),
            bus,
        }
    }

    /// Waits until the serve loop's ports exist (its output publisher is made last).
    fn wait_for_server(&self) {
        let start = Instant::now();
        while self
            .bus
            .publisher_count(<S::Out as esail_bus::connect::Payload>::STREAM)
            == 0
        {
            assert!(start.elapsed() < Duration::from_secs(60), "server not up");
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    fn send_control(&self, kind: ControlKind, at_s: f64, index: u32, values: [f64; 4]) {
        let mut message = BenchControl::new(kind);
        message.header.sim_time_s = at_s;
        message.index = index;
        message.values = values;
        self.send(message);
    }

    fn send(&self, message: BenchControl) {
        self.control.send_copy(message).unwrap();
        self.control_ready.notify().unwrap();
    }

    /// A slow-compute window of `DELAY_S` per answer for `process`.
    fn send_slow_compute(&self, process: ProcessKind, from_s: f64, until_s: f64) {
        let extra = Distribution::Constant {
            value: DELAY_S * 1e6,
        };
        self.send(encode_slow_compute(process, from_s, until_s, extra, 0));
    }

    /// Publishes one input (filled by `fill`) and waits for its answer.
    fn round_trip(&self, fill: impl FnOnce(&mut S::In)) -> Box<S::Out>
    where
        S::Out: Copy,
    {
        let mut sample = loan_in_place(&self.inputs).unwrap();
        fill(sample.payload_mut());
        sample.send().unwrap();
        self.input_ready.notify().unwrap();
        let start = Instant::now();
        loop {
            if let Some(out) = self.outputs.receive().unwrap() {
                return Box::new(*out);
            }
            assert!(start.elapsed() < Duration::from_secs(60), "no answer");
            std::thread::sleep(Duration::from_micros(100));
        }
    }

    /// A status subscriber made once the server is up, after its first `Ready` status from
    /// `process` (the heartbeat repeats it every 100 ms). Made before the server's status
    /// publisher exists, a subscriber can fail to connect to it while it is being created
    /// (iceoryx2 warns "Unable to establish connection to new sender" and delivers nothing
    /// from it; seen once on a loaded machine).
    fn status_after_ready(&self, process: ProcessKind) -> Subscriber<Ipc, Status, ()> {
        let status = self.bus.subscriber::<Status>().unwrap();
        let start = Instant::now();
        loop {
            assert!(start.elapsed() < Duration::from_secs(60), "no Ready status");
            match status.receive().unwrap() {
                Some(s) if s.process == process as u32 && s.phase == Phase::Ready as u32 => {
                    return status;
                }
                Some(_) => {}
                None => std::thread::sleep(Duration::from_micros(100)),
            }
        }
    }

    /// The phases the server's statuses went through until `last` (read while its status
    /// publisher lives: samples of a publisher that has gone are not delivered).
    fn phases_until(
        &self,
        status: &Subscriber<Ipc, Status, ()>,
        process: ProcessKind,
        last: Phase,
    ) -> Vec<Phase> {
        let mut phases = Vec::new();
        let start = Instant::now();
        while phases.last() != Some(&last) {
            assert!(start.elapsed() < Duration::from_secs(60), "{phases:?}");
            match status.receive().unwrap() {
                Some(s) if s.process == process as u32 => {
                    phases.push(Phase::try_from(s.phase).unwrap());
                }
                Some(_) => {}
                None => std::thread::sleep(Duration::from_micros(100)),
            }
        }
        phases
    }
}

fn spawn<S, R>(
    prefix: &str,
    stage: S,
    make: impl FnOnce() -> R + Send + 'static,
) -> JoinHandle<(ServeOutcome, R)>
where
    S: Stage + Send + 'static,
    R: Responder<S::In, S::Out> + Send + 'static,
{
    let prefix = prefix.to_string();
    std::thread::spawn(move || {
        let bus = Bus::open(
            &prefix,
            S::ROLE,
            Join::Existing {
                timeout: Duration::from_secs(60),
            },
        )
        .unwrap();
        let mut responder = make();
        let outcome = serve(&bus, stage, &mut responder, OPTIONS).unwrap();
        (outcome, responder)
    })
}

/// Wall time between receiving the input and publishing the answer, s.
fn hold_s(source: &esail_bus::SourceRef, publish_time_ns: u64) -> f64 {
    (publish_time_ns - source.received_time_ns) as f64 * 1e-9
}

#[test]
fn estimator_echo_is_slowed_from_the_first_state_in_a_slow_compute_window() {
    let p = prefix("estimator");
    let up = Upstream::<EstimatorStage>::new(&p);
    let server = spawn(&p, EstimatorStage, || Echo);
    up.wait_for_server();
    let status = up.status_after_ready(ProcessKind::Estimator);
    up.send_control(ControlKind::Start, 0.0, 0, [0.0; 4]);
    // Slow compute of the estimator from t = 1 s to 2 s, and of the controller (not itself).
    up.send_slow_compute(ProcessKind::Estimator, 1.0, 2.0);
    up.send_slow_compute(ProcessKind::Controller, 0.0, 10.0);
    let mut holds = Vec::new();
    for (seq, t) in [0.0, 0.5, 0.9, 1.0, 1.5].into_iter().enumerate() {
        let out = up.round_trip(|s| {
            s.header.seq = seq as u64;
            s.header.sim_time_s = t;
            s.header.step = 10 * seq as u64;
            s.header.publish_time_ns = 1_000 + seq as u64;
            s.n_main = 7;
        });
        assert_eq!(out.header.seq, seq as u64);
        assert_eq!(out.header.sim_time_s, t);
        assert_eq!(out.header.step, 10 * seq as u64);
        assert_eq!(out.source.state_seq, seq as u64);
        assert_eq!(out.source.state_publish_time_ns, 1_000 + seq as u64);
        assert_eq!((out.n_main, out.valid), (7, 0));
        holds.push(hold_s(&out.source, out.header.publish_time_ns));
    }
    // The window ends at t = 2 s.
    let out = up.round_trip(|s| {
        s.header.seq = 6; // state 5 lost
        s.header.sim_time_s = 2.0;
    });
    holds.push(hold_s(&out.source, out.header.publish_time_ns));
    for (i, hold) in holds.iter().enumerate() {
        let delayed = (3..5).contains(&i);
        assert_eq!(
            *hold >= DELAY_S,
            delayed,
            "answer {i} held {hold} s: {holds:?}"
        );
        if !delayed {
            // Far below the extra time (and the controller's window is never applied).
            assert!(*hold < DELAY_S / 2.0, "answer {i} held {hold} s: {holds:?}");
        }
    }
    up.send_control(ControlKind::Stop, 0.0, 0, [0.0; 4]);
    let phases = up.phases_until(&status, ProcessKind::Estimator, Phase::Finished);
    assert!(phases.contains(&Phase::Running), "Ready, then {phases:?}");
    let (outcome, _) = server.join().unwrap();
    assert_eq!(
        outcome,
        ServeOutcome {
            end: ServeEnd::Stopped,
            answered: 6,
            lost: 1
        }
    );
    drop((status, up));
    let left = run_resources(&p);
    assert!(left.is_empty(), "run {p} left {left:?}");
}

/// Records the setpoint value and simulated time of each answer.
#[derive(Default)]
struct Recorder {
    setpoint: f64,
    answered: Vec<(f64, f64)>,
}

impl Responder<Estimate, Command> for Recorder {
    fn respond(&mut self, estimate: &Estimate, out: &mut Command) {
        self.answered
            .push((estimate.header.sim_time_s, self.setpoint));
        out.n_main = estimate.n_main;
        out.actuators = 0;
    }
    fn handles(&self, kind: ControlKind) -> bool {
        kind == ControlKind::Setpoint
    }
    fn on_event(&mut self, event: &BenchControl) {
        self.setpoint = event.values[0];
    }
    fn label(&self) -> &str {
        "recorder"
    }
}

#[test]
fn controller_applies_timed_events_at_their_time_and_links_the_command() {
    let p = prefix("controller");
    let up = Upstream::<ControllerStage>::new(&p);
    let server = spawn(&p, ControllerStage, Recorder::default);
    up.wait_for_server();
    up.send_control(ControlKind::Setpoint, 1.0, 0, [0.25, 0.0, 0.0, 0.0]);
    up.send_control(ControlKind::Setpoint, 3.0, 0, [0.5, 0.0, 0.0, 0.0]);
    up.send_slow_compute(ProcessKind::Controller, 2.0, f64::INFINITY);
    // Not the controller: ignored.
    up.send_slow_compute(ProcessKind::Estimator, 0.0, 10.0);
    let mut holds = Vec::new();
    for (seq, t) in [0.0, 1.0, 1.5, 2.5, 3.0].into_iter().enumerate() {
        let out = up.round_trip(|e| {
            e.header.seq = 100 + seq as u64;
            e.header.sim_time_s = t;
            e.header.publish_time_ns = 5_000 + seq as u64;
            e.source.state_seq = seq as u64;
            e.source.state_publish_time_ns = 4_000 + seq as u64;
            e.source.compute_ns = 77;
            e.n_main = 5;
        });
        assert_eq!(out.header.seq, seq as u64);
        assert_eq!(out.header.sim_time_s, t);
        assert_eq!(out.source.state_seq, seq as u64);
        assert_eq!(out.source.state_publish_time_ns, 4_000 + seq as u64);
        assert_eq!(out.estimate_seq, 100 + seq as u64);
        assert_eq!(out.estimate_publish_time_ns, 5_000 + seq as u64);
        assert_eq!(out.estimator_source.compute_ns, 77);
        assert_eq!(out.reserved, 0);
        assert_eq!(out.n_main, 5);
        holds.push(hold_s(&out.source, out.header.publish_time_ns));
    }
    up.send_control(ControlKind::Stop, 0.0, 0, [0.0; 4]);
    let (outcome, recorder) = server.join().unwrap();
    assert_eq!(outcome.end, ServeEnd::Stopped);
    assert_eq!(outcome.answered, 5);
    assert_eq!(
        recorder.answered,
        vec![
            (0.0, 0.0),
            (1.0, 0.25),
            (1.5, 0.25),
            (2.5, 0.25),
            (3.0, 0.5)
        ]
    );
    for (i, hold) in holds.iter().enumerate() {
        if i >= 3 {
            assert!(*hold >= DELAY_S, "answer {i} held {hold} s: {holds:?}");
        } else {
            assert!(*hold < DELAY_S / 2.0, "answer {i} held {hold} s: {holds:?}");
        }
    }
    drop(up);
    let left = run_resources(&p);
    assert!(left.is_empty(), "run {p} left {left:?}");
}

#[test]
fn a_plant_that_has_gone_ends_the_loop() {
    let p = prefix("plant-gone");
    let up = Upstream::<EstimatorStage>::new(&p);
    let prefix = p.clone();
    let server = std::thread::spawn(move || {
        let bus = Bus::open(&prefix, Role::Estimator, Join::existing()).unwrap();
        let options = ServeOptions {
            log: false,
            ..ServeOptions::default()
        };
        serve(&bus, EstimatorStage, &mut Echo, options).unwrap()
    });
    up.wait_for_server();
    let _ = up.round_trip(|s| s.header.seq = 0);
    drop((
        up.inputs,
        up.input_ready,
        up.outputs,
        up.control,
        up.control_ready,
    ));
    let outcome = server.join().unwrap();
    assert_eq!(outcome.end, ServeEnd::PlantGone);
    assert_eq!(outcome.answered, 1);
    drop(up.bus);
    let left = run_resources(&p);
    assert!(left.is_empty(), "run {p} left {left:?}");
}

/// Records the estimate sequence numbers it is handed.
#[derive(Default)]
struct Handed {
    seqs: Vec<u64>,
}

impl Responder<Estimate, Command> for Handed {
    fn respond(&mut self, estimate: &Estimate, out: &mut Command) {
        self.seqs.push(estimate.header.seq);
        out.n_main = estimate.n_main;
        out.actuators = 0;
        // The answer's content says which estimate it was computed from.
        out.hub_torque_nm = [estimate.header.seq as f64, 0.0, 0.0];
    }
    fn label(&self) -> &str {
        "handed"
    }
}

/// Lockstep: a delay of two ticks, a drop burst and a stale window on the estimate stream.
/// Every estimate is still answered, naming its own tick (the plant waits for it); what the
/// law is handed is held back, missing (hold-last answer) or the previous estimate again.
#[test]
fn controller_realises_estimate_faults_and_answers_every_tick_in_lockstep() {
    let p = prefix("faults");
    let up = Upstream::<ControllerStage>::new(&p);
    let server = spawn(&p, ControllerStage, Handed::default);
    up.wait_for_server();
    let window = |from_s, until_s, kind| FaultWindow {
        from_s,
        until_s,
        kind,
    };
    for w in [
        window(0.3, 0.6, FaultKind::Delay { delay_ms: 200.0 }),
        window(1.0, 1.2, FaultKind::DropBurst { burst: 1, every: 1 }),
        window(1.5, 1.7, FaultKind::Stale),
    ] {
        up.send(encode_stream_fault(FaultStream::Estimate, &w, 9));
    }
    // A fault on another stream: not the controller's.
    up.send(encode_stream_fault(
        FaultStream::State,
        &window(0.0, 10.0, FaultKind::Stale),
        9,
    ));
    let mut answers = Vec::new();
    for k in 0..20u64 {
        let out = up.round_trip(|e| {
            e.header.seq = k;
            e.header.sim_time_s = k as f64 * 0.1 + 1e-12;
            e.source.state_seq = k;
            e.n_main = 5;
        });
        assert_eq!(out.source.state_seq, k, "every answer names its own tick");
        assert_eq!(out.header.seq, k);
        answers.push((out.hub_torque_nm[0] as u64, out.estimate_seq));
    }
    up.send_control(ControlKind::Stop, 0.0, 0, [0.0; 4]);
    let (outcome, handed) = server.join().unwrap();
    assert_eq!(outcome.answered, 20);
    let computed_from: Vec<u64> = answers.iter().map(|a| a.0).collect();
    // 3, 4, 5 held two ticks: 3 at tick 5; 4 and 5 are overtaken by 6 at tick 6. Ticks 10, 11
    // dropped: the answer of tick 9 again. Ticks 15, 16 stale: estimate 14 again.
    assert_eq!(
        computed_from,
        [
            0, 1, 2, 2, 2, 3, 6, 7, 8, 9, 9, 9, 12, 13, 14, 14, 14, 17, 18, 19
        ]
    );
    assert_eq!(
        handed.seqs,
        [0, 1, 2, 3, 6, 7, 8, 9, 12, 13, 14, 14, 14, 17, 18, 19]
    );
    // A stale estimate keeps its sequence number: the command names the old one.
    assert_eq!(answers[15].1, 14);
    assert_eq!(answers[16].1, 14);
    drop(up);
    let left = run_resources(&p);
    assert!(left.is_empty(), "run {p} left {left:?}");
}
