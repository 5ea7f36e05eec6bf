//! Tether deployment (docs/deployment.md, issue 13): conservation of mass and angular
//! momentum while reeling out, the spin rate Ω(t) = H / I(t), the element split, the
//! allocation-free step and the config's refusals.

use esail_plant::{ActuatorInput, Plant, SailConfig};
use glam::DVec3;

#[path = "support/counting_alloc.rs"]
mod counting_alloc;

/// A deploying rigid-hub sail: `extra` TOML lines after the common ones.
fn deploying(extra: &str) -> SailConfig {
    let text = format!("model = \"rigid-hub\"\n[propulsion]\nmodel = \"none\"\n{extra}");
    SailConfig::from_toml_str(&text, "deployment-test.toml").unwrap()
}

/// Six 1 km tethers of 4 elements (250 m; a split past 375 m), no auxiliary tethers, from
/// 300 m at 5 cm/s (slow against the tips' speed ΩL, so that the Coriolis lag stays small):
/// deployed after 14,000 s. dt = 0.05 s is well inside the RK4 limit of the shortest root
/// element (125 m) of these light tethers.
const SHORT: &str = "[mesh]\nmain-tethers = 6\nelements-per-main-tether = 4\naux-tethers = false\n\
    [main-tether]\nlength-m = 1000\n[integrator]\ndt-s = 0.05\n\
    [deployment]\nprofile = \"constant-speed\"\nstart-length-m = 300\nreel-speed-m-s = 0.05\n";

/// Total angular momentum (hub rotation included) about the centre of mass, N·m·s.
fn total_h(plant: &mut Plant) -> DVec3 {
    plant.hub_diagnostics().unwrap().angular_momentum_total_nms
}

fn total_mass_kg(plant: &Plant) -> f64 {
    plant.model().unwrap().total_mass_kg
}

/// I(t) about the spin axis from the deployed geometry: the hub with its reels, the remote
/// units at R_s + L, each tether ρ((R_s + L)³ − R_s³)/3.
fn inertia_kg_m2(cfg: &SailConfig, plant: &Plant, length_m: f64) -> f64 {
    let hub = plant.hub_body().unwrap().inertia_kg_m2.z;
    let (r_s, rho) = (
        cfg.hub.attachment_radius_m,
        cfg.main_tether.linear_density_kg_m,
    );
    let r = r_s + length_m;
    let per_tether = cfg.masses.remote_unit_kg * r * r + rho * (r.powi(3) - r_s.powi(3)) / 3.0;
    hub + cfg.mesh.main_tethers as f64 * per_tether
}

#[test]
fn uncontrolled_deployment_conserves_mass_and_angular_momentum_and_follows_h_over_i() {
    let cfg = deploying(SHORT);
    let mut plant = Plant::new(&cfg).unwrap();
    let input = ActuatorInput::safe(&cfg);
    let (h0, m0) = (total_h(&mut plant), total_mass_kg(&plant));
    let dep = plant.deployment().unwrap();
    assert_eq!((dep.length_m(), dep.elements(0)), (300.0, 1));
    let (mut max_h, mut max_m, mut max_omega) = (0.0f64, 0.0f64, 0.0f64);
    let mut elements_seen = vec![];
    let steps = 290_000; // 14,500 s: 14,000 s deploying, 500 s at full length
    for step in 1..=steps {
        plant.step(&input).unwrap();
        if step % 2000 != 0 {
            continue;
        }
        let h = total_h(&mut plant);
        max_h = max_h.max((h - h0).length() / h0.length());
        max_m = max_m.max((total_mass_kg(&plant) - m0).abs() / m0);
        let length = plant.deployment().unwrap().length_m();
        let predicted = h.length() / inertia_kg_m2(&cfg, &plant, length);
        let omega = plant.sail_spin_rate_rad_s();
        // After the start's transient, until the reel's stop makes the units bounce.
        if (500.0..=14_000.0).contains(&plant.time_s()) {
            max_omega = max_omega.max((omega - predicted).abs() / predicted);
        }
        let e = plant.deployment().unwrap().elements(0);
        if elements_seen.last() != Some(&e) {
            elements_seen.push(e);
        }
    }
    let dep = plant.deployment().unwrap();
    let omega_end = plant.sail_spin_rate_rad_s();
    println!(
        "H drift {max_h:.2e}, mass drift {max_m:.2e}, max |Ω − H/I|/(H/I) {max_omega:.2e}, \
         elements {elements_seen:?}, Ω 0.004 → {omega_end:.4e} rad/s, wrap {:.3} rad",
        dep.wrap_angle_rad()
    );
    assert_eq!(dep.length_m(), 1000.0);
    assert_eq!(elements_seen, vec![1, 2, 3, 4]);
    assert!(max_h < 1e-8, "angular momentum drift {max_h:e}");
    assert!(max_m < 1e-12, "mass drift {max_m:e}");
    assert!(max_omega < 0.01, "Ω(t) against H/I(t): {max_omega:e}");
    // The spin fell with the inertia (no torque): by about (301/1001)² at the units.
    assert!(
        (omega_end / 0.004 - 0.0904).abs() < 0.005,
        "Ω at the end {omega_end:e} rad/s"
    );
}

