//! Polling until a condition holds, with a deadline that fails the test naming what it
//! waited for.

use std::time::{Duration, Instant};

/// Calls `f` every `poll` until it returns `Some`, or panics after `timeout`.
pub fn wait_until<T>(
    what: &str,
    timeout: Duration,
    poll: Duration,
    mut f: impl FnMut() -> Option<T>,
) -> T {
    let end = Instant::now() + timeout;
    loop {
        if let Some(v) = f() {
            return v;
        }
        assert!(Instant::now() < end, "timed out after {timeout:?} waiting for {what}");
        std::thread::sleep(poll);
    }
}

/// [`wait_until`] for async conditions on a tokio runtime.
pub async fn wait_until_async<T, F, Fut>(
    what: &str,
    timeout: Duration,
    poll: Duration,
    mut f: F,
) -> T
where
    F: FnMut() -> Fut,
    Fut: std::future::Future<Output = Option<T>>,
{
    let end = tokio::time::Instant::now() + timeout;
    loop {
        if let Some(v) = f().await {
            return v;
        }
        assert!(
            tokio::time::Instant::now() < end,
            "timed out after {timeout:?} waiting for {what}"
        );
        tokio::time::sleep(poll).await;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn returns_the_first_value() {
        let mut n = 0;
        let v =
            wait_until("n to reach 3", Duration::from_secs(5), Duration::from_millis(1), || {
                n += 1;
                (n >= 3).then_some(n)
            });
        assert_eq!(v, 3);
    }

    #[test]
    #[should_panic(expected = "waiting for the impossible")]
    fn panics_naming_the_condition() {
        wait_until("the impossible", Duration::from_millis(20), Duration::from_millis(5), || {
            None::<()>
        });
    }
}
