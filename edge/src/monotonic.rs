//! The wall clock binaries inject into the edge core and node: monotonic time since the
//! clock was made. The core and node never read it themselves; tests use a manual clock.

use std::time::{Duration, Instant};

use crate::core::Clock;

/// [`Clock`] over [`Instant`].
#[derive(Debug, Clone, Copy)]
pub struct MonotonicClock {
    epoch: Instant,
}

impl Default for MonotonicClock {
    fn default() -> Self {
        Self::new()
    }
}

impl MonotonicClock {
    pub fn new() -> Self {
        Self { epoch: Instant::now() }
    }

    /// The reading of this clock at `instant` (zero before the epoch).
    pub fn reading_at(&self, instant: Instant) -> Duration {
        instant.saturating_duration_since(self.epoch)
    }
}

impl Clock for MonotonicClock {
    fn now(&self) -> Duration {
        self.epoch.elapsed()
    }
}
