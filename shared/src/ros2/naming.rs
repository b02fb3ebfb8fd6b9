//! Which zenoh key a ROS 2 topic lives on, chosen by configuration: the convention
//! (rmw_zenoh or zenoh-bridge-ros2dds), the ROS domain id and the namespace.

use serde::{Deserialize, Serialize};

use super::bridge::bridge_key;
use super::error::NameError;
use super::msgs::RosMessage;
use super::rmw_zenoh::topic_key;
use super::topic_names::{resolve_topic, validate_namespace};
use super::type_hash::type_hash;
use super::type_names::dds_type_name;

/// How ROS 2 traffic is carried over zenoh.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Convention {
    /// rmw_zenoh_cpp: typed keys, attachments, liveliness tokens.
    #[default]
    RmwZenoh,
    /// zenoh-bridge-ros2dds: topic-name keys, raw CDR, no attachment.
    Bridge,
}

/// The naming part of a ROS 2 configuration.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Ros2Naming {
    pub convention: Convention,
    /// `ROS_DOMAIN_ID` (rmw_zenoh puts it first in every key).
    pub domain_id: u32,
    /// For rmw_zenoh the node namespace relative topic names resolve under; for the
    /// bridge the namespace it was started with, which prefixes every key.
    pub namespace: String,
}

impl Default for Ros2Naming {
    fn default() -> Self {
        Self { convention: Convention::RmwZenoh, domain_id: 0, namespace: "/".to_owned() }
    }
}

impl Ros2Naming {
    /// Checks the namespace.
    pub fn validate(&self) -> Result<(), NameError> {
        validate_namespace(&self.namespace)
    }

    /// The key samples of `topic` with message type `T` are put on.
    pub fn data_key<T: RosMessage>(&self, topic: &str) -> Result<String, NameError> {
        self.data_key_for(topic, T::TYPE_NAME)
    }

    /// [`Ros2Naming::data_key`] for a type given by name (`sensor_msgs/msg/Image`).
    pub fn data_key_for(&self, topic: &str, type_name: &str) -> Result<String, NameError> {
        match self.convention {
            Convention::RmwZenoh => {
                let topic = resolve_topic(&self.namespace, topic)?;
                topic_key(
                    self.domain_id,
                    &topic,
                    &dds_type_name(type_name)?,
                    &type_hash(type_name)?,
                )
            }
            Convention::Bridge => bridge_key(&self.namespace, topic),
        }
    }

    /// The fully qualified topic name (as in liveliness tokens).
    pub fn qualified_topic(&self, topic: &str) -> Result<String, NameError> {
        resolve_topic(&self.namespace, topic)
    }

    /// Whether samples carry rmw_zenoh's attachment and entities declare liveliness tokens.
    pub fn uses_rmw_metadata(&self) -> bool {
        self.convention == Convention::RmwZenoh
    }
}
