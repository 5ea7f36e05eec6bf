//! Property tests of every reader of a bus payload (issue 15 point 5): any bit pattern in a
//! [`Command`], [`Estimate`] or [`PlantState`] — built from random words with the payload's
//! own type ([`Command::from_bytes`]), either wholly random or a real sample with a few words
//! replaced (non-finite floats, out-of-range counts and enums, extremes) — is rejected and
//! counted, or applied within the limits; never a panic, never a non-finite value into the
//! plant (asserted on the plant's state after stepping with what was applied), and a reader
//! fed garbage answers the next good sample as if the garbage had not come.
//!
//! Bounded by a case count per property (seconds in release). Inputs that once failed are
//! replayed first from the committed corpus `tests/proptest-regressions/fuzz_payloads.txt`.

use esail_bus::schedule::{TickSchedule, Watchdog};
use esail_bus::{Command, Estimate, MAX_MAIN_TETHERS, PlantState, actuators};
use esail_controllers::{Actuation, LAW_NAMES, LawConfig, Setpoint, law_by_name};
use esail_estimator::{Estimator, EstimatorConfig};
use esail_plant::ticks::CommandLedger;
use esail_plant::{ActuationLimits, ActuatorInput, Plant, SailConfig, validate_command};
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use std::sync::OnceLock;

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
            "proptest-regressions/fuzz_payloads.txt",
        ))),
        ..ProptestConfig::default()
    }
}

/// Floats a writer could leave in a field: the non-finite ones, the extremes, signed zero,
/// subnormals, and values just outside the usual ranges.
const SPECIAL_F64: &[f64] = &[
    f64::NAN,
    -f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MAX,
    f64::MIN,
    f64::MIN_POSITIVE,
    5e-324,
    0.0,
    -0.0,
    1.0,
    -1.0,
    1e300,
    -1e300,
    1e6,
    -1e6,
    std::f64::consts::PI,
];

/// One 8-byte word of a payload: random bits, a special float, a small count or enum value
/// in either or both u32 halves (the payloads pair their u32 fields), or all ones.
fn word() -> impl Strategy<Value = u64> {
    let count = 0u64..=(MAX_MAIN_TETHERS as u64 + 2);
    prop_oneof![
        2 => any::<u64>(),
        3 => prop::sample::select(SPECIAL_F64).prop_map(f64::to_bits),
        1 => count.clone(),
        1 => count.clone().prop_map(|n| n << 32),
        1 => (count.clone(), count).prop_map(|(a, b)| a | b << 32),
        1 => Just(u64::MAX),
        2 => (-1e7f64..1e7).prop_map(f64::to_bits),
    ]
}

/// A payload of `T` (of `words` 8-byte words) from the words of a real sample, wholly
/// replaced (`random`) or with a few words replaced.
#[derive(Debug, Clone)]
enum Garble {
    /// Every word random.
    Random(Vec<u64>),
    /// (word index modulo the hot words of the type, value).
    Edits(Vec<(usize, u64)>),
}

fn garble(words: usize) -> impl Strategy<Value = Garble> {
    prop_oneof![
        1 => prop::collection::vec(word(), words).prop_map(Garble::Random),
        3 => prop::collection::vec((any::<usize>(), word()), 1..8).prop_map(Garble::Edits),
    ]
}

fn words_of<T>(value: &T) -> Vec<u64> {
    let n = std::mem::size_of::<T>() / 8;
    // SAFETY: payloads are repr(C) plain old data with 8-byte alignment, sizes multiple of 8.
    unsafe { std::slice::from_raw_parts((value as *const T).cast::<u64>(), n) }.to_vec()
}

fn bytes_of(words: &[u64]) -> Vec<u8> {
    words.iter().flat_map(|w| w.to_ne_bytes()).collect()
}

