//! The analytic checks of physics.md 3.3 as runnable experiments, shared by the tests (short
//! durations) and `esail-plant validate` (24 h). Each returns measured values; the caller
//! compares them with the bounds of [`bounds`].

use crate::actuation::ActuatorInput;
use crate::config::{ForceModelKind, PicK, SailConfig};
use crate::math::DVec3;
use crate::plant::{Plant, PlantError};

/// Bounds of issue 2 / physics.md 3.3 for the checks below.
pub mod bounds {
    /// Adjacent angles stay within this of 360°/N, deg.
    pub const ADJACENT_DEG: f64 = 1e-6;
    /// Remote units stay coplanar within this, m.
    pub const COPLANARITY_M: f64 = 1e-6;
    /// Tensions constant within this, relative.
    pub const TENSION_REL: f64 = 1e-6;
    /// Spin rate constant within this, relative.
    pub const SPIN_RATE_REL: f64 = 1e-8;
    /// Hub orbit radius constant within this, m.
    pub const ORBIT_RADIUS_M: f64 = 1.0;
    /// Sail angle drift rate equals the orbital rate within this, relative.
    pub const SAIL_DRIFT_REL: f64 = 1e-3;
    /// Internal energy and angular momentum drift, relative.
    pub const INVARIANT_REL: f64 = 1e-6;
    /// Mean coning angle of the no-auxiliary sail started at 0: 0.35 ± 0.02°.
    pub const CONING_MEAN_DEG: (f64, f64) = (0.35, 0.02);
    /// Coning period within this of the spin period, relative.
    pub const CONING_PERIOD_REL: f64 = 0.02;
    /// Started at 0, the coning angle swings from about 0 to about twice its mean: both
    /// extremes within this fraction of twice the mean.
    pub const CONING_SWING_REL: f64 = 0.05;
    /// Started at β₀ = 0.35°, the coning angle stays within this of its mean, deg.
    pub const CONING_STEADY_DEG: f64 = 0.03;
    /// Check values of the force per unit length, relative.
    pub const FORCE_REL: f64 = 1e-4;
}

/// What the no-propulsion equilibrium run measured (largest deviations over the run).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EquilibriumRun {
    /// Simulated duration, s.
    pub duration_s: f64,
    /// Largest |adjacent angle − 360°/N|, deg.
    pub adjacent_dev_deg: f64,
    /// Largest |coplanarity distance|, m.
    pub coplanarity_m: f64,
    /// Largest relative change of any main root or auxiliary tension.
    pub tension_rel: f64,
    /// Largest relative change of the spin rate.
    pub spin_rate_rel: f64,
    /// Largest change of the hub orbit radius, m.
    pub orbit_radius_m: f64,
    /// Sail-angle change over the run divided by ω_orb·duration, minus 1.
    pub sail_drift_rel: f64,
    /// Largest relative change of the internal energy.
    pub energy_rel: f64,
    /// Largest change of the internal angular momentum over its magnitude.
    pub angular_momentum_rel: f64,
    /// Largest number of slack elements seen.
    pub slack_elements: u32,
}

/// No propulsion, equilibrium start at α = 0, `duration_s` of simulated time, sampled every
/// `sample_every_s`. `progress` is called with the simulated time after each sample.
pub fn equilibrium_run(
    base: &SailConfig,
    duration_s: f64,
    sample_every_s: f64,
    mut progress: impl FnMut(f64),
) -> Result<EquilibriumRun, PlantError> {
    let mut cfg = base.clone();
    cfg.propulsion.model = ForceModelKind::None;
    cfg.initial.sail_angle_deg = 0.0;
    cfg.initial.coning_deg = 0.0;
    let mut plant = Plant::new(&cfg)?;
    let input = ActuatorInput::safe(&cfg);
    let d0 = plant.diagnostics();
    let (e0, h0, r0, w0) = (
        d0.energy_internal_j,
        d0.angular_momentum_internal_nms,
        d0.orbit_radius_m,
        d0.spin_rate_rad_s,
    );
    let tension0: Vec<f64> = d0
        .tension_main_root_n
        .iter()
        .chain(&d0.tension_aux_n)
        .copied()
        .collect();
    let orbital_rate = plant.orbital_rate_rad_s();
    let mut run = EquilibriumRun {
        duration_s,
        ..Default::default()
    };
    let every = steps_for(sample_every_s, plant.dt_s());
    let total = steps_for(duration_s, plant.dt_s());
    for k in 1..=total {
        plant.step(&input)?;
        if !k.is_multiple_of(every) && k != total {
            continue;
        }
        let d = plant.diagnostics();
        let r = &mut run;
        r.adjacent_dev_deg = r.adjacent_dev_deg.max(d.adjacent_dev_max_deg);
        r.coplanarity_m = r.coplanarity_m.max(d.coplanarity_max_m);
        for (t, t0) in d
            .tension_main_root_n
            .iter()
            .chain(&d.tension_aux_n)
            .zip(&tension0)
        {
            r.tension_rel = r.tension_rel.max((t / t0 - 1.0).abs());
        }
        r.spin_rate_rel = r.spin_rate_rel.max((d.spin_rate_rad_s / w0 - 1.0).abs());
        r.orbit_radius_m = r.orbit_radius_m.max((d.orbit_radius_m - r0).abs());
        r.energy_rel = r.energy_rel.max((d.energy_internal_j / e0 - 1.0).abs());
        let dh = (d.angular_momentum_internal_nms - h0).length() / h0.length();
        r.angular_momentum_rel = r.angular_momentum_rel.max(dh);
        r.slack_elements = r.slack_elements.max(d.slack_elements);
        if k == total {
            let expected = orbital_rate * plant.time_s();
            r.sail_drift_rel = d.sail_angle_deg.to_radians() / expected - 1.0;
        }
        progress(plant.time_s());
    }
    Ok(run)
}

