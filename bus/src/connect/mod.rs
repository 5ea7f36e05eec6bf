//! Joining the bus of a run: the iceoryx2 node, the five publish-subscribe services and
//! their five event services (same names), opened with the same settings by every process.
//!
//! ```no_run
//! use esail_bus::connect::{Bus, Join, Mode, Role, Stream};
//! use esail_bus::{Command, PlantState};
//! // The plant (or the bench) creates the run in a timing mode...
//! let bus = Bus::open("run42", Role::Plant, Join::Create(Mode::Lockstep))?;
//! let states = bus.publisher::<PlantState>()?;
//! let state_ready = bus.notifier(Stream::State)?;
//! let commands = bus.subscriber::<Command>()?;
//! let command_ready = bus.listener(Stream::Command)?;
//! // ...the estimator and controller join it and learn the mode from it.
//! let joined = Bus::open("run42", Role::Estimator, Join::existing())?;
//! assert_eq!(joined.mode(), Mode::Lockstep);
//! # Ok::<(), esail_bus::connect::ConnectError>(())
//! ```
//!
//! Settings ([`stream_settings`]): in lockstep the state, estimate and command services never
//! overwrite (a full subscriber queue makes the publisher wait, so no subscriber, the bench's
//! recorder included, loses a sample); in realtime they overwrite the oldest sample and
//! subscribers count gaps in `header.seq`. Control messages are never overwritten; status
//! heartbeats are.
//!
//! Every service admits only the ports its contract names ([`StreamSettings::publishers`],
//! [`StreamSettings::subscribers`]; the event service of a stream has as many notifiers as
//! the stream has publishers and as many listeners as it has subscribers) and the
//! [`RUN_NODES`] processes of one run: a second controller, or any process beyond the plant,
//! the estimator, the controller and the bench, is refused with an error naming the service.
//!
//! Every node is named `esail-<role>.<prefix>`, and dead nodes (of any run) are cleaned when a
//! bus is opened; [`run_resources`] lists what a run still holds (tests assert it is empty).

mod error;
mod resources;

pub use error::ConnectError;
pub use resources::{RunResources, cleanup_dead_nodes, run_resources};

use crate::services::ServiceNames;
use crate::{BenchControl, Command, Estimate, PlantState, Status};
use core::fmt::Debug;
use core::time::Duration;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::{event, publish_subscribe};

/// The iceoryx2 service kind every esail process uses (inter-process, single-threaded ports).
pub type Ipc = ipc::Service;
/// A publish-subscribe service of payload `T`.
pub type PubSubService<T> = publish_subscribe::PortFactory<Ipc, T, ()>;

/// Timing mode of a run (see bench.md "Timing modes").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Deterministic: the plant waits for each command; no sample is ever overwritten.
    Lockstep,
    /// Paced to the monotonic clock; queues overwrite their oldest sample.
    Realtime,
}

impl core::fmt::Display for Mode {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Mode::Lockstep => "lockstep",
            Mode::Realtime => "realtime",
        })
    }
}

/// A mode name that is neither `lockstep` nor `realtime`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown timing mode {given:?}: expected lockstep or realtime")]
pub struct UnknownMode {
    /// The text given.
    pub given: String,
}

impl core::str::FromStr for Mode {
    type Err = UnknownMode;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "lockstep" => Ok(Mode::Lockstep),
            "realtime" => Ok(Mode::Realtime),
            _ => Err(UnknownMode {
                given: s.to_string(),
            }),
        }
    }
}

/// The five streams of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stream {
    /// [`PlantState`].
    State,
    /// [`Estimate`].
    Estimate,
    /// [`Command`].
    Command,
    /// [`BenchControl`].
    Control,
    /// [`Status`].
    Status,
}

impl core::fmt::Display for Stream {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Stream::State => crate::services::STATE,
            Stream::Estimate => crate::services::ESTIMATE,
            Stream::Command => crate::services::COMMAND,
            Stream::Control => crate::services::CONTROL,
            Stream::Status => crate::services::STATUS,
        })
    }
}

/// Who opens the bus; names the node `esail-<role>.<prefix>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// esail-plant.
    Plant,
    /// esail-estimator.
    Estimator,
    /// esail-controller.
    Controller,
    /// esail-bench.
    Bench,
    /// A test, benchmark or diagnostic tool.
    Tool,
}

