//! The node's periodic deadlines (status, snapshot, summary) on its clock: a deadline
//! missed by more than a period is not caught up, the next one follows from now.

use std::time::Duration;

use super::config::Periods;

/// A periodic deadline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Ticker {
    next: Duration,
    period: Duration,
}

impl Ticker {
    pub fn new(start: Duration, period: Duration) -> Self {
        Self { next: start + period, period }
    }

    /// The next deadline.
    pub fn next(&self) -> Duration {
        self.next
    }

    /// Whether the deadline passed at `now`; if so the next one is scheduled (skipping
    /// missed ones).
    pub fn fire(&mut self, now: Duration) -> bool {
        if now < self.next {
            return false;
        }
        self.next += self.period;
        if self.next <= now {
            self.next = now + self.period;
        }
        true
    }
}

/// Which timers fired at one tick.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Fired {
    pub status: bool,
    pub snapshot: bool,
    pub summary: bool,
}

/// The node's three timers.
#[derive(Debug, Clone)]
pub struct Timers {
    status: Ticker,
    snapshot: Option<Ticker>,
    summary: Option<Ticker>,
}

impl Timers {
    pub fn new(start: Duration, periods: &Periods) -> Self {
        Self {
            status: Ticker::new(start, periods.status),
            snapshot: periods.snapshot.map(|p| Ticker::new(start, p)),
            summary: periods.summary.map(|p| Ticker::new(start, p)),
        }
    }

    /// The earliest deadline.
    pub fn next_deadline(&self) -> Duration {
        [Some(self.status), self.snapshot, self.summary]
            .into_iter()
            .flatten()
            .map(|t| t.next)
            .min()
            .unwrap_or(self.status.next)
    }

    pub fn fire(&mut self, now: Duration) -> Fired {
        Fired {
            status: self.status.fire(now),
            snapshot: self.snapshot.as_mut().is_some_and(|t| t.fire(now)),
            summary: self.summary.as_mut().is_some_and(|t| t.fire(now)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticker_skips_missed_deadlines() {
        let t0 = Duration::from_secs(5);
        let mut t = Ticker::new(t0, Duration::from_millis(100));
        assert!(!t.fire(t0));
        assert!(t.fire(t0 + Duration::from_millis(100)));
        assert_eq!(t.next, t0 + Duration::from_millis(200));
        assert!(t.fire(t0 + Duration::from_millis(1000)));
        assert_eq!(t.next, t0 + Duration::from_millis(1100));
        assert!(!t.fire(t0 + Duration::from_millis(1050)));
    }
}
