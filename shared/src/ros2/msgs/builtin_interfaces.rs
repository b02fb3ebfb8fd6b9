//! `builtin_interfaces`: time stamps and durations.

use serde::{Deserialize, Serialize};

use super::ros_message;

/// `builtin_interfaces/msg/Time`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Time {
    pub sec: i32,
    pub nanosec: u32,
}
ros_message!(Time, "builtin_interfaces/msg/Time");

impl Time {
    /// The stamp of `seconds` (floor to whole seconds, remainder in nanoseconds).
    /// Values outside the `int32` seconds range saturate.
    pub fn from_seconds(seconds: f64) -> Self {
        if !seconds.is_finite() {
            return Self::default();
        }
        let whole = seconds.floor();
        let sec = whole.clamp(f64::from(i32::MIN), f64::from(i32::MAX)) as i32;
        let nanosec = (((seconds - whole) * 1e9).round() as u32).min(999_999_999);
        Self { sec, nanosec }
    }

    /// Seconds as a float.
    pub fn as_seconds(self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }
}

/// `builtin_interfaces/msg/Duration`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Duration {
    pub sec: i32,
    pub nanosec: u32,
}
ros_message!(Duration, "builtin_interfaces/msg/Duration");
