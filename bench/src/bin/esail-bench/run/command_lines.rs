//! The command lines of the three processes for a scenario (docs/architecture.md, "Process
//! command lines").

use crate::children::{External, Role};
use esail_bench::scenario::Scenario;
use std::path::Path;

/// `esail-plant run ...`.
pub fn plant(s: &Scenario, prefix: &str, run_id: u64, sail: &Path) -> Vec<String> {
    let mut a: Vec<String> = vec![
        "run".into(),
        "--prefix".into(),
        prefix.into(),
        "--sail".into(),
        sail.display().to_string(),
        "--run-id".into(),
        run_id.to_string(),
        "--mode".into(),
        s.mode.as_str().into(),
        "--rtf".into(),
        s.rtf.to_string(),
        "--control-hz".into(),
        s.control_hz.to_string(),
        "--actuation-delay-ticks".into(),
        s.actuation_delay_ticks.to_string(),
        "--duration-s".into(),
        s.duration_s.to_string(),
        "--watchdog-s".into(),
        s.plant.watchdog_s.to_string(),
        "--wait-for-start".into(),
    ];
    realtime_flags(&mut a, s.plant.fifo_priority, s.plant.cpu);
    if s.plant.mlock {
        a.push("--mlock".into());
    }
    if s.plant.busy_poll {
        a.push("--busy-poll".into());
    }
    a
}

/// `esail-estimator ...`.
pub fn estimator(s: &Scenario, prefix: &str, n_main: u32) -> Vec<String> {
    let units: Vec<String> = s
        .estimator
        .resolved_units(n_main)
        .iter()
        .map(u32::to_string)
        .collect();
    let mut a: Vec<String> = vec![
        "--prefix".into(),
        prefix.into(),
        "--method".into(),
        s.estimator.method.as_str().into(),
        "--noise-std-m".into(),
        s.estimator.noise_std_m.to_string(),
        "--seed".into(),
        s.estimator.seed.to_string(),
    ];
    if let Some(threshold) = s.estimator.flag_threshold_m {
        a.extend(["--flag-threshold-m".into(), threshold.to_string()]);
    }
    if units.len() == 3 {
        // The documented form (docs/architecture.md): --units 1,5,9.
        a.extend(["--units".into(), units.join(",")]);
    }
    realtime_flags(&mut a, s.estimator.fifo_priority, s.estimator.cpu);
    a
}

fn realtime_flags(a: &mut Vec<String>, fifo: Option<u8>, cpu: Option<u32>) {
    if let Some(p) = fifo {
        a.extend(["--fifo".into(), p.to_string()]);
    }
    if let Some(c) = cpu {
        a.extend(["--cpu".into(), c.to_string()]);
    }
}

/// `esail-controller ...`.
pub fn controller(s: &Scenario, prefix: &str, law_config: Option<&Path>) -> Vec<String> {
    let mut a: Vec<String> = vec![
        "--prefix".into(),
        prefix.into(),
        "--law".into(),
        s.controller.law.clone(),
        format!("--sail-angle-deg={}", s.controller.sail_angle_deg),
        format!("--clock-angle-deg={}", s.controller.clock_angle_deg),
        format!("--spin-rate-rad-s={}", s.controller.spin_rate_rad_s),
    ];
    if let Some(path) = law_config {
        a.extend(["--law-config".into(), path.display().to_string()]);
    }
    realtime_flags(&mut a, s.controller.fifo_priority, s.controller.cpu);
    a
}

/// A process of the user's own for `role` (`command` in `[controller]` or `[estimator]`),
/// or `None` for the built-in one. It runs in the scenario's directory, with its arguments
/// as given and the run's settings in the environment (docs/contract.md, "Processes of your
/// own"): `ESAIL_PREFIX`, `ESAIL_ROLE`, `ESAIL_MODE`, `ESAIL_RUN_ID`, `ESAIL_CONTROL_HZ`,
/// `ESAIL_DURATION_S`, `ESAIL_N_MAIN`, `ESAIL_SCENARIO`, the initial setpoint
/// (`ESAIL_SAIL_ANGLE_DEG`, `ESAIL_CLOCK_ANGLE_DEG`, `ESAIL_SPIN_RATE_RAD_S`),
/// `ESAIL_LAW_CONFIG` (absolute path of the law configuration, when the scenario has one)
/// and `PYTHONUNBUFFERED=1` (its output reaches the log as it is written).
pub fn external(
    s: &Scenario,
    role: Role,
    prefix: &str,
    run_id: u64,
    n_main: u32,
    law_config: Option<&Path>,
) -> anyhow::Result<Option<External>> {
    let command = match role {
        Role::Controller => &s.controller.command,
        Role::Estimator => &s.estimator.command,
        Role::Plant => &None,
    };
    let Some(command) = command else {
        return Ok(None);
    };
    let program = s
        .resolve_command(command)
        .map_err(|e| anyhow::anyhow!("{}.command: {e}", role.as_str()))?;
    let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let mut env: Vec<(String, String)> = vec![
        ("ESAIL_PREFIX".into(), prefix.into()),
        ("ESAIL_ROLE".into(), role.as_str().into()),
        ("ESAIL_MODE".into(), s.mode.as_str().into()),
        ("ESAIL_RUN_ID".into(), run_id.to_string()),
        ("ESAIL_CONTROL_HZ".into(), s.control_hz.to_string()),
        ("ESAIL_DURATION_S".into(), s.duration_s.to_string()),
        ("ESAIL_N_MAIN".into(), n_main.to_string()),
        ("ESAIL_SCENARIO".into(), abs(&s.file).display().to_string()),
        (
            "ESAIL_SAIL_ANGLE_DEG".into(),
            s.controller.sail_angle_deg.to_string(),
        ),
        (
            "ESAIL_CLOCK_ANGLE_DEG".into(),
            s.controller.clock_angle_deg.to_string(),
        ),
        (
            "ESAIL_SPIN_RATE_RAD_S".into(),
            s.controller.spin_rate_rad_s.to_string(),
        ),
        ("PYTHONUNBUFFERED".into(), "1".into()),
    ];
    if let Some(path) = law_config {
        env.push(("ESAIL_LAW_CONFIG".into(), abs(path).display().to_string()));
    }
    Ok(Some(External {
        program,
        args: command[1..].to_vec(),
        env,
        dir: s.command_dir(),
    }))
}
