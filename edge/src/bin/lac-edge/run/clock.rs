//! The robot's clock as the shell sees it. The core is driven by frame stamps (robot
//! time); events between frames (replies, link changes, status ticks) are stamped with
//! the last frame's stamp plus the wall time elapsed since that frame arrived.

use std::time::Instant;

/// Robot-time estimate anchored at the last accepted frame.
#[derive(Debug, Clone)]
pub struct RobotClock {
    started: Instant,
    anchor: Option<(f64, Instant)>,
}

impl RobotClock {
    pub fn new(started: Instant) -> Self {
        Self { started, anchor: None }
    }

    /// A frame stamped `stamp` (robot seconds) arrived at `arrived`.
    pub fn anchor(&mut self, stamp: f64, arrived: Instant) {
        self.anchor = Some((stamp, arrived));
    }

    /// Robot time at wall instant `at`: the last frame's stamp plus the wall time since it
    /// arrived; before any frame, the seconds since start.
    pub fn at(&self, at: Instant) -> f64 {
        match self.anchor {
            Some((stamp, arrived)) => stamp + at.saturating_duration_since(arrived).as_secs_f64(),
            None => at.saturating_duration_since(self.started).as_secs_f64(),
        }
    }

    pub fn now(&self) -> f64 {
        self.at(Instant::now())
    }

    /// Stamp of the last accepted frame.
    pub fn last_stamp(&self) -> Option<f64> {
        self.anchor.map(|(stamp, _)| stamp)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn follows_the_last_frame() {
        let t0 = Instant::now();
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
