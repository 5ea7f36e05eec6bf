//! The serve loop of the answering processes (estimator, controller): wake on an input
//! sample or a control message, answer each input with one output written in place in a
//! loaned sample, apply timed events when the input's simulated time reaches them, publish
//! status and heartbeat, stop on Stop, SIGINT/SIGTERM or when the plant has gone.
//!
//! The process supplies the work as a [`Responder`] (the estimator, a control law, or
//! [`Echo`]); the [`Stage`] says which streams it joins and how an answer is linked to its
//! input (header, `source` and timing fields the plant and the bench read). The loop does
//! no allocation per sample and keeps the processes' wake-up pattern: one WaitSet on the
//! input and control events with the heartbeat period as timeout.
//!
//! Timed events (the kinds the responder [handles](Responder::handles)) are queued in
//! [`TimedEvents`] and take effect at the first input sample whose `header.sim_time_s` is at
//! or after their time, as in the plant; Start and Stop act at once.
//!
//! Timing faults on the stage's input stream ([`ControlKind::StreamFault`]) are realised
//! here by a [`FaultedStream`]: each input is handed to the responder now, later, never, or
//! replaced by the previous one. In lockstep every input is still answered (the plant waits
//! for it): an input with nothing to hand is answered with the previous output again
//! (hold-last), and every answer names the input's tick in `source.state_seq` so the plant
//! goes on; in realtime an answer is published only when something is handed, tagged with
//! the data it was computed from, so the plant sees the loss or the delay as in the field.
//! [`ControlKind::SlowCompute`] adds a busy wait to each answer before it is published.
//!
//! The loop runs on any thread against any [`Bus`] (a test opens one under a unique prefix
//! and publishes the plant's states itself); it reads the process-wide termination flag of
//! [`crate::runtime`] but installs no signal handler.
//!
//! ```no_run
//! use esail_bus::connect::{Bus, Join, Role};
//! use esail_bus::serve::{Echo, EstimatorStage, ServeOptions, serve};
//! // The estimator process in echo mode: answer every state of run "demo" until it ends.
//! let bus = Bus::open("demo", Role::Estimator, Join::existing())?;
//! let outcome = serve(&bus, EstimatorStage, &mut Echo, ServeOptions::default())?;
//! eprintln!("{} answered, {} lost upstream", outcome.answered, outcome.lost);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::connect::{Bus, ConnectError, Mode, Payload, Role, Stream};
use crate::events::TimedEvents;
use crate::faults::{FaultStream, FaultedStream, Handed, SlowCompute, StreamFaults};
use crate::process::{
    GapCounter, HEARTBEAT_PERIOD_NS, Heartbeat, StatusReport, answer_header, loan_in_place,
};
use crate::runtime::{monotonic_ns, termination_requested};
use crate::{
    BenchControl, Command, ControlKind, Estimate, Header, Phase, PlantState, ProcessKind, SourceRef,
};
use iceoryx2::prelude::*;
use std::time::Duration;

/// One answering hop of the loop: its input and output payloads and how an output is
/// linked to the input it answers.
pub trait Stage {
    /// The sample answered.
    type In: Payload + Copy;
    /// The answer.
    type Out: Payload + Copy;
    /// Role on the bus.
    const ROLE: Role;
    /// Process kind in the status stream.
    const PROCESS: ProcessKind;
    /// The stream of its input, whose timing faults it realises.
    const INPUT_STREAM: FaultStream;
    /// Process name in log lines.
    const NAME: &'static str;
    /// Header of an input sample.
    fn input_header(input: &Self::In) -> &Header;
    /// The control tick of the plant state an input belongs to (what the plant waits for).
    fn input_tick(input: &Self::In) -> u64;
    /// Names control tick `tick` as the state `out` answers (`source.state_seq`).
    fn set_answered_tick(out: &mut Self::Out, tick: u64);
    /// An input with every field zero (fills the pool of held inputs).
    fn blank_input() -> Self::In;
    /// An output with every field zero.
    fn blank_output() -> Self::Out;
    /// The no-work answer of [`Echo`]: counts copied, nothing computed.
    fn echo(input: &Self::In, out: &mut Self::Out);
    /// Fills the fields linking `out` to `input`: `source` and the upstream timing, with
    /// `input` received at `received_ns` and `compute_ns` spent answering it.
    fn link(input: &Self::In, out: &mut Self::Out, received_ns: u64, compute_ns: u64);
    /// Sets the header of `out` (last, just before it is sent).
    fn set_header(out: &mut Self::Out, header: Header);
}

