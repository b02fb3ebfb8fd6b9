//! The deterministic edge core: frames, hazard reports, cloud-link changes and goals
//! go in with the time `now`; cost maps, velocity commands, keyframe requests and
//! status come out. It never reads a clock for decisions and never touches a socket;
//! stage timings come from an injected [`Clock`].

use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Duration;

use lac_shared::{
    ActiveHazards, CloudLink, CostMapMsg, EdgeStatus, Goal, HazardReport, KeyframeRequest, Pose2,
    RgbdFrame, VelocityCommand,
};
use tracing::{debug, warn};

use super::clock::{ManualClock, SharedClock};
use super::config::{EdgeConfig, EdgeConfigError};
use super::convert::{base_pose2, costmap_message, depth_frame, keyframe_jpeg};
use super::counter::{Counter, Counters};
use super::hazard_reach::ReportedReaches;
use super::map_summary::summarize;
use super::occupancy_cache::OccupancyCache;
use super::query_failure::QueryFailure;
use super::rates::RateMeter;
use crate::control::{ControlError, CostGridRef, Mppi, RobotState};
use crate::map::{Anxiety, CostMapEngine, HazardMasks, MapError, MapSnapshot, MaskedHazard};
use crate::perceive::{HazardQuery, PerceiveError, Segmenter};
use crate::plan::global::GlobalRoute;
use crate::plan::{DStarLite, PlanOutcome, nearest_cell_below};

/// How far (cells) a start or goal in an impassable cell is moved to a passable one.
const SNAP_RADIUS_CELLS: usize = 20;
/// Plan steps deferred in a row at most: a recentre's map frame and planner frame.
const MAX_PLAN_DEFERRED_IN_ROW: u8 = 2;

