//! The plant: state, initial conditions, and its steps through the RK4 integrator
//! ([`crate::integrator`]) with the model's dynamics (lumped hub: [`crate::dynamics`], rigid
//! hub: [`crate::rigid_hub`]).

use crate::actuation::{ActuatorInput, Faults};
use crate::config::{ConfigError, InitialShape, PlantModel, SailConfig};
use crate::diagnostics::Diagnostics;
use crate::dynamics::{LumpedDynamics, StepContext};
use crate::equilibrium::{EquilibriumError, EquilibriumReport};
use crate::forces::ForceTotals;
use crate::integrator::{NonFiniteNode, Rk4};
use crate::math::{DVec3, MU_SUN_M3_S2};
use crate::model::Model;
use crate::orbit::{DoubleVec3, ReferenceOrbit};
use crate::reduced::{ReducedPlant, ReducedPlantConfig, ReducedPlantError, ReducedWarning};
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
    /// The reduced model refused its settings (`model = "reduced"`).
    #[error("model = \"reduced\": {0}")]
    Reduced(#[from] ReducedPlantError),
    /// The SIMD path asked for (`ESAIL_PLANT_SIMD` or [`Plant::set_simd_path`]) cannot be
    /// used.
    #[error(transparent)]
    Simd(#[from] crate::simd::SimdError),
    /// The input does not fit the sail.
    #[error("input drives {got} tethers, the sail has {expected}")]
    InputSize {
        /// Tethers of the sail.
        expected: usize,
        /// Tethers of the input.
        got: usize,
    },
    /// A tether cut the model cannot make.
    #[error("tether-cut of main tether {tether} at element {element}: {why}")]
    TetherCut {
        /// Main tether, 0-based.
        tether: usize,
        /// Element, 0-based from the hub.
        element: usize,
        /// What is wrong.
        why: String,
    },
    /// The state became NaN or infinite during a step; the plant keeps the state before it.
    #[error("non-finite state at step {step} (t = {time_s} s): node {node}, element {element}")]
    NonFinite {
        /// Index of the step that failed (the state is that of step `step`).
        step: u64,
        /// Simulated time at the start of that step, s.
        time_s: f64,
        /// First node with a non-finite position or velocity (the reduced model: 0).
        node: usize,
        /// An element attached to that node (the reduced model: 0).
        element: usize,
    },
}

/// An E-sail plant with its state: the model `model` of the sail config names, behind one
/// API (see the crate docs for a first use).
///
/// - `npfem`: the NPFEM sail with a lumped hub (physics.md §3);
/// - `rigid-hub`: the NPFEM tethers on a rigid hub with attitude dynamics (§4);
/// - `reduced`: the reduced-order rigid disc (§5, [`crate::reduced`]), translated from the
///   sail file by [`ReducedPlantConfig::from_sail`] ([`Plant::warnings`] lists what it
///   cannot honour).
///
/// Every model takes the same validated [`ActuatorInput`] with the plant's [`Faults`] on
/// top, keeps the applied input, and writes the same [`esail_bus::PlantState`]. What only
/// the NPFEM mesh has is documented per method: `Option` (`None` for the reduced model) or
/// the rigid disc's equivalent (its nodes are the hub, node 0, and the N remote units, as in
/// its bus state).
#[derive(Debug, Clone)]
pub struct Plant {
    body: Body,
    /// The actuator faults, applied on every model's input.
    faults: Faults,
}

/// The model behind a [`Plant`].
#[derive(Debug, Clone)]
enum Body {
    Npfem(Box<Npfem>),
    Reduced(Box<ReducedRun>),
}

/// The reduced plant with what the NPFEM plant keeps itself: config, applied input.
#[derive(Debug, Clone)]
struct ReducedRun {
    cfg: SailConfig,
    plant: ReducedPlant,
    /// The input applied in the last step (faults included).
    applied: ActuatorInput,
    warnings: Vec<ReducedWarning>,
}

impl ReducedRun {
    fn new(cfg: &SailConfig) -> Result<ReducedRun, PlantError> {
        let (reduced, warnings) = ReducedPlantConfig::from_sail(cfg);
        Ok(ReducedRun {
            cfg: cfg.clone(),
            plant: ReducedPlant::new(&reduced)?,
            applied: ActuatorInput::safe(cfg),
            warnings,
        })
    }

    /// One step with `self.applied`.
    fn step(&mut self) -> Result<(), PlantError> {
        let a = &self.applied;
        self.plant
            .set_input(&a.ru_force_n, &a.voltage_v, a.hub_torque_nm);
        let (step, time_s) = (self.plant.steps(), self.plant.time_s());
        self.plant.step().map_err(|_| PlantError::NonFinite {
            step,
            time_s,
            node: 0,
            element: 0,
        })
    }

    /// Node `i` relative to the hub (position, velocity): the hub (node 0) at the origin,
    /// the remote units (nodes 1..=N).
    fn node_rel_hub(&self, i: usize) -> (DVec3, DVec3) {
        match i {
            0 => (DVec3::ZERO, DVec3::ZERO),
            _ => self.plant.remote_unit_rel_hub(i - 1),
        }
    }

    fn diagnostics(&self) -> Diagnostics {
        let n = self.plant.n_main();
        let (ru_pos, ru_vel) = (0..n).map(|i| self.plant.remote_unit_rel_hub(i)).unzip();
        let energy = self.plant.rotational_energy_j();
        Diagnostics::from_parts(crate::diagnostics::Parts {
            time_s: self.plant.time_s(),
            hub_helio_m: self.plant.hub_position_helio_m(),
            ru_pos,
            ru_vel,
            angular_momentum_nms: self.plant.angular_momentum_s(),
            energy_internal_j: energy,
            strain_energy_j: 0.0,
            tension_main_root_n: vec![0.0; n],
            tension_aux_n: Vec::new(),
            slack_elements: 0,
            thrust_n: self.plant.thrust_n(),
            solar_wind_speed_m_s: self.plant.solar_wind_speed_m_s(),
        })
    }
}

impl Plant {
    /// The model `cfg.model` names, in its initial state: for the NPFEM models, build the
    /// mesh, factor the mass matrix and place the sail in its initial shape.
    pub fn new(cfg: &SailConfig) -> Result<Plant, PlantError> {
        cfg.check("<sail config>")?;
        let body = match cfg.model {
            PlantModel::Reduced => Body::Reduced(Box::new(ReducedRun::new(cfg)?)),
            PlantModel::Npfem | PlantModel::RigidHub => Body::Npfem(Box::new(Npfem::new(cfg)?)),
        };
        let faults = Faults::none(cfg.mesh.main_tethers);
        Ok(Plant { body, faults })
    }

    /// The SIMD lanes of the NPFEM models' hot kernels ([`crate::simd`]; `None` for the
    /// reduced model): `ESAIL_PLANT_SIMD` when the plant was built, else the CPU's default.
    pub fn simd_path(&self) -> Option<crate::simd::SimdPath> {
        self.npfem().map(|p| p.model.simd_path())
    }

    /// Run the NPFEM models' hot kernels in the lanes of `path` from the next evaluation on
    /// (the reduced model has none: a no-op); an error if this CPU lacks its instructions.
    pub fn set_simd_path(&mut self, path: crate::simd::SimdPath) -> Result<(), PlantError> {
        if let Body::Npfem(p) = &mut self.body {
            p.model.set_simd_path(path)?;
            if let Some(hub) = p.rigid_hub.as_deref_mut() {
                hub.forces.model.set_simd_path(path)?;
            }
        }
        Ok(())
    }

    /// The NPFEM models' state (`None` for the reduced model).
    pub(crate) fn npfem(&self) -> Option<&Npfem> {
        match &self.body {
            Body::Npfem(p) => Some(p),
            Body::Reduced(_) => None,
        }
    }

    /// One RK4 step of dt with `input` (faults applied on top). On a non-finite result the
    /// state stays that before the step and the error names the step and an element.
    pub fn step(&mut self, input: &ActuatorInput) -> Result<(), PlantError> {
        let n_main = self.n_main();
        if input.n_main() != n_main || input.ru_force_n.len() != n_main {
            return Err(PlantError::InputSize {
                expected: n_main,
                got: input.n_main(),
            });
        }
        match &mut self.body {
            Body::Npfem(p) => {
                self.faults.apply(input, &mut p.applied);
                p.step()
            }
            Body::Reduced(r) => {
                self.faults.apply(input, &mut r.applied);
                r.step()
            }
        }
    }

    /// The settings of the sail file the model cannot honour (only the reduced model has
    /// any): for the caller to report.
    pub fn warnings(&self) -> &[ReducedWarning] {
        match &self.body {
            Body::Npfem(_) => &[],
            Body::Reduced(r) => &r.warnings,
        }
    }

    /// Simulated time, s (step index × dt).
    pub fn time_s(&self) -> f64 {
        match &self.body {
            Body::Npfem(p) => p.time_s(),
            Body::Reduced(r) => r.plant.time_s(),
        }
    }

    /// Steps taken.
    pub fn step_index(&self) -> u64 {
        match &self.body {
            Body::Npfem(p) => p.step_index(),
            Body::Reduced(r) => r.plant.steps(),
        }
    }

    /// Integration step, s.
    pub fn dt_s(&self) -> f64 {
        match &self.body {
            Body::Npfem(p) => p.dt_s(),
            Body::Reduced(r) => r.plant.dt_s(),
        }
    }

    /// Number of main tethers N.
    pub fn n_main(&self) -> usize {
        match &self.body {
            Body::Npfem(p) => p.n_main(),
            Body::Reduced(r) => r.plant.n_main(),
        }
    }

    /// Number of nodes (hub included); the reduced model: N + 1 (hub and remote units).
    pub fn n_nodes(&self) -> usize {
        match &self.body {
            Body::Npfem(p) => p.n_nodes(),
            Body::Reduced(r) => r.plant.n_main() + 1,
        }
    }

    /// The configuration the plant was built from.
    pub fn config(&self) -> &SailConfig {
        match &self.body {
            Body::Npfem(p) => &p.cfg,
            Body::Reduced(r) => &r.cfg,
        }
    }

    /// Mesh, mass matrix and force model; `None` for the reduced model (no mesh).
    pub fn model(&self) -> Option<&Model> {
        self.npfem().map(|p| &p.model)
    }

    /// The reduced-order plant of `model = "reduced"`; `None` for the NPFEM models.
    pub fn reduced(&self) -> Option<&ReducedPlant> {
        match &self.body {
            Body::Npfem(_) => None,
            Body::Reduced(r) => Some(&r.plant),
        }
    }

    /// How the equilibrium initial shape was found (`None` for `nominal`, Ω₀ = 0 or the
    /// reduced model).
    pub fn equilibrium_report(&self) -> Option<EquilibriumReport> {
        self.npfem().and_then(|p| p.equilibrium_report())
    }

    /// Times the reference orbit was re-centred on the hub (0 for the reduced model, whose
    /// orbit is analytic).
    pub fn recenterings(&self) -> u64 {
        self.npfem().map_or(0, |p| p.recenterings())
    }

    /// Force the solar-wind speed (m/s) from now on, or return to the profile with `None`.
    pub fn set_solar_wind_override(&mut self, speed_m_s: Option<f64>) {
        match &mut self.body {
            Body::Npfem(p) => p.set_solar_wind_override(speed_m_s),
            Body::Reduced(r) => r.plant.set_solar_wind_speed(speed_m_s),
        }
    }

    /// Solar-wind speed at the current time, m/s.
    pub fn solar_wind_speed_m_s(&self) -> f64 {
        match &self.body {
            Body::Npfem(p) => p.solar_wind_speed_m_s(),
            Body::Reduced(r) => r.plant.solar_wind_speed_m_s(),
        }
    }

    /// The active actuator faults.
    pub fn faults(&self) -> &Faults {
        &self.faults
    }

    /// Change the actuator faults (applied from the next step).
    pub fn faults_mut(&mut self) -> &mut Faults {
        &mut self.faults
    }

    /// Sever main tether `tether` (0-based) at its element `element` (0 at the hub), for good
    /// and from the next step: the element carries no force any more (its stiffness and
    /// damping are zero; its mass stays with its two nodes, so what lies outward of the cut —
    /// the rest of the tether and its remote unit — flies free, or stays held by the
    /// auxiliary tethers), and the tether's voltage is off (its high-voltage circuit is open).
    /// The lumped NPFEM model only. Rebuilds the force work space (allocates once, not in the
    /// step).
    pub fn cut_tether(&mut self, tether: usize, element: usize) -> Result<(), PlantError> {
        let why = |why: &str| PlantError::TetherCut {
            tether,
            element,
            why: why.into(),
        };
        let Body::Npfem(p) = &mut self.body else {
            return Err(why("the reduced-order disc has no tethers to cut"));
        };
        if p.rigid_hub.is_some() {
            return Err(why("tether-cut needs model = \"npfem\" (the lumped hub)"));
        }
        let per_main = p.cfg.mesh.elements_per_main_tether;
        if tether >= p.cfg.mesh.main_tethers || element >= per_main {
            return Err(why(&format!(
                "the sail has {} main tethers of {per_main} elements",
                p.cfg.mesh.main_tethers
            )));
        }
        let k = p.model.mesh.main_element(tether, element);
        let record = &mut p.model.elements[k];
        record.axial_stiffness_n = 0.0;
        record.damping_n_s = 0.0;
        p.scratch = Scratch::new(&p.model);
        self.faults.tether_cut[tether] = Some(element);
        Ok(())
    }

    /// Whether the hub torque input acts: `true` with `model = "rigid-hub"` (physics.md §4)
    /// and `"reduced"` (on the whole disc); `false` for the NPFEM lumped-mass hub (3.2),
    /// which ignores it. The torque is still reported as applied in the state so that the
    /// bench sees what the controller asked for.
    pub fn hub_torque_supported(&self) -> bool {
        match &self.body {
            Body::Npfem(p) => p.rigid_hub.is_some(),
            Body::Reduced(_) => true,
        }
    }

    /// The input applied in the last step (faults included; on a failed step, that step's).
    pub fn applied_input(&self) -> &ActuatorInput {
        match &self.body {
            Body::Npfem(p) => &p.applied,
            Body::Reduced(r) => &r.applied,
        }
    }

    /// Node positions relative to the hub, m (S axes), into `out` (length: node count); the
    /// reduced model: the hub, then the remote units.
    pub fn positions_rel_hub_m(&self, out: &mut [DVec3]) {
        match &self.body {
            Body::Npfem(p) => p.positions_rel_hub_m(out),
            Body::Reduced(r) => {
                let n = r.plant.n_main() + 1;
                out.iter_mut()
                    .take(n)
                    .enumerate()
                    .for_each(|(i, o)| *o = r.node_rel_hub(i).0);
            }
        }
    }

    /// Node velocities relative to the hub, m/s, into `out`; the reduced model: the hub,
    /// then the remote units.
    pub fn velocities_rel_hub_m_s(&self, out: &mut [DVec3]) {
        match &self.body {
            Body::Npfem(p) => p.velocities_rel_hub_m_s(out),
            Body::Reduced(r) => {
                let n = r.plant.n_main() + 1;
                out.iter_mut()
                    .take(n)
                    .enumerate()
                    .for_each(|(i, o)| *o = r.node_rel_hub(i).1);
            }
        }
    }

    /// Hub heliocentric position, m.
    pub fn hub_position_helio_m(&self) -> DVec3 {
        match &self.body {
            Body::Npfem(p) => p.hub_position_helio_m(),
            Body::Reduced(r) => r.plant.hub_position_helio_m(),
        }
    }

    /// Hub heliocentric velocity, m/s.
    pub fn hub_velocity_helio_m_s(&self) -> DVec3 {
        match &self.body {
            Body::Npfem(p) => p.hub_velocity_helio_m_s(),
            Body::Reduced(r) => r.plant.hub_velocity_helio_m_s(),
        }
    }

    /// Unit vector along the internal angular momentum (the true spin axis), S axes.
    /// Allocation-free.
    pub fn spin_axis(&self) -> DVec3 {
        match &self.body {
            Body::Npfem(p) => p.spin_axis(),
            Body::Reduced(r) => r.plant.angular_momentum_s().normalize_or_zero(),
        }
    }

    /// Remote unit positions relative to the hub, m (S axes), into `out` (length N).
    pub fn remote_units_rel_hub_m(&self, out: &mut [DVec3]) {
        match &self.body {
            Body::Npfem(p) => p.remote_units_rel_hub_m(out),
            Body::Reduced(r) => {
                let n = r.plant.n_main();
                let units = out.iter_mut().take(n).enumerate();
                units.for_each(|(i, o)| *o = r.plant.remote_unit_rel_hub(i).0);
            }
        }
    }

    /// The diagnostics of the current state (re-evaluates the forces, hence `&mut`); the
    /// reduced model: the rigid disc's (no tensions, no strain, coning 0).
    pub fn diagnostics(&mut self) -> Diagnostics {
        match &mut self.body {
            Body::Npfem(p) => p.diagnostics(),
            Body::Reduced(r) => r.diagnostics(),
        }
    }

    /// Fill every field of `state` except `header`, `counters`, `watchdog_active` and the
    /// loop-timing fields (the process owns those). Allocation-free: the ~100 KiB payload is
    /// written where it lies (a loaned shared-memory sample). Takes `&mut self` because the
    /// NPFEM models re-evaluate the forces at the current state in the plant's scratch space.
    pub fn write_state(&mut self, state: &mut esail_bus::PlantState) {
        match &mut self.body {
            Body::Npfem(p) => p.write_state(state),
            Body::Reduced(r) => r.plant.write_physical_state(state),
        }
    }

    /// The loads on the rigid hub and the sail at the current state; `None` for the lumped
    /// hub and the reduced model. Allocation-free; evaluates the forces twice (uncharged,
    /// then charged: their difference is the propulsive nodal force).
    pub fn hub_loads(&mut self) -> Option<crate::rigid_hub::HubLoadsNow> {
        match &mut self.body {
            Body::Npfem(p) => p.hub_loads(),
            Body::Reduced(_) => None,
        }
    }

    /// The rigid hub's diagnostics at the current state; `None` for the lumped hub and the
    /// reduced model. Re-evaluates the forces (hence `&mut`).
    pub fn hub_diagnostics(&mut self) -> Option<crate::rigid_hub::HubDiagnostics> {
        match &mut self.body {
            Body::Npfem(p) => p.hub_diagnostics(),
            Body::Reduced(_) => None,
        }
    }

    /// Hub angular velocity in the hub frame (z along the hub axis), rad/s; `None` for the
    /// lumped hub and the reduced model. Cheap (no force evaluation): for control loops.
    pub fn hub_angular_velocity_rad_s(&self) -> Option<DVec3> {
        self.npfem().and_then(|p| p.hub_angular_velocity_rad_s())
    }

    /// Hub axis (unit), S axes; `None` for the lumped hub and the reduced model. Cheap.
    pub fn hub_axis(&self) -> Option<DVec3> {
        self.npfem().and_then(|p| p.hub_axis())
    }

    /// The rigid hub's parameters (inertia, attachment points, torque limit); `None` for the
    /// lumped hub and the reduced model.
    pub fn hub_body(&self) -> Option<&crate::rigid_hub::HubBody> {
        self.npfem().and_then(|p| p.hub_body())
    }

    /// Orbital rate √(μ/r³) at the hub's distance, rad/s.
    pub fn orbital_rate_rad_s(&self) -> f64 {
        esail_geometry::frames::orbital_rate_rad_s(
            MU_SUN_M3_S2,
            self.hub_position_helio_m().length(),
        )
    }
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

/// The NPFEM model (lumped or rigid hub) with its state: [`Plant`]'s first two models.
#[derive(Debug, Clone)]
pub(crate) struct Npfem {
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
    /// The input really applied in the last step (faults included): [`Plant::step`] writes
    /// it, the steps and the evaluations at the current state read it.
    pub(crate) applied: ActuatorInput,
    pub(crate) scratch: Scratch,
    /// The RK4 integrator and its stage buffers (the work length of the model).
    pub(crate) rk4: Rk4,
    pub(crate) equilibrium: Option<EquilibriumReport>,
    pub(crate) recenterings: u64,
    /// The rigid hub of `model = "rigid-hub"` (physics.md §4); `None` for the lumped hub.
    pub(crate) rigid_hub: Option<Box<crate::rigid_hub::RigidHub>>,
}

impl Npfem {
    /// Build the mesh, factor the mass matrix and place the sail in its initial state.
    pub fn new(cfg: &SailConfig) -> Result<Npfem, PlantError> {
        let mut model = Model::new(cfg)?;
        model.set_simd_path(crate::simd::SimdPath::from_env()?)?;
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
        let mut plant = Npfem {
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

    /// One RK4 step of dt with `self.applied`. On a non-finite result the state stays that
    /// before the step and the error names the step and an element.
    pub fn step(&mut self) -> Result<(), PlantError> {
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

impl Npfem {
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
