//! `esail-bench margin` against an answer known without the bench: the delay margin of the
//! spin-rate loop (as `actuation-delay-ticks` and as a `delay` timing fault on each stream) on the reduced-order disc (configs/sails/reduced-spin-margin.toml), whose
//! error obeys e[k+1] = e[k] − g e[k−D] with g = h N L k_t / I_z, asymptotically stable exactly
//! when 0 < g < 2 cos(Dπ/(2D+1)) (Levin & May 1976); and its refusals of bad input.

mod support;

use esail_plant::SailConfig;
use esail_plant::reduced::ReducedPlantConfig;
use serde_json::Value;
use std::path::Path;
use support::{ensure_process_binaries, repo, run_bench, text};

const SCENARIO: &str = "configs/scenarios/margin-spin-rate-reduced.toml";

/// The largest delay D (control ticks) at which e[k+1] = e[k] − g e[k−D] is stable.
fn levin_may_margin(g: f64) -> u64 {
    assert!(
        g > 0.0 && g < 2.0,
        "g = {g}: the loop is unstable without delay"
    );
    (0..10_000u64)
        .take_while(|&d| {
            let d = d as f64;
            g < 2.0 * (d * std::f64::consts::PI / (2.0 * d + 1.0)).cos()
        })
        .last()
        .expect("stable at D = 0")
}

/// The spectral radius of the recursion with delay `d` (its companion matrix), an independent
/// check of the closed form.
fn spectral_radius(g: f64, d: usize) -> f64 {
    // x[k] = (e[k], e[k−1], ..., e[k−d]); e[k+1] = e[k] − g e[k−d].
    let n = d + 1;
    let mut m = nalgebra::DMatrix::<f64>::zeros(n, n);
    m[(0, 0)] += 1.0;
    m[(0, d)] -= g;
    for i in 1..n {
        m[(i, i - 1)] = 1.0;
    }
    m.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// g of the shipped scenario, from its sail and law configuration.
fn loop_gain() -> f64 {
    let scenario: toml::Table =
        toml::from_str(&std::fs::read_to_string(repo().join(SCENARIO)).unwrap()).unwrap();
    let sail_file = repo()
        .join("configs/scenarios")
        .join(scenario["sail"].as_str().unwrap());
    let sail = SailConfig::from_toml_file(&sail_file).unwrap();
    let (reduced, _) = ReducedPlantConfig::from_sail(&sail);
    let k_t = scenario["controller"]["law-config"]["spin-rate"]["k-t"]
        .as_float()
        .unwrap();
    let h = 1.0 / scenario["control-hz"].as_integer().unwrap() as f64;
    let n = sail.mesh.main_tethers as f64;
    let l = sail.main_tether.length_m;
    // I_z = 2J, J = (L²/2)(m_ru + m_aux + ρL/3)·N (physics.md §5).
    let m = &reduced.model;
    let j = 0.5
        * l
        * l
        * (m.remote_unit_mass_kg + m.aux_tether_mass_kg + m.tether_density_kg_m * l / 3.0)
        * n;
    let i_z = m.axial_inertia_kg_m2();
    assert!(
        (i_z - 2.0 * j).abs() <= 1e-9 * i_z,
        "I_z {i_z} vs 2J {}",
        2.0 * j
    );
    h * n * l * k_t / i_z
}

fn margin_json(out: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("margin.json")).unwrap()).unwrap()
}

