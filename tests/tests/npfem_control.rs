//! Closed loops of the control laws on the NPFEM plant, in process (the same library code the
//! processes run, no IPC): the study's scenario 1 (α 30° → 55°, δ 90°) with the sliding-mode
//! law and remote-unit thrust, and the sail-angle PD law 30° → 10°, tethers uncharged
//! (physics.md §7). Control at 10 Hz, plant at 100 Hz, no actuation delay.
//!
//! The short variants run in CI. The long ones are the validation runs:
//! `cargo test --release -p esail-tests --test npfem_control -- --ignored --nocapture`
//! (several minutes each; they print time to target, overshoot and saturation).

use esail_bus::{Command, Estimate, PlantState};
use esail_controllers::config::GyroscopicTerm;
use esail_controllers::{Actuation, ControlLaw, LawConfig, Setpoint, law_by_name};
use esail_estimator::{Estimator, EstimatorConfig};
use esail_geometry::frames;
use esail_plant::actuation::ActuationLimits;
use esail_plant::reduced::{ReducedPlant, ReducedPlantConfig};
use esail_plant::{ActuatorInput, Plant, SailConfig, validate_command};

const DAY_S: f64 = 86_400.0;
const STEPS_PER_TICK: usize = 10;

/// The default sail at α = 30°, δ = 90°, tethers uncharged (`propulsion.model = "none"`) or
/// charged at the baseline 20 kV with the `simplified` model (voltage actuation).
fn sail(charged: bool) -> SailConfig {
    let propulsion = if charged { "simplified" } else { "none" };
    let text = format!(
        "[initial]\nsail-angle-deg = 30.0\nclock-angle-deg = 90.0\n[propulsion]\nmodel = \"{propulsion}\"\n"
    );
    SailConfig::from_toml_str(&text, "npfem_control.rs").unwrap()
}

/// Plant → estimator → law → plant, one control tick at a time.
struct NpfemLoop {
    plant: Plant,
    input: ActuatorInput,
    limits: ActuationLimits,
    estimator: Estimator,
    law: Box<dyn ControlLaw>,
    state: Box<PlantState>,
    estimate: Box<Estimate>,
    command: Box<Command>,
    ticks: u64,
}

impl NpfemLoop {
    fn new(cfg: &SailConfig, law: Box<dyn ControlLaw>) -> Self {
        NpfemLoop {
            plant: Plant::new(cfg).unwrap(),
            input: ActuatorInput::safe(cfg),
            limits: ActuationLimits::from_config(cfg),
            estimator: Estimator::new(EstimatorConfig::default()).unwrap(),
            law,
            state: Box::new(PlantState::zeroed()),
            estimate: Box::new(Estimate::zeroed()),
            command: Box::new(Command::zeroed()),
            ticks: 0,
        }
    }

    fn tick(&mut self, setpoint: &Setpoint) {
        self.plant.write_state(&mut self.state);
        self.state.header.sim_time_s = self.plant.time_s();
        self.state.header.seq = self.ticks;
        self.estimator.update(&self.state, &mut self.estimate);
        self.estimate.header = self.state.header;
        self.law
            .compute(&self.estimate, setpoint, &mut self.command);
        let verdict = validate_command(&self.command, &self.limits, &mut self.input);
        assert!(verdict.rejected.is_none(), "{verdict:?}");
        for _ in 0..STEPS_PER_TICK {
            self.plant.step(&self.input).unwrap();
        }
        self.ticks += 1;
    }

    /// True sail and clock angles of the plant's spin axis (its angular momentum), deg.
    fn true_sail_clock_deg(&self) -> (f64, f64) {
        let n = glam::DVec3::from_array(self.state.spin_axis_true);
        let c_s_o =
            frames::orbital_frame(glam::DVec3::from_array(self.state.hub_pos_helio_m)).unwrap();
        let (a, d) = frames::sail_clock_from_axis(c_s_o.transpose() * n);
        (a.to_degrees(), d.to_degrees())
    }
}

fn setpoint_deg(sail: f64, clock: f64) -> Setpoint {
    Setpoint {
        sail_angle_rad: sail.to_radians(),
        clock_angle_rad: clock.to_radians(),
        spin_rate_rad_s: 0.004,
    }
}