/// The estimator: plant state → estimate.
#[derive(Debug, Clone, Copy)]
pub struct EstimatorStage;

impl Stage for EstimatorStage {
    type In = PlantState;
    type Out = Estimate;
    const ROLE: Role = Role::Estimator;
    const PROCESS: ProcessKind = ProcessKind::Estimator;
    const INPUT_STREAM: FaultStream = FaultStream::State;
    const NAME: &'static str = "esail-estimator";

    fn input_header(input: &PlantState) -> &Header {
        &input.header
    }

    fn input_tick(input: &PlantState) -> u64 {
        input.header.seq
    }

    fn set_answered_tick(out: &mut Estimate, tick: u64) {
        out.source.state_seq = tick;
    }

    fn blank_input() -> PlantState {
        PlantState::zeroed()
    }

    fn blank_output() -> Estimate {
        Estimate::zeroed()
    }

    fn echo(input: &PlantState, out: &mut Estimate) {
        out.n_main = input.n_main;
        out.valid = 0;
        out.flagged_units = 0;
        out.method = crate::EstimateMethod::NotEstimated as u32;
    }

    fn link(input: &PlantState, out: &mut Estimate, received_ns: u64, compute_ns: u64) {
        out.source = SourceRef {
            state_seq: input.header.seq,
            state_publish_time_ns: input.header.publish_time_ns,
            received_time_ns: received_ns,
            compute_ns,
        };
    }

    fn set_header(out: &mut Estimate, header: Header) {
        out.header = header;
    }
}

/// The controller: estimate → command.
#[derive(Debug, Clone, Copy)]
pub struct ControllerStage;

impl Stage for ControllerStage {
    type In = Estimate;
    type Out = Command;
    const ROLE: Role = Role::Controller;
    const PROCESS: ProcessKind = ProcessKind::Controller;
    const INPUT_STREAM: FaultStream = FaultStream::Estimate;
    const NAME: &'static str = "esail-controller";

    fn input_header(input: &Estimate) -> &Header {
        &input.header
    }

    fn input_tick(input: &Estimate) -> u64 {
        input.source.state_seq
    }

    fn set_answered_tick(out: &mut Command, tick: u64) {
        out.source.state_seq = tick;
    }

    fn blank_input() -> Estimate {
        Estimate::zeroed()
    }

    fn blank_output() -> Command {
        Command::zeroed()
    }

    fn echo(input: &Estimate, out: &mut Command) {
        out.n_main = input.n_main;
        out.actuators = 0;
        out.saturated = 0;
    }

    fn link(input: &Estimate, out: &mut Command, received_ns: u64, compute_ns: u64) {
        out.reserved = 0;
        out.source = SourceRef {
            state_seq: input.source.state_seq,
            state_publish_time_ns: input.source.state_publish_time_ns,
            received_time_ns: received_ns,
            compute_ns,
        };
        out.estimate_seq = input.header.seq;
        out.estimate_publish_time_ns = input.header.publish_time_ns;
        out.estimator_source = input.source;
    }

    fn set_header(out: &mut Command, header: Header) {
        out.header = header;
    }
}

/// The work of a serve loop: one answer per input, and the timed events it handles.
pub trait Responder<In, Out> {
    /// Writes the answer to `input` into `out`, a loaned sample holding whatever the chunk
    /// held before: overwrite every field consumers read, except `header` and the fields
    /// [`Stage::link`] fills.
    fn respond(&mut self, input: &In, out: &mut Out);

    /// True for the event kinds [`on_event`](Self::on_event) acts on (queued to their time).
    fn handles(&self, _kind: ControlKind) -> bool {
        false
    }

    /// A timed event of a kind it [handles](Self::handles), due now (before the answer to
    /// the input that made it due).
    fn on_event(&mut self, _event: &BenchControl) {}

    /// What it is, for the log line at start ("law spin-rate", "echo").
    fn label(&self) -> &str;

