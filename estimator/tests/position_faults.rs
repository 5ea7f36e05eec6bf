//! Position faults on a remote unit as the estimator reads it (`position-bias`,
//! `position-dropout`): the unit is flagged when its reading is missing or inconsistent with
//! the others' geometry (above the threshold, not below), and the estimate falls back to
//! another triple, the plane fit without it, or holds, and says which.

mod support;

use esail_bus::faults::{PositionFault, PositionFaultKind};
use esail_bus::serve::Responder;
use esail_bus::{ControlKind, Estimate, EstimateMethod, PlantState};
use esail_estimator::{Estimator, EstimatorConfig, Method};
use esail_geometry::frames;
use glam::DVec3;
use support::*;

fn sail() -> Sail {
    Sail {
        lon: 0.3,
        euler: frames::euler_from_sail_clock(30f64.to_radians(), 90f64.to_radians()),
        omega: OMEGA0,
        n_units: 12,
    }
}

/// The true spin axis, and unit `i`'s radial and tangential directions, of a state.
fn directions(state: &PlantState, i: usize) -> (DVec3, DVec3, DVec3) {
    let p = |k: usize| DVec3::from_array(state.ru_pos_rel_hub_m[k]);
    let normal = p(0).cross(p(3)).normalize();
    let radial = p(i).normalize();
    (normal, radial, normal.cross(radial))
}

fn axis_error_rad(e: &Estimate, truth: DVec3) -> f64 {
    let a = DVec3::from_array(e.spin_axis);
    a.cross(truth).length().atan2(a.dot(truth))
}

/// The estimate of `state` with unit `i`'s reading offset by `bias_m`.
fn with_bias(est: &mut Estimator, state: &PlantState, i: usize, bias_m: DVec3) -> Box<Estimate> {
    let mut s = Box::new(*state);
    s.ru_pos_rel_hub_m[i] = (DVec3::from_array(s.ru_pos_rel_hub_m[i]) + bias_m).to_array();
    estimate(est, &s)
}

fn method(e: &Estimate) -> EstimateMethod {
    EstimateMethod::try_from(e.method).unwrap()
}

#[test]
fn a_biased_unit_is_flagged_above_the_threshold_and_not_below() {
    let state = sail().state(100.0);
    let unit = 4; // unit 5, one of the three-point triple 1, 5, 9
    let (normal, radial, tangential) = directions(&state, unit);
    let mut est = Estimator::new(EstimatorConfig::default()).unwrap();
    let clean = estimate(&mut est, &state);
    assert_eq!(
        (clean.flagged_units, method(&clean)),
        (0, EstimateMethod::ThreePoint)
    );
    // The automatic threshold: 3e-3 of the 10 km radius.
    assert!((est.last_flag_threshold_m() - 30.0).abs() < 1e-9);
    for direction in [normal, -normal, radial, -radial] {
        let above = with_bias(&mut est, &state, unit, 30.5 * direction);
        assert_eq!(above.flagged_units, 1 << unit, "{direction}");
        assert_eq!(method(&above), EstimateMethod::OtherTriple);
        assert!(axis_error_rad(&above, normal) < 1e-9);
        let below = with_bias(&mut est, &state, unit, 29.5 * direction);
        assert_eq!(below.flagged_units, 0, "{direction}");
        assert_eq!(method(&below), EstimateMethod::ThreePoint);
        // What an undetected bias costs: at most threshold / (1.5 R) rad of axis (flags.rs).
        assert!(
            axis_error_rad(&below, normal) <= 30.0 / 1.5e4,
            "{direction}"
        );
    }
    // The blind spot: along the unit's orbit the radius changes by b²/2R only (24.5 m for
    // 700 m); the axis is not tilted by it.
    let along = with_bias(&mut est, &state, unit, 700.0 * tangential);
    assert_eq!(along.flagged_units, 0);
    assert!(axis_error_rad(&along, normal) < 1e-9);
    let far_along = with_bias(&mut est, &state, unit, 900.0 * tangential);
    assert_eq!(far_along.flagged_units, 1 << unit);
    // Read noise raises the threshold by six standard deviations.
    let noisy = EstimatorConfig {
        noise_std_m: 1.0,
        seed: 3,
        ..Default::default()
    };
    let mut est = Estimator::new(noisy).unwrap();
    estimate(&mut est, &state);
    assert!((est.last_flag_threshold_m() - 36.0).abs() < 0.01);
    let configured = EstimatorConfig {
        flag_threshold_m: Some(5.0),
        ..Default::default()
    };
    let mut est = Estimator::new(configured).unwrap();
    assert_eq!(
        with_bias(&mut est, &state, unit, 5.5 * normal).flagged_units,
        1 << unit
    );
    assert_eq!(
        with_bias(&mut est, &state, unit, 4.5 * normal).flagged_units,
        0
    );
}

