//! The fixed-step classical RK4 integrator of every plant model (physics.md "Integrator").
//!
//! [`Rk4`] owns the stage buffers (allocated once) and steps any model through the
//! [`Dynamics`] trait. The state is second order, x'' = a(t, x, x'), on a list of 3-vectors
//! (the NPFEM nodes, or the reduced model's Euler angles), plus a small first-order part
//! ([`Dynamics::Extra`], e.g. the rigid hub's attitude) carried through the same stages.
//!
//! One step from (x₀, v₀, e₀) at t₀ with step h, for stages s = 0..4 at times
//! t₀ + (0, h/2, h/2, h) and weights (1, 2, 2, 1):
//! the model writes the stage accelerations a_s and returns the stage slope of the first-order
//! part; the slopes are summed with their weights, and the next stage's state is formed in the
//! same sweep, x = x₀ + f v_s, v = v₀ + f a_s with f = (h/2, h/2, h). The result is
//! x₀ + h/6 Σ w v_s, v₀ + h/6 Σ w a_s, e₀ + h/6 Σ w ė_s. A non-finite result leaves the state
//! as it was and names the first non-finite node; otherwise [`Dynamics::after_step`] sees the
//! new state (re-centring, normalising a quaternion) before it is kept.
//!
//! ```
//! use esail_plant::integrator::{Dynamics, Rk4, Stage};
//! use esail_plant::math::DVec3;
//! /// x'' = −x: a harmonic oscillator on one 3-vector.
//! struct Spring;
//! impl Dynamics for Spring {
//!     type Extra = ();
//!     fn derivative(&mut self, _: Stage, pos: &mut [DVec3], _: &mut [DVec3], _: (), acc: &mut [DVec3]) {
//!         acc[0] = -pos[0];
//!     }
//!     fn after_step(&mut self, _: &mut [DVec3], _: &mut [DVec3], _: ()) {}
//! }
//! let mut rk4 = Rk4::new(1, 1);
//! let (mut pos, mut vel) = (vec![DVec3::X], vec![DVec3::ZERO]);
//! let h = 1e-3;
//! for i in 0..1000 {
//!     rk4.step(&mut Spring, &mut pos, &mut vel, (), i as f64 * h, h).unwrap();
//! }
//! assert!((pos[0].x - 1f64.cos()).abs() < 1e-12);
//! ```

use crate::math::DVec3;

/// One RK4 stage: its index (0 to 3) and time, s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stage {
    /// 0, 1, 2, 3.
    pub index: usize,
    /// t₀, t₀ + h/2, t₀ + h/2, t₀ + h.
    pub time_s: f64,
}

/// The first-order part of a state, integrated by the same stages as the nodes
/// (`()` for none). Each operation is component by component.
pub trait ExtraState: Copy {
    /// All components zero.
    const ZERO: Self;
    /// self + f · slope.
    fn add_scaled(self, f: f64, slope: Self) -> Self;
    /// Sum of the components (the finiteness check).
    fn element_sum(self) -> f64;
}

impl ExtraState for () {
    const ZERO: Self = ();
    #[inline(always)]
    fn add_scaled(self, _: f64, _: Self) -> Self {}
    #[inline(always)]
    fn element_sum(self) -> f64 {
        0.0
    }
}

/// A model the integrator can step.
pub trait Dynamics {
    /// The first-order part of the state (`()` for none).
    type Extra: ExtraState;

    /// The time derivative at one stage: accelerations of the first n nodes into `acc[..n]`,
    /// the first-order part's slope returned. `pos` and `vel` hold the stage state in their
    /// first n entries; all three slices have the integrator's work length
    /// ([`Rk4::new`]), and the model may use the entries beyond n as its own scratch space
    /// (the rigid hub's attachment points).
    fn derivative(
        &mut self,
        stage: Stage,
        pos: &mut [DVec3],
        vel: &mut [DVec3],
        extra: Self::Extra,
        acc: &mut [DVec3],
    ) -> Self::Extra;

    /// After a finite step: the new node state (length n) and first-order part, before the
    /// integrator hands the node state back (re-centring, normalisation).
    fn after_step(&mut self, pos: &mut [DVec3], vel: &mut [DVec3], extra: Self::Extra);
}

/// A step produced a NaN or an infinity; the state was left as before the step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NonFiniteNode {
    /// First node with a non-finite position or velocity (0 if only the first-order part is
    /// not finite).
    pub node: usize,
}

/// One stage's sweep over the coordinates of the nodes (as f64 slices, so that the compiler
/// fills whole SIMD registers; the operations per coordinate are those on the vectors):
/// the slopes `vel`, `acc` are added to the weighted sums, and the next stage's state formed,
/// `pos = pos0 + f·vel`, `vel = vel0 + f·acc`.
struct Sweep<'a> {
    pos: &'a mut [f64],
    vel: &'a mut [f64],
    sum_vel: &'a mut [f64],
    sum_acc: &'a mut [f64],
    acc: &'a [f64],
    pos0: &'a [f64],
    vel0: &'a [f64],
}

impl Sweep<'_> {
    /// `FIRST`: the sums start at this stage's slopes (weight 1); `NEXT`: form the next
    /// stage's state (not after the last stage).
    #[inline(always)]
    fn run<const FIRST: bool, const NEXT: bool>(self, w: f64, f: f64) {
        let state = self.pos.iter_mut().zip(self.vel.iter_mut());
        let sums = self.sum_vel.iter_mut().zip(self.sum_acc.iter_mut());
        let start = self.pos0.iter().zip(self.vel0);
        for (((pos, vel), (sum_vel, sum_acc)), (acc, (pos0, vel0))) in
            state.zip(sums).zip(self.acc.iter().zip(start))
        {
            let (v, a) = (*vel, *acc);
            if FIRST {
                (*sum_vel, *sum_acc) = (v, a);
            } else {
                *sum_vel += w * v;
                *sum_acc += w * a;
            }
            if NEXT {
                *pos = *pos0 + f * v;
                *vel = *vel0 + f * a;
            }
        }
    }
}

