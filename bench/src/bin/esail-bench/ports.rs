//! The bench's side of a run's bus: it subscribes to every stream and publishes control.

use crate::children::Children;
use anyhow::{Context, bail};
use esail_bench::scenario::TimingMode;
use esail_bus::connect::{Bus, Ipc, Join, Mode, Role as BusRole, Stream};
use esail_bus::{
    BenchControl, Command, ControlKind, Estimate, Header, Phase, PlantState, ProcessKind, Status,
};
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use std::time::{Duration, Instant};

/// Ports of the bench on one run.
pub struct BenchPorts {
    /// Plant states.
    pub states: Subscriber<Ipc, PlantState, ()>,
    /// Estimates.
    pub estimates: Subscriber<Ipc, Estimate, ()>,
    /// Commands.
    pub commands: Subscriber<Ipc, Command, ()>,
    /// Heartbeats.
    pub status: Subscriber<Ipc, Status, ()>,
    control: Publisher<Ipc, BenchControl, ()>,
    control_ready: Notifier<Ipc>,
    /// The run id written in control headers.
    pub run_id: u64,
    control_seq: u64,
    // Last: dropped after the ports.
    bus: Bus,
}

/// How long the bench sleeps between drains of its queues.
///
/// The bench is not woken by each state: on a 2-core machine a fourth process woken at every
/// control tick takes a core from the plant → estimator → controller chain (issue 17: 1.3 fewer
/// context switches per tick and a quarter less CPU per lockstep tick without it). Its queues
/// hold 32 states and 64 estimates and commands (`esail_bus::connect::stream_settings`). In
/// realtime, where a full queue loses states, it drains every 8 control ticks of wall time
/// (0.3–5 ms). In lockstep, where a full queue holds the plant, the period adapts to the
/// plant's pace between 0.3 ms (9 states at 30,000 ticks per second) and 5 ms: halved when a
/// drain found more than 16 states, doubled when it found fewer than 4, so that a slow sail's
/// run does not wake the bench more often than it has states to read.
#[derive(Debug, Clone, Copy)]
pub struct PollPeriod {
    period: Duration,
    adaptive: bool,
}

impl PollPeriod {
    const FASTEST: Duration = Duration::from_micros(300);
    const SLOWEST: Duration = Duration::from_millis(5);

    /// The period of a run of `mode` with `control_hz` states per simulated second at
    /// real-time factor `rtf` (realtime).
    pub fn new(mode: TimingMode, control_hz: f64, rtf: f64) -> PollPeriod {
        match mode {
            TimingMode::Lockstep => PollPeriod {
                period: Self::FASTEST,
                adaptive: true,
            },
            TimingMode::Realtime => {
                let eight_ticks_s = 8.0 / (control_hz * rtf);
                let (fastest, slowest) = (Self::FASTEST.as_secs_f64(), Self::SLOWEST.as_secs_f64());
                PollPeriod {
                    period: Duration::from_secs_f64(eight_ticks_s.clamp(fastest, slowest)),
                    adaptive: false,
                }
            }
        }
    }

    /// The sleep before the next drain.
    pub fn period(&self) -> Duration {
        self.period
    }

    /// Adapts the lockstep period to the `states` the last drain found.
    pub fn after_drain(&mut self, states: u64) {
        if !self.adaptive {
            return;
        }
        if states > 16 {
            self.period = (self.period / 2).max(Self::FASTEST);
        } else if states < 4 {
            self.period = (self.period * 2).min(Self::SLOWEST);
        }
    }
}

/// Phase last reported by each process (`None`: not heard from yet).
#[derive(Debug, Default, Clone, Copy)]
pub struct Phases {
    /// Plant.
    pub plant: Option<Phase>,
    /// Estimator.
    pub estimator: Option<Phase>,
    /// Controller.
    pub controller: Option<Phase>,
}

impl Phases {
    /// Note a status sample.
    pub fn note(&mut self, s: &Status) {
        let phase = Phase::try_from(s.phase).ok();
        match ProcessKind::try_from(s.process) {
            Ok(ProcessKind::Plant) => self.plant = phase.or(self.plant),
            Ok(ProcessKind::Estimator) => self.estimator = phase.or(self.estimator),
            Ok(ProcessKind::Controller) => self.controller = phase.or(self.controller),
            _ => {}
        }
    }
}