/// `g` applied to `good`; `hot`: the word ranges edits land in (the meaningful part of a
/// payload with large fixed arrays, so that edits reach what readers use).
fn garbled<T>(good: &T, g: &Garble, hot: &[std::ops::Range<usize>]) -> Vec<u8> {
    match g {
        Garble::Random(words) => bytes_of(words),
        Garble::Edits(edits) => {
            let mut words = words_of(good);
            let hot: Vec<usize> = hot.iter().cloned().flatten().collect();
            for &(i, w) in edits {
                words[hot[i % hot.len()]] = w;
            }
            bytes_of(&words)
        }
    }
}

/// Word range of a field (`offset` and `len` in bytes), at most `cap` words.
fn range(offset: usize, len: usize, cap: usize) -> std::ops::Range<usize> {
    offset / 8..(offset + len).div_ceil(8).min(offset / 8 + cap)
}

macro_rules! hot_words {
    ($t:ty, $sample:expr, $cap:expr; $($field:ident),* $(,)?) => {
        vec![$(range(
            std::mem::offset_of!($t, $field),
            std::mem::size_of_val(&$sample.$field),
            $cap,
        )),*]
    };
}

/// The sails the plant runs: small NPFEM (lumped and rigid hub) and the reduced disc.
fn plants() -> &'static [(String, Plant, Box<PlantState>)] {
    static PLANTS: OnceLock<Vec<(String, Plant, Box<PlantState>)>> = OnceLock::new();
    PLANTS.get_or_init(|| {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/sails");
        let small = std::fs::read_to_string(dir.join("small.toml")).unwrap();
        let reduced = std::fs::read_to_string(dir.join("reduced.toml")).unwrap();
        [
            ("small npfem", small.clone()),
            ("small rigid-hub", format!("model = \"rigid-hub\"\n{small}")),
            ("reduced", reduced),
        ]
        .into_iter()
        .map(|(name, text)| {
            let cfg = SailConfig::from_toml_str(&text, dir.join(format!("{name}.toml"))).unwrap();
            let mut plant = Plant::new(&cfg).unwrap();
            let mut state = Box::new(PlantState::zeroed());
            plant.write_state(&mut state);
            (name.to_owned(), plant, state)
        })
        .collect()
    })
}

/// A good command for `plant`: every actuator, values inside the limits.
fn good_command(plant: &Plant) -> Box<Command> {
    let mut c = Box::new(Command::zeroed());
    c.n_main = plant.n_main() as u32;
    c.actuators = actuators::THRUST | actuators::VOLTAGE | actuators::HUB_TORQUE;
    let lim = &plant.config().actuators;
    for i in 0..plant.n_main() {
        c.ru_force_n[i] = [0.3 * lim.max_thrust_n, 0.0, 0.0];
        c.voltage_v[i] = 0.5 * (lim.min_voltage_v + lim.max_voltage_v);
    }
    c.hub_torque_nm = [0.0, 0.0, 0.3 * lim.max_hub_torque_nm];
    c
}

fn command_hot(c: &Command) -> Vec<std::ops::Range<usize>> {
    hot_words!(Command, c, 16; header, source, n_main, ru_force_n, voltage_v, hub_torque_nm)
}

/// The input is finite and inside the actuator limits.
fn within_limits(input: &ActuatorInput, limits: &ActuationLimits) -> Result<(), TestCaseError> {
    let lim = &limits.limits;
    let slack = 1.0 + 1e-12;
    for f in &input.ru_force_n {
        prop_assert!(
            f.is_finite() && f.length() <= lim.max_thrust_n * slack,
            "force {f}"
        );
    }
    for &v in &input.voltage_v {
        prop_assert!(
            v.is_finite() && (lim.min_voltage_v..=lim.max_voltage_v).contains(&v),
            "voltage {v}"
        );
    }
    let t = input.hub_torque_nm;
    prop_assert!(
        t.is_finite() && t.length() <= lim.max_hub_torque_nm * slack,
        "torque {t}"
    );
    Ok(())
}

