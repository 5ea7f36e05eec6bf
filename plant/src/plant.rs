//! The plant: state, initial conditions, and its steps through the RK4 integrator
//! ([`crate::integrator`]) with the model's dynamics (lumped hub: [`crate::dynamics`], rigid
//! hub: [`crate::rigid_hub`]).

use crate::actuation::{ActuatorInput, Faults};
use crate::config::{ConfigError, InitialShape, SailConfig};
use crate::dynamics::{LumpedDynamics, StepContext};
use crate::equilibrium::{EquilibriumError, EquilibriumReport};
use crate::forces::ForceTotals;
use crate::integrator::{NonFiniteNode, Rk4};
use crate::math::{DVec3, MU_SUN_M3_S2};
use crate::model::Model;
use crate::orbit::{DoubleVec3, ReferenceOrbit};
use crate::rigid_hub::RigidHubDynamics;
use crate::sparse::NotPositiveDefinite;
use crate::tidal::TidalFrame;
use crate::wind::SolarWind;

/// Why a plant could not be built or stepped.
#[derive(Debug, thiserror::Error)]
pub enum PlantError {
    /// The configuration is not valid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The mass matrix could not be factored.
    #[error("mass matrix: {0}")]
    MassMatrix(#[from] NotPositiveDefinite),
    /// The equilibrium initial shape was not found.
    #[error(transparent)]
    Equilibrium(#[from] EquilibriumError),
    /// The input does not fit the sail.
    #[error("input drives {got} tethers, the sail has {expected}")]
    InputSize {
        /// Tethers of the sail.
        expected: usize,
        /// Tethers of the input.
        got: usize,
    },
    /// The state became NaN or infinite during a step; the plant keeps the state before it.
    #[error("non-finite state at step {step} (t = {time_s} s): node {node}, element {element}")]
    NonFinite {
        /// Index of the step that failed (the state is that of step `step`).
        step: u64,
        /// Simulated time at the start of that step, s.
        time_s: f64,
        /// First node with a non-finite position or velocity.
        node: usize,
        /// An element attached to that node.
        element: usize,
    },
}

/// Work space of the force evaluations outside the steps (state, diagnostics), allocated
/// once; the steps use the integrator's.
#[derive(Debug, Clone)]
pub(crate) struct Scratch {
    /// Nodal forces of the last evaluation, N.
    pub force: Vec<DVec3>,
    /// Tensions and the force evaluation's work space (also the lumped model's in the steps).
    pub buffers: crate::forces::ForceBuffers,
}

impl Scratch {
    fn new(model: &Model) -> Scratch {
        Scratch {
            force: vec![DVec3::ZERO; model.mesh.n_nodes],
            buffers: crate::forces::ForceBuffers::new(model),
        }
    }
}

/// The NPFEM model of the E-sail with its state. See the crate docs for a first use.
#[derive(Debug, Clone)]
pub struct Plant {
    pub(crate) cfg: SailConfig,
    pub(crate) model: Model,
    /// Node positions relative to the reference point, m (S axes).
    pub(crate) pos: Vec<DVec3>,
    /// Node velocities relative to the reference point, m/s.
    pub(crate) vel: Vec<DVec3>,
    pub(crate) reference: ReferenceOrbit,
    pub(crate) step_index: u64,
    pub(crate) dt_s: f64,
    pub(crate) wind: SolarWind,
    pub(crate) wind_override_m_s: Option<f64>,
    pub(crate) faults: Faults,
    /// The input really applied in the last step (faults included).
    pub(crate) applied: ActuatorInput,
    pub(crate) scratch: Scratch,
    /// The RK4 integrator and its stage buffers (the work length of the model).
    pub(crate) rk4: Rk4,
    pub(crate) equilibrium: Option<EquilibriumReport>,
    pub(crate) recenterings: u64,
    /// The rigid hub of `model = "rigid-hub"` (physics.md §4); `None` for the lumped hub.
    pub(crate) rigid_hub: Option<Box<crate::rigid_hub::RigidHub>>,
}

impl Plant {
    /// Build the mesh, factor the mass matrix and place the sail in its initial state.
    pub fn new(cfg: &SailConfig) -> Result<Plant, PlantError> {
        cfg.check("<sail config>")?;
        if cfg.model == crate::config::PlantModel::Reduced {
            return Err(ConfigError::Invalid {
                file: "<sail config>".into(),
                key: "model",
                value: "\"reduced\"".into(),
                expected: "\"npfem\" or \"rigid-hub\": the reduced model runs only in the \
                           plant process (esail-plant run)"
                    .into(),
            }
            .into());
        }
        let model = Model::new(cfg)?;
        let n_nodes = model.mesh.n_nodes;
        let spin = cfg.initial.spin_rate_rad_s;
        let main_len = cfg.main_tether.length_m;
        let (sector, equilibrium) = match cfg.initial.shape {
            InitialShape::Equilibrium if spin > 0.0 => {
                let (s, r) = crate::equilibrium::equilibrium_sector(&model, main_len, spin)?;
                (s, Some(r))
            }
            _ => (crate::equilibrium::nominal_sector(&model, main_len), None),
        };
        let r = cfg.initial.orbit_radius_au * crate::math::AU_M;
        let hub_pos = DVec3::new(r, 0.0, 0.0);
        let hub_vel = DVec3::new(0.0, (MU_SUN_M3_S2 / r).sqrt(), 0.0);
        let axes = crate::initial::spin_plane_axes(cfg, hub_pos);
        let mut pos = vec![DVec3::ZERO; n_nodes];
        let mut vel = vec![DVec3::ZERO; n_nodes];
        let coning = cfg.initial.coning_deg.to_radians();
        crate::equilibrium::place(&model, &sector, &axes, coning, 0.0, &mut pos);
        for i in 0..n_nodes {
            vel[i] = spin * axes.n.cross(pos[i]);
        }
        let mut plant = Plant {
            cfg: cfg.clone(),
            pos,
            vel,
            reference: ReferenceOrbit {
                pos_m: DoubleVec3::new(hub_pos),
                vel_m_s: DoubleVec3::new(hub_vel),
            },
            step_index: 0,
            dt_s: cfg.integrator.dt_s,
            wind: SolarWind::from_config(&cfg.solar_wind),
            wind_override_m_s: None,
            faults: Faults::none(cfg.mesh.main_tethers),
            applied: ActuatorInput::safe(cfg),
            scratch: Scratch::new(&model),
            rk4: Rk4::new(n_nodes, n_nodes),
            equilibrium,
            recenterings: 0,
            model,
            rigid_hub: None,
        };
        if cfg.model == crate::config::PlantModel::RigidHub {
            crate::rigid_hub::attach(&mut plant)?;
        }
        Ok(plant)
    }

    /// One RK4 step of dt with `input` (faults applied on top). On a non-finite result the
    /// state stays that before the step and the error names the step and an element.
    pub fn step(&mut self, input: &ActuatorInput) -> Result<(), PlantError> {
        let n_main = self.model.mesh.n_main;
        if input.n_main() != n_main || input.ru_force_n.len() != n_main {
            return Err(PlantError::InputSize {
                expected: n_main,
                got: input.n_main(),
            });
        }
        self.faults.apply(input, &mut self.applied);
        let h = self.dt_s;
        let t0 = self.time_s();
        let ctx = StepContext::new(
            h,
            &mut self.reference,
            &mut self.recenterings,
            self.cfg.integrator.recenter_distance_m,
            &self.wind,
            self.wind_override_m_s,
            &self.applied,
        );
        let (pos, vel) = (&mut self.pos, &mut self.vel);
        let result = match self.rigid_hub.as_deref_mut() {
            None => {
                let buffers = &mut self.scratch.buffers;
                let mut lumped = LumpedDynamics {
                    model: &self.model,
                    buffers,
                    ctx,
                };
                self.rk4.step(&mut lumped, pos, vel, (), t0, h)
            }
            Some(hub) => {
                let attitude = hub.attitude_state();
                let model = &self.model;
                let mut rigid = RigidHubDynamics { model, hub, ctx };
                self.rk4.step(&mut rigid, pos, vel, attitude, t0, h)
            }
        };
        if let Err(NonFiniteNode { node }) = result {
            return Err(PlantError::NonFinite {
                step: self.step_index,
                time_s: t0,
                node,
                element: self.model.mesh.element_at_node(node),
            });
        }
        self.step_index += 1;
        Ok(())
    }

    /// Simulated time, s (step index × dt).
    pub fn time_s(&self) -> f64 {
        self.step_index as f64 * self.dt_s
    }

    /// Steps taken.
    pub fn step_index(&self) -> u64 {
        self.step_index
    }

    /// Integration step, s.
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Number of main tethers N.
    pub fn n_main(&self) -> usize {
        self.model.mesh.n_main
    }

    /// Number of nodes (hub included).
    pub fn n_nodes(&self) -> usize {
        self.model.mesh.n_nodes
    }

    /// The configuration the plant was built from.
    pub fn config(&self) -> &SailConfig {
        &self.cfg
    }

    /// Mesh, mass matrix and force model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// How the equilibrium initial shape was found (`None` for `nominal` or Ω₀ = 0).
    pub fn equilibrium_report(&self) -> Option<EquilibriumReport> {
        self.equilibrium
    }

    /// Times the reference orbit was re-centred on the hub.
    pub fn recenterings(&self) -> u64 {
        self.recenterings
    }

    /// Force the solar-wind speed (m/s) from now on, or return to the profile with `None`.
    pub fn set_solar_wind_override(&mut self, speed_m_s: Option<f64>) {
        self.wind_override_m_s = speed_m_s;
    }

    /// Solar-wind speed at the current time, m/s.
    pub fn solar_wind_speed_m_s(&self) -> f64 {
        self.wind_override_m_s
            .unwrap_or_else(|| self.wind.speed_m_s(self.time_s()))
    }

    /// The active actuator faults.
    pub fn faults(&self) -> &Faults {
        &self.faults
    }

    /// Change the actuator faults (applied from the next step).
    pub fn faults_mut(&mut self) -> &mut Faults {
        &mut self.faults
    }

    /// Whether the hub torque input acts: `true` with `model = "rigid-hub"` (physics.md §4);
    /// `false` for the NPFEM lumped-mass hub (3.2), which ignores it. The torque is still
    /// reported as applied in the state so that the bench sees what the controller asked for.
    pub fn hub_torque_supported(&self) -> bool {
        self.rigid_hub.is_some()
    }

    /// The input applied in the last step (faults included; on a failed step, that step's).
    pub fn applied_input(&self) -> &ActuatorInput {
        &self.applied
    }

    /// Node positions relative to the hub, m (S axes), into `out` (length: node count).
    pub fn positions_rel_hub_m(&self, out: &mut [DVec3]) {
        for (o, p) in out.iter_mut().zip(&self.pos) {
            *o = *p - self.pos[0];
        }
    }

    /// Node velocities relative to the hub, m/s, into `out`.
    pub fn velocities_rel_hub_m_s(&self, out: &mut [DVec3]) {
        for (o, v) in out.iter_mut().zip(&self.vel) {
            *o = *v - self.vel[0];
        }
    }

    /// Hub heliocentric position, m.
    pub fn hub_position_helio_m(&self) -> DVec3 {
        self.reference.pos_m.plus(self.pos[0])
    }

    /// Hub heliocentric velocity, m/s.
    pub fn hub_velocity_helio_m_s(&self) -> DVec3 {
        self.reference.vel_m_s.plus(self.vel[0])
    }

    /// Re-evaluate forces at the current state (tensions into the scratch space).
    pub(crate) fn evaluate_now(&mut self) -> ForceTotals {
        let frame = TidalFrame::new(self.reference.pos_m.value());
        let wind = self.solar_wind_speed_m_s();
        if let Some(hub) = self.rigid_hub.as_mut() {
            let tensions = &mut self.scratch.buffers.tension_n;
            let helio_ref = self.reference.pos_m.value();
            let state = (self.pos.as_slice(), self.vel.as_slice(), helio_ref);
            return hub.evaluate_at(state, wind, &self.applied, tensions).0;
        }
        let s = &mut self.scratch;
        self.model.forces(
            &frame,
            &self.pos,
            &self.vel,
            wind,
            &self.applied,
            &mut s.force,
            &mut s.buffers,
        )
    }
}

impl Plant {
    /// Unit vector along the internal angular momentum (the true spin axis), S axes.
    /// Allocation-free.
    pub fn spin_axis(&self) -> DVec3 {
        self.model
            .invariants(&self.pos, &self.vel)
            .angular_momentum_nms
            .normalize_or_zero()
    }

    /// Remote unit positions relative to the hub, m (S axes), into `out` (length N).
    pub fn remote_units_rel_hub_m(&self, out: &mut [DVec3]) {
        for (t, o) in out.iter_mut().enumerate().take(self.model.mesh.n_main) {
            *o = self.pos[self.model.mesh.remote_unit(t)] - self.pos[0];
        }
    }
}
