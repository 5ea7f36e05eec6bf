//! The estimator on synthetic rigid spinning sails at known attitudes.

mod support;

use esail_bus::EstimateMethod;
use esail_estimator::{ConfigError, Estimator, EstimatorConfig, Method};
use esail_geometry::frames::{self, orbital_frame, wrap_angle};
use glam::DVec3;
use std::f64::consts::PI;
use support::*;

#[test]
fn study_initial_attitude_is_recovered() {
    let e0 = frames::euler_from_sail_clock(30f64.to_radians(), 90f64.to_radians());
    let sail = Sail {
        lon: 0.0,
        euler: e0,
        omega: OMEGA0,
        n_units: 12,
    };
    let mut est = Estimator::new(EstimatorConfig::default()).unwrap();
    for t in [0.0, 0.1, 123.4] {
        let e = estimate(&mut est, &sail.state(t));
        assert_eq!(e.valid, 1);
        assert!(
            close(e.sail_angle_rad.to_degrees(), 30.0, 1e-9),
            "{}",
            e.sail_angle_rad
        );
        assert!(close(e.clock_angle_rad.to_degrees(), 90.0, 1e-9));
        let eu = DVec3::from_array(e.euler_rad);
        assert!(
            (eu - DVec3::new(-PI / 6.0, 0.0, PI / 2.0)).length() < 1e-9,
            "{eu}"
        );
        assert!(close(e.spin_rate_rad_s, OMEGA0, 1e-12));
        assert!(e.coning_rad[..12].iter().all(|c| c.abs() < 1e-12));
        assert!(
            e.adjacent_angle_rad[..12]
                .iter()
                .all(|a| close(*a, PI / 6.0, 1e-12))
        );
        assert!(e.coplanarity_m[..12].iter().all(|d| d.abs() < 1e-7));
        assert!(DVec3::from_array(e.euler_rate_rad_s).length() < 1e-12);
    }
}

#[test]
fn attitudes_over_the_sphere_and_the_orbit() {
    let mut est = Estimator::new(EstimatorConfig::default()).unwrap();
    for (k, &(phi, theta, psi)) in [
        (-0.6, 0.5, 0.95),
        (0.2, -1.0, -2.0),
        (2.8, 0.1, 3.0),
        (0.0, 0.0, 0.0),
    ]
    .iter()
    .enumerate()
    {
        est.reset();
        let euler = DVec3::new(phi, theta, psi);
        let sail = Sail {
            lon: 0.7 * k as f64,
            euler,
            omega: OMEGA0,
            n_units: 12,
        };
        let e = estimate(&mut est, &sail.state(50.0));
        let n_o = frames::axis_from_euler(euler);
        let (a, d) = frames::sail_clock_from_axis(n_o);
        assert!(
            close(e.sail_angle_rad, a, 1e-9),
            "{k}: alpha {} vs {a}",
            e.sail_angle_rad
        );
        if a > 1e-6 {
            // (δ is undefined along Z_o.)
            assert!(
                close(e.clock_angle_rad, d, 1e-9),
                "{k}: delta {} vs {d}",
                e.clock_angle_rad
            );
        }
        assert!((DVec3::from_array(e.spin_axis_orbital) - n_o).length() < 1e-12);
        let eu = DVec3::from_array(e.euler_rad);
        assert!(
            close(eu.x, phi, 1e-9) && close(eu.y, theta, 1e-9),
            "{eu} vs {euler}"
        );
        assert!(close(wrap_angle(eu.z - psi), 0.0, 1e-9), "psi {eu}");
    }
}

#[test]
fn euler_rates_by_finite_differences_across_the_psi_wrap() {
    // Spinning faster than Ω₀: ψ grows at Ω − Ω₀ and wraps at π.
    let extra = 0.01;
    let sail = Sail {
        lon: 0.0,
        euler: DVec3::new(0.3, 0.2, PI - 0.005),
        omega: OMEGA0 + extra,
        n_units: 12,
    };
    let mut est = Estimator::new(EstimatorConfig::default()).unwrap();
    let mut wrapped = false;
    for step in 0..20 {
        let e = estimate(&mut est, &sail.state(step as f64 * 0.1));
        if e.euler_rad[2] < 0.0 {
            wrapped = true;
        }
        let rate = e.euler_rate_rad_s;
        let expected_psi_rate = if step == 0 { 0.0 } else { extra };
        assert!(
            close(rate[2], expected_psi_rate, 1e-9),
            "step {step}: {rate:?}"
        );
        assert!(close(rate[0], 0.0, 1e-9) && close(rate[1], 0.0, 1e-9));
        assert!(close(e.spin_rate_rad_s, OMEGA0 + extra, 1e-12));
    }
    assert!(wrapped, "the test must cross the wrap");
}

