//! The stable names of every metric in `report.json` (documented in docs/report.md; a test
//! checks that the two agree and that a report holds every key).
//!
//! A histogram group `G` contributes the keys `G.<stat>` for each of [`HIST_STATS`]; every other
//! metric is one of [`SCALARS`]. Times are µs unless the name says otherwise.

/// Statistics reported for every histogram group.
pub const HIST_STATS: &[&str] = &[
    "count",
    "mean",
    "p50",
    "p90",
    "p99",
    "p999",
    "max",
    "over_100us",
    "over_1ms",
    "over_10ms",
];

/// The latency and jitter histograms of the run.
pub const RUN_HIST_GROUPS: &[&str] = &[
    "timing.tick_lateness_us",
    "timing.period_jitter_us",
    "timing.loop_latency_us",
    "timing.hop.plant_to_estimator_us",
    "timing.hop.estimator_compute_us",
    "timing.hop.estimator_to_controller_us",
    "timing.hop.controller_compute_us",
    "timing.hop.controller_to_plant_us",
];

/// The same histograms measured by the calibration (the floor of this machine).
pub const FLOOR_HIST_GROUPS: &[&str] = &[
    "timing.floor.tick_lateness_us",
    "timing.floor.period_jitter_us",
    "timing.floor.loop_latency_us",
    "timing.floor.hop.plant_to_estimator_us",
    "timing.floor.hop.estimator_compute_us",
    "timing.floor.hop.estimator_to_controller_us",
    "timing.floor.hop.controller_compute_us",
    "timing.floor.hop.controller_to_plant_us",
    "timing.floor.raw.loop_latency_us",
    "timing.floor.raw.hop.plant_to_estimator_us",
    "timing.floor.raw.hop.estimator_to_controller_us",
    "timing.floor.raw.hop.controller_to_plant_us",
];

