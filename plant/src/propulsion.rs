//! The propulsive force per unit length on a charged tether (physics.md 3.1, study section
//! 3.2), with the plasma scaled to the distance from the Sun.

use crate::config::{ForceModelKind, PropulsionConfig};
use crate::math::{AU_M, ELEMENTARY_CHARGE_C, PROTON_MASS_KG, VACUUM_PERMITTIVITY_F_M};

/// Plasma at one distance from the Sun.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plasma {
    /// Electron (= proton) density n, m⁻³.
    pub density_m3: f64,
    /// Electron temperature T_e, eV.
    pub temperature_ev: f64,
    /// Debye length λ_De = √(ε₀ T_e / (n e)), m.
    pub debye_length_m: f64,
}

/// A force model with its parameters: evaluates f(u⊥, V), the magnitude of the force per
/// unit length, N/m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceModel {
    /// Which model.
    pub kind: ForceModelKind,
    /// Coefficient K of `pic`.
    pub k: f64,
    /// Solar-wind potential V_w of `simplified`, V.
    pub wind_potential_v: f64,
    /// n₀ at 1 au, m⁻³.
    pub density_1au_m3: f64,
    /// T_e0 at 1 au, eV.
    pub temperature_1au_ev: f64,
    /// Tether wire radius r_w, m.
    pub wire_radius_m: f64,
}

/// Per-distance constants of a force model: computed once per force evaluation, so that the
/// per-point cost is one `exp` and one `sqrt` (`pic`) or a product (`simplified`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceCoefficients {
    /// `pic`: K m_p n r₀, kg/m² (times u⊥², over the root, gives N/m).
    /// `simplified`: 0.18 √(ε₀ m_p n) (times (V − V_w) u⊥ gives N/m).
    pub scale: f64,
    /// `pic`: (m_p / e) ln(r₀/r_w), V·s²/m², multiplied by u⊥²/V inside the exponential.
    pub exponent_per_u2_over_v: f64,
}

impl ForceModel {
    /// The model a config selects, for tethers of wire radius `wire_radius_m`.
    pub fn new(cfg: &PropulsionConfig, wire_radius_m: f64) -> ForceModel {
        ForceModel {
            kind: cfg.model,
            k: cfg.pic_k.value(),
            wind_potential_v: cfg.wind_potential_v,
            density_1au_m3: cfg.electron_density_m3,
            temperature_1au_ev: cfg.electron_temperature_ev,
            wire_radius_m,
        }
    }

    /// The plasma at `distance_m` from the Sun: n ∝ r⁻², T_e ∝ r^(−1/3).
    pub fn plasma(&self, distance_m: f64) -> Plasma {
        let x = AU_M / distance_m;
        let density_m3 = self.density_1au_m3 * x * x;
        let temperature_ev = self.temperature_1au_ev * x.cbrt();
        let debye_length_m =
            (VACUUM_PERMITTIVITY_F_M * temperature_ev / (density_m3 * ELEMENTARY_CHARGE_C)).sqrt();
        Plasma {
            density_m3,
            temperature_ev,
            debye_length_m,
        }
    }

    /// Constants of the force law at `distance_m` from the Sun.
    pub fn coefficients(&self, distance_m: f64) -> ForceCoefficients {
        let p = self.plasma(distance_m);
        match self.kind {
            ForceModelKind::Pic => {
                let r0 = 2.0 * p.debye_length_m;
                ForceCoefficients {
                    scale: self.k * PROTON_MASS_KG * p.density_m3 * r0,
                    exponent_per_u2_over_v: PROTON_MASS_KG / ELEMENTARY_CHARGE_C
                        * (r0 / self.wire_radius_m).ln(),
                }
            }
            ForceModelKind::Simplified => ForceCoefficients {
                scale: 0.18 * (VACUUM_PERMITTIVITY_F_M * PROTON_MASS_KG * p.density_m3).sqrt(),
                exponent_per_u2_over_v: 0.0,
            },
            ForceModelKind::None => ForceCoefficients {
                scale: 0.0,
                exponent_per_u2_over_v: 0.0,
            },
        }
    }

    /// Force per unit length f, N/m, for the normal wind speed `u_perp_m_s` and tether
    /// voltage `voltage_v`, with the coefficients of the local distance.
    #[inline]
    pub fn force_per_length(&self, c: &ForceCoefficients, u_perp_m_s: f64, voltage_v: f64) -> f64 {
        match self.kind {
            ForceModelKind::Pic => {
                if voltage_v <= 0.0 || u_perp_m_s <= 0.0 {
                    return 0.0;
                }
                let u2 = u_perp_m_s * u_perp_m_s;
                let arg = c.exponent_per_u2_over_v * u2 / voltage_v;
                c.scale * u2 / arg.exp_m1().sqrt()
            }
            ForceModelKind::Simplified => {
                c.scale * (voltage_v - self.wind_potential_v).max(0.0) * u_perp_m_s
            }
            ForceModelKind::None => 0.0,
        }
    }

    /// Force per unit length at `distance_m` from the Sun (convenience, not for hot loops).
    pub fn force_per_length_at(&self, distance_m: f64, u_perp_m_s: f64, voltage_v: f64) -> f64 {
        let c = self.coefficients(distance_m);
        self.force_per_length(&c, u_perp_m_s, voltage_v)
    }
}

/// Exponent of `scale` with the distance from the Sun: `pic` ∝ √(n T_e) ∝ r^(−7/6),
/// `simplified` ∝ √n ∝ r^(−1).
pub(crate) fn scale_exponent(kind: ForceModelKind) -> f64 {
    match kind {
        ForceModelKind::Pic => -7.0 / 6.0,
        ForceModelKind::Simplified => -1.0,
        ForceModelKind::None => 0.0,
    }
}

/// d(exponent_per_u2_over_v)/d(ln r) of `pic`: (m_p / e)·(5/6), as r₀ ∝ r^(5/6).
pub(crate) const PIC_EXPONENT_PER_LN_R: f64 = PROTON_MASS_KG / ELEMENTARY_CHARGE_C * 5.0 / 6.0;

/// (1 + q)^p, exact to round-off for |q| < 1e-5 by its series.
#[inline]
pub(crate) fn pow1p(q: f64, p: f64) -> f64 {
    if q.abs() < 1e-5 {
        pow1p_series(q, p)
    } else {
        crate::tidal::far_power(q, p)
    }
}

/// ln(1 + q), exact to round-off for |q| < 1e-5 by its series.
#[inline]
pub(crate) fn ln1p(q: f64) -> f64 {
    if q.abs() < 1e-5 {
        ln1p_series(q)
    } else {
        far_ln1p(q)
    }
}

/// (1 + q)^p by its series (exact to round-off for |q| < 1e-5), shared by the branchy and
/// the batched force paths so that both round identically.
#[inline(always)]
pub(crate) fn pow1p_series(q: f64, p: f64) -> f64 {
    1.0 + q * p * (1.0 + q * (p - 1.0) * 0.5)
}

/// ln(1 + q) by its series (exact to round-off for |q| < 1e-5).
#[inline(always)]
pub(crate) fn ln1p_series(q: f64) -> f64 {
    // q/3 as a product (no division): the term is ~1e-7 of the sum, its rounding far below.
    q * (1.0 - q * (0.5 - q * (1.0 / 3.0)))
}

#[cold]
#[inline(never)]
fn far_ln1p(q: f64) -> f64 {
    q.ln_1p()
}
