//! The equations of motion in coordinates relative to a reference orbit (physics.md section 3
//! and "Numerical precision"): M_s a = F_elastic + F_gravity,tidal + F_propulsive + F_input.
//!
//! The constant model is [`crate::model`], the tidal field [`crate::tidal`], the nodal forces
//! [`crate::forces`]; this module solves the mass matrix for the accelerations. Dependencies
//! run one way: dynamics → forces → (model, tidal, propulsion).

use crate::actuation::ActuatorInput;
use crate::config::GravityModel;
use crate::forces::{ForceBuffers, ForceTotals};
use crate::integrator::{Dynamics, Stage};
use crate::math::DVec3;
use crate::model::Model;
use crate::orbit::ReferenceOrbit;
use crate::tidal::TidalFrame;
use crate::wind::SolarWind;

impl Model {
    /// Accelerations, m/s², into `acc`: forces, then M_s a = F per axis (and the nodal
    /// tidal field). Allocation-free.
    #[allow(clippy::too_many_arguments)]
    pub fn accelerations(
        &self,
        frame: &TidalFrame,
        pos: &[DVec3],
        vel: &[DVec3],
        wind_speed_m_s: f64,
        input: &ActuatorInput,
        acc: &mut [DVec3],
        buffers: &mut ForceBuffers,
    ) -> ForceTotals {
        let totals = self.forces(frame, pos, vel, wind_speed_m_s, input, acc, buffers);
        let work = &mut buffers.solve_work;
        if self.gravity == GravityModel::Nodal {
            // The nodal tidal field is added as each node's solution is stored.
            let n = self.mass_factor.order();
            let tidal = &mut buffers.tidal_m_s2[..n];
            frame.tidal_into(self.simd_path(), &pos[..n], tidal);
            self.mass_factor.solve_in_place_then(acc, work, |i, a| {
                // SAFETY: `solve_in_place_then` passes only node indices below the matrix
                // order, the length of `tidal`.
                a + unsafe { *tidal.get_unchecked(i) }
            });
        } else {
            self.mass_factor.solve_in_place(acc, work);
        }
        totals
    }
}

/// What both NPFEM models (lumped and rigid hub) read and advance during one step: the
/// reference orbit's stage positions, the solar wind, the applied input, and the re-centring
/// of the reference point on the hub after the step.
pub(crate) struct StepContext<'a> {
    /// Heliocentric reference position at each stage, m.
    stage_ref: [DVec3; 4],
    /// The reference orbit after the step.
    next: ReferenceOrbit,
    reference: &'a mut ReferenceOrbit,
    recenterings: &'a mut u64,
    recenter_distance_m: f64,
    wind: &'a SolarWind,
    wind_override_m_s: Option<f64>,
    /// The input applied during the step (faults included).
    pub input: &'a ActuatorInput,
}

impl<'a> StepContext<'a> {
    /// The context of a step of `h` from the reference orbit `reference`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        h: f64,
        reference: &'a mut ReferenceOrbit,
        recenterings: &'a mut u64,
        recenter_distance_m: f64,
        wind: &'a SolarWind,
        wind_override_m_s: Option<f64>,
        input: &'a ActuatorInput,
    ) -> StepContext<'a> {
        let (stage_ref, next) = reference.rk4_stage_positions(h);
        StepContext {
            stage_ref,
            next,
            reference,
            recenterings,
            recenter_distance_m,
            wind,
            wind_override_m_s,
            input,
        }
    }

    /// Heliocentric position of the reference point at a stage, m.
    #[inline]
    pub(crate) fn reference_m(&self, stage: Stage) -> DVec3 {
        self.stage_ref[stage.index]
    }

    /// Solar-wind speed at a stage, m/s (the override if set).
    #[inline]
    pub(crate) fn wind_m_s(&self, stage: Stage) -> f64 {
        self.wind_override_m_s
            .unwrap_or_else(|| self.wind.speed_m_s(stage.time_s))
    }

    /// After the step: the reference orbit advanced, and moved onto the hub (exact in the
    /// relative coordinates' precision) once the hub is farther than the re-centring
    /// distance.
    pub(crate) fn advance(&mut self, pos: &mut [DVec3], vel: &mut [DVec3]) {
        *self.reference = self.next;
        if pos[0].length() > self.recenter_distance_m {
            let (dx, dv) = (pos[0], vel[0]);
            self.reference.shift(dx, dv);
            for (p, v) in pos.iter_mut().zip(vel.iter_mut()) {
                *p -= dx;
                *v -= dv;
            }
            *self.recenterings += 1;
        }
    }
}

/// The NPFEM model with the lumped hub during one step, as the integrator sees it.
pub(crate) struct LumpedDynamics<'a> {
    pub model: &'a Model,
    pub buffers: &'a mut ForceBuffers,
    pub ctx: StepContext<'a>,
}

impl Dynamics for LumpedDynamics<'_> {
    type Extra = ();

    #[inline]
    fn derivative(
        &mut self,
        stage: Stage,
        pos: &mut [DVec3],
        vel: &mut [DVec3],
        _: (),
        acc: &mut [DVec3],
    ) {
        let frame = TidalFrame::new(self.ctx.reference_m(stage));
        let wind = self.ctx.wind_m_s(stage);
        let input = self.ctx.input;
        self.model
            .accelerations(&frame, pos, vel, wind, input, acc, self.buffers);
    }

    fn after_step(&mut self, pos: &mut [DVec3], vel: &mut [DVec3], _: ()) {
        self.ctx.advance(pos, vel);
    }
}
