//! The edge's ROS 2 front end over zenoh (`[ros2]`, off by default): the node and its
//! endpoints in the rmw_zenoh or zenoh-bridge-ros2dds convention, the inputs that
//! assemble camera, depth and pose messages into frames for the core loop, and the
//! outputs that republish the core's cost map, hazards, path and command as ROS messages.

pub mod config;
pub mod endpoints;
pub mod inbound;
pub mod outbound;

use std::sync::{Arc, Mutex};

pub use config::Ros2Config;
pub use endpoints::Ros2Node;
pub use inbound::InboundCounters;
pub use outbound::Ros2Outputs;

/// What the core loop holds of the ROS 2 front end.
pub struct Ros2Loop {
    pub outputs: Ros2Outputs,
    pub counters: Arc<Mutex<InboundCounters>>,
}

impl Ros2Loop {
    /// Every ROS 2 counter by status name.
    pub fn counters(&self) -> std::collections::BTreeMap<String, u64> {
        let mut out = self.counters.lock().map(|c| c.by_name()).unwrap_or_default();
        out.insert("ros2_publish_failures".to_owned(), self.outputs.failures);
        out
    }
}
