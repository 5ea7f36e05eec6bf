//! The main tether elements in structure-of-arrays form, computed in SIMD lanes of the
//! plant's path ([`crate::math::lanes`]: one, two (SSE2) or four (AVX2) f64 lanes).
//!
//! [`main_elements`] computes, for the `pic` law under the 2-point rule, every main element's
//! elastic and propulsive nodal forces in passes over all elements, in the common case of
//! every evaluation: all midpoints near the reference (|q| < 1e-5, where the series of
//! [`crate::tidal`] and [`crate::propulsion`] apply), arguments of the exponential in
//! 0.25..700, the element not parallel to the wind and its tether at V > 0. It reports
//! whether any element is outside that case; [`super`] then recomputes those element by
//! element. The expressions are those of the per-element code, in the same order, so both
//! round identically (a unit test in [`super`] holds them together); on the `avx2-fma` path the
//! multiply-adds written as [`Lanes::mul_add`] are fused.

use super::at::{At, for_lanes};
use crate::math::DVec3;
use crate::math::lanes::{LaneKernel, LaneMask, Lanes, dispatch};
use crate::model::ElementRecord;
use crate::propulsion::PIC_EXPONENT_PER_LN_R;
use crate::simd::SimdPath;
use crate::tidal::TidalFrame;
use esail_bus::MAX_MAIN_TETHERS;

/// Three coordinates of one vector per element.
#[derive(Debug, Clone, Default)]
pub(super) struct Lanes3 {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub z: Vec<f64>,
}

impl Lanes3 {
    pub fn new(n: usize) -> Lanes3 {
        Lanes3 {
            x: vec![0.0; n],
            y: vec![0.0; n],
            z: vec![0.0; n],
        }
    }

    #[inline(always)]
    pub fn get(&self, k: usize) -> DVec3 {
        DVec3::new(self.x[k], self.y[k], self.z[k])
    }

    #[inline(always)]
    pub fn set(&mut self, k: usize, v: DVec3) {
        (self.x[k], self.y[k], self.z[k]) = (v.x, v.y, v.z);
    }

    /// The three coordinate slices cut to `n`.
    #[inline(always)]
    pub fn cut(&self, n: usize) -> [&[f64]; 3] {
        [&self.x[..n], &self.y[..n], &self.z[..n]]
    }

    /// The three coordinate slices cut to `n`, mutable.
    #[inline(always)]
    pub fn cut_mut(&mut self, n: usize) -> [&mut [f64]; 3] {
        [&mut self.x[..n], &mut self.y[..n], &mut self.z[..n]]
    }
}

/// State of every main tether element, one lane per element.
#[derive(Debug, Clone, Default)]
pub(super) struct MainLanes {
    /// Undeformed length L0, m.
    pub rest_length_m: Vec<f64>,
    /// 1 / L0, 1/m.
    pub inv_rest_length: Vec<f64>,
    /// E·A, N.
    pub axial_stiffness_n: Vec<f64>,
    /// E·A·τ (Kelvin–Voigt), N·s.
    pub damping_n_s: Vec<f64>,
    /// First node of each element.
    pub node_a: Vec<u32>,
    /// Second node of each element.
    pub node_b: Vec<u32>,
    /// Main tether of each element.
    pub tether: Vec<u32>,
    /// Node count (every node number is below it).
    pub n_nodes: usize,
    /// Midpoint x_m relative to the reference, m (per-element path).
    pub mid: Lanes3,
    /// 1/V of the element's tether (0 for V ≤ 0), 1/V.
    pub inv_voltage: Vec<f64>,
    /// Unit vector Sun → midpoint (per-element path).
    pub dir: Lanes3,
    /// Cosine between the element and the wind (per-element path).
    pub cos: Vec<f64>,
    /// 1 − cos² (per-element path).
    pub sin2: Vec<f64>,
    /// q of the midpoint (per-element path).
    pub q: Vec<f64>,
    /// `pic` exponent per unit u⊥²/V at the midpoint's distance (per-element path).
    pub exponent: Vec<f64>,
    /// The `pic` law's exponential, its argument until taken (per-element path).
    pub exp: Vec<f64>,
    /// Elastic plus propulsive force onto node a, N.
    pub force_a: Lanes3,
    /// Elastic plus propulsive force onto node b, N.
    pub force_b: Lanes3,
    /// Propulsive force of the element, N.
    pub thrust: Lanes3,
}

