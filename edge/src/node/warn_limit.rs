//! Rate limit for repeated warnings (a stream of bad payloads must not flood the log):
//! at most one line per kind per interval, with the number of lines left out.

use std::collections::HashMap;
use std::time::Duration;

#[derive(Debug)]
pub struct WarnLimiter {
    interval: Duration,
    kinds: HashMap<&'static str, (Duration, u64)>,
}

impl WarnLimiter {
    pub fn new(interval: Duration) -> Self {
        Self { interval, kinds: HashMap::new() }
    }

    /// `Some(suppressed since the last line)` when a line of `kind` may be logged at
    /// clock reading `now`.
    pub fn allow(&mut self, kind: &'static str, now: Duration) -> Option<u64> {
        match self.kinds.get_mut(kind) {
            None => {
                self.kinds.insert(kind, (now, 0));
                Some(0)
            }
            Some((last, suppressed)) => {
                if now.saturating_sub(*last) >= self.interval {
                    *last = now;
                    Some(std::mem::take(suppressed))
                } else {
                    *suppressed += 1;
                    None
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_line_per_interval_with_the_count_left_out() {
        let ms = Duration::from_millis;
        let mut limiter = WarnLimiter::new(Duration::from_secs(1));
        assert_eq!(limiter.allow("a", ms(0)), Some(0));
        assert_eq!(limiter.allow("a", ms(10)), None);
        assert_eq!(limiter.allow("a", ms(20)), None);
        assert_eq!(limiter.allow("b", ms(30)), Some(0));
        assert_eq!(limiter.allow("a", ms(1000)), Some(2));
        assert_eq!(limiter.allow("a", ms(1500)), None);
    }
}