/// Every float of the meaningful part of a plant state is finite.
fn state_is_finite(s: &PlantState) -> Result<(), TestCaseError> {
    let n = s.n_main as usize;
    let nodes = s.n_nodes as usize;
    let vecs = [
        s.hub_pos_helio_m,
        s.hub_vel_helio_m_s,
        s.hub_torque_applied_nm,
        s.thrust_n,
    ]
    .into_iter()
    .chain(s.ru_pos_rel_hub_m[..n].iter().copied())
    .chain(s.ru_vel_rel_hub_m_s[..n].iter().copied())
    .chain(s.ru_force_applied_n[..n].iter().copied())
    .chain(s.node_pos_rel_hub_m[..nodes].iter().copied())
    .chain(s.node_vel_rel_hub_m_s[..nodes].iter().copied());
    for v in vecs {
        prop_assert!(
            v.iter().all(|c| c.is_finite()),
            "non-finite {v:?} in the plant state"
        );
    }
    let scalars = s.voltage_applied_v[..n]
        .iter()
        .chain(&s.tension_main_root_n[..n])
        .chain([&s.energy_internal_j, &s.solar_wind_speed_m_s]);
    for &x in scalars {
        prop_assert!(x.is_finite(), "non-finite {x} in the plant state");
    }
    Ok(())
}

/// Every float of an estimate is finite.
fn estimate_is_finite(e: &Estimate) -> Result<(), TestCaseError> {
    let vecs = [
        e.spin_axis,
        e.spin_axis_orbital,
        e.euler_rad,
        e.euler_rate_rad_s,
        e.hub_axis,
        e.hub_angular_velocity_hub_rad_s,
    ];
    let scalars = [
        e.spin_rate_rad_s,
        e.sail_angle_rad,
        e.clock_angle_rad,
        e.nutation_rad,
    ];
    let arrays = e
        .coning_rad
        .iter()
        .chain(&e.adjacent_angle_rad)
        .chain(&e.coplanarity_m);
    let finite = vecs
        .iter()
        .flatten()
        .chain(&scalars)
        .chain(arrays)
        .all(|x| x.is_finite())
        && e.ru_pos_rel_hub_m.iter().flatten().all(|x| x.is_finite());
    prop_assert!(finite, "a valid estimate with a non-finite value: {e:?}");
    Ok(())
}

/// The estimator on units 1, 2, 3 (every sail here has at least four).
fn estimator_config() -> EstimatorConfig {
    EstimatorConfig {
        units: [0, 1, 2],
        ..EstimatorConfig::default()
    }
}

fn command_words() -> usize {
    std::mem::size_of::<Command>() / 8
}