impl Role {
    fn as_str(self) -> &'static str {
        match self {
            Role::Plant => "plant",
            Role::Estimator => "estimator",
            Role::Controller => "controller",
            Role::Bench => "bench",
            Role::Tool => "tool",
        }
    }
}

/// How a process joins a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Join {
    /// Create the services in this mode, or open them if they exist in the same mode
    /// (the plant and the bench, which know the mode).
    Create(Mode),
    /// Open existing services, waiting up to `timeout` for them to appear, and take the
    /// mode from them (the estimator and controller). Returns early on SIGINT/SIGTERM
    /// (see [`crate::runtime`]).
    Existing {
        /// How long to wait for the run to appear.
        timeout: Duration,
    },
}

impl Join {
    /// [`Join::Existing`] with no practical time limit (a process started by hand waits for
    /// its plant until interrupted).
    pub fn existing() -> Join {
        Join::Existing {
            timeout: Duration::from_secs(365 * 86_400),
        }
    }
}

/// Settings of one publish-subscribe service.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StreamSettings {
    /// Overwrite the oldest sample of a full subscriber queue instead of waiting.
    pub safe_overflow: bool,
    /// Depth of each process's subscriber queue, samples.
    pub subscriber_buffer: usize,
    /// Depth of a recording subscriber's queue ([`Bus::recording_subscriber`], the bench),
    /// samples: deep enough for the burst of a resumed process's backlog, so that a record
    /// holds every estimate and command a replay needs.
    pub recorder_buffer: usize,
    /// Publishers admitted (the processes in [`publishers`](Self::publishers)).
    pub max_publishers: usize,
    /// Subscribers admitted (the processes in [`subscribers`](Self::subscribers)).
    pub max_subscribers: usize,
    /// Who publishes, by contract (for messages).
    pub publishers: &'static str,
    /// Who subscribes, by contract (for messages).
    pub subscribers: &'static str,
}

/// Processes that open the services of one run: the plant, the estimator, the controller and
/// the bench (or a test harness in its place).
pub const RUN_NODES: usize = 4;

/// The settings every process uses for `stream` in `mode`.
pub fn stream_settings(stream: Stream, mode: Mode) -> StreamSettings {
    let overwrite = mode == Mode::Realtime;
    match stream {
        // 8 states of ~100 KiB per subscriber give the recorder slack without a big segment.
        Stream::State => StreamSettings {
            safe_overflow: overwrite,
            subscriber_buffer: 8,
            // The bench keeps every state of a realtime run through a loaded machine's stalls
            // (a replay refuses a record with a lost state).
            recorder_buffer: 32,
            max_publishers: 1,
            max_subscribers: 2,
            publishers: "the plant",
            subscribers: "the estimator and the bench",
        },
        Stream::Estimate => StreamSettings {
            safe_overflow: overwrite,
            subscriber_buffer: 16,
            recorder_buffer: 64,
            max_publishers: 1,
            max_subscribers: 2,
            publishers: "the estimator",
            subscribers: "the controller and the bench",
        },
        Stream::Command => StreamSettings {
            safe_overflow: overwrite,
            subscriber_buffer: 16,
            recorder_buffer: 64,
            max_publishers: 1,
            max_subscribers: 2,
            publishers: "the controller",
            subscribers: "the plant and the bench",
        },
        // Start, Stop and timed events must never be lost; the bench may publish a whole
        // scenario timeline before Start.
        Stream::Control => StreamSettings {
            safe_overflow: false,
            subscriber_buffer: 256,
            recorder_buffer: 256,
            max_publishers: 1,
            max_subscribers: 3,
            publishers: "the bench",
            subscribers: "the plant, the estimator and the controller",
        },
        // Heartbeats: the newest matter.
        Stream::Status => StreamSettings {
            safe_overflow: true,
            subscriber_buffer: 64,
            recorder_buffer: 64,
            max_publishers: 3,
            max_subscribers: 1,
            publishers: "the plant, the estimator and the controller",
            subscribers: "the bench",
        },
    }
}

/// A payload type and the stream it travels on.
pub trait Payload: Debug + ZeroCopySend + Sized + 'static {
    /// Its stream.
    const STREAM: Stream;
    #[doc(hidden)]
    fn service(bus: &Bus) -> &PubSubService<Self>;
}

macro_rules! payload_stream {
    ($t:ty, $stream:ident, $field:ident) => {
        impl Payload for $t {
            const STREAM: Stream = Stream::$stream;
            fn service(bus: &Bus) -> &PubSubService<Self> {
                &bus.$field
            }
        }
    };
}
payload_stream!(PlantState, State, state);
payload_stream!(Estimate, Estimate, estimate);
payload_stream!(Command, Command, command);
payload_stream!(BenchControl, Control, control);
payload_stream!(Status, Status, status);

