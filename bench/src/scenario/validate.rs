//! Checks of the values of a parsed scenario against each other and against the sail.

use super::{
    CrashPolicy, EstimatorMethod, EventAction, SailFacts, Scenario, ScenarioError, TargetProcess,
    TimedEvent, TimingMode, TimingStream,
};
use crate::report::keys;
use esail_bus::faults::{FaultKind, MAX_HELD_SAMPLES};

/// Most timed events one scenario may send (the control service keeps 64; see
/// docs/architecture.md, "Requests from the bench").
pub const MAX_TIMED_EVENTS: usize = 48;

impl Scenario {
    /// Check every value; the first problem is returned, naming its key.
    pub fn validate(&self, sail: &SailFacts) -> Result<(), ScenarioError> {
        let f = self.file.as_path();
        let bad = |key: &str, expected: &str, found: String| {
            Err(ScenarioError::invalid(f, key, expected, found))
        };
        if !(self.duration_s.is_finite() && self.duration_s > 0.0) {
            return bad(
                "duration-s",
                "a positive time, s",
                self.duration_s.to_string(),
            );
        }
        if !(self.rtf.is_finite() && self.rtf > 0.0) {
            return bad("rtf", "a positive real-time factor", self.rtf.to_string());
        }
        if self.steps_per_control_tick(sail.plant_rate_hz).is_none() {
            return bad(
                "control-hz",
                &format!("a divisor of the plant rate {} Hz", sail.plant_rate_hz),
                self.control_hz.to_string(),
            );
        }
        if self.actuation_delay_ticks > 1000 {
            return bad(
                "actuation-delay-ticks",
                "at most 1000 control ticks",
                self.actuation_delay_ticks.to_string(),
            );
        }
        if !(self.plant.watchdog_s.is_finite() && self.plant.watchdog_s > 0.0) {
            return bad(
                "plant.watchdog-s",
                "a positive time, s",
                self.plant.watchdog_s.to_string(),
            );
        }
        for (key, prio) in [
            ("plant.fifo-priority", self.plant.fifo_priority),
            ("estimator.fifo-priority", self.estimator.fifo_priority),
            ("controller.fifo-priority", self.controller.fifo_priority),
        ] {
            if let Some(p) = prio
                && !(1..=99).contains(&p)
            {
                return bad(key, "a priority 1..=99", p.to_string());
            }
        }
        self.validate_estimator(sail)?;
        if self.controller.command.is_none() && self.controller.law.trim().is_empty() {
            return bad(
                "controller.law",
                "a law name (or a `command`)",
                "none".into(),
            );
        }
        for (key, command) in [
            ("controller.command", &self.controller.command),
            ("estimator.command", &self.estimator.command),
        ] {
            if let Some(c) = command
                && c.first().is_none_or(|p| p.trim().is_empty())
            {
                return bad(key, "a program and its arguments", format!("{c:?}"));
            }
        }
        let sp = self.initial_setpoint();
        if ![sp.sail_angle_deg, sp.clock_angle_deg, sp.spin_rate_rad_s]
            .iter()
            .all(|v| v.is_finite())
        {
            return bad(
                "controller",
                "finite setpoint angles and spin rate",
                format!("{sp:?}"),
            );
        }
        let cal = &self.calibration;
        if !(cal.duration_s.is_finite() && cal.duration_s > 0.0) {
            return bad(
                "calibration.duration-s",
                "a positive wall time, s",
                cal.duration_s.to_string(),
            );
        }
        if !(cal.tick_hz.is_finite() && cal.tick_hz > 0.0 && cal.tick_hz <= 100_000.0) {
            return bad(
                "calibration.tick-hz",
                "a rate in (0, 100000] Hz",
                cal.tick_hz.to_string(),
            );
        }
        if self.record.state_every == 0 {
            return bad("record.state-every", "at least 1", "0".into());
        }
        if !(self.metrics.settle_band_deg.is_finite() && self.metrics.settle_band_deg > 0.0) {
            return bad(
                "metrics.settle-band-deg",
                "a positive angle, degrees",
                self.metrics.settle_band_deg.to_string(),
            );
        }
        if self.on_crash == CrashPolicy::Restart && self.mode == TimingMode::Lockstep {
            return bad(
                "on-crash",
                "`fail` in lockstep mode (the plant waits for every command, so a restarted \
                 process cannot pick up the run)",
                "restart".into(),
            );
        }
        self.validate_events(sail)?;
        self.validate_assertions()
    }

