//! Frames and attitude conversions against the worked values of physics.md §1.

use esail_geometry::frames::*;
use glam::{DMat3, DVec3};
use std::f64::consts::PI;

const AU_M: f64 = 1.495978707e11;

fn deg(x: f64) -> f64 {
    x.to_radians()
}

fn assert_close(a: f64, b: f64, tol: f64, what: &str) {
    assert!((a - b).abs() <= tol, "{what}: {a} vs {b} (tol {tol})");
}

fn assert_vec_close(a: DVec3, b: DVec3, tol: f64, what: &str) {
    assert!((a - b).length() <= tol, "{what}: {a} vs {b}");
}

#[test]
fn orbital_frame_at_one_au_on_x() {
    let o = orbital_frame(DVec3::new(AU_M, 0.0, 0.0)).unwrap();
    assert_vec_close(o.col(2), DVec3::X, 1e-15, "Z_o");
    assert_vec_close(o.col(1), DVec3::Y, 1e-15, "Y_o");
    assert_vec_close(o.col(0), DVec3::new(0.0, 0.0, -1.0), 1e-15, "X_o");
}

#[test]
fn orbital_frame_is_a_rotation_and_follows_the_sun_line() {
    for angle in [0.3f64, 1.7, -2.9] {
        let r = DVec3::new(angle.cos(), angle.sin(), 0.01) * AU_M;
        let o = orbital_frame(r).unwrap();
        assert_close(o.determinant(), 1.0, 1e-12, "det");
        let should_be_identity = o.transpose() * o;
        assert!(should_be_identity.abs_diff_eq(DMat3::IDENTITY, 1e-12));
        assert_vec_close(o.col(2), r.normalize(), 1e-15, "Z_o along r");
        assert!(o.col(1).z.abs() < 1e-15, "Y_o lies in the ecliptic");
    }
}

#[test]
fn orbital_frame_undefined_at_the_sun_and_over_the_pole() {
    assert!(orbital_frame(DVec3::ZERO).is_none());
    assert!(orbital_frame(DVec3::new(0.0, 0.0, AU_M)).is_none());
    assert!(orbital_frame(DVec3::new(f64::NAN, 0.0, 0.0)).is_none());
}

#[test]
fn study_initial_attitude_alpha30_delta90() {
    let n = axis_from_sail_clock(deg(30.0), deg(90.0));
    let e = euler_from_sail_clock(deg(30.0), deg(90.0));
    assert_vec_close(e, DVec3::new(deg(-30.0), 0.0, deg(90.0)), 1e-12, "euler");
    assert_vec_close(axis_from_euler(e), n, 1e-15, "axis");
    let e2 = euler_from_axis(n, deg(90.0));
    assert_vec_close(e2, e, 1e-12, "euler from axis");
}

#[test]
fn study_scenario1_target_alpha55_delta90() {
    let e = euler_from_sail_clock(deg(55.0), deg(90.0));
    assert_vec_close(e, DVec3::new(deg(-55.0), 0.0, deg(90.0)), 1e-12, "euler");
}

#[test]
fn study_scenario2_target_alpha45_delta45() {
    let e = euler_from_sail_clock(deg(45.0), deg(45.0));
    assert_close(e.x.to_degrees(), -35.26, 0.005, "phi");
    assert_close(e.y.to_degrees(), 30.0, 1e-9, "theta");
    assert_close(e.z.to_degrees(), 54.74, 0.005, "psi");
    // 3.10 in closed form.
    let (a, d) = (deg(45.0), deg(45.0));
    assert_close(e.y, (a.sin() * d.cos()).asin(), 1e-14, "theta 3.10");
    assert_close(e.x, (-a.sin() * d.sin()).atan2(a.cos()), 1e-14, "phi 3.10");
}

#[test]
fn negative_sail_angle_means_opposite_clock() {
    let (a, d) = normalize_sail_clock(deg(-30.0), deg(90.0));
    assert_close(a, deg(30.0), 1e-14, "alpha");
    assert_close(d, deg(-90.0), 1e-14, "delta");
    let n_neg = axis_from_sail_clock(deg(-30.0), deg(90.0));
    let n_pos = axis_from_sail_clock(deg(30.0), deg(-90.0));
    assert_vec_close(n_neg, n_pos, 1e-15, "same axis");
}

#[test]
fn sail_clock_round_trip_over_the_sphere() {
    for ia in 1..36 {
        for id in -17..=18 {
            let (a, d) = (deg(5.0 * ia as f64), deg(10.0 * id as f64));
            let (a2, d2) = sail_clock_from_axis(axis_from_sail_clock(a, d));
            assert_close(a2, a, 1e-12, "alpha");
            assert_close(wrap_angle(d2 - d), 0.0, 1e-12, "delta");
            assert!(d2 > -PI && d2 <= PI);
            let (a3, d3) = sail_clock_from_euler(euler_from_sail_clock(a, d));
            assert_close(a3, a, 1e-12, "alpha via euler");
            assert_close(wrap_angle(d3 - d), 0.0, 1e-12, "delta via euler");
        }
    }
}

#[test]
fn euler_dcm_round_trip_and_axis_is_third_column() {
    for &(phi, theta, psi) in &[
        (0.1, 0.2, 0.3),
        (-2.5, 1.2, 3.0),
        (3.1, -1.5, -3.1),
        (0.0, 0.0, 0.0),
    ] {
        let e = DVec3::new(phi, theta, psi);
        let c = dcm_from_euler(e);
        assert_vec_close(euler_from_dcm(&c), e, 1e-12, "euler round trip");
        assert_vec_close(c.col(2), axis_from_euler(e), 1e-15, "n = C e_z");
        assert_vec_close(euler_from_axis(c.col(2), psi), e, 1e-12, "3.10 inverse");
    }
}

#[test]
fn dcm_matches_the_rotation_matrices_of_physics_md() {
    // R_x(φ) = [[1,0,0],[0,cφ,−sφ],[0,sφ,cφ]]: a rotation by φ about x maps e_y to (0,cφ,sφ).
    let phi = 0.4;
    let c = dcm_from_euler(DVec3::new(phi, 0.0, 0.0));
    assert_vec_close(
        c * DVec3::Y,
        DVec3::new(0.0, phi.cos(), phi.sin()),
        1e-15,
        "R_x",
    );
}

#[test]
fn wrap_angle_range() {
    assert_close(wrap_angle(PI), PI, 0.0, "pi stays");
    assert_close(wrap_angle(-PI), PI, 1e-15, "-pi maps to pi");
    assert_close(wrap_angle(3.0 * PI + 0.1), -PI + 0.1, 1e-12, "3pi+0.1");
    assert_close(wrap_angle(-0.2), -0.2, 1e-16, "small");
}

#[test]
fn in_plane_phase_measures_psi() {
    // A vector at phase β in the sp frame of (φ, θ, ψ) has phase ψ + β in the ψ = 0 frame.
    let e = DVec3::new(-0.5, 0.3, 0.7);
    let c = dcm_from_euler(e);
    let beta: f64 = 1.1;
    let v_o = c * DVec3::new(beta.cos(), beta.sin(), 0.2) * 1e4;
    assert_close(
        in_plane_phase(v_o, c.col(2)),
        wrap_angle(0.7 + beta),
        1e-12,
        "phase",
    );
}

#[test]
fn orbital_rate_at_one_au() {
    let w = orbital_rate_rad_s(1.32712440018e20, AU_M);
    assert_close(w, 1.991e-7, 0.001e-7, "omega_orb");
    // 0.9856° per day.
    assert_close(w.to_degrees() * 86400.0, 0.9856, 0.0001, "deg/day");
}
