//! The sail configuration: a documented value type read from TOML.
//!
//! Every key is kebab-case, every default is the value of physics.md section 2 (Table 4-1 of
//! the study) and is stated on the field. Unknown keys are refused. Loading and validation
//! live in the `load` submodule; `configs/sails/default.toml` shows every key with its
//! default.

use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The whole sail: mesh, masses, tethers, initial state, propulsion, solar wind, actuators
/// and integrator. Build with [`SailConfig::from_toml_file`], [`SailConfig::from_toml_str`] or
/// `SailConfig::default()` (the defaults of physics.md section 2).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct SailConfig {
    /// Plant model: `npfem` (lumped-mass hub, default), `rigid-hub` (physics.md §4) or
    /// `reduced` (the rigid disc of §5: see [`PlantModel::Reduced`]).
    pub model: PlantModel,
    /// The rigid hub of `model = "rigid-hub"` (ignored by `npfem`).
    pub hub: HubConfig,
    /// Mesh topology and discretisation.
    pub mesh: MeshConfig,
    /// Lumped masses.
    pub masses: MassConfig,
    /// The main (charged) tethers.
    pub main_tether: MainTetherConfig,
    /// The auxiliary tethers between neighbouring remote units.
    pub aux_tether: AuxTetherConfig,
    /// Initial state.
    pub initial: InitialConfig,
    /// Propulsive (solar-wind) force model.
    pub propulsion: PropulsionConfig,
    /// Solar-wind speed profile.
    pub solar_wind: SolarWindConfig,
    /// Actuator limits (commands are clamped to these).
    pub actuators: ActuatorLimits,
    /// Time integration.
    pub integrator: IntegratorConfig,
    /// Tether deployment from reels on the rigid hub (docs/deployment.md); off by default
    /// (and then absent from the serialised config).
    #[serde(skip_serializing_if = "DeploymentConfig::is_off")]
    pub deployment: DeploymentConfig,
}

/// Mesh topology and discretisation (`[mesh]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct MeshConfig {
    /// Number of main tethers N, each ending at a remote unit; default 12, range 3..=48.
    pub main_tethers: usize,
    /// Finite elements per main tether n_m; default 5, range 1..=20.
    pub elements_per_main_tether: usize,
    /// Finite elements per auxiliary tether n_a; default 3, range 1..=20.
    pub elements_per_aux_tether: usize,
    /// Auxiliary tethers joining neighbouring remote units in a ring; default true.
    pub aux_tethers: bool,
    /// Mass matrix: `consistent` (default, (3.31)) or `lumped` (diagonal, an explicit option).
    pub mass_matrix: MassMatrixKind,
    /// Gauss–Legendre points per element for the propulsive force (and for gravity with
    /// `gravity = "quadrature"`); default 2, range 1..=5.
    pub quadrature_points: usize,
    /// Sun gravity: `nodal` (default) or `quadrature`. `quadrature` integrates
    /// ρ N g(x) over every element by Gauss–Legendre (3.42). `nodal` evaluates the tidal
    /// field exactly at the nodes and interpolates it linearly over each element: its
    /// quadrature is then exactly M_s·g, so the nodal accelerations are g itself and no
    /// element loop is needed. The two differ by the field's curvature over one element,
    /// μ L_e²/r⁴ ≈ 1e-18 m/s² (a test checks they agree); `nodal` is about twice as fast.
    pub gravity: GravityModel,
}

/// How Sun gravity is distributed over the mesh (see [`MeshConfig::gravity`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GravityModel {
    /// Tidal field evaluated at the nodes, interpolated linearly over elements.
    Nodal,
    /// Gauss–Legendre quadrature of the tidal field over every element.
    Quadrature,
}

impl Default for MeshConfig {
    fn default() -> Self {
        MeshConfig {
            main_tethers: 12,
            elements_per_main_tether: 5,
            elements_per_aux_tether: 3,
            aux_tethers: true,
            mass_matrix: MassMatrixKind::Consistent,
            quadrature_points: 2,
            gravity: GravityModel::Nodal,
        }
    }
}

/// Which element mass matrix the model assembles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MassMatrixKind {
    /// (ρ L0 / 6)·[[2, 1], [1, 2]] per element (3.31).
    Consistent,
    /// (ρ L0 / 2) on each end node, no coupling.
    Lumped,
}

/// Lumped masses (`[masses]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct MassConfig {
    /// Hub mass (lumped at node 0), kg; default 1000, > 0.
    pub hub_kg: f64,
    /// Mass of each remote unit (lumped at the tip of each main tether), kg; default 1.5, > 0.
    pub remote_unit_kg: f64,
}

impl Default for MassConfig {
    fn default() -> Self {
        MassConfig {
            hub_kg: 1000.0,
            remote_unit_kg: 1.5,
        }
    }
}

