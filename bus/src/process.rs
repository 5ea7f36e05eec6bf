//! Helpers every esail process uses on the bus: writing a payload in place in a loaned
//! sample, and the `Status` heartbeat.

use crate::connect::{Bus, ConnectError, Ipc, Payload, Stream};
use crate::runtime::monotonic_ns;
use crate::{Header, Phase, PlantCounters, ProcessKind, Status};
use iceoryx2::port::LoanError;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::sample_mut::SampleMut;

/// Heartbeat period: every process publishes a `Status` at least this often, ns.
pub const HEARTBEAT_PERIOD_NS: u64 = 100_000_000;

/// Loans a sample of `T` to be written in place (no value of `T` on the stack: a
/// `PlantState` is ~100 KiB).
///
/// The sample holds whatever the chunk held before (zeros when new): the writer overwrites
/// every field consumers read (header, counts and the first `n_main` / `n_nodes` entries).
pub fn loan_in_place<T: Payload>(
    publisher: &Publisher<Ipc, T, ()>,
) -> Result<SampleMut<Ipc, T, ()>, LoanError> {
    let sample = publisher.loan_uninit()?;
    // SAFETY: every payload is plain old data of f64, u32 and u64 for which any bit pattern
    // is valid, and shared-memory chunks are always initialised bytes (zero-filled by the
    // kernel when the segment is created, earlier samples afterwards).
    Ok(unsafe { sample.assume_init() })
}

/// Publishes the `Status` heartbeat of one process.
pub struct Heartbeat {
    publisher: Publisher<Ipc, Status, ()>,
    notifier: Notifier<Ipc>,
    process: ProcessKind,
    pid: u32,
    seq: u64,
    last_ns: u64,
    /// Run id written in each status.
    pub run_id: u64,
}

/// What a heartbeat reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StatusReport {
    /// Life-cycle phase.
    pub phase: Phase,
    /// Last simulated time handled, s.
    pub sim_time_s: f64,
    /// Last plant step handled.
    pub step: u64,
    /// Samples handled.
    pub handled: u64,
    /// Samples lost or dropped.
    pub dropped: u64,
    /// Non-zero on failure.
    pub error_code: u32,
    /// Plant counters (zero for other processes).
    pub plant: PlantCounters,
}

impl StatusReport {
    /// A report in `phase` with every count zero.
    pub fn new(phase: Phase) -> Self {
        StatusReport {
            phase,
            sim_time_s: 0.0,
            step: 0,
            handled: 0,
            dropped: 0,
            error_code: 0,
            plant: PlantCounters::default(),
        }
    }
}

/// The header of a sample that answers `upstream` (an estimate answering a state, a command
/// answering an estimate): same run, simulated time and step, its own `seq`, stamped now.
pub fn answer_header(upstream: &Header, seq: u64) -> Header {
    Header {
        run_id: upstream.run_id,
        seq,
        sim_time_s: upstream.sim_time_s,
        step: upstream.step,
        publish_time_ns: monotonic_ns(),
    }
}

impl StatusReport {
    /// Records that `handled` samples are answered, the last one of `upstream`, with
    /// `dropped` lost upstream. Returns true on the first one (Ready → Running), when the
    /// caller should publish the status at once.
    pub fn answered(&mut self, upstream: &Header, handled: u64, dropped: u64) -> bool {
        self.handled = handled;
        self.dropped = dropped;
        self.sim_time_s = upstream.sim_time_s;
        self.step = upstream.step;
        let first = self.phase == Phase::Ready;
        if first {
            self.phase = Phase::Running;
        }
        first
    }
}

impl Heartbeat {
    /// Publishes the final status of a process whose loop ended with `ok` (Finished) or an
    /// error (Failed, error code 1).
    pub fn finish(&mut self, report: &mut StatusReport, ok: bool) {
        report.phase = if ok { Phase::Finished } else { Phase::Failed };
        report.error_code = u32::from(!ok);
        self.publish(report);
    }

    /// A heartbeat of `process` on the run's status stream.
    pub fn new(bus: &Bus, process: ProcessKind) -> Result<Self, ConnectError> {
        Ok(Heartbeat {
            publisher: bus.publisher::<Status>()?,
            notifier: bus.notifier(Stream::Status)?,
            process,
            pid: std::process::id(),
            seq: 0,
            last_ns: 0,
            run_id: 0,
        })
    }

    /// True when the last status is older than [`HEARTBEAT_PERIOD_NS`].
    pub fn due(&self) -> bool {
        monotonic_ns().saturating_sub(self.last_ns) >= HEARTBEAT_PERIOD_NS
    }

    /// Publishes `report` now. A heartbeat that cannot be sent is dropped (status may
    /// overwrite): it never stops the process.
    pub fn publish(&mut self, report: &StatusReport) {
        let Ok(mut sample) = loan_in_place(&self.publisher) else {
            return;
        };
        let now = monotonic_ns();
        let s = sample.payload_mut();
        s.header = Header {
            run_id: self.run_id,
            seq: self.seq,
            sim_time_s: report.sim_time_s,
            step: report.step,
            publish_time_ns: now,
        };
        s.process = self.process as u32;
        s.phase = report.phase as u32;
        s.pid = self.pid;
        s.error_code = report.error_code;
        s.handled = report.handled;
        s.dropped = report.dropped;
        s.plant = report.plant;
        if sample.send().is_ok() {
            let _ = self.notifier.notify();
        }
        self.seq += 1;
        self.last_ns = now;
    }

    /// Publishes `report` if the heartbeat is due.
    pub fn tick(&mut self, report: &StatusReport) {
        if self.due() {
            self.publish(report);
        }
    }
}

/// Counts samples lost on a stream from gaps in `header.seq`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GapCounter {
    last: Option<u64>,
    /// Samples missing so far.
    pub lost: u64,
}

impl GapCounter {
    /// Records a sample with sequence number `seq`.
    pub fn observe(&mut self, seq: u64) {
        if let Some(last) = self.last
            && seq > last + 1
        {
            self.lost += seq - last - 1;
        }
        self.last = Some(seq);
    }
}
