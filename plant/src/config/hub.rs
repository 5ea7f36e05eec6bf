//! The plant model selector and the rigid hub of the generalized rigid-flexible model
//! (physics.md section 4): `model = "rigid-hub"` and the `[hub]` table.

use serde::{Deserialize, Serialize};

/// Which plant model runs (top-level key `model`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlantModel {
    /// The NPFEM model with a lumped-mass hub (physics.md section 3, default).
    #[default]
    Npfem,
    /// The NPFEM tethers on a rigid cylindrical hub with attitude dynamics (section 4).
    RigidHub,
    /// The reduced-order rigid axisymmetric disc of physics.md section 5
    /// ([`crate::reduced::ReducedPlant`], behind [`crate::Plant`] like the NPFEM models;
    /// [`crate::reduced::ReducedPlantConfig::from_sail`] is the translation). From this file it takes N
    /// (`mesh.main-tethers`), L, the main-tether density, the remote-unit mass and the
    /// auxiliary-tether mass (length × density, if `mesh.aux-tethers`) for J and I_z = 2J,
    /// the spin rate, the initial sail and clock angles, the orbit radius, the baseline
    /// voltage, V_w, n₀ and the constant wind speed of the `simplified` voltage force
    /// (`propulsion.model = "none"` turns that force off; `pic` is replaced by
    /// `simplified`), the actuator limits and dt. It ignores the rest: elasticity, mesh
    /// resolution, initial shape and coning, spin phase, the hub section, wind profiles
    /// ([`crate::Plant::warnings`] names those set).
    Reduced,
}

impl PlantModel {
    /// Its name in the sail file's `model` key.
    pub fn name(self) -> &'static str {
        match self {
            PlantModel::Npfem => "npfem",
            PlantModel::RigidHub => "rigid-hub",
            PlantModel::Reduced => "reduced",
        }
    }
}

/// Where the main tethers' attachment plane lies along the hub axis.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum AttachmentType {
    /// Type I: the end face on the +n side (downwind at zero sail angle), +height/2.
    #[serde(rename = "I")]
    TypeI,
    /// Type II: the plane through the hub's centre of mass (default).
    #[default]
    #[serde(rename = "II")]
    TypeII,
    /// Type III: the end face on the −n side, −height/2.
    #[serde(rename = "III")]
    TypeIII,
}

impl AttachmentType {
    /// Offset of the attachment plane from the hub centre of mass along the hub axis, m.
    pub fn axial_offset_m(self, height_m: f64) -> f64 {
        match self {
            AttachmentType::TypeI => 0.5 * height_m,
            AttachmentType::TypeII => 0.0,
            AttachmentType::TypeIII => -0.5 * height_m,
        }
    }
}

/// The rigid hub (`[hub]`), used with `model = "rigid-hub"`: a solid circular cylinder.
/// Its mass is `masses.hub-kg` (default 1000 kg) and its torque limit
/// `actuators.max-hub-torque-nm` (default 0.01 N·m), so that each quantity has one key.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct HubConfig {
    /// Cylinder radius, m; default 1, > 0.
    pub radius_m: f64,
    /// Cylinder height (along its axis), m; default 1, > 0.
    pub height_m: f64,
    /// Distance of the main tether attachment points from the hub axis, R_s, m; default 1
    /// (the rim), in (0, radius-m].
    pub attachment_radius_m: f64,
    /// Attachment plane: `"I"` (end face towards +n), `"II"` (through the centre of mass,
    /// default) or `"III"` (end face towards −n).
    pub attachment: AttachmentType,
}

impl Default for HubConfig {
    fn default() -> Self {
        HubConfig {
            radius_m: 1.0,
            height_m: 1.0,
            attachment_radius_m: 1.0,
            attachment: AttachmentType::TypeII,
        }
    }
}
