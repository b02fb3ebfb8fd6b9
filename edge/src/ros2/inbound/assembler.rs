//! The frame assembler: colour and depth images paired by stamp, posed from TF (or
//! odometry) at the colour stamp and given the latest camera info's intrinsics; frames
//! come out in stamp order once everything they need has arrived.

use std::collections::VecDeque;

use lac_shared::ros2::msgs::builtin_interfaces::Time;
use lac_shared::ros2::msgs::geometry_msgs::{Pose, Transform};
use lac_shared::ros2::msgs::nav_msgs::Odometry;
use lac_shared::ros2::msgs::sensor_msgs::{CameraInfo, CompressedImage, Image};
use lac_shared::ros2::msgs::tf2_msgs::TFMessage;
use lac_shared::{CameraIntrinsics, ColorImage, DepthImage, FrameHeader, Pose3, RgbdFrame};

use super::config::{AssemblerConfig, PoseSource};
use super::counters::AssemblerCounters;
use super::error::InboundError;
use super::images::{color_from_compressed, color_from_image, depth_from_image};
use super::tf_buffer::{LookupError, TfBuffer};

/// Frame names of the odometry source's one-edge tree.
const ODOM_WORLD: &str = "odometry world";
const ODOM_BASE: &str = "odometry base";

/// One ROS 2 message the assembler takes, by the role of its topic. Each is moved into
/// `push` once, so the covariance-carrying odometry variant stays unboxed.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum InboundMessage {
    Color(Image),
    CompressedColor(CompressedImage),
    Depth(Image),
    CameraInfo(CameraInfo),
    Tf(TFMessage),
    TfStatic(TFMessage),
    Odometry(Odometry),
}

/// Seconds of a ROS time stamp.
pub fn stamp_seconds(t: &Time) -> f64 {
    f64::from(t.sec) + f64::from(t.nanosec) * 1e-9
}

#[derive(Debug, Clone)]
struct Colour {
    stamp: f64,
    frame_id: String,
    image: ColorImage,
}

#[derive(Debug, Clone)]
struct Depth {
    stamp: f64,
    image: DepthImage,
}

#[derive(Debug, Clone)]
struct Pair {
    colour: Colour,
    depth: Depth,
}

#[derive(Debug, Clone, Copy)]
struct Intrinsics {
    k: CameraIntrinsics,
}

/// Why a pair is dropped: the counter it goes to.
#[derive(Debug, Clone, Copy)]
enum DropReason {
    NoPose,
    NoCameraInfo,
    BadEncoding,
}

impl DropReason {
    fn count(self, counters: &mut AssemblerCounters) {
        match self {
            DropReason::NoPose => counters.no_pose += 1,
            DropReason::NoCameraInfo => counters.no_camera_info += 1,
            DropReason::BadEncoding => counters.bad_encoding += 1,
        }
    }
}

enum Resolve {
    /// Intrinsics, camera -> base, base -> world.
    Ready(CameraIntrinsics, Pose3, Pose3),
    Wait,
    Drop(DropReason),
}

/// Turns ROS 2 sensor messages into posed [`RgbdFrame`]s.
#[derive(Debug, Clone)]
pub struct FrameAssembler {
    config: AssemblerConfig,
    colours: VecDeque<Colour>,
    depths: VecDeque<Depth>,
    pairs: VecDeque<Pair>,
    camera: Option<Intrinsics>,
    tf: TfBuffer,
    odometry: TfBuffer,
    last_emitted: Option<f64>,
    next_seq: u64,
    counters: AssemblerCounters,
}

fn pose_from_transform(t: &Transform) -> Pose3 {
    let q = &t.rotation;
    Pose3 {
        translation: [t.translation.x, t.translation.y, t.translation.z],
        rotation: [q.w, q.x, q.y, q.z],
    }
}

fn pose_from_pose(p: &Pose) -> Pose3 {
    let q = &p.orientation;
    Pose3 {
        translation: [p.position.x, p.position.y, p.position.z],
        rotation: [q.w, q.x, q.y, q.z],
    }
}

/// A quaternion normalised when it is within 1 % of unit length (ROS publishers often
/// round), else an error.
fn checked_pose(mut pose: Pose3) -> Result<Pose3, String> {
    if pose.translation.iter().chain(&pose.rotation).any(|v| !v.is_finite()) {
        return Err(format!("non-finite value in {pose:?}"));
    }
    let norm = pose.rotation.iter().map(|v| v * v).sum::<f64>().sqrt();
    if (norm - 1.0).abs() > 0.01 {
        return Err(format!("quaternion {:?} has norm {norm}", pose.rotation));
    }
    pose.rotation = pose.rotation.map(|v| v / norm);
    Ok(pose)
}

