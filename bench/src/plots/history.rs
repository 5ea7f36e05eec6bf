//! Time histories kept in memory for the plots, decimated so that a day-long run holds at most a
//! few thousand windows per series.
//!
//! The per-tether signals (coning, tension, voltage, thrust) oscillate at the spin period, far
//! faster than a multi-day run's windows, so a window does not keep one sample of them: it keeps
//! their [`Envelope`] (min, max and mean over every state in the window and every tether), and
//! the envelope of tether 1 alone. A plot of the envelopes cannot alias: every sample lies in
//! its window's band. Beside that, [`Zoom`] keeps the last three spin periods in finer windows,
//! where tether 1's own oscillation shows. The slow scalars (sail and clock angle, spin rate) are
//! the first state of each window.

use crate::metrics::truth::Truth;
use crate::scenario::SetpointDeg;
use esail_bus::PlantState;
use glam::DVec3;
use std::collections::VecDeque;

/// Most windows kept; past twice this, neighbours are merged (two windows into one).
const MAX_POINTS: usize = 2000;

/// Spin periods the zoom covers.
const ZOOM_SPIN_PERIODS: f64 = 3.0;
/// About how many windows the zoom holds.
const ZOOM_POINTS: f64 = 1000.0;
/// The spin period assumed when the sail hardly spins (s).
const FALLBACK_SPIN_PERIOD_S: f64 = 600.0;

/// Min, max and mean of a signal over a window (non-finite samples are left out).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Envelope {
    /// Smallest sample (`+inf` when empty).
    pub min: f64,
    /// Largest sample (`-inf` when empty).
    pub max: f64,
    sum: f64,
    count: u64,
}

impl Default for Envelope {
    fn default() -> Self {
        Envelope {
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            sum: 0.0,
            count: 0,
        }
    }
}

impl Envelope {
    /// The envelope of `samples`.
    pub fn of(samples: impl IntoIterator<Item = f64>) -> Self {
        let mut e = Envelope::default();
        samples.into_iter().for_each(|v| e.add(v));
        e
    }

    /// Take one sample in.
    pub fn add(&mut self, v: f64) {
        if v.is_finite() {
            self.min = self.min.min(v);
            self.max = self.max.max(v);
            self.sum += v;
            self.count += 1;
        }
    }

    /// Take another window's samples in.
    pub fn merge(&mut self, other: &Envelope) {
        self.min = self.min.min(other.min);
        self.max = self.max.max(other.max);
        self.sum += other.sum;
        self.count += other.count;
    }

    /// The mean of the samples (`None` when empty).
    pub fn mean(&self) -> Option<f64> {
        (self.count > 0).then(|| self.sum / self.count as f64)
    }

    /// Samples taken in.
    pub fn count(&self) -> u64 {
        self.count
    }
}

/// The per-tether signals of the plots, in the order of [`TetherWindow`]'s arrays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TetherSignal {
    /// Coning angle of each main tether (towards +n), degrees.
    ConingDeg,
    /// Root tension of each main tether, N.
    TensionMainN,
    /// Applied tether voltage, kV.
    VoltageKv,
    /// Applied remote-unit thrust magnitude, mN.
    ThrustMn,
}

impl TetherSignal {
    /// Every signal, in array order.
    pub const ALL: [TetherSignal; 4] = [
        TetherSignal::ConingDeg,
        TetherSignal::TensionMainN,
        TetherSignal::VoltageKv,
        TetherSignal::ThrustMn,
    ];

    fn value(self, s: &PlantState, t: &Truth, i: usize) -> f64 {
        match self {
            TetherSignal::ConingDeg => t.coning_deg[i],
            TetherSignal::TensionMainN => s.tension_main_root_n[i],
            TetherSignal::VoltageKv => s.voltage_applied_v[i] / 1e3,
            TetherSignal::ThrustMn => DVec3::from_array(s.ru_force_applied_n[i]).length() * 1e3,
        }
    }
}

/// The per-tether signals over one window of states.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TetherWindow {
    /// Simulated time of the window's first state, s.
    pub t_s: f64,
    /// Simulated time of its last state, s.
    pub t_end_s: f64,
    /// Each [`TetherSignal`] over every state of the window and every tether.
    pub all: [Envelope; 4],
    /// Each [`TetherSignal`] of tether 1 alone.
    pub first: [Envelope; 4],
}

impl TetherWindow {
    fn start(s: &PlantState, t: &Truth) -> Self {
        let mut w = TetherWindow {
            t_s: s.header.sim_time_s,
            ..Default::default()
        };
        w.add(s, t);
        w
    }

    fn add(&mut self, s: &PlantState, t: &Truth) {
        self.t_end_s = s.header.sim_time_s;
        for (k, signal) in TetherSignal::ALL.into_iter().enumerate() {
            for i in 0..t.n_main {
                let v = signal.value(s, t, i);
                self.all[k].add(v);
                if i == 0 {
                    self.first[k].add(v);
                }
            }
        }
    }

