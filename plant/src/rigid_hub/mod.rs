//! The generalized rigid-flexible model (physics.md section 4): the NPFEM tethers on a rigid
//! cylindrical hub with full attitude dynamics.
//!
//! Selected with `model = "rigid-hub"` in the sail config; [`crate::Plant`] then runs this
//! model behind its unchanged API, and [`crate::Plant::hub_diagnostics`] reports the hub's
//! attitude, nutation, tether libration and the torques on the hub.
//!
//! ```
//! use esail_plant::{ActuatorInput, Plant, SailConfig};
//! let cfg = SailConfig::from_toml_str(
//!     "model = \"rigid-hub\"\n[hub]\nattachment = \"II\"\n\
//!      [mesh]\nmain-tethers = 4\nelements-per-main-tether = 2\nelements-per-aux-tether = 1",
//!     "example.toml",
//! )
//! .unwrap();
//! let mut plant = Plant::new(&cfg).unwrap();
//! let mut input = ActuatorInput::safe(&cfg);
//! input.hub_torque_nm = plant.hub_diagnostics().unwrap().hub_axis * 0.005; // spin up
//! for _ in 0..100 {
//!     plant.step(&input).unwrap();
//! }
//! assert!(plant.hub_torque_supported());
//! let hub = plant.hub_diagnostics().unwrap();
//! assert!(hub.angular_velocity_hub_rad_s.z > 0.004); // the torque spun the hub up
//! ```
//!
//! # Formulation (**Choice**, physics.md section 4 allows Newton–Euler)
//!
//! The hub is a Newton–Euler rigid body: unit quaternion q (hub frame → S) and angular
//! velocity ω in the hub frame, integrated by the same RK4 stages as the nodes (q is
//! normalised after each step, so there is no constraint drift). Node 0 stays the hub's
//! centre of mass and its translational degree of freedom in the mass matrix. The root
//! element of main tether i runs from the attachment point x_hub + R(q) r_i instead of from
//! node 0: the force evaluation uses an extended node list whose last N nodes are the
//! attachment points, and their forces are returned to the hub as the force Σ F_i (on node
//! 0) and the torque Σ R r_i × F_i (in Euler's equations).
//!
//! Approximation: the consistent mass matrix still couples each root element with node 0,
//! i.e. it uses the hub centre-of-mass acceleration where the attachment point's (which adds
//! α × r_i + ω × (ω × r_i)) belongs, and the root element's own end mass ρL₀/3 rides with the
//! hub translation without its rotational inertia. The neglected force is at most
//! (ρL₀/6)·|α × r + ω × (ω × r)| ≈ 3.9e-3 kg · 1.6e-5 m/s² ≈ 6e-8 N per root for the default
//! sail (R_s = 1 m, Ω = 0.004 rad/s), about 2e-7 of the 0.37 N root tension, and the
//! neglected inertia 12 · 7.7e-3 kg · 1 m² ≈ 0.09 kg·m² is 2e-4 of the hub's 500 kg·m².
//! The scheme still conserves exactly (up to RK4 error) the total angular momentum
//! Σ M_ij x_i × v_j + R I ω and the energy ½ vᵀMv + ½ ωᵀIω + strain energy without
//! external loads, because the root forces do work at, and exert moments about, the
//! attachment points.
//!
//! The hub is a solid cylinder of mass `masses.hub-kg`, radius a and height h:
//! I_axis = m a²/2, I_transverse = m (3a² + h²)/12. The gravity-gradient torque (3.67),
//! 3 μ/r³ r̂ × (I r̂), acts on it. The hub-torque command (S axes) is an actuator clamped to
//! `actuators.max-hub-torque-nm`.

mod diagnostics;
mod equilibrium;
mod step;

pub use diagnostics::{HubDiagnostics, HubLoadsNow};
pub(crate) use equilibrium::attach;
pub(crate) use step::RigidHubDynamics;

use crate::config::SailConfig;
use crate::forces::ForceBuffers;
use crate::math::{DMat3, DVec3};
use crate::model::Model;
use glam::DQuat;

/// The rigid hub's constant parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct HubBody {
    /// Principal moments of inertia in the hub frame (transverse, transverse, axial), kg·m².
    pub inertia_kg_m2: DVec3,
    /// Attachment point of each main tether in the hub frame, m: (R_s cos θ_i, R_s sin θ_i,
    /// axial offset of the attachment type), θ_i = 2π i / N (remote unit i's direction).
    pub attachment_hub_m: Vec<DVec3>,
    /// Largest hub-torque magnitude, N·m (`actuators.max-hub-torque-nm`).
    pub torque_limit_nm: f64,
}