fn intrinsics_from(info: &CameraInfo) -> Result<CameraIntrinsics, String> {
    let [fx, _, cx, _, fy, cy, ..] = info.k;
    if info.width == 0 || info.height == 0 {
        return Err(format!("size {}x{}", info.width, info.height));
    }
    for (name, v) in [("k[0] (fx)", fx), ("k[4] (fy)", fy)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(format!("{name} = {v} must be > 0"));
        }
    }
    for (name, v) in [("k[2] (cx)", cx), ("k[5] (cy)", cy)] {
        if !v.is_finite() {
            return Err(format!("{name} = {v} is not finite"));
        }
    }
    Ok(CameraIntrinsics { width: info.width, height: info.height, fx, fy, cx, cy })
}

impl FrameAssembler {
    pub fn new(config: AssemblerConfig) -> Result<Self, InboundError> {
        config.validate().map_err(InboundError::Config)?;
        Ok(Self {
            tf: TfBuffer::new(config.tf_buffer_s),
            odometry: TfBuffer::new(config.tf_buffer_s),
            config,
            colours: VecDeque::new(),
            depths: VecDeque::new(),
            pairs: VecDeque::new(),
            camera: None,
            last_emitted: None,
            next_seq: 0,
            counters: AssemblerCounters::default(),
        })
    }

    pub fn config(&self) -> &AssemblerConfig {
        &self.config
    }

    /// What was completed and dropped so far.
    pub fn counters(&self) -> AssemblerCounters {
        self.counters
    }

    /// Images and pairs waiting.
    pub fn pending(&self) -> usize {
        self.colours.len() + self.depths.len() + self.pairs.len()
    }

    /// The message for `topic` decoded from CDR, if the topic is one of the configured ones
    /// (`type_name` picks raw or compressed colour). Unknown topics give `Ok(None)`.
    pub fn decode(
        &self,
        topic: &str,
        type_name: &str,
        cdr: &[u8],
    ) -> Result<Option<InboundMessage>, lac_shared::ros2::CdrError> {
        use lac_shared::ros2::decode;
        let c = &self.config;
        let message = if topic == c.color_topic {
            if type_name.ends_with("CompressedImage") {
                InboundMessage::CompressedColor(decode(cdr)?)
            } else {
                InboundMessage::Color(decode(cdr)?)
            }
        } else if topic == c.depth_topic {
            InboundMessage::Depth(decode(cdr)?)
        } else if topic == c.camera_info_topic {
            InboundMessage::CameraInfo(decode(cdr)?)
        } else if topic == c.tf_topic && matches!(c.pose, PoseSource::Tf { .. }) {
            InboundMessage::Tf(decode(cdr)?)
        } else if topic == c.tf_static_topic && matches!(c.pose, PoseSource::Tf { .. }) {
            InboundMessage::TfStatic(decode(cdr)?)
        } else if topic == c.odometry_topic && matches!(c.pose, PoseSource::Odometry { .. }) {
            InboundMessage::Odometry(decode(cdr)?)
        } else {
            return Ok(None);
        };
        Ok(Some(message))
    }