/// Sail angle of the reduced-order model under the same law after `duration_s` (the
/// study's comparison of the two models).
fn reduced_sail_angle_after(
    cfg: &LawConfig,
    law: &str,
    setpoint: &Setpoint,
    duration_s: f64,
) -> f64 {
    let mut plant = ReducedPlant::new(&ReducedPlantConfig {
        dt_s: 0.1,
        ..Default::default()
    })
    .unwrap();
    let mut est = Estimator::new(EstimatorConfig::default()).unwrap();
    let mut law = law_by_name(law, cfg).unwrap();
    let (mut state, mut estimate, mut cmd) = (
        Box::new(PlantState::zeroed()),
        Box::new(Estimate::zeroed()),
        Box::new(Command::zeroed()),
    );
    while plant.time_s() < duration_s {
        plant.write_state(&mut state);
        state.header.sim_time_s = plant.time_s();
        est.update(&state, &mut estimate);
        estimate.header = state.header;
        law.compute(&estimate, setpoint, &mut cmd);
        assert!(plant.apply(&cmd));
        plant.step().unwrap();
    }
    plant.sail_clock().0.to_degrees()
}

/// Samples of (time s, true α deg, true δ deg) every `every_s`.
fn run(lp: &mut NpfemLoop, sp: &Setpoint, duration_s: f64, every_s: f64) -> Vec<(f64, f64, f64)> {
    let mut samples = Vec::new();
    let mut next = 0.0;
    while lp.plant.time_s() < duration_s - 1e-9 {
        lp.tick(sp);
        if lp.plant.time_s() >= next {
            let (a, d) = lp.true_sail_clock_deg();
            samples.push((lp.plant.time_s(), a, d));
            next += every_s;
        }
    }
    samples
}

#[test]
fn smc_thrust_scenario_1_short_moves_the_sail_angle_up_at_the_reduced_model_rate() {
    let cfg = LawConfig {
        actuation: Actuation::Thrust,
        ..Default::default()
    };
    let sp = setpoint_deg(55.0, 90.0);
    let mut lp = NpfemLoop::new(&sail(false), law_by_name("smc", &cfg).unwrap());
    let duration = 2.0 * 3600.0;
    let samples = run(&mut lp, &sp, duration, 600.0);
    for s in &samples {
        println!("t = {:6.0} s  α = {:.3}°  δ = {:.3}°", s.0, s.1, s.2);
    }
    let (_, alpha_end, delta_end) = *samples.last().unwrap();
    let reduced = reduced_sail_angle_after(&cfg, "smc", &sp, duration);
    println!("NPFEM α = {alpha_end:.3}°, reduced-order model α = {reduced:.3}° after {duration} s");
    assert!(
        samples.windows(2).skip(1).all(|w| w[1].1 > w[0].1),
        "α rises monotonically"
    );
    assert!(alpha_end > 32.0 && alpha_end < 55.5, "{alpha_end}");
    let progress = (alpha_end - 30.0) / (reduced - 30.0);
    assert!(
        (0.7..1.3).contains(&progress),
        "NPFEM progress {progress:.2} of the reduced model's"
    );
    // The flexible sail answers the torque slightly sideways: the clock angle wanders by a
    // few degrees while the θ error builds up (the long run shows it come back).
    assert!(
        (delta_end - 90.0).abs() < 5.0,
        "clock angle held: {delta_end}"
    );
}

#[test]
fn pd_short_moves_the_sail_angle_down_at_the_reduced_model_rate() {
    let cfg = LawConfig::default();
    let sp = setpoint_deg(10.0, 90.0);
    let mut lp = NpfemLoop::new(&sail(false), law_by_name("pd", &cfg).unwrap());
    let duration = 2.0 * 3600.0;
    let samples = run(&mut lp, &sp, duration, 600.0);
    let (_, alpha_end, delta_end) = *samples.last().unwrap();
    let reduced = reduced_sail_angle_after(&cfg, "pd", &sp, duration);
    println!(
        "PD: NPFEM α = {alpha_end:.3}°, δ = {delta_end:.3}°, reduced-order model α = {reduced:.3}° after {duration} s"
    );
    assert!(
        samples.windows(2).skip(1).all(|w| w[1].1 < w[0].1),
        "α falls monotonically"
    );
    let progress = (30.0 - alpha_end) / (30.0 - reduced);
    assert!(
        (0.7..1.3).contains(&progress),
        "NPFEM progress {progress:.2} of the reduced model's"
    );
    assert!(
        (delta_end - 90.0).abs() < 5.0,
        "clock angle held: {delta_end}"
    );
}

