//! One simulated run: the world, the robot, the camera and the edge core in one loop on
//! a virtual clock, with the reasoner's latency modelled in simulated time. The outcome
//! (success, collision, hazard zone entered, timing, events and clearances) comes from
//! the simulation alone; arrival is judged by [`super::success`].

use std::collections::BTreeMap;

use lac_edge::core::{EdgeConfig, EdgeCore, PlanState};
use lac_edge::map::{CostMapEngine, EventGaussian, GridGeometry};
use lac_edge::perceive::LabelImageSegmenter;
use lac_edge::record::{Backpressure, RecordHook, RecorderConfig, numbered_path};
use lac_reason::oracle::{ModelledLatency, SceneOracle};
use lac_shared::{Goal, HazardReport};
use rand::{SeedableRng, rngs::SmallRng};
use serde::{Deserialize, Serialize};

use super::e2map::{E2MapConfig, event_gaussians, prebuilt_map};
use super::method::Method;
use super::success::{GoalDistances, SuccessRule, arrived};
use crate::collision::{clearance_to, is_obstacle};
use crate::geom::PlanarPose;
use crate::perception::{HazardScore, PerceptionProfile, RunPerception};
use crate::render::{CameraConfig, DEFAULT_CAMERA_RATE_HZ, Renderer};
use crate::scenario::Scenario;
use crate::stepper::{
    CollisionInfo, DEFAULT_PHYSICS_DT_S, EventRecord, HazardZoneEntry, StepperSettings,
    WorldStepper,
};

/// Settings shared by every run of an experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunConfig {
    pub edge: EdgeConfig,
    pub camera: CameraConfig,
    pub camera_rate_hz: f64,
    pub physics_dt_s: f64,
    /// Modelled VLM cycle (reasoner + evaluator) in simulated seconds, with uniform jitter.
    pub vlm_latency_s: f64,
    pub vlm_jitter_s: f64,
    pub e2map: E2MapConfig,
    /// Frames kept for the LaC picture strip.
    pub strip_frames: usize,
    /// A hazard encounter: footprint clearance to a hazard object below this.
    pub encounter_clearance_m: f64,
    /// Errors of the simulated VLM, segmenter, depth camera and odometry.
    pub perception: PerceptionProfile,
    /// Record each run to this MCAP file (`--record`; run k > 0 to `<stem>_run<k>.mcap`).
    #[serde(skip)]
    pub record: Option<std::path::PathBuf>,
}

impl Default for RunConfig {
    fn default() -> Self {
        let mut edge = EdgeConfig::default();
        edge.map.width = 240;
        edge.map.height = 240;
        edge.map.recenter_distance_m = 3.0;
        edge.costmap_every_n_frames = u32::MAX;
        edge.controller.threads = 1;
        // One controller call per camera frame: the rollout step is the frame period.
        edge.controller.dt = 0.1;
        edge.controller.steps = 28;
        Self {
            edge,
            camera: CameraConfig::default(),
            camera_rate_hz: DEFAULT_CAMERA_RATE_HZ,
            physics_dt_s: DEFAULT_PHYSICS_DT_S,
            vlm_latency_s: 4.0,
            vlm_jitter_s: 0.5,
            e2map: E2MapConfig::default(),
            strip_frames: 4,
            encounter_clearance_m: 0.15,
            perception: PerceptionProfile::perfect(),
            record: None,
        }
    }
}

/// The record of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    pub scenario: String,
    pub route: String,
    pub method: Method,
    pub run: usize,
    pub seed: u64,
    pub success: bool,
    pub collision: Option<CollisionInfo>,
    /// The hazard zone the robot entered after being warned (a failure, like a collision).
    pub entered_hazard_zone: Option<HazardZoneEntry>,
    pub timed_out: bool,
    /// The edge stopped at the goal as its drifting odometry placed it, but the true pose
    /// is outside the goal tolerance. A success under [`SuccessRule::BelievedPose`] (the
    /// rule when odometry drifts), reported so the localisation error stays visible.
    #[serde(default)]
    pub stopped_off_goal: bool,
    /// The pose arrival was judged on: `true_pose`, or `believed_pose` when the edge's
    /// odometry drifts.
    #[serde(default)]
    pub success_rule: SuccessRule,
    /// Where the run ended: true and believed distance to the goal, localisation error.
    #[serde(default)]
    pub goal_distance: GoalDistances,
    pub time_s: f64,
    pub path_length_m: f64,
    /// Smallest footprint clearance to each hazard object (objects that events move).
    pub min_clearance_m: BTreeMap<String, f64>,
    pub hazard_encounters: usize,
    /// (name, time) of every fired event, in firing order.
    pub events: Vec<(String, f64)>,
    /// Every fired event with where the robot was and its clearances to what the event
    /// changed: at the firing, after it and over the whole run.
    pub fired_events: Vec<EventRecord>,
    pub keyframes: u64,
    pub reports: u64,
    /// The keyframes' reported hazards against ground truth, and the profile used.
    #[serde(default)]
    pub perception: HazardScore,
    /// Experience Gaussians this run added (learning methods).
    pub experience_added: usize,
    #[serde(skip)]
    pub trajectory: Vec<(f64, f64)>,
    #[serde(skip)]
    pub strip: Vec<StripFrame>,
    #[serde(skip)]
    pub final_map: Option<MapLayers>,
}

