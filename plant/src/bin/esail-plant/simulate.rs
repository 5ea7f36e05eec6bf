//! `esail-plant simulate`: a batch simulation without IPC, for offline studies. Writes
//! `DIR/timeseries.csv` (one row every `--every-s` of simulated time) and
//! `DIR/summary.json`.

use anyhow::Context;
use clap::Args;
use esail_bus::exit::BadInputExt;
use esail_plant::{ActuatorInput, Diagnostics, Plant, SailConfig};
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `esail-plant simulate`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    esail-plant simulate --config configs/sails/default.toml --duration-s 3600 --out out/a\n  \
    esail-plant simulate --config configs/sails/no-aux.toml --duration-s 86400 \\\n      \
    --out out/no-aux --every-s 60\n\n\
    The sail flies with the safe input (no thrust, every tether at propulsion.voltage-v).\n\
    timeseries.csv columns: t_s, orbit_radius_m, sail_angle_deg, clock_angle_deg,\n\
    spin_rate_rad_s, coning_deg_1..N, adjacent_dev_max_deg, coplanarity_max_m,\n\
    tension_main_root_n_1..N, tension_aux_n_1..N, slack_elements, energy_internal_j,\n\
    angular_momentum_internal_nms, thrust_n, thrust_angle_deg; with model = \"rigid-hub\"\n\
    also hub_rate_x/y/z_rad_s (hub frame), nutation_deg, libration_deg_1..N,\n\
    disturbance_torque_nm, tether_torque_nm (magnitudes), centre_of_mass_x/y/z_m and\n\
    centre_of_thrust_x/y/z_m (relative to the hub centre); with a [deployment] profile\n\
    also deployed_length_m, aux_length_m, reel_speed_m_s, elements_1..N, sail_spin_rad_s,\n\
    hub_spin_rad_s, wrap_angle_rad (docs/deployment.md). summary.json: the config,\n\
    duration, wall time, steps/s, the final diagnostics and the extremes of the run.")]
pub struct SimulateArgs {
    /// Sail configuration (TOML, see configs/sails/default.toml).
    #[arg(long)]
    pub config: PathBuf,
    /// Simulated duration, s.
    #[arg(long)]
    pub duration_s: f64,
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Simulated time between two rows of timeseries.csv, s.
    #[arg(long, default_value_t = 10.0)]
    pub every_s: f64,
}

/// Running extremes of the sampled diagnostics.
#[derive(Debug, Default, serde::Serialize)]
struct Extremes {
    tension_main_root_n: [f64; 2],
    tension_aux_n: [f64; 2],
    coning_deg: [f64; 2],
    spin_rate_rad_s: [f64; 2],
    orbit_radius_m: [f64; 2],
    sail_angle_deg: [f64; 2],
    adjacent_dev_max_deg: f64,
    coplanarity_max_m: f64,
    slack_elements_max: u32,
    energy_internal_rel_change_max: f64,
    angular_momentum_internal_rel_change_max: f64,
    thrust_n_max: f64,
}

fn widen(range: &mut [f64; 2], values: impl IntoIterator<Item = f64>) {
    for v in values {
        range[0] = range[0].min(v);
        range[1] = range[1].max(v);
    }
}

impl Extremes {
    fn new() -> Extremes {
        let empty = [f64::INFINITY, f64::NEG_INFINITY];
        Extremes {
            tension_main_root_n: empty,
            tension_aux_n: empty,
            coning_deg: empty,
            spin_rate_rad_s: empty,
            orbit_radius_m: empty,
            sail_angle_deg: empty,
            ..Default::default()
        }
    }

    fn add(&mut self, d: &Diagnostics, first: &Diagnostics) {
        widen(
            &mut self.tension_main_root_n,
            d.tension_main_root_n.iter().copied(),
        );
        widen(&mut self.tension_aux_n, d.tension_aux_n.iter().copied());
        widen(&mut self.coning_deg, d.coning_deg.iter().copied());
        widen(&mut self.spin_rate_rad_s, [d.spin_rate_rad_s]);
        widen(&mut self.orbit_radius_m, [d.orbit_radius_m]);
        widen(&mut self.sail_angle_deg, [d.sail_angle_deg]);
        self.adjacent_dev_max_deg = self.adjacent_dev_max_deg.max(d.adjacent_dev_max_deg);
        self.coplanarity_max_m = self.coplanarity_max_m.max(d.coplanarity_max_m);
        self.slack_elements_max = self.slack_elements_max.max(d.slack_elements);
        let de = (d.energy_internal_j / first.energy_internal_j - 1.0).abs();
        self.energy_internal_rel_change_max = self.energy_internal_rel_change_max.max(de);
        let h0 = first.angular_momentum_internal_nms;
        let dh = (d.angular_momentum_internal_nms - h0).length() / h0.length();
        self.angular_momentum_internal_rel_change_max =
            self.angular_momentum_internal_rel_change_max.max(dh);
        self.thrust_n_max = self.thrust_n_max.max(d.thrust_n.length());
    }
}

