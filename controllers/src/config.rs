//! Law configuration: serde + TOML, every default documented (the study's values).

use serde::{Deserialize, Serialize};

/// How a torque demand is realised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Actuation {
    /// Thrusters at the remote units (physics.md 7.17–7.19).
    #[default]
    Thrust,
    /// Tether voltage modulation about the baseline (7.20–7.22).
    Voltage,
}

/// Actuator limits (physics.md 3.2, the study's values).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct Limits {
    /// Largest force magnitude per remote unit, N. Default 0.01.
    pub ru_force_n: f64,
    /// Largest hub torque magnitude, N·m. Default 0.01.
    pub hub_torque_nm: f64,
    /// Lowest tether voltage, V. Default 0.
    pub voltage_min_v: f64,
    /// Highest tether voltage, V. Default 40 000.
    pub voltage_max_v: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            ru_force_n: 0.01,
            hub_torque_nm: 0.01,
            voltage_min_v: 0.0,
            voltage_max_v: 40e3,
        }
    }
}

/// The sail as the laws model it: the reduced-order rigid disc (physics.md §5) and the
/// `simplified` tether force model (3.16–3.17) inverted by the voltage mapping. Defined in
/// `esail_geometry` (shared with the reduced plant); named here for the `[model]` table.
pub use esail_geometry::SailModel;

/// Spin-rate law gains (physics.md §7, 6.2–6.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct SpinRateGains {
    /// Tangential force gain k_t, N per rad/s of spin-rate error. Default 10.
    pub k_t: f64,
    /// Hub torque gain k_c, N·m per rad/s of hub-rate error. Default 10.
    pub k_c: f64,
}

impl Default for SpinRateGains {
    fn default() -> Self {
        SpinRateGains {
            k_t: 10.0,
            k_c: 10.0,
        }
    }
}

/// Sail-angle PD gains (physics.md 7.1–7.4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct PdGains {
    /// Proportional gain k_p, N per rad of pointing error. Default 0.01.
    pub k_p: f64,
    /// Derivative gain k_d, N per rad/s of pointing-error rate. Default 0.015.
    pub k_d: f64,
    /// Nutation damping c, N·m·s/rad: an added torque −c (n × ṅ) (minimum-norm normal
    /// forces). **Choice**: a pointing-only law moves the spin axis at the rate K/h towards
    /// the target and makes the nutation mode grow at that same rate (K = torque per rad of
    /// error, h = I_z Ω); the mode is damped when c > K J / h (≈ 9.4e4 N·m·s for the study's
    /// k_p = 0.01 on the default sail) and decays at c/J − K/h. Default 2e6 (decay time ≈ 900 s
    /// on the default sail); 0 = the study's law as written (unstable on a rigid sail).
    pub nutation_damping_nms: f64,
}

impl Default for PdGains {
    fn default() -> Self {
        PdGains {
            k_p: 0.01,
            k_d: 0.015,
            nutation_damping_nms: 2e6,
        }
    }
}

/// Which Euler rates the sliding-mode law's model drift F(Φ, Φ̇) is evaluated at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum GyroscopicTerm {
    /// The estimated rates Φ̇ (the study's law, 7.5–7.16: F is cancelled exactly).
    #[default]
    Measured,
    /// The reference rates Φ̇_r = Φ̇_d − Λ e of the sliding surface (S = Φ̇ − Φ̇_r), as in
    /// Slotine and Li's sliding control of mechanical systems. The gyroscopic torque h × ω
    /// does no work, so it need not be cancelled with measured rates: with F(Φ, Φ̇_r) the
    /// large term h × Φ̇ (h = I_z Ω ≈ 1.4e7 N·m·s) is computed from the smooth reference,
    /// and the estimated rates reach the torque only through the J-scale terms
    /// (J k₂ S, J Λ ė, some 30× smaller): rate noise and the flexible sail's tilt dynamics
    /// no longer drive the torque (**Choice**, see docs/findings/smc-voltage-on-npfem.md).
    Reference,
}

