//! The single thread that owns the edge core. Every input (frames, query outcomes,
//! goals, liveliness, timers) arrives here as an event and is applied in order, so the
//! core stays single-threaded and its behaviour is a function of its inputs.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

use lac_edge::core::{EdgeCore, FrameOutput};
use lac_shared::{Goal, HazardReport, Limits, RgbdFrame};
use tracing::{debug, info, warn};
use zenoh::Wait;
use zenoh::pubsub::Publisher;

use super::clock::RobotClock;
use super::cloud_query::QueryLauncher;
use super::events::{Arrived, Event, QueryOutcome};
use super::latest::LatestSlot;
use super::snapshots::{SnapshotWriter, WriteResult};
use super::status_feed::{Published, StatusFeed};
use super::warn_limit::WarnLimiter;

/// The publishers the core loop writes to.
pub struct Outputs {
    pub cmd_vel: Publisher<'static>,
    pub costmap: Publisher<'static>,
    pub hazards: Publisher<'static>,
    pub status: Publisher<'static>,
}

/// Which publisher a message goes to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Topic {
    CmdVel,
    Costmap,
    Hazards,
    Status,
}

impl Topic {
    fn name(self) -> &'static str {
        match self {
            Topic::CmdVel => "cmd_vel",
            Topic::Costmap => "costmap",
            Topic::Hazards => "hazards",
            Topic::Status => "status",
        }
    }
}

/// Wall-clock periods of the loop's timers.
#[derive(Debug, Clone, Copy)]
pub struct Periods {
    pub status: Duration,
    pub snapshot: Duration,
    pub summary: Option<Duration>,
}

/// A periodic deadline.
#[derive(Debug, Clone, Copy)]
struct Ticker {
    next: Instant,
    period: Duration,
}

impl Ticker {
    fn new(start: Instant, period: Duration) -> Self {
        Self { next: start + period, period }
    }

