//! The serve loop of the estimator and controller, run on a thread of the test process
//! against a bus under a unique prefix; the test plays the plant (or the estimator) and the
//! bench: it publishes the inputs and control messages and reads the answers and statuses.

use esail_bus::connect::{Bus, Ipc, Join, Mode, Role, Stream, run_resources};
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
        self.control.send_copy(message).unwrap();
        self.control_ready.notify().unwrap();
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
fn estimator_echo_holds_a_timed_delay_until_the_first_state_at_its_time() {
    let p = prefix("estimator");
    let up = Upstream::<EstimatorStage>::new(&p);
    let server = spawn(&p, EstimatorStage, || Echo);
    up.wait_for_server();
    let status = up.status_after_ready(ProcessKind::Estimator);
    up.send_control(ControlKind::Start, 0.0, 0, [0.0; 4]);
    // A delay on the estimate stream at t = 1 s, and one on the command stream (not its own).
    up.send_control(ControlKind::InjectDelay, 1.0, 1, [DELAY_S, 0.0, 0.0, 0.0]);
    up.send_control(ControlKind::InjectDelay, 0.0, 2, [1.0, 0.0, 0.0, 0.0]);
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
    // Clear the delay at t = 2 s.
    up.send_control(ControlKind::InjectDelay, 2.0, 1, [0.0; 4]);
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
            // Far below the delay (and the command stream's 1 s is never applied).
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
    up.send_control(ControlKind::InjectDelay, 2.0, 2, [DELAY_S, 0.0, 0.0, 0.0]);
    // Not the controller's stream: ignored.
    up.send_control(ControlKind::InjectDelay, 0.0, 1, [1.0, 0.0, 0.0, 0.0]);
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