/// Sliding-mode gains (physics.md 7.5–7.16, Table 7-1), per Euler angle (φ, θ, ψ).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct SmcGains {
    /// Sliding-surface slope Λ, 1/s. Default 3e-4 each.
    pub lambda: [f64; 3],
    /// Switching gain k₁, rad/s². Default 1e-11 each.
    pub k1: [f64; 3],
    /// Proportional reaching gain k₂, 1/s. Default 3e-4 each.
    pub k2: [f64; 3],
    /// Boundary-layer width ε of sat(S/ε) in place of sgn(S), rad/s; 0 = sgn (the study).
    /// Default 0.
    pub boundary_layer: f64,
    /// Fraction of the actuators' transverse torque the sliding surface may ask for in
    /// steady precession. The φ, θ errors seen by the surface are limited so that
    /// ‖Λ e‖ ≤ fraction · τ_available / (I_z Ω): without it a far target asks for a
    /// precession rate no actuator can sustain, the torque saturates and the scaled-down
    /// gyroscopic compensation turns the precession sideways (voltage actuation never
    /// converges). 0 disables the limit (the study's law as written). Default 0.7.
    pub rate_limit_fraction: f64,
    /// Time constant of a first-order low-pass filter on the estimated Euler rates, s;
    /// 0 = the rates as estimated (finite differences). The law's τ contains the gyroscopic
    /// term h × ω, which turns rate noise δω into torque noise h δω (1e-5 rad/s ≈ 140 N·m on
    /// the default sail). Default 0.
    pub rate_filter_s: f64,
    /// Also control ψ (the spin phase); when false τ_z = 0 and only φ, θ are driven.
    /// Default true (the study controls all three angles).
    pub control_psi: bool,
    /// Rates of the model drift F in the torque: `measured` (the study) or `reference`.
    /// Default `measured`.
    pub gyroscopic_term: GyroscopicTerm,
}

impl Default for SmcGains {
    fn default() -> Self {
        SmcGains {
            lambda: [3e-4; 3],
            k1: [1e-11; 3],
            k2: [3e-4; 3],
            boundary_layer: 0.0,
            rate_limit_fraction: 0.7,
            rate_filter_s: 0.0,
            control_psi: true,
            gyroscopic_term: GyroscopicTerm::Measured,
        }
    }
}

/// One segment of an open-loop schedule, active from `start-s` until the next segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct OpenLoopSegment {
    /// Simulated time the segment starts, s. Default 0.
    pub start_s: f64,
    /// Force on every remote unit along the spin axis n, N. Default 0.
    pub normal_force_n: f64,
    /// Force on every remote unit along n × b_i (counter-clockwise), N. Default 0.
    pub tangential_force_n: f64,
    /// Voltage of every main tether, V; absent = voltages not commanded. Default absent.
    pub voltage_v: Option<f64>,
    /// Torque demand in spin-plane axes (sp), N·m, realised by the configured actuation;
    /// absent = none. Default absent.
    pub torque_sp_nm: Option<[f64; 3]>,
    /// Hub torque, N·m, S axes; absent = not commanded. Default absent.
    pub hub_torque_nm: Option<[f64; 3]>,
}

/// Everything a law may need: name, actuation, limits, model and the gains of every law.
/// A TOML file gives only what it changes:
///
/// ```
/// let cfg = esail_controllers::LawConfig::from_toml_str("law = \"smc\"\nactuation = \"voltage\"\n[smc]\nboundary-layer = 1e-6\n", "inline").unwrap();
/// assert_eq!(cfg.smc.lambda, [3e-4; 3]);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct LawConfig {
    /// Law name (see [`crate::LAW_NAMES`]). Default `spin-rate`.
    pub law: String,
    /// Torque realisation for the attitude laws. Default `thrust`.
    pub actuation: Actuation,
    /// Actuator limits.
    pub limits: Limits,
    /// The sail model the laws use.
    pub model: SailModel,
    /// Spin-rate law gains.
    pub spin_rate: SpinRateGains,
    /// Sail-angle PD gains.
    pub pd: PdGains,
    /// Sliding-mode gains.
    pub smc: SmcGains,
    /// Open-loop schedule; empty = command nothing. Default empty.
    pub open_loop: Vec<OpenLoopSegment>,
    /// A designed trajectory (the CSV of `esail-bench traj design`) whose α(t), δ(t), τ(t)
    /// the attitude law follows in place of the setpoint's angles, with the tether voltages
    /// set to 0 on its coast arcs ([`crate::guidance`]). A relative path is relative to the
    /// law-config file's folder (the bench writes it absolute from the scenario's
    /// `trajectory`). The process reads the file; the law gets the parsed table. Default none.
    pub guidance_file: Option<std::path::PathBuf>,
}

impl Default for LawConfig {
    fn default() -> Self {
        LawConfig {
            law: "spin-rate".to_string(),
            actuation: Actuation::Thrust,
            limits: Limits::default(),
            model: SailModel::default(),
            spin_rate: SpinRateGains::default(),
            pd: PdGains::default(),
            smc: SmcGains::default(),
            open_loop: Vec::new(),
            guidance_file: None,
        }
    }
}