    /// Whether the deadline passed; if so the next one is scheduled (skipping missed ones).
    fn fire(&mut self, now: Instant) -> bool {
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

/// Frame counts and latencies since the last summary line.
#[derive(Debug, Default)]
struct Window {
    frames: u64,
    latency_ms_sum: f64,
    latency_ms_max: f64,
}

/// The core and everything it talks to.
pub struct CoreLoop {
    core: EdgeCore,
    robot_id: String,
    limits: Limits,
    clock: RobotClock,
    frames: Arc<LatestSlot<Arrived>>,
    events: Receiver<Event>,
    outputs: Outputs,
    queries: QueryLauncher,
    snapshots: Option<SnapshotWriter>,
    status_timer: Ticker,
    snapshot_timer: Option<Ticker>,
    summary_timer: Option<Ticker>,
    cloud_tokens: BTreeSet<String>,
    /// Stage timings measured by the shell, merged into status (`decode`, `publish`, ...).
    shell_ms: BTreeMap<String, f64>,
    window: Window,
    warn_limit: WarnLimiter,
    feed: StatusFeed,
}

/// Everything [`CoreLoop::new`] needs.
pub struct CoreLoopParts {
    pub core: EdgeCore,
    pub limits: Limits,
    pub clock: RobotClock,
    pub frames: Arc<LatestSlot<Arrived>>,
    pub events: Receiver<Event>,
    pub outputs: Outputs,
    pub queries: QueryLauncher,
    pub snapshots: Option<SnapshotWriter>,
    pub periods: Periods,
    /// Where each status publish is also left for the HTTP endpoint.
    pub feed: StatusFeed,
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

impl CoreLoop {
    pub fn new(parts: CoreLoopParts) -> Self {
        let start = Instant::now();
        let p = parts.periods;
        let snapshot_timer = parts.snapshots.as_ref().map(|_| Ticker::new(start, p.snapshot));
        Self {
            robot_id: parts.core.config().robot_id.clone(),
            core: parts.core,
            limits: parts.limits,
            clock: parts.clock,
            frames: parts.frames,
            events: parts.events,
            outputs: parts.outputs,
            queries: parts.queries,
            snapshots: parts.snapshots,
            status_timer: Ticker::new(start, p.status),
            snapshot_timer,
            summary_timer: p.summary.map(|d| Ticker::new(start, d)),
            cloud_tokens: BTreeSet::new(),
            shell_ms: BTreeMap::new(),
            window: Window::default(),
            warn_limit: WarnLimiter::new(Duration::from_secs(1)),
            feed: parts.feed,
        }
    }

    /// Runs until a shutdown event; then writes the final snapshot and status.
    pub fn run(mut self) {
        loop {
            self.feed.beat();
            self.run_timers(Instant::now());
            let wait = self.next_deadline().saturating_duration_since(Instant::now());
            match self.events.recv_timeout(wait) {
                Ok(Event::Shutdown) => break,
                Ok(event) => self.handle(event),
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => break,
            }
        }
        self.finish();
    }

    fn next_deadline(&self) -> Instant {
        [Some(self.status_timer), self.snapshot_timer, self.summary_timer]
            .into_iter()
            .flatten()
            .map(|t| t.next)
            .min()
            .unwrap_or_else(|| Instant::now() + Duration::from_secs(1))
    }

    fn run_timers(&mut self, now: Instant) {
        if self.status_timer.fire(now) {
            self.publish_status();
        }
        if self.snapshot_timer.as_mut().is_some_and(|t| t.fire(now)) {
            self.periodic_snapshot();
        }
        if self.summary_timer.as_mut().is_some_and(|t| t.fire(now)) {
            self.log_summary();
        }
    }

    fn handle(&mut self, event: Event) {
        match event {
            Event::FrameReady => self.on_frame_ready(),
            Event::PayloadOversized { bytes } => self.on_oversized(bytes),
            Event::Query { seq, outcome, round_trip } => self.on_query(seq, outcome, round_trip),
            Event::Goal(bytes) => self.on_goal(&bytes),
            Event::CloudToken { key, alive } => self.on_cloud_token(key, alive),
            Event::SnapshotWritten(result) => self.on_snapshot_written(result),
            Event::Shutdown => {}
        }
    }

    fn reject_frame(&mut self, counter: &str, reason: &str, bytes: usize) {
        self.core.count_rejected(counter);
        if let Some(suppressed) = self.warn_limit.allow(counter, Instant::now()) {
            warn!(counter, bytes, suppressed, error = reason, "rgbd payload rejected");
        }
    }

    /// An rgbd payload over `limits.max_payload_bytes`, turned away by the subscriber
    /// before it reached the frame slot.
    fn on_oversized(&mut self, bytes: usize) {
        self.core.count_rejected("payloads_oversized");
        self.core.count_rejected("frames_rejected");
        let limit = self.limits.max_payload_bytes;
        if let Some(suppressed) = self.warn_limit.allow("payloads_oversized", Instant::now()) {
            warn!(bytes, limit, suppressed, "rgbd payload rejected: larger than the payload limit");
        }
    }

    fn on_frame_ready(&mut self) {
        let Some(arrived) = self.frames.take() else { return };
        for _ in 0..self.frames.take_dropped() {
            self.core.count_rejected("frames_dropped");
        }
        let started = Instant::now();
        let bytes = arrived.payload.to_bytes();
        let frame = match RgbdFrame::decode(&bytes, &self.limits) {
            Ok(frame) => frame,
            Err(e) => return self.reject_frame("frames_rejected", &e.to_string(), bytes.len()),
        };
        if frame.header.robot_id != self.robot_id {
            let reason = format!(
                "frame of robot `{}` on the key of `{}`",
                frame.header.robot_id, self.robot_id
            );
            return self.reject_frame("frames_rejected", &reason, bytes.len());
        }
        let stamp = frame.header.stamp;
        if let Some(last) = self.clock.last_stamp().filter(|&last| stamp <= last) {
            let reason = format!("stamp {stamp} is not after the last frame's {last}");
            return self.reject_frame("frames_out_of_order", &reason, bytes.len());
        }
        drop(bytes);
        let decoded = Instant::now();
        self.clock.anchor(stamp, arrived.at);
        // The core runs on robot time: `now` is the frame's own stamp.
        let Ok(output) = self.core.on_frame(&frame, stamp) else {
            // The core counted and logged it.
            return;
        };
        let processed = Instant::now();
        self.publish_frame_outputs(&output);
        let published = Instant::now();
        if let Some(keyframe) = &output.keyframe {
            match self.queries.launch(keyframe) {
                Ok(size) => debug!(seq = keyframe.seq, bytes = size, "keyframe query sent"),
                Err(reason) => self.core.on_keyframe_failed(keyframe.seq, stamp, &reason),
            }
        }
        let latency = ms(published.saturating_duration_since(arrived.at));
        for (stage, value) in [
            ("queue", ms(started.saturating_duration_since(arrived.at))),
            ("decode", ms(decoded - started)),
            ("publish", ms(published - processed)),
            ("frame_to_cmd", latency),
        ] {
            self.shell_ms.insert(stage.to_string(), value);
        }
        self.window.frames += 1;
        self.window.latency_ms_sum += latency;
        self.window.latency_ms_max = self.window.latency_ms_max.max(latency);
    }

    fn publish_frame_outputs(&mut self, output: &FrameOutput) {
        // The command first: it is what the robot waits for.
        match output.cmd.encode() {
            Ok(bytes) => self.put(Topic::CmdVel, bytes),
            Err(e) => warn!(error = %e, "cannot encode the velocity command"),
        }
        if let Some(costmap) = &output.costmap {
            match costmap.encode() {
                Ok(bytes) => self.put(Topic::Costmap, bytes),
                Err(e) => warn!(error = %e, "cannot encode the cost map"),
            }
        }
    }

    fn put(&mut self, topic: Topic, bytes: Vec<u8>) {
        let publisher = match topic {
            Topic::CmdVel => &self.outputs.cmd_vel,
            Topic::Costmap => &self.outputs.costmap,
            Topic::Hazards => &self.outputs.hazards,
            Topic::Status => &self.outputs.status,
        };
        if let Err(e) = publisher.put(bytes).wait() {
            self.core.count_rejected("publish_failures");
            let topic = topic.name();
            if let Some(suppressed) = self.warn_limit.allow(topic, Instant::now()) {
                warn!(topic, suppressed, error = %e, "publish failed");
            }
        }
    }

    fn on_query(&mut self, seq: u64, outcome: QueryOutcome, round_trip: Duration) {
        let now = self.clock.now();
        let pending = self.core.query_in_flight() == Some(seq);
        match outcome {
            QueryOutcome::Reply(bytes) => match HazardReport::from_json(&bytes) {
                Ok(report) => {
                    // Round trip edge -> cloud -> edge, and what of it was not the VLM.
                    let vlm_ms: f64 = report.latency_ms.values().sum();
                    let rtt_ms = ms(round_trip);
                    self.shell_ms.insert("keyframe_rtt".into(), rtt_ms);
                    self.shell_ms.insert("keyframe_overhead".into(), (rtt_ms - vlm_ms).max(0.0));
                    let hazards = report.labels();
                    let answered = report.keyframe_seq;
                    match self.core.on_report(report, now) {
                        Ok(()) => {
                            info!(seq, answered, ?hazards, "hazard report applied");
                            if self.core.query_in_flight() == Some(seq) {
                                // A reply for another keyframe does not end this query.
                                self.core.on_keyframe_failed(
                                    seq,
                                    now,
                                    "reply for another keyframe",
                                );
                            }
                        }
                        Err(e) => {
                            warn!(seq, error = %e, "hazard report rejected");
                            self.core.on_keyframe_failed(seq, now, &e.to_string());
                        }
                    }
                }
                Err(e) => {
                    self.core.count_rejected("reports_rejected");
                    warn!(seq, error = %e, "hazard report rejected");
                    self.core.on_keyframe_failed(seq, now, &e.to_string());
                }
            },
            QueryOutcome::ErrorReply(text) => {
                if pending {
                    self.core.count_rejected("reason_errors");
                }
                self.core.on_keyframe_failed(seq, now, &format!("cloud error: {text}"));
            }
            QueryOutcome::NoReply { timed_out } => {
                if pending {
                    let counter = if timed_out { "reason_timeouts" } else { "reason_unanswered" };
                    self.core.count_rejected(counter);
                }
                let reason = if timed_out { "timeout" } else { "no cloud answered" };
                self.core.on_keyframe_failed(seq, now, reason);
            }
            QueryOutcome::Failed(text) => {
                if pending {
                    self.core.count_rejected("reason_errors");
                }
                self.core.on_keyframe_failed(seq, now, &format!("query failed: {text}"));
            }
        }
    }

    fn on_goal(&mut self, bytes: &[u8]) {
        match Goal::from_json(bytes, &self.limits) {
            Ok(goal) => {
                info!(x = goal.x, y = goal.y, yaw = ?goal.yaw, "new goal");
                self.core.set_goal(goal);
            }
            Err(e) => {
                self.core.count_rejected("goals_rejected");
                warn!(error = %e, "goal rejected");
            }
        }
    }

    fn on_cloud_token(&mut self, key: String, alive: bool) {
        let was_up = !self.cloud_tokens.is_empty();
        if alive {
            self.cloud_tokens.insert(key);
        } else {
            self.cloud_tokens.remove(&key);
        }
        let up = !self.cloud_tokens.is_empty();
        if up != was_up {
            info!(up, clouds = self.cloud_tokens.len(), "cloud liveliness changed");
            self.core.on_cloud_link(up, self.clock.now());
        }
    }

    fn periodic_snapshot(&mut self) {
        let Some(writer) = &self.snapshots else { return };
        let Some(snapshot) = self.core.snapshot() else { return };
        if !writer.offer(snapshot) {
            self.core.count_rejected("snapshots_skipped");
        }
    }

    fn on_snapshot_written(&mut self, result: WriteResult) {
        self.shell_ms.insert("snapshot".into(), ms(result.duration));
        let counter =
            if result.error.is_some() { "snapshot_failures" } else { "snapshots_written" };
        self.core.count_rejected(counter);
    }

    fn publish_status(&mut self) {
        let now = self.clock.now();
        let mut status = self.core.status(now);
        status.stage_ms.extend(self.shell_ms.iter().map(|(k, v)| (k.clone(), *v)));
        let status_json = match status.to_json() {
            Ok(bytes) => {
                self.put(Topic::Status, bytes.clone());
                Some(bytes)
            }
            Err(e) => {
                warn!(error = %e, "cannot encode the status");
                None
            }
        };
        let hazards_json = match self.core.active_hazards(now).to_json() {
            Ok(bytes) => {
                self.put(Topic::Hazards, bytes.clone());
                Some(bytes)
            }
            Err(e) => {
                warn!(error = %e, "cannot encode the hazards");
                None
            }
        };
        if let (Some(status_json), Some(hazards_json)) = (status_json, hazards_json) {
            self.feed.publish(Published {
                status,
                status_json: status_json.into(),
                hazards_json: hazards_json.into(),
            });
        }
    }

    fn log_summary(&mut self) {
        let now = self.clock.now();
        let status = self.core.status(now);
        let window = std::mem::take(&mut self.window);
        let counter = |name: &str| status.counters.get(name).copied().unwrap_or(0);
        let mean_latency =
            if window.frames > 0 { window.latency_ms_sum / window.frames as f64 } else { 0.0 };
        info!(
            frames = window.frames,
            fps = format_args!("{:.1}", status.frame_rate_hz),
            core_ms = format_args!("{:.1}", status.stage_ms.get("total").copied().unwrap_or(0.0)),
            latency_ms_mean = format_args!("{mean_latency:.1}"),
            latency_ms_max = format_args!("{:.1}", window.latency_ms_max),
            dropped = counter("frames_dropped"),
            rejected = counter("frames_rejected"),
            reason_failures = counter("reason_failures"),
            cloud = ?status.cloud_link,
            report_age_s = ?status.report_age_s.map(|a| (a * 10.0).round() / 10.0),
            "edge summary"
        );
    }

    fn finish(mut self) {
        info!("core loop stopping");
        let last = self.core.snapshot();
        if let Some(writer) = self.snapshots.take() {
            writer.finish(last);
            // The writer reported through the event channel; apply what is there.
            while let Ok(event) = self.events.try_recv() {
                if let Event::SnapshotWritten(result) = event {
                    if let Some(e) = &result.error {
                        warn!(error = %e, "final snapshot failed");
                    } else {
                        info!(
                            ms = format_args!("{:.1}", ms(result.duration)),
                            "final snapshot written"
                        );
                    }
                    self.on_snapshot_written(result);
                }
            }
        }
        self.publish_status();
        self.feed.stop();
        let Outputs { cmd_vel, costmap, hazards, status } = self.outputs;
        for publisher in [cmd_vel, costmap, hazards, status] {
            if let Err(e) = publisher.undeclare().wait() {
                debug!(error = %e, "cannot undeclare a publisher");
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticker_skips_missed_deadlines() {
        let t0 = Instant::now();
        let mut t = Ticker::new(t0, Duration::from_millis(100));
        assert!(!t.fire(t0));
        assert!(t.fire(t0 + Duration::from_millis(100)));
        assert_eq!(t.next, t0 + Duration::from_millis(200));
        assert!(t.fire(t0 + Duration::from_millis(1000)));
        assert_eq!(t.next, t0 + Duration::from_millis(1100));
        assert!(!t.fire(t0 + Duration::from_millis(1050)));
    }
}
