//! `esail-plant validate`: the long validation of the model against the analytic results of
//! physics.md 3.3 (the checks of the test suite, over 24 h of simulated time by default).
//! Prints every check with its measured value and bound; fails if any check fails.

use clap::Args;
use esail_bus::exit::BadInputExt;
use esail_plant::SailConfig;
use esail_plant::validation::{self, bounds};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `esail-plant validate`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    esail-plant validate                          # 24 h, the default sail (a few minutes)\n  \
    esail-plant validate --duration-s 3600        # the test suite's duration\n  \
    esail-plant validate --config configs/sails/default.toml --duration-s 172800\n\n\
    Checks: force per unit length (physics.md 3.1 check values); no propulsion from the\n\
    equilibrium shape (adjacent angles, coplanarity, tensions, spin rate, orbit radius,\n\
    sail-angle drift, internal energy and angular momentum); coning of the sail without\n\
    auxiliary tethers from 0 and from 0.35 deg (mean, swing, period). Exit status 1 if any\n\
    check fails.")]
pub struct ValidateArgs {
    /// Sail configuration (default: the built-in defaults of physics.md section 2).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Simulated duration of each run, s.
    #[arg(long, default_value_t = 86_400.0)]
    pub duration_s: f64,
}

struct Report {
    failures: usize,
}

impl Report {
    fn check(&mut self, name: &str, measured: f64, bound: &str, ok: bool) {
        let verdict = if ok { "ok  " } else { "FAIL" };
        println!("{verdict} {name:<48} {measured:>14.6e}   bound {bound}");
        self.failures += usize::from(!ok);
    }
}

/// The checked arguments: the sail (every error here is the user's input: exit 2).
fn inputs(args: &ValidateArgs) -> anyhow::Result<SailConfig> {
    anyhow::ensure!(
        args.duration_s.is_finite() && args.duration_s >= 3600.0,
        "--duration-s must be at least 3600 s (two coning periods), got {}",
        args.duration_s
    );
    Ok(match &args.config {
        Some(path) => SailConfig::from_toml_file(path)?,
        None => SailConfig::default(),
    })
}

/// Run every check; Ok(true) when all pass.
pub fn validate(args: ValidateArgs) -> anyhow::Result<bool> {
    let cfg = inputs(&args).bad_input()?;
    let mut report = Report { failures: 0 };
    let started = Instant::now();
    println!("force per unit length at 1 au, u = 400 km/s, V = 20 kV, r_w = 3.69e-5 m");
    let f = validation::force_check_values();
    for (name, got, want) in [
        ("Debye length (m), 9.531", f.debye_length_m, 9.531),
        ("simplified (N/m), 4.498e-7", f.simplified_n_m, 4.498e-7),
    ] {
        let rel = (got / want - 1.0).abs();
        let bound = format!("relative {:.0e} (is {rel:.1e})", bounds::FORCE_REL);
        report.check(name, got, &bound, rel <= bounds::FORCE_REL);
    }
    // The printed 3.091e-7 is the formula's 3.09138e-7 rounded to four digits (1.2e-4 off):
    // the check is that the value rounds to the printed digits.
    let printed = format!("{:.3e}", f.pic_k2_n_m);
    report.check(
        "pic K2 (N/m), 3.091e-7",
        f.pic_k2_n_m,
        &format!("rounds to 3.091e-7 (is {printed})"),
        printed == "3.091e-7",
    );
    let hours = args.duration_s / 3600.0;
    println!("\nno propulsion, equilibrium start, {hours} h");
    let e = validation::equilibrium_run(&cfg, args.duration_s, 10.0, |_| {})?;
    let rows = [
        (
            "adjacent angle deviation (deg)",
            e.adjacent_dev_deg,
            bounds::ADJACENT_DEG,
        ),
        ("coplanarity (m)", e.coplanarity_m, bounds::COPLANARITY_M),
        (
            "tension change (relative)",
            e.tension_rel,
            bounds::TENSION_REL,
        ),
        (
            "spin rate change (relative)",
            e.spin_rate_rel,
            bounds::SPIN_RATE_REL,
        ),
        (
            "orbit radius change (m)",
            e.orbit_radius_m,
            bounds::ORBIT_RADIUS_M,
        ),
        (
            "sail-angle drift / orbital rate - 1",
            e.sail_drift_rel.abs(),
            bounds::SAIL_DRIFT_REL,
        ),
        (
            "internal energy drift (relative)",
            e.energy_rel,
            bounds::INVARIANT_REL,
        ),
        (
            "internal angular momentum drift (relative)",
            e.angular_momentum_rel,
            bounds::INVARIANT_REL,
        ),
    ];
    for (name, value, bound) in rows {
        report.check(name, value, &format!("{bound:.0e}"), value <= bound);
    }
    report.check(
        "slack elements",
        f64::from(e.slack_elements),
        "0",
        e.slack_elements == 0,
    );
    println!("\nno auxiliary tethers, pic K2, sail angle 0, started at coning 0, {hours} h");
    let c = validation::coning_run(&cfg, 0.0, args.duration_s, 1.0, |_| {})?;
    let (mean, tol) = bounds::CONING_MEAN_DEG;
    report.check(
        "mean coning angle (deg)",
        c.mean_deg,
        &format!("{mean} ± {tol}"),
        (c.mean_deg - mean).abs() <= tol,
    );
    let swing = bounds::CONING_SWING_REL * 2.0 * c.mean_deg;
    report.check(
        "smallest coning angle (deg)",
        c.min_deg,
        &format!("0 ± {swing:.4}"),
        c.min_deg.abs() <= swing,
    );
    report.check(
        "largest coning angle (deg)",
        c.max_deg,
        &format!("2 × mean ± {swing:.4}"),
        (c.max_deg - 2.0 * c.mean_deg).abs() <= swing,
    );
    let period_rel = (c.period_s / c.spin_period_s - 1.0).abs();
    report.check(
        "coning period (s)",
        c.period_s,
        &format!(
            "spin period {:.1} s ± {:.0} % (is {:.2} %)",
            c.spin_period_s,
            bounds::CONING_PERIOD_REL * 100.0,
            period_rel * 100.0
        ),
        period_rel <= bounds::CONING_PERIOD_REL,
    );
    println!("\nsame sail started at coning 0.35 deg, {hours} h");
    let s = validation::coning_run(&cfg, 0.35, args.duration_s, 1.0, |_| {})?;
    let spread = (s.max_deg - s.mean_deg).max(s.mean_deg - s.min_deg);
    report.check(
        "largest deviation from the mean (deg)",
        spread,
        &format!("{}", bounds::CONING_STEADY_DEG),
        spread <= bounds::CONING_STEADY_DEG,
    );
    println!(
        "\n{} check(s) failed; {:.0} s of wall time",
        report.failures,
        started.elapsed().as_secs_f64()
    );
    Ok(report.failures == 0)
}