/// Every metric that is not a histogram statistic.
pub const SCALARS: &[&str] = &[
    // run
    "run.sim_time_s",
    "run.wall_time_s",
    "run.rtf_achieved",
    "run.control_ticks",
    "run.restarts",
    "run.startup_s",
    "run.calibration_s",
    // timing ratios to the floor
    "timing.ratio.tick_lateness_p99",
    "timing.ratio.loop_latency_p50",
    "timing.ratio.loop_latency_p99",
    "timing.ratio.loop_latency_raw_p50",
    "timing.ratio.loop_latency_raw_p99",
    "timing.ratio.echo_raw_p50",
    // timing counters
    "timing.command_age_ticks.mean",
    "timing.command_age_ticks.max",
    "timing.deadline_misses",
    "timing.late_commands",
    "timing.watchdog_trips",
    "timing.watchdog_active_s",
    "timing.overruns",
    "timing.lost_samples.state",
    "timing.lost_samples.estimate",
    "timing.lost_samples.command",
    // timing faults (replayed by the bench)
    "timing.faults.state.delayed",
    "timing.faults.state.dropped",
    "timing.faults.state.repeated",
    "timing.faults.state.reordered",
    "timing.faults.estimate.delayed",
    "timing.faults.estimate.dropped",
    "timing.faults.estimate.repeated",
    "timing.faults.estimate.reordered",
    "timing.faults.command.delayed",
    "timing.faults.command.dropped",
    "timing.faults.command.repeated",
    "timing.faults.command.reordered",
    "timing.faults.slow_compute.estimator",
    "timing.faults.slow_compute.controller",
    "timing.faults.cpu_hog_s",
    // commands
    "commands.received",
    "commands.rejected",
    "commands.clamped_values",
    // records
    "record.messages",
    "record.dropped",
    // stability (from the plant's true state)
    "stability.adjacent_dev_max_deg",
    "stability.coplanarity_max_m",
    "stability.ru_plane_tilt_deg",
    "stability.ru_plane_tilt_max_deg",
    "stability.coning_mean_deg",
    "stability.coning_min_deg",
    "stability.coning_max_deg",
    "stability.tension_main_min_n",
    "stability.tension_main_max_n",
    "stability.tension_aux_min_n",
    "stability.slack_events",
    "stability.slack_elements_max",
    "stability.spin_rate_rad_s",
    "stability.spin_rate_dev_max_rad_s",
    "stability.orbit_radius_dev_max_m",
    "stability.energy_drift_rel",
    "stability.momentum_drift_rel",
    // control (true attitude against the setpoint in force)
    "control.sail_angle_deg",
    "control.clock_angle_deg",
    "control.sail_angle_change_deg",
    "control.sail_angle_rate_deg_per_day",
    "control.sail_angle_error_deg",
    "control.sail_angle_error_max_deg",
    "control.sail_angle_error_rms_deg",
    "control.clock_angle_error_deg",
    "control.clock_angle_error_max_deg",
    "control.spin_rate_error_rad_s",
    "control.spin_rate_error_max_rad_s",
    "control.settling_time_s",
    "control.spin_rate_settling_time_s",
    "control.overshoot_deg",
    "control.ru_force_n",
    "control.effort_thrust_ns",
    "control.voltage_peak_kv",
    "control.time_at_limit_s",
    "control.voltage_saturation_time_s",
    // rigid hub (model = "rigid-hub" only)
    "hub.spin_rate_rad_s",
    "hub.spin_rate_error_rad_s",
    "hub.transverse_rate_max_rad_s",
    "hub.nutation_deg",
    "hub.nutation_max_deg",
    "hub.libration_max_deg",
    "hub.torque_effort_nms",
    "hub.torque_nm",
    "hub.disturbance_torque_max_nm",
    // tether deployment (a sail with a [deployment] profile only)
    "deployment.length_m",
    "deployment.elements",
    "deployment.end_time_s",
    "deployment.wrap_angle_max_deg",
    "deployment.spin_difference_max_rad_s",
    // tracking of a designed transfer (scenario key `trajectory` only)
    "trajectory.distance_error_km",
    "trajectory.distance_error_max_km",
    "trajectory.radius_error_au",
    "trajectory.radius_error_max_au",
    "trajectory.arrival_radius_error_au",
    "trajectory.sail_angle_error_max_deg",
    "trajectory.sail_angle_error_rms_deg",
    "trajectory.clock_angle_error_max_deg",
    "trajectory.axis_error_max_deg",
    "trajectory.voltage_saturation_time_s",
    // estimator quality (estimate against the plant's truth)
    "estimator.axis_error_max_deg",
    "estimator.sail_angle_error_max_deg",
    "estimator.spin_rate_error_max_rad_s",
    "estimator.valid_fraction",
    "estimator.flagged_ticks",
    "estimator.fallback.other_triple",
    "estimator.fallback.plane_fit",
    "estimator.fallback.hold",
];

/// Every documented key, histogram statistics expanded.
pub fn all_keys() -> Vec<String> {
    let mut keys: Vec<String> = RUN_HIST_GROUPS
        .iter()
        .chain(FLOOR_HIST_GROUPS)
        .flat_map(|g| HIST_STATS.iter().map(move |s| format!("{g}.{s}")))
        .collect();
    keys.extend(SCALARS.iter().map(|s| s.to_string()));
    keys
}

/// Whether `key` is a documented metric (what an assertion's `metric` may name).
pub fn is_documented(key: &str) -> bool {
    if SCALARS.contains(&key) {
        return true;
    }
    match key.rsplit_once('.') {
        Some((group, stat)) => {
            HIST_STATS.contains(&stat)
                && (RUN_HIST_GROUPS.contains(&group) || FLOOR_HIST_GROUPS.contains(&group))
        }
        None => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_unique_and_recognised() {
        let keys = all_keys();
        let unique: std::collections::BTreeSet<_> = keys.iter().collect();
        assert_eq!(unique.len(), keys.len());
        assert!(keys.iter().all(|k| is_documented(k)));
        assert!(is_documented("timing.loop_latency_us.p99"));
        assert!(is_documented("timing.floor.loop_latency_us.p99"));
        assert!(!is_documented("timing.loop_latency_us.p98"));
        assert!(!is_documented("control.sail_angle_err"));
    }
}
