//! The raw iceoryx2 floor: a three-process ping A → B → C → A over publish-subscribe with event
//! wake-ups and the bus payloads' sizes (state, estimate, command), with none of the
//! project's code on the path (iceoryx2 and std only: no esail-bus services, serve loop or
//! process protocol), so that every latency of a report can be read against what this machine
//! and iceoryx2 cost (`timing.floor.raw.*`, docs/report.md). A is the bench; B and C are this
//! binary's hidden `raw-relay` subcommand.

use anyhow::Context;
use esail_bench::metrics::histogram::LatencyHistogram;
use esail_bus::runtime::{monotonic_ns, sleep_until_ns, termination_requested};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Bytes of the three legs: what the plant, estimator and controller publish.
const LEG_BYTES: [usize; 3] = [
    size_of::<esail_bus::PlantState>(),
    size_of::<esail_bus::Estimate>(),
    size_of::<esail_bus::Command>(),
];

/// The first words of every sample (u64, CLOCK_MONOTONIC ns): sequence number, the time A sent
/// it, the time its sender sent it, then the latency of leg 0 and of leg 1 as B and C saw them.
const WORDS: usize = 5;

/// Sequence number that tells a relay to exit.
const STOP: u64 = u64::MAX;

/// Arguments of the hidden `raw-relay` subcommand.
#[derive(Debug, clap::Args)]
pub struct RelayArgs {
    /// Service prefix of the measurement.
    #[arg(long)]
    prefix: String,
    /// Leg this relay receives: 0 (A → B; B publishes leg 1) or 1 (B → C; C publishes leg 2).
    #[arg(long)]
    leg: usize,
}

/// What the raw chain measured.
pub struct RawFloor {
    /// A → B → C → A, as A sees it.
    pub loop_latency: LatencyHistogram,
    /// Each leg: publish to the receiver's wake-up with the sample in hand.
    pub legs: [LatencyHistogram; 3],
}

type Leg = (
    Publisher<ipc::Service, [u8], ()>,
    Notifier<ipc::Service>,
    Subscriber<ipc::Service, [u8], ()>,
    Listener<ipc::Service>,
);

fn service_name(prefix: &str, leg: usize, what: &str) -> anyhow::Result<ServiceName> {
    format!("esail-raw/{prefix}/leg{leg}/{what}")
        .as_str()
        .try_into()
        .map_err(|e| anyhow::anyhow!("service name: {e:?}"))
}

/// The ports of one process: publish leg `out`, receive leg `inp`.
fn ports(node: &Node<ipc::Service>, prefix: &str, out: usize, inp: usize) -> anyhow::Result<Leg> {
    let e = |w: &'static str| move |x: &dyn std::fmt::Debug| anyhow::anyhow!("{w}: {x:?}");
    let pubsub = |leg: usize| {
        node.service_builder(&service_name(prefix, leg, "data")?)
            .publish_subscribe::<[u8]>()
            .max_publishers(1)
            .max_subscribers(1)
            .subscriber_max_buffer_size(2)
            .history_size(0)
            .open_or_create()
            .map_err(|x| e("service")(&x))
    };
    let event = |leg: usize| {
        node.service_builder(&service_name(prefix, leg, "ready")?)
            .event()
            .open_or_create()
            .map_err(|x| e("event")(&x))
    };
    let publisher = pubsub(out)?
        .publisher_builder()
        .initial_max_slice_len(LEG_BYTES[out])
        .create()
        .map_err(|x| e("publisher")(&x))?;
    let notifier = event(out)?
        .notifier_builder()
        .create()
        .map_err(|x| e("notifier")(&x))?;
    let subscriber = pubsub(inp)?
        .subscriber_builder()
        .create()
        .map_err(|x| e("subscriber")(&x))?;
    let listener = event(inp)?
        .listener_builder()
        .create()
        .map_err(|x| e("listener")(&x))?;
    Ok((publisher, notifier, subscriber, listener))
}

fn header(bytes: &[u8]) -> [u64; WORDS] {
    std::array::from_fn(|i| {
        u64::from_ne_bytes(bytes[8 * i..8 * i + 8].try_into().expect("8 bytes"))
    })
}

/// Publish `words` on leg `leg`, the send time in word 2 (the rest of the payload as the chunk
/// holds it, as the bus processes write in place), and notify.
fn send(leg: usize, publisher: &Leg, mut words: [u64; WORDS]) -> anyhow::Result<()> {
    let (publisher, notifier, _, _) = publisher;
    let sample = publisher
        .loan_slice_uninit(LEG_BYTES[leg])
        .map_err(|e| anyhow::anyhow!("loan: {e:?}"))?;
    // SAFETY: bytes, for which any bit pattern is valid, in a shared-memory chunk that is
    // always initialised (zero-filled when the segment was created, earlier samples after).
    let mut sample = unsafe { sample.assume_init() };
    words[2] = monotonic_ns();
    for (i, w) in words.into_iter().enumerate() {
        sample.payload_mut()[8 * i..8 * i + 8].copy_from_slice(&w.to_ne_bytes());
    }
    sample.send().map_err(|e| anyhow::anyhow!("send: {e:?}"))?;
    notifier
        .notify()
        .map_err(|e| anyhow::anyhow!("notify: {e:?}"))?;
    Ok(())
}