    fn validate_estimator(&self, sail: &SailFacts) -> Result<(), ScenarioError> {
        let est = &self.estimator;
        let f = self.file.as_path();
        let units = est.resolved_units(sail.n_main);
        if let Some(&u) = units.iter().find(|&&u| u == 0 || u > sail.n_main) {
            return Err(ScenarioError::invalid(
                f,
                "estimator.units",
                format!("remote unit numbers in 1..={}", sail.n_main),
                u,
            ));
        }
        let mut distinct = units.clone();
        distinct.sort_unstable();
        distinct.dedup();
        if est.method == EstimatorMethod::ThreePoint && (units.len() != 3 || distinct.len() != 3) {
            return Err(ScenarioError::invalid(
                f,
                "estimator.units",
                "three distinct remote units for `three-point`",
                format!("{units:?}"),
            ));
        }
        if !(est.noise_std_m.is_finite() && est.noise_std_m >= 0.0) {
            return Err(ScenarioError::invalid(
                f,
                "estimator.noise-std-m",
                "a standard deviation >= 0, m",
                est.noise_std_m,
            ));
        }
        if let Some(t) = est.flag_threshold_m
            && !(t.is_finite() && t > 0.0)
        {
            return Err(ScenarioError::invalid(
                f,
                "estimator.flag-threshold-m",
                "a distance > 0, m",
                t,
            ));
        }
        Ok(())
    }