#[test]
fn deployment_with_the_auxiliary_ring_conserves_mass_and_angular_momentum() {
    let cfg = deploying(&SHORT.replace("aux-tethers = false", "aux-tethers = true"));
    let mut plant = Plant::new(&cfg).unwrap();
    let input = ActuatorInput::safe(&cfg);
    let (h0, m0) = (total_h(&mut plant), total_mass_kg(&plant));
    let (mut max_h, mut max_m) = (0.0f64, 0.0f64);
    for _ in 0..20 {
        for _ in 0..500 {
            plant.step(&input).unwrap();
        }
        max_h = max_h.max((total_h(&mut plant) - h0).length() / h0.length());
        max_m = max_m.max((total_mass_kg(&plant) - m0).abs() / m0);
    }
    let dep = plant.deployment().unwrap();
    let aux = dep.aux_length_m();
    let chord = 2.0 * (1.0 + dep.length_m()) * (std::f64::consts::PI / 6.0).sin();
    println!(
        "aux ring: H drift {max_h:.2e}, mass drift {max_m:.2e}, aux {aux:.3} m / chord {chord:.3} m"
    );
    assert!(
        (aux - chord).abs() < 1e-9 * chord,
        "the aux length follows the chord"
    );
    assert!(max_h < 1e-8, "angular momentum drift {max_h:e}");
    assert!(max_m < 1e-12, "mass drift {max_m:e}");
}

