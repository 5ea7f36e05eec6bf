//! esail-loop-bench: the closed-loop benchmark of the bus (issue 3 item 8).
//!
//! 1. Realtime at 10 Hz control: control-loop latency (command received at the plant −
//!    state published) and each hop, p50/p99/p99.9/max over `--ticks` control ticks, for the
//!    real loop (plant, estimator, controller) and, in the same invocation, for the same three
//!    processes in `--echo` mode (no work: the raw iceoryx2 floor of the same hops).
//! 2. Lockstep closed-loop throughput of the default sail at 10 Hz control (simulated s per
//!    wall s), beside the same loop in one process with no IPC.
//!
//! ```text
//! cargo run --release -p esail-tests --bin esail-loop-bench               # 100,000 ticks each
//! cargo run --release -p esail-tests --bin esail-loop-bench -- --ticks 20000 --rtf 50
//! ```

use clap::Parser;
use esail_bus::connect::Mode;
use esail_bus::{ControlKind, HOP_NAMES, Phase, PlantCounters, ProcessKind};
use esail_tests::harness::Harness;
use esail_tests::in_process::{InProcessLoop, LoopConfig};
use esail_tests::procs::workspace_root;
use hdrhistogram::Histogram;
use std::time::{Duration, Instant};

/// Closed-loop latency and throughput benchmark of the esail bus.
#[derive(Debug, Parser)]
#[command(
    version,
    about = "Closed-loop latency and hops of the bus beside its raw iceoryx2 floor (realtime), \
             and lockstep closed-loop throughput",
    after_help = "Examples:\n  \
    esail-loop-bench                          # 100,000 ticks each, loop and echo floor\n  \
    esail-loop-bench --ticks 20000 --rtf 50\n  \
    esail-loop-bench --fifo 80 --cpu 1        # SCHED_FIFO, all three on one vCPU\n  \
    esail-loop-bench --no-realtime            # lockstep throughput only"
)]
struct Args {
    /// Control ticks measured in each realtime run (loop and floor).
    #[arg(long, default_value_t = 100_000)]
    ticks: u64,
    /// Real-time factor of the realtime runs (10 Hz control: 10·rtf ticks per wall s).
    #[arg(long, default_value_t = 100.0)]
    rtf: f64,
    /// Sail of the realtime loop run (relative to the workspace root).
    #[arg(long, default_value = "configs/sails/small.toml")]
    latency_sail: String,
    /// Estimator units for that sail (1-based).
    #[arg(long, default_value = "1,2,3")]
    units: String,
    /// Simulated seconds of the lockstep throughput run (default sail).
    #[arg(long, default_value_t = 3600.0)]
    lockstep_s: f64,
    /// Run the three processes (realtime and lockstep runs) SCHED_FIFO at this priority.
    #[arg(long)]
    fifo: Option<i32>,
    /// Actuation delay of the realtime runs, control ticks (1: a command is due by the next
    /// control tick; 0: within one plant step).
    #[arg(long, default_value_t = 1)]
    actuation_delay_ticks: u64,
    /// The realtime runs alternate floor and loop this many times (ticks split evenly), so
    /// that load changes on the shared machine hit both alike.
    #[arg(long, default_value_t = 4)]
    rounds: u64,
    /// Pin the three processes (realtime and lockstep runs) to this CPU: with `--fifo`, the
    /// fastest chain on a small VM (no wake-up crosses vCPUs).
    #[arg(long)]
    cpu: Option<usize>,
    /// Skip the realtime runs.
    #[arg(long)]
    no_realtime: bool,
    /// Skip the lockstep runs.
    #[arg(long)]
    no_lockstep: bool,
}

/// Latency histograms of one realtime run, ns.
struct Latencies {
    loop_ns: Histogram<u64>,
    hops_ns: [Histogram<u64>; 5],
    counters: PlantCounters,
    states_seen: u64,
    wall_s: f64,
}

