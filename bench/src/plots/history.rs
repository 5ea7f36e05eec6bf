//! Time histories kept in memory for the plots, decimated so that a day-long run holds at most a
//! few thousand points per series.

use crate::metrics::truth::Truth;
use crate::scenario::SetpointDeg;
use esail_bus::PlantState;
use glam::DVec3;

/// Most points kept per series; past twice this, every other point is dropped.
const MAX_POINTS: usize = 2000;

/// One sampled instant.
#[derive(Debug, Clone)]
pub struct HistoryPoint {
    /// Simulated time, s.
    pub t_s: f64,
    /// True sail angle, degrees.
    pub sail_angle_deg: f64,
    /// Setpoint sail angle, degrees.
    pub sail_setpoint_deg: f64,
    /// True clock angle, degrees.
    pub clock_angle_deg: f64,
    /// Setpoint clock angle, degrees.
    pub clock_setpoint_deg: f64,
    /// True spin rate, rad/s.
    pub spin_rate_rad_s: f64,
    /// Setpoint spin rate, rad/s.
    pub spin_setpoint_rad_s: f64,
    /// The rigid hub's spin rate about its axis, rad/s, and its nutation, degrees (`None`
    /// without a rigid hub).
    pub hub: Option<(f64, f64)>,
    /// Coning angle per tether, degrees.
    pub coning_deg: Vec<f64>,
    /// Root tension per main tether, N.
    pub tension_main_n: Vec<f64>,
    /// Applied voltage per tether, kV.
    pub voltage_kv: Vec<f64>,
    /// Applied thrust magnitude per remote unit, mN.
    pub thrust_mn: Vec<f64>,
    /// What the deployment plots read (`None` without a rigid hub).
    pub deployment: Option<super::deployment::DeploymentPoint>,
}

/// The decimated history of a run.
#[derive(Debug, Clone, Default)]
pub struct History {
    /// The points, in time order.
    pub points: Vec<HistoryPoint>,
    stride: u64,
    seen: u64,
}

impl History {
    /// An empty history.
    pub fn new() -> Self {
        History {
            points: Vec::new(),
            stride: 1,
            seen: 0,
        }
    }

    /// Offer one state; kept when it falls on the current stride.
    pub fn offer(&mut self, s: &PlantState, t: &Truth, setpoint: &SetpointDeg) {
        let k = self.seen;
        self.seen += 1;
        if !k.is_multiple_of(self.stride) {
            return;
        }
        let n = t.n_main;
        self.points.push(HistoryPoint {
            t_s: s.header.sim_time_s,
            sail_angle_deg: t.sail_angle_deg,
            sail_setpoint_deg: setpoint.sail_angle_deg,
            clock_angle_deg: t.clock_angle_deg,
            clock_setpoint_deg: setpoint.clock_angle_deg,
            spin_rate_rad_s: t.spin_rate_rad_s,
            spin_setpoint_rad_s: setpoint.spin_rate_rad_s,
            hub: (s.rigid_hub == 1).then(|| {
                (
                    s.hub_angular_velocity_hub_rad_s[2],
                    s.nutation_rad.to_degrees(),
                )
            }),
            coning_deg: t.coning_deg[..n].to_vec(),
            tension_main_n: s.tension_main_root_n[..n].to_vec(),
            voltage_kv: s.voltage_applied_v[..n].iter().map(|v| v / 1e3).collect(),
            thrust_mn: s.ru_force_applied_n[..n]
                .iter()
                .map(|f| DVec3::from_array(*f).length() * 1e3)
                .collect(),
            deployment: (s.rigid_hub == 1).then(|| super::deployment::DeploymentPoint::of(s)),
        });
        if self.points.len() >= 2 * MAX_POINTS {
            let mut i = 0;
            self.points.retain(|_| {
                i += 1;
                i % 2 == 1
            });
            self.stride *= 2;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::truth::synthetic_state;

    #[test]
    fn a_long_run_is_decimated_evenly() {
        let mut h = History::new();
        let sp = SetpointDeg {
            sail_angle_deg: 0.0,
            clock_angle_deg: 0.0,
            spin_rate_rad_s: 0.004,
        };
        let mut s = synthetic_state(12, 1e4, DVec3::X, 0.004, 0.0, DVec3::new(1.5e11, 0.0, 0.0));
        for k in 0..100_000u64 {
            s.header.sim_time_s = k as f64;
            let t = Truth::of(&s);
            h.offer(&s, &t, &sp);
        }
        assert!(h.points.len() <= 2 * MAX_POINTS && h.points.len() >= MAX_POINTS / 2);
        let dt: Vec<f64> = h.points.windows(2).map(|w| w[1].t_s - w[0].t_s).collect();
        assert!(dt.iter().all(|&d| d == dt[0]), "uneven spacing");
        assert_eq!(h.points[0].t_s, 0.0);
    }
}