/// The figures of a long run.
#[derive(Debug, Default)]
struct LongRun {
    /// First time after which α stays within 1° (0.5°) of the target, days.
    settle_1deg_days: Option<f64>,
    settle_half_deg_days: Option<f64>,
    overshoot_deg: f64,
    final_sail_deg: f64,
    final_clock_deg: f64,
    peak_voltage_v: f64,
    days_at_voltage_limit: f64,
    days_saturated: f64,
    /// Most slack elements at any tick.
    max_slack_elements: u32,
    /// Largest |δ − δ_d| after the first tick, deg.
    max_clock_error_deg: f64,
    /// Estimated spin rate at the end, rad/s.
    final_spin_rate_rad_s: f64,
}

fn long_run(lp: &mut NpfemLoop, sp: &Setpoint, days: f64) -> LongRun {
    let target = sp.sail_angle_rad.to_degrees();
    let direction = (target - 30.0f64).signum();
    let mut r = LongRun::default();
    let (mut s1, mut s05): (Option<f64>, Option<f64>) = (None, None);
    let mut limit_ticks = 0u64;
    let mut next_print = 0.0;
    while lp.plant.time_s() < days * DAY_S {
        lp.tick(sp);
        let (a, d) = lp.true_sail_clock_deg();
        let t_days = lp.plant.time_s() / DAY_S;
        r.overshoot_deg = r.overshoot_deg.max((a - target) * direction);
        let err = (a - target).abs();
        if err <= 1.0 {
            s1.get_or_insert(t_days);
        } else {
            s1 = None;
        }
        if err <= 0.5 {
            s05.get_or_insert(t_days);
        } else {
            s05 = None;
        }
        if lp.command.actuators & esail_bus::actuators::VOLTAGE != 0 {
            let v = &lp.command.voltage_v[..lp.command.n_main as usize];
            r.peak_voltage_v = v.iter().fold(r.peak_voltage_v, |m, x| m.max(*x));
            limit_ticks += v.iter().any(|x| *x >= 40e3 - 1e-6 || *x <= 1e3 + 1e-6) as u64;
        }
        if t_days >= next_print {
            println!(
                "t = {t_days:.2} d  α = {a:.3}°  δ = {d:.3}°  saturated ticks {}",
                lp.law.saturated_ticks()
            );
            next_print += 0.1;
        }
        r.final_sail_deg = a;
        r.final_clock_deg = d;
        r.max_slack_elements = r.max_slack_elements.max(lp.state.slack_elements);
        let clock_error = (d - sp.clock_angle_rad.to_degrees()).abs();
        r.max_clock_error_deg = r.max_clock_error_deg.max(clock_error);
        r.final_spin_rate_rad_s = lp.estimate.spin_rate_rad_s;
    }
    let tick_days = STEPS_PER_TICK as f64 * lp.plant.dt_s() / DAY_S;
    r.settle_1deg_days = s1;
    r.settle_half_deg_days = s05;
    r.days_at_voltage_limit = limit_ticks as f64 * tick_days;
    r.days_saturated = lp.law.saturated_ticks() as f64 * tick_days;
    println!("{r:?}");
    r
}

/// Validation: scenario 1, SMC, remote-unit thrust, uncharged tethers, 3 days.
#[test]
#[ignore = "validation run: 3 simulated days (several minutes)"]
fn smc_thrust_scenario_1_converges_within_3_days() {
    let cfg = LawConfig {
        actuation: Actuation::Thrust,
        ..Default::default()
    };
    let mut lp = NpfemLoop::new(&sail(false), law_by_name("smc", &cfg).unwrap());
    let r = long_run(&mut lp, &setpoint_deg(55.0, 90.0), 3.0);
    assert!(
        r.settle_1deg_days.is_some(),
        "within 1° of 55° by 3 days: {r:?}"
    );
}

/// The sliding-mode law as it runs with voltage modulation on the flexible sail
/// (configs/scenarios/study-7.2-smc-1-voltage.toml): model drift at the reference rates,
/// ψ not controlled (voltages cannot produce an axial torque of their own), Euler rates
/// through a 50 s low-pass filter and k₂ = 6e-4 (damping of the remote-unit plane's whirl
/// at 2Ω, docs/findings/smc-voltage-on-npfem.md).
fn smc_voltage_config() -> LawConfig {
    let mut cfg = LawConfig {
        actuation: Actuation::Voltage,
        ..Default::default()
    };
    cfg.smc.gyroscopic_term = GyroscopicTerm::Reference;
    cfg.smc.control_psi = false;
    cfg.smc.rate_filter_s = 50.0;
    cfg.smc.k2 = [6e-4; 3];
    cfg
}

