//! The reference orbit: a point moving under the Sun's gravity alone, whose heliocentric
//! state is carried in double-f64 (compensated) sums so that 24 h of 0.01 s steps add no
//! round-off drift to the 1.5e11 m position (physics.md "Numerical precision").

use crate::math::{DVec3, MU_SUN_M3_S2};

/// A heliocentric position or velocity as an unevaluated sum hi + lo (|lo| ≤ ulp(hi)/2).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DoubleVec3 {
    /// Leading part.
    pub hi: DVec3,
    /// Round-off remainder.
    pub lo: DVec3,
}

impl DoubleVec3 {
    /// From one f64 vector.
    pub fn new(v: DVec3) -> DoubleVec3 {
        DoubleVec3 {
            hi: v,
            lo: DVec3::ZERO,
        }
    }

    /// hi + lo rounded to f64.
    pub fn value(&self) -> DVec3 {
        self.hi + self.lo
    }

    /// Add an f64 increment exactly (two-sum), renormalised.
    pub fn add(&mut self, d: DVec3) {
        let two_sum = |a: f64, b: f64| {
            let s = a + b;
            let bb = s - a;
            (s, (a - (s - bb)) + (b - bb))
        };
        let (x, ex) = two_sum(self.hi.x, d.x);
        let (y, ey) = two_sum(self.hi.y, d.y);
        let (z, ez) = two_sum(self.hi.z, d.z);
        let lo = self.lo + DVec3::new(ex, ey, ez);
        let (x, ex) = two_sum(x, lo.x);
        let (y, ey) = two_sum(y, lo.y);
        let (z, ez) = two_sum(z, lo.z);
        self.hi = DVec3::new(x, y, z);
        self.lo = DVec3::new(ex, ey, ez);
    }

    /// self + d as f64 (a stage value).
    pub fn plus(&self, d: DVec3) -> DVec3 {
        self.hi + (self.lo + d)
    }
}

/// Heliocentric state of the reference point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReferenceOrbit {
    /// Position, m.
    pub pos_m: DoubleVec3,
    /// Velocity, m/s.
    pub vel_m_s: DoubleVec3,
}

/// Point-mass gravity of the Sun, m/s².
pub fn sun_gravity(r_m: DVec3) -> DVec3 {
    let d2 = r_m.length_squared();
    -MU_SUN_M3_S2 * r_m / (d2 * d2.sqrt())
}

impl ReferenceOrbit {
    /// One classical RK4 step of dt for the reference alone; returns the stage positions
    /// (t, t+dt/2, t+dt/2, t+dt) so the nodes use the same reference at each stage.
    pub fn rk4_stage_positions(&self, dt_s: f64) -> ([DVec3; 4], ReferenceOrbit) {
        let v0 = self.vel_m_s.value();
        let r1 = self.pos_m.value();
        let a1 = sun_gravity(r1);
        // Stage velocities are v0 + dv_k: keep the small dv_k apart from the large v0.
        let dv2 = 0.5 * dt_s * a1;
        let r2 = self.pos_m.plus(0.5 * dt_s * v0);
        let a2 = sun_gravity(r2);
        let dv3 = 0.5 * dt_s * a2;
        let r3 = self.pos_m.plus(0.5 * dt_s * (v0 + dv2));
        let a3 = sun_gravity(r3);
        let dv4 = dt_s * a3;
        let r4 = self.pos_m.plus(dt_s * (v0 + dv3));
        let a4 = sun_gravity(r4);
        let mut next = *self;
        next.pos_m.add(dt_s * v0);
        next.pos_m.add(dt_s / 6.0 * (2.0 * dv2 + 2.0 * dv3 + dv4));
        next.vel_m_s
            .add(dt_s / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4));
        ([r1, r2, r3, r4], next)
    }

    /// Move the reference by (dx, dv) (re-centring on the hub).
    pub fn shift(&mut self, dx_m: DVec3, dv_m_s: DVec3) {
        self.pos_m.add(dx_m);
        self.vel_m_s.add(dv_m_s);
    }
}
