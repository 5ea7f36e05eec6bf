//! Shape measures of the sail from remote-unit positions relative to the hub
//! (physics.md §6, section 4.2 of the study). Pure, allocation-free: results are written
//! into caller-provided slices, one entry per remote unit.
//!
//! Positions and velocities are relative to the hub, in any one frame (S on the bus);
//! `n` is the spin axis in the same frame (unit vector).

use crate::math::{DVec3, Matrix3, SymmetricEigen};

/// Coning angle of each main tether, rad: the angle between hub → remote unit i and the
/// plane through the hub normal to `n`, positive towards +n. Writes `out[..ru_pos.len()]`.
///
/// # Panics
/// If `out` is shorter than `ru_pos`.
pub fn coning_angles(ru_pos_rel_hub_m: &[DVec3], n: DVec3, out: &mut [f64]) {
    assert!(
        out.len() >= ru_pos_rel_hub_m.len(),
        "output slice too short"
    );
    for (b, o) in ru_pos_rel_hub_m.iter().zip(out.iter_mut()) {
        let len = b.length();
        *o = if len > 0.0 {
            (b.dot(n) / len).clamp(-1.0, 1.0).asin()
        } else {
            0.0
        };
    }
}

/// Angle from main tether i to tether i+1 (cyclically) in the plane normal to `n`,
/// counter-clockwise about `n`, rad, in [0, 2π). 2π/N for an ideal sail.
///
/// # Panics
/// If `out` is shorter than `ru_pos`.
pub fn adjacent_angles(ru_pos_rel_hub_m: &[DVec3], n: DVec3, out: &mut [f64]) {
    let count = ru_pos_rel_hub_m.len();
    assert!(out.len() >= count, "output slice too short");
    for i in 0..count {
        let a = project_in_plane(ru_pos_rel_hub_m[i], n);
        let b = project_in_plane(ru_pos_rel_hub_m[(i + 1) % count], n);
        let angle = a.cross(b).dot(n).atan2(a.dot(b));
        out[i] = angle.rem_euclid(2.0 * std::f64::consts::PI);
    }
}

/// A plane through `point` with unit `normal`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// A point of the plane (the centroid of the fitted points), m.
    pub point: DVec3,
    /// Unit normal.
    pub normal: DVec3,
}

impl Plane {
    /// Signed distance of `p` from the plane, m, positive on the side of `normal`.
    pub fn signed_distance(&self, p: DVec3) -> f64 {
        (p - self.point).dot(self.normal)
    }
}

/// Least-squares plane through points (minimizes the sum of squared distances): the
/// centroid and the eigenvector of the scatter matrix with the smallest eigenvalue,
/// oriented so that `normal · orient >= 0`. `None` for fewer than 3 points or points
/// that are (nearly) collinear, so that the normal is not determined.
pub fn fit_plane(points: &[DVec3], orient: DVec3) -> Option<Plane> {
    if points.len() < 3 {
        return None;
    }
    let centroid = points.iter().copied().sum::<DVec3>() / points.len() as f64;
    let mut scatter = Matrix3::<f64>::zeros();
    for p in points {
        let d = *p - centroid;
        let d = nalgebra::Vector3::new(d.x, d.y, d.z);
        scatter += d * d.transpose();
    }
    if !scatter.iter().all(|v| v.is_finite()) {
        return None;
    }
    let eig = SymmetricEigen::new(scatter);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    // The second eigenvalue measures the spread in the plane's second direction:
    // near zero, the points lie on a line and the normal is not determined.
    let (middle, largest) = (eig.eigenvalues[order[1]], eig.eigenvalues[order[2]]);
    if !(largest > 0.0 && middle > 1e-12 * largest) {
        return None;
    }
    let v = eig.eigenvectors.column(order[0]);
    let mut normal = DVec3::new(v[0], v[1], v[2]).normalize();
    if normal.dot(orient) < 0.0 {
        normal = -normal;
    }
    Some(Plane {
        point: centroid,
        normal,
    })
}

/// Indices (0-based) of the remote units the coplanarity plane is fitted through: units
/// 1, 4, 7 and 10 (indices 0, 3, 6, 9) as in the study, or every unit when N < 10.
pub fn coplanarity_reference(n_units: usize) -> &'static [usize] {
    const STUDY: [usize; 4] = [0, 3, 6, 9];
    const ALL: [usize; 9] = [0, 1, 2, 3, 4, 5, 6, 7, 8];
    if n_units >= 10 {
        &STUDY
    } else {
        &ALL[..n_units]
    }
}

/// Coplanarity: the signed distance (m, positive towards +`n`) of each remote unit to the
/// least-squares plane through [`coplanarity_reference`] units. Returns the plane, or
/// `None` (and zeros in `out`) when the reference units do not define one.
///
/// # Panics
/// If `out` is shorter than `ru_pos`.
pub fn coplanarity(ru_pos_rel_hub_m: &[DVec3], n: DVec3, out: &mut [f64]) -> Option<Plane> {
    let count = ru_pos_rel_hub_m.len();
    assert!(out.len() >= count, "output slice too short");
    let reference = coplanarity_reference(count);
    let mut points = [DVec3::ZERO; 9];
    for (slot, &i) in points.iter_mut().zip(reference) {
        *slot = ru_pos_rel_hub_m[i];
    }
    let plane = fit_plane(&points[..reference.len()], n);
    for (b, o) in ru_pos_rel_hub_m.iter().zip(out.iter_mut()) {
        *o = plane.map_or(0.0, |p| p.signed_distance(*b));
    }
    plane
}

/// Spin rate about `n`, rad/s, from remote-unit positions and velocities relative to the
/// hub: the least-squares rate Ω = Σ (b⊥ × v)·n / Σ ‖b⊥‖², b⊥ the part of b normal to `n`
/// (for a rigid rotation about n at Ω this is exactly Ω). 0 when every b⊥ vanishes.
pub fn spin_rate(ru_pos_rel_hub_m: &[DVec3], ru_vel_rel_hub_m_s: &[DVec3], n: DVec3) -> f64 {
    let mut num = 0.0;
    let mut den = 0.0;
    for (b, v) in ru_pos_rel_hub_m.iter().zip(ru_vel_rel_hub_m_s) {
        let b_perp = project_in_plane(*b, n);
        num += b_perp.cross(*v).dot(n);
        den += b_perp.length_squared();
    }
    if den > 0.0 { num / den } else { 0.0 }
}

/// The part of `v` normal to the unit vector `n`.
pub fn project_in_plane(v: DVec3, n: DVec3) -> DVec3 {
    v - n * v.dot(n)
}
