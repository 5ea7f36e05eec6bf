//! The indirect method: Pontryagin's necessary conditions for the minimum-time coplanar
//! circle-to-circle rendezvous, solved by shooting.
//!
//! Canonical units: length 1 au, time √(au³/μ) (58.13 days), so μ = 1 and the departure
//! orbit's speed at 1 au is 1. The phase is free, so the polar angle θ drops out of the
//! optimisation (its costate is 0) and the state is (r, u, v): radius, radial and transverse
//! velocity, with costates (λ_r, λ_u, λ_v):
//!
//! - r' = u, θ' = v/r, u' = v²/r − 1/r² + τ(a/r)d_r(α), v' = −uv/r + τ(a/r)d_t(α), with
//!   (d_r, d_t) = (½(1 + cos²α), ½ sin α cos α) ([`crate::thrust::direction_components`]);
//! - the controls maximise λ·f: α = clip(½ atan2(λ_v, λ_u), ±α_max) in closed form
//!   ([`crate::thrust::optimal_sail_angle`]), τ = 1 when the switching function
//!   S = (a/r)(λ_u d_r + λ_v d_t) > 0, else 0 (bang-bang; coast arcs where no attainable
//!   thrust direction helps);
//! - λ' = −∂H/∂x with the control held, H = λ_r u + λ_u u' + λ_v v' constant > 0 on the
//!   optimum (checked: [`Propagation::hamiltonian_span`]).
//!
//! Unknowns: the direction of the initial costate (two angles: its scale is free) and t_f;
//! conditions: r(t_f) = r_f, u(t_f) = 0, v(t_f) = 1/√r_f. The propagation is a fixed-step RK4
//! that locates every switch (sign change of S) inside its step by regula falsi (Illinois) and
//! restarts the step there, so the shooting function is smooth in the unknowns and Newton
//! converges; a Levenberg–Marquardt iteration with a forward-difference Jacobian solves it.
//! The start comes from a scan of costate directions ([`scan`]) or a neighbouring solution
//! ([`continuation`]).

use crate::thrust::{direction_components, optimal_sail_angle};
use esail_geometry::constants::{AU_M, MU_SUN_M3_S2};
use nalgebra::{Matrix3, Vector3};
use std::ops::ControlFlow;

/// The time unit, s: √(au³/μ).
pub fn time_unit_s() -> f64 {
    (AU_M.powi(3) / MU_SUN_M3_S2).sqrt()
}

/// The velocity unit, m/s: au per time unit (the circular speed at 1 au).
pub fn velocity_unit_m_s() -> f64 {
    AU_M / time_unit_s()
}

/// The acceleration unit, m/s²: μ/au² (the Sun's gravity at 1 au).
pub fn acceleration_unit_m_s2() -> f64 {
    MU_SUN_M3_S2 / (AU_M * AU_M)
}

/// A transfer problem in canonical units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Problem {
    /// a_c at 1 au over the acceleration unit.
    pub acceleration: f64,
    /// Radius of the departure circle, au.
    pub departure_radius: f64,
    /// Radius of the arrival circle, au.
    pub arrival_radius: f64,
    /// Largest |α|, rad (< 90°).
    pub max_sail_angle_rad: f64,
}

/// State and costate: r, θ, u, v, λ_r, λ_u, λ_v (canonical units).
pub type State = [f64; 7];

/// One point of a propagation: time, state and the controls there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node {
    /// Time since departure, time units.
    pub t: f64,
    /// State and costate.
    pub state: State,
    /// Signed in-plane sail angle, rad (positive towards the prograde direction).
    pub alpha_rad: f64,
    /// Propulsion on (τ = 1).
    pub on: bool,
}

impl Problem {
    /// The optimal sail angle (rad) and the switching function at `y`.
    pub fn control(&self, y: &State) -> (f64, f64) {
        let alpha = optimal_sail_angle(y[5], y[6], self.max_sail_angle_rad);
        let (dr, dt) = direction_components(alpha);
        (alpha, self.acceleration / y[0] * (y[5] * dr + y[6] * dt))
    }

    /// Time derivative of state and costate with propulsion `on`.
    pub fn derivative(&self, y: &State, on: bool) -> State {
        let [r, _, u, v, lr, lu, lv] = *y;
        let (alpha, switching) = self.control(y);
        let (dr, dt) = direction_components(alpha);
        let thrust = if on { self.acceleration / r } else { 0.0 };
        // ∂(a/r · λ·d)/∂r = −(a/r²)(λ·d), so −∂H/∂r gains +switching/r when on.
        let thrust_r = if on { switching / r } else { 0.0 };
        [
            u,
            v / r,
            v * v / r - 1.0 / (r * r) + thrust * dr,
            -u * v / r + thrust * dt,
            lu * (v * v / (r * r) - 2.0 / (r * r * r)) - lv * u * v / (r * r) + thrust_r,
            -lr + lv * v / r,
            -2.0 * lu * v / r + lv * u / r,
        ]
    }