/// One camera frame for the picture strip: RGB, hazard mask and the report in use.
#[derive(Debug, Clone, PartialEq)]
pub struct StripFrame {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
    pub hazard_mask: Vec<bool>,
    pub time_s: f64,
    pub hazards: Vec<(String, u8)>,
    pub reasoning: String,
}

/// The final map of a run, for pictures and files.
#[derive(Debug, Clone, PartialEq)]
pub struct MapLayers {
    pub geometry: GridGeometry,
    pub anxiety: Vec<f32>,
    pub obstacle: Vec<f32>,
    pub hazard_cost: Vec<f32>,
    pub experience: Vec<f32>,
    pub fused: Vec<f32>,
    pub known: Vec<bool>,
}

impl MapLayers {
    fn of(map: &CostMapEngine) -> Self {
        let g = *map.geometry();
        Self {
            geometry: g,
            anxiety: map.anxiety_levels_f32(),
            obstacle: map.obstacle_f32(),
            hazard_cost: map.hazard_cost().to_vec(),
            experience: map.experience().values().to_vec(),
            fused: map.fused().to_vec(),
            known: (0..g.len()).map(|i| map.known(i)).collect(),
        }
    }
}

/// What one run needs.
pub struct RunSpec<'a> {
    pub scenario: &'a Scenario,
    pub route: usize,
    pub method: Method,
    pub run: usize,
    pub seed: u64,
}

