//! The served world's clock: simulated time as a fixed multiple of wall time since an
//! anchor instant, frozen while paused. Deadlines come from the anchor, never from the
//! previous tick, so the schedule does not drift.

use std::time::{Duration, Instant};

/// Maps wall-clock instants to simulated seconds.
#[derive(Debug, Clone, Copy)]
pub struct SimClock {
    factor: f64,
    anchor_wall: Instant,
    anchor_sim: f64,
    paused: bool,
}

impl SimClock {
    /// Simulated time 0 at `now`, running `factor` simulated seconds per wall second.
    pub fn new(factor: f64, now: Instant) -> Self {
        Self { factor, anchor_wall: now, anchor_sim: 0.0, paused: false }
    }

    pub fn factor(&self) -> f64 {
        self.factor
    }

    pub fn is_paused(&self) -> bool {
        self.paused
    }

    /// Simulated time at `now`.
    pub fn sim_at(&self, now: Instant) -> f64 {
        if self.paused {
            return self.anchor_sim;
        }
        self.anchor_sim
            + now.saturating_duration_since(self.anchor_wall).as_secs_f64() * self.factor
    }

    /// The wall instant simulated time `t` is reached (`None` while paused).
    pub fn wall_at(&self, t: f64) -> Option<Instant> {
        if self.paused {
            return None;
        }
        let ahead = ((t - self.anchor_sim) / self.factor).max(0.0);
        Some(self.anchor_wall + Duration::from_secs_f64(ahead.min(1e6)))
    }

    /// Freezes simulated time at its value at `now`; returns whether it was running.
    pub fn pause(&mut self, now: Instant) -> bool {
        if self.paused {
            return false;
        }
        self.anchor_sim = self.sim_at(now);
        self.anchor_wall = now;
        self.paused = true;
        true
    }

    /// Lets simulated time run again from where it was frozen; returns whether it was paused.
    pub fn resume(&mut self, now: Instant) -> bool {
        if !self.paused {
            return false;
        }
        self.anchor_wall = now;
        self.paused = false;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scales_freezes_and_resumes() {
        let t0 = Instant::now();
        let s = Duration::from_secs;
        let mut clock = SimClock::new(4.0, t0);
        assert!((clock.sim_at(t0 + s(2)) - 8.0).abs() < 1e-9);
        assert!(clock.pause(t0 + s(2)));
        assert!((clock.sim_at(t0 + s(10)) - 8.0).abs() < 1e-9);
        assert!(clock.wall_at(9.0).is_none());
        assert!(clock.resume(t0 + s(10)));
        assert!((clock.sim_at(t0 + s(11)) - 12.0).abs() < 1e-9);
        let due = clock.wall_at(16.0).unwrap();
        assert_eq!(due, t0 + s(12));
    }
}