fn histogram() -> Histogram<u64> {
    Histogram::new_with_bounds(1, 60_000_000_000, 3).expect("histogram bounds")
}

fn realtime_run(args: &Args, echo: bool, ticks: u64, out: &mut Latencies) -> anyhow::Result<()> {
    // As esail-bench: the reader drains every 8 control ticks of wall time (0.3-5 ms), not
    // woken by each state.
    let eight_ticks_s = 8.0 / (10.0 * args.rtf);
    let poll = Duration::from_secs_f64(eight_ticks_s.clamp(300e-6, 5e-3));
    let mut h = Harness::polling(
        if echo { "bench-floor" } else { "bench-loop" },
        Mode::Realtime,
        poll,
    );
    let sail = workspace_root()
        .join(&args.latency_sail)
        .display()
        .to_string();
    // ticks + 1 states at 10 Hz: duration = ticks / 10 s.
    let duration = format!("{}", ticks as f64 / 10.0);
    let rtf = args.rtf.to_string();
    let delay = args.actuation_delay_ticks.to_string();
    let mut plant_args = vec![
        "--sail",
        &sail,
        "--mode",
        "realtime",
        "--rtf",
        &rtf,
        "--duration-s",
        &duration,
        "--control-hz",
        "10",
        "--watchdog-s",
        "1000000",
        "--actuation-delay-ticks",
        &delay,
    ];
    let mut estimator_args = vec!["--units", args.units.as_str()];
    let mut controller_args = vec!["--law", "spin-rate"];
    let fifo = args.fifo.map(|p| p.to_string());
    let cpu = args.cpu.map(|c| c.to_string());
    for list in [&mut plant_args, &mut estimator_args, &mut controller_args] {
        if let Some(fifo) = &fifo {
            list.extend(["--fifo", fifo.as_str()]);
        }
        if let Some(cpu) = &cpu {
            list.extend(["--cpu", cpu.as_str()]);
        }
    }
    if echo {
        plant_args.push("--echo");
        estimator_args.push("--echo");
        controller_args.push("--echo");
    }
    let mut plant = h.plant(&plant_args);
    let mut estimator = h.estimator(&estimator_args);
    let mut controller = h.controller(0, &controller_args);
    h.wait_ready(Duration::from_secs(120));
    let start = Instant::now();
    let base = out.counters;
    h.send(ControlKind::Start, 0.0, 0, [0.0; 4]);
    let mut last_seq = None;
    let timeout = Duration::from_secs_f64(ticks as f64 / 10.0 / args.rtf * 3.0 + 120.0);
    h.collect_until_finished(timeout, |s| {
        out.states_seen += 1;
        out.counters = add(base, s.counters);
        let c = &s.last_command;
        if c.valid == 1 && last_seq != Some(c.state_seq) {
            last_seq = Some(c.state_seq);
            out.loop_ns.saturating_record(c.loop_latency_ns());
            for (hist, hop) in out.hops_ns.iter_mut().zip(c.hops_ns()) {
                hist.saturating_record(hop);
            }
        }
    });
    out.wall_s += start.elapsed().as_secs_f64();
    anyhow::ensure!(
        h.phase(ProcessKind::Plant) == Some(Phase::Finished),
        "plant failed:\n{}",
        plant.log_text()
    );
    h.send(ControlKind::Stop, 0.0, 0, [0.0; 4]);
    for p in [&mut plant, &mut estimator, &mut controller] {
        p.expect_success(Duration::from_secs(30));
    }
    Ok(())
}

impl Latencies {
    fn new() -> Self {
        Latencies {
            loop_ns: histogram(),
            hops_ns: std::array::from_fn(|_| histogram()),
            counters: PlantCounters::default(),
            states_seen: 0,
            wall_s: 0.0,
        }
    }
}