    fn validate_events(&self, sail: &SailFacts) -> Result<(), ScenarioError> {
        let f = self.file.as_path();
        let mut timed = 0;
        // Events were sorted by time; report them by their order in the sorted timeline.
        for (i, ev) in self.events.iter().enumerate() {
            let key = |k: &str| format!("event[{i}] ({}).{k}", ev.action.kind_name());
            if !(ev.at_s.is_finite() && ev.at_s >= 0.0 && ev.at_s <= self.duration_s) {
                return Err(ScenarioError::invalid(
                    f,
                    key("at-s"),
                    format!("a time in [0, duration-s = {}] s", self.duration_s),
                    ev.at_s,
                ));
            }
            if let Some(until) = ev.until_s {
                if !ev.action.is_window() {
                    return Err(ScenarioError::invalid(
                        f,
                        key("until-s"),
                        "no until-s or duration-s: only delay, jitter, drop, stale, \
                         slow-compute, cpu-hog, position-bias and position-dropout last a \
                         window",
                        until,
                    ));
                }
                if !(until.is_finite() && until > ev.at_s) {
                    return Err(ScenarioError::invalid(
                        f,
                        key("until-s"),
                        format!("an end after at-s = {} s (duration-s > 0)", ev.at_s),
                        until,
                    ));
                }
            }
            let n = sail.n_main;
            match ev.action {
                EventAction::Setpoint {
                    sail_angle_deg,
                    clock_angle_deg,
                    spin_rate_rad_s,
                } => {
                    let given = [sail_angle_deg, clock_angle_deg, spin_rate_rad_s];
                    if given.iter().all(Option::is_none) {
                        return Err(ScenarioError::invalid(
                            f,
                            key("sail-angle-deg"),
                            "at least one of sail-angle-deg, clock-angle-deg, spin-rate-rad-s",
                            "none",
                        ));
                    }
                    if let Some(v) = given.iter().flatten().find(|v| !v.is_finite()) {
                        return Err(ScenarioError::invalid(f, key("*"), "finite values", v));
                    }
                }
                EventAction::SolarWind { speed_km_s } => {
                    if !(speed_km_s.is_finite() && speed_km_s >= 0.0) {
                        return Err(ScenarioError::invalid(
                            f,
                            key("speed-km-s"),
                            "a speed >= 0, km/s",
                            speed_km_s,
                        ));
                    }
                }
                EventAction::VoltageStuck { tether, voltage_kv } => {
                    if tether == 0 || tether > n {
                        return Err(ScenarioError::invalid(
                            f,
                            key("tether"),
                            format!("a tether number in 1..={n}"),
                            tether,
                        ));
                    }
                    let limit_kv = sail.voltage_limit_v / 1e3;
                    if !(voltage_kv.is_finite() && (0.0..=limit_kv).contains(&voltage_kv)) {
                        return Err(ScenarioError::invalid(
                            f,
                            key("voltage-kv"),
                            format!("a voltage in [0, {limit_kv}] kV"),
                            voltage_kv,
                        ));
                    }
                }
                EventAction::TetherCut { tether, element } => {
                    if tether == 0 || tether > n {
                        return Err(ScenarioError::invalid(
                            f,
                            key("tether"),
                            format!("a tether number in 1..={n}"),
                            tether,
                        ));
                    }
                    let per = sail.elements_per_main;
                    if element == 0 || element > per {
                        return Err(ScenarioError::invalid(
                            f,
                            key("element"),
                            format!("an element number from the hub in 1..={per}"),
                            element,
                        ));
                    }
                    if sail.model != "npfem" {
                        return Err(ScenarioError::invalid(
                            f,
                            key("kind"),
                            "an event the sail's model can take (tether-cut needs model = \"npfem\")",
                            format!("tether-cut on model = {:?}", sail.model),
                        ));
                    }
                }
                EventAction::PositionBias { unit, bias_m } => {
                    self.validate_position_unit(ev, unit, n, &key)?;
                    if !(bias_m.iter().all(|b| b.is_finite())) {
                        return Err(ScenarioError::invalid(
                            f,
                            key("bias-m"),
                            "three finite offsets, m (S axes)",
                            format!("{bias_m:?}"),
                        ));
                    }
                }
                EventAction::PositionDropout { unit } => {
                    self.validate_position_unit(ev, unit, n, &key)?;
                }
                EventAction::ThrusterFailed { unit } => {
                    if unit == 0 || unit > n {
                        return Err(ScenarioError::invalid(
                            f,
                            key("unit"),
                            format!("a remote unit number in 1..={n}"),
                            unit,
                        ));
                    }
                }
                EventAction::Delay { .. }
                | EventAction::Jitter { .. }
                | EventAction::Drop { .. }
                | EventAction::Stale { .. } => self.validate_stream_fault(ev, &key)?,
                EventAction::SlowCompute { .. } => {
                    if let Some(Err((k, expected, found))) = ev.action.slow_compute() {
                        return Err(ScenarioError::invalid(f, key(&k), expected, found));
                    }
                    self.refuse_own_process(ev, &key)?;
                }
                EventAction::CpuHog { .. } => {
                    if self.mode == TimingMode::Lockstep {
                        return Err(ScenarioError::invalid(
                            f,
                            key("kind"),
                            "an event that changes outputs: in lockstep a busy CPU only slows \
                             the run down, so cpu-hog needs mode = \"realtime\"",
                            "\"cpu-hog\"",
                        ));
                    }
                }
                EventAction::ClearFaults => {}
                EventAction::Kill { .. }
                | EventAction::Pause { .. }
                | EventAction::Resume { .. }
                | EventAction::Restart { .. } => {
                    if self.mode == TimingMode::Lockstep {
                        return Err(ScenarioError::invalid(
                            f,
                            key("kind"),
                            "an event the processes apply: in lockstep the plant waits for \
                             every command, so killing, pausing or restarting a process needs \
                             mode = \"realtime\"",
                            ev.action.kind_name(),
                        ));
                    }
                }
            }
            if ev.action.process_action().is_none()
                && !matches!(ev.action, EventAction::CpuHog { .. })
            {
                timed += 1;
            }
        }
        if timed > MAX_TIMED_EVENTS {
            return Err(ScenarioError::invalid(
                f,
                "event",
                format!("at most {MAX_TIMED_EVENTS} events applied by the processes"),
                timed,
            ));
        }
        Ok(())
    }

    /// A delay, jitter, drop or stale event: its keys, and that its stream's receiver is one
    /// of ours (lockstep delays must fit the receiver's pool of held samples).
    fn validate_stream_fault(
        &self,
        ev: &TimedEvent,
        key: &dyn Fn(&str) -> String,
    ) -> Result<(), ScenarioError> {
        let f = self.file.as_path();
        let (_, kind) = match ev.action.stream_fault() {
            Some(Ok(fault)) => fault,
            Some(Err((k, expected, found))) => {
                return Err(ScenarioError::invalid(f, key(&k), expected, found));
            }
            None => return Ok(()),
        };
        if let FaultKind::Delay { delay_ms } = kind {
            if !(delay_ms.is_finite() && (0.0..=60_000.0).contains(&delay_ms)) {
                return Err(ScenarioError::invalid(
                    f,
                    key("delay-ms"),
                    "a delay in [0, 60000] ms",
                    delay_ms,
                ));
            }
            let ticks = (delay_ms * 1e-3 * self.control_hz).ceil();
            if self.mode == TimingMode::Lockstep && ticks > MAX_HELD_SAMPLES as f64 {
                return Err(ScenarioError::invalid(
                    f,
                    key("delay-ms"),
                    format!(
                        "at most {MAX_HELD_SAMPLES} control ticks of delay in lockstep \
                         ({} ms at control-hz = {})",
                        MAX_HELD_SAMPLES as f64 * 1e3 / self.control_hz,
                        self.control_hz
                    ),
                    delay_ms,
                ));
            }
        }
        self.refuse_own_process(ev, key)
    }

