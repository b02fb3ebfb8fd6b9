//! Throttling of repeated warnings, so a stream of bad input cannot flood the log: per
//! kind at most one line per interval, each line carrying how many were left out.
//! Time is passed in (a monotonic reading as a `Duration` since any fixed origin), so
//! the policy is deterministic under test and works on a robot's or a virtual clock.

use std::collections::HashMap;
use std::time::Duration;

/// One line per kind per interval; counts what it held back.
#[derive(Debug)]
pub struct WarnThrottle {
    interval: Duration,
    kinds: HashMap<String, (Duration, u64)>,
    max_kinds: usize,
}

impl WarnThrottle {
    /// Kinds tracked at most; past it, the oldest-logged kind is forgotten (so invented
    /// kinds cannot grow memory without bound).
    pub const DEFAULT_MAX_KINDS: usize = 256;

    pub fn new(interval: Duration) -> Self {
        Self { interval, kinds: HashMap::new(), max_kinds: Self::DEFAULT_MAX_KINDS }
    }

    /// `Some(suppressed since the last line)` when a line of `kind` may be logged at `now`.
    pub fn allow(&mut self, kind: &str, now: Duration) -> Option<u64> {
        if let Some((last, suppressed)) = self.kinds.get_mut(kind) {
            if now.saturating_sub(*last) >= self.interval {
                *last = now;
                return Some(std::mem::take(suppressed));
            }
            *suppressed += 1;
            return None;
        }
        if self.kinds.len() >= self.max_kinds
            && let Some(oldest) =
                self.kinds.iter().min_by_key(|(_, (last, _))| *last).map(|(k, _)| k.clone())
        {
            self.kinds.remove(&oldest);
        }
        self.kinds.insert(kind.to_string(), (now, 0));
        Some(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_line_per_interval_with_the_count_left_out() {
        let t0 = Duration::from_secs(100);
        let mut throttle = WarnThrottle::new(Duration::from_secs(1));
        assert_eq!(throttle.allow("a", t0), Some(0));
        assert_eq!(throttle.allow("a", t0 + Duration::from_millis(10)), None);
        assert_eq!(throttle.allow("a", t0 + Duration::from_millis(20)), None);
        assert_eq!(throttle.allow("b", t0 + Duration::from_millis(30)), Some(0));
        assert_eq!(throttle.allow("a", t0 + Duration::from_millis(1000)), Some(2));
        assert_eq!(throttle.allow("a", t0 + Duration::from_millis(1500)), None);
    }

    #[test]
    fn invented_kinds_stay_bounded() {
        let t0 = Duration::ZERO;
        let mut throttle = WarnThrottle::new(Duration::from_secs(1));
        for i in 0..10_000u64 {
            assert_eq!(
                throttle.allow(&format!("kind-{i}"), t0 + Duration::from_micros(i)),
                Some(0)
            );
        }
        assert!(throttle.kinds.len() <= WarnThrottle::DEFAULT_MAX_KINDS);
    }
}
