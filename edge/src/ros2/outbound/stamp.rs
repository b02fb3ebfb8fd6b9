//! The `std_msgs/Header` of an outgoing message: robot-clock seconds (the stamps the
//! inbound camera messages carried) and the configured frame id.

use lac_shared::ros2::msgs::builtin_interfaces::Time;
use lac_shared::ros2::msgs::std_msgs::Header;

/// A header stamped `seconds` (robot clock) in `frame_id`.
pub fn header(frame_id: &str, seconds: f64) -> Header {
    Header { stamp: Time::from_seconds(seconds), frame_id: frame_id.to_owned() }
}