    /// How many answers the input `input_seq` (its `header.seq`) gets: one, unless a replay
    /// says otherwise ([`AnswerOnly`]): none (the loop reads and drops it), or more (a
    /// realtime run's stale hand answered it again).
    fn answers(&self, _input_seq: u64) -> u32 {
        1
    }
}

/// A replay's responder (`--answer-only FILE` of the estimator and the controller): answers
/// the inputs whose `header.seq` is listed as often as it is listed, the ones the process of
/// the recorded run answered, and reads and drops the others (samples it lost while paused,
/// killed or late in a realtime run). Timed events still take effect at the dropped inputs'
/// times.
///
/// A seq listed twice is answered twice, one answer after the other: what a realtime run's
/// `stale` window on the input stream did (the previous sample handed, and answered, again),
/// replayed without the window (docs/replay.md, "What a replay forces").
#[derive(Debug, Clone)]
pub struct AnswerOnly<R> {
    inner: R,
    seqs: AnswerCounts,
}

/// How many times each input (by `header.seq`) is answered; an input not listed, none.
pub type AnswerCounts = std::collections::BTreeMap<u64, u32>;

impl<R> AnswerOnly<R> {
    /// `inner` answering only the inputs of `seqs`, each as often as it says.
    pub fn new(inner: R, seqs: AnswerCounts) -> Self {
        AnswerOnly { inner, seqs }
    }

    /// Parses the list form: whole numbers separated by white space, `#` comments to the
    /// end of a line; a number listed n times is answered n times. The error names the bad
    /// word.
    pub fn parse_list(text: &str) -> Result<AnswerCounts, String> {
        let mut counts = AnswerCounts::new();
        for w in text
            .lines()
            .flat_map(|l| l.split('#').next().unwrap_or("").split_whitespace())
        {
            let seq = w
                .parse::<u64>()
                .map_err(|_| format!("{w:?} is not an input sequence number"))?;
            *counts.entry(seq).or_default() += 1;
        }
        Ok(counts)
    }
}

impl<In, Out, R: Responder<In, Out>> Responder<In, Out> for AnswerOnly<R> {
    fn respond(&mut self, input: &In, out: &mut Out) {
        self.inner.respond(input, out);
    }
    fn handles(&self, kind: ControlKind) -> bool {
        self.inner.handles(kind)
    }
    fn on_event(&mut self, event: &BenchControl) {
        self.inner.on_event(event);
    }
    fn label(&self) -> &str {
        self.inner.label()
    }
    fn answers(&self, input_seq: u64) -> u32 {
        self.seqs.get(&input_seq).copied().unwrap_or(0)
    }
}

impl AnswerOnly<()> {
    /// The inputs to answer from an `--answer-only FILE` flag (`None`: no flag, answer all);
    /// the error names the file.
    pub fn read_list(path: Option<&std::path::Path>) -> Result<Option<AnswerCounts>, String> {
        let Some(path) = path else { return Ok(None) };
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("reading --answer-only {}: {e}", path.display()))?;
        AnswerOnly::<()>::parse_list(&text)
            .map(Some)
            .map_err(|e| format!("--answer-only {}: {e}", path.display()))
    }
}

/// [`serve`] with default options, answering only `only` when given ([`AnswerOnly`]): the
/// estimator's and the controller's process loop.
pub fn serve_answering<S: Stage, R: Responder<S::In, S::Out>>(
    bus: &Bus,
    stage: S,
    mut responder: R,
    only: Option<AnswerCounts>,
) -> Result<ServeOutcome, ServeError> {
    let options = ServeOptions::default();
    match only {
        Some(seqs) => serve(bus, stage, &mut AnswerOnly::new(responder, seqs), options),
        None => serve(bus, stage, &mut responder, options),
    }
}

/// The no-work relay (`--echo`): answers each input at once with an empty output.
#[derive(Debug, Clone, Copy, Default)]
pub struct Echo;

impl Responder<PlantState, Estimate> for Echo {
    fn respond(&mut self, input: &PlantState, out: &mut Estimate) {
        EstimatorStage::echo(input, out);
    }
    fn label(&self) -> &str {
        "echo"
    }
}

