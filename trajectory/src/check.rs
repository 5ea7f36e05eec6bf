//! The open-loop check of a design: fly its guidance table (α(t) interpolated, τ by arcs) from
//! the departure circle in Cartesian coordinates with ode_solvers' adaptive Dormand–Prince
//! 8(5,3) and the vector form of the thrust law ([`ThrustModel::acceleration_m_s2`]), and
//! measure how far the end is from the target circular orbit. Independent of the solver: a
//! different integrator, coordinates, thrust formula and the control as written to the file.
//! Each arc is integrated on its own, so τ's jumps never sit inside a step.

use crate::guidance::Guidance;
use crate::thrust::{ThrustModel, in_plane_spin_axis};
use esail_geometry::constants::{AU_M, MU_SUN_M3_S2};
use esail_geometry::math::DVec3;
use ode_solvers::{Dop853, OutputType, System, Vector4, Vector6};
use serde::Serialize;

/// Relative tolerance of the check's integrator.
pub const RELATIVE_TOLERANCE: f64 = 1e-12;
/// Absolute tolerance of the check's integrator, in its units (m and m/s).
pub const ABSOLUTE_TOLERANCE: f64 = 1e-6;
/// The acceptance of issue 14: final radius within this of the target, au.
pub const RADIUS_LIMIT_AU: f64 = 1e-4;
/// The acceptance of issue 14: final velocity within this of the circular velocity, m/s.
pub const VELOCITY_LIMIT_M_S: f64 = 1.0;

/// How the open-loop flight ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OpenLoopCheck {
    /// Final distance from the Sun, au.
    pub final_radius_au: f64,
    /// Final radius minus the target's, au.
    pub radius_error_au: f64,
    /// Norm of the final velocity minus the circular velocity at the final position, m/s.
    pub velocity_error_m_s: f64,
    /// Final radial velocity, m/s.
    pub radial_velocity_m_s: f64,
    /// Right-hand-side evaluations of the integrator.
    pub evaluations: u64,
    /// Both errors within [`RADIUS_LIMIT_AU`] and [`VELOCITY_LIMIT_M_S`].
    pub passed: bool,
}

/// Why the check could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the open-loop integration failed on arc {arc}: {message}")]
pub struct CheckError {
    /// The arc's index.
    pub arc: usize,
    /// The integrator's message.
    pub message: String,
}

struct ArcFlight<'a> {
    guidance: &'a Guidance,
    arc: usize,
    thrust: ThrustModel,
}

impl System<f64, Vector4<f64>> for ArcFlight<'_> {
    fn system(&self, t: f64, y: &Vector4<f64>, dy: &mut Vector4<f64>) {
        let position = DVec3::new(y[0], y[1], 0.0);
        let r = position.length();
        let command = self.guidance.command_on_arc(self.arc, t);
        let axis = in_plane_spin_axis(position, command.signed_alpha_rad);
        let a = self.thrust.acceleration_m_s2(position, axis, command.on)
            - position * (MU_SUN_M3_S2 / (r * r * r));
        dy[0] = y[2];
        dy[1] = y[3];
        dy[2] = a.x;
        dy[3] = a.y;
    }
}