#[test]
fn a_split_conserves_momentum_and_energy_and_keeps_the_state_continuous() {
    let cfg = deploying(SHORT);
    let mut plant = Plant::new(&cfg).unwrap();
    let input = ActuatorInput::safe(&cfg);
    for _ in 0..20_000 {
        plant.step(&input).unwrap(); // 1000 s: 350 m, one element still
    }
    assert_eq!(plant.deployment().unwrap().elements(2), 1);
    let n = plant.n_nodes();
    let state = |plant: &Plant| {
        let (mut x, mut v) = (vec![DVec3::ZERO; n], vec![DVec3::ZERO; n]);
        plant.positions_rel_hub_m(&mut x);
        plant.velocities_rel_hub_m_s(&mut v);
        (x, v)
    };
    let hub_energy = |plant: &Plant| {
        let w = plant.hub_angular_velocity_rad_s().unwrap();
        0.5 * w.dot(plant.hub_body().unwrap().inertia_kg_m2 * w)
    };
    let before = plant.hub_diagnostics().unwrap();
    let before_spin = plant.hub_angular_velocity_rad_s().unwrap().z;
    let hub_before = hub_energy(&plant);
    let (x0, v0) = state(&plant);
    let remote_before = plant.diagnostics();
    plant.split_root_element(2).unwrap();
    assert_eq!(plant.deployment().unwrap().elements(2), 2);
    let after = plant.hub_diagnostics().unwrap();
    let after_spin = plant.hub_angular_velocity_rad_s().unwrap().z;
    let hub_after = hub_energy(&plant);
    let (x1, v1) = state(&plant);
    let remote_after = plant.diagnostics();
    let dh = (after.angular_momentum_total_nms - before.angular_momentum_total_nms).length()
        / before.angular_momentum_total_nms.length();
    let de = (after.energy_internal_j - before.energy_internal_j).abs() / before.energy_internal_j;
    let tether_change =
        ((after.energy_internal_j - hub_after) - (before.energy_internal_j - hub_before)).abs()
            / before.energy_internal_j;
    let hub_spin_change = (after_spin - before_spin).abs() / before_spin;
    println!(
        "split: ΔH/H {dh:.2e}, ΔE/E {de:.2e} (tethers and units: {tether_change:.2e}), \
         hub spin {hub_spin_change:.2e}"
    );
    assert!(dh < 1e-13, "angular momentum changed by {dh:e}");
    // The tether takes back the angular momentum the root-end approximation moves
    // ((1 − s) R_s × the new node's momentum, docs/deployment.md), which costs ω·ΔH of
    // energy: about 2 ΔH/H E. The hub's spin is left alone.
    assert!(de < 1e-6, "energy changed by {de:e}");
    assert!(
        tether_change < 1e-6,
        "tether energy changed by {tether_change:e}"
    );
    assert!(
        hub_spin_change < 1e-12,
        "hub spin changed by {hub_spin_change:e}"
    );
    // Every deployed node (outside the hub's 1 m rim) stays where it was, its velocity
    // changed only by that correction; one node leaves the reel, onto the root element's
    // line 100 m from the exit point.
    let mut appeared = vec![];
    let mut dv_max = 0.0f64;
    for i in 1..n {
        if x0[i].length() > 2.0 {
            assert_eq!(x1[i], x0[i], "node {i} moved");
            dv_max = dv_max.max((v1[i] - v0[i]).length() / v0[i].length());
        } else if x1[i].length() > 2.0 {
            appeared.push(i);
        }
    }
    assert!(
        dv_max < 1e-3,
        "a deployed node's velocity changed by {dv_max:e}"
    );
    assert_eq!(appeared.len(), 1, "one node leaves the reel: {appeared:?}");
    let ru = plant.model().unwrap().mesh.remote_unit(2);
    let (new, exit) = (
        x1[appeared[0]],
        x1[ru] - (x1[ru] - x1[appeared[0]]) * (350.0 / 250.0),
    );
    assert!(
        ((new - exit).length() - 100.0).abs() < 0.01,
        "{} m from the exit",
        (new - exit).length()
    );
    let (t0, t1) = (
        &remote_before.tension_main_root_n,
        &remote_after.tension_main_root_n,
    );
    for t in 0..6 {
        // The split tether's new root is evaluated from the new node: round-off.
        assert!(
            (t1[t] - t0[t]).abs() <= 1e-9 * t0[t],
            "root tension {t}: {} → {} N",
            t0[t],
            t1[t]
        );
    }
    // Further splits are refused once the root is not longer than a target element.
    assert!(plant.split_root_element(2).is_err());
}

#[test]
fn a_deploying_step_allocates_nothing_through_a_split() {
    let cfg = deploying(SHORT);
    let mut plant = Plant::new(&cfg).unwrap();
    let input = ActuatorInput::safe(&cfg);
    let mut state = Box::new(esail_bus::PlantState::zeroed());
    plant.step(&input).unwrap();
    for _ in 0..29_900 {
        plant.step(&input).unwrap(); // 1495 s: 374.75 m, just before the first split
    }
    assert_eq!(plant.deployment().unwrap().elements(0), 1);
    let allocated = counting_alloc::allocations_in(|| {
        for _ in 0..200 {
            plant.step(&input).unwrap();
            plant.write_state(&mut state);
        }
    });
    assert_eq!(
        plant.deployment().unwrap().elements(0),
        2,
        "the window holds a split"
    );
    assert_eq!(allocated, 0, "allocations in the deploying step");
}