fn add(a: PlantCounters, b: PlantCounters) -> PlantCounters {
    PlantCounters {
        steps: a.steps + b.steps,
        commands_received: a.commands_received + b.commands_received,
        commands_rejected: a.commands_rejected + b.commands_rejected,
        values_clamped: a.values_clamped + b.values_clamped,
        deadline_misses: a.deadline_misses + b.deadline_misses,
        late_commands: a.late_commands + b.late_commands,
        watchdog_trips: a.watchdog_trips + b.watchdog_trips,
        overruns: a.overruns + b.overruns,
    }
}

fn us(ns: u64) -> f64 {
    ns as f64 / 1e3
}

fn row(name: &str, loop_h: &Histogram<u64>, floor_h: &Histogram<u64>) {
    let q = |h: &Histogram<u64>, p: f64| us(h.value_at_quantile(p));
    println!(
        "{name:<24} {:>9.1} {:>9.1} {:>10.1} {:>10.1} | {:>9.1} {:>9.1} {:>10.1} {:>10.1} | {:>5.2}",
        q(loop_h, 0.5),
        q(loop_h, 0.99),
        q(loop_h, 0.999),
        us(loop_h.max()),
        q(floor_h, 0.5),
        q(floor_h, 0.99),
        q(floor_h, 0.999),
        us(floor_h.max()),
        q(loop_h, 0.99) / q(floor_h, 0.99).max(1e-9),
    );
}

fn report_realtime(args: &Args, real: &Latencies, floor: &Latencies) {
    println!(
        "\nRealtime, 10 Hz control, rtf {}, SCHED_FIFO {:?}, CPU {:?}, actuation delay {} tick(s), {} control ticks each for \
         loop and floor in {} alternating rounds; loop sail {} (latency in µs)",
        args.rtf,
        args.fifo,
        args.cpu,
        args.actuation_delay_ticks,
        args.ticks,
        args.rounds,
        args.latency_sail
    );
    println!(
        "{:<24} {:>9} {:>9} {:>10} {:>10} | {:>9} {:>9} {:>10} {:>10} | {:>5}",
        "", "loop p50", "p99", "p99.9", "max", "floor p50", "p99", "p99.9", "max", "p99 ×"
    );
    row("control loop", &real.loop_ns, &floor.loop_ns);
    for (i, name) in HOP_NAMES.iter().enumerate() {
        row(name, &real.hops_ns[i], &floor.hops_ns[i]);
    }
    for (name, r) in [("loop", real), ("floor", floor)] {
        let c = r.counters;
        println!(
            "{name:>5}: {} latency samples, {} states read, {:.1} s wall; deadline misses {}, \
             late {}, overruns {}, rejected {}",
            r.loop_ns.len(),
            r.states_seen,
            r.wall_s,
            c.deadline_misses,
            c.late_commands,
            c.overruns,
            c.commands_rejected
        );
    }
}

/// Wall time of one lockstep run of `sail_file` (relative to the workspace root) for
/// `duration_s` simulated on the bus, s, and the states read.
fn lockstep_bus_run(args: &Args, sail_file: &str, duration_s: f64) -> anyhow::Result<(f64, u64)> {
    let sail = workspace_root().join(sail_file).display().to_string();
    let duration = duration_s.to_string();
    let mut h = Harness::polling("bench-lockstep", Mode::Lockstep, Duration::from_micros(300));
    let mut plant_args = vec![
        "--sail",
        sail.as_str(),
        "--duration-s",
        &duration,
        "--control-hz",
        "10",
    ];
    let mut estimator_args = vec![];
    let mut controller_args = vec!["--law", "spin-rate"];
    let fifo = args.fifo.map(|p| p.to_string());
    let cpu = args.cpu.map(|c| c.to_string());
    for list in [&mut plant_args, &mut estimator_args, &mut controller_args] {
        if let Some(fifo) = &fifo {
            list.extend(["--fifo", fifo.as_str()]);
        }
        if let Some(cpu) = &cpu {
            list.extend(["--cpu", cpu.as_str()]);
        }
    }
    let mut plant = h.plant(&plant_args);
    let mut estimator = h.estimator(&estimator_args);
    let mut controller = h.controller(0, &controller_args);
    h.wait_ready(Duration::from_secs(120));
    let start = Instant::now();
    h.send(ControlKind::Start, 0.0, 0, [0.0; 4]);
    let mut states = 0u64;
    h.collect_until_finished(Duration::from_secs(3600), |_| states += 1);
    let bus_wall_s = start.elapsed().as_secs_f64();
    h.send(ControlKind::Stop, 0.0, 0, [0.0; 4]);
    for p in [&mut plant, &mut estimator, &mut controller] {
        p.expect_success(Duration::from_secs(30));
    }
    Ok((bus_wall_s, states))
}