/// Objects that an event moves, shows or changes: the scenario's hazards.
pub fn hazard_objects(scenario: &Scenario) -> Vec<usize> {
    let mut out: Vec<usize> = scenario
        .world
        .events()
        .events()
        .iter()
        .flat_map(|e| e.actions.iter().map(|a| a.action.object()))
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// Runs one route once. `experience` carries the posterior between runs of learning methods.
pub fn run_once(
    spec: &RunSpec<'_>,
    config: &RunConfig,
    oracle: &SceneOracle,
    experience: &mut Vec<EventGaussian>,
) -> anyhow::Result<RunResult> {
    let scenario = spec.scenario;
    // The edge answers every frame, so its latest command holds until the next one.
    let settings = StepperSettings { physics_dt_s: config.physics_dt_s, cmd_timeout_s: None };
    let mut stepper = WorldStepper::new(scenario, spec.route, settings)?;
    let route = stepper.route().clone();
    let mut camera = config.camera;
    camera.seed = spec.seed;
    let renderer = Renderer::new(camera)?;
    let mut edge = config.edge.clone();
    edge.seed = spec.seed;
    edge.controller.footprint_radius = scenario.robot.radius;
    edge.map.inflation.inscribed_radius_m = scenario.robot.radius;
    edge.map.obstacle.online = spec.method.senses_obstacles();
    edge.keyframe.enabled = spec.method.uses_reasoner();
    spec.method.configure_map(&mut edge.map);
    // A scenario with a floor plan gives it to the edge as a map_server prior, loaded
    // through `[map.obstacle] prior_map_yaml` (E2Map plans on its own prebuilt map).
    let _floor_plan = match &scenario.floor_plan {
        Some(plan) if spec.method != Method::E2Map => {
            let files = FloorPlanFiles::new();
            let yaml = plan.write(
                &scenario.world,
                edge.map.resolution,
                scenario.robot.height,
                &files.stem,
            )?;
            edge.map.obstacle.prior_map_yaml = Some(yaml.display().to_string());
            Some(files)
        }
        _ => None,
    };
    let start = route.start.position();
    let mut core = EdgeCore::new(edge.clone(), Box::new(LabelImageSegmenter::new()))?;
    let mut map = if spec.method == Method::E2Map {
        let prior = prebuilt_map(&scenario.world, edge.map.resolution, scenario.robot.height);
        CostMapEngine::with_geometry(
            edge.map.clone(),
            GridGeometry::centered(
                edge.map.width,
                edge.map.height,
                edge.map.resolution,
                start.x,
                start.y,
            ),
            Some(prior),
        )?
    } else {
        CostMapEngine::new(edge.map.clone(), start.x, start.y)?
    };
    if spec.method.learns_from_events() {
        for e in experience.iter() {
            map.add_event(*e)?;
        }
    }
    core.install_map(map);
    // Virtual time: the loop waits for the recorder rather than drop core inputs.
    let record_to = config.record.as_ref().map(|p| numbered_path(p, spec.run));
    let recorder = RecorderConfig { backpressure: Backpressure::Block, ..Default::default() };
    let mut rec = RecordHook::start(record_to.as_deref(), &core, recorder)?;
    let goal_input = Goal { x: route.goal.x, y: route.goal.y, yaw: None };
    rec.goal(goal_input, stepper.time());
    core.set_goal(goal_input);

    let hazards = hazard_objects(scenario);
    let mut min_clearance: BTreeMap<String, f64> = BTreeMap::new();
    let mut rng = SmallRng::seed_from_u64(spec.seed ^ 0x9e37_79b9_7f4a_7c15);
    let mut perception = RunPerception::new(&config.perception, spec.seed);
    let rule = SuccessRule::for_run(perception.pose_drifts());
    let goal = route.goal;
    // The position the edge was last given (its belief), and whether it stopped there.
    let mut believed = start;
    let (mut stopped, mut true_arrival) = (false, false);
    let mut pending: Vec<(f64, HazardReport)> = Vec::new();
    let frame_period = 1.0 / config.camera_rate_hz;
    let (mut next_frame, mut seq) = (0.0f64, 0u64);
    let mut trajectory = vec![(start.x, start.y)];
    let mut strip: Vec<StripFrame> = Vec::new();
    let mut candidates: Vec<StripFrame> = Vec::new();
    let mut near_missed: Vec<usize> = Vec::new();
    let mut added = 0usize;
    let mut reports = 0u64;
    // The stepper stops counting time-outs once the true pose has been within the goal
    // tolerance; under the believed-pose rule the run goes on, so the limit is checked here.
    while stepper.time() <= route.time_limit_s {
        let t = stepper.time();
        if t + 1e-9 >= next_frame {
            pending.sort_by(|a, b| a.0.total_cmp(&b.0));
            while pending.first().is_some_and(|p| p.0 <= t) {
                let (_, report) = pending.remove(0);
                rec.report(&report, t);
                if core.on_report(report, t).is_ok() {
                    reports += 1;
                }
            }
            let mut rendered = renderer.render_robot(stepper.world(), stepper.robot(), seq);
            stepper.note_camera_view(&rendered);
            perception.degrade_frame(&mut rendered);
            let mut frame = rendered.to_rgbd(&edge.robot_id);
            frame.header.base_in_world = perception.reported_pose(frame.header.base_in_world);
            let [bx, by, _] = frame.header.base_in_world.translation;
            believed = crate::geom::Vec2::new(bx, by);
            frame.header.stamp = t;
            seq += 1;
            let result = core.on_frame(&frame, t);
            rec.frame(&frame, t);
            let out = result?;
            rec.after_frame(&core, t, &out);
            stepper.apply_command(out.cmd, t);
            if let Some(keyframe) = out.keyframe {
                let latency =
                    perception.vlm_latency_s(config.vlm_latency_s, config.vlm_jitter_s, &mut rng);
                let split =
                    ModelledLatency { reasoner_ms: latency * 775.0, evaluator_ms: latency * 225.0 };
                match perception.reason(oracle, &keyframe, split) {
                    Ok(report) => pending.push((t + latency, report)),
                    Err(e) => {
                        rec.keyframe_failed(keyframe.seq, t, &e.to_string());
                        core.on_keyframe_failed(keyframe.seq, t, &e.to_string());
                    }
                }
            }
            if spec.method.uses_reasoner() && !out.masks.is_empty() && config.strip_frames > 0 {
                candidates.push(strip_frame(&frame, &core, t));
            }
            if matches!(out.plan, PlanState::Reached) {
                // With drifting odometry the edge may stop where it only believes the goal is.
                stopped = true;
                break;
            }
            next_frame += frame_period;
        }
        let step = stepper.step();
        let world = stepper.world();
        let pos = stepper.robot().pose().position();
        if trajectory.last().is_none_or(|&(x, y)| (x - pos.x).hypot(y - pos.y) >= 0.02) {
            trajectory.push((pos.x, pos.y));
        }
        for &h in &hazards {
            if let Some(o) = world.object(h)
                && o.visible
            {
                let c = clearance_to(o, pos, scenario.robot.radius);
                let e = min_clearance.entry(o.name.clone()).or_insert(f64::INFINITY);
                *e = e.min(c);
            }
        }
        if let Some(contact) = step.contact {
            if spec.method.learns_from_events() {
                let g = event_gaussians(
                    world,
                    contact.object,
                    pos,
                    config.e2map.collision_emotion,
                    &config.e2map,
                );
                added += g.len();
                experience.extend(g);
            }
            break;
        }
        if let Some(entry) = &step.entered_zone {
            // Learning methods learn from a slip as from a collision.
            if spec.method.learns_from_events()
                && let Some(zone) = world.find(&entry.object)
            {
                let g = event_gaussians(
                    world,
                    zone,
                    pos,
                    config.e2map.collision_emotion,
                    &config.e2map,
                );
                added += g.len();
                experience.extend(g);
            }
            break;
        }
        if spec.method.learns_from_events() {
            for (i, o) in world.objects().iter().enumerate() {
                if is_obstacle(o, scenario.robot.height)
                    && !near_missed.contains(&i)
                    && hazards.contains(&i)
                    && clearance_to(o, pos, scenario.robot.radius)
                        < config.e2map.near_miss_clearance_m
                {
                    near_missed.push(i);
                    let g = event_gaussians(
                        world,
                        i,
                        pos,
                        config.e2map.near_miss_emotion,
                        &config.e2map,
                    );
                    added += g.len();
                    experience.extend(g);
                }
            }
        }
        if step.reached_goal && rule.ends_on_true_arrival() {
            true_arrival = true;
            break;
        }
    }
    if let Some(summary) = rec.finish(&core, stepper.time())? {
        tracing::info!(path = %summary.path.display(), messages = ?summary.messages, "recorded");
    }
    // Keep evenly spaced strip frames.
    if !candidates.is_empty() {
        let n = config.strip_frames.min(candidates.len());
        for k in 0..n {
            strip.push(
                candidates[k * (candidates.len() - 1) / n.max(2).saturating_sub(1).max(1)].clone(),
            );
        }
    }
    let path_length = trajectory.windows(2).map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1)).sum();
    let hazard_encounters =
        min_clearance.values().filter(|&&c| c < config.encounter_clearance_m).count();
    let counters = core.counters();
    let collision = stepper.collisions().first().cloned();
    let entered_hazard_zone = stepper.zone_entry().cloned();
    let failed = collision.is_some() || entered_hazard_zone.is_some();
    let goal_distance = GoalDistances::new(stepper.robot().pose().position(), believed, goal);
    let success = arrived(rule, goal_distance, route.goal_tolerance, stopped, true_arrival);
    let stopped_off_goal = stopped && !route.is_reached(stepper.robot().pose().position());
    Ok(RunResult {
        scenario: scenario.name.clone(),
        route: route.name.clone(),
        method: spec.method,
        run: spec.run,
        seed: spec.seed,
        success: success && !failed,
        timed_out: !success && !failed && !stopped,
        stopped_off_goal,
        success_rule: rule,
        goal_distance,
        collision,
        entered_hazard_zone,
        time_s: stepper.time(),
        path_length_m: path_length,
        min_clearance_m: min_clearance,
        hazard_encounters,
        events: stepper.world().fired_events().iter().map(|e| (e.name.clone(), e.time)).collect(),
        fired_events: stepper.event_records().cloned().collect(),
        keyframes: counters.get("keyframes_sent").copied().unwrap_or(0),
        reports,
        perception: perception.score().clone(),
        experience_added: added,
        trajectory,
        strip,
        final_map: core.map().map(MapLayers::of),
    })
}

