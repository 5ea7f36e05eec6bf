//! What the bindings contain, read from `esail-bus` itself: the payload layouts (through
//! [`describe!`](crate::describe)), their iceoryx2 type names and streams, the constants,
//! the wire enums and the service names and settings.

use crate::describe;
use crate::reflect::{Described, Layout};
use esail_bus::connect::{Mode, Payload, StreamSettings, stream_settings};
use esail_bus::services::ServiceNames;
use esail_bus::{
    BenchControl, Command, CommandTiming, ControlKind, Estimate, EstimateMethod, Header, Phase,
    PlantCounters, PlantState, ProcessKind, SourceRef, Status,
};
use iceoryx2::prelude::ZeroCopySend;

// One line per struct, field names in declaration order. A field added to esail-bus and not
// here does not compile (see `describe!`).
describe!(Header {
    run_id,
    seq,
    sim_time_s,
    step,
    publish_time_ns
});
describe!(SourceRef {
    state_seq,
    state_publish_time_ns,
    received_time_ns,
    compute_ns
});
describe!(CommandTiming {
    state_seq,
    command_seq,
    state_publish_time_ns,
    estimator_received_ns,
    estimator_compute_ns,
    estimate_publish_time_ns,
    controller_received_ns,
    controller_compute_ns,
    command_publish_time_ns,
    plant_received_ns,
    valid,
    late
});
describe!(PlantCounters {
    steps,
    commands_received,
    commands_rejected,
    values_clamped,
    deadline_misses,
    late_commands,
    watchdog_trips,
    overruns
});
describe!(PlantState {
    header,
    n_main,
    n_nodes,
    dt_s,
    hub_pos_helio_m,
    hub_vel_helio_m_s,
    ru_pos_rel_hub_m,
    ru_vel_rel_hub_m_s,
    node_pos_rel_hub_m,
    node_vel_rel_hub_m_s,
    tension_main_root_n,
    tension_aux_n,
    voltage_applied_v,
    ru_force_applied_n,
    hub_torque_applied_nm,
    rigid_hub,
    reserved_hub,
    hub_axis,
    hub_angular_velocity_hub_rad_s,
    nutation_rad,
    libration_rad,
    centre_of_mass_m,
    centre_of_thrust_m,
    disturbance_torque_nm,
    tether_torque_nm,
    gravity_gradient_torque_nm,
    thrust_n,
    solar_wind_speed_m_s,
    spin_axis_true,
    energy_internal_j,
    angular_momentum_internal_nms,
    slack_elements,
    watchdog_active,
    counters,
    tick_scheduled_time_ns,
    tick_wake_time_ns,
    active_command_state_seq,
    last_command,
    deploying,
    reserved_deploy,
    deploy_main_length_m,
    deploy_aux_length_m,
    deploy_reel_speed_m_s,
    deploy_sail_spin_rate_rad_s,
    deploy_wrap_angle_rad,
    deploy_splits,
    deploy_main_elements
});
describe!(Estimate {
    header,
    source,
    n_main,
    valid,
    spin_axis,
    spin_axis_orbital,
    spin_rate_rad_s,
    sail_angle_rad,
    clock_angle_rad,
    euler_rad,
    euler_rate_rad_s,
    coning_rad,
    adjacent_angle_rad,
    coplanarity_m,
    ru_pos_rel_hub_m,
    hub_pos_helio_m,
    hub_vel_helio_m_s,
    hub_rate_valid,
    reserved_hub,
    hub_axis,
    hub_angular_velocity_hub_rad_s,
    nutation_rad,
    flagged_units,
    method,
    reserved_method
});
describe!(Command {
    header,
    source,
    estimate_seq,
    estimate_publish_time_ns,
    estimator_source,
    n_main,
    actuators,
    ru_force_n,
    voltage_v,
    hub_torque_nm,
    saturated,
    reserved
});
describe!(BenchControl {
    header,
    kind,
    index,
    values
});
describe!(Status {
    header,
    process,
    phase,
    pid,
    error_code,
    handled,
    dropped,
    plant
});