/// `esail-bench raw-relay`: B or C of the chain, until the stop sample, 60 s without one, or
/// SIGINT/SIGTERM (which iceoryx2's node catches; the bench's death sends SIGTERM).
pub fn relay(a: RelayArgs) -> i32 {
    let run = || -> anyhow::Result<()> {
        anyhow::ensure!(a.leg < 2, "--leg 0 or 1");
        let node = NodeBuilder::new()
            .create::<ipc::Service>()
            .map_err(|e| anyhow::anyhow!("node: {e:?}"))?;
        let leg = ports(&node, &a.prefix, a.leg + 1, a.leg)?;
        let mut idle_since = Instant::now();
        loop {
            let _ = leg.3.timed_wait(|_| {}, Duration::from_millis(100));
            while let Some(sample) = leg.2.receive().map_err(|e| anyhow::anyhow!("{e:?}"))? {
                let now = monotonic_ns();
                let mut words = header(sample.payload());
                drop(sample);
                words[3 + a.leg] = now.saturating_sub(words[2]);
                send(a.leg + 1, &leg, words)?;
                if words[0] == STOP {
                    return Ok(());
                }
                idle_since = Instant::now();
            }
            anyhow::ensure!(
                idle_since.elapsed() < Duration::from_secs(60),
                "no sample for 60 s"
            );
            if node.wait(Duration::ZERO).is_err() {
                return Ok(());
            }
        }
    };
    match run() {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("esail-bench raw-relay: {e:#}");
            1
        }
    }
}

/// Kills the relays when the measurement ends on any path.
struct Relays(Vec<Child>);

impl Drop for Relays {
    fn drop(&mut self) {
        for c in &mut self.0 {
            if !matches!(c.try_wait(), Ok(Some(_))) {
                let _ = c.kill();
            }
            let _ = c.wait();
        }
    }
}

/// Measure the chain: `round_trips` of them, paced at `tick_hz` (`None`: back to back, as
/// lockstep runs). The relays are `exe raw-relay`; their stderr goes to `log_dir`.
pub fn measure(
    exe: &Path,
    log_dir: &Path,
    prefix: &str,
    tick_hz: Option<f64>,
    round_trips: u64,
) -> anyhow::Result<RawFloor> {
    let node = NodeBuilder::new()
        .create::<ipc::Service>()
        .map_err(|e| anyhow::anyhow!("node: {e:?}"))?;
    let a = ports(&node, prefix, 0, 2)?;
    let mut relays = Relays(Vec::new());
    for leg in 0..2 {
        let log = std::fs::File::create(log_dir.join(format!("raw-floor-relay-{leg}.log")))
            .with_context(|| format!("creating a log in {}", log_dir.display()))?;
        relays.0.push(
            esail_bus::runtime::die_with_parent(&mut Command::new(exe))
                .args(["raw-relay", "--prefix", prefix, "--leg", &leg.to_string()])
                .stdin(Stdio::null())
                .stdout(Stdio::null())
                .stderr(log)
                .spawn()
                .context("starting the raw relays")?,
        );
    }
    // The chain is connected when a sample makes it round: ping until one does.
    let started = Instant::now();
    'connect: loop {
        send(0, &a, [0, monotonic_ns(), 0, 0, 0])?;
        let _ = a.3.timed_wait(|_| {}, Duration::from_millis(50));
        while let Some(s) = a.2.receive().map_err(|e| anyhow::anyhow!("{e:?}"))? {
            if header(s.payload())[0] == 0 {
                break 'connect;
            }
        }
        anyhow::ensure!(
            started.elapsed() < Duration::from_secs(20) && !termination_requested(),
            "the raw relays did not answer within 20 s (logs in {})",
            log_dir.display()
        );
    }
    // Drain the extra pings of the connection phase.
    std::thread::sleep(Duration::from_millis(20));
    while a
        .2
        .receive()
        .map_err(|e| anyhow::anyhow!("{e:?}"))?
        .is_some()
    {}
    let mut floor = RawFloor {
        loop_latency: LatencyHistogram::new(),
        legs: [
            LatencyHistogram::new(),
            LatencyHistogram::new(),
            LatencyHistogram::new(),
        ],
    };
    let period_ns = tick_hz.map(|hz| (1e9 / hz) as u64);
    let start = monotonic_ns() + period_ns.unwrap_or(0);
    for k in 1..=round_trips {
        if let Some(p) = period_ns
            && !sleep_until_ns(start + k * p)
        {
            break;
        }
        if termination_requested() {
            break;
        }
        send(0, &a, [k, monotonic_ns(), 0, 0, 0])?;
        let deadline = Instant::now() + Duration::from_secs(5);
        'wait: loop {
            let _ = a.3.timed_wait(|_| {}, Duration::from_millis(100));
            while let Some(s) = a.2.receive().map_err(|e| anyhow::anyhow!("{e:?}"))? {
                let now = monotonic_ns();
                let [seq, origin, sent_by_c, leg0, leg1] = header(s.payload());
                if seq == k {
                    floor.loop_latency.record_ns(now - origin);
                    floor.legs[0].record_ns(leg0);
                    floor.legs[1].record_ns(leg1);
                    floor.legs[2].record_ns(now - sent_by_c);
                    break 'wait;
                }
            }
            anyhow::ensure!(Instant::now() < deadline, "round trip {k} lost");
        }
    }
    send(0, &a, [STOP, monotonic_ns(), 0, 0, 0])?;
    for c in &mut relays.0 {
        let _ = c.wait();
    }
    Ok(floor)
}
