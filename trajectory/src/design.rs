//! A designed transfer in SI units: the samples of the trajectory (time, heliocentric ecliptic
//! position and velocity, sail and clock angle, τ), its thrust and coast arcs and a summary;
//! written as CSV and JSON text (the caller writes the files).

use crate::config::{DesignConfig, SailSource};
use crate::indirect::{
    self, Node, Problem, ShootingError, Solution, time_unit_s, velocity_unit_m_s,
};
use esail_geometry::constants::AU_M;
use serde::Serialize;
use std::fmt::Write as _;
use std::ops::ControlFlow;

const DAY_S: f64 = 86400.0;

/// One row of the trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    /// Time since departure, s.
    pub t_s: f64,
    /// Heliocentric ecliptic position, m (departure on +X, motion towards +Y, Z = 0).
    pub position_m: [f64; 3],
    /// Heliocentric velocity, m/s.
    pub velocity_m_s: [f64; 3],
    /// Sail angle α (physics.md §1, from the Sun line), deg, in [0, α_max].
    pub alpha_deg: f64,
    /// Clock angle δ, deg: +90 when the spin axis leans prograde, −90 retrograde.
    pub delta_deg: f64,
    /// Propulsion coefficient τ: 1 on, 0 coasting.
    pub tau: u8,
}

impl Sample {
    /// Distance from the Sun, au.
    pub fn radius_au(&self) -> f64 {
        let [x, y, z] = self.position_m;
        (x * x + y * y + z * z).sqrt() / AU_M
    }
    /// The signed in-plane sail angle, deg (positive prograde).
    pub fn signed_alpha_deg(&self) -> f64 {
        if self.delta_deg < 0.0 {
            -self.alpha_deg
        } else {
            self.alpha_deg
        }
    }
}

/// A thrust (τ = 1) or coast (τ = 0) arc.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Arc {
    /// Start, days after departure.
    pub start_day: f64,
    /// End, days after departure.
    pub end_day: f64,
    /// τ on this arc.
    pub tau: u8,
}

impl Arc {
    /// Length, days.
    pub fn days(&self) -> f64 {
        self.end_day - self.start_day
    }
}

/// The designed transfer and how it was found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Design {
    /// Config name.
    pub name: String,
    /// a_c, mm/s².
    pub characteristic_acceleration_mm_s2: f64,
    /// Thrust at 1 au facing the Sun, N (when a_c came from the sail's parameters).
    pub thrust_n: Option<f64>,
    /// Total mass, kg (when a_c came from the sail's parameters).
    pub total_mass_kg: Option<f64>,
    /// Departure circle, au.
    pub departure_radius_au: f64,
    /// Arrival circle, au.
    pub arrival_radius_au: f64,
    /// Bound on |α|, deg.
    pub max_sail_angle_bound_deg: f64,
    /// Minimum transfer time, days.
    pub transfer_time_days: f64,
    /// Arcs in time order.
    pub arcs: Vec<Arc>,
    /// Total coast time, days.
    pub coast_days: f64,
    /// Largest |α| on the thrust arcs, deg.
    pub max_abs_alpha_thrust_deg: f64,
    /// Largest |α| over the whole transfer (coast arcs included: the attitude the costates
    /// prescribe there has no effect), deg.
    pub max_abs_alpha_deg: f64,
    /// Share of the thrust time spent on the bound |α| = α_max.
    pub thrust_time_on_bound_fraction: f64,
    /// The solver's own rendezvous miss: radius, au.
    pub solver_radius_miss_au: f64,
    /// The solver's own rendezvous miss: velocity, m/s.
    pub solver_velocity_miss_m_s: f64,
    /// Variation of the Hamiltonian over the transfer (0 on an exact extremal; H ≈ 1e-1).
    pub hamiltonian_span: f64,
    /// Initial costate (λ_r, λ_u, λ_v), unit length, canonical units.
    pub initial_costate: [f64; 3],
    /// RK4 steps of the solver.
    pub steps: usize,
    /// Levenberg–Marquardt iterations of the final shooting.
    pub iterations: usize,
    /// The trajectory.
    pub samples: Vec<Sample>,
}

/// Solve `config` (scan of costate directions, shooting) and build the design.
pub fn design(config: &DesignConfig) -> Result<Design, ShootingError> {
    let p = config.problem();
    let solution = indirect::solve(
        &p,
        config.max_transfer_time(),
        &config.shooting,
        config.starts,
    )?;
    Ok(Design::from_solution(config, &p, &solution))
}

