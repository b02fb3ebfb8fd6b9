//! Helpers for driving the edge node in-process: small frames and reports, a node on a
//! manual clock, and finders over the actions it returns.

#![allow(dead_code)]

use std::sync::Arc;
use std::time::Duration;

use lac_edge::core::{Clock, EdgeConfig, EdgeCore, ManualClock};
use lac_edge::node::{Action, EdgeNode, Input, NodeConfig, Periods, StatusShare, Topic};
use lac_edge::perceive::LabelImageSegmenter;
use lac_shared::{
    CameraIntrinsics, ColorImage, DepthImage, FrameHeader, Hazard, HazardReport, InstanceLabel,
    LabelImage, Limits, Pose3, RgbdFrame,
};

pub fn ms(n: u64) -> Duration {
    Duration::from_millis(n)
}

/// Width and height of the test frames.
pub const FRAME_SIZE: (u32, u32) = (32, 24);

/// A 32x24 frame of a wall 1.5 m ahead, at the origin, with an all-background label image.
pub fn frame(robot_id: &str, seq: u64, stamp: f64) -> RgbdFrame {
    frame_with_labels(robot_id, seq, stamp, Some(labels_all(0, &[])))
}

/// A 32x24 frame of a wall 1.5 m ahead, at the origin, carrying `labels`.
pub fn frame_with_labels(
    robot_id: &str,
    seq: u64,
    stamp: f64,
    labels: Option<LabelImage>,
) -> RgbdFrame {
    let (w, h) = FRAME_SIZE;
    // Optical frame (z forward, x right, y down) to base (x forward, z up).
    let camera_to_base = Pose3 { translation: [0.2, 0.0, 0.4], rotation: [0.5, -0.5, 0.5, -0.5] };
    RgbdFrame {
        header: FrameHeader {
            robot_id: robot_id.into(),
            seq,
            stamp,
            intrinsics: CameraIntrinsics::from_hfov(w, h, 1.2),
            camera_to_base,
            base_in_world: Pose3::from_xyz_yaw(0.0, 0.0, 0.0, 0.0),
        },
        color: ColorImage::rgb8(w, h, vec![120; (w * h * 3) as usize]),
        depth: DepthImage::millimetres(w, h, vec![1500; (w * h) as usize]),
        labels,
        annotations: vec![],
    }
}

/// A label image of the test frame's size with every pixel the instance `id`.
pub fn labels_all(id: u16, names: &[InstanceLabel]) -> LabelImage {
    let (w, h) = FRAME_SIZE;
    LabelImage { width: w, height: h, ids: vec![id; (w * h) as usize], names: names.to_vec() }
}

pub fn frame_bytes(robot_id: &str, seq: u64, stamp: f64) -> Vec<u8> {
    frame(robot_id, seq, stamp).encode().unwrap()
}

pub fn report(seq: u64, label: &str) -> HazardReport {
    HazardReport {
        robot_id: "go1".into(),
        keyframe_seq: seq,
        stamp: 0.0,
        hazards: vec![Hazard::new(label, 2, "may open")],
        source: "test".into(),
        ..Default::default()
    }
}

pub fn small_config() -> EdgeConfig {
    let mut c = EdgeConfig::default();
    c.map.width = 80;
    c.map.height = 80;
    c.controller.samples = 64;
    c.controller.steps = 8;
    c.cloud.query_timeout_s = 5.0;
    c.cloud.retry_after_s = 2.0;
    c.cloud.stale_after_s = 10.0;
    c
}

pub fn periods() -> Periods {
    Periods { status: ms(1000), snapshot: Some(ms(5000)), summary: Some(ms(10_000)) }
}

/// A node and the manual clock it runs on (starting at 100 s).
pub struct Harness {
    pub node: EdgeNode,
    pub clock: Arc<ManualClock>,
}

