//! State shared by the serve threads and tasks: the clock, the latest core snapshot, the
//! edge observations and the counters, plus the run-state report built from them.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use lac_shared::process::WarnThrottle;
use serde::Serialize;

use super::clock::SimClock;
use super::observed::{EdgeObservations, ObservationCounts};
use super::recording::{RecordingStatus, ServeRecording};
use super::snapshot::CoreSnapshot;

/// Monotonic counters since start.
#[derive(Debug, Default)]
pub struct Counters {
    pub frames_published: AtomicU64,
    /// Frame times passed without a frame (behind schedule or renderer busy).
    pub frames_skipped: AtomicU64,
    /// Frames that could not be encoded or published.
    pub frames_failed: AtomicU64,
    pub cmd_received: AtomicU64,
    pub cmd_rejected: AtomicU64,
    pub goals_published: AtomicU64,
}

impl Counters {
    pub fn bump(counter: &AtomicU64) {
        counter.fetch_add(1, Ordering::Relaxed);
    }
}

/// Everything the shell's parts read and write.
#[derive(Debug)]
pub struct SharedState {
    pub started: Instant,
    pub scenario: String,
    pub route: String,
    pub robot_id: String,
    pub rate_window_s: f64,
    pub clock: Mutex<SimClock>,
    pub core: Mutex<CoreSnapshot>,
    pub observed: Mutex<EdgeObservations>,
    pub counters: Counters,
    /// The MCAP recording of the run (`--record`), or off.
    pub recording: ServeRecording,
    pub shutdown: AtomicBool,
    /// One warning per cause per [`WARN_INTERVAL`], so bad input cannot flood the log.
    pub warnings: Mutex<WarnThrottle>,
}

/// How often a recurring warning of one cause is logged at most (wall clock).
pub const WARN_INTERVAL: Duration = Duration::from_secs(1);

pub use super::poison::lock;

/// The run state served on `/status` and published on `{prefix}/sim/{id}/status`.
#[derive(Debug, Clone, Serialize)]
pub struct RunStatus {
    pub scenario: String,
    pub route: String,
    pub robot_id: String,
    /// Wall seconds since serve start.
    pub wall_time_s: f64,
    pub realtime_factor: f64,
    pub paused: bool,
    #[serde(flatten)]
    pub core: CoreSnapshot,
    pub frames_published: u64,
    pub frames_skipped: u64,
    pub frames_failed: u64,
    pub cmd_received: u64,
    pub cmd_rejected: u64,
    pub goals_published: u64,
    #[serde(flatten)]
    pub edge: ObservationCounts,
    /// The recording, when recording.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recording: Option<RecordingStatus>,
}

impl SharedState {
    /// Wall seconds since serve start.
    pub fn wall_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Simulated seconds now (frozen while paused).
    pub fn sim_s(&self) -> f64 {
        lock(&self.clock).sim_at(Instant::now())
    }

    /// `Some(n)` when a warning of `kind` may be logged now, `n` being those of its kind
    /// held back since the last one.
    pub fn warn_allowed(&self, kind: &str) -> Option<u64> {
        lock(&self.warnings).allow(kind, self.started.elapsed())
    }

    pub fn is_shutting_down(&self) -> bool {
        self.shutdown.load(Ordering::Relaxed)
    }

    pub fn status(&self) -> RunStatus {
        let now = self.wall_s();
        let clock = *lock(&self.clock);
        let c = &self.counters;
        let get = |a: &AtomicU64| a.load(Ordering::Relaxed);
        RunStatus {
            scenario: self.scenario.clone(),
            route: self.route.clone(),
            robot_id: self.robot_id.clone(),
            wall_time_s: now,
            realtime_factor: clock.factor(),
            paused: clock.is_paused(),
            core: lock(&self.core).clone(),
            frames_published: get(&c.frames_published),
            frames_skipped: get(&c.frames_skipped),
            frames_failed: get(&c.frames_failed),
            cmd_received: get(&c.cmd_received),
            cmd_rejected: get(&c.cmd_rejected),
            goals_published: get(&c.goals_published),
            edge: lock(&self.observed).counts(now, self.rate_window_s),
            recording: self.recording.status(),
        }
    }
}