impl Responder<Estimate, Command> for Echo {
    fn respond(&mut self, input: &Estimate, out: &mut Command) {
        ControllerStage::echo(input, out);
    }
    fn label(&self) -> &str {
        "echo"
    }
}

/// Simulated time `t_s` (s) in whole ns: the clock of lockstep holds.
pub fn sim_time_ns(t_s: f64) -> u64 {
    (t_s * 1e9).round().max(0.0) as u64
}

type OutputPort<S> =
    iceoryx2::port::publisher::Publisher<crate::connect::Ipc, <S as Stage>::Out, ()>;

/// The outputs of a serve loop: their numbering and the last one (the hold-last answer).
struct Answers<S: Stage> {
    seq: u64,
    last_out: Box<S::Out>,
    answered_any: bool,
}

impl<S: Stage> Answers<S> {
    /// Lockstep: answers `input` (the plant waits for it) with what the faults handed, or
    /// with the last output again when they handed nothing. Always publishes (true).
    fn lockstep<R: Responder<S::In, S::Out>>(
        &mut self,
        outputs: &OutputPort<S>,
        responder: &mut R,
        slow: &SlowCompute,
        handed: Handed<'_, S::In>,
        input: &S::In,
        received_ns: u64,
    ) -> Result<bool, ServeError> {
        let mut sample = loan_in_place(outputs).map_err(ipc_err("loaning an output sample"))?;
        let out = sample.payload_mut();
        match handed {
            Handed::Fresh(data) | Handed::Stale(data) => {
                self.compute(responder, slow, data, out, received_ns)
            }
            Handed::Nothing => {
                *out = *self.last_out;
                if !self.answered_any {
                    S::echo(input, out);
                }
                S::link(input, out, received_ns, 0);
            }
        }
        S::set_answered_tick(out, S::input_tick(input));
        *self.last_out = *out;
        self.answered_any = true;
        S::set_header(out, answer_header(S::input_header(input), self.seq));
        sample.send().map_err(ipc_err("sending the output"))?;
        self.seq += 1;
        Ok(true)
    }

    /// Realtime: answers what the faults handed, tagged with the data it comes from; nothing
    /// is published when they handed nothing (false).
    fn realtime<R: Responder<S::In, S::Out>>(
        &mut self,
        outputs: &OutputPort<S>,
        responder: &mut R,
        slow: &SlowCompute,
        handed: Handed<'_, S::In>,
        received_ns: u64,
    ) -> Result<bool, ServeError> {
        let data = match handed {
            Handed::Fresh(data) | Handed::Stale(data) => data,
            Handed::Nothing => return Ok(false),
        };
        let mut sample = loan_in_place(outputs).map_err(ipc_err("loaning an output sample"))?;
        let out = sample.payload_mut();
        self.compute(responder, slow, data, out, received_ns);
        self.answered_any = true;
        S::set_header(out, answer_header(S::input_header(data), self.seq));
        sample.send().map_err(ipc_err("sending the output"))?;
        self.seq += 1;
        Ok(true)
    }

    /// The responder's answer to `data` (with the slow-compute busy wait), linked to it.
    fn compute<R: Responder<S::In, S::Out>>(
        &mut self,
        responder: &mut R,
        slow: &SlowCompute,
        data: &S::In,
        out: &mut S::Out,
        received_ns: u64,
    ) {
        responder.respond(data, out);
        if !slow.is_empty() {
            let header = S::input_header(data);
            let extra_ns = slow.extra_ns(header.seq, header.sim_time_s);
            if extra_ns > 0 {
                // A busy wait, not a sleep: the process holds its CPU as a slow law would.
                let end = monotonic_ns() + extra_ns;
                while monotonic_ns() < end {
                    std::hint::spin_loop();
                }
            }
        }
        let compute_ns = monotonic_ns() - received_ns;
        S::link(data, out, received_ns, compute_ns);
    }
}

/// Settings of a serve loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServeOptions {
    /// End when the plant, once seen, has no state publisher any more (the processes: a
    /// plant started by hand finishes alone). Default true.
    pub stop_when_plant_gone: bool,
    /// Log the start line and the end reason on stderr. Default true.
    pub log: bool,
}