/// The main tethers (`[main-tether]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct MainTetherConfig {
    /// Undeformed length L, m; default 10,000, > 0.
    pub length_m: f64,
    /// Young's modulus E, Pa; default 70e9, > 0.
    pub youngs_modulus_pa: f64,
    /// Linear density ρ (mass per undeformed length), kg/m; default 1.155e-5, > 0.
    pub linear_density_kg_m: f64,
    /// Wire radius r_w, m; default 3.690e-5, > 0. Cross-section π r_w² (stiffness), and the
    /// radius of the `pic` force model.
    pub radius_m: f64,
    /// Kelvin–Voigt damping time τ, s: tension E A (ε + τ dε/dt) while taut; default 0 (no
    /// material damping, as in the study), ≥ 0.
    pub kelvin_voigt_s: f64,
}

impl Default for MainTetherConfig {
    fn default() -> Self {
        MainTetherConfig {
            length_m: 10_000.0,
            youngs_modulus_pa: 70e9,
            linear_density_kg_m: 1.155e-5,
            radius_m: 3.690e-5,
            kelvin_voigt_s: 0.0,
        }
    }
}

/// The auxiliary tethers (`[aux-tether]`). Table 4-1's density and radius are taken
/// literally (physics.md section 2: each weighs 1.40 kg).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct AuxTetherConfig {
    /// Undeformed length, m, > 0; default (key absent): the chord between neighbouring remote
    /// units, 2 L sin(π/N) (5176.38 m for the defaults; L + R_s in place of L with the
    /// rigid hub).
    pub length_m: Option<f64>,
    /// Young's modulus E, Pa; default 2.5e9, > 0.
    pub youngs_modulus_pa: f64,
    /// Linear density ρ, kg/m; default 2.705e-4, > 0.
    pub linear_density_kg_m: f64,
    /// Wire radius, m; default 2.462e-5, > 0 (cross-section π r²).
    pub radius_m: f64,
    /// Kelvin–Voigt damping time τ, s; default 0, ≥ 0.
    pub kelvin_voigt_s: f64,
}

impl Default for AuxTetherConfig {
    fn default() -> Self {
        AuxTetherConfig {
            length_m: None,
            youngs_modulus_pa: 2.5e9,
            linear_density_kg_m: 2.705e-4,
            radius_m: 2.462e-5,
            kelvin_voigt_s: 0.0,
        }
    }
}

/// Axial stiffness E·π·r², N.
pub fn axial_stiffness_n(youngs_modulus_pa: f64, radius_m: f64) -> f64 {
    youngs_modulus_pa * std::f64::consts::PI * radius_m * radius_m
}

impl SailConfig {
    /// Undeformed auxiliary tether length, m: the configured one or the chord 2 L sin(π/N)
    /// (2 (L + R_s) sin(π/N) with `model = "rigid-hub"`: the remote units then lie R_s
    /// further out).
    pub fn aux_length_m(&self) -> f64 {
        self.aux_tether.length_m.unwrap_or_else(|| {
            let n = self.mesh.main_tethers.max(1) as f64;
            let root_m = match self.model {
                PlantModel::Npfem | PlantModel::Reduced => 0.0,
                PlantModel::RigidHub => self.hub.attachment_radius_m,
            };
            2.0 * (self.main_tether.length_m + root_m) * (std::f64::consts::PI / n).sin()
        })
    }
}

/// Initial state (`[initial]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct InitialConfig {
    /// Initial shape: `equilibrium` (pre-stretched relative equilibrium, default) or
    /// `nominal` (unstretched, zero tension).
    pub shape: InitialShape,
    /// Spin rate Ω₀ about the spin axis, rad/s; default 0.004, > 0.
    pub spin_rate_rad_s: f64,
    /// Sail angle α, deg; default 0. A negative value means (|α|, δ + 180°) (physics.md §1).
    pub sail_angle_deg: f64,
    /// Clock angle δ, deg; default 0.
    pub clock_angle_deg: f64,
    /// Spin phase of remote unit 1, deg, added to the Euler angle ψ of the study's
    /// attitude R_z(δ) R_y(α) (physics.md §1); default 0.
    pub spin_phase_deg: f64,
    /// Initial coning angle β₀, deg, every tether tilted towards +n; default 0, range
    /// [-10, 10].
    pub coning_deg: f64,
    /// Radius of the circular orbit in the ecliptic, au; default 1, > 0.
    pub orbit_radius_au: f64,
}

impl Default for InitialConfig {
    fn default() -> Self {
        InitialConfig {
            shape: InitialShape::Equilibrium,
            spin_rate_rad_s: 0.004,
            sail_angle_deg: 0.0,
            clock_angle_deg: 0.0,
            spin_phase_deg: 0.0,
            coning_deg: 0.0,
            orbit_radius_au: 1.0,
        }
    }
}

/// Initial shape of the tethers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InitialShape {
    /// Relative equilibrium of the spinning sail with no propulsion.
    Equilibrium,
    /// Unstretched lengths, zero tension (starts with a transient).
    Nominal,
}