/// A law configuration that could not be read or is not usable.
#[derive(Debug, thiserror::Error)]
pub enum LawError {
    /// The TOML text did not parse into a [`LawConfig`]; the message names the key.
    #[error("{origin}: {source}")]
    Parse {
        /// Where the text came from (a file path or "inline").
        origin: String,
        /// The parser's error (names the key and what was expected).
        #[source]
        source: Box<toml::de::Error>,
    },
    /// No law of this name.
    #[error("unknown control law {name:?}; known laws: {known}")]
    UnknownLaw {
        /// The name asked for.
        name: String,
        /// The known names, comma-separated.
        known: &'static str,
    },
    /// A key whose value does not suit the law asked for.
    #[error("law config key {key}: law {law} needs {expected}")]
    Incompatible {
        /// The kebab-case key.
        key: &'static str,
        /// The law's name.
        law: &'static str,
        /// What the law needs.
        expected: &'static str,
    },
    /// A value outside its allowed range.
    #[error("law config key {key}: expected {expected}, got {value}")]
    BadValue {
        /// The kebab-case key.
        key: &'static str,
        /// What is allowed.
        expected: &'static str,
        /// The value given.
        value: f64,
    },
}

impl LawConfig {
    /// Parses a TOML text; `origin` names it in errors (for example the file path).
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, LawError> {
        let cfg: LawConfig = toml::from_str(text).map_err(|e| LawError::Parse {
            origin: origin.to_string(),
            source: Box::new(e),
        })?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Checks the ranges of the values.
    pub fn validate(&self) -> Result<(), LawError> {
        let bad = |key, expected, value| {
            Err(LawError::BadValue {
                key,
                expected,
                value,
            })
        };
        let l = &self.limits;
        let positive: [(&'static str, f64); 8] = [
            ("limits.ru-force-n", l.ru_force_n),
            ("limits.hub-torque-nm", l.hub_torque_nm),
            ("model.tether-length-m", self.model.tether_length_m),
            ("model.remote-unit-mass-kg", self.model.remote_unit_mass_kg),
            ("model.spin-rate-rad-s", self.model.spin_rate_rad_s),
            (
                "model.solar-wind-speed-m-s",
                self.model.solar_wind_speed_m_s,
            ),
            (
                "model.electron-density-1au-m3",
                self.model.electron_density_1au_m3,
            ),
            ("model.mu-sun-m3-s2", self.model.mu_sun_m3_s2),
        ];
        for (key, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return bad(key, "a finite value > 0", value);
            }
        }
        if !(l.voltage_min_v.is_finite() && l.voltage_min_v >= 0.0 && l.voltage_max_v.is_finite())
            || l.voltage_max_v <= l.voltage_min_v
        {
            return bad(
                "limits.voltage-max-v",
                "finite, above voltage-min-v >= 0",
                l.voltage_max_v,
            );
        }
        let vb = self.model.baseline_voltage_v;
        if !(vb >= l.voltage_min_v && vb <= l.voltage_max_v && vb > self.model.wind_potential_v) {
            return bad(
                "model.baseline-voltage-v",
                "within the voltage limits and above wind-potential-v",
                vb,
            );
        }
        if self.model.n_main < 3 || self.model.n_main > esail_bus::MAX_MAIN_TETHERS {
            return bad(
                "model.n-main",
                "3 to 48 main tethers",
                self.model.n_main as f64,
            );
        }
        let gains = [
            ("spin-rate.k-t", self.spin_rate.k_t),
            ("spin-rate.k-c", self.spin_rate.k_c),
            ("pd.k-p", self.pd.k_p),
            ("pd.k-d", self.pd.k_d),
            ("pd.nutation-damping-nms", self.pd.nutation_damping_nms),
            ("smc.boundary-layer", self.smc.boundary_layer),
            ("smc.rate-limit-fraction", self.smc.rate_limit_fraction),
            ("smc.rate-filter-s", self.smc.rate_filter_s),
        ];
        for (key, value) in gains {
            if !(value.is_finite() && value >= 0.0) {
                return bad(key, "a finite value >= 0", value);
            }
        }
        for (key, values) in [
            ("smc.lambda", self.smc.lambda),
            ("smc.k1", self.smc.k1),
            ("smc.k2", self.smc.k2),
        ] {
            if let Some(&v) = values.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return bad(key, "finite values >= 0", v);
            }
        }
        for seg in &self.open_loop {
            let mut values = [seg.start_s, seg.normal_force_n, seg.tangential_force_n].to_vec();
            values.extend(seg.voltage_v);
            values.extend(seg.torque_sp_nm.into_iter().flatten());
            values.extend(seg.hub_torque_nm.into_iter().flatten());
            if let Some(&v) = values.iter().find(|v| !v.is_finite()) {
                return bad("open-loop", "finite values", v);
            }
        }
        if self
            .open_loop
            .windows(2)
            .any(|w| w[1].start_s < w[0].start_s)
        {
            return bad(
                "open-loop.start-s",
                "segments in increasing start time",
                f64::NAN,
            );
        }
        Ok(())
    }
}
