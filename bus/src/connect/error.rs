//! Errors of [`Bus`](super::Bus): one enum, each variant naming the service it concerns.

use super::{Mode, Stream};
use crate::services::NameError;
use iceoryx2::node::NodeCreationFailure;
use iceoryx2::port::listener::ListenerCreateError;
use iceoryx2::port::notifier::NotifierCreateError;
use iceoryx2::port::publisher::PublisherCreateError;
use iceoryx2::port::subscriber::SubscriberCreateError;
use iceoryx2::port::update_connections::ConnectionFailure;
use iceoryx2::service::builder::event::EventOpenOrCreateError;
use iceoryx2::service::builder::publish_subscribe::{
    PublishSubscribeOpenError, PublishSubscribeOpenOrCreateError,
};

/// Why a process could not join the bus of a run.
#[derive(Debug, thiserror::Error)]
pub enum ConnectError {
    /// The run prefix does not make valid service names.
    #[error(transparent)]
    Name(#[from] NameError),
    /// The iceoryx2 node could not be created.
    #[error("cannot create the iceoryx2 node {node_name:?}: {source:?}")]
    Node {
        /// Node name asked for.
        node_name: String,
        /// iceoryx2 error.
        source: NodeCreationFailure,
    },
    /// The service exists with another payload type: the other process was built against
    /// another payload layout (or is not an esail process).
    #[error(
        "service {service:?}: this process was built with payload layout v{built_layout} \
         ({type_name}), the run uses another payload layout; rebuild every process of the run \
         from the same sources"
    )]
    LayoutMismatch {
        /// Full service name.
        service: String,
        /// The type name this process expects.
        type_name: &'static str,
        /// [`LAYOUT_VERSION`](crate::LAYOUT_VERSION) of this build.
        built_layout: u32,
    },
    /// The service exists with the other overflow behaviour: the run was created in the other
    /// timing mode.
    #[error(
        "service {service:?}: this process asked for {requested} mode, the run uses the other mode"
    )]
    ModeMismatch {
        /// Full service name.
        service: String,
        /// Mode this process asked for.
        requested: Mode,
    },
    /// Joining a run whose services did not appear in time.
    #[error(
        "no run under prefix {prefix:?}: service {service:?} did not appear within {waited_s} s \
         (start the plant, or the bench, first)"
    )]
    RunNotFound {
        /// Run prefix.
        prefix: String,
        /// First service that was missing.
        service: String,
        /// How long we waited, s.
        waited_s: f64,
    },
    /// A termination signal arrived while waiting for the run.
    #[error("interrupted while waiting for the run {prefix:?}")]
    Interrupted {
        /// Run prefix.
        prefix: String,
    },
    /// Opening an existing publish-subscribe service failed for another reason.
    #[error("cannot open service {service:?}: {source:?}")]
    Open {
        /// Full service name.
        service: String,
        /// iceoryx2 error.
        source: PublishSubscribeOpenError,
    },
    /// Opening or creating a publish-subscribe service failed for another reason.
    #[error("cannot open or create service {service:?}: {source:?}")]
    OpenOrCreate {
        /// Full service name.
        service: String,
        /// iceoryx2 error.
        source: PublishSubscribeOpenOrCreateError,
    },
    /// Opening or creating an event service failed.
    #[error("cannot open or create event service {service:?}: {source:?}")]
    Event {
        /// Full service name.
        service: String,
        /// iceoryx2 error.
        source: EventOpenOrCreateError,
    },
    /// The service already has its maximum number of publishers: for the command service
    /// this means another controller is connected.
    #[error(
        "service {service:?} admits {max_publishers} publisher(s) ({publishers}) and already \
         has them: is another {stream} publisher running on this run?"
    )]
    PublisherRefused {
        /// Full service name.
        service: String,
        /// The stream.
        stream: Stream,
        /// Publishers the service admits.
        max_publishers: usize,
        /// Who they are, by contract.
        publishers: &'static str,
    },
    /// The service already has the subscribers, notifiers or listeners its contract names.
    #[error(
        "service {service:?} admits {max} {port}(s) ({who}) and already has them: is another \
         process of this run's kind running on its prefix?"
    )]
    PortRefused {
        /// Full service name.
        service: String,
        /// "subscriber", "notifier" or "listener".
        port: &'static str,
        /// How many the service admits.
        max: usize,
        /// Who they are, by contract.
        who: &'static str,
    },
    /// The service is open in the plant, the estimator, the controller and the bench already
    /// ([`RUN_NODES`](super::RUN_NODES)): a fifth process of the run is refused.
    #[error(
        "service {service:?} admits the {} processes of one run (the plant, the estimator, \
         the controller and the bench) and all of them have joined: is a second one of them \
         running on this run's prefix?",
        super::RUN_NODES
    )]
    RunFull {
        /// Full service name.
        service: String,
    },
    /// A publisher could not be created for another reason.
    #[error("cannot create a publisher on {service:?}: {source:?}")]
    Publisher {
        /// Full service name.
        service: String,
        /// iceoryx2 error.
        source: PublisherCreateError,
    },
    /// A subscriber could not be created.
    #[error("cannot create a subscriber on {service:?}: {source:?}")]
    Subscriber {
        /// Full service name.
        service: String,
        /// iceoryx2 error.
        source: SubscriberCreateError,
    },
    /// A subscriber could not connect to the publishers of its service.
    #[error("cannot connect to the publishers of {service:?}: {source:?}")]
    Connection {
        /// Full service name.
        service: String,
        /// iceoryx2 error.
        source: ConnectionFailure,
    },
    /// A notifier could not be created.
    #[error("cannot create a notifier on {service:?}: {source:?}")]
    Notifier {
        /// Full service name.
        service: String,
        /// iceoryx2 error.
        source: NotifierCreateError,
    },
    /// A listener could not be created.
    #[error("cannot create a listener on {service:?}: {source:?}")]
    Listener {
        /// Full service name.
        service: String,
        /// iceoryx2 error.
        source: ListenerCreateError,
    },
}

impl ConnectError {
    /// Maps an open error of `service` (payload type `type_name`), keeping the two cases users
    /// meet (another layout, another mode) as their own variants.
    pub(crate) fn from_open(
        service: String,
        type_name: &'static str,
        requested: Option<Mode>,
        source: PublishSubscribeOpenError,
    ) -> Self {
        match (source, requested) {
            (PublishSubscribeOpenError::IncompatibleTypes, _) => ConnectError::LayoutMismatch {
                service,
                type_name,
                built_layout: crate::LAYOUT_VERSION,
            },
            (PublishSubscribeOpenError::IncompatibleOverflowBehavior, Some(requested)) => {
                ConnectError::ModeMismatch { service, requested }
            }
            (PublishSubscribeOpenError::ExceedsMaxNumberOfNodes, _) => {
                ConnectError::RunFull { service }
            }
            (source, _) => ConnectError::Open { service, source },
        }
    }

    /// Same for open-or-create.
    pub(crate) fn from_open_or_create(
        service: String,
        type_name: &'static str,
        requested: Option<Mode>,
        source: PublishSubscribeOpenOrCreateError,
    ) -> Self {
        match source {
            PublishSubscribeOpenOrCreateError::PublishSubscribeOpenError(open) => {
                Self::from_open(service, type_name, requested, open)
            }
            source => ConnectError::OpenOrCreate { service, source },
        }
    }
}