    /// Takes one message; returns the frames it completed, in stamp order. A message that
    /// cannot be used is counted and returned as an error; the assembler carries on.
    pub fn push(&mut self, msg: InboundMessage) -> Result<Vec<RgbdFrame>, InboundError> {
        let max_side = self.config.max_image_side;
        let bad_image = |what: &'static str, stamp: f64| {
            move |reason: String| InboundError::BadImage { what, stamp, reason }
        };
        let result = match msg {
            InboundMessage::Color(image) => {
                let stamp = stamp_seconds(&image.header.stamp);
                color_from_image(&image, max_side)
                    .map_err(bad_image("colour image", stamp))
                    .map(|c| self.add_colour(stamp, image.header.frame_id, c))
            }
            InboundMessage::CompressedColor(image) => {
                let stamp = stamp_seconds(&image.header.stamp);
                color_from_compressed(&image, max_side)
                    .map_err(bad_image("compressed colour image", stamp))
                    .map(|c| self.add_colour(stamp, image.header.frame_id, c))
            }
            InboundMessage::Depth(image) => {
                let stamp = stamp_seconds(&image.header.stamp);
                depth_from_image(&image, max_side)
                    .map_err(bad_image("depth image", stamp))
                    .map(|d| self.add_depth(stamp, d))
            }
            InboundMessage::CameraInfo(info) => {
                let stamp = stamp_seconds(&info.header.stamp);
                match intrinsics_from(&info) {
                    Ok(k) => {
                        self.camera = Some(Intrinsics { k });
                        Ok(())
                    }
                    Err(reason) => {
                        self.counters.bad_pose += 1;
                        return Err(InboundError::BadCameraInfo { stamp, reason });
                    }
                }
            }
            InboundMessage::Tf(tf) => self.add_transforms(&tf, false),
            InboundMessage::TfStatic(tf) => self.add_transforms(&tf, true),
            InboundMessage::Odometry(odom) => {
                let stamp = stamp_seconds(&odom.header.stamp);
                match checked_pose(pose_from_pose(&odom.pose.pose)) {
                    Ok(pose) => {
                        self.odometry.add(ODOM_WORLD, ODOM_BASE, stamp, pose);
                        Ok(())
                    }
                    Err(reason) => {
                        self.counters.bad_pose += 1;
                        return Err(InboundError::BadPose {
                            what: "odometry",
                            parent: odom.header.frame_id,
                            child: odom.child_frame_id,
                            stamp,
                            reason,
                        });
                    }
                }
            }
        };
        if let Err(e) = result {
            if matches!(e, InboundError::BadImage { .. }) {
                self.counters.bad_encoding += 1;
            }
            return Err(e);
        }
        self.pair();
        Ok(self.emit())
    }

    /// Ends the stream: every image and pair still waiting is dropped and counted.
    pub fn finish(&mut self) -> Vec<RgbdFrame> {
        let frames = self.emit();
        self.counters.unpaired += (self.colours.len() + self.depths.len()) as u64;
        self.colours.clear();
        self.depths.clear();
        for _ in 0..self.pairs.len() {
            self.drop_front_pair();
        }
        frames
    }

    fn is_stale(&mut self, stamp: f64) -> bool {
        let stale = self.last_emitted.is_some_and(|t| stamp <= t);
        if stale {
            self.counters.stale += 1;
        }
        stale
    }

    fn add_colour(&mut self, stamp: f64, frame_id: String, image: ColorImage) {
        if self.is_stale(stamp) {
            return;
        }
        let at = self.colours.partition_point(|c| c.stamp <= stamp);
        self.colours.insert(at, Colour { stamp, frame_id, image });
        while self.colours.len() > self.config.max_pending {
            self.colours.pop_front();
            self.counters.unpaired += 1;
        }
    }

    fn add_depth(&mut self, stamp: f64, image: DepthImage) {
        if self.is_stale(stamp) {
            return;
        }
        let at = self.depths.partition_point(|d| d.stamp <= stamp);
        self.depths.insert(at, Depth { stamp, image });
        while self.depths.len() > self.config.max_pending {
            self.depths.pop_front();
            self.counters.unpaired += 1;
        }
    }

    fn add_transforms(&mut self, tf: &TFMessage, is_static: bool) -> Result<(), InboundError> {
        let mut first_error = None;
        for t in &tf.transforms {
            let stamp = stamp_seconds(&t.header.stamp);
            match checked_pose(pose_from_transform(&t.transform)) {
                Ok(pose) if is_static => {
                    self.tf.set_static(&t.header.frame_id, &t.child_frame_id, pose)
                }
                Ok(pose) => self.tf.add(&t.header.frame_id, &t.child_frame_id, stamp, pose),
                Err(reason) => {
                    self.counters.bad_pose += 1;
                    first_error.get_or_insert(InboundError::BadPose {
                        what: if is_static { "static transform" } else { "transform" },
                        parent: t.header.frame_id.clone(),
                        child: t.child_frame_id.clone(),
                        stamp,
                        reason,
                    });
                }
            }
        }
        // The good transforms of a message are kept; the first bad one is reported.
        match first_error {
            Some(e) => {
                self.pair();
                Err(e)
            }
            None => Ok(()),
        }
    }

    /// Pairs the oldest colour and depth images while their stamps are within the
    /// tolerance and no closer partner is waiting; images too old for any partner drop.
    fn pair(&mut self) {
        let tol = self.config.pair_tolerance_s;
        while let (Some(c), Some(d)) = (self.colours.front(), self.depths.front()) {
            let (cs, ds) = (c.stamp, d.stamp);
            let closer_depth =
                self.depths.get(1).is_some_and(|d2| (d2.stamp - cs).abs() < (ds - cs).abs());
            let closer_colour =
                self.colours.get(1).is_some_and(|c2| (c2.stamp - ds).abs() < (cs - ds).abs());
            if ds < cs - tol || closer_depth {
                self.depths.pop_front();
                self.counters.unpaired += 1;
            } else if cs < ds - tol || closer_colour {
                self.colours.pop_front();
                self.counters.unpaired += 1;
            } else if let (Some(colour), Some(depth)) =
                (self.colours.pop_front(), self.depths.pop_front())
            {
                let at = self.pairs.partition_point(|p| p.colour.stamp <= colour.stamp);
                self.pairs.insert(at, Pair { colour, depth });
            }
        }
        while self.pairs.len() > self.config.max_pending {
            self.drop_front_pair();
        }
    }

    fn drop_front_pair(&mut self) {
        if let Some(pair) = self.pairs.pop_front() {
            let reason = match self.resolve(&pair) {
                Resolve::Drop(reason) => reason,
                _ if self.camera.is_none() => DropReason::NoCameraInfo,
                _ => DropReason::NoPose,
            };
            reason.count(&mut self.counters);
        }
    }

    fn emit(&mut self) -> Vec<RgbdFrame> {
        let mut frames = Vec::new();
        while let Some(pair) = self.pairs.front() {
            if self.last_emitted.is_some_and(|t| pair.colour.stamp <= t) {
                self.pairs.pop_front();
                self.counters.stale += 1;
                continue;
            }
            match self.resolve(pair) {
                Resolve::Wait => break,
                Resolve::Drop(reason) => {
                    self.pairs.pop_front();
                    reason.count(&mut self.counters);
                }
                Resolve::Ready(intrinsics, camera_to_base, base_in_world) => {
                    let Some(pair) = self.pairs.pop_front() else { break };
                    self.last_emitted = Some(pair.colour.stamp);
                    frames.push(RgbdFrame {
                        header: FrameHeader {
                            robot_id: self.config.robot_id.clone(),
                            seq: self.next_seq,
                            stamp: pair.colour.stamp,
                            intrinsics,
                            camera_to_base,
                            base_in_world,
                        },
                        color: pair.colour.image,
                        depth: pair.depth.image,
                        labels: None,
                        annotations: Vec::new(),
                    });
                    self.next_seq += 1;
                    self.counters.frames += 1;
                }
            }
        }
        // Images that can no longer follow the last frame emitted.
        if let Some(t) = self.last_emitted {
            let before = self.colours.len() + self.depths.len();
            self.colours.retain(|c| c.stamp > t);
            self.depths.retain(|d| d.stamp > t);
            self.counters.stale += (before - self.colours.len() - self.depths.len()) as u64;
        }
        frames
    }

    fn pose_at(&self, pair: &Pair) -> Result<(Pose3, Pose3), LookupError> {
        let stamp = pair.colour.stamp;
        match &self.config.pose {
            PoseSource::Tf { world_frame, base_frame, camera_frame } => {
                let camera = camera_frame.as_deref().unwrap_or(&pair.colour.frame_id);
                let base_in_world = self.tf.lookup(world_frame, base_frame, stamp)?;
                let camera_to_base = self.tf.lookup(base_frame, camera, stamp)?;
                Ok((camera_to_base, base_in_world))
            }
            PoseSource::Odometry { camera_to_base } => {
                let base_in_world = self.odometry.lookup(ODOM_WORLD, ODOM_BASE, stamp)?;
                Ok((*camera_to_base, base_in_world))
            }
        }
    }

    fn resolve(&self, pair: &Pair) -> Resolve {
        let Some(camera) = self.camera else { return Resolve::Wait };
        let (c, d) = (&pair.colour.image, &pair.depth.image);
        if (c.width, c.height) != (d.width, d.height) {
            return Resolve::Drop(DropReason::BadEncoding);
        }
        if (camera.k.width, camera.k.height) != (c.width, c.height) {
            return Resolve::Drop(DropReason::NoCameraInfo);
        }
        let (camera_to_base, base_in_world) = match self.pose_at(pair) {
            Ok(poses) => poses,
            Err(LookupError::NotYet(_)) => return Resolve::Wait,
            Err(LookupError::Past(_)) => return Resolve::Drop(DropReason::NoPose),
        };
        Resolve::Ready(camera.k, camera_to_base, base_in_world)
    }
}