#[test]
fn sail_angle_rate_of_a_tilting_sail() {
    let mut est = Estimator::new(EstimatorConfig::default()).unwrap();
    let phi_rate = 1e-4;
    let dt = 0.1;
    let mut last = None;
    for step in 0..5 {
        let t = step as f64 * dt;
        let sail = Sail {
            lon: 0.0,
            euler: DVec3::new(-0.5 - phi_rate * t, 0.0, 1.0),
            omega: OMEGA0,
            n_units: 12,
        };
        let e = estimate(&mut est, &sail.state(t));
        if step > 0 {
            assert!(
                close(e.euler_rate_rad_s[0], -phi_rate, 1e-9),
                "{:?}",
                e.euler_rate_rad_s
            );
        }
        last = Some(e.sail_angle_rad);
    }
    assert!(close(last.unwrap(), 0.5 + phi_rate * 0.4, 1e-9));
}

#[test]
fn axis_is_oriented_along_the_spin_angular_momentum() {
    for omega in [OMEGA0, -OMEGA0] {
        let sail = Sail {
            lon: 0.0,
            euler: DVec3::new(-0.5, 0.1, 0.0),
            omega,
            n_units: 12,
        };
        let state = sail.state(10.0);
        let n_body = orbital_frame(DVec3::from_array(state.hub_pos_helio_m)).unwrap()
            * frames::axis_from_euler(sail.euler);
        let expected = n_body * omega.signum();
        for units in [[0, 4, 8], [8, 4, 0], [1, 6, 10]] {
            for method in [Method::ThreePoint, Method::PlaneFit] {
                let cfg = EstimatorConfig {
                    units,
                    method,
                    ..Default::default()
                };
                let e = estimate(&mut Estimator::new(cfg).unwrap(), &state);
                let n = DVec3::from_array(e.spin_axis);
                assert!(
                    (n - expected).length() < 1e-9,
                    "{units:?} {method:?} {omega}: {n}"
                );
                assert!(
                    close(e.spin_rate_rad_s, OMEGA0, 1e-12),
                    "rate about the oriented axis"
                );
            }
        }
    }
}

#[test]
fn noise_is_seeded_and_of_the_configured_size() {
    let sail = Sail {
        lon: 0.0,
        euler: DVec3::new(-0.5, 0.0, 1.5),
        omega: OMEGA0,
        n_units: 12,
    };
    let cfg = |seed| EstimatorConfig {
        noise_std_m: 5.0,
        seed,
        ..Default::default()
    };
    let run = |seed| {
        let mut est = Estimator::new(cfg(seed)).unwrap();
        (0..200)
            .map(|k| estimate(&mut est, &sail.state(k as f64)).ru_pos_rel_hub_m[3])
            .collect::<Vec<_>>()
    };
    let (a, b, c) = (run(7), run(7), run(8));
    assert_eq!(a, b, "same seed, same noise");
    assert_ne!(a, c, "another seed, other noise");
    // Sample standard deviation of the error of one coordinate, 200 samples: 5 m ± ~25 %.
    let clean = (0..200).map(|k| sail.state(k as f64).ru_pos_rel_hub_m[3][0]);
    let var = a
        .iter()
        .zip(clean)
        .map(|(p, q)| (p[0] - q).powi(2))
        .sum::<f64>()
        / 200.0;
    assert!(var.sqrt() > 3.75 && var.sqrt() < 6.25, "std {}", var.sqrt());
    // The axis error is of order noise / chord length.
    let e = estimate(&mut Estimator::new(cfg(1)).unwrap(), &sail.state(0.0));
    assert!(close(e.sail_angle_rad, 0.5, 10.0 * 5.0 / L_M));
    // Reset restarts the sequence.
    let mut est = Estimator::new(cfg(7)).unwrap();
    let first = estimate(&mut est, &sail.state(0.0)).ru_pos_rel_hub_m[3];
    est.reset();
    assert_eq!(
        estimate(&mut est, &sail.state(0.0)).ru_pos_rel_hub_m[3],
        first
    );
}