/// The CSV header; the auxiliary tension columns are always there (0 without auxiliary
/// tethers, as in the bus state) so that every file has the same schema for a given N.
fn header(n: usize) -> String {
    let mut h = String::from("t_s,orbit_radius_m,sail_angle_deg,clock_angle_deg,spin_rate_rad_s");
    (1..=n).for_each(|i| h += &format!(",coning_deg_{i}"));
    h += ",adjacent_dev_max_deg,coplanarity_max_m";
    (1..=n).for_each(|i| h += &format!(",tension_main_root_n_{i}"));
    (1..=n).for_each(|i| h += &format!(",tension_aux_n_{i}"));
    h +=
        ",slack_elements,energy_internal_j,angular_momentum_internal_nms,thrust_n,thrust_angle_deg";
    h
}

fn row(d: &Diagnostics) -> String {
    let mut r = format!(
        "{},{:.6},{:.12},{:.12},{:.15e}",
        d.time_s, d.orbit_radius_m, d.sail_angle_deg, d.clock_angle_deg, d.spin_rate_rad_s
    );
    d.coning_deg.iter().for_each(|c| r += &format!(",{c:.12}"));
    r += &format!(
        ",{:.6e},{:.6e}",
        d.adjacent_dev_max_deg, d.coplanarity_max_m
    );
    d.tension_main_root_n
        .iter()
        .for_each(|t| r += &format!(",{t:.15e}"));
    if d.tension_aux_n.is_empty() {
        d.tension_main_root_n.iter().for_each(|_| r += ",0");
    } else {
        d.tension_aux_n
            .iter()
            .for_each(|t| r += &format!(",{t:.15e}"));
    }
    r += &format!(
        ",{},{:.15e},{:.15e},{:.15e},{:.9}",
        d.slack_elements,
        d.energy_internal_j,
        d.angular_momentum_internal_nms.length(),
        d.thrust_n.length(),
        d.thrust_angle_deg
    );
    r
}

/// The checked arguments: the sail and its plant, with the plant's setup time, s (every error
/// here is the user's input: exit 2).
fn inputs(args: &SimulateArgs) -> anyhow::Result<(SailConfig, Plant, f64)> {
    anyhow::ensure!(
        args.duration_s.is_finite() && args.duration_s > 0.0,
        "--duration-s must be a positive number of seconds, got {}",
        args.duration_s
    );
    anyhow::ensure!(
        args.every_s.is_finite() && args.every_s > 0.0,
        "--every-s must be a positive number of seconds, got {}",
        args.every_s
    );
    let cfg = SailConfig::from_toml_file(&args.config)?;
    let built = Instant::now();
    let plant = Plant::new(&cfg).with_context(|| format!("sail {}", args.config.display()))?;
    for warning in plant.warnings() {
        eprintln!("esail-plant: warning: {warning}");
    }
    Ok((cfg, plant, built.elapsed().as_secs_f64()))
}

/// Run the batch simulation.
pub fn simulate(args: SimulateArgs) -> anyhow::Result<()> {
    let (cfg, mut plant, setup_s) = inputs(&args).bad_input()?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create the output folder {}", args.out.display()))?;
    let csv_path = args.out.join("timeseries.csv");
    let csv = std::fs::File::create(&csv_path)
        .with_context(|| format!("cannot create {}", csv_path.display()))?;
    let mut csv = std::io::BufWriter::new(csv);
    let input = ActuatorInput::safe(&cfg);
    let dt = plant.dt_s();
    let total = ((args.duration_s / dt).round() as u64).max(1);
    let every = ((args.every_s / dt).round() as u64).max(1);
    let first = plant.diagnostics();
    let hub_columns = if plant.hub_body().is_some() {
        hub_header(plant.n_main())
    } else {
        String::new()
    };
    let deploy_columns = deploy_header(&plant);
    writeln!(
        csv,
        "{}{hub_columns}{deploy_columns}",
        header(plant.n_main())
    )?;
    writeln!(
        csv,
        "{}{}{}",
        row(&first),
        hub_row(&mut plant),
        deploy_row(&plant)
    )?;
    let mut extremes = Extremes::new();
    extremes.add(&first, &first);
    let bar = std::io::stderr().is_terminal().then(|| {
        let bar = indicatif::ProgressBar::new(total);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {percent:>3}% sim {msg} eta {eta}")
                .expect("valid template"),
        );
        bar
    });
    let started = Instant::now();
    let mut stepping_s = 0.0;
    let mut last = first.clone();
    for k in 1..=total {
        let t = Instant::now();
        plant.step(&input)?;
        stepping_s += t.elapsed().as_secs_f64();
        if k % every == 0 || k == total {
            last = plant.diagnostics();
            extremes.add(&last, &first);
            writeln!(
                csv,
                "{}{}{}",
                row(&last),
                hub_row(&mut plant),
                deploy_row(&plant)
            )?;
            if let Some(bar) = &bar {
                bar.set_position(k);
                bar.set_message(format!("{:.0} s", last.time_s));
            }
        }
    }
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    csv.flush()?;
    let wall_s = started.elapsed().as_secs_f64();
    let summary = serde_json::json!({
        "config_file": args.config.display().to_string(),
        "config": cfg,
        "duration_s": plant.time_s(),
        "steps": plant.step_index(),
        "dt_s": dt,
        "nodes": plant.n_nodes(),
        "setup_s": setup_s,
        "wall_time_s": wall_s,
        "steps_per_s": plant.step_index() as f64 / stepping_s,
        "realtime_factor": plant.time_s() / wall_s,
        "equilibrium": plant.equilibrium_report().map(|r| serde_json::json!({
            "relaxation_iterations": r.relaxation_iterations,
            "newton_iterations": r.newton_iterations,
            "residual_n": r.residual_n,
        })),
        "recenterings": plant.recenterings(),
        "final": diagnostics_json(&last),
        "extremes": extremes,
    });
    let summary_path = args.out.join("summary.json");
    std::fs::write(
        &summary_path,
        serde_json::to_string_pretty(&summary)? + "\n",
    )
    .with_context(|| format!("cannot write {}", summary_path.display()))?;
    println!(
        "simulated {:.1} s in {:.2} s ({:.0} steps/s); wrote {} and {}",
        plant.time_s(),
        wall_s,
        plant.step_index() as f64 / stepping_s,
        csv_path.display(),
        summary_path.display()
    );
    Ok(())
}