/// A top-level payload: one stream's sample type.
#[derive(Debug, Clone, PartialEq)]
pub struct PayloadInfo {
    /// Its layout.
    pub layout: Layout,
    /// The iceoryx2 type name (`ZeroCopySend::type_name`, from `#[type_name]`).
    pub type_name: &'static str,
    /// Stream suffix (`state`, `estimate`, ...).
    pub stream: String,
    /// Full service name with `{prefix}` for the run prefix.
    pub service_pattern: String,
    /// Settings in lockstep.
    pub lockstep: StreamSettings,
    /// Settings in realtime.
    pub realtime: StreamSettings,
}

fn payload<T: Payload + Described>() -> PayloadInfo {
    let stream = T::STREAM;
    // SAFETY: type_name only reads the derive's constant.
    let type_name = unsafe { <T as ZeroCopySend>::type_name() };
    let names = ServiceNames::new(PREFIX_PLACEHOLDER).expect("the placeholder is a valid prefix");
    let full = match stream {
        esail_bus::connect::Stream::State => &names.state,
        esail_bus::connect::Stream::Estimate => &names.estimate,
        esail_bus::connect::Stream::Command => &names.command,
        esail_bus::connect::Stream::Control => &names.control,
        esail_bus::connect::Stream::Status => &names.status,
    };
    PayloadInfo {
        layout: T::layout(),
        type_name,
        stream: stream.to_string(),
        service_pattern: full.as_str().replace(PREFIX_PLACEHOLDER, "{prefix}"),
        lockstep: stream_settings(stream, Mode::Lockstep),
        realtime: stream_settings(stream, Mode::Realtime),
    }
}

/// A prefix that occurs nowhere else in a service name.
const PREFIX_PLACEHOLDER: &str = "PREFIXPLACEHOLDER";

/// A wire enum (carried as `u32`): its variants and discriminants.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WireEnum {
    /// Rust name.
    pub name: &'static str,
    /// The `u32` field(s) that carry it.
    pub carried_in: &'static str,
    /// (variant name, discriminant), in discriminant order.
    pub variants: Vec<(String, u32)>,
}

/// Every discriminant `TryFrom<u32>` accepts, named by `Debug`: no list kept by hand.
fn wire_enum<E>(name: &'static str, carried_in: &'static str) -> WireEnum
where
    E: TryFrom<u32> + core::fmt::Debug,
{
    let variants = (0..=4096u32)
        .filter_map(|v| E::try_from(v).ok().map(|e| (format!("{e:?}"), v)))
        .collect();
    WireEnum {
        name,
        carried_in,
        variants,
    }
}

/// A named integer constant.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Constant {
    /// Name in SCREAMING_SNAKE_CASE, without the `ESAIL_` prefix.
    pub name: &'static str,
    /// Value.
    pub value: u64,
    /// One-line meaning.
    pub doc: &'static str,
}

/// Everything the bindings hold.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// `esail_bus::LAYOUT_VERSION`.
    pub layout_version: u32,
    /// Integer constants.
    pub constants: Vec<Constant>,
    /// Bits of `Command.actuators`: (name, bit).
    pub actuator_bits: Vec<(&'static str, u32)>,
    /// Wire enums.
    pub enums: Vec<WireEnum>,
    /// `esail_bus::HOP_NAMES`.
    pub hop_names: Vec<&'static str>,
    /// Nested structs, in dependency order (none refers to a later one).
    pub structs: Vec<Layout>,
    /// The five payloads.
    pub payloads: Vec<PayloadInfo>,
    /// The doc comments of the structs and fields.
    pub docs: crate::docs::Docs,
}

impl Model {
    /// Every layout, nested structs first.
    pub fn all_layouts(&self) -> impl Iterator<Item = &Layout> {
        self.structs
            .iter()
            .chain(self.payloads.iter().map(|p| &p.layout))
    }
}