proptest! {
    #![proptest_config(config(96))]

    /// Any command into `validate_command`, then the plant stepped with the input in force:
    /// a rejected command leaves the input as it was, an accepted one is inside the limits,
    /// the plant stays finite.
    #[test]
    fn validate_command_applies_only_finite_values_within_the_limits(
        which in 0..3usize,
        g in garble(command_words()),
    ) {
        let (name, plant, _) = &plants()[which];
        let mut plant = plant.clone();
        let good = good_command(&plant);
        let command = Command::from_bytes(&garbled(&*good, &g, &command_hot(&good)));
        let limits = ActuationLimits::from_config(plant.config());
        let mut input = ActuatorInput::safe(plant.config());
        validate_command(&good, &limits, &mut input);
        let before = input.clone();
        let verdict = validate_command(&command, &limits, &mut input);
        if verdict.rejected.is_some() {
            prop_assert_eq!(&input, &before, "{}: a rejected command changed the input", name);
        }
        within_limits(&input, &limits)?;
        for _ in 0..5 {
            let step = plant.step(&input);
            prop_assert!(step.is_ok(), "{}: the plant refused a step of {:?}: {:?}", name, input, step);
        }
        let mut state = Box::new(PlantState::zeroed());
        plant.write_state(&mut state);
        state_is_finite(&state)?;
    }

    /// Commands of any bits through the plant's tick bookkeeping (with a watchdog): each is
    /// counted, a rejected one holds the command in force, the input stays within limits.
    #[test]
    fn the_command_ledger_counts_every_command_and_applies_only_good_ones(
        which in 0..3usize,
        commands in prop::collection::vec((garble(command_words()), any::<bool>()), 1..12),
    ) {
        let (_, plant, _) = &plants()[which];
        let cfg = plant.config();
        let schedule = TickSchedule::new(cfg.integrator.dt_s, 10.0, 1).unwrap();
        let mut ledger = CommandLedger::new(Some(cfg), schedule, 7, Some(Watchdog::new(3)));
        let limits = ActuationLimits::from_config(cfg);
        let good = good_command(plant);
        let hot = command_hot(&good);
        for (tick, (g, own_run)) in commands.iter().enumerate() {
            let tick = tick as u64;
            let mut command = Command::from_bytes(&garbled(&*good, g, &hot));
            if *own_run {
                command.header.run_id = 7;
            }
            let rejected_before = ledger.counters.commands_rejected;
            ledger.activate_due(tick);
            let input_before = ledger.input().unwrap().clone();
            ledger.receive(&command, tick);
            prop_assert_eq!(ledger.counters.commands_received, tick + 1);
            if ledger.counters.commands_rejected > rejected_before {
                ledger.activate_due(tick);
                prop_assert_eq!(ledger.input().unwrap(), &input_before, "a rejected command applied");
            }
            ledger.activate_due(tick);
            within_limits(ledger.input().unwrap(), &limits)?;
            ledger.close_tick(tick);
            let mut state = Box::new(PlantState::zeroed());
            ledger.write_state(&mut state, tick, tick as f64, tick);
        }
        prop_assert!(ledger.counters.commands_rejected <= ledger.counters.commands_received);
    }

    /// Any plant state into the estimator: no panic, a valid estimate is finite, and the
    /// next good states are estimated as if the garbage had not come.
    #[test]
    fn the_estimator_refuses_garbage_states_and_recovers(
        which in 0..3usize,
        g in garble(std::mem::size_of::<PlantState>() / 8),
    ) {
        let (_, plant, good) = &plants()[which];
        let hot = hot_words!(PlantState, good, 24;
            header, n_main, n_nodes, dt_s, hub_pos_helio_m, hub_vel_helio_m_s,
            ru_pos_rel_hub_m, ru_vel_rel_hub_m_s, rigid_hub, hub_axis,
            hub_angular_velocity_hub_rad_s, nutation_rad);
        let garbage = PlantState::from_bytes(&garbled(&**good, &g, &hot));
        let mut later = plant.clone();
        let steps = later.config().integrator.dt_s.recip().round() as usize;
        let mut next = Vec::new();
        for _ in 0..2 {
            for _ in 0..steps {
                later.step(&ActuatorInput::safe(later.config())).unwrap();
            }
            let mut s = Box::new(PlantState::zeroed());
            later.write_state(&mut s);
            next.push(s);
        }
        let mut fuzzed = Estimator::new(estimator_config()).unwrap();
        let mut clean = Estimator::new(estimator_config()).unwrap();
        let mut out = Box::new(Estimate::zeroed());
        fuzzed.update(good, &mut out);
        fuzzed.update(&garbage, &mut out);
        if out.valid == 1 {
            estimate_is_finite(&out)?;
        }
        let mut reference = Box::new(Estimate::zeroed());
        for s in &next {
            fuzzed.update(s, &mut out);
            clean.update(s, &mut reference);
        }
        prop_assert_eq!(out.valid, 1);
        estimate_is_finite(&out)?;
        prop_assert_eq!(
            (out.spin_axis, out.spin_rate_rad_s, out.euler_rate_rad_s),
            (reference.spin_axis, reference.spin_rate_rad_s, reference.euler_rate_rad_s),
            "the estimate after garbage differs from a clean estimator's"
        );
    }

    /// Any estimate into every law: no panic; what it commands goes through
    /// `validate_command` within the limits; the law answers the next good estimate with a
    /// finite command.
    #[test]
    fn every_law_survives_garbage_estimates(
        law in prop::sample::select(&LAW_NAMES[..]),
        g in garble(std::mem::size_of::<Estimate>() / 8),
    ) {
        let (_, plant, state) = &plants()[0];
        let mut estimator = Estimator::new(estimator_config()).unwrap();
        let mut good = Box::new(Estimate::zeroed());
        estimator.update(state, &mut good);
        prop_assert_eq!(good.valid, 1);
        let hot = hot_words!(Estimate, good, 16;
            header, n_main, valid, spin_axis, spin_axis_orbital, spin_rate_rad_s,
            sail_angle_rad, clock_angle_rad, euler_rad, euler_rate_rad_s, coning_rad,
            ru_pos_rel_hub_m, hub_pos_helio_m, hub_vel_helio_m_s, hub_rate_valid, hub_axis,
            hub_angular_velocity_hub_rad_s);
        let garbage = Estimate::from_bytes(&garbled(&*good, &g, &hot));
        // The combined law steers with voltages only (it refuses `actuation = "thrust"`).
        let cfg = LawConfig {
            actuation: if law == "smc-voltage-spin" { Actuation::Voltage } else { Actuation::Thrust },
            ..LawConfig::default()
        };
        let mut control = law_by_name(law, &cfg).unwrap();
        let setpoint = Setpoint::default();
        let mut command = Box::new(Command::zeroed());
        control.compute(&good, &setpoint, &mut command);
        control.compute(&garbage, &setpoint, &mut command);
        let limits = ActuationLimits::from_config(plant.config());
        let mut input = ActuatorInput::safe(plant.config());
        validate_command(&command, &limits, &mut input);
        within_limits(&input, &limits)?;
        control.compute(&good, &setpoint, &mut command);
        let n = command.n_main as usize;
        prop_assert!(n <= MAX_MAIN_TETHERS);
        let finite = command.ru_force_n[..n].iter().flatten()
            .chain(&command.voltage_v[..n])
            .chain(&command.hub_torque_nm)
            .all(|x| x.is_finite());
        prop_assert!(finite, "{}: a non-finite command for a good estimate after garbage", law);
    }
}