#[test]
fn deployment_needs_a_rigid_hub_and_a_valid_profile() {
    let err = |text: &str| {
        SailConfig::from_toml_str(text, "bad.toml")
            .unwrap_err()
            .to_string()
    };
    let lumped = err("[deployment]\nprofile = \"constant-speed\"\n");
    assert!(
        lumped.contains("deployment.profile") && lumped.contains("rigid-hub"),
        "{lumped}"
    );
    let reduced = err("model = \"reduced\"\n[deployment]\nprofile = \"constant-speed\"\n");
    assert!(reduced.contains("deployment.profile"), "{reduced}");
    let long_start = err(
        "model = \"rigid-hub\"\n[deployment]\nprofile = \"constant-speed\"\nstart-length-m = 5000\n",
    );
    assert!(
        long_start.contains("deployment.start-length-m") && long_start.contains("3000"),
        "{long_start}"
    );
    let reel_in = err(
        "model = \"rigid-hub\"\n[deployment]\nprofile = \"schedule\"\nschedule = [[0, 500], [10, 400]]\n",
    );
    assert!(
        reel_in.contains("deployment.schedule") && reel_in.contains("non-decreasing"),
        "{reel_in}"
    );
    let speed = err(
        "model = \"rigid-hub\"\n[deployment]\nprofile = \"constant-speed\"\nreel-speed-m-s = 0\n",
    );
    assert!(speed.contains("deployment.reel-speed-m-s"), "{speed}");
    let split = err(
        "model = \"rigid-hub\"\n[deployment]\nprofile = \"constant-speed\"\nsplit-factor = 1\n",
    );
    assert!(split.contains("deployment.split-factor"), "{split}");
    let unknown = err("model = \"rigid-hub\"\n[deployment]\nprofile = \"reel-in\"\n");
    assert!(unknown.contains("deployment.profile"), "{unknown}");
}

#[test]
fn a_schedule_is_followed_piecewise_linearly() {
    let cfg = deploying(&SHORT.replace(
        "profile = \"constant-speed\"\nstart-length-m = 300\nreel-speed-m-s = 0.05\n",
        "profile = \"schedule\"\nschedule = [[0, 300], [10, 310], [20, 310], [30, 330]]\n",
    ));
    let mut plant = Plant::new(&cfg).unwrap();
    let input = ActuatorInput::safe(&cfg);
    let mut lengths = vec![];
    for _ in 0..4 {
        for _ in 0..100 {
            plant.step(&input).unwrap();
        }
        lengths.push(plant.deployment().unwrap().length_m());
    }
    let want = [305.0, 310.0, 310.0, 310.0];
    for (got, want) in lengths.iter().zip(want) {
        assert!((got - want).abs() < 1e-9, "{lengths:?}");
    }
}

/// A 6 × 1 km sail of 2 elements (500 m) for the end-of-deployment check: tethers ten times
/// the default's density
/// (so that the inner nodes are not stiff against the Kelvin–Voigt damping at dt = 0.05 s)
/// with material damping 0.2 s (the equilibrium does not depend on it; it lets the radial
/// bounce of the reel's stop die out: about 50 s e-folding), spinning at `spin` rad/s.
fn end_check_sail(spin_rad_s: f64, deployment: &str) -> SailConfig {
    deploying(&format!(
        "[mesh]\nmain-tethers = 6\nelements-per-main-tether = 2\naux-tethers = false\n\
         [main-tether]\nlength-m = 1000\nlinear-density-kg-m = 1e-4\nkelvin-voigt-s = 0.2\n\
         [initial]\nspin-rate-rad-s = {spin_rad_s}\n[integrator]\ndt-s = 0.05\n{deployment}"
    ))
}

