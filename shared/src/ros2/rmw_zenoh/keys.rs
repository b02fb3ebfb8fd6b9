//! rmw_zenoh data key expressions: `<domain_id>/<topic without leading and trailing
//! slash>/<DDS type name>/<RIHS01 hash>` (TopicInfo's constructor in liveliness_utils.cpp),
//! e.g. `0/camera/color/image_raw/sensor_msgs::msg::dds_::Image_/RIHS01_d31d...`.

use crate::ros2::error::NameError;
use crate::ros2::topic_names::validate_topic;

/// The key a publisher puts samples on and a subscription listens to. `topic` is the
/// fully qualified topic name (`/camera/color/image_raw`), `dds_type` e.g.
/// `sensor_msgs::msg::dds_::Image_`, `type_hash` `RIHS01_...`.
pub fn topic_key(
    domain_id: u32,
    topic: &str,
    dds_type: &str,
    type_hash: &str,
) -> Result<String, NameError> {
    validate_topic(topic)?;
    let topic = topic.trim_matches('/');
    Ok(format!("{domain_id}/{topic}/{dds_type}/{type_hash}"))
}
