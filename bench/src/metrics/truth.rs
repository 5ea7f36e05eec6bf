//! The true attitude and shape of the sail, computed from the plant's state.
//!
//! The bench judges the estimator and the controller, so it does not use the estimator's code
//! for the truth: these few lines of geometry are the bench's own, from the plant's true spin
//! axis and remote-unit positions (and the geometry crate's least-squares plane fit).

use esail_bus::{MAX_MAIN_TETHERS, PlantState};
use esail_geometry::shape::fit_plane;
use glam::DVec3;

/// The truth at one plant state.
#[derive(Debug, Clone, Copy)]
pub struct Truth {
    /// Spin axis, unit vector, S axes.
    pub spin_axis: DVec3,
    /// Sail angle α, degrees in [0, 180].
    pub sail_angle_deg: f64,
    /// Clock angle δ, degrees in (−180, 180].
    pub clock_angle_deg: f64,
    /// Mean spin rate of the remote units about the axis, rad/s.
    pub spin_rate_rad_s: f64,
    /// Hub distance from the Sun, m.
    pub orbit_radius_m: f64,
    /// Number of main tethers.
    pub n_main: usize,
    /// Coning angle of each main tether (towards +n), degrees; first `n_main` meaningful.
    pub coning_deg: [f64; MAX_MAIN_TETHERS],
    /// Largest |adjacent angle − 360°/N| between neighbouring main tethers, degrees.
    pub adjacent_dev_max_deg: f64,
    /// Largest distance of a remote unit from the plane normal to the axis through their mean
    /// height, m.
    pub coplanarity_max_m: f64,
    /// Tilt of the remote units' plane: the angle between the normal of the least-squares
    /// plane through them and the spin axis, degrees (`None` when they fit no plane).
    pub ru_plane_tilt_deg: Option<f64>,
}

/// Unit vector along the sail's true spin axis: the plant's `spin_axis_true`, or its internal
/// angular momentum when that is zero.
fn axis_of(state: &PlantState) -> DVec3 {
    let axis = DVec3::from_array(state.spin_axis_true);
    if axis.length_squared() > 0.0 {
        return axis.normalize();
    }
    DVec3::from_array(state.angular_momentum_internal_nms).normalize_or_zero()
}

/// Sail and clock angles (degrees) of an axis seen from a hub at `hub_pos` (physics.md §1).
pub fn sail_clock_deg(axis: DVec3, hub_pos: DVec3) -> (f64, f64) {
    let z_o = hub_pos.normalize_or_zero();
    let y_o = DVec3::Z.cross(z_o).normalize_or_zero();
    let x_o = y_o.cross(z_o);
    let n_o = DVec3::new(axis.dot(x_o), axis.dot(y_o), axis.dot(z_o));
    let alpha = n_o.x.hypot(n_o.y).atan2(n_o.z).to_degrees();
    let delta = n_o.y.atan2(n_o.x).to_degrees();
    let delta = if delta <= -180.0 { 180.0 } else { delta };
    (alpha, delta)
}

/// Angle between two unit vectors, degrees (robust near 0 and 180).
pub fn angle_between_deg(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b)).to_degrees()
}

impl Truth {
    /// The truth of one state.
    pub fn of(state: &PlantState) -> Truth {
        let n_main = (state.n_main as usize).min(MAX_MAIN_TETHERS);
        let axis = axis_of(state);
        let hub = DVec3::from_array(state.hub_pos_helio_m);
        let (sail_angle_deg, clock_angle_deg) = sail_clock_deg(axis, hub);
        let mut coning_deg = [0.0; MAX_MAIN_TETHERS];
        let mut in_plane = [DVec3::ZERO; MAX_MAIN_TETHERS];
        let mut heights = [0.0; MAX_MAIN_TETHERS];
        let mut spin_sum = 0.0;
        for i in 0..n_main {
            let r = DVec3::from_array(state.ru_pos_rel_hub_m[i]);
            let v = DVec3::from_array(state.ru_vel_rel_hub_m_s[i]);
            let h = r.dot(axis);
            let radial = r - h * axis;
            heights[i] = h;
            coning_deg[i] = h.atan2(radial.length()).to_degrees();
            in_plane[i] = radial.normalize_or_zero();
            let r2 = radial.length_squared();
            if r2 > 0.0 {
                spin_sum += r.cross(v).dot(axis) / r2;
            }
        }
        let nominal_deg = 360.0 / n_main.max(1) as f64;
        let mut adjacent_dev_max_deg: f64 = 0.0;
        if n_main >= 3 {
            for i in 0..n_main {
                let angle = angle_between_deg(in_plane[i], in_plane[(i + 1) % n_main]);
                adjacent_dev_max_deg = adjacent_dev_max_deg.max((angle - nominal_deg).abs());
            }
        }
        let mean_h = heights[..n_main].iter().sum::<f64>() / n_main.max(1) as f64;
        let coplanarity_max_m = heights[..n_main]
            .iter()
            .map(|h| (h - mean_h).abs())
            .fold(0.0, f64::max);
        let mut points = [DVec3::ZERO; MAX_MAIN_TETHERS];
        for (p, r) in points.iter_mut().zip(&state.ru_pos_rel_hub_m[..n_main]) {
            *p = DVec3::from_array(*r);
        }
        let ru_plane_tilt_deg =
            fit_plane(&points[..n_main], axis).map(|plane| angle_between_deg(plane.normal, axis));
        Truth {
            spin_axis: axis,
            sail_angle_deg,
            clock_angle_deg,
            spin_rate_rad_s: spin_sum / n_main.max(1) as f64,
            orbit_radius_m: hub.length(),
            n_main,
            coning_deg,
            adjacent_dev_max_deg,
            coplanarity_max_m,
            ru_plane_tilt_deg,
        }
    }
}