/// The open bus of one run, as one process sees it. Dropping it (and the ports made from it)
/// releases every resource this process holds.
pub struct Bus {
    names: ServiceNames,
    mode: Mode,
    state: PubSubService<PlantState>,
    estimate: PubSubService<Estimate>,
    command: PubSubService<Command>,
    control: PubSubService<BenchControl>,
    status: PubSubService<Status>,
    events: [event::PortFactory<Ipc>; 5],
    // Last field: dropped after the services and ports that belong to it.
    node: Node<Ipc>,
}

impl core::fmt::Debug for Bus {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Bus")
            .field("prefix", &self.names.prefix)
            .field("mode", &self.mode)
            .finish_non_exhaustive()
    }
}

const ALL_STREAMS: [Stream; 5] = [
    Stream::State,
    Stream::Estimate,
    Stream::Command,
    Stream::Control,
    Stream::Status,
];

impl Bus {
    /// Opens the run `prefix` as `role`. Cleans up dead nodes first.
    pub fn open(prefix: &str, role: Role, join: Join) -> Result<Bus, ConnectError> {
        let names = ServiceNames::new(prefix)?;
        let node_name = format!("esail-{}.{}", role.as_str(), prefix);
        let node = NodeBuilder::new()
            .name(&NodeName::new(&node_name).map_err(|_| {
                crate::services::NameError::InvalidPrefix {
                    prefix: prefix.to_string(),
                }
            })?)
            // Processes install their own SIGINT/SIGTERM flag (crate::runtime), so that a
            // clock_nanosleep or a WaitSet is interrupted the same way.
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<Ipc>()
            .map_err(|source| ConnectError::Node { node_name, source })?;
        cleanup_dead_nodes();
        let mode = match join {
            Join::Create(mode) => mode,
            Join::Existing { timeout } => wait_for_run(&node, &names, timeout)?,
        };
        let requested = match join {
            Join::Create(mode) => Some(mode),
            Join::Existing { .. } => None,
        };
        let events = ALL_STREAMS.map(|stream| open_event(&node, &names, stream));
        let [e0, e1, e2, e3, e4] = events;
        Ok(Bus {
            state: open_stream(&node, &names, mode, requested)?,
            estimate: open_stream(&node, &names, mode, requested)?,
            command: open_stream(&node, &names, mode, requested)?,
            control: open_stream(&node, &names, mode, requested)?,
            status: open_stream(&node, &names, mode, requested)?,
            events: [e0?, e1?, e2?, e3?, e4?],
            names,
            mode,
            node,
        })
    }

    /// Timing mode of the run.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// Service names of the run.
    pub fn names(&self) -> &ServiceNames {
        &self.names
    }

    /// The iceoryx2 node.
    pub fn node(&self) -> &Node<Ipc> {
        &self.node
    }

    /// The publish-subscribe service of payload `T`.
    pub fn service<T: Payload>(&self) -> &PubSubService<T> {
        T::service(self)
    }

    /// A publisher of `T`. A publisher beyond the contract's (a second controller on the
    /// command service) is refused ([`ConnectError::PublisherRefused`]).
    pub fn publisher<T: Payload>(&self) -> Result<Publisher<Ipc, T, ()>, ConnectError> {
        let service = T::service(self);
        service.publisher_builder().create().map_err(|source| {
            let name = service_name(&self.names, T::STREAM);
            match source {
                iceoryx2::port::publisher::PublisherCreateError::ExceedsMaxSupportedPublishers => {
                    ConnectError::PublisherRefused {
                        service: name,
                        stream: T::STREAM,
                        max_publishers: service.static_config().max_publishers(),
                        publishers: stream_settings(T::STREAM, self.mode).publishers,
                    }
                }
                source => ConnectError::Publisher {
                    service: name,
                    source,
                },
            }
        })
    }

    /// A subscriber of `T`.
    pub fn subscriber<T: Payload>(&self) -> Result<Subscriber<Ipc, T, ()>, ConnectError> {
        let depth = stream_settings(T::STREAM, self.mode()).subscriber_buffer;
        self.subscriber_with_depth(depth)
    }

