//! The node's status publish: the status and active hazards as JSON on their topics, and
//! the same bytes shared with local readers.

use tracing::warn;

use super::action::{Action, StatusShare, Topic};
use super::edge_node::EdgeNode;

impl EdgeNode {
    pub(super) fn status_actions(&mut self, actions: &mut Vec<Action>) {
        self.refresh_record_dropped();
        let status = self.status();
        let status_json = match status.to_json() {
            Ok(bytes) => {
                actions.push(Action::Publish { topic: Topic::Status, payload: bytes.clone() });
                Some(bytes)
            }
            Err(e) => {
                warn!(error = %e, "cannot encode the status");
                None
            }
        };
        let hazards_json = match self.core.active_hazards(status.stamp).to_json() {
            Ok(bytes) => {
                actions.push(Action::Publish { topic: Topic::Hazards, payload: bytes.clone() });
                Some(bytes)
            }
            Err(e) => {
                warn!(error = %e, "cannot encode the hazards");
                None
            }
        };
        if let (Some(status_json), Some(hazards_json)) = (status_json, hazards_json) {
            actions.push(Action::ShareStatus(Box::new(StatusShare {
                status,
                status_json,
                hazards_json,
            })));
        }
    }
}
