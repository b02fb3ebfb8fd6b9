//! The ROS 2 inputs: subscriptions to camera, depth, camera info, pose (TF or odometry)
//! and goals. Samples are decoded from CDR where they arrive, images and poses go through
//! one frame assembler, and each finished frame is left in the latest-frame slot for the
//! core loop. Undecodable samples and rejected messages are counted by topic role.

use std::collections::BTreeMap;
use std::sync::mpsc::Sender;
use std::sync::{Arc, Mutex};

use lac_edge::core::Clock;
use lac_edge::monotonic::MonotonicClock;
use lac_edge::node::LatestSlot;
use lac_edge::ros2::inbound::{AssemblerCounters, FrameAssembler, InboundMessage};
use lac_edge::ros2::outbound::goal_from_pose;
use lac_shared::process::WarnThrottle;
use lac_shared::ros2::decode;
use lac_shared::ros2::msgs::geometry_msgs::PoseStamped;
use lac_shared::ros2::msgs::nav_msgs::Odometry;
use lac_shared::ros2::msgs::sensor_msgs::{CameraInfo, CompressedImage, Image};
use lac_shared::ros2::msgs::tf2_msgs::TFMessage;
use tracing::warn;

use super::config::{PoseSourceKind, Ros2Config};
use super::endpoints::Ros2Node;
use crate::run::events::{DecodedArrived, Event};

/// What the ROS 2 inputs counted, shared with the core loop's status.
#[derive(Debug, Default)]
pub struct InboundCounters {
    /// Samples that did not decode as their topic's type, by role.
    pub bad_cdr: BTreeMap<&'static str, u64>,
    /// Goals refused (wrong frame, non-finite).
    pub goals_rejected: u64,
    /// Goals taken.
    pub goals: u64,
    /// The assembler's own counts.
    pub assembler: AssemblerCounters,
}

impl InboundCounters {
    /// Flat counter names for the status (`ros2_*`).
    pub fn by_name(&self) -> BTreeMap<String, u64> {
        let a = &self.assembler;
        let mut out = BTreeMap::from([
            ("ros2_frames_assembled".to_owned(), a.frames),
            ("ros2_frames_unpaired".to_owned(), a.unpaired),
            ("ros2_frames_stale".to_owned(), a.stale),
            ("ros2_frames_no_pose".to_owned(), a.no_pose),
            ("ros2_frames_no_camera_info".to_owned(), a.no_camera_info),
            ("ros2_images_bad_encoding".to_owned(), a.bad_encoding),
            ("ros2_poses_bad".to_owned(), a.bad_pose),
            ("ros2_goals".to_owned(), self.goals),
            ("ros2_goals_rejected".to_owned(), self.goals_rejected),
        ]);
        let bad_cdr: u64 = self.bad_cdr.values().sum();
        out.insert("ros2_samples_bad_cdr".to_owned(), bad_cdr);
        for (role, n) in &self.bad_cdr {
            out.insert(format!("ros2_samples_bad_cdr_{role}"), *n);
        }
        out
    }
}

/// State the subscription callbacks share.
struct Shared {
    assembler: Mutex<FrameAssembler>,
    counters: Arc<Mutex<InboundCounters>>,
    frames: Arc<LatestSlot<DecodedArrived>>,
    events: Mutex<Sender<Event>>,
    clock: MonotonicClock,
    warn_limit: Mutex<WarnThrottle>,
}

impl Shared {
    /// `Some(suppressed)` when a warning of `kind` may be logged now.
    fn allow_warning(&self, kind: &str) -> Option<u64> {
        self.warn_limit.lock().ok()?.allow(kind, self.clock.now())
    }

    fn count_bad_cdr(&self, role: &'static str, error: &dyn std::fmt::Display) {
        if let Ok(mut c) = self.counters.lock() {
            *c.bad_cdr.entry(role).or_default() += 1;
        }
        if let Some(suppressed) = self.allow_warning(role) {
            warn!(role, suppressed, error = %error, "ROS 2 sample dropped: bad CDR");
        }
    }

