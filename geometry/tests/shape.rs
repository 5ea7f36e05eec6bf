//! Shape measures on synthetic sails with known shapes.

use esail_geometry::frames::dcm_from_euler;
use esail_geometry::shape::*;
use glam::DVec3;
use std::f64::consts::PI;

const L: f64 = 1e4;

/// Remote units of a rigid sail at attitude `euler`, coned by `cone_rad`, spinning at
/// `omega` about its axis, phase `phase0`: positions and velocities (relative to hub).
fn sail(
    n_units: usize,
    euler: DVec3,
    cone_rad: f64,
    omega: f64,
    phase0: f64,
) -> (Vec<DVec3>, Vec<DVec3>, DVec3) {
    let c = dcm_from_euler(euler);
    let n = c.col(2);
    let mut pos = Vec::new();
    let mut vel = Vec::new();
    for i in 0..n_units {
        let a = phase0 + 2.0 * PI * i as f64 / n_units as f64;
        let b =
            c * DVec3::new(
                cone_rad.cos() * a.cos(),
                cone_rad.cos() * a.sin(),
                cone_rad.sin(),
            ) * L;
        pos.push(b);
        vel.push((n * omega).cross(b));
    }
    (pos, vel, n)
}

#[test]
fn ideal_sail_has_30_degree_adjacent_angles_zero_coning_and_is_coplanar() {
    let (pos, vel, n) = sail(12, DVec3::new(-0.5, 0.2, 1.0), 0.0, 0.004, 0.3);
    let mut out = [0.0; 12];
    adjacent_angles(&pos, n, &mut out);
    for a in out {
        assert!((a - 30f64.to_radians()).abs() < 1e-12, "{a}");
    }
    coning_angles(&pos, n, &mut out);
    assert!(out.iter().all(|c| c.abs() < 1e-12));
    let plane = coplanarity(&pos, n, &mut out).unwrap();
    assert!(out.iter().all(|d| d.abs() < 1e-8), "{out:?}");
    assert!((plane.normal - n).length() < 1e-12);
    assert!((spin_rate(&pos, &vel, n) - 0.004).abs() < 1e-15);
}

#[test]
fn uniform_cone_is_measured_and_still_coplanar() {
    let cone = 0.36f64.to_radians();
    let (pos, vel, n) = sail(12, DVec3::new(0.1, -0.4, 0.0), cone, -0.003, 0.0);
    let mut out = [0.0; 12];
    coning_angles(&pos, n, &mut out);
    assert!(out.iter().all(|c| (c - cone).abs() < 1e-12));
    coplanarity(&pos, n, &mut out);
    assert!(
        out.iter().all(|d| d.abs() < 1e-8),
        "a cone's tips lie in one plane"
    );
    // Counter-rotating sail: the rate about n is negative.
    assert!((spin_rate(&pos, &vel, n) + 0.003).abs() < 1e-15);
}

#[test]
fn one_unit_out_of_plane_is_seen_at_its_distance() {
    let (mut pos, _, n) = sail(12, DVec3::ZERO, 0.0, 0.004, 0.0);
    pos[1] += n * 25.0; // unit 2, not one of the reference units 1, 4, 7, 10
    let mut out = [0.0; 12];
    coplanarity(&pos, n, &mut out);
    assert!((out[1] - 25.0).abs() < 1e-9, "{}", out[1]);
    assert!(
        out.iter()
            .enumerate()
            .all(|(i, d)| i == 1 || d.abs() < 1e-9)
    );
    let mut cone = [0.0; 12];
    coning_angles(&pos, n, &mut cone);
    assert!((cone[1] - (25.0 / (L * L + 625.0).sqrt()).asin()).abs() < 1e-12);
}

#[test]
fn reference_units_follow_the_study_or_all_below_ten() {
    assert_eq!(coplanarity_reference(12), &[0, 3, 6, 9]);
    assert_eq!(coplanarity_reference(10), &[0, 3, 6, 9]);
    assert_eq!(coplanarity_reference(6), &[0, 1, 2, 3, 4, 5]);
    // With N = 6 a tilted unit shifts the fitted plane: distances sum to zero.
    let (mut pos, _, n) = sail(6, DVec3::ZERO, 0.0, 0.004, 0.0);
    pos[2] += n * 6.0;
    let mut out = [0.0; 6];
    coplanarity(&pos, n, &mut out).unwrap();
    assert!(out.iter().sum::<f64>().abs() < 1e-9);
    // Leverage of a point of a regular hexagon in a plane fit: 1/N + 2/N = 1/2, so the
    // residual is half the displacement (the plane tilts towards the unit).
    assert!((out[2] - 3.0).abs() < 1e-6, "{}", out[2]);
}

#[test]
fn uneven_spacing_shows_in_adjacent_angles() {
    let (mut pos, _, n) = sail(12, DVec3::ZERO, 0.0, 0.004, 0.0);
    let shift = 2f64.to_radians();
    pos[3] = DVec3::new((PI / 2.0 + shift).cos(), (PI / 2.0 + shift).sin(), 0.0) * L;
    let mut out = [0.0; 12];
    adjacent_angles(&pos, n, &mut out);
    assert!((out[2] - (30f64.to_radians() + shift)).abs() < 1e-12);
    assert!((out[3] - (30f64.to_radians() - shift)).abs() < 1e-12);
    assert!((out.iter().sum::<f64>() - 2.0 * PI).abs() < 1e-12);
}

#[test]
fn collinear_points_define_no_plane() {
    let pts = [DVec3::X, DVec3::X * 2.0, DVec3::X * 3.0, DVec3::X * -1.0];
    assert!(fit_plane(&pts, DVec3::Z).is_none());
    assert!(fit_plane(&pts[..2], DVec3::Z).is_none());
    let mut out = [1.0; 4];
    assert!(coplanarity(&pts, DVec3::Z, &mut out).is_none());
    assert_eq!(out, [0.0; 4]);
}

#[test]
fn plane_normal_is_oriented_by_the_hint() {
    let pts = [DVec3::X, DVec3::Y, -DVec3::X, -DVec3::Y];
    assert!((fit_plane(&pts, DVec3::Z).unwrap().normal - DVec3::Z).length() < 1e-12);
    assert!((fit_plane(&pts, -DVec3::Z).unwrap().normal + DVec3::Z).length() < 1e-12);
}
