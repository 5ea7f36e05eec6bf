//! Closed loops on the reduced-order plant: plant → estimator → law → plant.
#![allow(dead_code)]

use esail_bus::{Command, Estimate, PlantState};
use esail_controllers::{ControlLaw, Setpoint};
use esail_estimator::{Estimator, EstimatorConfig};
use esail_plant::reduced::{ReducedPlant, ReducedPlantConfig};

/// One in-process closed loop.
pub struct Loop {
    pub plant: ReducedPlant,
    pub estimator: Estimator,
    pub law: Box<dyn ControlLaw>,
    pub state: Box<PlantState>,
    pub estimate: Box<Estimate>,
    pub command: Box<Command>,
    /// Plant steps per control tick.
    pub steps_per_tick: usize,
    pub ticks: u64,
}

impl Loop {
    pub fn new(
        plant_cfg: &ReducedPlantConfig,
        law: Box<dyn ControlLaw>,
        steps_per_tick: usize,
    ) -> Self {
        let plant = ReducedPlant::new(plant_cfg).unwrap();
        let est_cfg = EstimatorConfig {
            nominal_spin_rate_rad_s: plant_cfg.model.spin_rate_rad_s,
            ..Default::default()
        };
        Loop {
            plant,
            estimator: Estimator::new(est_cfg).unwrap(),
            law,
            state: Box::new(PlantState::zeroed()),
            estimate: Box::new(Estimate::zeroed()),
            command: Box::new(Command::zeroed()),
            steps_per_tick,
            ticks: 0,
        }
    }

    /// One control tick: publish state, estimate, compute, apply, step.
    pub fn tick(&mut self, setpoint: &Setpoint) {
        self.plant.write_state(&mut self.state);
        self.state.header.sim_time_s = self.plant.time_s();
        self.state.header.seq = self.ticks;
        self.estimator.update(&self.state, &mut self.estimate);
        self.estimate.header = self.state.header;
        self.law
            .compute(&self.estimate, setpoint, &mut self.command);
        assert!(
            self.plant.apply(&self.command),
            "law produced a rejected command"
        );
        for _ in 0..self.steps_per_tick {
            self.plant.step().unwrap();
        }
        self.ticks += 1;
    }
}

/// The estimate of a reduced plant at rest at (α, δ) in degrees, ψ by the (α, δ) convention.
pub fn estimate_at(sail_deg: f64, clock_deg: f64) -> Box<Estimate> {
    let cfg = ReducedPlantConfig {
        initial_sail_angle_deg: sail_deg,
        initial_clock_angle_deg: clock_deg,
        ..Default::default()
    };
    let plant = ReducedPlant::new(&cfg).unwrap();
    let mut state = Box::new(PlantState::zeroed());
    plant.write_state(&mut state);
    let mut estimate = Box::new(Estimate::zeroed());
    Estimator::new(EstimatorConfig::default())
        .unwrap()
        .update(&state, &mut estimate);
    assert_eq!(estimate.valid, 1);
    estimate
}

/// What a closed-loop attitude run did.
#[derive(Debug, Clone, Copy)]
pub struct Outcome {
    /// First time after which the sail angle stays within `band_deg` of the target, s.
    pub settle_time_s: Option<f64>,
    /// Largest excursion of α beyond the target, in the direction of travel, deg (≥ 0).
    pub overshoot_deg: f64,
    /// Final sail and clock angles, deg.
    pub final_sail_deg: f64,
    pub final_clock_deg: f64,
    /// Highest tether voltage commanded, V, and ticks with some voltage at 40 kV or V_w.
    pub peak_voltage_v: f64,
    pub ticks_at_voltage_limit: u64,
    /// Ticks the law reported at a limit.
    pub saturated_ticks: u64,
}

/// Runs `lp` for `duration_s` towards `sp`, tracking the settling of α into `band_deg`.
pub fn run_attitude(lp: &mut Loop, sp: &Setpoint, duration_s: f64, band_deg: f64) -> Outcome {
    let target = sp.sail_angle_rad.to_degrees();
    let (start, _) = lp.plant.sail_clock();
    let direction = (target - start.to_degrees()).signum();
    let mut settle: Option<f64> = None;
    let mut overshoot: f64 = 0.0;
    let mut peak_v: f64 = 0.0;
    let mut at_limit = 0;
    while lp.plant.time_s() < duration_s {
        lp.tick(sp);
        let (a, _) = lp.plant.sail_clock();
        let a = a.to_degrees();
        overshoot = overshoot.max((a - target) * direction);
        if (a - target).abs() <= band_deg {
            settle.get_or_insert(lp.plant.time_s());
        } else {
            settle = None;
        }
        if lp.command.actuators & esail_bus::actuators::VOLTAGE != 0 {
            let v = &lp.command.voltage_v[..lp.command.n_main as usize];
            peak_v = v.iter().fold(peak_v, |m, x| m.max(*x));
            at_limit += v.iter().any(|x| *x >= 40e3 - 1e-6 || *x <= 1e3 + 1e-6) as u64;
        }
    }
    let (a, d) = lp.plant.sail_clock();
    Outcome {
        settle_time_s: settle,
        overshoot_deg: overshoot,
        final_sail_deg: a.to_degrees(),
        final_clock_deg: d.to_degrees(),
        peak_voltage_v: peak_v,
        ticks_at_voltage_limit: at_limit,
        saturated_ticks: lp.law.saturated_ticks(),
    }
}

/// A setpoint in degrees (spin rate: the nominal 0.004 rad/s).
pub fn setpoint_deg(sail_deg: f64, clock_deg: f64) -> Setpoint {
    Setpoint {
        sail_angle_rad: sail_deg.to_radians(),
        clock_angle_rad: clock_deg.to_radians(),
        spin_rate_rad_s: 0.004,
    }
}