#[test]
fn the_fallback_estimate_stays_within_a_stated_error_of_truth() {
    // Unit 1 (in the triple, and the unit ψ is measured from) biased 500 m out of the plane
    // from t = 10 s. Exact geometry: the other triple is exact, and unit 1's stand-in (its
    // last trusted reading turned by the spin since) is where the unit is.
    let sail = sail();
    let mut est = Estimator::new(EstimatorConfig::default()).unwrap();
    est.add_position_fault(PositionFault {
        unit: 0,
        from_s: 10.0,
        until_s: f64::INFINITY,
        kind: PositionFaultKind::Bias {
            bias_m: (500.0 * directions(&sail.state(0.0), 0).0).to_array(),
        },
    });
    let mut reference = Estimator::new(EstimatorConfig::default()).unwrap();
    for t in [0.0, 5.0, 10.0, 60.0, 600.0] {
        let state = sail.state(t);
        let e = estimate(&mut est, &state);
        let truth = estimate(&mut reference, &state);
        let expected = if t < 10.0 { 0 } else { 1 };
        assert_eq!(e.flagged_units, expected, "t = {t}");
        assert!(
            axis_error_rad(&e, directions(&state, 0).0) < 1e-9,
            "t = {t}"
        );
        assert!(close(e.sail_angle_rad, truth.sail_angle_rad, 1e-9));
        assert!(close(e.spin_rate_rad_s, truth.spin_rate_rad_s, 1e-12));
        for k in 0..3 {
            assert!(close(e.euler_rad[k], truth.euler_rad[k], 1e-8), "t = {t}");
            assert!(close(
                e.ru_pos_rel_hub_m[0][k],
                state.ru_pos_rel_hub_m[0][k],
                1e-6
            ));
        }
    }
    // With 1 m of read noise the other triple's axis stays within 1e-3 rad (0.06°) of truth,
    // as the configured triple's does without the fault: σ√2 / (1.5 R) = 1e-4 rad typical.
    let noisy = EstimatorConfig {
        noise_std_m: 1.0,
        seed: 11,
        ..Default::default()
    };
    let mut est = Estimator::new(noisy).unwrap();
    est.add_position_fault(PositionFault {
        unit: 4,
        from_s: 0.0,
        until_s: f64::INFINITY,
        kind: PositionFaultKind::Bias {
            bias_m: [0.0, 0.0, 400.0],
        },
    });
    for tick in 0..200 {
        let state = sail.state(tick as f64);
        let e = estimate(&mut est, &state);
        assert_eq!(e.flagged_units, 1 << 4, "tick {tick}");
        assert_eq!(method(&e), EstimateMethod::OtherTriple);
        assert!(
            axis_error_rad(&e, directions(&state, 0).0) < 1e-3,
            "tick {tick}"
        );
    }
}

fn dropout(unit: u32, from_s: f64, until_s: f64) -> PositionFault {
    PositionFault {
        unit,
        from_s,
        until_s,
        kind: PositionFaultKind::Dropout,
    }
}

#[test]
fn a_dropout_of_one_unit_and_of_two_units_falls_back_and_recovers() {
    let sail = sail();
    let check = |config: EstimatorConfig, units: &[u32], fallback: EstimateMethod| {
        let configured = if config.method == Method::PlaneFit {
            EstimateMethod::PlaneFit
        } else {
            EstimateMethod::ThreePoint
        };
        let mut est = Estimator::new(config).unwrap();
        let mut mask = 0;
        for &u in units {
            est.add_position_fault(dropout(u, 10.0, 20.0));
            mask |= 1u64 << u;
        }
        for (t, flagged, expected) in [
            (5.0, 0, configured),
            (10.0, mask, fallback),
            (19.0, mask, fallback),
            (20.0, 0, configured),
        ] {
            let state = sail.state(t);
            let e = estimate(&mut est, &state);
            assert_eq!(
                (e.valid, e.flagged_units),
                (1, flagged),
                "{units:?} t = {t}"
            );
            assert_eq!(method(&e), expected, "{units:?} t = {t}");
            assert!(axis_error_rad(&e, directions(&state, 0).0) < 1e-9);
        }
    };
    let three_point = EstimatorConfig::default;
    let plane_fit = || EstimatorConfig {
        method: Method::PlaneFit,
        ..Default::default()
    };
    check(three_point(), &[4], EstimateMethod::OtherTriple);
    check(three_point(), &[0, 8], EstimateMethod::OtherTriple);
    // A unit outside the triple is flagged, and the configured triple serves.
    check(three_point(), &[2], EstimateMethod::ThreePoint);
    check(plane_fit(), &[4], EstimateMethod::PlaneFitWithoutFlagged);
    check(plane_fit(), &[0, 8], EstimateMethod::PlaneFitWithoutFlagged);
    // A 4-unit sail with units 1 and 3 (of triple 1, 2, 3) gone: no other triple of three
    // units is left, nor a plane: the last estimate is held.
    let small = Sail { n_units: 4, ..sail };
    let config = EstimatorConfig {
        units: [0, 1, 2],
        ..Default::default()
    };
    let mut est = Estimator::new(config).unwrap();
    est.add_position_fault(dropout(0, 10.0, 20.0));
    est.add_position_fault(dropout(2, 10.0, 20.0));
    let before = estimate(&mut est, &small.state(5.0));
    let held = estimate(&mut est, &small.state(15.0));
    assert_eq!((held.valid, method(&held)), (0, EstimateMethod::Held));
    assert_eq!(held.flagged_units, 0b101);
    assert_eq!(held.spin_axis, before.spin_axis);
    let back = estimate(&mut est, &small.state(25.0));
    assert_eq!((back.valid, method(&back)), (1, EstimateMethod::ThreePoint));
}

#[test]
fn position_faults_arrive_as_timed_events_and_a_repeat_is_kept_once() {
    let mut est = Estimator::new(EstimatorConfig::default()).unwrap();
    assert!(est.handles(ControlKind::PositionFault));
    assert!(!est.handles(ControlKind::StreamFault));
    let fault = dropout(4, 1.0, 2.0);
    // A restarted process is sent every window again: repeats are kept once, so they do not
    // fill the MAX_POSITION_FAULTS slots and a later window still counts.
    for _ in 0..2 * esail_estimator::MAX_POSITION_FAULTS {
        est.on_event(&fault.encode());
    }
    est.on_event(&dropout(5, 1.0, 2.0).encode());
    let state = sail().state(1.5);
    assert_eq!(estimate(&mut est, &state).flagged_units, 1 << 4 | 1 << 5);
    let later = sail().state(2.0);
    assert_eq!(estimate(&mut est, &later).flagged_units, 0);
}
