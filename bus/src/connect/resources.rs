//! What a run holds in iceoryx2 (nodes, services), and the cleanup of dead processes.

use super::Ipc;
use iceoryx2::node::NodeView;
use iceoryx2::prelude::*;

/// The iceoryx2 resources that belong to one run prefix.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RunResources {
    /// Names of the live nodes of the run (`esail-<role>.<prefix>`).
    pub alive_nodes: Vec<String>,
    /// Names of dead nodes of the run whose resources were not cleaned yet.
    pub dead_nodes: Vec<String>,
    /// Services under `esail/<prefix>/` (each is files in /dev/shm and /tmp/iceoryx2).
    pub services: Vec<String>,
}

impl RunResources {
    /// True when the run left nothing behind.
    pub fn is_empty(&self) -> bool {
        self.alive_nodes.is_empty() && self.dead_nodes.is_empty() && self.services.is_empty()
    }
}

/// Lists what the run `prefix` holds, on the default iceoryx2 config.
pub fn run_resources(prefix: &str) -> RunResources {
    let config = Config::global_config();
    let suffix = format!(".{prefix}");
    let mut out = RunResources::default();
    // Listing errors (a node vanishing during the walk) only shorten the list.
    let _ = Node::<Ipc>::list(config, |state| {
        let name_of = |details: &Option<iceoryx2::node::NodeDetails>| {
            details
                .as_ref()
                .map(|d| d.name().as_str().to_string())
                .unwrap_or_default()
        };
        match &state {
            NodeState::Alive(view) => {
                let name = name_of(view.details());
                if name.ends_with(&suffix) {
                    out.alive_nodes.push(name);
                }
            }
            NodeState::Dead(view) => {
                let name = name_of(view.details());
                if name.ends_with(&suffix) {
                    out.dead_nodes.push(name);
                }
            }
            NodeState::Inaccessible(_) | NodeState::Undefined(_) => {}
        }
        CallbackProgression::Continue
    });
    let service_prefix = format!("esail/{prefix}/");
    let _ = Ipc::list(config, |service| {
        let name = service.static_details.name().as_str();
        if name.starts_with(&service_prefix) {
            out.services.push(name.to_string());
        }
        CallbackProgression::Continue
    });
    out.services.sort();
    out.services.dedup();
    out
}

/// Removes the resources of every dead node (any run, any program: iceoryx2's own dead-node
/// API, `DeadNodeView::try_remove_stale_resources`) and returns what it removed, one line per
/// node: `esail-plant.run42 (pid 1234)`. A killed process leaves its files behind; the next
/// process to start removes them. Live nodes are never touched (iceoryx2 tells them apart by
/// the process's node lock), nor the nodes of other users it cannot read.
pub fn cleanup_dead_nodes() -> Vec<String> {
    let mut removed = Vec::new();
    let _ = Node::<Ipc>::list(Config::global_config(), |state| {
        if let NodeState::Dead(view) = state {
            let what = match view.details() {
                Some(d) => format!("{} (pid {})", d.name().as_str(), d.process_id().value()),
                None => format!("node {} (no details)", view.id()),
            };
            if view.try_remove_stale_resources().is_ok() {
                removed.push(what);
            }
        }
        CallbackProgression::Continue
    });
    removed
}
