//! `lac-sim serve --record`: the robot side of a served run in one LaC MCAP recording:
//! each published frame (camera channels and `/lac/edge_input`), the goal handed to the
//! edge, received velocity commands, what the edge sent back, and the true pose and run
//! events. Producers on several threads share one recorder; it never blocks them (a full
//! queue drops the event and counts it, shown in `/status`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use lac_edge::core::replay_input::ReplayInput;
use lac_edge::record::events::RobotSideSetup;
use lac_edge::record::{RecordError, RecordSummary, Recorder, RecorderConfig, topics};
use lac_shared::{CostMapMsg, Goal, Limits, Pose2, RgbdFrame, VelocityCommand};
use serde::Serialize;
use serde_json::json;

use super::poison::lock;
use super::snapshot::CoreSnapshot;

/// The recording's state in `/status`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecordingStatus {
    pub path: PathBuf,
    /// The file is closed (summary and index written).
    pub finished: bool,
    /// Events dropped because the writer fell behind, by kind (`input_frame`, `command`, ...).
    pub dropped: BTreeMap<String, u64>,
    /// Cost maps from the edge that did not decode, so were not recorded.
    pub costmaps_undecodable: u64,
    /// Messages written per channel (once finished).
    pub messages: BTreeMap<String, u64>,
}

/// Everything behind the recording's lock.
struct Inner {
    recorder: Option<Recorder>,
    /// Stamp of the last frame recorded: the time a goal is recorded at, so the
    /// `/lac/edge_input` stream stays in non-decreasing time order.
    last_frame_t: f64,
    costmaps_undecodable: u64,
    finished: Option<RecordSummary>,
}

/// An optional recording of the served run; every call is a no-op when off.
pub struct ServeRecording {
    path: Option<PathBuf>,
    inner: Mutex<Inner>,
}

impl ServeRecording {
    /// No recording.
    pub fn off() -> Self {
        Self::with(None, None)
    }

    fn with(path: Option<PathBuf>, recorder: Option<Recorder>) -> Self {
        Self {
            path,
            inner: Mutex::new(Inner {
                recorder,
                last_frame_t: 0.0,
                costmaps_undecodable: 0,
                finished: None,
            }),
        }
    }

    /// Starts recording to `path` (when given) the run of `robot_id` in `scenario`/`route`.
    pub fn start(
        path: Option<&Path>,
        robot_id: &str,
        scenario: &str,
        route: &str,
        config: RecorderConfig,
    ) -> Result<Self, RecordError> {
        let Some(path) = path else { return Ok(Self::off()) };
        let setup = RobotSideSetup {
            robot_id: robot_id.to_owned(),
            recorded_by: concat!("lac-sim serve ", env!("CARGO_PKG_VERSION")).to_owned(),
            metadata: BTreeMap::from([
                ("scenario".to_owned(), scenario.to_owned()),
                ("route".to_owned(), route.to_owned()),
            ]),
        };
        let recorder = Recorder::create_robot_side(path, setup, config)?;
        Ok(Self::with(Some(path.to_path_buf()), Some(recorder)))
    }

    pub fn is_on(&self) -> bool {
        self.path.is_some()
    }

    fn with_recorder(&self, f: impl FnOnce(&mut Recorder, &mut Inner)) {
        if self.path.is_none() {
            return;
        }
        let mut inner = lock(&self.inner);
        if let Some(mut recorder) = inner.recorder.take() {
            f(&mut recorder, &mut inner);
            inner.recorder = Some(recorder);
        }
    }

    /// A frame the simulator published (after a successful put), with the true pose of
    /// the robot it was rendered from.
    pub fn frame(&self, frame: RgbdFrame, truth: Pose2) {
        self.with_recorder(|r, inner| {
            let t = frame.header.stamp;
            inner.last_frame_t = inner.last_frame_t.max(t);
            r.pose(topics::SIM_GROUND_TRUTH, t, truth);
            r.input(ReplayInput::Frame { t, frame: Box::new(frame) });
        });
    }

    /// The goal handed to the edge, as an edge input at the last frame's stamp.
    pub fn goal(&self, goal: Goal) {
        self.with_recorder(|r, inner| {
            r.input(ReplayInput::Goal { t: inner.last_frame_t, goal });
        });
    }