/// The model of the current esail-bus.
pub fn model() -> Model {
    use esail_bus::actuators;
    Model {
        layout_version: esail_bus::LAYOUT_VERSION,
        constants: vec![
            Constant {
                name: "LAYOUT_VERSION",
                value: esail_bus::LAYOUT_VERSION.into(),
                doc: "payload layout version; the suffix .vN of every type name",
            },
            Constant {
                name: "MAX_MAIN_TETHERS",
                value: esail_bus::MAX_MAIN_TETHERS as u64,
                doc: "capacity of every per-tether array (only the first n_main entries are meaningful)",
            },
            Constant {
                name: "MAX_NODES",
                value: esail_bus::MAX_NODES as u64,
                doc: "capacity of the node arrays of PlantState (only the first n_nodes are meaningful)",
            },
            Constant {
                name: "HEARTBEAT_PERIOD_NS",
                value: esail_bus::process::HEARTBEAT_PERIOD_NS,
                doc: "every process publishes a Status at least this often (wall time), ns",
            },
        ],
        actuator_bits: vec![
            ("THRUST", actuators::THRUST),
            ("VOLTAGE", actuators::VOLTAGE),
            ("HUB_TORQUE", actuators::HUB_TORQUE),
        ],
        enums: vec![
            wire_enum::<ControlKind>("ControlKind", "BenchControl.kind"),
            wire_enum::<ProcessKind>("ProcessKind", "Status.process"),
            wire_enum::<Phase>("Phase", "Status.phase"),
            wire_enum::<EstimateMethod>("EstimateMethod", "Estimate.method"),
        ],
        hop_names: esail_bus::HOP_NAMES.to_vec(),
        structs: vec![
            Header::layout(),
            SourceRef::layout(),
            CommandTiming::layout(),
            PlantCounters::layout(),
        ],
        payloads: vec![
            payload::<PlantState>(),
            payload::<Estimate>(),
            payload::<Command>(),
            payload::<BenchControl>(),
            payload::<Status>(),
        ],
        docs: crate::docs::Docs::of_payloads(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_layout_tiles_its_struct() {
        let model = model();
        for layout in model.all_layouts() {
            layout
                .check_coverage()
                .unwrap_or_else(|e| panic!("{}: {}", e.name, e.problem));
        }
    }

    #[test]
    fn coverage_check_catches_a_missing_or_reordered_field() {
        let mut layout = Header::layout();
        layout.fields.remove(2);
        assert!(layout.check_coverage().is_err(), "missing field not caught");
        let mut layout = Header::layout();
        layout.fields.swap(0, 1);
        assert!(
            layout.check_coverage().is_err(),
            "reordered fields not caught"
        );
        let mut layout = Header::layout();
        layout.fields.pop();
        assert!(
            layout.check_coverage().is_err(),
            "missing last field not caught"
        );
    }

    #[test]
    fn type_names_carry_the_layout_version() {
        let model = model();
        for p in &model.payloads {
            let expected = format!("esail.{}.v{}", p.layout.name, model.layout_version);
            assert_eq!(p.type_name, expected);
        }
    }

    #[test]
    fn nested_structs_come_before_their_users() {
        let model = model();
        let mut seen: Vec<&str> = Vec::new();
        for layout in model.all_layouts() {
            for f in &layout.fields {
                let mut ty = &f.ty;
                while let crate::reflect::Ty::Array(elem, _) = ty {
                    ty = elem;
                }
                if let crate::reflect::Ty::Struct(name) = ty {
                    assert!(seen.contains(name), "{} uses {name} before it", layout.name);
                }
            }
            seen.push(layout.name);
        }
    }

    #[test]
    fn enums_are_read_from_the_bus() {
        let model = model();
        let control = &model.enums[0];
        assert_eq!(control.variants[0], ("Nop".to_string(), 0));
        // Every discriminant the bus accepts, and no other, with its name.
        let accepted: Vec<(String, u32)> = (0..256u32)
            .filter_map(|v| {
                esail_bus::ControlKind::try_from(v)
                    .ok()
                    .map(|k| (format!("{k:?}"), v))
            })
            .collect();
        assert_eq!(control.variants, accepted);
        assert_eq!(model.enums[2].variants.len(), 4);
    }
}
