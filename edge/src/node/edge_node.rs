//! [`EdgeNode`]: the edge core plus everything the protocol decides around it (robot
//! time, frame checks, query outcomes, goals, cloud tokens, timers, snapshots), driven
//! by [`Input`]s and answering with [`Action`]s.

use std::collections::BTreeMap;
use std::time::Duration;

use lac_shared::process::WarnThrottle;
use lac_shared::{EdgeStatus, Goal};
use tracing::{info, warn};

use super::action::Action;
use super::cloud_tokens::CloudTokens;
use super::config::NodeConfig;
use super::input::{Input, SnapshotWrite};
use super::robot_clock::RobotClock;
use super::timers::Timers;
use crate::core::{Counter, EdgeCore, PlanState, SharedClock};
use crate::record::{RecordHook, RecordSummary};

/// Clock readings of the frame whose outputs the shell is sending.
#[derive(Debug, Clone, Copy)]
pub(super) struct FrameTiming {
    pub(super) arrived: Duration,
    pub(super) processed: Duration,
}

/// Frame counts and latencies since the last summary line.
#[derive(Debug, Default)]
pub(super) struct Window {
    pub(super) frames: u64,
    pub(super) latency_ms_sum: f64,
    pub(super) latency_ms_max: f64,
}

pub(super) fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Status counter: recording events dropped because the recorder's queue was full.
pub const RECORD_DROPPED: &str = "record_dropped";

/// The edge protocol state machine for one robot.
pub struct EdgeNode {
    pub(super) core: EdgeCore,
    pub(super) config: NodeConfig,
    pub(super) clock: SharedClock,
    pub(super) robot_clock: RobotClock,
    pub(super) timers: Timers,
    pub(super) cloud_tokens: CloudTokens,
    /// Stage timings measured around the core, merged into status (`decode`, `publish`, ...).
    pub(super) io_ms: BTreeMap<String, f64>,
    pub(super) window: Window,
    pub(super) warn_limit: WarnThrottle,
    pub(super) sending: Option<FrameTiming>,
    pub(super) stopping: bool,
    /// The planner state after the last processed frame.
    pub(super) last_plan: PlanState,
    /// Counters the shell keeps (e.g. its ROS 2 front end), merged into the status.
    shell_counters: BTreeMap<String, u64>,
    /// The optional recording of the core's inputs and outputs.
    pub(super) record: RecordHook,
    /// What the recording held when it was finished.
    pub(super) record_summary: Option<RecordSummary>,
    /// Recording events dropped, as of the last status (none when not recording).
    pub(super) record_dropped: Option<u64>,
}

impl EdgeNode {
    /// A node around `core`, measuring time with the core's clock; `started` is the clock
    /// reading robot time counts from until the first frame.
    pub fn new(core: EdgeCore, config: NodeConfig, started: Duration) -> Self {
        let clock = core.clock().clone();
        let now = clock.now();
        Self {
            timers: Timers::new(now, &config.periods),
            warn_limit: WarnThrottle::new(config.warn_interval),
            robot_clock: RobotClock::new(started),
            cloud_tokens: CloudTokens::default(),
            io_ms: BTreeMap::new(),
            window: Window::default(),
            sending: None,
            stopping: false,
            last_plan: PlanState::default(),
            shell_counters: BTreeMap::new(),
            record: RecordHook::off(),
            record_summary: None,
            record_dropped: None,
            clock,
            config,
            core,
        }
    }

    pub fn core(&self) -> &EdgeCore {
        &self.core
    }

    pub fn core_mut(&mut self) -> &mut EdgeCore {
        &mut self.core
    }

    /// Robot time now.
    pub fn now(&self) -> f64 {
        self.robot_clock.at(self.clock.now())
    }

    /// The clock reading at which the next timer is due (send [`Input::Tick`] then).
    pub fn next_deadline(&self) -> Duration {
        self.timers.next_deadline()
    }

    /// One counter's value.
    pub fn counter(&self, counter: Counter) -> u64 {
        self.core.counter(counter)
    }

    /// The status now: the core's, with the timings measured around it, the shell's
    /// counters and, when recording, the recording's drops.
    pub fn status(&self) -> EdgeStatus {
        let mut status = self.core.status(self.now());
        status.stage_ms.extend(self.io_ms.iter().map(|(k, v)| (k.clone(), *v)));
        status.counters.extend(self.shell_counters.iter().map(|(k, v)| (k.clone(), *v)));
        if let Some(dropped) = self.record_dropped {
            status.counters.insert(RECORD_DROPPED.into(), dropped);
        }
        status
    }

    /// Replaces the shell's counters shown in the status (names must not clash with the
    /// core's).
    pub fn set_shell_counters(&mut self, counters: BTreeMap<String, u64>) {
        self.shell_counters = counters;
    }