fn lockstep_throughput(args: &Args) -> anyhow::Result<()> {
    let sail_path = workspace_root().join("configs/sails/default.toml");
    let (bus_wall_s, states) =
        lockstep_bus_run(args, "configs/sails/default.toml", args.lockstep_s)?;
    // The reduced-order disc (one RK4 step per control tick): the bus's own cost per tick.
    let reduced_s = 3000.0;
    let (reduced_wall_s, reduced_states) =
        lockstep_bus_run(args, "configs/sails/reduced.toml", reduced_s)?;
    let config = LoopConfig::new(esail_plant::SailConfig::from_toml_file(&sail_path)?);
    let mut in_process = InProcessLoop::new(&config)?;
    let start = Instant::now();
    in_process.run(args.lockstep_s, |_| {})?;
    let local_wall_s = start.elapsed().as_secs_f64();
    println!(
        "\nLockstep, default sail, 10 Hz control, SCHED_FIFO {:?}, CPU {:?}, {} s simulated ({states} states):",
        args.fifo, args.cpu, args.lockstep_s
    );
    println!(
        "  three processes on the bus: {bus_wall_s:.2} s wall = {:.0}× real time",
        args.lockstep_s / bus_wall_s
    );
    println!(
        "  same loop in one process:   {local_wall_s:.2} s wall = {:.0}× real time \
         (bus overhead {:.1} µs per control tick)",
        args.lockstep_s / local_wall_s,
        (bus_wall_s - local_wall_s) / (args.lockstep_s * 10.0) * 1e6
    );
    println!(
        "  bus / in-process speed:      {:.2}",
        local_wall_s / bus_wall_s
    );
    println!(
        "  reduced-order disc on the bus: {reduced_wall_s:.2} s wall for {reduced_states} states \
         = {:.0} control ticks/s ({:.1} µs per tick)",
        reduced_states as f64 / reduced_wall_s,
        reduced_wall_s / reduced_states as f64 * 1e6
    );
    Ok(())
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    println!(
        "esail-loop-bench on {} CPUs; load average {} (the machine is shared: figures are \
         comparable within one invocation only)",
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        std::fs::read_to_string("/proc/loadavg")
            .unwrap_or_default()
            .trim()
    );
    if let Some(priority) = args.fifo {
        // The benchmark reads every state: just below the processes, so it is not starved.
        let report = esail_bus::runtime::apply_realtime(Some((priority - 10).max(1)), None, false);
        for warning in report.warnings {
            eprintln!("esail-loop-bench: warning: {warning}");
        }
    }
    if !args.no_realtime {
        let (mut floor, mut real) = (Latencies::new(), Latencies::new());
        let rounds = args.rounds.max(1);
        for round in 0..rounds {
            let ticks = args.ticks / rounds + (round < args.ticks % rounds) as u64;
            realtime_run(&args, true, ticks, &mut floor)?;
            realtime_run(&args, false, ticks, &mut real)?;
        }
        report_realtime(&args, &real, &floor);
    }
    if !args.no_lockstep {
        lockstep_throughput(&args)?;
    }
    Ok(())
}