impl MainLanes {
    /// Lanes of the main elements of a model with `n_nodes` nodes.
    pub fn new(elements: &[ElementRecord], tether_of: &[u32], n_nodes: usize) -> MainLanes {
        let mut lanes = MainLanes {
            n_nodes,
            ..MainLanes::default()
        };
        for (el, &tether) in elements.iter().zip(tether_of) {
            assert!((el.node_a as usize) < n_nodes && (el.node_b as usize) < n_nodes);
            assert!((tether as usize) < MAX_MAIN_TETHERS);
            lanes.node_a.push(el.node_a);
            lanes.node_b.push(el.node_b);
            lanes.tether.push(tether);
            lanes.rest_length_m.push(el.rest_length_m);
            lanes.inv_rest_length.push(el.inv_rest_length);
            lanes.axial_stiffness_n.push(el.axial_stiffness_n);
            lanes.damping_n_s.push(el.damping_n_s);
        }
        let n = lanes.rest_length_m.len();
        for v in [
            &mut lanes.mid,
            &mut lanes.dir,
            &mut lanes.force_a,
            &mut lanes.force_b,
            &mut lanes.thrust,
        ] {
            *v = Lanes3::new(n);
        }
        for v in [
            &mut lanes.inv_voltage,
            &mut lanes.cos,
            &mut lanes.sin2,
            &mut lanes.q,
            &mut lanes.exponent,
            &mut lanes.exp,
        ] {
            *v = vec![0.0; n];
        }
        lanes
    }
}

/// The constants the lanes need of one evaluation.
pub(super) struct LawConstants {
    /// `pic` exponent per unit u⊥²/V at the reference distance.
    pub exponent_per_u2_over_v: f64,
    /// Scale of the force law at the reference distance.
    pub scale: f64,
    /// Exponent of the scale in (1 + q), over 2.
    pub scale_power: f64,
    /// Wind speed squared, m²/s².
    pub u2_wind: f64,
}

/// Where [`main_elements`] writes each element's tension (N), unit vector and length (m).
pub(super) struct ElementOut<'a> {
    pub tension_n: &'a mut [f64],
    pub unit: [&'a mut [f64]; 3],
    pub length_m: &'a mut [f64],
}

impl MainLanes {
    /// The smallest length of the lanes (an array of the lengths rather than an iterator
    /// chain, which the compiler left as a call in every evaluation).
    fn min_len(&self) -> usize {
        let [a, b, c, d, e] = [
            &self.mid,
            &self.dir,
            &self.force_a,
            &self.force_b,
            &self.thrust,
        ];
        let lens = [
            a.x.len(),
            a.y.len(),
            a.z.len(),
            b.x.len(),
            b.y.len(),
            b.z.len(),
            c.x.len(),
            c.y.len(),
            c.z.len(),
            d.x.len(),
            d.y.len(),
            d.z.len(),
            e.x.len(),
            e.y.len(),
            e.z.len(),
            self.rest_length_m.len(),
            self.inv_rest_length.len(),
            self.axial_stiffness_n.len(),
            self.damping_n_s.len(),
            self.inv_voltage.len(),
            self.cos.len(),
            self.sin2.len(),
            self.q.len(),
            self.exponent.len(),
            self.exp.len(),
            self.node_a.len(),
            self.node_b.len(),
            self.tether.len(),
        ];
        lens.into_iter().fold(usize::MAX, usize::min)
    }
}

