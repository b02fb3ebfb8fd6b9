//! What the core loop shares with the HTTP endpoint: the last published status and
//! hazards (replaced at each status publish, never waited on) and a heartbeat the loop
//! ticks on every pass, so readers never slow the frame loop.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use axum::body::Bytes;
use lac_shared::EdgeStatus;
use tokio::sync::watch;

/// One status publish: the status and the exact JSON sent on the status and hazards keys.
#[derive(Debug, Clone)]
pub struct Published {
    pub status: EdgeStatus,
    pub status_json: Bytes,
    pub hazards_json: Bytes,
}

/// When the core loop last ticked, and whether it has stopped.
#[derive(Debug)]
pub struct Heartbeat {
    start: Instant,
    last_ms: AtomicU64,
    stopped: AtomicBool,
}

impl Heartbeat {
    fn new() -> Self {
        Self { start: Instant::now(), last_ms: AtomicU64::new(0), stopped: AtomicBool::new(false) }
    }

    fn beat(&self) {
        let ms = self.start.elapsed().as_millis().min(u128::from(u64::MAX)) as u64;
        self.last_ms.store(ms, Ordering::Relaxed);
    }

    fn stop(&self) {
        self.stopped.store(true, Ordering::Relaxed);
    }

    /// Time since the last tick; `None` once the loop has stopped.
    pub fn age(&self) -> Option<Duration> {
        if self.stopped.load(Ordering::Relaxed) {
            return None;
        }
        let last = Duration::from_millis(self.last_ms.load(Ordering::Relaxed));
        Some(self.start.elapsed().saturating_sub(last))
    }
}

/// The core loop's side: ticks and publishes.
#[derive(Debug, Clone)]
pub struct StatusFeed {
    latest: Arc<watch::Sender<Option<Arc<Published>>>>,
    heartbeat: Arc<Heartbeat>,
}

impl Default for StatusFeed {
    fn default() -> Self {
        Self::new()
    }
}

impl StatusFeed {
    pub fn new() -> Self {
        let (tx, _) = watch::channel(None);
        Self { latest: Arc::new(tx), heartbeat: Arc::new(Heartbeat::new()) }
    }

    /// The core loop is alive now.
    pub fn beat(&self) {
        self.heartbeat.beat();
    }

    /// The core loop has ended.
    pub fn stop(&self) {
        self.heartbeat.stop();
    }

    /// Replaces the last published status (does not wait for readers).
    pub fn publish(&self, published: Published) {
        self.latest.send_replace(Some(Arc::new(published)));
    }

    /// The readers' side.
    pub fn reader(&self) -> StatusReader {
        StatusReader { latest: self.latest.subscribe(), heartbeat: self.heartbeat.clone() }
    }
}

/// The HTTP side: reads the last publish and the heartbeat.
#[derive(Debug, Clone)]
pub struct StatusReader {
    latest: watch::Receiver<Option<Arc<Published>>>,
    heartbeat: Arc<Heartbeat>,
}

impl StatusReader {
    /// The last status publish, if there was one.
    pub fn latest(&self) -> Option<Arc<Published>> {
        self.latest.borrow().clone()
    }

    /// Time since the core loop's last tick; `None` once it has stopped.
    pub fn heartbeat_age(&self) -> Option<Duration> {
        self.heartbeat.age()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn readers_see_the_newest_publish_and_the_stop() {
        let feed = StatusFeed::new();
        let reader = feed.reader();
        assert!(reader.latest().is_none());
        for stamp in [1.0, 2.0] {
            feed.publish(Published {
                status: EdgeStatus { robot_id: "go1".into(), stamp, ..Default::default() },
                status_json: Bytes::from_static(b"{}"),
                hazards_json: Bytes::from_static(b"{}"),
            });
        }
        assert_eq!(reader.latest().unwrap().status.stamp, 2.0);
        feed.beat();
        assert!(reader.heartbeat_age().is_some_and(|a| a < Duration::from_secs(60)));
        feed.stop();
        assert_eq!(reader.heartbeat_age(), None);
    }
}