impl BenchPorts {
    /// Create (or join, with `attach`) the run `prefix` in `mode`.
    pub fn open(prefix: &str, mode: Mode, run_id: u64, attach: bool) -> anyhow::Result<Self> {
        let join = if attach {
            Join::Existing {
                timeout: Duration::from_secs(30),
            }
        } else {
            Join::Create(mode)
        };
        let bus = Bus::open(prefix, BusRole::Bench, join)
            .with_context(|| format!("opening the bus of run {prefix:?}"))?;
        if bus.mode() != mode {
            bail!(
                "run {prefix:?} is in {} mode, the scenario asks for {mode}",
                bus.mode()
            );
        }
        Ok(BenchPorts {
            states: bus.recording_subscriber()?,
            estimates: bus.recording_subscriber()?,
            commands: bus.recording_subscriber()?,
            status: bus.subscriber()?,
            control: bus.publisher()?,
            control_ready: bus.notifier(Stream::Control)?,
            run_id,
            control_seq: 0,
            bus,
        })
    }

    /// Publish one control message (header run id and sequence filled here).
    pub fn send(&mut self, mut msg: BenchControl) -> anyhow::Result<()> {
        msg.header = Header {
            run_id: self.run_id,
            seq: self.control_seq,
            publish_time_ns: esail_bus::runtime::monotonic_ns(),
            ..msg.header
        };
        self.control_seq += 1;
        self.control
            .send_copy(msg)
            .context("publishing a control message")?;
        self.control_ready
            .notify()
            .context("notifying the control stream")?;
        Ok(())
    }

    /// Publish a control message of `kind` with no arguments.
    pub fn send_kind(&mut self, kind: ControlKind) -> anyhow::Result<()> {
        self.send(BenchControl::new(kind))
    }

    /// Drain the status stream into `phases`.
    pub fn read_status(&self, phases: &mut Phases) -> anyhow::Result<()> {
        while let Some(s) = self.status.receive()? {
            phases.note(&s);
        }
        Ok(())
    }

    /// Wait until the plant is Ready and the estimator and controller have reported, checking
    /// the children for crashes meanwhile. `None` when SIGINT/SIGTERM came first.
    pub fn wait_ready(
        &self,
        children: &mut Children,
        timeout: Duration,
    ) -> anyhow::Result<Option<Phases>> {
        let end = Instant::now() + timeout;
        let mut phases = Phases::default();
        loop {
            self.read_status(&mut phases)?;
            if phases.plant == Some(Phase::Ready)
                && phases.estimator.is_some()
                && phases.controller.is_some()
            {
                // Their publishers exist now: connect before Start, lose nothing.
                self.bus.connect_to_publishers(&self.states)?;
                self.bus.connect_to_publishers(&self.estimates)?;
                self.bus.connect_to_publishers(&self.commands)?;
                return Ok(Some(phases));
            }
            if let Some(crash) = children.poll_crashes().first() {
                bail!("before the start, {}", crash.describe());
            }
            if esail_bus::runtime::termination_requested() {
                return Ok(None);
            }
            if Instant::now() > end {
                bail!(
                    "the processes did not all report Ready within {} s (plant {:?}, estimator {:?}, controller {:?})",
                    timeout.as_secs(),
                    phases.plant,
                    phases.estimator,
                    phases.controller
                );
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_realtime_bench_drains_every_eight_control_ticks_within_its_bounds() {
        let period = |hz, rtf| PollPeriod::new(TimingMode::Realtime, hz, rtf).period();
        // 10 Hz at rtf 100: a tick per ms, 8 ms capped at 5 ms (32 states would take 32 ms).
        assert_eq!(period(10.0, 100.0), Duration::from_millis(5));
        // 10 Hz at rtf 1000: 0.8 ms, 8 of the queue's 32 states.
        assert_eq!(period(10.0, 1000.0), Duration::from_micros(800));
        assert_eq!(period(10.0, 1e6), Duration::from_micros(300));
        // Realtime does not adapt: a late drain must not stretch the next one.
        let mut p = PollPeriod::new(TimingMode::Realtime, 10.0, 1000.0);
        p.after_drain(0);
        assert_eq!(p.period(), Duration::from_micros(800));
    }

    #[test]
    fn a_lockstep_bench_follows_the_plant_pace_between_its_bounds() {
        let mut p = PollPeriod::new(TimingMode::Lockstep, 10.0, 1.0);
        assert_eq!(p.period(), Duration::from_micros(300));
        // A slow plant: fewer than 4 states a drain doubles the period up to 5 ms.
        for _ in 0..10 {
            p.after_drain(1);
        }
        assert_eq!(p.period(), Duration::from_millis(5));
        // Between 4 and 16 states it holds.
        p.after_drain(10);
        assert_eq!(p.period(), Duration::from_millis(5));
        // A fast plant: more than 16 halves it down to 0.3 ms, before the 32-state queue fills.
        p.after_drain(20);
        assert_eq!(p.period(), Duration::from_micros(2500));
        for _ in 0..10 {
            p.after_drain(30);
        }
        assert_eq!(p.period(), Duration::from_micros(300));
    }
}