    /// A subscriber with the deeper queue of a recorder (`StreamSettings::recorder_buffer`).
    pub fn recording_subscriber<T: Payload>(&self) -> Result<Subscriber<Ipc, T, ()>, ConnectError> {
        let depth = stream_settings(T::STREAM, self.mode()).recorder_buffer;
        self.subscriber_with_depth(depth)
    }

    fn subscriber_with_depth<T: Payload>(
        &self,
        depth: usize,
    ) -> Result<Subscriber<Ipc, T, ()>, ConnectError> {
        let service = service_name(&self.names, T::STREAM);
        T::service(self)
            .subscriber_builder()
            .buffer_size(depth)
            .create()
            .map_err(|source| match source {
                iceoryx2::port::subscriber::SubscriberCreateError::ExceedsMaxSupportedSubscribers => {
                    let s = stream_settings(T::STREAM, self.mode);
                    ConnectError::PortRefused {
                        service,
                        port: "subscriber",
                        max: s.max_subscribers,
                        who: s.subscribers,
                    }
                }
                source => ConnectError::Subscriber { service, source },
            })
    }

    /// Connects `subscriber` to every publisher of its service now.
    ///
    /// iceoryx2 connects a subscriber to a publisher that appeared after it only when the
    /// subscriber next receives. Until then the publisher's samples fill the subscriber's
    /// queue and, once it is full, are dropped: a lockstep publisher waits only for a
    /// connected subscriber. A party that subscribes before the processes start (the bench,
    /// a test harness) calls this once they report Ready and before Start, or it may lose
    /// the first states of a lockstep run while it is descheduled.
    pub fn connect_to_publishers<T: Payload>(
        &self,
        subscriber: &Subscriber<Ipc, T, ()>,
    ) -> Result<(), ConnectError> {
        subscriber
            .update_connections()
            .map_err(|source| ConnectError::Connection {
                service: service_name(&self.names, T::STREAM),
                source,
            })
    }

    /// A notifier on the event service of `stream` (notify after each publish).
    pub fn notifier(&self, stream: Stream) -> Result<Notifier<Ipc>, ConnectError> {
        let service = service_name(&self.names, stream);
        self.events[stream as usize]
            .notifier_builder()
            .create()
            .map_err(|source| match source {
                iceoryx2::port::notifier::NotifierCreateError::ExceedsMaxSupportedNotifiers => {
                    let s = stream_settings(stream, self.mode);
                    ConnectError::PortRefused {
                        service,
                        port: "notifier",
                        max: s.max_publishers,
                        who: s.publishers,
                    }
                }
                source => ConnectError::Notifier { service, source },
            })
    }

    /// A listener on the event service of `stream` (to wait for its samples).
    pub fn listener(&self, stream: Stream) -> Result<Listener<Ipc>, ConnectError> {
        let service = service_name(&self.names, stream);
        self.events[stream as usize]
            .listener_builder()
            .create()
            .map_err(|source| match source {
                iceoryx2::port::listener::ListenerCreateError::ExceedsMaxSupportedListeners => {
                    let s = stream_settings(stream, self.mode);
                    ConnectError::PortRefused {
                        service,
                        port: "listener",
                        max: s.max_subscribers,
                        who: s.subscribers,
                    }
                }
                source => ConnectError::Listener { service, source },
            })
    }

    /// Subscribers currently connected to `stream`.
    pub fn subscriber_count(&self, stream: Stream) -> usize {
        match stream {
            Stream::State => self.state.dynamic_config().number_of_subscribers(),
            Stream::Estimate => self.estimate.dynamic_config().number_of_subscribers(),
            Stream::Command => self.command.dynamic_config().number_of_subscribers(),
            Stream::Control => self.control.dynamic_config().number_of_subscribers(),
            Stream::Status => self.status.dynamic_config().number_of_subscribers(),
        }
    }

    /// Publishers currently connected to `stream`.
    pub fn publisher_count(&self, stream: Stream) -> usize {
        match stream {
            Stream::State => self.state.dynamic_config().number_of_publishers(),
            Stream::Estimate => self.estimate.dynamic_config().number_of_publishers(),
            Stream::Command => self.command.dynamic_config().number_of_publishers(),
            Stream::Control => self.control.dynamic_config().number_of_publishers(),
            Stream::Status => self.status.dynamic_config().number_of_publishers(),
        }
    }

