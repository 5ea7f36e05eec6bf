//! The bus settings every process relies on, checked on real iceoryx2 services.

use esail_bus::connect::{Bus, ConnectError, Join, Mode, Role, Stream, run_resources};
use esail_bus::{BenchControl, Command, Estimate, LAYOUT_VERSION, PlantState, Status};
use iceoryx2::prelude::{PortFactory, ZeroCopySend};
use std::time::Duration;

fn prefix(test: &str) -> String {
    format!("bus-{test}-{}", std::process::id())
}

#[test]
fn every_type_name_carries_the_layout_version() {
    let suffix = format!(".v{LAYOUT_VERSION}");
    // SAFETY: type_name reads the derive's constant.
    let names = unsafe {
        [
            <PlantState as ZeroCopySend>::type_name(),
            <Estimate as ZeroCopySend>::type_name(),
            <Command as ZeroCopySend>::type_name(),
            <BenchControl as ZeroCopySend>::type_name(),
            <Status as ZeroCopySend>::type_name(),
        ]
    };
    for name in names {
        assert!(name.ends_with(&suffix), "{name} lacks {suffix}");
    }
}

#[test]
fn joiner_learns_the_mode_and_a_second_command_publisher_is_refused() {
    let p = prefix("join");
    {
        let plant = Bus::open(&p, Role::Plant, Join::Create(Mode::Realtime)).unwrap();
        let joined = Bus::open(
            &p,
            Role::Controller,
            Join::Existing {
                timeout: Duration::from_secs(5),
            },
        )
        .unwrap();
        assert_eq!(joined.mode(), Mode::Realtime);
        let _first = joined.publisher::<Command>().unwrap();
        let second = plant.publisher::<Command>();
        assert!(
            matches!(
                second,
                Err(ConnectError::PublisherRefused {
                    stream: Stream::Command,
                    max_publishers: 1,
                    ..
                })
            ),
            "{second:?}"
        );
        // A bench asking for the other mode is told so.
        let other = Bus::open(&p, Role::Bench, Join::Create(Mode::Lockstep));
        assert!(
            matches!(
                other,
                Err(ConnectError::ModeMismatch {
                    requested: Mode::Lockstep,
                    ..
                })
            ),
            "{other:?}"
        );
    }
    assert!(run_resources(&p).is_empty(), "{:?}", run_resources(&p));
}

/// What a process built with another payload layout would use for the state.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("esail.PlantState.v999")]
#[repr(C)]
struct OtherLayoutState {
    seq: u64,
}

#[test]
fn another_payload_layout_is_refused_with_a_clear_error() {
    let p = prefix("layout");
    {
        let bus = Bus::open(&p, Role::Plant, Join::Create(Mode::Lockstep)).unwrap();
        let err = bus
            .open_stream_as::<OtherLayoutState>(Stream::State)
            .unwrap_err();
        assert!(matches!(
            err,
            ConnectError::LayoutMismatch {
                built_layout: LAYOUT_VERSION,
                ..
            }
        ));
        let text = err.to_string();
        assert!(text.contains("payload layout"), "{text}");
        assert!(text.contains(&format!("esail/{p}/state")), "{text}");
    }
    assert!(run_resources(&p).is_empty());
}

#[test]
fn joining_a_missing_run_times_out_with_the_prefix_in_the_error() {
    let p = prefix("missing");
    let err = Bus::open(
        &p,
        Role::Estimator,
        Join::Existing {
            timeout: Duration::from_millis(50),
        },
    )
    .unwrap_err();
    assert!(matches!(err, ConnectError::RunNotFound { .. }), "{err:?}");
    assert!(err.to_string().contains(&p));
    assert!(run_resources(&p).is_empty());
}

#[test]
fn lockstep_state_stream_does_not_overwrite() {
    let p = prefix("lockstep");
    {
        let bus = Bus::open(&p, Role::Plant, Join::Create(Mode::Lockstep)).unwrap();
        assert!(
            !bus.service::<PlantState>()
                .static_config()
                .has_safe_overflow()
        );
        assert!(
            !bus.service::<BenchControl>()
                .static_config()
                .has_safe_overflow()
        );
        let rt = prefix("realtime");
        let bus_rt = Bus::open(&rt, Role::Plant, Join::Create(Mode::Realtime)).unwrap();
        assert!(
            bus_rt
                .service::<PlantState>()
                .static_config()
                .has_safe_overflow()
        );
        assert!(
            !bus_rt
                .service::<BenchControl>()
                .static_config()
                .has_safe_overflow()
        );
        assert!(
            bus_rt
                .service::<BenchControl>()
                .static_config()
                .subscriber_max_buffer_size()
                >= 64
        );
    }
    assert!(run_resources(&p).is_empty());
}