/// Short: the study's law as written (gyroscopic term at the measured rates) drives the
/// torque sideways on the flexible sail, while the reference-rate form keeps it on course.
#[test]
fn smc_voltage_short_follows_the_target_only_with_the_reference_gyroscopic_term() {
    let sp = setpoint_deg(55.0, 90.0);
    let duration = 2.0 * 3600.0;
    let mut lp = NpfemLoop::new(
        &sail(true),
        law_by_name("smc", &smc_voltage_config()).unwrap(),
    );
    let samples = run(&mut lp, &sp, duration, 1800.0);
    let (_, alpha_end, delta_end) = *samples.last().unwrap();
    let reduced = reduced_sail_angle_after(&smc_voltage_config(), "smc", &sp, duration);
    println!(
        "reference: NPFEM α = {alpha_end:.3}°, δ = {delta_end:.3}°, reduced α = {reduced:.3}°"
    );
    assert!(
        samples.windows(2).skip(1).all(|w| w[1].1 > w[0].1),
        "α rises monotonically"
    );
    let progress = (alpha_end - 30.0) / (reduced - 30.0);
    assert!(
        (0.85..1.15).contains(&progress),
        "progress {progress:.2} of the reduced model's"
    );
    assert!(
        (delta_end - 90.0).abs() < 0.2,
        "clock angle held: {delta_end}"
    );
    assert_eq!(lp.law.saturated_ticks(), 0);

    let study = LawConfig {
        actuation: Actuation::Voltage,
        ..Default::default()
    };
    let mut lp = NpfemLoop::new(&sail(true), law_by_name("smc", &study).unwrap());
    let samples = run(&mut lp, &sp, duration, 1800.0);
    let (_, alpha_study, delta_study) = *samples.last().unwrap();
    println!("study law: NPFEM α = {alpha_study:.3}°, δ = {delta_study:.3}°");
    // The measured-rate form sustains whatever precession the estimate shows (h × Φ̇): the
    // clock angle runs off (0.78° in 2 h, 3° in 4 h) and α lags.
    assert!((delta_study - 90.0).abs() > 0.5, "{delta_study}");
    assert!(alpha_study < alpha_end, "{alpha_study} vs {alpha_end}");
}

/// Validation: scenario 1, SMC, voltage modulation (`simplified` model, 20 kV baseline), 3 days,
/// with [`smc_voltage_config`]. The study's law as written does not converge on this plant
/// (docs/findings/smc-voltage-on-npfem.md).
#[test]
#[ignore = "validation run: 3 simulated days (several minutes)"]
fn smc_voltage_scenario_1_converges_within_3_days() {
    let mut lp = NpfemLoop::new(
        &sail(true),
        law_by_name("smc", &smc_voltage_config()).unwrap(),
    );
    let r = long_run(&mut lp, &setpoint_deg(55.0, 90.0), 3.0);
    assert!(
        r.settle_1deg_days.is_some_and(|t| t < 3.0),
        "within 1° of 55° by 3 days: {r:?}"
    );
    assert!(r.settle_half_deg_days.is_some(), "{r:?}");
    assert!(r.overshoot_deg < 1.0, "{r:?}");
    assert!(r.max_clock_error_deg < 1.0, "{r:?}");
    assert!(r.peak_voltage_v <= 40e3, "{r:?}");
    assert_eq!(r.max_slack_elements, 0, "{r:?}");
    // Every solar-wind torque is normal to the Sun line, so h·r̂ = I_z Ω cos α changes only
    // as the Sun line turns (ω_orb): the spin rises roughly as cos 30° / cos 55° (×1.51).
    let rise = r.final_spin_rate_rad_s / 0.004;
    assert!(
        (1.3..1.7).contains(&rise),
        "spin rate rose ×{rise:.3}: {r:?}"
    );
}

/// Validation: PD (k_p, k_d) = (0.01, 0.015), 30° → 10°, uncharged tethers, 2 days.
#[test]
#[ignore = "validation run: 2 simulated days (several minutes)"]
fn pd_takes_the_sail_from_30_to_10_degrees() {
    let cfg = LawConfig::default();
    let mut lp = NpfemLoop::new(&sail(false), law_by_name("pd", &cfg).unwrap());
    let r = long_run(&mut lp, &setpoint_deg(10.0, 90.0), 2.0);
    assert!(
        r.settle_1deg_days.is_some(),
        "within 1° of 10° by 2 days: {r:?}"
    );
}
