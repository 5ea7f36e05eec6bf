//! Torque → actuator mappings (physics.md 7.17–7.22).
//!
//! - **Thrust**: τ_z (about n) by equal tangential forces on every remote unit,
//!   f_t = τ_z / Σ‖b_i⊥‖; the transverse part τ⊥ by the minimum-norm normal forces
//!   f_i n solving Σ b_i × f_i n = τ⊥ − (transverse leak of the tangential forces). For an
//!   ideal sail this is F_i = (2/(N L))(τ_x sin θ_i − τ_y cos θ_i) n of the study, and the
//!   torque is reproduced exactly for any measured geometry.
//! - **Voltage**: tether i, straight along ê_i with length L_i, produces with the
//!   `simplified` model the torque c_i (V_i − V_w)(ê_i × r̂), c_i = (L_i²/2)·0.18·√(ε₀ m_p n)·u.
//!   V_i = V_base + ΔV_i with the minimum-norm ΔV solving the transverse torque balance
//!   (a sinusoid over the tethers for an ideal sail). Every such torque is normal to r̂, so
//!   the axial torque is a by-product: −(r̂_x τ_x + r̂_y τ_y)/r̂_z in sp axes (voltage
//!   modulation cannot command τ_z independently).
//!
//! **Saturation** (how the mappings degrade): when some remote-unit force would exceed
//! `ru-force-n`, or some voltage would leave [max(V_min, V_w), V_max], the distribution is
//! scaled down by one factor, so the realised torque keeps the direction of the demand and
//! shrinks by that factor ([`Mapped::scale`] < 1, `saturated`). The prioritised forms
//! ([`torque_to_thrust_prioritised`], [`torque_to_voltage_prioritised`]) take a primary and
//! a secondary demand: the primary is realised in full when it fits and only the secondary
//! is scaled. [`available_torque`] is the largest torque in a given direction within the
//! limits.

use crate::config::{Limits, SailModel};
use crate::geometry::SailGeometry;
use crate::math::{DMat2, DVec2, DVec3};
use esail_bus::{Command, MAX_MAIN_TETHERS, actuators};
use esail_geometry::voltage_force::{simplified_force_per_volt, torque_per_volt};

/// What a mapping did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mapped {
    /// Factor applied to the (secondary) demand to respect the limits (1 = none; 0 when the
    /// primary demand alone reaches a limit).
    pub scale: f64,
    /// Factor applied to the primary demand (1 unless it alone exceeds a limit).
    pub primary_scale: f64,
    /// True when a limit was reached, or the demand cannot be produced at all.
    pub saturated: bool,
}

/// Singular-value floor of the 2×2 torque-balance matrix, relative to its scale: below it
/// the transverse torque is not controllable (e.g. voltages with the sail edge-on).
const SINGULAR: f64 = 1e-9;

/// Remote-unit forces (S axes) realising `torque_s_nm` exactly, no limits, into `forces`.
/// Returns false when the transverse part is not controllable (degenerate geometry).
pub fn thrust_distribution(geom: &SailGeometry, torque_s_nm: DVec3, forces: &mut [DVec3]) -> bool {
    let n = geom.n;
    let levers = geom.levers();
    let tau_z = torque_s_nm.dot(n);
    let radius_sum: f64 = levers.iter().map(|b| (*b - n * b.dot(n)).length()).sum();
    let f_t = if radius_sum > 0.0 {
        tau_z / radius_sum
    } else {
        0.0
    };
    let mut leak = DVec3::ZERO;
    for (i, b) in levers.iter().enumerate() {
        leak += b.cross(geom.tangential(i) * f_t);
    }
    let (e1, e2) = geom.plane_basis();
    let want = torque_s_nm - n * tau_z - (leak - n * leak.dot(n));
    // A normal force f_i n at b_i gives the torque (b_i × n) f_i; a_i in the basis (e1, e2).
    let column = |b: &DVec3| {
        let a = b.cross(n);
        DVec2::new(a.dot(e1), a.dot(e2))
    };
    let mut gram = DMat2::ZERO;
    for b in levers {
        let a = column(b);
        gram += DMat2::from_cols(a * a.x, a * a.y);
    }
    let target = DVec2::new(want.dot(e1), want.dot(e2));
    let (multiplier, singular) = solve_2x2(gram, target);
    for (i, b) in levers.iter().enumerate() {
        forces[i] = n * column(b).dot(multiplier) + geom.tangential(i) * f_t;
    }
    !(singular && target.length() > 0.0)
}

/// Writes remote-unit forces (S axes) realising `torque_s_nm` (S axes), scaled as a whole to
/// the force limit, into `out`; sets the THRUST bit.
pub fn torque_to_thrust(
    geom: &SailGeometry,
    torque_s_nm: DVec3,
    limits: &Limits,
    out: &mut Command,
) -> Mapped {
    torque_to_thrust_prioritised(geom, DVec3::ZERO, torque_s_nm, limits, out)
}