    /// Opens the service of `stream` with payload type `T` instead of the stream's own type:
    /// what a process built against another payload layout does. Used to test that it is
    /// refused with [`ConnectError::LayoutMismatch`].
    pub fn open_stream_as<T: Debug + ZeroCopySend + 'static>(
        &self,
        stream: Stream,
    ) -> Result<PubSubService<T>, ConnectError> {
        let service = service_name(&self.names, stream);
        let name = stream_name(&self.names, stream);
        self.node
            .service_builder(name)
            .publish_subscribe::<T>()
            .open()
            .map_err(|source| {
                // SAFETY: type_name only reads the derive's constant.
                let type_name = unsafe { <T as ZeroCopySend>::type_name() };
                ConnectError::from_open(service, type_name, None, source)
            })
    }
}

fn stream_name(names: &ServiceNames, stream: Stream) -> &ServiceName {
    match stream {
        Stream::State => &names.state,
        Stream::Estimate => &names.estimate,
        Stream::Command => &names.command,
        Stream::Control => &names.control,
        Stream::Status => &names.status,
    }
}

fn service_name(names: &ServiceNames, stream: Stream) -> String {
    stream_name(names, stream).as_str().to_string()
}

/// Waits until the state service of the run exists, and returns its mode.
fn wait_for_run(
    node: &Node<Ipc>,
    names: &ServiceNames,
    timeout: Duration,
) -> Result<Mode, ConnectError> {
    let start = std::time::Instant::now();
    let service = service_name(names, Stream::State);
    loop {
        match node
            .service_builder(&names.state)
            .publish_subscribe::<PlantState>()
            .open()
        {
            Ok(state) => {
                return Ok(if state.static_config().has_safe_overflow() {
                    Mode::Realtime
                } else {
                    Mode::Lockstep
                });
            }
            Err(iceoryx2::service::builder::publish_subscribe::PublishSubscribeOpenError::DoesNotExist) => {}
            Err(source) => {
                // SAFETY: type_name only reads the derive's constant.
                let type_name = unsafe { <PlantState as ZeroCopySend>::type_name() };
                return Err(ConnectError::from_open(service, type_name, None, source));
            }
        }
        if crate::runtime::termination_requested() {
            return Err(ConnectError::Interrupted {
                prefix: names.prefix.clone(),
            });
        }
        if start.elapsed() >= timeout {
            return Err(ConnectError::RunNotFound {
                prefix: names.prefix.clone(),
                service,
                waited_s: timeout.as_secs_f64(),
            });
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn open_stream<T: Payload>(
    node: &Node<Ipc>,
    names: &ServiceNames,
    mode: Mode,
    requested: Option<Mode>,
) -> Result<PubSubService<T>, ConnectError> {
    let settings = stream_settings(T::STREAM, mode);
    let service = service_name(names, T::STREAM);
    // SAFETY: type_name only reads the derive's constant.
    let type_name = unsafe { <T as ZeroCopySend>::type_name() };
    let builder = node
        .service_builder(stream_name(names, T::STREAM))
        .publish_subscribe::<T>()
        .max_publishers(settings.max_publishers)
        .max_subscribers(settings.max_subscribers)
        .subscriber_max_buffer_size(settings.subscriber_buffer.max(settings.recorder_buffer))
        .history_size(0)
        .max_nodes(RUN_NODES);
    match requested {
        Some(_) => builder
            .enable_safe_overflow(settings.safe_overflow)
            .open_or_create()
            .map_err(|e| ConnectError::from_open_or_create(service, type_name, requested, e)),
        // Joining: the creator fixed the settings; opening only checks the payload type.
        None => node
            .service_builder(stream_name(names, T::STREAM))
            .publish_subscribe::<T>()
            .open()
            .map_err(|e| ConnectError::from_open(service, type_name, None, e)),
    }
}

fn open_event(
    node: &Node<Ipc>,
    names: &ServiceNames,
    stream: Stream,
) -> Result<event::PortFactory<Ipc>, ConnectError> {
    // The same contract in both modes.
    let settings = stream_settings(stream, Mode::Lockstep);
    let service = service_name(names, stream);
    node.service_builder(stream_name(names, stream))
        .event()
        .max_notifiers(settings.max_publishers)
        .max_listeners(settings.max_subscribers)
        .max_nodes(RUN_NODES)
        .open_or_create()
        .map_err(|source| match source {
            iceoryx2::service::builder::event::EventOpenOrCreateError::EventOpenError(
                iceoryx2::service::builder::event::EventOpenError::ExceedsMaxNumberOfNodes,
            ) => ConnectError::RunFull { service },
            source => ConnectError::Event { service, source },
        })
}
