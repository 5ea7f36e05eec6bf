//! Minimum-time E-sail transfers between coplanar circular heliocentric orbits (the study's
//! section 7.3, issue 14 part 1): the design library behind `esail-bench traj design`.
//!
//! | module | what |
//! |---|---|
//! | [`thrust`] | the thrust law (7.29)–(7.30), the optimal sail angle, a_c from the sail's parameters |
//! | [`indirect`] | the method: Pontryagin's conditions, switch-locating RK4 propagation, Levenberg–Marquardt shooting, the costate scan and the continuation in a_c |
//! | [`config`] | the design config (TOML text in, checked values out; errors name file and key) |
//! | [`design`] | the designed transfer in SI units, its arcs and summary; CSV and JSON text |
//! | [`guidance`] | the trajectory CSV read back and interpolated: α(t), δ(t), τ(t) |
//! | [`check`] | the independent open-loop check (Dormand–Prince 8(5,3), Cartesian) |
//!
//! **Method** (docs/trajectory.md has the derivation and the figures): indirect. With the
//! thrust law of (7.29) the α that maximises the Hamiltonian is ½ atan2(λ_v, λ_u) in closed
//! form, clipped to ±α_max (the constrained maximiser, since the Hamiltonian's α part is
//! |λ|cos(2α − φ)); τ is bang-bang on the sign of the switching function. The unknowns are the
//! initial costate's direction (two angles) and t_f; the conditions are the arrival circle's
//! radius, zero radial velocity and circular speed (the phase is free, so θ and its costate
//! drop out). RK4 with a fixed number of steps (default 2000 over the transfer: a local error
//! of ~1e-12 in canonical units) and each switch located inside its step to 1e-15 time units
//! keep the shooting function smooth; Levenberg–Marquardt stops at a miss norm of 1e-10
//! canonical units (15 m in radius, 3 µm/s in velocity). The start is the best of a 24 × 48
//! scan of costate directions, each flown up to the longest transfer, keeping its closest
//! approach to the target; the shortest converged transfer of the best starts wins.
//! Why indirect: the optimal control is closed-form, there are only three unknowns, the answer
//! is accurate to the integrator's precision, and no NLP solver is needed.
//!
//! ```
//! use esail_trajectory::thrust::{ThrustModel, in_plane_spin_axis};
//! use glam::DVec3;
//! let model = ThrustModel { characteristic_acceleration_m_s2: 1e-3 };
//! let at_2au = DVec3::new(2.0 * ThrustModel::REFERENCE_DISTANCE_M, 0.0, 0.0);
//! // Facing the Sun at 2 au: half of a_c, straight outwards.
//! let a = model.acceleration_m_s2(at_2au, in_plane_spin_axis(at_2au, 0.0), true);
//! assert!((a - DVec3::new(0.5e-3, 0.0, 0.0)).length() < 1e-18);
//! ```

pub mod check;
pub mod config;
pub mod design;
pub mod guidance;
pub mod indirect;
pub mod thrust;