    /// The Hamiltonian λ·f with propulsion `on`.
    pub fn hamiltonian(&self, y: &State, on: bool) -> f64 {
        let d = self.derivative(y, on);
        y[4] * d[0] + y[5] * d[2] + y[6] * d[3]
    }

    /// The departure state with the initial costate `costate` (λ_r, λ_u, λ_v).
    pub fn initial_state(&self, costate: [f64; 3]) -> State {
        let r0 = self.departure_radius;
        [
            r0,
            0.0,
            0.0,
            r0.powf(-0.5),
            costate[0],
            costate[1],
            costate[2],
        ]
    }

    /// The rendezvous miss at `y`: (r − r_f, u, v − 1/√r_f).
    pub fn miss(&self, y: &State) -> [f64; 3] {
        [
            y[0] - self.arrival_radius,
            y[2],
            y[3] - self.arrival_radius.powf(-0.5),
        ]
    }
}

fn consistent(switching: f64, on: bool) -> bool {
    if on { switching > 0.0 } else { switching < 0.0 }
}

fn rk4(p: &Problem, y: &State, h: f64, on: bool) -> State {
    let add = |a: &State, b: &State, s: f64| -> State { std::array::from_fn(|i| a[i] + s * b[i]) };
    let k1 = p.derivative(y, on);
    let k2 = p.derivative(&add(y, &k1, 0.5 * h), on);
    let k3 = p.derivative(&add(y, &k2, 0.5 * h), on);
    let k4 = p.derivative(&add(y, &k3, h), on);
    std::array::from_fn(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// The step length σ ∈ (0, h) at which the switching function crosses zero, by the Illinois
/// variant of regula falsi on σ ↦ S(rk4(y, σ)), to 1e-15 time units.
fn locate_switch(p: &Problem, y: &State, h: f64, on: bool, s0: f64, s_end: f64) -> f64 {
    let f = |sigma: f64| p.control(&rk4(p, y, sigma, on)).1;
    let (mut a, mut fa, mut b, mut fb) = (0.0, s0, h, s_end);
    let mut side = 0;
    for _ in 0..100 {
        let c = (a * fb - b * fa) / (fb - fa);
        if !(c > a && c < b) || b - a < 1e-15 {
            break;
        }
        let fc = f(c);
        if fc == 0.0 {
            return c;
        }
        if (fc > 0.0) == (fb > 0.0) {
            b = c;
            fb = fc;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        } else {
            a = c;
            fa = fc;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        }
    }
    0.5 * (a + b)
}

/// Result of [`propagate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Propagation {
    /// State and costate where the propagation ended.
    pub final_state: State,
    /// Times of the switches of τ, time units.
    pub switches: Vec<f64>,
    /// Largest minus smallest Hamiltonian over the nodes (0 on an exact extremal).
    pub hamiltonian_span: f64,
}

/// Propagate from the departure with `costate` over `tf` time units in `steps` RK4 steps,
/// switches located inside their steps. `observe` sees every step end and both sides of every
/// switch (the node before a switch has the old τ, the one after the new) and may stop early.
pub fn propagate(
    p: &Problem,
    costate: [f64; 3],
    tf: f64,
    steps: usize,
    mut observe: impl FnMut(&Node) -> ControlFlow<()>,
) -> Propagation {
    let h = tf / steps.max(1) as f64;
    let mut y = p.initial_state(costate);
    let mut t = 0.0;
    let mut on = p.control(&y).1 > 0.0;
    let mut switches = Vec::new();
    let mut h_range = (f64::INFINITY, f64::NEG_INFINITY);
    let mut emit = |t: f64, y: &State, on: bool, h_range: &mut (f64, f64)| {
        let ham = p.hamiltonian(y, on);
        *h_range = (h_range.0.min(ham), h_range.1.max(ham));
        let alpha_rad = p.control(y).0;
        observe(&Node {
            t,
            state: *y,
            alpha_rad,
            on,
        })
    };
    let mut stopped = emit(t, &y, on, &mut h_range).is_break();
    'steps: for _ in 0..steps.max(1) {
        if stopped {
            break;
        }
        let mut remaining = h;
        // A step holds at most a few switches; beyond that (chattering) the rest of the step
        // keeps the current τ.
        for _ in 0..4 {
            let s0 = p.control(&y).1;
            let end = rk4(p, &y, remaining, on);
            let s_end = p.control(&end).1;
            if !consistent(s0, on) || consistent(s_end, on) {
                break;
            }
            let sigma = locate_switch(p, &y, remaining, on, s0, s_end);
            y = rk4(p, &y, sigma, on);
            t += sigma;
            remaining -= sigma;
            if emit(t, &y, on, &mut h_range).is_break() {
                stopped = true;
                continue 'steps;
            }
            on = !on;
            switches.push(t);
            if emit(t, &y, on, &mut h_range).is_break() {
                stopped = true;
                continue 'steps;
            }
        }
        if remaining > 0.0 {
            y = rk4(p, &y, remaining, on);
            t += remaining;
        }
        stopped = emit(t, &y, on, &mut h_range).is_break();
    }
    Propagation {
        final_state: y,
        switches,
        hamiltonian_span: h_range.1 - h_range.0,
    }
}