    /// The unit of a position fault, and that the estimator is ours (a position fault is
    /// applied where esail-estimator reads the positions).
    fn validate_position_unit(
        &self,
        ev: &TimedEvent,
        unit: u32,
        n: u32,
        key: &dyn Fn(&str) -> String,
    ) -> Result<(), ScenarioError> {
        if unit == 0 || unit > n {
            return Err(ScenarioError::invalid(
                self.file.as_path(),
                key("unit"),
                format!("a remote unit number in 1..={n}"),
                unit,
            ));
        }
        self.refuse_own_process(ev, key)
    }

    /// Faults realised by esail-estimator or esail-controller cannot act on a process of the
    /// user's own, which knows nothing of them.
    fn refuse_own_process(
        &self,
        ev: &TimedEvent,
        key: &dyn Fn(&str) -> String,
    ) -> Result<(), ScenarioError> {
        let own = match ev.action {
            EventAction::SlowCompute {
                process: TargetProcess::Estimator,
                ..
            }
            | EventAction::Delay {
                stream: TimingStream::State,
                ..
            }
            | EventAction::Jitter {
                stream: TimingStream::State,
                ..
            }
            | EventAction::Drop {
                stream: TimingStream::State,
                ..
            }
            | EventAction::Stale {
                stream: TimingStream::State,
            }
            | EventAction::PositionBias { .. }
            | EventAction::PositionDropout { .. } => {
                self.estimator.command.is_some().then_some("estimator")
            }
            EventAction::SlowCompute {
                process: TargetProcess::Controller,
                ..
            }
            | EventAction::Delay {
                stream: TimingStream::Estimate,
                ..
            }
            | EventAction::Jitter {
                stream: TimingStream::Estimate,
                ..
            }
            | EventAction::Drop {
                stream: TimingStream::Estimate,
                ..
            }
            | EventAction::Stale {
                stream: TimingStream::Estimate,
            } => self.controller.command.is_some().then_some("controller"),
            _ => None,
        };
        match own {
            Some(process) => Err(ScenarioError::invalid(
                &self.file,
                key("kind"),
                format!(
                    "a fault esail-{process} realises: [{process}] command runs a process of \
                     your own, which does not (faults on the command stream are realised by \
                     the plant and work with any controller)"
                ),
                format!("{:?}", ev.action.kind_name()),
            )),
            None => Ok(()),
        }
    }

    fn validate_assertions(&self) -> Result<(), ScenarioError> {
        let f = self.file.as_path();
        for (i, a) in self.assertions.iter().enumerate() {
            let key = |k: &str| format!("assert[{i}].{k}");
            if !keys::is_documented(&a.metric) {
                return Err(ScenarioError::invalid(
                    f,
                    key("metric"),
                    "a report key documented in docs/report.md",
                    format!("{:?}", a.metric),
                ));
            }
            if a.min.is_none() && a.max.is_none() {
                return Err(ScenarioError::invalid(
                    f,
                    key("max"),
                    "`max`, `min` or both",
                    "neither",
                ));
            }
            if let (Some(lo), Some(hi)) = (a.min, a.max)
                && lo > hi
            {
                return Err(ScenarioError::invalid(
                    f,
                    key("min"),
                    format!("min <= max = {hi}"),
                    lo,
                ));
            }
            if let Some([from, to]) = a.window_s
                && !(from.is_finite() && to.is_finite() && 0.0 <= from && from < to)
            {
                return Err(ScenarioError::invalid(
                    f,
                    key("window-s"),
                    "[from, to] with 0 <= from < to, s",
                    format!("[{from}, {to}]"),
                ));
            }
            if let Some([_, to]) = a.window_s
                && to > self.duration_s
            {
                return Err(ScenarioError::invalid(
                    f,
                    key("window-s"),
                    format!("a window ending by duration-s = {}", self.duration_s),
                    to,
                ));
            }
        }
        Ok(())
    }
}
