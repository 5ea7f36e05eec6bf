//! `esail-bench traj design CONFIG --out DIR`: design the minimum-time transfer of a trajectory
//! config (esail-trajectory), check it open loop, write the trajectory and its plots
//! (docs/trajectory.md). A subcommand of the bench rather than a binary of its own: one tool
//! for the user, the bench's plot style, and the guidance file lands beside the scenarios
//! that will follow it.

use crate::Failure;
use anyhow::{Context, anyhow};
use clap::Subcommand;
use esail_bench::plots::trajectory::render_design;
use esail_trajectory::check::{RADIUS_LIMIT_AU, VELOCITY_LIMIT_M_S, fly_open_loop};
use esail_trajectory::config::DesignConfig;
use esail_trajectory::design::design;
use esail_trajectory::guidance::Guidance;
use std::path::{Path, PathBuf};

/// Arguments of `esail-bench traj`.
#[derive(Debug, clap::Args)]
pub struct TrajArgs {
    #[command(subcommand)]
    command: TrajCommand,
}

#[derive(Debug, Subcommand)]
enum TrajCommand {
    /// Design the minimum-time transfer between two circular orbits of a config, check it by
    /// flying the written trajectory open loop, and write trajectory.csv, trajectory.json and
    /// plots/*.svg.
    Design(DesignArgs),
}

/// Arguments of `esail-bench traj design`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:\n  \
    esail-bench traj design configs/trajectories/earth-mars-table-7-4.toml\n  \
    esail-bench traj design configs/trajectories/earth-mars-ac-1.0.toml --out out/em-1.0\n\n\
    Writes DIR/trajectory.csv (t_s, t_day, position x_m y_m z_m, velocity vx_m_s vy_m_s vz_m_s,\n\
    r_au, alpha_deg, delta_deg, tau: one row per solver step and both sides of each switch),\n\
    DIR/trajectory.json (the summary, the open-loop check and the same samples) and\n\
    DIR/plots/{transfer,sail_angle,propulsion,radius}.svg. The config's keys are in\n\
    docs/trajectory.md.\n\n\
    Exit status: 0 designed and the open-loop check passes (final radius within 1e-4 au and\n\
    velocity within 1 m/s of the target orbit), 1 no convergence or the check fails, 2 a bad\n\
    config (the message names the file and the key).")]
pub struct DesignArgs {
    /// The trajectory config (TOML), e.g. configs/trajectories/earth-mars-table-7-4.toml.
    config: PathBuf,
    /// Output directory (default out/traj-<config name>).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Run `esail-bench traj`.
pub fn traj(args: TrajArgs) -> Result<i32, Failure> {
    match args.command {
        TrajCommand::Design(a) => design_command(a),
    }
}

fn write(path: &Path, text: &str) -> Result<(), Failure> {
    std::fs::write(path, text)
        .with_context(|| format!("writing {}", path.display()))
        .map_err(Failure::Run)
}

fn design_command(a: DesignArgs) -> Result<i32, Failure> {
    let file = a.config.display().to_string();
    let text = std::fs::read_to_string(&a.config)
        .with_context(|| format!("reading {file}"))
        .map_err(Failure::Config)?;
    let config = DesignConfig::parse(&file, &text).map_err(|e| Failure::Config(e.into()))?;
    let out = a
        .out
        .unwrap_or_else(|| PathBuf::from(format!("out/traj-{}", config.name)));
    std::fs::create_dir_all(out.join("plots"))
        .with_context(|| format!("creating {}", out.display()))
        .map_err(Failure::Run)?;
    println!(
        "designing {}: {} au -> {} au, a_c = {:.4} mm/s², |alpha| <= {}°",
        config.name,
        config.departure_radius_au,
        config.arrival_radius_au,
        config.thrust.characteristic_acceleration_m_s2 * 1e3,
        config.max_sail_angle_deg
    );
    let d = design(&config).map_err(|e| Failure::Run(anyhow!("{file}: {e}")))?;
    let csv = d.to_csv();
    // The check flies the trajectory as written, read back through the guidance reader.
    let guidance = Guidance::from_csv(&csv).map_err(|e| Failure::Run(anyhow!("{e}")))?;
    let check = fly_open_loop(
        &guidance,
        config.thrust,
        config.departure_radius_au,
        config.arrival_radius_au,
    )
    .map_err(|e| Failure::Run(e.into()))?;
    let mut json = serde_json::to_value(&d).map_err(|e| Failure::Run(e.into()))?;
    json["open_loop_check"] = serde_json::to_value(check).map_err(|e| Failure::Run(e.into()))?;
    write(&out.join("trajectory.csv"), &csv)?;
    write(
        &out.join("trajectory.json"),
        &serde_json::to_string_pretty(&json).unwrap_or_default(),
    )?;
    for (name, svg) in render_design(&d).map_err(|e| Failure::Run(e.into()))? {
        write(&out.join("plots").join(name), &svg)?;
    }
    if let (Some(thrust), Some(mass)) = (d.thrust_n, d.total_mass_kg) {
        println!("sail: thrust {thrust:.4} N at 1 au, mass {mass:.2} kg");
    }
    println!("transfer time: {:.2} days", d.transfer_time_days);
    for arc in &d.arcs {
        println!(
            "  {} {:8.2} .. {:8.2} d ({:.2} d)",
            if arc.tau == 1 { "thrust" } else { "coast " },
            arc.start_day,
            arc.end_day,
            arc.days()
        );
    }
    println!(
        "largest |alpha|: {:.2}° thrusting ({:.1} % of the thrust time on the bound), {:.2}° overall",
        d.max_abs_alpha_thrust_deg,
        100.0 * d.thrust_time_on_bound_fraction,
        d.max_abs_alpha_deg
    );
    println!(
        "open-loop check (DOP853): radius error {:.3e} au (limit {RADIUS_LIMIT_AU:e}), velocity \
         error {:.3e} m/s (limit {VELOCITY_LIMIT_M_S}): {}",
        check.radius_error_au,
        check.velocity_error_m_s,
        if check.passed { "pass" } else { "FAIL" }
    );
    println!("written: {}", out.display());
    Ok(if check.passed { 0 } else { 1 })
}