/// Root tensions (N), remote-unit distances from the hub (m) and strain energy (J).
fn tensions_radii_strain(plant: &mut Plant) -> (Vec<f64>, Vec<f64>, f64) {
    let d = plant.diagnostics();
    let n = plant.n_nodes();
    let mut x = vec![DVec3::ZERO; n];
    plant.positions_rel_hub_m(&mut x);
    let mesh = &plant.model().unwrap().mesh;
    let radii = (0..6).map(|t| x[mesh.remote_unit(t)].length()).collect();
    (d.tension_main_root_n, radii, d.strain_energy_j)
}

#[test]
fn a_deployment_ends_in_the_equilibrium_of_the_deployed_sail_at_its_spin_rate() {
    // 700 m → 1 km at 0.1 m/s from 0.02 rad/s (3000 s, a split at 750 m; the Coriolis lag
    // 2 L̇ / (Ω L) stays below 1.2°), then SETTLE_S without reeling, then the state averaged over AVERAGE_S (the
    // longest undamped in-plane swings average out).
    const SETTLE_S: f64 = 1500.0;
    const AVERAGE_S: f64 = 500.0;
    let cfg = end_check_sail(
        0.02,
        "[deployment]\nprofile = \"constant-speed\"\nstart-length-m = 700\nreel-speed-m-s = 0.1\n",
    );
    let mut plant = Plant::new(&cfg).unwrap();
    let input = ActuatorInput::safe(&cfg);
    let end_s = plant.deployment().unwrap().end_time_s();
    assert!((end_s - 3000.0).abs() < 1e-9, "deployed at {end_s} s");
    while plant.time_s() < end_s + SETTLE_S - 1e-9 {
        plant.step(&input).unwrap();
    }
    let (mut tension, mut radius, mut strain, mut spin, mut samples) =
        (vec![0.0; 6], vec![0.0; 6], 0.0, 0.0, 0.0);
    while plant.time_s() < end_s + SETTLE_S + AVERAGE_S - 1e-9 {
        for _ in 0..20 {
            plant.step(&input).unwrap();
        }
        let (t, r, e) = tensions_radii_strain(&mut plant);
        for i in 0..6 {
            tension[i] += t[i];
            radius[i] += r[i];
        }
        strain += e;
        spin += plant.sail_spin_rate_rad_s();
        samples += 1.0;
    }
    let mean = |v: &mut Vec<f64>| v.iter_mut().for_each(|x| *x /= samples);
    mean(&mut tension);
    mean(&mut radius);
    let (strain, spin) = (strain / samples, spin / samples);
    assert_eq!(plant.deployment().unwrap().elements(0), 2);
    // The fixed-length sail of the full length in its relative equilibrium at that spin.
    let mut eq = Plant::new(&end_check_sail(spin, "")).unwrap();
    let (eq_tension, eq_radius, eq_strain) = tensions_radii_strain(&mut eq);
    let nominal_m = cfg.hub.attachment_radius_m + 1000.0;
    let (mut dt_max, mut dr_max) = (0.0f64, 0.0f64);
    for i in 0..6 {
        dt_max = dt_max.max((tension[i] - eq_tension[i]).abs() / eq_tension[i]);
        // The shape: the remote unit's stretch beyond the unstretched geometry.
        dr_max = dr_max.max((radius[i] - eq_radius[i]).abs() / (eq_radius[i] - nominal_m));
    }
    let de = (strain - eq_strain).abs() / eq_strain;
    println!(
        "end of deployment at Ω {spin:.5e} rad/s: root tension {:.5} N (equilibrium {:.5} N, \
         max diff {dt_max:.2e}), unit stretch {:.4} m (equilibrium {:.4} m, max diff {dr_max:.2e}), \
         strain energy diff {de:.2e}",
        tension[0],
        eq_tension[0],
        radius[0] - nominal_m,
        eq_radius[0] - nominal_m
    );
    assert!(dt_max < 0.01, "root tensions differ by {dt_max:e}");
    assert!(dr_max < 0.01, "remote-unit stretch differs by {dr_max:e}");
    assert!(de < 0.01, "strain energy differs by {de:e}");
}
