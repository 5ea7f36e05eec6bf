//! Closed loops on the reduced-order plant: plant → estimator → law → plant.
#![allow(dead_code)]

use esail_bus::{Command, Estimate, PlantState};
use esail_controllers::reduced::{ReducedPlant, ReducedPlantConfig};
use esail_controllers::{ControlLaw, Setpoint};
use esail_estimator::{Estimator, EstimatorConfig};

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
            self.plant.step();
        }
        self.ticks += 1;
    }
}
