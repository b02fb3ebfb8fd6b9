//! Durations in the configuration are seconds as `f64` (`_s` keys); this turns them into
//! [`Duration`]s without panicking, and checks them when a config is validated.

use std::time::Duration;

/// `seconds` as a duration: negative or NaN is zero, too large is [`Duration::MAX`].
pub fn duration_s(seconds: f64) -> Duration {
    if seconds.is_nan() || seconds <= 0.0 {
        return Duration::ZERO;
    }
    Duration::try_from_secs_f64(seconds).unwrap_or(Duration::MAX)
}

/// Whole milliseconds of `seconds` (rounded, saturating), for messages and wire fields.
pub fn millis_s(seconds: f64) -> u64 {
    let ms = (seconds * 1e3).round();
    if ms.is_nan() || ms <= 0.0 {
        0
    } else if ms >= u64::MAX as f64 {
        u64::MAX
    } else {
        ms as u64
    }
}

/// An error naming `key` unless `seconds` is finite and at least zero.
pub fn check_s(key: &str, seconds: f64) -> Result<(), String> {
    if seconds.is_finite() && seconds >= 0.0 {
        Ok(())
    } else {
        Err(format!("{key} must be a number of seconds, at least 0 (got {seconds})"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_never_panic() {
        assert_eq!(duration_s(0.25), Duration::from_millis(250));
        assert_eq!(duration_s(-1.0), Duration::ZERO);
        assert_eq!(duration_s(f64::NAN), Duration::ZERO);
        assert_eq!(duration_s(f64::INFINITY), Duration::MAX);
        assert_eq!(millis_s(0.3), 300);
        assert_eq!(millis_s(-2.0), 0);
        assert!(check_s("vlm.request_timeout_s", -1.0).unwrap_err().contains("request_timeout_s"));
        assert!(check_s("x", f64::NAN).is_err());
    }
}