impl Design {
    /// Propagate `solution` of `p` once more, recording, and summarise it.
    pub fn from_solution(config: &DesignConfig, p: &Problem, solution: &Solution) -> Self {
        let steps = config.shooting.steps;
        let mut nodes: Vec<Node> = Vec::with_capacity(steps + 8);
        let run = indirect::propagate(
            p,
            solution.costate(),
            solution.transfer_time(),
            steps,
            |n| {
                // A sliver of a step after a switch would make the interpolation of α
                // ill-conditioned: keep one node of the two.
                match nodes.last_mut() {
                    Some(last) if last.on == n.on && n.t - last.t < 1e-9 => *last = *n,
                    _ => nodes.push(*n),
                }
                ControlFlow::Continue(())
            },
        );
        let (tu, vu) = (time_unit_s(), velocity_unit_m_s());
        let samples: Vec<Sample> = nodes
            .iter()
            .map(|n| {
                let [r, theta, u, v, ..] = n.state;
                let (s, c) = theta.sin_cos();
                Sample {
                    t_s: n.t * tu,
                    position_m: [r * c * AU_M, r * s * AU_M, 0.0],
                    velocity_m_s: [(u * c - v * s) * vu, (u * s + v * c) * vu, 0.0],
                    alpha_deg: n.alpha_rad.abs().to_degrees(),
                    delta_deg: if n.alpha_rad < 0.0 { -90.0 } else { 90.0 },
                    tau: u8::from(n.on),
                }
            })
            .collect();
        let arcs = arcs_of(&samples);
        let bound = config.max_sail_angle_deg;
        let thrust: Vec<&Sample> = samples.iter().filter(|s| s.tau == 1).collect();
        let max_thrust = thrust.iter().map(|s| s.alpha_deg).fold(0.0, f64::max);
        // Time on the bound: sum of steps whose both ends sit on it (thrusting).
        let (mut on_bound, mut thrusting) = (0.0, 0.0);
        for w in samples.windows(2) {
            if w[0].tau == 1 && w[1].tau == 1 {
                let dt = w[1].t_s - w[0].t_s;
                thrusting += dt;
                if w[0].alpha_deg > bound - 1e-9 && w[1].alpha_deg > bound - 1e-9 {
                    on_bound += dt;
                }
            }
        }
        let miss = p.miss(&run.final_state);
        let (thrust_n, total_mass_kg) = match &config.sail {
            SailSource::Given => (None, None),
            SailSource::Parameters(sp) => (Some(sp.thrust_n()), Some(sp.total_mass_kg())),
        };
        Design {
            name: config.name.clone(),
            characteristic_acceleration_mm_s2: config.thrust.characteristic_acceleration_m_s2 * 1e3,
            thrust_n,
            total_mass_kg,
            departure_radius_au: config.departure_radius_au,
            arrival_radius_au: config.arrival_radius_au,
            max_sail_angle_bound_deg: bound,
            transfer_time_days: solution.transfer_time() * tu / DAY_S,
            coast_days: arcs.iter().filter(|a| a.tau == 0).map(Arc::days).sum(),
            arcs,
            max_abs_alpha_thrust_deg: max_thrust,
            max_abs_alpha_deg: samples.iter().map(|s| s.alpha_deg).fold(0.0, f64::max),
            thrust_time_on_bound_fraction: if thrusting > 0.0 {
                on_bound / thrusting
            } else {
                0.0
            },
            solver_radius_miss_au: miss[0],
            solver_velocity_miss_m_s: (miss[1] * miss[1] + miss[2] * miss[2]).sqrt() * vu,
            hamiltonian_span: run.hamiltonian_span,
            initial_costate: solution.costate(),
            steps,
            iterations: solution.iterations,
            samples,
        }
    }

    /// The trajectory as CSV: a header, then one row per sample (both sides of a switch: the
    /// row with the old τ and the row with the new τ share a time). Shortest round-trip
    /// formatting, so reading it back gives the same numbers.
    pub fn to_csv(&self) -> String {
        let mut out = String::from(CSV_HEADER);
        out.push('\n');
        for s in &self.samples {
            let [x, y, z] = s.position_m;
            let [vx, vy, vz] = s.velocity_m_s;
            let _ = writeln!(
                out,
                "{},{},{x},{y},{z},{vx},{vy},{vz},{},{},{},{}",
                s.t_s,
                s.t_s / DAY_S,
                s.radius_au(),
                s.alpha_deg,
                s.delta_deg,
                s.tau
            );
        }
        out
    }

    /// The design as pretty JSON (summary and samples).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

/// The CSV header of [`Design::to_csv`].
pub const CSV_HEADER: &str =
    "t_s,t_day,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,r_au,alpha_deg,delta_deg,tau";

/// The arcs of a sample sequence: a new arc wherever τ changes.
pub fn arcs_of(samples: &[Sample]) -> Vec<Arc> {
    let mut arcs: Vec<Arc> = Vec::new();
    for s in samples {
        let day = s.t_s / DAY_S;
        match arcs.last_mut() {
            Some(a) if a.tau == s.tau => a.end_day = day,
            _ => arcs.push(Arc {
                start_day: day,
                end_day: day,
                tau: s.tau,
            }),
        }
    }
    arcs
}
