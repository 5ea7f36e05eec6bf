//! Plots of a tether deployment run (docs/deployment.md): deployed lengths, spin rates of the
//! hub and the sail, the wrap angle, the control inputs and the deployed element count, from
//! the plant's `deploy_*` state fields (what the MCAP state record's `deployment` holds).
//! Drawn only for a plant that deploys and whose tethers changed length during the run.

use super::{History, HistoryPoint, PlotError, Series, line_plot};

/// What a deployment plot reads of one state.
#[derive(Debug, Clone, PartialEq)]
pub struct DeploymentPoint {
    /// Deployed length of each main tether, m.
    pub length_m: Vec<f64>,
    /// Deployed elements of all main tethers together.
    pub elements: u32,
    /// Wrap angle (hub against its tethers' roots), degrees.
    pub wrap_deg: f64,
    /// The sail's spin rate from the plant, rad/s.
    pub sail_spin_rad_s: f64,
    /// Applied hub torque magnitude, mN·m.
    pub hub_torque_mnm: f64,
    /// Mean applied remote-unit force magnitude, mN.
    pub mean_thrust_mn: f64,
}

impl DeploymentPoint {
    /// The point of a bus state; `None` unless the plant deploys (`deploying` = 1).
    pub fn of(s: &esail_bus::PlantState) -> Option<DeploymentPoint> {
        if s.deploying != 1 {
            return None;
        }
        let m = (s.n_main as usize).min(esail_bus::MAX_MAIN_TETHERS);
        let length = |p: &[f64; 3]| glam::DVec3::from_array(*p).length();
        Some(DeploymentPoint {
            length_m: s.deploy_main_length_m[..m].to_vec(),
            elements: s.deploy_main_elements[..m].iter().sum(),
            wrap_deg: s.deploy_wrap_angle_rad.to_degrees(),
            sail_spin_rad_s: s.deploy_sail_spin_rate_rad_s,
            hub_torque_mnm: glam::DVec3::from_array(s.hub_torque_applied_nm).length() * 1e3,
            mean_thrust_mn: s.ru_force_applied_n[..m].iter().map(length).sum::<f64>() * 1e3
                / m.max(1) as f64,
        })
    }
}

/// The deployment plots, or none when no tether changed length during the run.
pub fn render(history: &History) -> Result<Vec<(&'static str, String)>, PlotError> {
    let points: Vec<(&HistoryPoint, &DeploymentPoint)> = (history.points.iter())
        .filter_map(|p| p.deployment.as_ref().map(|d| (p, d)))
        .collect();
    let (Some(first), Some(last)) = (points.first(), points.last()) else {
        return Ok(Vec::new());
    };
    if first.1.elements == last.1.elements && (first.1.length_m[0] - last.1.length_m[0]).abs() < 1.0
    {
        return Ok(Vec::new());
    }
    let series = |f: &dyn Fn(&HistoryPoint, &DeploymentPoint) -> f64| -> Vec<(f64, f64)> {
        points.iter().map(|(p, d)| (p.t_s, f(p, d))).collect()
    };
    let t = "simulated time, s";
    let n = first.1.length_m.len();
    let lengths: Vec<Series> = (0..n)
        .map(|i| (format!("tether {}", i + 1), series(&|_, d| d.length_m[i])))
        .collect();
    let spins: Vec<Series> = vec![
        ("sail".into(), series(&|_, d| d.sail_spin_rad_s)),
        (
            "hub".into(),
            series(&|p, _| p.hub.map_or(f64::NAN, |h| h.0)),
        ),
        ("setpoint".into(), series(&|p, _| p.spin_setpoint_rad_s)),
    ];
    let inputs: Vec<Series> = vec![
        ("hub torque, mN·m".into(), series(&|_, d| d.hub_torque_mnm)),
        (
            "mean remote-unit force, mN".into(),
            series(&|_, d| d.mean_thrust_mn),
        ),
    ];
    Ok(vec![
        (
            "deployment_length.svg",
            line_plot(
                "deployment_length.svg",
                "Deployed length (exit point → remote unit)",
                t,
                "m",
                &lengths,
                false,
            )?,
        ),
        (
            "deployment_spin.svg",
            line_plot(
                "deployment_spin.svg",
                "Spin rate of the sail and of the hub",
                t,
                "rad/s",
                &spins,
                false,
            )?,
        ),
        (
            "deployment_wrap.svg",
            line_plot(
                "deployment_wrap.svg",
                "Wrap angle: hub against its tethers' roots",
                t,
                "degrees",
                &[("wrap".into(), series(&|_, d| d.wrap_deg))],
                false,
            )?,
        ),
        (
            "deployment_inputs.svg",
            line_plot(
                "deployment_inputs.svg",
                "Control inputs",
                t,
                "mN·m, mN",
                &inputs,
                false,
            )?,
        ),
        (
            "deployment_elements.svg",
            line_plot(
                "deployment_elements.svg",
                "Deployed elements (all main tethers; one more per split)",
                t,
                "elements",
                &[("elements".into(), series(&|_, d| f64::from(d.elements)))],
                false,
            )?,
        ),
    ])
}