    fn merge(&mut self, later: &TetherWindow) {
        self.t_end_s = later.t_end_s;
        for k in 0..TetherSignal::ALL.len() {
            self.all[k].merge(&later.all[k]);
            self.first[k].merge(&later.first[k]);
        }
    }

    /// The middle of the window, s (where a plot draws it).
    pub fn mid_s(&self) -> f64 {
        0.5 * (self.t_s + self.t_end_s)
    }
}

/// One window of the run.
#[derive(Debug, Clone)]
pub struct HistoryPoint {
    /// Simulated time of the window's first state, s.
    pub t_s: f64,
    /// True sail angle, degrees (first state of the window, as the scalars below).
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
    /// The per-tether signals over every state of the window.
    pub tethers: TetherWindow,
    /// What the deployment plots read, first state of the window (`None` without a rigid
    /// hub).
    pub deployment: Option<super::deployment::DeploymentPoint>,
}

/// The last [`ZOOM_SPIN_PERIODS`] spin periods of a run, in windows of fixed length (about a
/// thousand of them), for a plot of one tether's oscillation.
#[derive(Debug, Clone, Default)]
pub struct Zoom {
    /// The windows, in time order.
    pub windows: VecDeque<TetherWindow>,
    /// The span kept, s (set from the first two states: their time step and the spin rate).
    pub span_s: Option<f64>,
    first: Option<(f64, f64)>,
    stride: u64,
    seen: u64,
}

impl Zoom {
    fn offer(&mut self, s: &PlantState, t: &Truth) {
        let now = s.header.sim_time_s;
        let span_s = match (self.span_s, self.first) {
            (Some(span), _) => span,
            (None, None) => {
                self.first = Some((now, t.spin_rate_rad_s));
                self.windows.push_back(TetherWindow::start(s, t));
                return;
            }
            (None, Some((t0, spin))) => {
                let period = if spin.abs() > 1e-6 {
                    std::f64::consts::TAU / spin.abs()
                } else {
                    FALLBACK_SPIN_PERIOD_S
                };
                let span = ZOOM_SPIN_PERIODS * period;
                let dt = (now - t0).max(1e-9);
                self.stride = ((span / dt / ZOOM_POINTS).ceil() as u64).max(1);
                self.span_s = Some(span);
                self.seen = 1;
                span
            }
        };
        if self.seen.is_multiple_of(self.stride) {
            self.windows.push_back(TetherWindow::start(s, t));
        } else if let Some(w) = self.windows.back_mut() {
            w.add(s, t);
        }
        self.seen += 1;
        while self.windows.front().is_some_and(|w| now - w.t_s > span_s) {
            self.windows.pop_front();
        }
    }
}

/// The decimated history of a run.
#[derive(Debug, Clone)]
pub struct History {
    /// The windows, in time order; each covers `stride` states (the last one may have fewer).
    pub points: Vec<HistoryPoint>,
    /// The end of the run in finer windows.
    pub zoom: Zoom,
    stride: u64,
    seen: u64,
}

impl Default for History {
    fn default() -> Self {
        Self::new()
    }
}

impl History {
    /// An empty history.
    pub fn new() -> Self {
        History {
            points: Vec::new(),
            zoom: Zoom::default(),
            stride: 1,
            seen: 0,
        }
    }

    /// States per window now.
    pub fn stride(&self) -> u64 {
        self.stride
    }

