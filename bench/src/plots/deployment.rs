//! Plots of a tether deployment run (docs/deployment.md): deployed lengths, spin rates of the
//! hub and the sail, the hub–tether angle (wrap), the control inputs and the deployed node
//! count, from the bus state. Drawn only when the run's tethers changed length.

use super::{History, HistoryPoint, PlotError, Series, line_plot};

/// Hub rim: nodes within this distance of the hub centre are still on the reels, m.
const ON_THE_REEL_M: f64 = 2.0;

/// What a deployment plot reads of one state.
#[derive(Debug, Clone, PartialEq)]
pub struct DeploymentPoint {
    /// Distance hub centre → remote unit of each main tether, m.
    pub length_m: Vec<f64>,
    /// Nodes off the hub (deployed; remote units and auxiliary nodes included).
    pub deployed_nodes: usize,
    /// Mean in-plane libration of the main tethers (hub against tethers), degrees.
    pub wrap_deg: f64,
    /// Applied hub torque magnitude, mN·m.
    pub hub_torque_mnm: f64,
    /// Mean applied remote-unit force magnitude, mN.
    pub mean_thrust_mn: f64,
}

impl DeploymentPoint {
    /// The point of a bus state.
    pub fn of(s: &esail_bus::PlantState) -> DeploymentPoint {
        let (m, n) = (s.n_main as usize, s.n_nodes as usize);
        let length = |p: &[f64; 3]| glam::DVec3::from_array(*p).length();
        DeploymentPoint {
            length_m: s.ru_pos_rel_hub_m[..m].iter().map(length).collect(),
            deployed_nodes: (s.node_pos_rel_hub_m.iter().take(n).skip(1))
                .filter(|p| length(p) > ON_THE_REEL_M)
                .count(),
            wrap_deg: s.libration_rad[..m].iter().sum::<f64>().to_degrees() / m.max(1) as f64,
            hub_torque_mnm: glam::DVec3::from_array(s.hub_torque_applied_nm).length() * 1e3,
            mean_thrust_mn: s.ru_force_applied_n[..m].iter().map(length).sum::<f64>() * 1e3
                / m.max(1) as f64,
        }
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
    if first.1.deployed_nodes == last.1.deployed_nodes
        && (first.1.length_m[0] - last.1.length_m[0]).abs() < 1.0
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
        ("sail".into(), series(&|p, _| p.spin_rate_rad_s)),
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
                "Deployed length (hub → remote unit)",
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
                "Hub against tethers: mean in-plane libration",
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
            "deployment_nodes.svg",
            line_plot(
                "deployment_nodes.svg",
                "Deployed nodes (off the hub; one per main tether per split)",
                t,
                "nodes",
                &[("nodes".into(), series(&|_, d| d.deployed_nodes as f64))],
                false,
            )?,
        ),
    ])
}
