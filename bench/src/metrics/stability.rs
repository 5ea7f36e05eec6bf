//! Stability metrics from the plant's true state: shape, tensions, slack, spin rate, drifts.

use super::truth::Truth;
use esail_bus::PlantState;
use glam::DVec3;

/// Extremes and drifts over the states seen.
#[derive(Debug, Clone, Default)]
pub struct StabilityMetrics {
    states: u64,
    adjacent_dev_max_deg: f64,
    coplanarity_max_m: f64,
    ru_plane_tilt_last_deg: Option<f64>,
    ru_plane_tilt_max_deg: Option<f64>,
    coning_sum_deg: f64,
    coning_count: u64,
    coning_min_deg: Option<f64>,
    coning_max_deg: Option<f64>,
    tension_main_min_n: Option<f64>,
    tension_main_max_n: Option<f64>,
    tension_aux_min_n: Option<f64>,
    slack_events: u64,
    slack_elements_max: u32,
    spin_rate_first: Option<f64>,
    spin_rate_last: Option<f64>,
    spin_rate_dev_max: f64,
    orbit_radius_first: Option<f64>,
    orbit_radius_dev_max_m: f64,
    energy_first: Option<f64>,
    energy_drift_rel: f64,
    momentum_first: Option<DVec3>,
    momentum_drift_rel: f64,
}

fn min_opt(a: Option<f64>, b: f64) -> Option<f64> {
    Some(a.map_or(b, |a| a.min(b)))
}

fn max_opt(a: Option<f64>, b: f64) -> Option<f64> {
    Some(a.map_or(b, |a| a.max(b)))
}

impl StabilityMetrics {
    /// One state and its truth.
    pub fn on_state(&mut self, s: &PlantState, t: &Truth, has_aux: bool) {
        self.states += 1;
        let n = t.n_main;
        self.adjacent_dev_max_deg = self.adjacent_dev_max_deg.max(t.adjacent_dev_max_deg);
        self.coplanarity_max_m = self.coplanarity_max_m.max(t.coplanarity_max_m);
        if let Some(tilt) = t.ru_plane_tilt_deg {
            self.ru_plane_tilt_max_deg = max_opt(self.ru_plane_tilt_max_deg, tilt);
        }
        self.ru_plane_tilt_last_deg = t.ru_plane_tilt_deg;
        for &c in &t.coning_deg[..n] {
            self.coning_sum_deg += c;
            self.coning_min_deg = min_opt(self.coning_min_deg, c);
            self.coning_max_deg = max_opt(self.coning_max_deg, c);
        }
        self.coning_count += n as u64;
        for &tension in &s.tension_main_root_n[..n] {
            self.tension_main_min_n = min_opt(self.tension_main_min_n, tension);
            self.tension_main_max_n = max_opt(self.tension_main_max_n, tension);
        }
        if has_aux {
            for &tension in &s.tension_aux_n[..n] {
                self.tension_aux_min_n = min_opt(self.tension_aux_min_n, tension);
            }
        }
        if s.slack_elements > 0 {
            self.slack_events += 1;
        }
        self.slack_elements_max = self.slack_elements_max.max(s.slack_elements);
        let spin0 = *self.spin_rate_first.get_or_insert(t.spin_rate_rad_s);
        self.spin_rate_dev_max = self
            .spin_rate_dev_max
            .max((t.spin_rate_rad_s - spin0).abs());
        self.spin_rate_last = Some(t.spin_rate_rad_s);
        let r0 = *self.orbit_radius_first.get_or_insert(t.orbit_radius_m);
        self.orbit_radius_dev_max_m = self
            .orbit_radius_dev_max_m
            .max((t.orbit_radius_m - r0).abs());
        let e0 = *self.energy_first.get_or_insert(s.energy_internal_j);
        if e0 != 0.0 {
            let drift = ((s.energy_internal_j - e0) / e0).abs();
            self.energy_drift_rel = self.energy_drift_rel.max(drift);
        }
        let l = DVec3::from_array(s.angular_momentum_internal_nms);
        let l0 = *self.momentum_first.get_or_insert(l);
        if l0.length() > 0.0 {
            let drift = (l - l0).length() / l0.length();
            self.momentum_drift_rel = self.momentum_drift_rel.max(drift);
        }
    }

    /// `(key, value)` for every `stability.*` metric.
    pub fn values(&self) -> Vec<(&'static str, Option<f64>)> {
        let seen = self.states > 0;
        let some = |v: f64| seen.then_some(v);
        vec![
            (
                "stability.adjacent_dev_max_deg",
                some(self.adjacent_dev_max_deg),
            ),
            ("stability.coplanarity_max_m", some(self.coplanarity_max_m)),
            ("stability.ru_plane_tilt_deg", self.ru_plane_tilt_last_deg),
            (
                "stability.ru_plane_tilt_max_deg",
                self.ru_plane_tilt_max_deg,
            ),
            (
                "stability.coning_mean_deg",
                (self.coning_count > 0).then(|| self.coning_sum_deg / self.coning_count as f64),
            ),
            ("stability.coning_min_deg", self.coning_min_deg),
            ("stability.coning_max_deg", self.coning_max_deg),
            ("stability.tension_main_min_n", self.tension_main_min_n),
            ("stability.tension_main_max_n", self.tension_main_max_n),
            ("stability.tension_aux_min_n", self.tension_aux_min_n),
            ("stability.slack_events", some(self.slack_events as f64)),
            (
                "stability.slack_elements_max",
                some(f64::from(self.slack_elements_max)),
            ),
            ("stability.spin_rate_rad_s", self.spin_rate_last),
            (
                "stability.spin_rate_dev_max_rad_s",
                some(self.spin_rate_dev_max),
            ),
            (
                "stability.orbit_radius_dev_max_m",
                some(self.orbit_radius_dev_max_m),
            ),
            ("stability.energy_drift_rel", some(self.energy_drift_rel)),
            (
                "stability.momentum_drift_rel",
                some(self.momentum_drift_rel),
            ),
        ]
    }
}
