//! `esail-bench run`: calibrate, start the processes, drive the scenario, record, report.

mod command_lines;
mod output;
mod session;

use crate::calibrate;
use crate::children::{Children, Role, binary_dir};
use crate::ports::BenchPorts;
use crate::{Failure, environment};
use anyhow::Context;
use clap::Args;
use esail_bench::metrics::control::ControlParams;
use esail_bench::metrics::{Metrics, MetricsParams};
use esail_bench::record::{Recorder, RecorderOptions};
use esail_bench::replay::{RECORD_LAYOUT, ReceiverFaults};
use esail_bench::scenario::{SailSource, Scenario, TimingMode};
use esail_bus::ControlKind;
use esail_bus::connect::Mode;
use esail_bus::faults::FaultStream;
use indicatif::{ProgressBar, ProgressStyle};
use session::Session;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Arguments of `esail-bench run`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    esail-bench run configs/scenarios/quickstart.toml\n  \
    esail-bench run configs/scenarios/timing-latency.toml --out out/latency\n  \
    esail-bench run my.toml --prefix demo --attach     # processes started by hand\n\n\
    Exit status: 0 every assertion holds, 1 one fails (or a child crashed), 2 usage or\n\
    configuration error, 130 interrupted (Ctrl-C). Writes report.json, run.mcap, plots/*.svg\n\
    and the processes' logs into the output directory.")]
pub struct RunArgs {
    /// The scenario file.
    pub scenario: PathBuf,
    /// Output directory (default out/<scenario name>-<unix time>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run prefix (default: a fresh unique one).
    #[arg(long)]
    pub prefix: Option<String>,
    /// Attach to processes already running under --prefix (started with --wait-for-start)
    /// instead of starting them.
    #[arg(long, requires = "prefix")]
    pub attach: bool,
    /// Skip the calibration even if the scenario asks for it.
    #[arg(long)]
    pub no_calibration: bool,
}

/// 64 random bits (std's `RandomState` keys come from the operating system's randomness).
fn random_u64() -> u64 {
    use std::hash::{BuildHasher, RandomState};
    RandomState::new().hash_one(esail_bus::runtime::monotonic_ns())
}

/// A run prefix no other run on this machine uses, nor guesses: the bench's pid and 64 random
/// bits, so that two runs of one scenario, or a process started for another run, never join
/// the same services (docs/reliability.md).
fn fresh_prefix() -> String {
    format!("b{}-{:016x}", std::process::id(), random_u64())
}

/// A run id: random enough to tell runs apart in records.
fn fresh_run_id() -> u64 {
    random_u64()
}

fn default_out(s: &Scenario) -> PathBuf {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    PathBuf::from("out").join(format!("{}-{secs}", s.name))
}

/// The distinct windows of the assertions (index 0 of the metrics is the whole run).
fn windows(s: &Scenario) -> Vec<[f64; 2]> {
    let mut w: Vec<[f64; 2]> = Vec::new();
    for a in &s.assertions {
        if let Some(win) = a.window_s
            && !w.contains(&win)
        {
            w.push(win);
        }
    }
    w
}

/// Files the plant and controller read: the sail and the law config, written into `out` when
/// they are inline tables.
fn materialize(s: &Scenario, out: &Path) -> anyhow::Result<(PathBuf, Option<PathBuf>)> {
    let sail = match &s.sail {
        SailSource::File(p) => p.clone(),
        SailSource::Inline(table) => {
            let p = out.join("sail.toml");
            esail_bench::files::write_atomic(&p, toml::to_string(table)?)?;
            p
        }
    };
    let law = match &s.controller.law_config {
        // The controller follows the scenario's trajectory: its law config names the file
        // (absolute, so that it does not depend on where the config is written).
        _ if s.trajectory.is_some() && s.controller.command.is_none() => {
            let text = s
                .law_config_text()?
                .map(|(text, _)| text)
                .unwrap_or_default();
            let mut table: toml::Table = toml::from_str(&text).context("law config")?;
            let trajectory = std::path::absolute(s.trajectory.as_ref().expect("checked"))?;
            table.insert(
                "guidance-file".into(),
                toml::Value::String(trajectory.display().to_string()),
            );
            let p = out.join("law.toml");
            esail_bench::files::write_atomic(&p, toml::to_string(&table)?)?;
            Some(p)
        }
        None => None,
        Some(toml::Value::String(rel)) => Some(s.file.parent().unwrap_or(Path::new(".")).join(rel)),
        Some(_) => {
            let (text, _) = s.law_config_text()?.context("inline law config")?;
            let p = out.join("law.toml");
            esail_bench::files::write_atomic(&p, text)?;
            Some(p)
        }
    };
    Ok((sail, law))
}

/// What a replay hands the processes (docs/replay.md): the recorded applied-command
/// schedule the plant forces, and the inputs the estimator and the controller answer.
#[derive(Debug, Clone)]
pub struct ReplayInputs {
    /// `esail-plant run --forced-schedule`.
    pub schedule: PathBuf,
    /// `esail-estimator --answer-only` (state sequence numbers).
    pub estimator_answers: PathBuf,
    /// `esail-controller --answer-only` (estimate sequence numbers).
    pub controller_answers: PathBuf,
    /// Whether the estimator and the controller realise the `state` and `estimate` fault
    /// windows again (a lockstep record), or take their effect from the answer lists and
    /// are not sent them (a realtime record).
    pub receiver_faults: ReceiverFaults,
}

/// The texts the run read, by their attachment name: the scenario, the sail and the law
/// config (a replay reads them back).
fn input_texts(
    s: &Scenario,
    sail: &Path,
    law: Option<&Path>,
) -> anyhow::Result<Vec<(&'static str, String)>> {
    let read =
        |p: &Path| std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()));
    let mut texts = vec![
        ("scenario.toml", read(&s.file)?),
        ("sail.toml", read(sail)?),
    ];
    if let Some(law) = law {
        texts.push(("law.toml", read(law)?));
    }
    Ok(texts)
}

/// Run a scenario; the exit code.
pub fn run(args: RunArgs) -> Result<i32, Failure> {
    let invoked = std::time::Instant::now();
    let scenario = Scenario::load(&args.scenario).map_err(|e| Failure::Config(e.into()))?;
    let facts = scenario.check().map_err(|e| Failure::Config(e.into()))?;
    let bin_dir = if args.attach {
        None
    } else {
        Some(binary_dir().map_err(Failure::Config)?)
    };
    let out = args.out.clone().unwrap_or_else(|| default_out(&scenario));
    std::fs::create_dir_all(&out)
        .with_context(|| format!("creating {}", out.display()))
        .map_err(Failure::Config)?;
    let prefix = args.prefix.clone().unwrap_or_else(fresh_prefix);
    esail_bus::services::ServiceNames::new(&prefix).map_err(|e| Failure::Config(e.into()))?;
    esail_bus::runtime::install_termination_handler();
    drive(
        &scenario,
        &facts,
        bin_dir.as_deref(),
        &out,
        &prefix,
        &args,
        invoked,
        None,
    )
    .map_err(Failure::Run)
}

/// Drives one run of `scenario` into `out`; with `replay`, the processes are handed the
/// recorded schedule and answer lists.
#[allow(clippy::too_many_arguments)]
pub fn drive(
    scenario: &Scenario,
    facts: &esail_bench::scenario::SailFacts,
    bin_dir: Option<&Path>,
    out: &Path,
    prefix: &str,
    args: &RunArgs,
    invoked: std::time::Instant,
    replay: Option<&ReplayInputs>,
) -> anyhow::Result<i32> {
    let run_id = fresh_run_id();
    // Before any node of this run exists (creating one cleans dead nodes silently): what
    // killed processes of any run left in iceoryx2, removed and noted in the report.
    let stale = esail_bus::connect::cleanup_dead_nodes();
    let environment = environment::record();
    let cal = &scenario.calibration;
    let mode = match scenario.mode {
        TimingMode::Lockstep => Mode::Lockstep,
        TimingMode::Realtime => Mode::Realtime,
    };
    let calibration_started = std::time::Instant::now();
    let floor = (cal.enabled && !args.no_calibration).then(|| {
        eprintln!(
            "esail-bench: calibrating ({} s timer loop at {} Hz, echo loop in {mode} mode)",
            cal.duration_s, cal.tick_hz
        );
        let echo = calibrate::EchoSettings {
            mode,
            control_hz: scenario.control_hz,
            rtf: scenario.rtf,
            duration_s: cal.duration_s,
        };
        let fifo = scenario.plant.fifo_priority;
        calibrate::measure(
            bin_dir,
            out,
            &format!("{prefix}-cal"),
            cal.duration_s,
            cal.tick_hz,
            fifo,
            echo,
        )
    });
    let calibration_s = floor
        .as_ref()
        .map(|_| calibration_started.elapsed().as_secs_f64());
    if esail_bus::runtime::termination_requested() {
        eprintln!("esail-bench: interrupted during the calibration");
        return Ok(130);
    }
    let (sail_path, law_path) = materialize(scenario, out)?;
    let mut ports = BenchPorts::open(prefix, mode, run_id, args.attach)?;
    let mut children = Children::default();
    let schedule_path = out.join("schedule.txt");
    let mut command_lines_used: Vec<(&str, Vec<String>)> = Vec::new();
    if let Some(dir) = bin_dir {
        let mut plant_args = command_lines::plant(scenario, prefix, run_id, &sail_path);
        plant_args.extend(["--schedule-out".into(), schedule_path.display().to_string()]);
        if let Some(r) = replay {
            plant_args.extend(["--forced-schedule".into(), r.schedule.display().to_string()]);
        }
        command_lines_used.push(("command.plant", plant_args.clone()));
        children.spawn(dir, Role::Plant, plant_args, out.join("plant.log"))?;
        let external = |role| {
            command_lines::external(
                scenario,
                role,
                prefix,
                run_id,
                facts.n_main,
                law_path.as_deref(),
            )
        };
        let answer_only = |a: &mut Vec<String>, list: Option<&PathBuf>| {
            if let Some(list) = list {
                a.extend(["--answer-only".into(), list.display().to_string()]);
            }
        };
        let log = out.join("estimator.log");
        match external(Role::Estimator)? {
            Some(own) => children.spawn_external(Role::Estimator, own, log)?,
            None => {
                let mut a = command_lines::estimator(scenario, prefix, facts.n_main);
                answer_only(&mut a, replay.map(|r| &r.estimator_answers));
                command_lines_used.push(("command.estimator", a.clone()));
                children.spawn(dir, Role::Estimator, a, log)?
            }
        }
        let log = out.join("controller.log");
        match external(Role::Controller)? {
            Some(own) => children.spawn_external(Role::Controller, own, log)?,
            None => {
                let mut a = command_lines::controller(scenario, prefix, law_path.as_deref());
                answer_only(&mut a, replay.map(|r| &r.controller_answers));
                command_lines_used.push(("command.controller", a.clone()));
                children.spawn(dir, Role::Controller, a, log)?
            }
        }
    }
    let Some(mut phases) = ports.wait_ready(&mut children, Duration::from_secs(120))? else {
        eprintln!("esail-bench: interrupted before the start");
        children.stop_all(Duration::from_secs(5));
        return Ok(130);
    };
    let receiver_faults = match (replay, scenario.mode) {
        (Some(r), _) => r.receiver_faults,
        (None, TimingMode::Lockstep) => ReceiverFaults::Ticks,
        (None, TimingMode::Realtime) => ReceiverFaults::WallTime,
    };
    let control_period_s = 1.0 / scenario.control_hz;
    let params = MetricsParams {
        control: ControlParams {
            setpoints: scenario.setpoints(),
            settle_band_deg: scenario.metrics.settle_band_deg,
            voltage_limit_v: facts.voltage_limit_v,
            saturation_margin_v: scenario.metrics.saturation_margin_v,
            control_period_s,
        },
        tick_period_wall_ns: (scenario.mode == TimingMode::Realtime)
            .then(|| (control_period_s / scenario.rtf * 1e9) as u64),
        has_aux: facts.has_aux,
        faults: fault_messages(scenario),
        trajectory: scenario.guidance()?.map(std::sync::Arc::new),
    };
    let mut metrics = vec![Metrics::new(params.clone(), None)];
    metrics.extend(
        windows(scenario)
            .into_iter()
            .map(|w| Metrics::new(params.clone(), Some(w))),
    );
    let recorder = if scenario.record.enabled {
        let path = out.join("run.mcap");
        let file =
            std::fs::File::create(&path).with_context(|| format!("creating {}", path.display()))?;
        let mut options = RecorderOptions::lossless();
        options.lossless = scenario.mode == TimingMode::Lockstep;
        for (k, v) in [
            ("scenario", scenario.name.clone()),
            ("prefix", prefix.to_string()),
            ("run_id", run_id.to_string()),
            ("mode", scenario.mode.as_str().to_string()),
            ("record_layout", RECORD_LAYOUT.to_string()),
            (
                "version",
                format!("esail-bench {}", env!("CARGO_PKG_VERSION")),
            ),
            ("estimator_seed", scenario.estimator.seed.to_string()),
            ("state_every", scenario.record.state_every.to_string()),
            ("replay", replay.is_some().to_string()),
            ("receiver_faults", receiver_faults.as_str().to_string()),
            // What `esail-bench recover` needs to write the report of a killed run.
            ("scenario_file", scenario.file.display().to_string()),
            ("seed", scenario.seed.to_string()),
            ("environment", environment.to_string()),
        ] {
            options.metadata.insert(k.into(), v);
        }
        for (k, line) in &command_lines_used {
            options.metadata.insert(k.to_string(), line.join(" "));
        }
        let texts = input_texts(scenario, &sail_path, law_path.as_deref())?;
        for (name, text) in &texts {
            options
                .metadata
                .insert(format!("file.{name}"), text.clone());
        }
        let mut recorder =
            Recorder::spawn(std::io::BufWriter::with_capacity(1 << 20, file), options)?;
        for (name, text) in texts {
            recorder.attach(name, "application/toml", text.into_bytes());
        }
        Some(recorder)
    } else {
        None
    };
    let progress = if std::io::stderr().is_terminal() {
        let bar = ProgressBar::new((scenario.duration_s * 1000.0) as u64);
        bar.set_style(
            ProgressStyle::with_template("{bar:30} {percent:>3}% {msg}  ETA {eta}")
                .expect("valid template"),
        );
        bar
    } else {
        ProgressBar::hidden()
    };
    let mut session = Session::new(scenario, metrics, recorder, progress.clone());
    if !stale.is_empty() {
        session.notes.push(format!(
            "removed the iceoryx2 resources of {} dead node(s) left by killed processes: {}",
            stale.len(),
            stale.join(", ")
        ));
    }
    let setpoints = scenario.setpoints();
    for ev in &scenario.events {
        // The setpoint in force after this event (omitted keys resolved).
        let i = setpoints.partition_point(|(from, _)| *from <= ev.at_s);
        let sp = setpoints[i.saturating_sub(1)].1;
        // A replay of a realtime record hands the inputs its answer lists name, in which the
        // state and estimate windows already acted (the report still counts them).
        let at_receivers = matches!(
            ev.fault_window(),
            Some((FaultStream::State | FaultStream::Estimate, _))
        );
        if at_receivers && receiver_faults == ReceiverFaults::AnswerLists {
            continue;
        }
        if let Some(msg) = ev.to_control(run_id, &sp, scenario.seed) {
            ports.send(msg)?;
        }
    }
    ports.send_kind(ControlKind::Start)?;
    let startup_s = invoked.elapsed().as_secs_f64();
    session.event("start", format!("prefix {prefix}, run id {run_id}"), false);
    let ending = session.drive(&mut ports, &mut children, &mut phases);
    session.stop_cpu_hogs();
    progress.finish_and_clear();
    let _ = ports.send_kind(ControlKind::Stop);
    children.wait_all(Duration::from_secs(5));
    // The plant has written its schedule by now: into the record, not beside it.
    if let (Some(r), Ok(schedule)) = (session.recorder.as_mut(), std::fs::read(&schedule_path)) {
        r.attach("schedule.txt", "text/plain", schedule);
        let _ = std::fs::remove_file(&schedule_path);
    }
    drop(ports);
    let restarts = children.restarts;
    drop(children);
    let ending = ending?;
    output::finish(output::Finish {
        scenario,
        session,
        floor,
        environment,
        ending,
        out,
        prefix,
        run_id,
        restarts,
        startup_s,
        calibration_s,
    })
}

/// The timing-fault windows of the scenario as the processes receive them (for the bench's
/// replay of their decisions).
fn fault_messages(scenario: &Scenario) -> Vec<esail_bus::BenchControl> {
    let sp = scenario.initial_setpoint();
    scenario
        .events
        .iter()
        .filter(|e| e.action.is_window())
        .filter_map(|e| e.to_control(0, &sp, scenario.seed))
        .collect()
}