/// Fly `guidance` with `thrust` from the circle of `departure_radius_au` (at +X, moving
/// towards +Y, as the design starts) and compare with the circle of `arrival_radius_au`.
pub fn fly_open_loop(
    guidance: &Guidance,
    thrust: ThrustModel,
    departure_radius_au: f64,
    arrival_radius_au: f64,
) -> Result<OpenLoopCheck, CheckError> {
    let r0 = departure_radius_au * AU_M;
    let mut y = Vector4::new(r0, 0.0, 0.0, (MU_SUN_M3_S2 / r0).sqrt());
    let mut evaluations = 0u64;
    for (arc, (start, end, _)) in guidance.arcs().into_iter().enumerate() {
        if end <= start {
            continue;
        }
        let flight = ArcFlight {
            guidance,
            arc,
            thrust,
        };
        // The library's defaults (safety 0.9, PI β 0, step factors 1/3..6, automatic first
        // step) except: more steps allowed; no stiffness test, which the interpolated
        // control's kinks at the samples (α is piecewise cubic) trip without any stiffness;
        // sparse output (the accepted steps: the dense output of ode_solvers 0.6.2 is wrong
        // when its spacing is longer than a step, so the arc's end is read from the last step).
        let mut solver = Dop853::from_param(
            flight,
            start,
            end,
            end - start,
            y,
            RELATIVE_TOLERANCE,
            ABSOLUTE_TOLERANCE,
            0.9,
            0.0,
            0.333,
            6.0,
            end - start,
            0.0,
            10_000_000,
            u32::MAX,
            OutputType::Sparse,
        );
        let stats = solver.integrate().map_err(|e| CheckError {
            arc,
            message: e.to_string(),
        })?;
        evaluations += u64::from(stats.num_eval);
        match (solver.x_out().last(), solver.y_out().last()) {
            (Some(&t), Some(last)) if t == end => y = *last,
            _ => {
                return Err(CheckError {
                    arc,
                    message: format!("the integration did not reach the arc's end {end} s"),
                });
            }
        }
    }
    let position = DVec3::new(y[0], y[1], 0.0);
    let velocity = DVec3::new(y[2], y[3], 0.0);
    let rf = arrival_radius_au * AU_M;
    let r_hat = position.normalize();
    let target = DVec3::Z.cross(r_hat) * (MU_SUN_M3_S2 / rf).sqrt();
    let radius_error_au = position.length() / AU_M - arrival_radius_au;
    let velocity_error_m_s = (velocity - target).length();
    Ok(OpenLoopCheck {
        final_radius_au: position.length() / AU_M,
        radius_error_au,
        velocity_error_m_s,
        radial_velocity_m_s: velocity.dot(r_hat),
        evaluations,
        passed: radius_error_au.abs() <= RADIUS_LIMIT_AU
            && velocity_error_m_s <= VELOCITY_LIMIT_M_S,
    })
}

/// The sail flown with its spin axis fixed in inertial space: the Sun's gravity plus the
/// thrust law at `spin_axis`, from `position_m`, `velocity_m_s` (heliocentric, S axes) for
/// `duration_s`, by the same Dormand–Prince 8(5,3) and tolerances as [`fly_open_loop`], in 3D.
/// Returns the final position, m, and velocity, m/s. The reference the plant's integrated
/// orbit is checked against (esail-plant's tests).
pub fn fly_fixed_axis(
    thrust: ThrustModel,
    spin_axis: DVec3,
    position_m: DVec3,
    velocity_m_s: DVec3,
    duration_s: f64,
) -> Result<(DVec3, DVec3), CheckError> {
    struct FixedAxis {
        thrust: ThrustModel,
        axis: DVec3,
    }
    impl System<f64, Vector6<f64>> for FixedAxis {
        fn system(&self, _: f64, y: &Vector6<f64>, dy: &mut Vector6<f64>) {
            let position = DVec3::new(y[0], y[1], y[2]);
            let r = position.length();
            let a = self.thrust.acceleration_m_s2(position, self.axis, true)
                - position * (MU_SUN_M3_S2 / (r * r * r));
            dy[0] = y[3];
            dy[1] = y[4];
            dy[2] = y[5];
            dy[3] = a.x;
            dy[4] = a.y;
            dy[5] = a.z;
        }
    }
    let y0 = Vector6::new(
        position_m.x,
        position_m.y,
        position_m.z,
        velocity_m_s.x,
        velocity_m_s.y,
        velocity_m_s.z,
    );
    let system = FixedAxis {
        thrust,
        axis: spin_axis,
    };
    let error = |message: String| CheckError { arc: 0, message };
    // The settings of `fly_open_loop` (see there).
    let mut solver = Dop853::from_param(
        system,
        0.0,
        duration_s,
        duration_s,
        y0,
        RELATIVE_TOLERANCE,
        ABSOLUTE_TOLERANCE,
        0.9,
        0.0,
        0.333,
        6.0,
        duration_s,
        0.0,
        10_000_000,
        u32::MAX,
        OutputType::Sparse,
    );
    solver.integrate().map_err(|e| error(e.to_string()))?;
    match (solver.x_out().last(), solver.y_out().last()) {
        (Some(&t), Some(y)) if t == duration_s => {
            Ok((DVec3::new(y[0], y[1], y[2]), DVec3::new(y[3], y[4], y[5])))
        }
        _ => Err(error(format!(
            "the integration did not reach {duration_s} s"
        ))),
    }
}
