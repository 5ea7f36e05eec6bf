//! The E-sail thrust of the whole sail with equal tether voltages (the study's (7.29)–(7.30)):
//! acceleration τ·a_c·(r_ref/r)·½[r̂ + (r̂·n̂)n̂], n̂ the spin-plane normal at sail angle α from
//! the Sun line r̂, τ ∈ {0, 1} the propulsion on/off coefficient, a_c the characteristic
//! acceleration at r_ref = 1 au. The factor ½[r̂ + (r̂·n̂)n̂] is exact for the `simplified`
//! force model (force per length linear in the wind's component normal to a tether) averaged
//! over tether directions in the spin plane; its length is 1 at α = 0.
//!
//! a_c is given directly or follows from the sail's parameters ([`SailParameters`]) through
//! esail-geometry's `simplified` force per volt.

use esail_geometry::constants::AU_M;
use esail_geometry::math::DVec3;
use esail_geometry::sail::SailModel;
use esail_geometry::voltage_force::simplified_force_per_volt;

/// The thrust law of (7.29) with a given characteristic acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThrustModel {
    /// a_c: the acceleration at 1 au with the sail facing the Sun (α = 0), m/s².
    pub characteristic_acceleration_m_s2: f64,
}

impl ThrustModel {
    /// Reference distance of a_c, m (1 au).
    pub const REFERENCE_DISTANCE_M: f64 = AU_M;

    /// Acceleration in the frame of `position_m` (heliocentric, m) with the spin axis
    /// `spin_axis` (any length > 0) and propulsion `on` (τ = 1) or off (τ = 0), m/s².
    /// Zero for a zero position or axis.
    pub fn acceleration_m_s2(&self, position_m: DVec3, spin_axis: DVec3, on: bool) -> DVec3 {
        let r = position_m.length();
        let (Some(r_hat), Some(n_hat)) = (position_m.try_normalize(), spin_axis.try_normalize())
        else {
            return DVec3::ZERO;
        };
        if !on {
            return DVec3::ZERO;
        }
        let scale = self.characteristic_acceleration_m_s2 * Self::REFERENCE_DISTANCE_M / r;
        (r_hat + n_hat * r_hat.dot(n_hat)) * (0.5 * scale)
    }
}

/// The spin axis in the orbital plane at the signed sail angle `alpha_rad` from the Sun line,
/// towards the prograde direction t̂ = k × r̂ for α > 0 (k = ecliptic north, +Z): in the
/// study's angles (physics.md §1) this is sail angle |α| at clock angle +90° (α > 0) or −90°.
pub fn in_plane_spin_axis(position_m: DVec3, alpha_rad: f64) -> DVec3 {
    let r_hat = position_m.normalize_or_zero();
    let t_hat = DVec3::Z.cross(r_hat).normalize_or_zero();
    r_hat * alpha_rad.cos() + t_hat * alpha_rad.sin()
}

/// Radial and transverse components of ½[r̂ + (r̂·n̂)n̂] for the in-plane axis at signed sail
/// angle α: (½(1 + cos²α), ½ sin α cos α).
pub fn direction_components(alpha_rad: f64) -> (f64, f64) {
    let (s, c) = alpha_rad.sin_cos();
    (0.5 * (1.0 + c * c), 0.5 * s * c)
}

/// The sail angle that maximises the thrust's projection on the velocity costate
/// (λ_u radial, λ_v transverse) under |α| ≤ `max_alpha_rad` (< 90°): λ·d(α) =
/// ¼[3λ_u + λ_u cos 2α + λ_v sin 2α] is largest at 2α = atan2(λ_v, λ_u); the constrained
/// maximiser is that angle clipped to the bound (cos(2α − φ) is unimodal on the allowed arc).
pub fn optimal_sail_angle(lambda_u: f64, lambda_v: f64, max_alpha_rad: f64) -> f64 {
    (0.5 * lambda_v.atan2(lambda_u)).clamp(-max_alpha_rad, max_alpha_rad)
}

/// The sail's parameters that fix a_c through the `simplified` force model (3.16–3.17): N main
/// tethers of length L at voltage V facing the wind, each pulled by
/// 0.18·(V − V_w)·√(ε₀ m_p n)·u per metre, over the total mass of the hub, the remote units, the
/// main tethers and (optionally) the auxiliary ring.
#[derive(Debug, Clone, PartialEq)]
pub struct SailParameters {
    /// N, number of main tethers.
    pub main_tethers: usize,
    /// L, main tether length, m.
    pub tether_length_m: f64,
    /// V, tether voltage, V.
    pub voltage_v: f64,
    /// V_w, solar wind potential, V.
    pub wind_potential_v: f64,
    /// Hub mass, kg.
    pub hub_kg: f64,
    /// Mass of each remote unit, kg.
    pub remote_unit_kg: f64,
    /// Main tether linear density, kg/m.
    pub main_tether_density_kg_m: f64,
    /// Auxiliary tether linear density, kg/m; `None`: no auxiliary ring.
    pub aux_tether_density_kg_m: Option<f64>,
    /// Solar wind speed u, m/s.
    pub solar_wind_speed_m_s: f64,
    /// Electron density n₀ at 1 au, m⁻³.
    pub electron_density_m3: f64,
}

impl SailParameters {
    /// Force per metre of one tether normal to the wind at 1 au, N/m (geometry's
    /// `simplified_force_per_volt` times V − V_w, zero below the wind potential).
    pub fn force_per_length_n_m(&self) -> f64 {
        let model = SailModel {
            solar_wind_speed_m_s: self.solar_wind_speed_m_s,
            electron_density_1au_m3: self.electron_density_m3,
            ..SailModel::default()
        };
        simplified_force_per_volt(&model, AU_M) * (self.voltage_v - self.wind_potential_v).max(0.0)
    }

    /// Thrust of the whole sail facing the Sun at 1 au, N: N·L·f.
    pub fn thrust_n(&self) -> f64 {
        self.main_tethers as f64 * self.tether_length_m * self.force_per_length_n_m()
    }

    /// Mass of the auxiliary ring, kg: N chords 2L sin(π/N) between neighbouring remote units.
    pub fn aux_ring_kg(&self) -> f64 {
        let n = self.main_tethers as f64;
        self.aux_tether_density_kg_m.map_or(0.0, |rho| {
            n * 2.0 * self.tether_length_m * (std::f64::consts::PI / n).sin() * rho
        })
    }

    /// Total mass, kg: hub, remote units, main tethers and the auxiliary ring.
    pub fn total_mass_kg(&self) -> f64 {
        let n = self.main_tethers as f64;
        self.hub_kg
            + n * self.remote_unit_kg
            + n * self.tether_length_m * self.main_tether_density_kg_m
            + self.aux_ring_kg()
    }

    /// a_c = thrust / mass, m/s².
    pub fn characteristic_acceleration_m_s2(&self) -> f64 {
        self.thrust_n() / self.total_mass_kg()
    }
}
