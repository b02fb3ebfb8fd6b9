//! When and how long to wait before re-sending a failed VLM request: exponential
//! backoff with full jitter, a cap on attempts, and the server's `Retry-After` honoured.

use crate::seconds::duration_s;
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::time::{Duration, SystemTime};

/// Retry settings of the VLM client.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RetryPolicy {
    /// Attempts per request, the first included (1 = never retry).
    pub max_attempts: u32,
    /// Backoff ceiling of the first retry, seconds; doubles on every further retry.
    pub initial_backoff_s: f64,
    /// Largest backoff ceiling, seconds.
    pub max_backoff_s: f64,
    /// A `Retry-After` longer than this (seconds) ends the request instead of waiting.
    pub max_retry_after_s: f64,
}

impl Default for RetryPolicy {
    fn default() -> Self {
        Self {
            max_attempts: 4,
            initial_backoff_s: 0.5,
            max_backoff_s: 20.0,
            max_retry_after_s: 60.0,
        }
    }
}

impl RetryPolicy {
    /// The backoff before retry number `retry` (0 = the first retry): a uniform draw in
    /// `[0, min(max, initial * 2^retry)]` ("full jitter"), or, when the server asked
    /// for a delay, that delay plus up to 10 % jitter so that clients do not resend in step.
    pub fn delay(&self, retry: u32, retry_after: Option<Duration>, rng: &mut impl Rng) -> Duration {
        if let Some(asked) = retry_after {
            let jitter_ms = rng.random_range(0..=(asked.as_millis() as u64 / 10).max(1));
            return asked + Duration::from_millis(jitter_ms);
        }
        let initial =
            duration_s(self.initial_backoff_s).as_millis().min(u128::from(u64::MAX)) as u64;
        let max = duration_s(self.max_backoff_s).as_millis().min(u128::from(u64::MAX)) as u64;
        let ceiling = initial.saturating_mul(1u64.checked_shl(retry).unwrap_or(u64::MAX)).min(max);
        Duration::from_millis(rng.random_range(0..=ceiling))
    }

    /// Whether a server-requested delay is short enough to wait for.
    pub fn accepts_retry_after(&self, asked: Duration) -> bool {
        asked <= duration_s(self.max_retry_after_s)
    }
}

/// Parses a `Retry-After` header value: delta-seconds (`"3"`, fractional accepted) or an
/// HTTP-date, relative to `now`. A date in the past means "now". `None` when unreadable.
pub fn parse_retry_after(value: &str, now: SystemTime) -> Option<Duration> {
    let value = value.trim();
    if let Ok(seconds) = value.parse::<f64>() {
        return (seconds.is_finite() && seconds >= 0.0)
            .then(|| Duration::from_secs_f64(seconds.min(1e9)));
    }
    let at = httpdate::parse_http_date(value).ok()?;
    Some(at.duration_since(now).unwrap_or(Duration::ZERO))
}

/// Parses the non-standard `retry-after-ms` header some OpenAI-compatible servers send.
pub fn parse_retry_after_ms(value: &str) -> Option<Duration> {
    let ms = value.trim().parse::<f64>().ok()?;
    (ms.is_finite() && ms >= 0.0).then(|| Duration::from_secs_f64(ms.min(1e12) / 1000.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::SeedableRng;
    use rand::rngs::SmallRng;

    #[test]
    fn backoff_ceiling_doubles_up_to_the_cap() {
        let policy =
            RetryPolicy { initial_backoff_s: 0.1, max_backoff_s: 1.0, ..Default::default() };
        let mut rng = SmallRng::seed_from_u64(7);
        for retry in 0..12u32 {
            let ceiling = (100u64 << retry.min(20)).min(1000);
            let mut max_seen = 0;
            for _ in 0..2000 {
                let d = policy.delay(retry, None, &mut rng).as_millis() as u64;
                assert!(d <= ceiling, "retry {retry}: {d} > {ceiling}");
                max_seen = max_seen.max(d);
            }
            // Full jitter spreads over the whole interval.
            assert!(max_seen * 10 >= ceiling * 9, "retry {retry}: max {max_seen} of {ceiling}");
        }
    }

    #[test]
    fn retry_after_is_waited_for_at_least() {
        let policy = RetryPolicy::default();
        let mut rng = SmallRng::seed_from_u64(1);
        for _ in 0..100 {
            let d = policy.delay(0, Some(Duration::from_secs(2)), &mut rng);
            assert!(d >= Duration::from_secs(2) && d <= Duration::from_millis(2200));
        }
        assert!(policy.accepts_retry_after(Duration::from_secs(60)));
        assert!(!policy.accepts_retry_after(Duration::from_secs(61)));
    }

    #[test]
    fn retry_after_forms() {
        let now = SystemTime::UNIX_EPOCH + Duration::from_secs(784_111_777);
        assert_eq!(parse_retry_after("3", now), Some(Duration::from_secs(3)));
        assert_eq!(parse_retry_after(" 0.5 ", now), Some(Duration::from_millis(500)));
        // 784111777 is Sun, 06 Nov 1994 08:49:37 GMT (RFC 9110's example date).
        assert_eq!(
            parse_retry_after("Sun, 06 Nov 1994 08:49:40 GMT", now),
            Some(Duration::from_secs(3))
        );
        assert_eq!(parse_retry_after("Sun, 06 Nov 1994 08:49:00 GMT", now), Some(Duration::ZERO));
        assert_eq!(parse_retry_after("-1", now), None);
        assert_eq!(parse_retry_after("soon", now), None);
        assert_eq!(parse_retry_after_ms("250"), Some(Duration::from_millis(250)));
        assert_eq!(parse_retry_after_ms("NaN"), None);
    }

    proptest! {
        #[test]
        fn retry_after_never_panics(value in ".{0,64}") {
            let _ = parse_retry_after(&value, SystemTime::now());
            let _ = parse_retry_after_ms(&value);
        }
    }
}