impl HubBody {
    /// The hub of a config: solid cylinder, attachment points on a circle of radius R_s in
    /// the plane of the attachment type.
    pub fn from_config(cfg: &SailConfig) -> HubBody {
        let (m, a, h) = (cfg.masses.hub_kg, cfg.hub.radius_m, cfg.hub.height_m);
        let transverse = m * (3.0 * a * a + h * h) / 12.0;
        let n = cfg.mesh.main_tethers;
        let z = cfg.hub.attachment.axial_offset_m(h);
        let r_s = cfg.hub.attachment_radius_m;
        HubBody {
            inertia_kg_m2: DVec3::new(transverse, transverse, 0.5 * m * a * a),
            attachment_hub_m: (0..n)
                .map(|i| {
                    let (s, c) = (std::f64::consts::TAU * i as f64 / n as f64).sin_cos();
                    DVec3::new(r_s * c, r_s * s, z)
                })
                .collect(),
            torque_limit_nm: cfg.actuators.max_hub_torque_nm,
        }
    }

    /// The commanded torque clamped to the limit (same direction), N·m.
    pub fn clamp_torque(&self, torque_nm: DVec3) -> DVec3 {
        let len = torque_nm.length();
        if len > self.torque_limit_nm && len > 0.0 {
            torque_nm * (self.torque_limit_nm / len)
        } else {
            torque_nm
        }
    }
}

/// The rigid hub's force model: its constant parameters, the plant's model with the
/// attachment points and the force evaluation's work space.
#[derive(Debug, Clone)]
pub(crate) struct HubForces {
    pub(crate) body: HubBody,
    /// The force model: the plant's model with N extra nodes (the attachment points, numbered
    /// after the mesh's nodes) at the root ends of the main tethers. Its mass matrix is the
    /// plant's (order n, without the attachment nodes): only its force evaluation is used.
    pub(crate) model: Model,
    pub(crate) buffers: ForceBuffers,
}

/// The rigid hub's state and work space, owned by a [`crate::Plant`] built with
/// `model = "rigid-hub"`.
#[derive(Debug, Clone)]
pub struct RigidHub {
    pub(crate) forces: HubForces,
    /// The last evaluation at the current state (`write_state`, diagnostics; the steps use
    /// the integrator's stage buffers): positions and velocities of every node, then of the
    /// attachment points, m, m/s, and the forces, N (hub entry: with the root forces).
    pub(crate) pos: Vec<DVec3>,
    pub(crate) vel: Vec<DVec3>,
    pub(crate) acc: Vec<DVec3>,
    /// The uncharged evaluation's forces, for the propulsive nodal forces of the diagnostics.
    pub(crate) quiet_acc: Vec<DVec3>,
    /// Attitude: hub frame → S.
    pub(crate) attitude: DQuat,
    /// Angular velocity in the hub frame, rad/s.
    pub(crate) omega_hub_rad_s: DVec3,
}

impl RigidHub {
    /// The hub of `cfg` on the plant model `model`, at attitude `attitude` spinning at
    /// `omega_hub_rad_s` (hub frame).
    pub(crate) fn new(
        cfg: &SailConfig,
        model: &Model,
        attitude: DQuat,
        omega_hub_rad_s: DVec3,
    ) -> RigidHub {
        let force_model = attached_model(model);
        let n_ext = force_model.mesh.n_nodes;
        RigidHub {
            forces: HubForces {
                body: HubBody::from_config(cfg),
                buffers: ForceBuffers::new(&force_model),
                model: force_model,
            },
            pos: vec![DVec3::ZERO; n_ext],
            vel: vec![DVec3::ZERO; n_ext],
            acc: vec![DVec3::ZERO; n_ext],
            quiet_acc: vec![DVec3::ZERO; n_ext],
            attitude,
            omega_hub_rad_s,
        }
    }

    /// Nodes and attachment points: the work length of the integrator's stage buffers.
    pub(crate) fn work_len(&self) -> usize {
        self.forces.model.mesh.n_nodes
    }

    /// Hub frame → S rotation matrix.
    pub fn rotation(&self) -> DMat3 {
        DMat3::from_quat(self.attitude)
    }

    /// Angular momentum of the hub's rotation about its centre of mass, N·m·s, S axes.
    pub fn spin_angular_momentum_nms(&self) -> DVec3 {
        self.rotation() * (self.forces.body.inertia_kg_m2 * self.omega_hub_rad_s)
    }

    /// Rotational kinetic energy of the hub, J.
    pub fn rotational_energy_j(&self) -> f64 {
        0.5 * self
            .omega_hub_rad_s
            .dot(self.forces.body.inertia_kg_m2 * self.omega_hub_rad_s)
    }
}

/// The plant model with the main tethers' root elements moved onto N extra attachment nodes.
fn attached_model(model: &Model) -> Model {
    let mut ext = model.clone();
    let n = model.mesh.n_nodes;
    for t in 0..model.mesh.n_main {
        let k = model.mesh.main_element(t, 0);
        let node = (n + t) as u32;
        ext.mesh.node_a[k] = node;
        ext.elements[k].node_a = node;
    }
    ext.mesh.n_nodes = n + model.mesh.n_main;
    ext.mesh.point_mass_kg.resize(n + model.mesh.n_main, 0.0);
    ext
}