    /// A velocity command received at simulated time `t`.
    pub fn command(&self, t: f64, cmd: VelocityCommand) {
        self.with_recorder(|r, _| r.command(t, cmd));
    }

    /// A cost-map envelope from the edge received at `t`; counted when it does not decode.
    pub fn costmap(&self, t: f64, payload: &[u8], limits: &Limits) {
        if !self.is_on() {
            return;
        }
        match CostMapMsg::decode(payload, limits) {
            Ok(map) => self.with_recorder(|r, _| r.observed_costmap(t, map)),
            Err(_) => lock(&self.inner).costmaps_undecodable += 1,
        }
    }

    /// The edge's status JSON received at `t` (already validated).
    pub fn edge_status(&self, t: f64, value: serde_json::Value) {
        self.with_recorder(|r, _| r.json(topics::STATUS, t, value));
    }

    /// The edge's active-hazards JSON received at `t` (already validated).
    pub fn hazards(&self, t: f64, value: serde_json::Value) {
        self.with_recorder(|r, _| r.json(topics::ACTIVE_HAZARDS, t, value));
    }

    /// Run events between two snapshots of the world (collisions, hazard-zone entry,
    /// scenario events, the end of the run), on `/sim/events`.
    pub fn run_events(&self, before: &CoreSnapshot, after: &CoreSnapshot) {
        if !self.is_on() {
            return;
        }
        let events = run_events(before, after);
        if events.is_empty() {
            return;
        }
        self.with_recorder(|r, _| {
            for event in events {
                r.json(topics::SIM_EVENTS, after.sim_time_s, event);
            }
        });
    }

    /// The recording's state for `/status` (`None` when off).
    pub fn status(&self) -> Option<RecordingStatus> {
        let path = self.path.clone()?;
        let inner = lock(&self.inner);
        let (finished, dropped, messages) = match (&inner.finished, &inner.recorder) {
            (Some(s), _) => (true, s.dropped.clone(), s.messages.clone()),
            (None, Some(r)) => (false, r.dropped(), BTreeMap::new()),
            (None, None) => (false, BTreeMap::new(), BTreeMap::new()),
        };
        Some(RecordingStatus {
            path,
            finished,
            dropped,
            costmaps_undecodable: inner.costmaps_undecodable,
            messages,
        })
    }

    /// Closes the file (summary and index written); `None` when off or already closed.
    pub fn finish(&self) -> Option<Result<RecordSummary, RecordError>> {
        let recorder = lock(&self.inner).recorder.take()?;
        let result = recorder.finish();
        if let Ok(summary) = &result {
            lock(&self.inner).finished = Some(summary.clone());
        }
        Some(result)
    }
}

/// What happened between `before` and `after`, as JSON events.
pub fn run_events(before: &CoreSnapshot, after: &CoreSnapshot) -> Vec<serde_json::Value> {
    let t = after.sim_time_s;
    let mut events = Vec::new();
    for collision in after.collisions.iter().skip(before.collisions.len()) {
        events.push(json!({ "t": t, "event": "collision", "collision": collision }));
    }
    if before.entered_hazard_zone.is_none()
        && let Some(entry) = &after.entered_hazard_zone
    {
        events.push(json!({ "t": t, "event": "hazard_zone_entered", "entry": entry }));
    }
    for fired in after.events.iter().skip(before.events.len()) {
        events.push(json!({ "t": t, "event": "scenario_event", "name": fired.name, "time_s": fired.time_s }));
    }
    if after.goal_reached && !before.goal_reached {
        events.push(json!({ "t": t, "event": "goal_reached", "time_s": after.goal_time_s }));
    }
    if after.finished && !before.finished {
        events.push(json!({
            "t": t,
            "event": "finished",
            "goal_reached": after.goal_reached,
            "collisions": after.collisions.len(),
            "hazard_zone": after.entered_hazard_zone.as_ref().map(|e| e.zone.clone()),
            "timed_out": after.timed_out,
        }));
    }
    events
}

impl std::fmt::Debug for ServeRecording {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ServeRecording").field("path", &self.path).finish_non_exhaustive()
    }
}