#[test]
fn the_delay_margin_found_is_the_analytic_one_and_holds_at_0_9_and_fails_at_1_1() {
    ensure_process_binaries();
    let g = loop_gain();
    let analytic = levin_may_margin(g);
    // The closed form agrees with the eigenvalues on both sides of the edge.
    assert!(spectral_radius(g, analytic as usize) < 1.0);
    assert!(spectral_radius(g, analytic as usize + 1) > 1.0);
    assert!(
        (5..=40).contains(&analytic),
        "g = {g}: the scenario is meant to have an edge well inside the search, at {analytic}"
    );

    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("margin");
    let run = run_bench(&[
        "margin",
        SCENARIO,
        "--key",
        "actuation-delay-ticks",
        "--max",
        "40",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", text(&run));
    let m = margin_json(&out);
    let found = m["margin"].as_f64().unwrap();
    let tolerance = (0.05 * analytic as f64).max(1.0);
    assert!(
        (found - analytic as f64).abs() <= tolerance,
        "margin {found} ticks, analytic {analytic} (g = {g})\n{}",
        text(&run)
    );
    assert_eq!(m["end"]["end"], "margin");
    // The edge's runs are kept with their reports, the others removed.
    for edge in ["last_pass", "first_fail"] {
        let dir = m[edge]["runs"][0]["dir"].as_str().unwrap();
        assert!(
            Path::new(dir).join("report.json").is_file(),
            "{edge}: {dir}"
        );
    }
    let kept = m["runs"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| !r["dir"].is_null())
        .count();
    assert_eq!(kept, 2, "{m:#}");
    assert!(
        out.join("plots/assert_0_.control.spin_rate_error_max_rad_s.svg")
            .is_file()
    );

    // A check the search cannot be tuned to: the scenario itself at 0.9 and 1.1 times the margin.
    let below = (0.9 * found).floor() as u64;
    let above = (1.1 * found).ceil() as u64;
    let sweep_out = tmp.path().join("sweep");
    let sweep = run_bench(&[
        "sweep",
        SCENARIO,
        "--set",
        &format!("actuation-delay-ticks={below},{above}"),
        "--out",
        sweep_out.to_str().unwrap(),
    ]);
    assert_eq!(
        sweep.status.code(),
        Some(1),
        "one point fails\n{}",
        text(&sweep)
    );
    let table: Value =
        serde_json::from_str(&std::fs::read_to_string(sweep_out.join("sweep.json")).unwrap())
            .unwrap();
    let status: Vec<&str> = table["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["status"].as_str().unwrap())
        .collect();
    assert_eq!(
        status,
        ["pass", "fail"],
        "at {below} and {above} ticks: {table:#}"
    );
}

#[test]
fn bad_arguments_are_refused_with_exit_2_and_a_scenario_failing_without_the_fault_with_1() {
    ensure_process_binaries();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("m");
    let o = out.to_str().unwrap();
    for (args, says) in [
        (
            vec!["--key", "actuation-delay-tick", "--max", "4"],
            "actuation-delay-tick",
        ),
        (vec!["--key", "actuation-delay-ticks"], "needs --max"),
        (
            vec![
                "--key",
                "actuation-delay-ticks",
                "--max",
                "4",
                "--resolution",
                "0",
            ],
            "--resolution",
        ),
        (
            vec!["--fault", "latency"],
            "unknown fault \"latency\": expected one of command-delay",
        ),
        (
            vec!["--fault", "drop", "--pass-fraction", "1.5"],
            "--pass-fraction",
        ),
    ] {
        let mut all = vec!["margin", SCENARIO, "--out", o];
        all.extend(args.iter());
        let run = run_bench(&all);
        assert_eq!(run.status.code(), Some(2), "{args:?}\n{}", text(&run));
        assert!(
            String::from_utf8_lossy(&run.stderr).contains(says),
            "{args:?} should say {says:?}\n{}",
            text(&run)
        );
    }
    // A bound the undisturbed loop already breaks: no margin, exit 1, the baseline kept.
    let strict = tmp.path().join("strict.toml");
    let base = std::fs::read_to_string(repo().join(SCENARIO)).unwrap();
    std::fs::write(
        &strict,
        base.replace(
            "sail = \"../sails/",
            &format!("sail = \"{}/configs/sails/", repo().display()),
        )
        .replace("max = 1e-5", "max = 1e-30"),
    )
    .unwrap();
    let run = run_bench(&[
        "margin",
        strict.to_str().unwrap(),
        "--key",
        "actuation-delay-ticks",
        "--max",
        "4",
        "--out",
        o,
    ]);
    assert_eq!(run.status.code(), Some(1), "{}", text(&run));
    assert!(
        String::from_utf8_lossy(&run.stdout).contains("no margin"),
        "{}",
        text(&run)
    );
    let m = margin_json(&out);
    assert_eq!(m["end"]["end"], "fails-without-fault");
    assert!(m["margin"].is_null());
    assert_eq!(
        m["runs"].as_array().unwrap().len(),
        1,
        "only the baseline ran"
    );
}