    /// The planner state after the last processed frame (the path being followed).
    pub fn last_plan(&self) -> &PlanState {
        &self.last_plan
    }

    /// Applies one input; the actions to carry out, in order.
    pub fn handle(&mut self, input: Input<'_>) -> Vec<Action> {
        let mut actions = Vec::new();
        match input {
            Input::Frame { payload, arrived_at, dropped_before } => {
                self.core.count_n(Counter::FramesDropped, dropped_before);
                self.on_frame(payload, arrived_at, &mut actions);
            }
            Input::DecodedFrame { frame, arrived_at, dropped_before } => {
                self.core.count_n(Counter::FramesDropped, dropped_before);
                let started = self.clock.now();
                self.on_decoded_frame(frame, 0, arrived_at, started, &mut actions);
            }
            Input::PayloadOversized { bytes } => self.on_oversized(bytes),
            Input::QueryEnded { seq, outcome, round_trip } => {
                self.on_query(seq, outcome, round_trip)
            }
            Input::Goal(bytes) => self.on_goal(bytes),
            Input::CloudToken { key, alive } => self.on_cloud_token(key, alive),
            Input::Tick => self.on_tick(&mut actions),
            Input::ActionsDone => self.on_actions_done(),
            Input::PublishFailed { topic, error } => {
                self.core.count(Counter::PublishFailures);
                let topic = topic.name();
                if let Some(suppressed) = self.warn_limit.allow(topic, self.clock.now()) {
                    warn!(topic, suppressed, error = %error, "publish failed");
                }
            }
            Input::SnapshotOffered { accepted } => {
                if !accepted {
                    self.core.count(Counter::SnapshotsSkipped);
                }
            }
            Input::SnapshotWritten(result) => self.on_snapshot_written(result),
            Input::Shutdown => {
                info!("core loop stopping");
                self.stopping = true;
                if self.config.periods.snapshot.is_some() {
                    let last = self.core.snapshot().map(Box::new);
                    actions.push(Action::FinishSnapshots { last });
                }
            }
            Input::Finish => {
                self.finish_recording();
                self.status_actions(&mut actions);
            }
        }
        actions
    }

    fn on_goal(&mut self, bytes: &[u8]) {
        match Goal::from_json(bytes, &self.config.limits) {
            Ok(goal) => {
                info!(x = goal.x, y = goal.y, yaw = ?goal.yaw, "new goal");
                self.set_goal(goal);
            }
            Err(e) => {
                self.core.count(Counter::GoalsRejected);
                warn!(error = %e, "goal rejected");
            }
        }
    }

    fn on_cloud_token(&mut self, key: String, alive: bool) {
        if let Some(up) = self.cloud_tokens.change(key, alive) {
            info!(up, clouds = self.cloud_tokens.count(), "cloud liveliness changed");
            let now = self.now();
            self.core.on_cloud_link(up, now);
        }
    }

    fn on_tick(&mut self, actions: &mut Vec<Action>) {
        let fired = self.timers.fire(self.clock.now());
        if fired.status {
            self.status_actions(actions);
        }
        if fired.snapshot
            && let Some(snapshot) = self.core.snapshot()
        {
            actions.push(Action::OfferSnapshot(Box::new(snapshot)));
        }
        if fired.summary {
            self.log_summary();
        }
    }

    fn on_snapshot_written(&mut self, result: SnapshotWrite) {
        self.io_ms.insert("snapshot".into(), ms(result.duration));
        if self.stopping {
            match &result.error {
                Some(e) => warn!(error = %e, "final snapshot failed"),
                None => {
                    info!(ms = format_args!("{:.1}", ms(result.duration)), "final snapshot written")
                }
            }
        }
        let counter = if result.error.is_some() {
            Counter::SnapshotFailures
        } else {
            Counter::SnapshotsWritten
        };
        self.core.count(counter);
    }

    fn log_summary(&mut self) {
        let status = self.core.status(self.now());
        let window = std::mem::take(&mut self.window);
        let counter = |c: Counter| status.counters.get(c.name()).copied().unwrap_or(0);
        let mean_latency =
            if window.frames > 0 { window.latency_ms_sum / window.frames as f64 } else { 0.0 };
        info!(
            frames = window.frames,
            fps = format_args!("{:.1}", status.frame_rate_hz),
            core_ms = format_args!("{:.1}", status.stage_ms.get("total").copied().unwrap_or(0.0)),
            latency_ms_mean = format_args!("{mean_latency:.1}"),
            latency_ms_max = format_args!("{:.1}", window.latency_ms_max),
            dropped = counter(Counter::FramesDropped),
            rejected = counter(Counter::FramesRejected),
            reason_failures = counter(Counter::ReasonFailures),
            cloud = ?status.cloud_link,
            report_age_s = ?status.report_age_s.map(|a| (a * 10.0).round() / 10.0),
            "edge summary"
        );
    }
}
