//! The zenoh-bridge-ros2dds convention: a ROS 2 topic is the zenoh key of its name
//! without the leading slash, under the bridge's namespace when it has one
//! (`/cmd_vel` with namespace `/bot1` is `bot1/cmd_vel`); payloads are the raw CDR
//! bytes with their encapsulation header, and samples carry no attachment.

use super::error::NameError;
use super::topic_names::{validate_namespace, validate_topic};

/// The zenoh key of `topic` as the bridge routes it. Relative and absolute topic names
/// map alike, since the bridge prefixes every topic with its namespace.
pub fn bridge_key(namespace: &str, topic: &str) -> Result<String, NameError> {
    validate_namespace(namespace)?;
    validate_topic(topic)?;
    let topic = topic.trim_start_matches('/');
    let namespace = namespace.trim_matches('/');
    Ok(if namespace.is_empty() { topic.to_owned() } else { format!("{namespace}/{topic}") })
}
