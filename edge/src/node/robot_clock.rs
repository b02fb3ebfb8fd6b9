//! Robot time between frames. The core runs on frame stamps (robot time); inputs between
//! frames (replies, link changes, ticks) are stamped with the last frame's stamp plus
//! the clock time elapsed since that frame arrived.

use std::time::Duration;

/// Robot-time estimate anchored at the last accepted frame.
#[derive(Debug, Clone)]
pub struct RobotClock {
    started: Duration,
    anchor: Option<(f64, Duration)>,
}

impl RobotClock {
    /// A clock whose robot time before any frame is the time since `started`.
    pub fn new(started: Duration) -> Self {
        Self { started, anchor: None }
    }

    /// A frame stamped `stamp` (robot seconds) arrived at `arrived`.
    pub fn anchor(&mut self, stamp: f64, arrived: Duration) {
        self.anchor = Some((stamp, arrived));
    }

    /// Robot time at clock reading `at`: the last frame's stamp plus the time since it
    /// arrived; before any frame, the seconds since start.
    pub fn at(&self, at: Duration) -> f64 {
        match self.anchor {
            Some((stamp, arrived)) => stamp + at.saturating_sub(arrived).as_secs_f64(),
            None => at.saturating_sub(self.started).as_secs_f64(),
        }
    }

    /// Stamp of the last accepted frame.
    pub fn last_stamp(&self) -> Option<f64> {
        self.anchor.map(|(stamp, _)| stamp)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn follows_the_last_frame() {
        let t0 = Duration::from_secs(7);
        let mut clock = RobotClock::new(t0);
        assert_eq!(clock.at(t0 + Duration::from_millis(1500)), 1.5);
        assert_eq!(clock.last_stamp(), None);
        clock.anchor(100.0, t0 + Duration::from_secs(2));
        assert_eq!(clock.at(t0 + Duration::from_secs(2)), 100.0);
        assert!((clock.at(t0 + Duration::from_millis(2250)) - 100.25).abs() < 1e-9);
        // An instant before the anchor does not run the clock backwards past the stamp.
        assert_eq!(clock.at(t0), 100.0);
        assert_eq!(clock.last_stamp(), Some(100.0));
    }
}