/// A synthetic flat sail for tests: `n` remote units at radius `length_m` in the plane
/// normal to `axis`, spinning at `spin_rad_s`, each tilted by `coning_deg` towards +axis, the
/// hub at `hub_pos_m`.
pub fn synthetic_state(
    n: usize,
    length_m: f64,
    axis: DVec3,
    spin_rad_s: f64,
    coning_deg: f64,
    hub_pos_m: DVec3,
) -> PlantState {
    let mut s = PlantState::zeroed();
    s.n_main = n as u32;
    s.hub_pos_helio_m = hub_pos_m.to_array();
    s.spin_axis_true = axis.to_array();
    let e1 = axis.any_orthonormal_vector();
    let e2 = axis.cross(e1);
    let beta = coning_deg.to_radians();
    for i in 0..n {
        let phase = std::f64::consts::TAU * i as f64 / n as f64;
        let radial = e1 * phase.cos() + e2 * phase.sin();
        let r = length_m * (beta.cos() * radial + beta.sin() * axis);
        s.ru_pos_rel_hub_m[i] = r.to_array();
        s.ru_vel_rel_hub_m_s[i] = (spin_rad_s * axis.cross(r)).to_array();
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    const AU: f64 = 1.495978707e11;

    #[test]
    fn flat_sail_facing_the_sun_has_zero_angles_and_nominal_spacing() {
        let s = synthetic_state(12, 1e4, DVec3::X, 0.004, 0.0, DVec3::new(AU, 0.0, 0.0));
        let t = Truth::of(&s);
        assert!(t.sail_angle_deg.abs() < 1e-9);
        assert!(t.adjacent_dev_max_deg < 1e-9);
        assert!(t.coplanarity_max_m < 1e-6);
        assert!((t.spin_rate_rad_s - 0.004).abs() < 1e-15);
        assert!((t.orbit_radius_m - AU).abs() < 1.0);
    }

    #[test]
    fn coning_and_attitude_of_a_tilted_sail() {
        // physics.md §1: at (1 au, 0, 0), X_o = (0,0,−1), Y_o = (0,1,0), Z_o = (1,0,0).
        // α = 30°, δ = 90°: n_o = (0, sin 30°, cos 30°) = S (cos 30°, sin 30°, 0).
        let axis = DVec3::new(30f64.to_radians().cos(), 30f64.to_radians().sin(), 0.0);
        let s = synthetic_state(12, 1e4, axis, 0.004, 0.36, DVec3::new(AU, 0.0, 0.0));
        let t = Truth::of(&s);
        assert!(
            (t.sail_angle_deg - 30.0).abs() < 1e-9,
            "{}",
            t.sail_angle_deg
        );
        assert!(
            (t.clock_angle_deg - 90.0).abs() < 1e-9,
            "{}",
            t.clock_angle_deg
        );
        for i in 0..12 {
            assert!((t.coning_deg[i] - 0.36).abs() < 1e-9);
        }
        // Equal coning keeps the units in one plane, at nominal spacing.
        assert!(t.coplanarity_max_m < 1e-6);
        assert!(t.adjacent_dev_max_deg < 1e-9);
    }

    #[test]
    fn the_remote_unit_plane_tilt_is_its_angle_to_the_spin_axis() {
        // Equal coning: the units' plane stays normal to the axis.
        let axis = DVec3::new(0.6, 0.8, 0.0);
        let s = synthetic_state(12, 1e4, axis, 0.004, 0.5, DVec3::new(AU, 0.0, 0.0));
        assert!(Truth::of(&s).ru_plane_tilt_deg.unwrap() < 1e-9);
        // The units turned by 0.7° about an axis in their plane, the spin axis kept.
        let in_plane = axis.any_orthonormal_vector();
        let turn = glam::DQuat::from_axis_angle(in_plane, 0.7f64.to_radians());
        let mut tilted = s;
        for r in tilted.ru_pos_rel_hub_m[..12].iter_mut() {
            *r = turn.mul_vec3(DVec3::from_array(*r)).to_array();
        }
        let tilt = Truth::of(&tilted).ru_plane_tilt_deg.unwrap();
        assert!((tilt - 0.7).abs() < 1e-9, "{tilt}");
        // Units on a line fit no plane.
        let mut line = s;
        for (i, r) in line.ru_pos_rel_hub_m[..12].iter_mut().enumerate() {
            *r = (in_plane * (i as f64 * 100.0)).to_array();
        }
        assert_eq!(Truth::of(&line).ru_plane_tilt_deg, None);
    }

    #[test]
    fn a_displaced_unit_shows_in_spacing_and_coplanarity() {
        let mut s = synthetic_state(12, 1e4, DVec3::X, 0.004, 0.0, DVec3::new(AU, 0.0, 0.0));
        // Lift unit 3 by 10 m along the axis and turn unit 5 by 1° in the plane.
        s.ru_pos_rel_hub_m[2][0] += 10.0;
        let r = DVec3::from_array(s.ru_pos_rel_hub_m[4]);
        s.ru_pos_rel_hub_m[4] = glam::DQuat::from_axis_angle(DVec3::X, 1f64.to_radians())
            .mul_vec3(r)
            .to_array();
        let t = Truth::of(&s);
        assert!(
            (t.adjacent_dev_max_deg - 1.0).abs() < 1e-6,
            "{}",
            t.adjacent_dev_max_deg
        );
        // Mean height 10/12 m; unit 3 is 10 − 10/12 from it.
        assert!((t.coplanarity_max_m - (10.0 - 10.0 / 12.0)).abs() < 1e-6);
    }
}