/// Elastic and `pic` 2-point propulsive nodal forces of the first `n` main elements into
/// `force_a`/`force_b` (the propulsive part's sum into `thrust`), tension and geometry into
/// `out`, from the gathered `span`, `span_rate` (when `DAMPED`), `mid` and `inv_voltage`, in
/// the lanes of `path` (which the CPU supports). Returns false when some element is outside
/// the common case (see the module docs): its elastic part and geometry are right, its other
/// lanes are not.
#[allow(clippy::too_many_arguments)]
pub(super) fn main_elements<const DAMPED: bool>(
    path: SimdPath,
    frame: &TidalFrame,
    law: &LawConstants,
    inv_voltage_of_tether: &[f64; MAX_MAIN_TETHERS],
    pos: &[DVec3],
    vel: &[DVec3],
    lanes: &mut MainLanes,
    out: ElementOut,
    n: usize,
) -> bool {
    let out_lens = [
        out.tension_n.len(),
        out.unit[0].len(),
        out.unit[1].len(),
        out.unit[2].len(),
        out.length_m.len(),
    ];
    assert!(
        n <= lanes.min_len() && out_lens.iter().all(|&len| n <= len),
        "lanes shorter than the element count"
    );
    assert!(pos.len() >= lanes.n_nodes && vel.len() >= lanes.n_nodes);
    let kernel = MainKernel::<DAMPED> {
        frame,
        law,
        inv_voltage_of_tether,
        pos,
        vel,
        lanes,
        out,
        n,
    };
    // SAFETY: the models hold only paths the CPU supports (`SimdPath::checked`).
    unsafe { dispatch(path, kernel) }
}

/// The arguments of [`main_elements`], checked.
struct MainKernel<'a, const DAMPED: bool> {
    frame: &'a TidalFrame,
    law: &'a LawConstants,
    inv_voltage_of_tether: &'a [f64; MAX_MAIN_TETHERS],
    pos: &'a [DVec3],
    vel: &'a [DVec3],
    lanes: &'a mut MainLanes,
    out: ElementOut<'a>,
    n: usize,
}

