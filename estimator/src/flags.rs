//! Which remote units the estimator leaves out: units with no reading, and units whose
//! reading is inconsistent with the others' geometry (a biased position sensor).
//!
//! The test statistic of unit i, over the units still trusted, is the larger of
//! - its distance from the least-squares plane through the *other* trusted units (the spin
//!   plane without it), m, and
//! - the difference between its distance from the hub and the median of the trusted units'
//!   distances, m.
//!
//! The unit with the largest statistic is flagged when it exceeds the threshold, and the
//! test is repeated without it (so two biased units are found one after the other), while at
//! least four units are trusted (with three, the plane through the others is a line).
//!
//! The threshold, unless configured, is [`AUTO_THRESHOLD_FRACTION`] of the median radius
//! plus [`NOISE_SIGMAS`] standard deviations of the configured read noise. Why: the spin
//! plane of a healthy sail holds its units within 14 m on the 10 km default sail in the
//! hardest shipped case (voltage-modulated SMC, docs/scenarios.md; 3e-7 m without
//! propulsion), 1.4e-3 of the radius, and its tethers stretch alike (equal radii); 3e-3 R
//! (30 m at 10 km) leaves a factor two over that. An undetected out-of-plane bias of that
//! size on a unit of the three-point triple (unit 120° apart, the triangle's height 1.5 R)
//! tilts the axis by at most 3e-3 / 1.5 rad = 0.11°, a tenth of the 1° bands the shipped
//! scenarios assert. Six standard deviations of Gaussian noise give a false flag in about
//! 2e-9 of the reads: with 12 units and two components, one in 20 days at 10 Hz.
//!
//! What it cannot see: a bias along the unit's orbit in the spin plane (tangential) changes
//! its radius only by b²/2R, so up to √(2 R threshold) (775 m at 10 km) it passes; it does
//! not tilt the axis (it stays in the plane) but shifts the unit's phase (ψ when it is unit 1,
//! and two adjacent angles). A bias common to every unit looks like a moved hub. With half
//! the units or more biased alike, the median and the plane are theirs. Below the threshold
//! nothing is flagged, by design.

use esail_bus::MAX_MAIN_TETHERS;
use esail_geometry::math::DVec3;
use esail_geometry::shape;

/// The automatic threshold as a fraction of the median remote-unit radius.
pub const AUTO_THRESHOLD_FRACTION: f64 = 3e-3;
/// Standard deviations of the read noise added to the threshold.
pub const NOISE_SIGMAS: f64 = 6.0;

/// Bit of unit `i` (0-based) in a unit mask.
pub(crate) fn bit(i: usize) -> u64 {
    1u64 << i
}

/// The flag threshold, m, for these positions: `configured` if given, else
/// [`AUTO_THRESHOLD_FRACTION`] of the median radius of the units not in `skip`; plus
/// [`NOISE_SIGMAS`] × `noise_std_m`.
pub(crate) fn threshold_m(
    pos: &[DVec3],
    skip: u64,
    configured: Option<f64>,
    noise_std_m: f64,
) -> f64 {
    let base = configured.unwrap_or_else(|| AUTO_THRESHOLD_FRACTION * median_radius(pos, skip));
    base + NOISE_SIGMAS * noise_std_m
}

/// Median distance from the hub of the units not in `skip`, m (0 with none).
fn median_radius(pos: &[DVec3], skip: u64) -> f64 {
    let mut radii = [0.0; MAX_MAIN_TETHERS];
    let mut n = 0;
    for (i, p) in pos.iter().enumerate() {
        if skip & bit(i) == 0 {
            radii[n] = p.length();
            n += 1;
        }
    }
    let r = &mut radii[..n];
    r.sort_unstable_by(f64::total_cmp);
    match n {
        0 => 0.0,
        _ if n % 2 == 1 => r[n / 2],
        _ => 0.5 * (r[n / 2 - 1] + r[n / 2]),
    }
}

/// The test statistic of unit `i` against the units not in `skip` (i itself among them), m:
/// the larger of its distance from the plane through the others and its radius's difference
/// from their median. Infinite when the others define no plane.
pub(crate) fn statistic_m(pos: &[DVec3], skip: u64, i: usize, median_radius_m: f64) -> f64 {
    let mut others = [DVec3::ZERO; MAX_MAIN_TETHERS];
    let mut n = 0;
    for (j, p) in pos.iter().enumerate() {
        if j != i && skip & bit(j) == 0 {
            others[n] = *p;
            n += 1;
        }
    }
    let radial = (pos[i].length() - median_radius_m).abs();
    match shape::fit_plane(&others[..n], DVec3::ZERO) {
        Some(plane) => plane.signed_distance(pos[i]).abs().max(radial),
        None => f64::INFINITY,
    }
}

/// The units to leave out: `missing` (no reading) and those the statistic flags above
/// `threshold_m`, found one at a time (largest first) while at least four units are trusted.
pub(crate) fn flag_units(pos: &[DVec3], missing: u64, threshold: f64) -> u64 {
    let mut flagged = missing;
    loop {
        let trusted = (0..pos.len()).filter(|&i| flagged & bit(i) == 0).count();
        if trusted < 4 {
            return flagged;
        }
        let median = median_radius(pos, flagged);
        let worst = (0..pos.len())
            .filter(|&i| flagged & bit(i) == 0)
            .map(|i| (i, statistic_m(pos, flagged, i, median)))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        match worst {
            Some((i, s)) if s > threshold => flagged |= bit(i),
            _ => return flagged,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn disc(n: usize, r: f64) -> Vec<DVec3> {
        (0..n)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                DVec3::new(r * a.cos(), r * a.sin(), 0.0)
            })
            .collect()
    }

    #[test]
    fn the_median_radius_and_the_automatic_threshold() {
        let mut pos = disc(4, 100.0);
        pos[0] *= 3.0;
        assert_eq!(median_radius(&pos, 0), 100.0);
        assert_eq!(median_radius(&pos, bit(1)), 100.0);
        assert_eq!(median_radius(&pos, bit(1) | bit(2)), 200.0);
        assert_eq!(threshold_m(&pos, 0, None, 0.0), 0.3);
        assert_eq!(threshold_m(&pos, 0, Some(5.0), 0.5), 8.0);
    }

    #[test]
    fn two_biased_units_are_found_one_after_the_other() {
        let mut pos = disc(12, 1e4);
        pos[2].z += 200.0;
        pos[7] *= 1.01; // 100 m outwards
        assert_eq!(flag_units(&pos, 0, 30.0), bit(2) | bit(7));
        // With three units left, nothing more can be tested.
        let missing = (0..12).filter(|&i| i > 2).fold(0, |m, i| m | bit(i));
        assert_eq!(flag_units(&pos, missing, 30.0), missing);
    }
}