impl Default for ServeOptions {
    fn default() -> Self {
        ServeOptions {
            stop_when_plant_gone: true,
            log: true,
        }
    }
}

/// Why a serve loop ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ServeEnd {
    /// A Stop message.
    Stopped,
    /// SIGINT/SIGTERM.
    Terminated,
    /// The plant had gone.
    PlantGone,
}

/// How a serve loop ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServeOutcome {
    /// Why.
    pub end: ServeEnd,
    /// Inputs answered.
    pub answered: u64,
    /// Inputs lost upstream (gaps in their `header.seq`).
    pub lost: u64,
}

/// Why a serve loop failed.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// A port could not be created.
    #[error(transparent)]
    Connect(#[from] ConnectError),
    /// An iceoryx2 call failed in the loop.
    #[error("{what}")]
    Ipc {
        /// What was being done.
        what: &'static str,
        /// iceoryx2 error.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

fn ipc_err<E: std::error::Error + Send + Sync + 'static>(
    what: &'static str,
) -> impl Fn(E) -> ServeError {
    move |e| ServeError::Ipc {
        what,
        source: Box::new(e),
    }
}

/// Runs stage `S` on `bus` (opened with role `S::ROLE`) with `responder` until Stop,
/// SIGINT/SIGTERM or the plant's end; the last status (Finished or Failed) is published
/// before it returns.
///
/// Ports are created in the order input, control, output: the plant takes a command
/// publisher as "the controller is connected", so the controller is ready to answer by then.
pub fn serve<S: Stage, R: Responder<S::In, S::Out>>(
    bus: &Bus,
    _stage: S,
    responder: &mut R,
    options: ServeOptions,
) -> Result<ServeOutcome, ServeError> {
    let inputs = bus.subscriber::<S::In>()?;
    let input_ready = bus.listener(S::In::STREAM)?;
    let control = bus.subscriber::<BenchControl>()?;
    let control_ready = bus.listener(Stream::Control)?;
    let outputs = bus.publisher::<S::Out>()?;
    let output_ready = bus.notifier(S::Out::STREAM)?;
    let mut heartbeat = Heartbeat::new(bus, S::PROCESS)?;
    let mut report = StatusReport::new(Phase::Ready);
    heartbeat.publish(&report);
    if options.log {
        eprintln!(
            "{}: joined run {:?} ({} mode), {}",
            S::NAME,
            bus.names().prefix,
            bus.mode(),
            responder.label()
        );
    }

    let waitset = WaitSetBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()
        .map_err(ipc_err("creating the wait set"))?;
    let _input_guard = waitset
        .attach_notification(&input_ready)
        .map_err(ipc_err("attaching the input event"))?;
    let _control_guard = waitset
        .attach_notification(&control_ready)
        .map_err(ipc_err("attaching the control event"))?;
    let mut events = TimedEvents::with_capacity(64);
    let mut gaps = GapCounter::default();
    let lockstep = bus.mode() == Mode::Lockstep;
    let mut faults = FaultedStream::new(StreamFaults::new(S::INPUT_STREAM, 0), S::blank_input());
    let mut slow = SlowCompute::new(S::PROCESS);
    let mut answers = Answers::<S> {
        seq: 0,
        last_out: Box::new(S::blank_output()),
        answered_any: false,
    };
    let mut plant_seen = false;
    let outcome: Result<ServeEnd, ServeError> = 'run: loop {
        // Wakes on an input or control event, after one heartbeat period, or when a held
        // input is due (realtime).
        let mut timeout_ns = HEARTBEAT_PERIOD_NS;
        if let Some(release_ns) = faults.next_release_ns() {
            timeout_ns = timeout_ns.min(release_ns.saturating_sub(monotonic_ns()).max(1));
        }
        let _ = waitset.wait_and_process_once_with_timeout(
            |_| CallbackProgression::Continue,
            Duration::from_nanos(timeout_ns),
        );
        if termination_requested() {
            break Ok(ServeEnd::Terminated);
        }
        let _ = control_ready.try_wait(|_| {});
        let _ = input_ready.try_wait(|_| {});
        // Control first: events published before an input are queued before it is answered.
        loop {
            let message = match control.receive() {
                Ok(Some(message)) => message,
                Ok(None) => break,
                Err(e) => break 'run Err(ipc_err("receiving control")(e)),
            };
            match message.kind() {
                Ok(ControlKind::Stop) => break 'run Ok(ServeEnd::Stopped),
                Ok(ControlKind::Start) => {
                    heartbeat.run_id = message.header.run_id;
                    report.phase = Phase::Running;
                    heartbeat.publish(&report);
                }
                Ok(ControlKind::StreamFault) => {
                    faults.take_control(&message);
                }
                Ok(ControlKind::SlowCompute) => {
                    slow.take_control(&message);
                }
                Ok(kind) if responder.handles(kind) => events.push(*message),
                _ => {}
            }
        }
        loop {
            let sample_in = match inputs.receive() {
                Ok(Some(sample)) => sample,
                Ok(None) => break,
                Err(e) => break 'run Err(ipc_err("receiving input")(e)),
            };
            let received_ns = monotonic_ns();
            let input: &S::In = &sample_in;
            let upstream = S::input_header(input);
            gaps.observe(upstream.seq);
            // Timed events take effect at the first input of a state at or after their time.
            while let Some(event) = events.pop_due(upstream.sim_time_s) {
                responder.on_event(&event);
            }
            // A replay answers only what the original process answered, as often as it did.
            for _ in 0..responder.answers(upstream.seq) {
                // Lockstep holds count simulated time (whole ticks), realtime ones wall time.
                let now_ns = if lockstep {
                    sim_time_ns(upstream.sim_time_s)
                } else {
                    received_ns
                };
                let handed = faults.pass(input, upstream.seq, upstream.sim_time_s, now_ns);
                let answered = if lockstep {
                    answers.lockstep(&outputs, responder, &slow, handed, input, received_ns)
                } else {
                    answers.realtime(&outputs, responder, &slow, handed, received_ns)
                };
                match answered {
                    Ok(false) => continue,
                    Ok(true) => {}
                    Err(e) => break 'run Err(e),
                }
                if let Err(e) = output_ready.notify() {
                    break 'run Err(ipc_err("notifying the output")(e));
                }
                if report.answered(upstream, answers.seq, gaps.lost) {
                    heartbeat.publish(&report);
                }
            }
        }
        // Realtime: inputs whose hold has ended.
        while !lockstep && faults.next_release_ns().is_some() {
            let received_ns = monotonic_ns();
            let handed = faults.release(received_ns);
            let upstream = match &handed {
                Handed::Fresh(input) => *S::input_header(input),
                _ => break,
            };
            match answers.realtime(&outputs, responder, &slow, handed, received_ns) {
                Ok(false) => break,
                Ok(true) => {}
                Err(e) => break 'run Err(e),
            }
            if let Err(e) = output_ready.notify() {
                break 'run Err(ipc_err("notifying the output")(e));
            }
            if report.answered(&upstream, answers.seq, gaps.lost) {
                heartbeat.publish(&report);
            }
        }
        if options.stop_when_plant_gone {
            let plants = bus.publisher_count(Stream::State);
            plant_seen |= plants > 0;
            if plant_seen && plants == 0 {
                break Ok(ServeEnd::PlantGone);
            }
        }
        heartbeat.tick(&report);
    };
    heartbeat.finish(&mut report, outcome.is_ok());
    let end = outcome?;
    if options.log && end == ServeEnd::PlantGone {
        eprintln!("{}: the plant has gone, stopping", S::NAME);
    }
    Ok(ServeOutcome {
        end,
        answered: report.handled,
        lost: report.dropped,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_answer_list_counts_repeats_and_names_a_bad_word() {
        let counts = AnswerOnly::<()>::parse_list("0 1 # stale: 1 again\n1\n4").unwrap();
        let only = AnswerOnly::new(Echo, counts);
        let answers = |seq| Responder::<Estimate, Command>::answers(&only, seq);
        assert_eq!([0, 1, 2, 3, 4].map(answers), [1, 2, 0, 0, 1]);
        assert_eq!(
            Responder::<Estimate, Command>::answers(&Echo, 7),
            1,
            "no list: every input once"
        );
        let e = AnswerOnly::<()>::parse_list("3 x4").unwrap_err();
        assert_eq!(e, "\"x4\" is not an input sequence number");
    }
}
