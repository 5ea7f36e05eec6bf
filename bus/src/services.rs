//! Service names: one iceoryx2 service per stream, all under a per-run prefix so that two
//! benches on one machine never meet.

use iceoryx2::prelude::ServiceName;

/// Stream suffix of the plant state.
pub const STATE: &str = "state";
/// Stream suffix of the estimate.
pub const ESTIMATE: &str = "estimate";
/// Stream suffix of the command (exactly one publisher).
pub const COMMAND: &str = "command";
/// Stream suffix of the bench control messages.
pub const CONTROL: &str = "control";
/// Stream suffix of status and heartbeats.
pub const STATUS: &str = "status";

/// Errors in building service names.
#[derive(Debug, thiserror::Error)]
pub enum NameError {
    /// The prefix holds characters other than `[A-Za-z0-9_-]` or is empty or too long.
    #[error(
        "run prefix {prefix:?} is invalid: use 1 to 64 characters of A-Z, a-z, 0-9, '_' or '-'"
    )]
    InvalidPrefix {
        /// The prefix given.
        prefix: String,
    },
    /// iceoryx2 refused the name.
    #[error("iceoryx2 refused the service name {name:?}: {source:?}")]
    Refused {
        /// The full name.
        name: String,
        /// The iceoryx2 error.
        source: iceoryx2::service::service_name::ServiceNameError,
    },
}

/// The names of every stream of one run.
#[derive(Debug, Clone)]
pub struct ServiceNames {
    /// The run prefix.
    pub prefix: String,
    /// Plant state.
    pub state: ServiceName,
    /// Estimate.
    pub estimate: ServiceName,
    /// Command.
    pub command: ServiceName,
    /// Bench control.
    pub control: ServiceName,
    /// Status and heartbeat.
    pub status: ServiceName,
}

impl ServiceNames {
    /// The names under `esail/<prefix>/`.
    pub fn new(prefix: &str) -> Result<Self, NameError> {
        let ok = !prefix.is_empty()
            && prefix.len() <= 64
            && prefix
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
        if !ok {
            return Err(NameError::InvalidPrefix {
                prefix: prefix.to_string(),
            });
        }
        let make = |stream: &str| {
            let name = format!("esail/{prefix}/{stream}");
            ServiceName::new(&name).map_err(|source| NameError::Refused { name, source })
        };
        Ok(ServiceNames {
            prefix: prefix.to_string(),
            state: make(STATE)?,
            estimate: make(ESTIMATE)?,
            command: make(COMMAND)?,
            control: make(CONTROL)?,
            status: make(STATUS)?,
        })
    }
}