fn diagnostics_json(d: &Diagnostics) -> serde_json::Value {
    serde_json::json!({
        "t_s": d.time_s,
        "orbit_radius_m": d.orbit_radius_m,
        "sail_angle_deg": d.sail_angle_deg,
        "clock_angle_deg": d.clock_angle_deg,
        "spin_rate_rad_s": d.spin_rate_rad_s,
        "spin_axis": d.spin_axis.to_array(),
        "coning_deg": d.coning_deg,
        "adjacent_deg": d.adjacent_deg,
        "adjacent_dev_max_deg": d.adjacent_dev_max_deg,
        "coplanarity_m": d.coplanarity_m,
        "tension_main_root_n": d.tension_main_root_n,
        "tension_aux_n": d.tension_aux_n,
        "slack_elements": d.slack_elements,
        "energy_internal_j": d.energy_internal_j,
        "angular_momentum_internal_nms": d.angular_momentum_internal_nms.to_array(),
        "thrust_n": d.thrust_n.to_array(),
        "thrust_angle_deg": d.thrust_angle_deg,
        "solar_wind_speed_m_s": d.solar_wind_speed_m_s,
    })
}

/// The rigid hub's extra CSV columns (physics.md §4 outputs).
fn hub_header(n: usize) -> String {
    let mut h = String::from(",hub_rate_x_rad_s,hub_rate_y_rad_s,hub_rate_z_rad_s,nutation_deg");
    (1..=n).for_each(|i| h += &format!(",libration_deg_{i}"));
    h += ",disturbance_torque_nm,tether_torque_nm";
    for what in ["centre_of_mass", "centre_of_thrust"] {
        h += &format!(",{what}_x_m,{what}_y_m,{what}_z_m");
    }
    h
}

/// The rigid hub's extra CSV fields; empty for the lumped hub.
fn hub_row(plant: &mut Plant) -> String {
    let Some(h) = plant.hub_diagnostics() else {
        return String::new();
    };
    let w = h.angular_velocity_hub_rad_s;
    let mut r = format!(
        ",{:.15e},{:.15e},{:.15e},{:.6e}",
        w.x, w.y, w.z, h.nutation_deg
    );
    h.libration_deg
        .iter()
        .for_each(|a| r += &format!(",{a:.6e}"));
    r += &format!(
        ",{:.6e},{:.6e}",
        h.loads.disturbance_torque_nm.length(),
        h.loads.tether_torque_nm.length()
    );
    for v in [h.loads.centre_of_mass_m, h.loads.centre_of_thrust_m] {
        r += &format!(",{:.9e},{:.9e},{:.9e}", v.x, v.y, v.z);
    }
    r
}

/// The deployment's extra CSV columns; empty for fixed-length tethers.
fn deploy_header(plant: &Plant) -> String {
    if plant.deployment().is_none() {
        return String::new();
    }
    let mut h = String::from(",deployed_length_m,aux_length_m,reel_speed_m_s");
    (1..=plant.n_main()).for_each(|i| h += &format!(",elements_{i}"));
    h + ",sail_spin_rad_s,hub_spin_rad_s,wrap_angle_rad"
}

/// The deployment's extra CSV fields; empty for fixed-length tethers.
fn deploy_row(plant: &Plant) -> String {
    let Some(d) = plant.deployment() else {
        return String::new();
    };
    let mut r = format!(
        ",{:.6},{:.6},{:.6e}",
        d.length_m(),
        d.aux_length_m(),
        d.reel_speed_m_s()
    );
    (0..plant.n_main()).for_each(|t| r += &format!(",{}", d.elements(t)));
    let hub = plant.hub_angular_velocity_rad_s().map_or(0.0, |w| w.z);
    r + &format!(
        ",{:.9e},{:.9e},{:.9e}",
        plant.sail_spin_rate_rad_s(),
        hub,
        d.wrap_angle_rad()
    )
}
