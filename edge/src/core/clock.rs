//! The clock the edge measures durations with (stage timings, arrival times, timers),
//! injected so a test or the simulator can drive it: binaries pass a monotonic wall
//! clock, tests a [`ManualClock`].

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

/// A monotonic clock: time since an arbitrary, fixed epoch. Never goes backwards.
pub trait Clock: Send + Sync {
    fn now(&self) -> Duration;
}

/// A shared clock handle.
pub type SharedClock = Arc<dyn Clock>;

/// A clock that moves only when told to; the default for [`super::EdgeCore::new`], so
/// stage timings are reproducible (zero) unless a real clock is injected.
#[derive(Debug, Default)]
pub struct ManualClock {
    nanos: AtomicU64,
}

impl ManualClock {
    pub fn new(start: Duration) -> Self {
        let clock = Self::default();
        clock.set(start);
        clock
    }

    /// Moves the clock forward by `by`.
    pub fn advance(&self, by: Duration) {
        self.nanos.fetch_add(saturating_nanos(by), Ordering::Relaxed);
    }

    /// Sets the clock to `to` (a smaller value is ignored: the clock is monotonic).
    pub fn set(&self, to: Duration) {
        self.nanos.fetch_max(saturating_nanos(to), Ordering::Relaxed);
    }
}

fn saturating_nanos(d: Duration) -> u64 {
    u64::try_from(d.as_nanos()).unwrap_or(u64::MAX)
}

impl Clock for ManualClock {
    fn now(&self) -> Duration {
        Duration::from_nanos(self.nanos.load(Ordering::Relaxed))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moves_only_forward_when_told() {
        let clock = ManualClock::new(Duration::from_secs(1));
        assert_eq!(clock.now(), Duration::from_secs(1));
        clock.advance(Duration::from_millis(250));
        clock.set(Duration::from_millis(500));
        assert_eq!(clock.now(), Duration::from_millis(1250));
    }
}