/// The initial costate on the unit sphere from its two angles (β from λ_r, γ in (λ_u, λ_v)).
pub fn costate_from_angles(beta: f64, gamma: f64) -> [f64; 3] {
    [
        beta.cos(),
        beta.sin() * gamma.cos(),
        beta.sin() * gamma.sin(),
    ]
}

/// Unknowns of the shooting: costate angles β, γ (rad) and the transfer time t_f.
pub type Unknowns = [f64; 3];

/// A converged extremal.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The shooting unknowns (β, γ, t_f).
    pub unknowns: Unknowns,
    /// Euclidean norm of the rendezvous miss, canonical units.
    pub miss_norm: f64,
    /// Levenberg–Marquardt iterations taken.
    pub iterations: usize,
}

impl Solution {
    /// Transfer time, time units.
    pub fn transfer_time(&self) -> f64 {
        self.unknowns[2]
    }
    /// Initial costate (unit length).
    pub fn costate(&self) -> [f64; 3] {
        costate_from_angles(self.unknowns[0], self.unknowns[1])
    }
}

/// Settings of the shooting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShootingSettings {
    /// RK4 steps over the transfer.
    pub steps: usize,
    /// Converged when the miss norm is below this, canonical units.
    pub tolerance: f64,
    /// Levenberg–Marquardt iterations at most.
    pub max_iterations: usize,
}

/// Why the shooting did not converge.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShootingError {
    /// The iteration stalled or ran out of iterations.
    #[error("the shooting did not converge: miss {miss_norm:.3e} after {iterations} iterations")]
    NotConverged {
        /// Best miss norm reached.
        miss_norm: f64,
        /// Iterations taken.
        iterations: usize,
    },
    /// No costate direction of the scan came near the target.
    #[error("no start found: no costate direction reaches the target circle within the scan")]
    NoStart,
}

fn residual(p: &Problem, x: &Unknowns, steps: usize) -> Vector3<f64> {
    if x[2].is_nan() || x[2] <= 0.0 {
        return Vector3::repeat(f64::INFINITY);
    }
    let run = propagate(p, costate_from_angles(x[0], x[1]), x[2], steps, |_| {
        ControlFlow::Continue(())
    });
    Vector3::from(p.miss(&run.final_state))
}

/// Levenberg–Marquardt on the shooting function from `guess`. Slow starts are kept (no stall
/// rule): some starts of the scan converge only after tens of damped iterations.
pub fn shoot(
    p: &Problem,
    guess: Unknowns,
    settings: &ShootingSettings,
) -> Result<Solution, ShootingError> {
    let mut x = Vector3::from(guess);
    let mut f = residual(p, &guess, settings.steps);
    let mut norm = f.norm();
    let mut damping = 1e-3;
    for iteration in 0..settings.max_iterations {
        if norm < settings.tolerance {
            return Ok(Solution {
                unknowns: x.into(),
                miss_norm: norm,
                iterations: iteration,
            });
        }
        let mut jac = Matrix3::zeros();
        for j in 0..3 {
            let dx = 1e-7 * x[j].abs().max(1.0);
            let mut xp = x;
            xp[j] += dx;
            let fp = residual(p, &xp.into(), settings.steps);
            jac.set_column(j, &((fp - f) / dx));
        }
        let jtj = jac.transpose() * jac;
        let jtf = jac.transpose() * f;
        let mut improved = false;
        for _ in 0..12 {
            let mut a = jtj;
            for i in 0..3 {
                a[(i, i)] += damping * jtj[(i, i)].max(1e-12);
            }
            let Some(step) = a.lu().solve(&(-jtf)) else {
                damping *= 10.0;
                continue;
            };
            let candidate = x + step;
            let fc = residual(p, &candidate.into(), settings.steps);
            if fc.norm() < norm {
                x = candidate;
                f = fc;
                norm = fc.norm();
                damping = (damping / 5.0).max(1e-12);
                improved = true;
                break;
            }
            damping *= 4.0;
        }
        if !improved {
            return Err(ShootingError::NotConverged {
                miss_norm: norm,
                iterations: iteration,
            });
        }
    }
    if norm < settings.tolerance {
        return Ok(Solution {
            unknowns: x.into(),
            miss_norm: norm,
            iterations: settings.max_iterations,
        });
    }
    Err(ShootingError::NotConverged {
        miss_norm: norm,
        iterations: settings.max_iterations,
    })
}