impl Harness {
    pub fn new(config: EdgeConfig, periods: Periods) -> Self {
        let clock = Arc::new(ManualClock::new(Duration::from_secs(100)));
        let core =
            EdgeCore::with_clock(config, Box::new(LabelImageSegmenter::new()), clock.clone())
                .unwrap();
        let started = clock.now();
        let node = EdgeNode::new(core, NodeConfig::new(Limits::default(), periods), started);
        Self { node, clock }
    }

    pub fn default() -> Self {
        Self::new(small_config(), periods())
    }

    /// A frame arriving now; the actions, then the outputs reported as sent.
    pub fn frame(&mut self, seq: u64, stamp: f64) -> Vec<Action> {
        let bytes = frame_bytes("go1", seq, stamp);
        let now = self.clock.now();
        let actions =
            self.node.handle(Input::Frame { payload: &bytes, arrived_at: now, dropped_before: 0 });
        self.node.handle(Input::ActionsDone);
        actions
    }

    /// The clock reading now.
    pub fn now(&self) -> Duration {
        self.clock.now()
    }

    pub fn counter(&self, name: &str) -> u64 {
        self.node.status().counters.get(name).copied().unwrap_or(0)
    }
}

pub fn published(actions: &[Action], topic: Topic) -> Option<&[u8]> {
    actions.iter().find_map(|a| match a {
        Action::Publish { topic: t, payload } if *t == topic => Some(payload.as_slice()),
        _ => None,
    })
}

pub fn topics(actions: &[Action]) -> Vec<Topic> {
    actions
        .iter()
        .filter_map(|a| match a {
            Action::Publish { topic, .. } => Some(*topic),
            _ => None,
        })
        .collect()
}

pub fn keyframe_query(actions: &[Action]) -> Option<u64> {
    actions.iter().find_map(|a| match a {
        Action::SendKeyframeQuery { seq, .. } => Some(*seq),
        _ => None,
    })
}

pub fn shared_status(actions: &[Action]) -> Option<&StatusShare> {
    actions.iter().find_map(|a| match a {
        Action::ShareStatus(share) => Some(share.as_ref()),
        _ => None,
    })
}

/// A core on `engine` heading for `goal`, with a level-3 "wet floor" hazard on every cell
/// whose centre lies within one of the `discs` (`(x, y, radius)`, metres).
pub fn core_with_hazard_discs(
    config: EdgeConfig,
    mut engine: lac_edge::map::CostMapEngine,
    discs: &[(f64, f64, f64)],
    goal: (f64, f64),
) -> EdgeCore {
    let g = *engine.geometry();
    let mut hazard = Vec::new();
    for y in 0..g.height {
        for x in 0..g.width {
            let (wx, wy) = g.cell_center(x, y);
            if discs.iter().any(|&(cx, cy, r)| (wx - cx).hypot(wy - cy) <= r) {
                hazard.push((g.index(x, y), 3u8, 0u16));
            }
        }
    }
    engine.labels_mut().intern("wet floor");
    engine.set_hazard_cells(&hazard).expect("cells inside the window");
    let mut core = EdgeCore::new(config, Box::new(LabelImageSegmenter::new())).expect("a config");
    core.install_map(engine);
    core.set_goal(lac_shared::Goal { x: goal.0, y: goal.1, yaw: None });
    core
}

/// A core configuration for driving tests: a `size` x `size` rolling window that recentres
/// past `recenter_distance_m`, no online obstacles, no keyframes, and a one-thread MPPI of
/// `samples` x `steps`.
pub fn rolling_window_config(
    size: usize,
    recenter_distance_m: f64,
    (samples, steps): (usize, usize),
) -> EdgeConfig {
    let mut config = EdgeConfig::default();
    config.map.width = size;
    config.map.height = size;
    config.map.recenter_distance_m = recenter_distance_m;
    config.map.obstacle.online = false;
    config.keyframe.enabled = false;
    config.controller.samples = samples;
    config.controller.steps = steps;
    config.controller.threads = 1;
    config
}