    /// Offer one state: it opens a window when it falls on the stride, and joins the last
    /// window otherwise.
    pub fn offer(&mut self, s: &PlantState, t: &Truth, setpoint: &SetpointDeg) {
        self.zoom.offer(s, t);
        let k = self.seen;
        self.seen += 1;
        if !k.is_multiple_of(self.stride) {
            if let Some(last) = self.points.last_mut() {
                last.tethers.add(s, t);
            }
            return;
        }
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
            tethers: TetherWindow::start(s, t),
            deployment: super::deployment::DeploymentPoint::of(s),
        });
        if self.points.len() >= 2 * MAX_POINTS {
            // Windows 2i and 2i+1 become one: states [2i·stride, (2i+2)·stride).
            let old = std::mem::take(&mut self.points);
            let mut it = old.into_iter();
            while let Some(mut first) = it.next() {
                if let Some(second) = it.next() {
                    first.tethers.merge(&second.tethers);
                }
                self.points.push(first);
            }
            self.stride *= 2;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::truth::synthetic_state;

    /// A sail whose tethers' voltages oscillate at the spin period, out of phase.
    fn oscillating(k: u64, dt_s: f64, spin: f64) -> (PlantState, Vec<f64>) {
        let mut s = synthetic_state(12, 1e4, DVec3::X, spin, 0.0, DVec3::new(1.5e11, 0.0, 0.0));
        let t = k as f64 * dt_s;
        s.header.sim_time_s = t;
        let volts: Vec<f64> = (0..12)
            .map(|i| 20e3 + 10e3 * (spin * t + i as f64 * 0.5).sin() + 37.0 * (k % 7) as f64)
            .collect();
        s.voltage_applied_v[..12].copy_from_slice(&volts);
        (s, volts)
    }

    #[test]
    fn a_long_run_is_decimated_evenly_and_every_sample_lies_in_its_window() {
        let mut h = History::new();
        let sp = SetpointDeg {
            sail_angle_deg: 0.0,
            clock_angle_deg: 0.0,
            spin_rate_rad_s: 0.004,
        };
        let mut samples = Vec::new();
        for k in 0..100_000u64 {
            let (s, volts) = oscillating(k, 1.0, 0.004);
            samples.push((s.header.sim_time_s, volts));
            h.offer(&s, &Truth::of(&s), &sp);
        }
        assert!(h.points.len() <= 2 * MAX_POINTS && h.points.len() >= MAX_POINTS / 2);
        let dt: Vec<f64> = h.points.windows(2).map(|w| w[1].t_s - w[0].t_s).collect();
        assert!(dt.iter().all(|&d| d == dt[0]), "uneven spacing");
        assert_eq!(h.points[0].t_s, 0.0);
        let v = TetherSignal::VoltageKv as usize;
        let total: u64 = h.points.iter().map(|p| p.tethers.all[v].count()).sum();
        assert_eq!(
            total,
            100_000 * 12,
            "every sample of every tether is in a window"
        );
        for (t, volts) in &samples {
            let w = h
                .points
                .iter()
                .rev()
                .find(|p| p.tethers.t_s <= *t)
                .unwrap()
                .tethers;
            assert!(w.t_end_s >= *t, "{t} s falls between windows");
            let (band, first) = (w.all[v], w.first[v]);
            for (i, kv) in volts.iter().map(|x| x / 1e3).enumerate() {
                assert!(band.min <= kv && kv <= band.max, "{kv} kV at {t} s");
                if i == 0 {
                    assert!(first.min <= kv && kv <= first.max);
                }
            }
            let mean = band.mean().unwrap();
            assert!(band.min <= mean && mean <= band.max);
            assert!(first.min >= band.min && first.max <= band.max);
        }
        // The band is as wide as the oscillation: ±10 kV across tethers, not one sample's.
        let mid = &h.points[h.points.len() / 2].tethers.all[v];
        assert!(mid.max - mid.min > 15.0, "{mid:?}");
    }

    #[test]
    fn the_zoom_keeps_the_last_three_spin_periods_in_about_a_thousand_windows() {
        let mut h = History::new();
        let sp = SetpointDeg {
            sail_angle_deg: 0.0,
            clock_angle_deg: 0.0,
            spin_rate_rad_s: 0.004,
        };
        let n = 40_000u64;
        let dt = 0.5;
        for k in 0..n {
            let (s, _) = oscillating(k, dt, 0.004);
            h.offer(&s, &Truth::of(&s), &sp);
        }
        let z = &h.zoom;
        let span = z.span_s.unwrap();
        assert!((span - 3.0 * std::f64::consts::TAU / 0.004).abs() < 1e-6);
        let last = z.windows.back().unwrap();
        let first = z.windows.front().unwrap();
        assert_eq!(last.t_end_s, (n - 1) as f64 * dt);
        assert!(last.t_end_s - first.t_s <= span + 0.5 * dt);
        assert!(last.t_end_s - first.t_s > 0.99 * span);
        assert!(
            (900..=1100).contains(&z.windows.len()),
            "{}",
            z.windows.len()
        );
        // Tether 1 alone swings through its ±10 kV within the zoom.
        let v = TetherSignal::VoltageKv as usize;
        let lo = z
            .windows
            .iter()
            .map(|w| w.first[v].min)
            .fold(f64::MAX, f64::min);
        let hi = z
            .windows
            .iter()
            .map(|w| w.first[v].max)
            .fold(f64::MIN, f64::max);
        assert!(hi - lo > 19.0, "{lo}..{hi}");
    }

    #[test]
    fn envelopes_merge_as_if_they_had_seen_every_sample() {
        let a = [3.0, -1.0, 2.5];
        let b = [10.0, f64::NAN, 0.5];
        let mut e = Envelope::of(a);
        e.merge(&Envelope::of(b));
        let all = Envelope::of(a.into_iter().chain(b));
        assert_eq!(e, all);
        assert_eq!((e.min, e.max, e.count()), (-1.0, 10.0, 5));
        assert_eq!(e.mean(), Some(15.0 / 5.0));
        assert_eq!(Envelope::default().mean(), None);
    }
}
