//! physics.md 3.3 items 3-4: coning of the sail without auxiliary tethers under the `pic` K₂
//! force at zero sail angle. Started at 0 the coning angle swings between about 0 and twice
//! its mean, the mean is 0.35 ± 0.02° (4.16 gives 0.360° for a fixed hub; the free hub
//! lowers it to about 0.347°) and the coning period is within 2 % of the spin period;
//! started at β₀ = 0.35° it stays within ±0.03° of its mean.

use esail_plant::SailConfig;
use esail_plant::validation::{self, bounds};

#[test]
fn started_at_zero_the_coning_angle_swings_about_its_mean_at_the_spin_period() {
    // Two hours: more than four coning periods.
    let run = validation::coning_run(&SailConfig::default(), 0.0, 7200.0, 1.0, |_| {}).unwrap();
    println!("{run:#?}");
    let (mean, tol) = bounds::CONING_MEAN_DEG;
    assert!((run.mean_deg - mean).abs() <= tol, "{run:?}");
    let swing = bounds::CONING_SWING_REL * 2.0 * run.mean_deg;
    assert!(run.min_deg.abs() <= swing, "{run:?}");
    assert!((run.max_deg - 2.0 * run.mean_deg).abs() <= swing, "{run:?}");
    let period_rel = (run.period_s / run.spin_period_s - 1.0).abs();
    assert!(period_rel <= bounds::CONING_PERIOD_REL, "{run:?}");
}

#[test]
fn started_near_the_equilibrium_cone_the_coning_angle_stays_put() {
    let run = validation::coning_run(&SailConfig::default(), 0.35, 3600.0, 1.0, |_| {}).unwrap();
    println!("{run:#?}");
    assert!(
        run.max_deg - run.mean_deg <= bounds::CONING_STEADY_DEG,
        "{run:?}"
    );
    assert!(
        run.mean_deg - run.min_deg <= bounds::CONING_STEADY_DEG,
        "{run:?}"
    );
}