/// One run's floor-plan files (`{stem}.pgm`, `{stem}.yaml` in the temporary folder),
/// removed when the run ends.
struct FloorPlanFiles {
    stem: std::path::PathBuf,
}

impl FloorPlanFiles {
    fn new() -> Self {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let name = format!("lac-sim-floor-plan-{}-{n}", std::process::id());
        Self { stem: std::env::temp_dir().join(name) }
    }
}

impl Drop for FloorPlanFiles {
    fn drop(&mut self) {
        for ext in ["pgm", "yaml"] {
            let _ = std::fs::remove_file(self.stem.with_extension(ext));
        }
    }
}

fn strip_frame(frame: &lac_shared::RgbdFrame, core: &EdgeCore, t: f64) -> StripFrame {
    let hazards = core.active_hazards(t);
    let queries = core.hazard_queries();
    let mut seg = LabelImageSegmenter::new();
    let masks = lac_edge::perceive::Segmenter::segment(&mut seg, frame, queries)
        .map(|s| s.masks)
        .unwrap_or_default();
    let n = (frame.color.width * frame.color.height) as usize;
    let mut hazard_mask = vec![false; n];
    for m in &masks {
        for (slot, &v) in hazard_mask.iter_mut().zip(&m.mask) {
            *slot |= v != 0;
        }
    }
    let report = hazards.report.as_ref();
    StripFrame {
        width: frame.color.width,
        height: frame.color.height,
        rgb: frame.color.data.clone(),
        hazard_mask,
        time_s: t,
        hazards: report
            .map(|r| r.hazards.iter().map(|h| (h.label.clone(), h.anxiety)).collect())
            .unwrap_or_default(),
        reasoning: report.map(|r| r.hazard_reasoning.clone()).unwrap_or_default(),
    }
}