/// Propulsive force model (`[propulsion]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct PropulsionConfig {
    /// `pic` (3.13, 3.19, default), `simplified` (3.16–3.17) or `none`.
    pub model: ForceModelKind,
    /// Coefficient K of the `pic` model: `"K1"` (3.09), `"K2"` (11.74, default), `"K3"`
    /// (56.36) or any positive number.
    pub pic_k: PicK,
    /// Baseline voltage of every main tether (the safe command), V; default 20,000.
    pub voltage_v: f64,
    /// Solar-wind potential V_w of the `simplified` model, V; default 1000, ≥ 0.
    pub wind_potential_v: f64,
    /// Electron density n₀ at 1 au, m⁻³; default 7.3e6, > 0. Scales as (au/r)².
    pub electron_density_m3: f64,
    /// Electron temperature T_e0 at 1 au, eV; default 12, > 0. Scales as (au/r)^(1/3).
    pub electron_temperature_ev: f64,
}

impl Default for PropulsionConfig {
    fn default() -> Self {
        PropulsionConfig {
            model: ForceModelKind::Pic,
            pic_k: PicK::K2,
            voltage_v: 20_000.0,
            wind_potential_v: 1000.0,
            electron_density_m3: 7.3e6,
            electron_temperature_ev: 12.0,
        }
    }
}

/// Which propulsive force per unit length acts on the main tethers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ForceModelKind {
    /// f = K m_p n u⊥² r₀ / √(exp[(m_p u⊥²/(eV)) ln(r₀/r_w)] − 1).
    Pic,
    /// f = 0.18 max(0, V − V_w) √(ε₀ m_p n) u⊥.
    Simplified,
    /// No propulsive force.
    None,
}

mod pic_k;
pub use pic_k::PicK;

mod hub;
pub use hub::{AttachmentType, HubConfig, PlantModel};

mod deployment;
pub use deployment::{DeploymentConfig, DeploymentProfile};

/// Solar-wind speed profile (`[solar-wind]`). The wind is radial from the Sun.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct SolarWindConfig {
    /// `constant` (default), `steps` or `csv`.
    pub profile: WindProfileKind,
    /// Speed of the `constant` profile, m/s; default 400,000, ≥ 0.
    pub speed_m_s: f64,
    /// Steps of the `steps` profile: `{ from-s = T, speed-m-s = U }`, times increasing; the
    /// speed before the first step is the first step's.
    pub steps: Vec<WindStep>,
    /// CSV file of the `csv` profile, relative to the config file: a header line, then rows
    /// `t_s,speed_m_s` with increasing times; linear interpolation, held constant outside.
    pub csv_file: Option<PathBuf>,
    /// Samples read from `csv-file` at load time (not a key).
    #[serde(skip)]
    pub csv_samples: Vec<WindStep>,
}

impl Default for SolarWindConfig {
    fn default() -> Self {
        SolarWindConfig {
            profile: WindProfileKind::Constant,
            speed_m_s: 400_000.0,
            steps: Vec::new(),
            csv_file: None,
            csv_samples: Vec::new(),
        }
    }
}

/// Kind of solar-wind speed profile.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WindProfileKind {
    /// One speed all the time.
    Constant,
    /// Piecewise-constant steps.
    Steps,
    /// A time series from a CSV file, interpolated linearly.
    Csv,
}

/// One step (or one CSV sample) of a solar-wind profile.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct WindStep {
    /// Simulated time the speed applies from, s.
    pub from_s: f64,
    /// Speed, m/s, ≥ 0.
    pub speed_m_s: f64,
}

/// Actuator limits (`[actuators]`): commands are clamped to these (physics.md 3.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct ActuatorLimits {
    /// Largest thrust magnitude of each remote unit, N; default 0.01, ≥ 0.
    pub max_thrust_n: f64,
    /// Largest hub torque magnitude, N·m; default 0.01, ≥ 0.
    pub max_hub_torque_nm: f64,
    /// Lowest tether voltage, V; default 0, ≥ 0.
    pub min_voltage_v: f64,
    /// Highest tether voltage, V; default 40,000, ≥ min-voltage-v.
    pub max_voltage_v: f64,
}

impl Default for ActuatorLimits {
    fn default() -> Self {
        ActuatorLimits {
            max_thrust_n: 0.01,
            max_hub_torque_nm: 0.01,
            min_voltage_v: 0.0,
            max_voltage_v: 40_000.0,
        }
    }
}

/// Time integration (`[integrator]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct IntegratorConfig {
    /// Fixed RK4 step, s; default 0.01, in [1e-6, 1] (up to 60 with `model = "reduced"`).
    pub dt_s: f64,
    /// The reference orbit is re-centred on the hub at a step boundary once the hub is this
    /// far from it, m; default 1000, > 0 (physics.md "Numerical precision").
    pub recenter_distance_m: f64,
}

impl Default for IntegratorConfig {
    fn default() -> Self {
        IntegratorConfig {
            dt_s: 0.01,
            recenter_distance_m: 1000.0,
        }
    }
}

mod load;
pub use load::{ConfigError, CsvProblem};