/// Forces realising `primary + s·secondary` with the largest s ∈ [0, 1] within the force
/// limit; if the primary alone exceeds it, the primary scaled to the limit (s = 0).
pub fn torque_to_thrust_prioritised(
    geom: &SailGeometry,
    primary_s_nm: DVec3,
    secondary_s_nm: DVec3,
    limits: &Limits,
    out: &mut Command,
) -> Mapped {
    let count = geom.count;
    let mut fp = [DVec3::ZERO; MAX_MAIN_TETHERS];
    let mut fs = [DVec3::ZERO; MAX_MAIN_TETHERS];
    let ok_p = thrust_distribution(geom, primary_s_nm, &mut fp);
    let ok_s = thrust_distribution(geom, secondary_s_nm, &mut fs);
    let f_max = limits.ru_force_n;
    let peak_p = fp[..count].iter().fold(0.0f64, |m, f| m.max(f.length()));
    let (primary_scale, scale) = if peak_p > f_max {
        (f_max / peak_p, 0.0)
    } else {
        // Largest s with |fp + s fs| ≤ F for every unit: the positive root of
        // |fs|² s² + 2 (fp·fs) s + |fp|² − F² = 0 (the constant term is ≤ 0).
        let mut s: f64 = 1.0;
        for (p, q) in fp[..count].iter().zip(&fs[..count]) {
            let a = q.length_squared();
            if a == 0.0 {
                continue;
            }
            let b = p.dot(*q);
            let c = p.length_squared() - f_max * f_max;
            let root = (-b + (b * b - a * c).max(0.0).sqrt()) / a;
            s = s.min(root.max(0.0));
        }
        (1.0, s)
    };
    for i in 0..MAX_MAIN_TETHERS {
        let f = if i < count {
            fp[i] * primary_scale + fs[i] * scale
        } else {
            DVec3::ZERO
        };
        out.ru_force_n[i] = f.to_array();
    }
    out.actuators |= actuators::THRUST;
    let saturated = primary_scale < 1.0 || scale < 1.0 || !ok_p || !ok_s;
    Mapped {
        scale,
        primary_scale,
        saturated,
    }
}

/// Minimum-norm voltage offsets ΔV_i (V) whose torque has the transverse part of
/// `torque_s_nm`, no limits; with `compensate_baseline` the baseline voltages' own torque
/// (zero for a symmetric sail) is cancelled too. False when not controllable.
pub fn voltage_distribution(
    geom: &SailGeometry,
    torque_s_nm: DVec3,
    model: &SailModel,
    compensate_baseline: bool,
    delta_v: &mut [f64],
) -> bool {
    let levers = geom.levers();
    let k = simplified_force_per_volt(model, geom.sun_distance_m);
    let (e1, e2) = geom.plane_basis();
    let column = |b: &DVec3| {
        let g = torque_per_volt(*b, geom.sun_to_hub, k);
        DVec2::new(g.dot(e1), g.dot(e2))
    };
    let mut gram = DMat2::ZERO;
    let mut base_torque = DVec3::ZERO;
    for b in levers {
        let a = column(b);
        gram += DMat2::from_cols(a * a.x, a * a.y);
        base_torque += torque_per_volt(*b, geom.sun_to_hub, k)
            * (model.baseline_voltage_v - model.wind_potential_v);
    }
    let want = if compensate_baseline {
        torque_s_nm - base_torque
    } else {
        torque_s_nm
    };
    let target = DVec2::new(want.dot(e1), want.dot(e2));
    let (multiplier, singular) = solve_2x2(gram, target);
    for (i, b) in levers.iter().enumerate() {
        delta_v[i] = if singular {
            0.0
        } else {
            column(b).dot(multiplier)
        };
    }
    !(singular && target.length() > 0.0)
}

/// Writes tether voltages realising the transverse part of `torque_s_nm` (S axes), the
/// offsets scaled as a whole to the voltage window, into `out`; sets the VOLTAGE bit.
pub fn torque_to_voltage(
    geom: &SailGeometry,
    torque_s_nm: DVec3,
    model: &SailModel,
    limits: &Limits,
    out: &mut Command,
) -> Mapped {
    torque_to_voltage_prioritised(geom, DVec3::ZERO, torque_s_nm, model, limits, out)
}