/// A start of the shooting from the scan, with the closest approach to the target it made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Start {
    /// The unknowns: the scanned direction and the time of closest approach.
    pub unknowns: Unknowns,
    /// The miss norm at closest approach.
    pub miss_norm: f64,
}

/// Scan initial costate directions on an `n_beta` × `n_gamma` grid of the sphere: propagate
/// each up to `max_tf` time units in `steps` steps and keep the time of its closest approach to
/// the target state. Directions that start with propulsion off (H = 0 on the departure
/// circle: no minimum-time extremal) are skipped; escapes beyond 10 au or inside 0.1 au stop
/// early. Sorted best first.
pub fn scan(p: &Problem, max_tf: f64, steps: usize, n_beta: usize, n_gamma: usize) -> Vec<Start> {
    let mut starts = Vec::new();
    for i in 0..n_beta {
        let beta = (i as f64 + 0.5) * std::f64::consts::PI / n_beta as f64;
        for j in 0..n_gamma {
            let gamma =
                -std::f64::consts::PI + (j as f64 + 0.5) * std::f64::consts::TAU / n_gamma as f64;
            let costate = costate_from_angles(beta, gamma);
            if p.control(&p.initial_state(costate)).1 <= 0.0 {
                continue;
            }
            let mut best = Start {
                unknowns: [beta, gamma, 0.0],
                miss_norm: f64::INFINITY,
            };
            propagate(p, costate, max_tf, steps, |node| {
                let m = p.miss(&node.state);
                let norm = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
                if norm < best.miss_norm && node.t > 0.0 {
                    best.miss_norm = norm;
                    best.unknowns[2] = node.t;
                }
                if node.state[0] > 10.0 || node.state[0] < 0.1 {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            });
            if best.miss_norm.is_finite() {
                starts.push(best);
            }
        }
    }
    starts.sort_by(|a, b| a.miss_norm.total_cmp(&b.miss_norm));
    starts
}

/// Solve from the scan: shoot from the `tries` best starts and keep the shortest converged
/// transfer that starts thrusting (H > 0) and is no longer than `max_tf`.
pub fn solve(
    p: &Problem,
    max_tf: f64,
    settings: &ShootingSettings,
    tries: usize,
) -> Result<Solution, ShootingError> {
    let scan_steps = ((max_tf / 0.03).ceil() as usize).max(200);
    let starts = scan(p, max_tf, scan_steps, 24, 48);
    if starts.is_empty() {
        return Err(ShootingError::NoStart);
    }
    let mut best: Option<Solution> = None;
    let mut last_error = ShootingError::NoStart;
    for start in starts.iter().take(tries) {
        match shoot(p, start.unknowns, settings) {
            // H = S(0) > 0: a normal extremal that starts thrusting (H ≤ 0 is no minimum-time
            // solution: coasting on the departure circle gains nothing).
            Ok(s)
                if s.transfer_time() <= max_tf
                    && p.control(&p.initial_state(s.costate())).1 > 0.0 =>
            {
                if best
                    .as_ref()
                    .is_none_or(|b| s.transfer_time() < b.transfer_time())
                {
                    best = Some(s);
                }
            }
            Ok(_) => {}
            Err(e) => last_error = e,
        }
    }
    best.ok_or(last_error)
}

/// Continuation from `from`, a solution of `stage(0)`, to `stage(1)` through problems
/// `stage(w)`, w ∈ [0, 1], in at least `stages` steps, each shot from the previous solution; a
/// step that does not converge is halved (down to 1/64 of the first) and tried again.
pub fn continuation(
    stage: impl Fn(f64) -> Problem,
    from: &Solution,
    stages: usize,
    settings: &ShootingSettings,
) -> Result<Solution, ShootingError> {
    let first_step = 1.0 / stages.max(1) as f64;
    let (mut current, mut w, mut step) = (from.clone(), 0.0_f64, first_step);
    while w < 1.0 {
        let next = (w + step).min(1.0);
        match shoot(&stage(next), current.unknowns, settings) {
            Ok(s) => {
                current = s;
                w = next;
                step = (step * 1.5).min(first_step);
            }
            Err(e) if step < first_step / 64.0 => return Err(e),
            Err(_) => step *= 0.5,
        }
    }
    Ok(current)
}

/// The problem between `a` (w = 0) and `b` (w = 1): a_c and α_max interpolated linearly.
pub fn blend(a: &Problem, b: &Problem, w: f64) -> Problem {
    Problem {
        acceleration: a.acceleration + w * (b.acceleration - a.acceleration),
        max_sail_angle_rad: a.max_sail_angle_rad
            + w * (b.max_sail_angle_rad - a.max_sail_angle_rad),
        ..*b
    }
}