/// What a coning run measured (the mean over tethers of the coning angle, sampled).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ConingRun {
    /// Initial coning angle, deg.
    pub start_deg: f64,
    /// Mean coning angle, deg.
    pub mean_deg: f64,
    /// Smallest coning angle of any tether, deg.
    pub min_deg: f64,
    /// Largest coning angle of any tether, deg.
    pub max_deg: f64,
    /// Coning period from upward crossings of the mean, s (0 if fewer than 2 crossings).
    pub period_s: f64,
    /// Spin period 2π/Ω₀, s.
    pub spin_period_s: f64,
}

/// The sail of `base` without auxiliary tethers, `pic` K₂, α = 0, started at coning angle
/// `start_deg`, for `duration_s`; the coning angle is sampled every `sample_every_s`.
pub fn coning_run(
    base: &SailConfig,
    start_deg: f64,
    duration_s: f64,
    sample_every_s: f64,
    mut progress: impl FnMut(f64),
) -> Result<ConingRun, PlantError> {
    let mut cfg = base.clone();
    cfg.mesh.aux_tethers = false;
    cfg.propulsion.model = ForceModelKind::Pic;
    cfg.propulsion.pic_k = PicK::K2;
    cfg.initial.sail_angle_deg = 0.0;
    cfg.initial.coning_deg = start_deg;
    let mut plant = Plant::new(&cfg)?;
    let input = ActuatorInput::safe(&cfg);
    let every = steps_for(sample_every_s, plant.dt_s());
    let total = steps_for(duration_s, plant.dt_s());
    let mut samples: Vec<(f64, f64)> = Vec::with_capacity((total / every + 1) as usize);
    let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut ru = vec![DVec3::ZERO; plant.n_main()];
    let mut coning = vec![0.0; plant.n_main()];
    for k in 0..=total {
        if k > 0 {
            plant.step(&input)?;
        }
        if !k.is_multiple_of(every) {
            continue;
        }
        let axis = plant.spin_axis();
        plant.remote_units_rel_hub_m(&mut ru);
        esail_geometry::shape::coning_angles(&ru, axis, &mut coning);
        for c in &coning {
            min = min.min(c.to_degrees());
            max = max.max(c.to_degrees());
        }
        let mean = coning.iter().sum::<f64>() / coning.len() as f64;
        samples.push((plant.time_s(), mean.to_degrees()));
        if k > 0 && (k / every).is_multiple_of(1000) {
            progress(plant.time_s());
        }
    }
    progress(plant.time_s());
    // Mean over whole coning periods: a first mean gives the upward crossings, the mean
    // between the first and last crossing is the result (the crossings barely move).
    let mut mean_deg = samples.iter().map(|s| s.1).sum::<f64>() / samples.len() as f64;
    let mut crossings = upward_crossings(&samples, mean_deg);
    if crossings.len() >= 2 {
        let (t0, t1) = (crossings[0], crossings[crossings.len() - 1]);
        let inside: Vec<f64> = samples
            .iter()
            .filter(|s| s.0 >= t0 && s.0 < t1)
            .map(|s| s.1)
            .collect();
        mean_deg = inside.iter().sum::<f64>() / inside.len() as f64;
        crossings = upward_crossings(&samples, mean_deg);
    }
    let period_s = if crossings.len() >= 2 {
        (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64
    } else {
        0.0
    };
    Ok(ConingRun {
        start_deg,
        mean_deg,
        min_deg: min,
        max_deg: max,
        period_s,
        spin_period_s: 2.0 * std::f64::consts::PI / cfg.initial.spin_rate_rad_s,
    })
}

fn steps_for(seconds: f64, dt_s: f64) -> u64 {
    ((seconds / dt_s).round() as u64).max(1)
}

/// Times at which a sampled signal crosses `level` upwards (linear interpolation).
fn upward_crossings(samples: &[(f64, f64)], level: f64) -> Vec<f64> {
    samples
        .windows(2)
        .filter(|w| w[0].1 < level && w[1].1 >= level)
        .map(|w| {
            let ((t0, a), (t1, b)) = (w[0], w[1]);
            t0 + (level - a) / (b - a) * (t1 - t0)
        })
        .collect()
}

/// The force per unit length of physics.md 3.1 computed by the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceCheckValues {
    /// Debye length λ_De at 1 au, m (check value 9.531).
    pub debye_length_m: f64,
    /// `pic` K₂ at 1 au, u⊥ = 400 km/s, V = 20 kV, r_w = 3.69e-5 m, N/m (3.091e-7).
    pub pic_k2_n_m: f64,
    /// `simplified` with the same inputs, N/m (4.498e-7).
    pub simplified_n_m: f64,
}

/// Evaluate the check values of physics.md 3.1 with the default plasma.
pub fn force_check_values() -> ForceCheckValues {
    use crate::propulsion::ForceModel;
    let mut cfg = SailConfig::default().propulsion;
    cfg.pic_k = PicK::K2;
    cfg.model = ForceModelKind::Pic;
    let pic = ForceModel::new(&cfg, 3.69e-5);
    cfg.model = ForceModelKind::Simplified;
    let simplified = ForceModel::new(&cfg, 3.69e-5);
    let au = crate::math::AU_M;
    ForceCheckValues {
        debye_length_m: pic.plasma(au).debye_length_m,
        pic_k2_n_m: pic.force_per_length_at(au, 400e3, 20e3),
        simplified_n_m: simplified.force_per_length_at(au, 400e3, 20e3),
    }
}