/// Why the core rejected an input.
#[derive(Debug, thiserror::Error)]
pub enum CoreError {
    #[error(transparent)]
    Config(#[from] EdgeConfigError),
    #[error("frame rejected: {0}")]
    Map(#[from] MapError),
    #[error("segmentation failed: {0}")]
    Perceive(#[from] PerceiveError),
    #[error("control failed: {0}")]
    Control(#[from] ControlError),
    #[error("report rejected: {0}")]
    Report(String),
}

/// Everything one frame produced.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameOutput {
    pub cmd: VelocityCommand,
    /// The fused cost map, every `costmap_every_n_frames` frames.
    pub costmap: Option<CostMapMsg>,
    /// A keyframe to send to the cloud now.
    pub keyframe: Option<KeyframeRequest>,
    pub plan: PlanState,
    /// Hazard masks found in this frame: (label, pixel count).
    pub masks: Vec<(String, usize)>,
}

/// Planner state after a frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum PlanState {
    #[default]
    NoGoal,
    Reached,
    NoPath,
    /// The first search is under way (it ran out of the frame's expansion budget and
    /// resumes next frame) and there is no earlier path to follow: the robot holds.
    Planning,
    Following {
        cost: f64,
        /// Path in world coordinates, robot first.
        path: Vec<(f64, f64)>,
    },
}

struct ActiveReport {
    report: HazardReport,
    received_at: f64,
}

struct InFlight {
    seq: u64,
    sent_at: f64,
}

/// The edge's state machine for one robot.
pub struct EdgeCore {
    config: EdgeConfig,
    segmenter: Box<dyn Segmenter>,
    map: Option<CostMapEngine>,
    planner: Option<DStarLite>,
    /// The coarse layer that routes to goals outside the window (`[planner.global]`).
    global: Option<GlobalRoute>,
    mppi: Mppi,
    goal: Option<Goal>,
    report: Option<ActiveReport>,
    queries: Vec<HazardQuery>,
    /// The reaches the reports gave, set on every map the core uses.
    reaches: ReportedReaches,
    previous_labels: Vec<String>,
    in_flight: Option<InFlight>,
    last_keyframe_at: Option<f64>,
    last_failure_at: Option<f64>,
    cloud_link: CloudLink,
    last_replan_at: Option<f64>,
    last_plan: Option<(f64, Vec<(f64, f64)>)>,
    /// Plan steps deferred in a row up to the last frame (see [`EdgeCore::plan`]).
    plan_deferred_in_row: u8,
    last_cmd: VelocityCommand,
    frames: u64,
    frame_rate: RateMeter,
    costmap_rate: RateMeter,
    counters: Counters,
    stage_ms: BTreeMap<String, f64>,
    clock: SharedClock,
    last_stamp: f64,
    restored: Option<MapSnapshot>,
    /// The published cost map's values, refreshed where the map changed.
    occupancy: OccupancyCache,
}

impl EdgeCore {
    /// A core whose stage timings read a [`ManualClock`] that never moves (all zero);
    /// use [`EdgeCore::with_clock`] to measure them.
    pub fn new(config: EdgeConfig, segmenter: Box<dyn Segmenter>) -> Result<Self, CoreError> {
        Self::with_clock(config, segmenter, Arc::new(ManualClock::default()))
    }

    /// A core measuring its stage timings with `clock`.
    pub fn with_clock(
        config: EdgeConfig,
        segmenter: Box<dyn Segmenter>,
        clock: SharedClock,
    ) -> Result<Self, CoreError> {
        config.validate()?;
        let mppi = Mppi::new(config.controller.clone(), config.seed)?;
        let global = if config.planner.global.enabled {
            Some(GlobalRoute::new(config.planner).map_err(|e| EdgeConfigError {
                field: "planner.global".into(),
                reason: e.to_string(),
            })?)
        } else {
            None
        };
        Ok(Self {
            segmenter,
            map: None,
            planner: None,
            global,
            mppi,
            goal: None,
            report: None,
            queries: Vec::new(),
            reaches: ReportedReaches::default(),
            previous_labels: Vec::new(),
            in_flight: None,
            last_keyframe_at: None,
            last_failure_at: None,
            cloud_link: CloudLink::Unknown,
            last_replan_at: None,
            last_plan: None,
            plan_deferred_in_row: 0,
            last_cmd: VelocityCommand::stop(0.0),
            frames: 0,
            frame_rate: RateMeter::new(2.0),
            costmap_rate: RateMeter::new(2.0),
            counters: Counters::default(),
            stage_ms: BTreeMap::new(),
            clock,
            last_stamp: 0.0,
            restored: None,
            occupancy: OccupancyCache::default(),
            config,
        })
    }

    pub fn config(&self) -> &EdgeConfig {
        &self.config
    }

    /// The map, once the first frame has placed it.
    pub fn map(&self) -> Option<&CostMapEngine> {
        self.map.as_ref()
    }

    pub fn map_mut(&mut self) -> Option<&mut CostMapEngine> {
        self.map.as_mut()
    }

    /// Uses `engine` as the map (e.g. one built on a prior map) instead of creating one
    /// at the first frame.
    pub fn install_map(&mut self, mut engine: CostMapEngine) {
        self.reaches.apply(&mut engine);
        self.map = Some(engine);
        self.planner = None;
    }

    /// Restores hazard memory from a snapshot, with the static prior map the config names
    /// loaded again. Before any report, the remembered hazards' labels become the ones the
    /// segmenter looks for.
    pub fn restore_snapshot(&mut self, snapshot: MapSnapshot) -> Result<(), CoreError> {
        snapshot.validate()?;
        let mut engine = CostMapEngine::restore(self.config.map.clone(), snapshot)?;
        self.reaches.apply(&mut engine);
        if self.report.is_none() {
            // Until the cloud's next report, look again for every hazard the map remembers,
            // with the anxiety its cells carry; otherwise a restart would look for none.
            self.queries = engine
                .hazard()
                .label_levels()
                .into_iter()
                .filter_map(|(id, level)| {
                    let label = engine.labels().name(id)?.to_string();
                    let anxiety =
                        if level == 0 { Anxiety::Unscored } else { Anxiety::Level(level) };
                    Some(HazardQuery { label, anxiety })
                })
                .collect();
            self.previous_labels = self.queries.iter().map(|q| q.label.clone()).collect();
        }
        self.map = Some(engine);
        self.planner = None;
        Ok(())
    }

    /// A snapshot of the map's memory, if a map exists.
    pub fn snapshot(&self) -> Option<MapSnapshot> {
        self.map.as_ref().map(CostMapEngine::snapshot).or_else(|| self.restored.clone())
    }

    /// Counts one event, e.g. an input rejected before it reached the core.
    pub fn count(&mut self, counter: Counter) {
        self.counters.bump(counter);
    }

    /// Counts `n` events at once.
    pub fn count_n(&mut self, counter: Counter, n: u64) {
        self.counters.add(counter, n);
    }

    /// The clock stage timings are measured with.
    pub fn clock(&self) -> &SharedClock {
        &self.clock
    }

    /// The coarse global layer, when `[planner.global]` is on.
    pub fn global_route(&self) -> Option<&GlobalRoute> {
        self.global.as_ref()
    }

    pub fn set_goal(&mut self, goal: Goal) {
        self.goal = Some(goal);
        self.planner = None;
        if let Some(global) = self.global.as_mut() {
            global.reset_route();
        }
        self.last_plan = None;
        self.mppi.reset();
    }

    pub fn clear_goal(&mut self) {
        self.goal = None;
        self.planner = None;
        if let Some(global) = self.global.as_mut() {
            global.reset_route();
        }
        self.last_plan = None;
    }

    /// The cloud's liveliness token appeared or disappeared.
    pub fn on_cloud_link(&mut self, up: bool, now: f64) {
        let link = if up { CloudLink::Up } else { CloudLink::Down };
        if link != self.cloud_link {
            debug!(?link, now, "cloud link changed");
            if link == CloudLink::Down {
                self.count(Counter::CloudLinkLost);
            }
        }
        self.cloud_link = link;
    }

    /// The keyframe query ended without a report (no cloud answered, or an error).
    pub fn on_keyframe_failed(&mut self, seq: u64, now: f64, reason: &str) {
        if self.in_flight.as_ref().is_some_and(|f| f.seq == seq) {
            self.in_flight = None;
            self.last_failure_at = Some(now);
            self.count(Counter::ReasonFailures);
            self.cloud_link = CloudLink::Down;
            warn!(seq, now, reason, "keyframe query failed; keeping the last hazards");
        }
    }

    /// The keyframe query `seq` failed for `failure`: counted (once, and only while it is
    /// the query in flight) and ended; the last hazards stay in use.
    pub fn on_query_failed(&mut self, seq: u64, now: f64, failure: QueryFailure) {
        if self.query_in_flight() == Some(seq)
            && let Some(counter) = failure.counter()
        {
            self.count(counter);
        }
        self.on_keyframe_failed(seq, now, &failure.reason());
    }

    /// A hazard report arrived from the cloud.
    pub fn on_report(&mut self, report: HazardReport, now: f64) -> Result<(), CoreError> {
        if let Err(e) = report.validate() {
            self.count(Counter::ReportsRejected);
            return Err(CoreError::Report(e.to_string()));
        }
        if report.robot_id != self.config.robot_id {
            self.count(Counter::ReportsRejected);
            return Err(CoreError::Report(format!("report for robot `{}`", report.robot_id)));
        }
        if self.in_flight.as_ref().is_some_and(|f| f.seq == report.keyframe_seq) {
            self.in_flight = None;
        }
        if self.report.as_ref().is_some_and(|a| report.keyframe_seq < a.report.keyframe_seq) {
            self.count(Counter::ReportsOutOfOrder);
            return Ok(());
        }
        self.cloud_link = CloudLink::Up;
        self.count(Counter::ReportsApplied);
        // The latest labels apply to every following frame; known labels are rescored.
        self.queries = report
            .hazards
            .iter()
            .map(|h| HazardQuery { label: h.label.clone(), anxiety: Anxiety::Level(h.anxiety) })
            .collect();
        // With `[map.gaussian] reach = "on"` a hazard's cost covers the reach the report
        // gives it; one listed without a reach falls back to its footprint's extent.
        self.reaches.record(&report);
        if let Some(map) = self.map.as_mut() {
            for q in &self.queries {
                map.rescore_label(&q.label, q.anxiety);
            }
            self.reaches.apply(map);
        }
        self.previous_labels = report.labels();
        self.report = Some(ActiveReport { report, received_at: now });
        Ok(())
    }

    /// The labels the segmenter currently looks for.
    pub fn hazard_queries(&self) -> &[HazardQuery] {
        &self.queries
    }

    /// One RGB-D frame: segment, map, plan, control; maybe a keyframe and a cost map.
    pub fn on_frame(&mut self, frame: &RgbdFrame, now: f64) -> Result<FrameOutput, CoreError> {
        self.last_stamp = now;
        let pose = base_pose2(frame);
        let result = self.process_frame(frame, now, pose);
        match &result {
            Ok(_) => {
                self.frames += 1;
                self.frame_rate.tick(now);
            }
            Err(e) => {
                self.count(Counter::FramesRejected);
                warn!(error = %e, seq = frame.header.seq, "frame rejected");
            }
        }
        result
    }

    fn process_frame(
        &mut self,
        frame: &RgbdFrame,
        now: f64,
        pose: Pose2,
    ) -> Result<FrameOutput, CoreError> {
        let t0 = self.clock.now();
        // A segmentation failure loses this frame's hazard masks, not its obstacles.
        let segmentation = if self.queries.is_empty() {
            None
        } else {
            match self.segmenter.segment(frame, &self.queries) {
                Ok(s) => Some(s),
                Err(e) => {
                    self.count(Counter::SegmentFailures);
                    warn!(error = %e, seq = frame.header.seq, "segmentation failed; mapping without hazard masks");
                    None
                }
            }
        };
        let t_segment = self.clock.now().saturating_sub(t0);
        let map = match &mut self.map {
            Some(map) => map,
            slot @ None => {
                let mut engine = CostMapEngine::new(self.config.map.clone(), pose.x, pose.y)?;
                self.reaches.apply(&mut engine);
                slot.insert(engine)
            }
        };
        let masks = match &segmentation {
            Some(seg) if !seg.masks.is_empty() => {
                let hazards: Vec<(MaskedHazard, &[u8])> = seg
                    .masks
                    .iter()
                    .map(|m| {
                        let label_id = map.labels_mut().intern(&m.label);
                        (MaskedHazard { label_id, anxiety: m.anxiety }, m.mask.as_slice())
                    })
                    .collect();
                Some(HazardMasks::merge(seg.width, seg.height, &hazards)?)
            }
            _ => None,
        };
        let clock = self.clock.clone();
        let since = |start: Duration| clock.now().saturating_sub(start);
        let t_follow = clock.now();
        // A shift is reported by the map's next `take_changes`; the planner follows it.
        let window_moved = map.follow(pose.x, pose.y).is_some();
        let t_follow = since(t_follow);
        let t1 = clock.now();
        map.integrate_frame(&depth_frame(frame), masks.as_ref())?;
        // Only what changed since the last frame (reports included) is pooled and
        // converted again.
        let dirty = map.take_dirty();
        if let Some(global) = self.global.as_mut() {
            if let Some(prior) = map.prior() {
                global.seed_prior(map.geometry(), prior, &map.config().inflation);
            }
            global.absorb_changed(map.geometry(), map.planning_cost(), |i| map.known(i), &dirty);
        }
        self.occupancy.refresh(map, &dirty);
        let t_map = since(t1);

        let t2 = clock.now();
        let plan = self.plan(pose, now, window_moved);
        let t_plan = since(t2);
        let t3 = clock.now();
        let cmd = self.control(pose, now, &plan)?;
        let t_control = since(t3);

        let costmap = if self.frames.is_multiple_of(u64::from(self.config.costmap_every_n_frames)) {
            self.costmap_rate.tick(now);
            let values = self.occupancy.values();
            self.map.as_ref().map(|m| costmap_message(m, values, &self.config.robot_id, now, pose))
        } else {
            None
        };
        let sign_texts: Vec<String> = segmentation
            .as_ref()
            .map(|s| s.masks.iter().filter_map(|m| m.text.clone()).collect())
            .unwrap_or_default();
        let keyframe = self.maybe_keyframe(frame, now, sign_texts);
        let ms = |d: Duration| d.as_secs_f64() * 1e3;
        self.stage_ms.insert("segment".into(), ms(t_segment));
        self.stage_ms.insert("map".into(), ms(t_map));
        self.stage_ms.insert("recentre".into(), ms(t_follow));
        self.stage_ms.insert("plan".into(), ms(t_plan));
        self.stage_ms.insert("control".into(), ms(t_control));
        self.stage_ms.insert("total".into(), ms(since(t0)));
        let masks = segmentation
            .map(|s| s.masks.iter().map(|m| (m.label.clone(), m.area())).collect())
            .unwrap_or_default();
        Ok(FrameOutput { cmd, costmap, keyframe, plan, masks })
    }

    /// The last plan again, as a deferred plan step (`in_row` deferred before this one),
    /// or `None` when there is none.
    fn follow_last_plan(&mut self, in_row: u8) -> Option<PlanState> {
        let (cost, path) = self.last_plan.clone()?;
        self.plan_deferred_in_row = in_row + 1;
        self.counters.bump(Counter::PlanDeferred);
        Some(PlanState::Following { cost, path })
    }

    /// The plan step. A window recentre is spread over three frames, each driving on the
    /// last path until the third (its world coordinates hold on the moved map): the frame
    /// that moved the map's window (`window_moved`), the next one, which shifts the
    /// planner's search by the same offset, and the one after, which repairs the search
    /// on everything that changed meanwhile. At most [`MAX_PLAN_DEFERRED_IN_ROW`] plan
    /// steps in a row are deferred.
    fn plan(&mut self, pose: Pose2, now: f64, window_moved: bool) -> PlanState {
        let Some(goal) = self.goal else { return PlanState::NoGoal };
        if (goal.x - pose.x).hypot(goal.y - pose.y) <= self.config.goal_tolerance_m {
            return PlanState::Reached;
        }
        let in_row = std::mem::take(&mut self.plan_deferred_in_row);
        let may_defer = in_row < MAX_PLAN_DEFERRED_IN_ROW;
        if window_moved
            && may_defer
            && self.planner.is_some()
            && let Some(last) = self.follow_last_plan(in_row)
        {
            return last;
        }
        let Some(map) = self.map.as_mut() else { return PlanState::NoPath };
        let geometry = *map.geometry();
        let (changes, recentered) = map.take_changes();
        let costs = map.planning_cost();
        let clamp_cell = |x: f64, y: f64| {
            let (fx, fy) = geometry.world_to_cell_f(x, y);
            (
                (fx.floor().max(0.0) as usize).min(geometry.width - 1),
                (fy.floor().max(0.0) as usize).min(geometry.height - 1),
            )
        };
        let lethal = self.config.planner.lethal_cost;
        let snap = |cell: (usize, usize)| {
            nearest_cell_below(&geometry, costs, cell, lethal, SNAP_RADIUS_CELLS)
        };
        // A goal beyond the window is planned to a subgoal on the coarse route, when the
        // global layer has one; otherwise it is clamped to the window's edge.
        let subgoal = match self.global.as_mut() {
            Some(global) if global.engages(&geometry, (goal.x, goal.y)) => {
                global.plan_subgoal(&geometry, costs, (pose.x, pose.y), (goal.x, goal.y), now)
            }
            _ => None,
        };
        let target = match subgoal {
            Some(s) => Some(s.cell),
            None => snap(clamp_cell(goal.x, goal.y)),
        };
        let path_end = subgoal.map_or((goal.x, goal.y), |s| s.world);
        let (Some(start), Some(goal_cell)) = (snap(clamp_cell(pose.x, pose.y)), target) else {
            self.count(Counter::PlanNoFreeCell);
            return PlanState::NoPath;
        };
        let due = self.last_replan_at.is_none_or(|t| now - t >= self.config.replan_interval_s);
        // After a window shift the planner translates its search by the offset; it starts
        // afresh only when there is none or the goal left the window.
        if recentered
            && let Some(planner) = self.planner.as_mut()
            && let Err(e) = planner.shift_window(map.last_shift(), costs)
        {
            debug!(error = %e, "planner restarts after the window shift");
            self.planner = None;
        }
        let shifted = recentered && self.planner.is_some();
        if self.planner.is_none() {
            match DStarLite::new(geometry, costs, start, goal_cell, self.config.planner) {
                Ok(p) => self.planner = Some(p),
                Err(e) => {
                    warn!(error = %e, "planner could not start");
                    return PlanState::NoPath;
                }
            }
        } else if let Some(planner) = self.planner.as_mut() {
            let updates: Vec<(usize, f32)> =
                changes.iter().map(|&c| (c as usize, costs[c as usize])).collect();
            if let Err(e) = planner.update_costs(&updates) {
                warn!(error = %e, "planner update failed");
                self.planner = None;
                return PlanState::NoPath;
            }
            if planner.goal() != goal_cell && planner.set_goal(goal_cell).is_err() {
                return PlanState::NoPath;
            }
            if planner.start() != start && planner.move_start(start).is_err() {
                return PlanState::NoPath;
            }
        }
        // The frame that shifted the planner leaves the repair to the next one.
        if shifted
            && may_defer
            && let Some(last) = self.follow_last_plan(in_row)
        {
            return last;
        }
        let Some(planner) = self.planner.as_mut() else { return PlanState::NoPath };
        let unfinished = matches!(planner.outcome(), None | Some(PlanOutcome::Incomplete { .. }));
        if due || unfinished {
            planner.compute();
            self.last_replan_at = Some(now);
            self.counters.bump(Counter::Replans);
        }
        match (planner.outcome(), planner.path_world()) {
            (Some(PlanOutcome::Found { cost, .. }), Some(mut path)) => {
                if let Some(last) = path.last_mut() {
                    *last = path_end;
                }
                self.last_plan = Some((cost, path.clone()));
                PlanState::Following { cost, path }
            }
            // The search ran out of this frame's expansion budget and resumes next
            // frame; meanwhile the previous path (world coordinates) stays valid.
            (Some(PlanOutcome::Incomplete { .. }), _) => {
                self.counters.bump(Counter::PlanIncomplete);
                match self.last_plan.clone() {
                    Some((cost, path)) => PlanState::Following { cost, path },
                    None => PlanState::Planning,
                }
            }
            _ => {
                self.count(Counter::PlanNoPath);
                PlanState::NoPath
            }
        }
    }

    fn control(
        &mut self,
        pose: Pose2,
        now: f64,
        plan: &PlanState,
    ) -> Result<VelocityCommand, CoreError> {
        let stop = VelocityCommand::stop(now);
        let (PlanState::Following { path, .. }, Some(goal), Some(map)) =
            (plan, self.goal, self.map.as_ref())
        else {
            self.mppi.reset();
            self.last_cmd = stop;
            return Ok(stop);
        };
        let grid = CostGridRef::new(*map.geometry(), map.fused())?;
        let state = RobotState {
            x: pose.x,
            y: pose.y,
            yaw: pose.yaw,
            v: self.last_cmd.linear_x,
            vy: self.last_cmd.linear_y,
            w: self.last_cmd.angular_z,
        };
        let out = self.mppi.compute(state, &grid, path, (goal.x, goal.y, goal.yaw))?;
        let cmd = VelocityCommand {
            stamp: now,
            linear_x: out.cmd.v,
            linear_y: out.cmd.vy,
            angular_z: out.cmd.w,
        };
        self.last_cmd = cmd;
        Ok(cmd)
    }

    fn maybe_keyframe(
        &mut self,
        frame: &RgbdFrame,
        now: f64,
        sign_texts: Vec<String>,
    ) -> Option<KeyframeRequest> {
        if !self.config.keyframe.enabled {
            return None;
        }
        if let Some(f) = &self.in_flight {
            if now - f.sent_at <= self.config.cloud.query_timeout_s {
                return None;
            }
            let seq = f.seq;
            self.on_query_failed(seq, now, QueryFailure::Timeout);
        }
        if self.last_keyframe_at.is_some_and(|t| now - t < self.config.keyframe.min_interval_s) {
            return None;
        }
        if self.last_failure_at.is_some_and(|t| now - t < self.config.cloud.retry_after_s) {
            return None;
        }
        let jpeg = match keyframe_jpeg(&frame.color, self.config.keyframe.jpeg_quality) {
            Ok(j) => j,
            Err(e) => {
                self.count(Counter::KeyframeEncodeFailures);
                warn!(error = %e, "keyframe JPEG encoding failed");
                return None;
            }
        };
        self.in_flight = Some(InFlight { seq: frame.header.seq, sent_at: now });
        self.last_keyframe_at = Some(now);
        self.count(Counter::KeyframesSent);
        Some(KeyframeRequest {
            robot_id: self.config.robot_id.clone(),
            seq: frame.header.seq,
            stamp: frame.header.stamp,
            jpeg,
            previous_labels: self.previous_labels.clone(),
            annotations: frame.annotations.clone(),
            sign_texts,
        })
    }

    /// Age of the report in use at `now`.
    pub fn report_age(&self, now: f64) -> Option<f64> {
        self.report.as_ref().map(|r| (now - r.received_at).max(0.0))
    }

    pub fn report_stale(&self, now: f64) -> bool {
        self.report_age(now).is_some_and(|a| a > self.config.cloud.stale_after_s)
    }

    /// Whether a keyframe query is waiting for its answer.
    pub fn query_in_flight(&self) -> Option<u64> {
        self.in_flight.as_ref().map(|f| f.seq)
    }

    /// The status at `now`, with a summary of the map (one pass over the grid: call it
    /// at the status rate, not per frame).
    pub fn status(&self, now: f64) -> EdgeStatus {
        EdgeStatus {
            robot_id: self.config.robot_id.clone(),
            stamp: now,
            frame_rate_hz: self.frame_rate.rate(now),
            costmap_rate_hz: self.costmap_rate.rate(now),
            stage_ms: self.stage_ms.clone(),
            cloud_link: self.cloud_link,
            report_age_s: self.report_age(now),
            report_keyframe_seq: self.report.as_ref().map(|r| r.report.keyframe_seq),
            report_stale: self.report_stale(now),
            counters: self.counters_with_frames(),
            map: self.map.as_ref().map(summarize),
        }
    }

    /// The counters by name plus `frames_processed` (frames that went through the whole
    /// pipeline).
    fn counters_with_frames(&self) -> BTreeMap<String, u64> {
        let mut counters = self.counters.by_name();
        counters.insert(Counter::FramesProcessed.name().into(), self.frames);
        counters
    }

    pub fn active_hazards(&self, now: f64) -> ActiveHazards {
        ActiveHazards {
            robot_id: self.config.robot_id.clone(),
            stamp: now,
            report: self.report.as_ref().map(|r| r.report.clone()),
            report_age_s: self.report_age(now),
            stale: self.report_stale(now),
        }
    }

    /// The counters by metric name (without `frames_processed`).
    pub fn counters(&self) -> BTreeMap<String, u64> {
        self.counters.by_name()
    }

    /// One counter's value; `frames_processed` included.
    pub fn counter(&self, counter: Counter) -> u64 {
        match counter {
            Counter::FramesProcessed => self.frames,
            other => self.counters.get(other),
        }
    }

    /// The robot's last planar pose seen in a frame is carried by cost maps; this is the
    /// last command sent.
    pub fn last_command(&self) -> VelocityCommand {
        self.last_cmd
    }
}
