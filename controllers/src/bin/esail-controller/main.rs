//! esail-controller: hosts one control law (`--law`) on the bus. The loop is
//! `esail_bus::serve` (stage `ControllerStage`): it wakes on each estimate, writes the
//! command straight into a loaned shared-memory sample and notifies the plant; a timed
//! setpoint or command delay takes effect at the first estimate of a state at its time.
//! The command service admits one publisher: a second controller is refused.

use anyhow::Context;
use clap::Parser;
use esail_bus::connect::{Bus, Join, Role};
use esail_bus::exit::BadInputExt;
use esail_bus::runtime::install_termination_handler;
use esail_bus::serve::{AnswerOnly, ControllerStage, Echo, serve_answering};
use esail_controllers::guidance::GuidedSetpoint;
use esail_controllers::{ControlLaw, LawConfig, LawResponder, Setpoint, law_by_name};
use esail_trajectory::guidance::Guidance;
use iceoryx2::prelude::{LogLevel, set_log_level_from_env_or};
use std::path::PathBuf;

/// The controller process of esail-bench.
#[derive(Debug, Parser)]
#[command(
    version,
    about,
    after_help = "Examples:\n  \
    esail-controller --prefix demo --law spin-rate --spin-rate-rad-s 0.0045\n  \
    esail-controller --prefix demo --law pd --law-config configs/laws/pd.toml --sail-angle-deg 10\n  \
    esail-controller --prefix demo --echo      # no-work relay (raw bus floor)\n\n\
    Laws: open-loop, spin-rate, pd, smc, smc-voltage-spin. It waits for the run's plant (same --prefix) and\n\
    stops on Stop, SIGINT/SIGTERM, or when the plant has gone. A law config with\n\
    guidance-file = \"trajectory.csv\" (relative to the config's folder) makes the law follow\n\
    that designed transfer (docs/trajectory.md): its angles in place of the setpoint's, and\n\
    0 V on every tether on its coast arcs."
)]
struct Args {
    /// Run prefix (services under esail/PREFIX/).
    #[arg(long)]
    prefix: String,
    /// Control law.
    #[arg(long, default_value = "spin-rate")]
    law: String,
    /// Law settings (TOML, see esail_controllers::LawConfig); defaults otherwise.
    #[arg(long)]
    law_config: Option<PathBuf>,
    /// Desired sail angle, degrees (default: the library's Setpoint default).
    #[arg(long)]
    sail_angle_deg: Option<f64>,
    /// Desired clock angle, degrees.
    #[arg(long)]
    clock_angle_deg: Option<f64>,
    /// Desired spin rate, rad/s.
    #[arg(long)]
    spin_rate_rad_s: Option<f64>,
    /// SCHED_FIFO priority (a warning and SCHED_OTHER if refused).
    #[arg(long)]
    fifo: Option<i32>,
    /// Pin to this CPU.
    #[arg(long)]
    cpu: Option<usize>,
    /// No-work relay: answer each estimate at once with an empty command (same payloads).
    #[arg(long)]
    echo: bool,
    /// Replay: answer only the inputs whose header.seq FILE lists (whole numbers separated by
    /// white space; the bench writes it from the record, docs/replay.md) and drop the others,
    /// as the recorded run's process never answered them.
    #[arg(long, value_name = "FILE")]
    answer_only: Option<PathBuf>,
}

fn main() -> std::process::ExitCode {
    install_termination_handler();
    set_log_level_from_env_or(LogLevel::Error);
    esail_bus::exit::finish("esail-controller", run(Args::parse()))
}

fn setpoint_from(args: &Args) -> Setpoint {
    let mut setpoint = Setpoint::default();
    if let Some(a) = args.sail_angle_deg {
        setpoint.sail_angle_rad = a.to_radians();
    }
    if let Some(d) = args.clock_angle_deg {
        setpoint.clock_angle_rad = d.to_radians();
    }
    if let Some(w) = args.spin_rate_rad_s {
        setpoint.spin_rate_rad_s = w;
    }
    setpoint
}

/// The law and, when its config names one, the guidance table it follows.
type LawAndGuidance = (Box<dyn ControlLaw>, Option<GuidedSetpoint>);

fn law_from(args: &Args) -> anyhow::Result<Option<LawAndGuidance>> {
    if args.echo {
        return Ok(None);
    }
    let (config, folder) = match &args.law_config {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading law config {}", path.display()))?;
            let folder = path.parent().map(PathBuf::from).unwrap_or_default();
            (
                LawConfig::from_toml_str(&text, &path.display().to_string())?,
                folder,
            )
        }
        None => (LawConfig::default(), PathBuf::new()),
    };
    let guidance = match &config.guidance_file {
        None => None,
        Some(file) => {
            let path = folder.join(file);
            let text = std::fs::read_to_string(&path).with_context(|| {
                format!("reading guidance-file {} (law config)", path.display())
            })?;
            let table = Guidance::from_csv(&text)
                .with_context(|| format!("guidance-file {}", path.display()))?;
            Some(GuidedSetpoint::new(table))
        }
    };
    Ok(Some((law_by_name(&args.law, &config)?, guidance)))
}

fn run(args: Args) -> anyhow::Result<()> {
    let law = law_from(&args).bad_input()?;
    let setpoint = setpoint_from(&args);
    for warning in esail_bus::runtime::apply_realtime(args.fifo, args.cpu, false).warnings {
        eprintln!("esail-controller: warning: {warning}");
    }
    let only = AnswerOnly::read_list(args.answer_only.as_deref()).map_err(anyhow::Error::msg)?;
    let bus = Bus::open(&args.prefix, Role::Controller, Join::existing())?;
    let outcome = match law {
        Some((law, guidance)) => {
            let responder = LawResponder::new(law, setpoint);
            let responder = match guidance {
                Some(g) => responder.with_guidance(g),
                None => responder,
            };
            serve_answering(&bus, ControllerStage, responder, only)
        }
        None => serve_answering(&bus, ControllerStage, Echo, only),
    }?;
    eprintln!(
        "esail-controller: {} commands, {} estimates lost",
        outcome.answered, outcome.lost
    );
    Ok(())
}