/// Voltages realising `primary + s·secondary` (transverse parts) with the largest
/// s ∈ [0, 1] keeping every voltage in [max(V_min, V_w), V_max]; if the primary alone
/// leaves the window, the primary offsets scaled into it (s = 0).
pub fn torque_to_voltage_prioritised(
    geom: &SailGeometry,
    primary_s_nm: DVec3,
    secondary_s_nm: DVec3,
    model: &SailModel,
    limits: &Limits,
    out: &mut Command,
) -> Mapped {
    let count = geom.count;
    let mut dp = [0.0; MAX_MAIN_TETHERS];
    let mut ds = [0.0; MAX_MAIN_TETHERS];
    let ok_p = voltage_distribution(geom, primary_s_nm, model, true, &mut dp);
    let ok_s = voltage_distribution(geom, secondary_s_nm, model, false, &mut ds);
    let v_base = model.baseline_voltage_v;
    let low = limits.voltage_min_v.max(model.wind_potential_v);
    let high = limits.voltage_max_v;
    // Largest factor f with low ≤ v0 + f·dv ≤ high, given v0 inside.
    let room = |v0: f64, dv: f64| {
        if dv > 0.0 {
            (high - v0) / dv
        } else if dv < 0.0 {
            (v0 - low) / -dv
        } else {
            f64::INFINITY
        }
    };
    let primary_fits = dp[..count]
        .iter()
        .all(|d| (low..=high).contains(&(v_base + d)));
    let (primary_scale, scale) = if primary_fits {
        let s = dp[..count]
            .iter()
            .zip(&ds[..count])
            .fold(1.0f64, |s, (p, q)| s.min(room(v_base + p, *q)));
        (1.0, s.max(0.0))
    } else {
        let f = dp[..count]
            .iter()
            .fold(1.0f64, |f, p| f.min(room(v_base, *p)));
        (f.max(0.0), 0.0)
    };
    for (i, v) in out.voltage_v.iter_mut().enumerate() {
        *v = if i < count {
            v_base + dp[i] * primary_scale + ds[i] * scale
        } else {
            v_base
        };
    }
    out.actuators |= actuators::VOLTAGE;
    let saturated = primary_scale < 1.0 || scale < 1.0 || !ok_p || !ok_s;
    Mapped {
        scale,
        primary_scale,
        saturated,
    }
}

/// The largest torque magnitude (N·m) realisable along the unit direction `direction_s`
/// (S axes) within the limits: thrust with unit forces ≤ `ru-force-n`, voltage with every
/// voltage in [max(V_min, V_w), V_max] about the baseline. 0 when not controllable.
pub fn available_torque(
    actuation: crate::config::Actuation,
    geom: &SailGeometry,
    direction_s: DVec3,
    model: &SailModel,
    limits: &Limits,
) -> f64 {
    let count = geom.count;
    match actuation {
        crate::config::Actuation::Thrust => {
            let mut f = [DVec3::ZERO; MAX_MAIN_TETHERS];
            if !thrust_distribution(geom, direction_s, &mut f) {
                return 0.0;
            }
            let peak = f[..count].iter().fold(0.0f64, |m, v| m.max(v.length()));
            if peak > 0.0 {
                limits.ru_force_n / peak
            } else {
                0.0
            }
        }
        crate::config::Actuation::Voltage => {
            let mut dv = [0.0; MAX_MAIN_TETHERS];
            if !voltage_distribution(geom, direction_s, model, false, &mut dv) {
                return 0.0;
            }
            let v_base = model.baseline_voltage_v;
            let low = limits.voltage_min_v.max(model.wind_potential_v);
            let high = limits.voltage_max_v;
            dv[..count].iter().fold(f64::INFINITY, |m, d| {
                let room = if *d > 0.0 {
                    (high - v_base) / d
                } else if *d < 0.0 {
                    (v_base - low) / -d
                } else {
                    f64::INFINITY
                };
                m.min(room)
            })
        }
    }
}

/// Minimum-norm multiplier: solves G m = t for a symmetric positive semi-definite 2×2 G;
/// returns (0, true) when G is (nearly) singular.
fn solve_2x2(gram: DMat2, target: DVec2) -> (DVec2, bool) {
    let det = gram.determinant();
    let size = gram.col(0).x + gram.col(1).y;
    // (NaN fails both comparisons and counts as singular.)
    let controllable = size > 0.0 && det > SINGULAR * size * size;
    if !controllable {
        return (DVec2::ZERO, true);
    }
    (gram.inverse() * target, false)
}

/// Torque the remote-unit forces of `command` produce about the hub, N·m, S axes:
/// τ = Σ b_i × F_i (the inverse of [`torque_to_thrust`], used by tests and the reduced plant).
pub fn thrust_torque(levers_m: &[DVec3], command: &Command) -> DVec3 {
    levers_m
        .iter()
        .zip(&command.ru_force_n)
        .map(|(b, f)| b.cross(DVec3::from_array(*f)))
        .sum()
}

/// Torque the tether voltages of `command` produce with the `simplified` model and straight
/// tethers, N·m, S axes (the inverse of [`torque_to_voltage`]).
pub fn voltage_torque(
    levers_m: &[DVec3],
    command: &Command,
    model: &SailModel,
    sun_pos_m: DVec3,
) -> DVec3 {
    let r = sun_pos_m.length();
    let k = simplified_force_per_volt(model, r);
    levers_m
        .iter()
        .zip(&command.voltage_v)
        .map(|(b, v)| torque_per_volt(*b, sun_pos_m / r, k) * (v - model.wind_potential_v).max(0.0))
        .sum()
}
