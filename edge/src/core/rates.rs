//! Event rates over a sliding time window, from the timestamps the core is given.

use std::collections::VecDeque;

/// Counts events in the last `window_s` seconds.
#[derive(Debug, Clone)]
pub struct RateMeter {
    window_s: f64,
    events: VecDeque<f64>,
}

impl RateMeter {
    pub fn new(window_s: f64) -> Self {
        Self { window_s, events: VecDeque::new() }
    }

    pub fn tick(&mut self, now: f64) {
        self.events.push_back(now);
        self.trim(now);
    }

    fn trim(&mut self, now: f64) {
        while self.events.front().is_some_and(|&t| now - t > self.window_s) {
            self.events.pop_front();
        }
    }

    /// Events per second over the window ending at `now`.
    pub fn rate(&self, now: f64) -> f64 {
        let n = self.events.iter().filter(|&&t| now - t <= self.window_s).count();
        if n < 2 {
            return n as f64 / self.window_s;
        }
        let first = self.events.iter().copied().find(|&t| now - t <= self.window_s).unwrap_or(now);
        let span = (now - first).max(1e-9);
        ((n - 1) as f64 / span).min(n as f64 / 1e-3)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ten_hertz_reads_ten() {
        let mut m = RateMeter::new(2.0);
        for i in 0..50 {
            m.tick(i as f64 * 0.1);
        }
        assert!((m.rate(4.9) - 10.0).abs() < 1e-6);
        assert_eq!(m.rate(100.0), 0.0);
    }
}