    fn push(&self, msg: InboundMessage) {
        let Ok(mut assembler) = self.assembler.lock() else { return };
        let result = assembler.push(msg);
        let counts = assembler.counters();
        drop(assembler);
        if let Ok(mut c) = self.counters.lock() {
            c.assembler = counts;
        }
        match result {
            Ok(frames) => {
                for frame in frames {
                    let arrived = DecodedArrived { frame: Box::new(frame), at: self.clock.now() };
                    if self.frames.offer(arrived)
                        && let Ok(tx) = self.events.lock()
                    {
                        let _ = tx.send(Event::DecodedFrameReady);
                    }
                }
            }
            Err(e) => {
                if let Some(suppressed) = self.allow_warning("ros2_inbound") {
                    warn!(suppressed, error = %e, "ROS 2 message dropped");
                }
            }
        }
    }

    fn goal(&self, msg: PoseStamped, map_frame: &str) {
        let goal = goal_from_pose(&msg, map_frame);
        let json = goal.as_ref().ok().map(|g| g.to_json());
        match (goal, json) {
            (Ok(_), Some(Ok(bytes))) => {
                if let Ok(mut c) = self.counters.lock() {
                    c.goals += 1;
                }
                if let Ok(tx) = self.events.lock() {
                    let _ = tx.send(Event::Goal(bytes));
                }
            }
            (Err(e), _) => self.reject_goal(&e),
            (_, Some(Err(e))) => self.reject_goal(&e),
            (Ok(_), None) => {}
        }
    }

    fn reject_goal(&self, error: &dyn std::fmt::Display) {
        if let Ok(mut c) = self.counters.lock() {
            c.goals_rejected += 1;
        }
        warn!(error = %error, "ROS 2 goal rejected");
    }
}

/// Decodes `bytes` as `T` and hands the message on, or counts it under `role`.
fn handler<T: lac_shared::ros2::RosMessage + 'static>(
    shared: &Arc<Shared>,
    role: &'static str,
    wrap: fn(T) -> InboundMessage,
) -> impl Fn(&[u8]) + Send + Sync + 'static {
    let shared = shared.clone();
    move |bytes| match decode::<T>(bytes) {
        Ok(msg) => shared.push(wrap(msg)),
        Err(e) => shared.count_bad_cdr(role, &e),
    }
}

/// Subscribes to every configured input topic on `node`; counts go to `counters`.
pub async fn subscribe(
    node: &mut Ros2Node,
    config: &Ros2Config,
    robot_id: &str,
    counters: Arc<Mutex<InboundCounters>>,
    frames: Arc<LatestSlot<DecodedArrived>>,
    events: Sender<Event>,
    clock: MonotonicClock,
) -> anyhow::Result<()> {
    let assembler = FrameAssembler::new(config.assembler(robot_id)?)?;
    let shared = Arc::new(Shared {
        assembler: Mutex::new(assembler),
        counters: counters.clone(),
        frames,
        events: Mutex::new(events),
        clock,
        warn_limit: Mutex::new(WarnThrottle::new(std::time::Duration::from_secs(5))),
    });
    let t = &config.topics;
    match &t.compressed_color {
        Some(topic) => {
            let on = handler::<CompressedImage>(&shared, "color", InboundMessage::CompressedColor);
            node.subscribe::<CompressedImage>(topic, on).await?;
        }
        None => {
            let on = handler::<Image>(&shared, "color", InboundMessage::Color);
            node.subscribe::<Image>(&t.color, on).await?;
        }
    }
    let on = handler::<Image>(&shared, "depth", InboundMessage::Depth);
    node.subscribe::<Image>(&t.depth, on).await?;
    let on = handler::<CameraInfo>(&shared, "camera_info", InboundMessage::CameraInfo);
    node.subscribe::<CameraInfo>(&t.camera_info, on).await?;
    match config.pose.source {
        PoseSourceKind::Tf => {
            let on = handler::<TFMessage>(&shared, "tf", InboundMessage::Tf);
            node.subscribe::<TFMessage>(&t.tf, on).await?;
            let on = handler::<TFMessage>(&shared, "tf_static", InboundMessage::TfStatic);
            node.subscribe::<TFMessage>(&t.tf_static, on).await?;
        }
        PoseSourceKind::Odom => {
            let on = handler::<Odometry>(&shared, "odom", InboundMessage::Odometry);
            node.subscribe::<Odometry>(&t.odom, on).await?;
        }
    }
    if !config.costmap_only {
        let (goals, map_frame) = (shared.clone(), config.map_frame.clone());
        node.subscribe::<PoseStamped>(&t.goal, move |bytes| match decode::<PoseStamped>(bytes) {
            Ok(msg) => goals.goal(msg, &map_frame),
            Err(e) => goals.count_bad_cdr("goal", &e),
        })
        .await?;
    }
    Ok(())
}