impl<const DAMPED: bool> LaneKernel for MainKernel<'_, DAMPED> {
    type Output = bool;

    /// Three passes (elastic force and midpoint geometry, the exponentials, the force law)
    /// rather than one: each pass's chain of dependent operations per element is short
    /// enough that the processor overlaps several elements.
    #[inline(always)]
    fn run<L: Lanes>(self) -> bool {
        let MainKernel {
            frame,
            law,
            inv_voltage_of_tether,
            pos,
            vel,
            lanes,
            out,
            n,
        } = self;
        let ElementOut {
            tension_n,
            unit: [ux, uy, uz],
            length_m,
        } = out;
        let r = frame.unit();
        let inv = frame.inv_distance();
        let (u2_wind, scale_power) = (law.u2_wind, law.scale_power);
        let (zero, one) = (L::splat(0.0), L::splat(1.0));
        let mut usual = true;
        // SAFETY (every ld and st below): every slice has at least n lanes (asserted by
        // `main_elements`) and `for_lanes` gives runs inside 0..n.
        for_lanes!(L, n, at => {
            // SAFETY (gather): node numbers are below n_nodes (MainLanes::new), which the
            // positions and velocities reach (asserted by `main_elements`).
            let xa = unsafe { at.gather(&lanes.node_a, pos) };
            let xb = unsafe { at.gather(&lanes.node_b, pos) };
            // Elastic force (Model::elastic_element).
            let [dx, dy, dz] = [xb[0] - xa[0], xb[1] - xa[1], xb[2] - xa[2]];
            let len = dz.mul_add(dz, dx.mul_add(dx, dy * dy)).sqrt();
            let inv_len = one / len;
            let (ex, ey, ez) = (dx * inv_len, dy * inv_len, dz * inv_len);
            let inv_rest = unsafe { at.ld(&lanes.inv_rest_length) };
            let strain = (len - unsafe { at.ld(&lanes.rest_length_m) }) * inv_rest;
            let mut taut = unsafe { at.ld(&lanes.axial_stiffness_n) } * strain;
            if DAMPED {
                let va = unsafe { at.gather(&lanes.node_a, vel) };
                let vb = unsafe { at.gather(&lanes.node_b, vel) };
                let [rx, ry, rz] = [vb[0] - va[0], vb[1] - va[1], vb[2] - va[2]];
                let rate = ez.mul_add(rz, ex.mul_add(rx, ey * ry));
                let damping = unsafe { at.ld(&lanes.damping_n_s) } * rate;
                taut = damping.mul_add(inv_rest, taut).max_zero();
            }
            let t = taut.and(strain.gt(zero));
            let mid = [
                (xa[0] + xb[0]) * 0.5,
                (xa[1] + xb[1]) * 0.5,
                (xa[2] + xb[2]) * 0.5,
            ];
            unsafe {
                at.st(t, tension_n);
                at.st(ex, ux);
                at.st(ey, uy);
                at.st(ez, uz);
                at.st(len, length_m);
                at.st3(mid, &mut lanes.mid);
            }
        });
        // Midpoint geometry (TidalFrame::q and TidalFrame::direction, series) in a pass of
        // its own: its chain of dependent operations follows the elastic one's.
        let [rx, ry, rz] = [L::splat(r.x), L::splat(r.y), L::splat(r.z)];
        let exponent_per_u2_over_v = L::splat(law.exponent_per_u2_over_v);
        for_lanes!(L, n, at => {
            let [x, y, z] = unsafe { at.ld3(&lanes.mid) };
            let (ex, ey, ez) = unsafe { (at.ld(ux), at.ld(uy), at.ld(uz)) };
            let r_dot_x = rz.mul_add(z, rx.mul_add(x, ry * y));
            let x_dot_x = z.mul_add(z, x.mul_add(x, y * y));
            let q = x_dot_x.mul_add(L::splat(inv), r_dot_x * 2.0) * inv;
            let s = q.mul_add(q.mul_add(L::splat(0.375), L::splat(-0.5)), one);
            let w = [
                x.mul_add(L::splat(inv), rx) * s,
                y.mul_add(L::splat(inv), ry) * s,
                z.mul_add(L::splat(inv), rz) * s,
            ];
            let cm = w[2].mul_add(ez, w[0].mul_add(ex, w[1] * ey));
            let sin2 = cm.nmul_add(cm, one);
            let ln1p = q * q.nmul_add(q.nmul_add(L::splat(1.0 / 3.0), L::splat(0.5)), one);
            let exponent =
                ln1p.mul_add(L::splat(PIC_EXPONENT_PER_LN_R * 0.5), exponent_per_u2_over_v);
            // SAFETY: tether numbers are below MAX_MAIN_TETHERS (MainLanes::new), the length
            // of `inv_voltage_of_tether`.
            let iv = at.map(|k| unsafe {
                *inv_voltage_of_tether.get_unchecked(*lanes.tether.get_unchecked(k) as usize)
            });
            let exp_arg = exponent * u2_wind * sin2 * iv;
            let arg = exponent * (sin2 * u2_wind * iv);
            let common = (sin2.gt(L::splat(1e-24)))
                .and(iv.gt(zero))
                .and(arg.gt(L::splat(0.25)))
                .and(q.abs().lt(L::splat(1e-5)))
                .and(exp_arg.abs().lt(L::splat(700.0)));
            usual &= at.all(common);
            unsafe {
                at.st3(w, &mut lanes.dir);
                at.st(cm, &mut lanes.cos);
                at.st(sin2, &mut lanes.sin2);
                at.st(q, &mut lanes.q);
                at.st(exponent, &mut lanes.exponent);
                at.st(exp_arg, &mut lanes.exp);
                at.st(iv, &mut lanes.inv_voltage);
            }
        });
        for_lanes!(L, n, at => {
            unsafe { at.st(exp_lanes(at.ld(&lanes.exp)), &mut lanes.exp) };
        });
        let (tension_n, length_m) = (&*tension_n, &*length_m);
        let third = L::splat(super::THIRD);
        for_lanes!(L, n, at => {
            // Force law and its 2-point quadrature (Model::element_propulsion).
            let (sin2, q, ex_arg) =
                unsafe { (at.ld(&lanes.sin2), at.ld(&lanes.q), at.ld(&lanes.exp)) };
            let (iv, exponent) = unsafe { (at.ld(&lanes.inv_voltage), at.ld(&lanes.exponent)) };
            let u2 = sin2 * u2_wind;
            let p = scale_power;
            let scale_series = (q * (p - 1.0)).mul_add(L::splat(0.5), one);
            let scale = (q * p).mul_add(scale_series, one) * law.scale;
            let u2_over_v = u2 * iv;
            let arg = exponent * u2_over_v;
            let em1 = ex_arg - 1.0;
            let inv_term = one / (sin2 * em1);
            let ratio = ex_arg * 0.5 * sin2 * inv_term;
            let f_over_sin = scale * u2 * inv_term.sqrt();
            let sin2_d_sin2 = ratio.nmul_add(arg, one);
            let d_q = L::splat(scale_power) - ratio * u2_over_v * PIC_EXPONENT_PER_LN_R * 0.5;
            let s = q.mul_add(q.mul_add(L::splat(0.375), L::splat(-0.5)), one);
            let s_inv = q.mul_add(q.nmul_add(L::splat(0.125), L::splat(0.5)), one);
            let (len, cm) = unsafe { (at.ld(length_m), at.ld(&lanes.cos)) };
            let g = len * inv * cm * s.nmul_add(sin2_d_sin2, d_q * s_inv);
            let h = len * 0.5 * f_over_sin;
            let [wx, wy, wz] = unsafe { at.ld3(&lanes.dir) };
            let (ex, ey, ez) = unsafe { (at.ld(ux), at.ld(uy), at.ld(uz)) };
            let (vx, vy, vz) = (cm.nmul_add(ex, wx) * h, cm.nmul_add(ey, wy) * h, cm.nmul_add(ez, wz) * h);
            let (wa, wb) = (g.nmul_add(third, one), g.mul_add(third, one));
            let (pa, pb) = ([vx * wa, vy * wa, vz * wa], [vx * wb, vy * wb, vz * wb]);
            let t = unsafe { at.ld(tension_n) };
            unsafe {
                at.st3(
                    [pa[0] + pb[0], pa[1] + pb[1], pa[2] + pb[2]],
                    &mut lanes.thrust,
                );
                at.st3(
                    [t.mul_add(ex, pa[0]), t.mul_add(ey, pa[1]), t.mul_add(ez, pa[2])],
                    &mut lanes.force_a,
                );
                at.st3(
                    [t.nmul_add(ex, pb[0]), t.nmul_add(ey, pb[1]), t.nmul_add(ez, pb[2])],
                    &mut lanes.force_b,
                );
            }
        });
        usual
    }
}

/// [`crate::math::exp_in_range`] in lanes.
#[inline(always)]
fn exp_lanes<L: Lanes>(x: L) -> L {
    use crate::math::exp_constants::*;
    let shifted = x.mul_add(L::splat(INV_LN2), L::splat(SHIFT));
    let k = shifted - SHIFT;
    let hi = k.nmul_add(L::splat(LN2_HI), x);
    let lo = k * LN2_LO;
    let r = hi - lo;
    let t = r * r;
    let poly = t.mul_add(L::splat(P5), L::splat(P4));
    let poly = t.mul_add(poly, L::splat(P3));
    let poly = t.mul_add(poly, L::splat(P2));
    let poly = t.mul_add(poly, L::splat(P1));
    let c = t.nmul_add(poly, r);
    let y = L::splat(1.0) - ((lo - (r * c) / (L::splat(2.0) - c)) - hi);
    y * shifted.bits_add_shl52(1023u64.wrapping_sub(SHIFT.to_bits()))
}