// Inputs the properties once broke, kept as named cases.

/// A command voltage of 5e-324 V (inside [0, max]) made u²/V overflow in the PIC force law
/// and the NPFEM plant's first step non-finite (`PlantError::NonFinite`, node 0).
#[test]
fn a_subnormal_voltage_gives_no_force_and_a_finite_plant() {
    for (name, plant, _) in plants() {
        let mut plant = plant.clone();
        let mut command = good_command(&plant);
        command.voltage_v[0] = 5e-324;
        let limits = ActuationLimits::from_config(plant.config());
        let mut input = ActuatorInput::safe(plant.config());
        assert_eq!(
            validate_command(&command, &limits, &mut input).rejected,
            None
        );
        for _ in 0..5 {
            plant.step(&input).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
        let mut state = Box::new(PlantState::zeroed());
        plant.write_state(&mut state);
        assert!(state_is_finite(&state).is_ok(), "{name}");
    }
}

/// A NaN remote-unit velocity gave a "valid" estimate with a NaN spin rate (since main's
/// flagged units, such a unit is left out; overflowing finite values are refused too).
#[test]
fn a_non_finite_or_overflowing_unit_never_makes_a_non_finite_valid_estimate() {
    let (_, _, good) = &plants()[0];
    let mut state = good.clone();
    state.ru_vel_rel_hub_m_s[1][2] = f64::NAN;
    let mut estimator = Estimator::new(estimator_config()).unwrap();
    let mut out = Box::new(Estimate::zeroed());
    estimator.update(&state, &mut out);
    assert!(
        out.valid == 0 || estimate_is_finite(&out).is_ok(),
        "{out:?}"
    );
    state.ru_vel_rel_hub_m_s[1][2] = 1e300;
    state.ru_pos_rel_hub_m[1] = [1e300, 1e300, 1e300];
    estimator.update(&state, &mut out);
    assert!(
        out.valid == 0 || estimate_is_finite(&out).is_ok(),
        "overflow: {out:?}"
    );
    estimator.update(good, &mut out);
    assert_eq!(out.valid, 1);
}
