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
//!   (a sinusoid over the tethers for an ideal sail). The axial torque of a sinusoidal ΔV is
//!   a by-product (voltage modulation cannot command τ_z).
//!
//! **Saturation** (how the mappings degrade): when some remote-unit force would exceed
//! `ru-force-n`, or some voltage would leave [max(V_min, V_w), V_max], the whole
//! distribution is scaled down by one factor, so the realised torque keeps the direction
//! of the demand and shrinks by that factor ([`Mapped::scale`] < 1, `saturated`).

use crate::config::{Limits, SailModel};
use crate::geometry::SailGeometry;
use crate::math::{DMat2, DVec2, DVec3};
use esail_bus::{Command, actuators};

/// Vacuum permittivity, F/m.
pub const EPSILON_0: f64 = 8.85419e-12;
/// Proton mass, kg.
pub const PROTON_MASS_KG: f64 = 1.67262e-27;
/// Astronomical unit, m.
pub const AU_M: f64 = 1.495978707e11;

/// What a mapping did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mapped {
    /// Factor applied to the distribution to respect the limits (1 = none).
    pub scale: f64,
    /// True when a limit was reached (scale < 1, or the demand cannot be produced).
    pub saturated: bool,
}

/// Singular-value floor of the 2×2 torque-balance matrix, relative to its scale: below it
/// the transverse torque is not controllable (e.g. voltages with the sail edge-on).
const SINGULAR: f64 = 1e-9;

/// Writes remote-unit forces (S axes) realising `torque_s_nm` (S axes) into `out`, sets the
/// THRUST bit. Forces on units beyond `geom.count` are zero.
pub fn torque_to_thrust(
    geom: &SailGeometry,
    torque_s_nm: DVec3,
    limits: &Limits,
    out: &mut Command,
) -> Mapped {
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
    // Normal force f_i n at b_i gives b_i × n f_i; in the basis (e1, e2): a_i.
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
    let mut peak: f64 = 0.0;
    for (i, b) in levers.iter().enumerate() {
        let f_n = column(b).dot(multiplier);
        let force = n * f_n + geom.tangential(i) * f_t;
        peak = peak.max(force.length());
        out.ru_force_n[i] = force.to_array();
    }
    for slot in out.ru_force_n[levers.len()..].iter_mut() {
        *slot = [0.0; 3];
    }
    let scale = if peak > limits.ru_force_n {
        limits.ru_force_n / peak
    } else {
        1.0
    };
    if scale < 1.0 {
        for f in out.ru_force_n[..levers.len()].iter_mut() {
            *f = (DVec3::from_array(*f) * scale).to_array();
        }
    }
    out.actuators |= actuators::THRUST;
    Mapped {
        scale,
        saturated: scale < 1.0 || (singular && target.length() > 0.0),
    }
}

/// Force per unit length and volt of the `simplified` model for a wind normal to the
/// tether, N/(m·V): 0.18·√(ε₀ m_p n)·u, n = n₀ (au/r)².
pub fn simplified_force_per_volt(model: &SailModel, sun_distance_m: f64) -> f64 {
    let density = model.electron_density_1au_m3 * (AU_M / sun_distance_m).powi(2);
    0.18 * (EPSILON_0 * PROTON_MASS_KG * density).sqrt() * model.solar_wind_speed_m_s
}

/// Torque of tether i per volt above V_w, N·m/V, S axes: (L_i²/2)·k·(ê_i × r̂).
pub fn torque_per_volt(lever_m: DVec3, sun_to_hub: DVec3, force_per_volt: f64) -> DVec3 {
    let l = lever_m.length();
    if l == 0.0 {
        return DVec3::ZERO;
    }
    (lever_m / l).cross(sun_to_hub) * (0.5 * l * l * force_per_volt)
}

/// Writes tether voltages realising the transverse part of `torque_s_nm` (S axes) into
/// `out`, sets the VOLTAGE bit. Voltages beyond `geom.count` are the baseline.
pub fn torque_to_voltage(
    geom: &SailGeometry,
    torque_s_nm: DVec3,
    model: &SailModel,
    limits: &Limits,
    out: &mut Command,
) -> Mapped {
    let levers = geom.levers();
    let k = simplified_force_per_volt(model, geom.sun_distance_m);
    let (e1, e2) = geom.plane_basis();
    let column = |b: &DVec3| {
        let g = torque_per_volt(*b, geom.sun_to_hub, k);
        DVec2::new(g.dot(e1), g.dot(e2))
    };
    let mut gram = DMat2::ZERO;
    let mut base_torque = DVec3::ZERO;
    let v_base = model.baseline_voltage_v;
    for b in levers {
        let a = column(b);
        gram += DMat2::from_cols(a * a.x, a * a.y);
        base_torque += torque_per_volt(*b, geom.sun_to_hub, k) * (v_base - model.wind_potential_v);
    }
    // The baseline voltages' own torque (zero for a symmetric sail) is compensated too.
    let want = torque_s_nm - base_torque;
    let target = DVec2::new(want.dot(e1), want.dot(e2));
    let (multiplier, singular) = solve_2x2(gram, target);
    let low = limits.voltage_min_v.max(model.wind_potential_v);
    let high = limits.voltage_max_v;
    let mut scale: f64 = 1.0;
    for (i, b) in levers.iter().enumerate() {
        let dv = if singular {
            0.0
        } else {
            column(b).dot(multiplier)
        };
        out.voltage_v[i] = dv;
        if dv > 0.0 && v_base + dv > high {
            scale = scale.min((high - v_base) / dv);
        } else if dv < 0.0 && v_base + dv < low {
            scale = scale.min((v_base - low) / -dv);
        }
    }
    for (i, v) in out.voltage_v.iter_mut().enumerate() {
        *v = if i < levers.len() {
            v_base + *v * scale
        } else {
            v_base
        };
    }
    out.actuators |= actuators::VOLTAGE;
    Mapped {
        scale,
        saturated: scale < 1.0 || (singular && target.length() > 0.0),
    }
}

/// Minimum-norm multiplier: solves G m = t for a symmetric positive semi-definite 2×2 G;
/// returns (0, true) when G is (nearly) singular.
fn solve_2x2(gram: DMat2, target: DVec2) -> (DVec2, bool) {
    let det = gram.determinant();
    let size = gram.col(0).x + gram.col(1).y;
    if !(size > 0.0) || !(det > SINGULAR * size * size) {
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