/// The coordinates of vectors as one f64 slice (x₀, y₀, z₀, x₁, ...).
fn flat(v: &[DVec3]) -> &[f64] {
    bytemuck::cast_slice(v)
}

/// [`flat`], mutable.
fn flat_mut(v: &mut [DVec3]) -> &mut [f64] {
    bytemuck::cast_slice_mut(v)
}

/// The RK4 integrator with its work space, allocated once.
#[derive(Debug, Clone)]
pub struct Rk4 {
    /// Stage positions, then the step's result (work length).
    stage_pos: Vec<DVec3>,
    /// Stage velocities, then the step's result (work length).
    stage_vel: Vec<DVec3>,
    /// Stage accelerations (work length).
    acc: Vec<DVec3>,
    /// Weighted sums of the stage velocities and accelerations (n).
    sum_vel: Vec<DVec3>,
    sum_acc: Vec<DVec3>,
}

impl Rk4 {
    /// An integrator for states of `n` nodes whose model needs `work_len` ≥ n entries in the
    /// stage buffers.
    pub fn new(n: usize, work_len: usize) -> Rk4 {
        assert!(work_len >= n, "work length {work_len} < {n} nodes");
        Rk4 {
            stage_pos: vec![DVec3::ZERO; work_len],
            stage_vel: vec![DVec3::ZERO; work_len],
            acc: vec![DVec3::ZERO; work_len],
            sum_vel: vec![DVec3::ZERO; n],
            sum_acc: vec![DVec3::ZERO; n],
        }
    }

    /// Number of nodes of the state.
    pub fn n_nodes(&self) -> usize {
        self.sum_vel.len()
    }

    /// One step of `h` from time `t0` of the state (`pos`, `vel`: n nodes; `extra`), through
    /// `dynamics`. On success `pos` and `vel` hold the new state (the buffers may be swapped
    /// with the integrator's, without allocating), after [`Dynamics::after_step`].
    /// Allocation-free.
    pub fn step<D: Dynamics>(
        &mut self,
        dynamics: &mut D,
        pos: &mut Vec<DVec3>,
        vel: &mut Vec<DVec3>,
        extra: D::Extra,
        t0: f64,
        h: f64,
    ) -> Result<(), NonFiniteNode> {
        let n = self.sum_vel.len();
        assert!(pos.len() == n && vel.len() == n, "state of {n} nodes");
        let stage_time = [t0, t0 + 0.5 * h, t0 + 0.5 * h, t0 + h];
        let stage_factor = [0.5 * h, 0.5 * h, h, 0.0];
        let weight = [1.0, 2.0, 2.0, 1.0];
        self.stage_pos[..n].copy_from_slice(pos);
        self.stage_vel[..n].copy_from_slice(vel);
        let (mut e, mut sum_e) = (extra, D::Extra::ZERO);
        for stage in 0..4 {
            let at = Stage {
                index: stage,
                time_s: stage_time[stage],
            };
            let slope = dynamics.derivative(
                at,
                &mut self.stage_pos,
                &mut self.stage_vel,
                e,
                &mut self.acc,
            );
            let (w, f) = (weight[stage], stage_factor[stage]);
            sum_e = sum_e.add_scaled(w, slope);
            e = extra.add_scaled(f, slope);
            // Accumulate this stage's slopes and form the next stage's state in one sweep.
            let sweep = Sweep {
                pos: flat_mut(&mut self.stage_pos[..n]),
                vel: flat_mut(&mut self.stage_vel[..n]),
                sum_vel: flat_mut(&mut self.sum_vel),
                sum_acc: flat_mut(&mut self.sum_acc),
                acc: flat(&self.acc[..n]),
                pos0: flat(pos),
                vel0: flat(vel),
            };
            match stage {
                0 => sweep.run::<true, true>(w, f),
                3 => sweep.run::<false, false>(w, f),
                _ => sweep.run::<false, true>(w, f),
            }
        }
        let sixth = h / 6.0;
        let (sp, sv) = (
            flat_mut(&mut self.stage_pos[..n]),
            flat_mut(&mut self.stage_vel[..n]),
        );
        let (sum_v, sum_a) = (flat(&self.sum_vel), flat(&self.sum_acc));
        let (p0, v0) = (flat(pos), flat(vel));
        let mut finite = true;
        let state = sp.iter_mut().zip(sv.iter_mut());
        for ((sp, sv), ((sum_v, sum_a), (p0, v0))) in
            state.zip(sum_v.iter().zip(sum_a).zip(p0.iter().zip(v0)))
        {
            *sp = *p0 + sixth * *sum_v;
            *sv = *v0 + sixth * *sum_a;
            finite &= sp.is_finite() & sv.is_finite();
        }
        let extra_next = extra.add_scaled(sixth, sum_e);
        if !(finite && extra_next.element_sum().is_finite()) {
            let node = (0..n)
                .find(|&i| !(self.stage_pos[i].is_finite() && self.stage_vel[i].is_finite()))
                .unwrap_or(0);
            return Err(NonFiniteNode { node });
        }
        if self.stage_pos.len() == n {
            std::mem::swap(pos, &mut self.stage_pos);
            std::mem::swap(vel, &mut self.stage_vel);
        } else {
            pos.copy_from_slice(&self.stage_pos[..n]);
            vel.copy_from_slice(&self.stage_vel[..n]);
        }
        dynamics.after_step(pos, vel, extra_next);
        Ok(())
    }
}