#[test]
fn degenerate_inputs_are_flagged_and_hold_the_last_estimate() {
    let sail = Sail {
        lon: 0.0,
        euler: DVec3::new(-0.5, 0.0, 1.5),
        omega: OMEGA0,
        n_units: 12,
    };
    // No consistency flags (a unit moved onto the chord 1-9 is inconsistent, and would be
    // flagged and replaced: tests/position_faults.rs): the degenerate triple itself is tested.
    let no_flags = EstimatorConfig {
        flag_threshold_m: Some(1e12),
        ..Default::default()
    };
    let mut est = Estimator::new(no_flags).unwrap();
    let good = estimate(&mut est, &sail.state(0.0));
    assert_eq!(good.valid, 1);

    let mut collinear = sail.state(0.1);
    collinear.ru_pos_rel_hub_m[4] = [0.0; 3]; // P_1, hub, P_9 are not collinear ...
    collinear.ru_pos_rel_hub_m[4] = (DVec3::from_array(collinear.ru_pos_rel_hub_m[0]) * 0.5
        + DVec3::from_array(collinear.ru_pos_rel_hub_m[8]) * 0.5)
        .to_array(); // ... but unit 5 midway between 1 and 9 is
    let bad = estimate(&mut est, &collinear);
    assert_eq!(bad.valid, 0);
    assert_eq!(bad.method, EstimateMethod::Held as u32);
    assert_eq!(bad.sail_angle_rad, good.sail_angle_rad);
    assert_eq!(bad.euler_rate_rad_s, [0.0; 3]);

    // A non-finite reading is no reading: the unit is flagged and left out.
    let mut nan = sail.state(0.2);
    nan.ru_pos_rel_hub_m[2][1] = f64::NAN;
    let e = estimate(&mut est, &nan);
    assert_eq!((e.valid, e.flagged_units), (1, 1 << 2));
    assert_eq!(e.method, EstimateMethod::ThreePoint as u32);
    nan.ru_pos_rel_hub_m[4][1] = f64::NAN;
    let e = estimate(&mut est, &nan);
    assert_eq!((e.valid, e.flagged_units), (1, 1 << 2 | 1 << 4));
    assert_eq!(e.method, EstimateMethod::OtherTriple as u32);

    let mut two = sail.state(0.3);
    two.n_main = 2;
    assert_eq!(estimate(&mut est, &two).valid, 0);

    let mut pole = sail.state(0.4);
    pole.hub_pos_helio_m = [0.0, 0.0, AU_M];
    assert_eq!(estimate(&mut est, &pole).valid, 0);

    let small = Sail { n_units: 6, ..sail };
    assert_eq!(
        estimate(&mut est, &small.state(0.5)).valid,
        0,
        "unit 9 does not exist"
    );
    let cfg = EstimatorConfig {
        units: [0, 2, 4],
        ..Default::default()
    };
    assert_eq!(
        estimate(&mut Estimator::new(cfg).unwrap(), &small.state(0.5)).valid,
        1
    );

    // Recovery: the next good state is valid again, with a rate over the gap.
    let again = estimate(&mut est, &sail.state(1.0));
    assert_eq!(again.valid, 1);
    assert!(DVec3::from_array(again.euler_rate_rad_s).length() < 1e-9);
}

#[test]
fn bad_configs_are_refused() {
    let bad = |cfg: EstimatorConfig| Estimator::new(cfg).err().unwrap();
    assert_eq!(
        bad(EstimatorConfig {
            units: [0, 4, 0],
            ..Default::default()
        }),
        ConfigError::RepeatedUnits { units: [0, 4, 0] }
    );
    assert!(matches!(
        bad(EstimatorConfig {
            units: [0, 4, 99],
            ..Default::default()
        }),
        ConfigError::UnitOutOfRange { index: 99, .. }
    ));
    assert!(matches!(
        bad(EstimatorConfig {
            noise_std_m: -1.0,
            ..Default::default()
        }),
        ConfigError::BadNoise { .. }
    ));
    assert!(matches!(
        bad(EstimatorConfig {
            noise_std_m: f64::NAN,
            ..Default::default()
        }),
        ConfigError::BadNoise { .. }
    ));
}

#[test]
fn config_reads_from_toml_and_rejects_unknown_keys() {
    let cfg: EstimatorConfig =
        toml::from_str("units = [1, 5, 9]\nmethod = \"plane-fit\"\nnoise-std-m = 2.5").unwrap();
    assert_eq!(cfg.units, [1, 5, 9]);
    assert_eq!(cfg.method, Method::PlaneFit);
    assert_eq!(cfg.noise_std_m, 2.5);
    assert_eq!(cfg.nominal_spin_rate_rad_s, 0.004, "default kept");
    let err = toml::from_str::<EstimatorConfig>("nois-std-m = 1")
        .unwrap_err()
        .to_string();
    assert!(err.contains("nois-std-m"), "{err}");
}
