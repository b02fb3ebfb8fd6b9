//! The recorder's writer thread: turns events into ROS 2 CDR messages (JPEG-encoding the
//! colour image) and the exact `/lac/edge_input` postcard messages, and writes them to a
//! chunked, zstd-compressed MCAP file with summary, statistics and indexes.

use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::mpsc::Receiver;
use std::sync::{Arc, Mutex};

use lac_shared::ros2::msgs::RosMessage;
use lac_shared::ros2::msgs::geometry_msgs::{Point, Pose, PoseStamped, Quaternion};
use lac_shared::ros2::msgs::std_msgs::StringMsg;
use lac_shared::ros2::schema::ros2msg_schema_text;
use lac_shared::{Pose3, RgbdFrame};
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, Compression, WriteOptions, Writer};
use serde_json::json;
use tracing::warn;

use super::error::RecordError;
use super::events::{RecordEvent, RecordSetup, RecorderConfig, RobotSideSetup};
use super::input_codec::{
    EDGE_INPUT_FORMAT_VERSION, EDGE_INPUT_MESSAGE_ENCODING, EDGE_INPUT_SCHEMA_ENCODING,
    EDGE_INPUT_SCHEMA_NAME, EDGE_INPUT_SCHEMA_TEXT, RecordedInput, encode_input,
};
use super::map_sample::MapSample;
use super::ros_messages as ros;
use super::topics;
use crate::core::PlanState;
use crate::core::convert::keyframe_jpeg;
use crate::core::replay_input::ReplayInput;
use crate::map::prior_files::PRIOR_YAML_NAME;
use crate::map::{MapSnapshot, PriorMapFiles};
use crate::ros2::outbound::occupancy_grid;

/// What the writer wrote.
#[derive(Debug, Clone, Default)]
pub struct WriterCounts {
    pub messages: BTreeMap<String, u64>,
    pub encode_errors: u64,
}

/// What opens a recording: the `lac_recording` metadata and the set-up attachments.
struct Opening<'a> {
    robot_id: &'a str,
    /// Extra `lac_recording` entries (the fixed ones win on a clash).
    metadata: &'a BTreeMap<String, String>,
    config_json: Option<Vec<u8>>,
    initial_map: Option<&'a MapSnapshot>,
    prior_map: Option<&'a PriorMapFiles>,
}

/// The file side of a recording, owned by the writer thread.
pub struct RecordWriter {
    path: PathBuf,
    mcap: Writer<BufWriter<File>>,
    channels: HashMap<&'static str, u16>,
    sequence: HashMap<u16, u32>,
    jpeg_quality: u8,
    camera_to_base: Option<Pose3>,
    counts: WriterCounts,
}

/// Robot seconds to MCAP nanoseconds (negative and non-finite times become 0).
fn nanos(t: f64) -> u64 {
    if t.is_finite() && t > 0.0 { (t * 1e9).round() as u64 } else { 0 }
}

impl RecordWriter {
    /// Creates the file and writes the header, the `lac_recording` metadata and the
    /// set-up attachments.
    pub fn create(
        path: &Path,
        setup: &RecordSetup,
        config: &RecorderConfig,
    ) -> Result<Self, RecordError> {
        let config_json = serde_json::to_vec_pretty(&setup.config)
            .map_err(|e| RecordError::Setup { what: "edge config", reason: e.to_string() })?;
        let opening = Opening {
            robot_id: &setup.config.robot_id,
            metadata: &BTreeMap::new(),
            config_json: Some(config_json),
            initial_map: setup.initial_map.as_ref(),
            prior_map: setup.prior_map.as_ref(),
        };
        Self::open(path, opening, config)
    }

    /// Creates the file of a robot-side recording: the `lac_recording` metadata (with the
    /// set-up's entries) and no attachments.
    pub fn create_robot_side(
        path: &Path,
        setup: &RobotSideSetup,
        config: &RecorderConfig,
    ) -> Result<Self, RecordError> {
        let mut metadata = setup.metadata.clone();
        metadata.insert("recorded_by".to_owned(), setup.recorded_by.clone());
        let opening = Opening {
            robot_id: &setup.robot_id,
            metadata: &metadata,
            config_json: None,
            initial_map: None,
            prior_map: None,
        };
        Self::open(path, opening, config)
    }

    fn open(
        path: &Path,
        opening: Opening<'_>,
        config: &RecorderConfig,
    ) -> Result<Self, RecordError> {
        let create = |source| RecordError::Create { path: path.to_path_buf(), source };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(create)?;
        }
        let file = File::create(path).map_err(create)?;
        let mcap_err = |source| RecordError::Mcap { path: path.to_path_buf(), source };
        let mut mcap = WriteOptions::new()
            .profile("ros2")
            .library(concat!("lac-edge ", env!("CARGO_PKG_VERSION")))
            .compression(Some(Compression::Zstd))
            .compression_level(config.zstd_level)
            .chunk_size(Some(config.chunk_size))
            .create(BufWriter::new(file))
            .map_err(mcap_err)?;
        let mut metadata = opening.metadata.clone();
        metadata.extend([
            ("format".to_owned(), "lac-recording".to_owned()),
            ("edge_input_topic".to_owned(), topics::EDGE_INPUT.to_owned()),
            ("edge_input_format_version".to_owned(), EDGE_INPUT_FORMAT_VERSION.to_string()),
            ("robot_id".to_owned(), opening.robot_id.to_owned()),
            ("lac_edge_version".to_owned(), env!("CARGO_PKG_VERSION").to_owned()),
        ]);
        mcap.write_metadata(&Metadata { name: topics::RECORDING_METADATA.to_owned(), metadata })
            .map_err(mcap_err)?;
        if let Some(config_json) = opening.config_json {
            mcap.attach(&Attachment {
                log_time: 0,
                create_time: 0,
                name: topics::CONFIG_ATTACHMENT.to_owned(),
                media_type: "application/json".to_owned(),
                data: Cow::Owned(config_json),
            })
            .map_err(mcap_err)?;
        }
        if let Some(prior) = opening.prior_map {
            let image_type = if prior.image_name.ends_with(".png") {
                "image/png"
            } else {
                "image/x-portable-graymap"
            };
            for (name, media_type, data) in [
                (PRIOR_YAML_NAME, "application/yaml", &prior.yaml),
                (prior.image_name.as_str(), image_type, &prior.image),
            ] {
                mcap.attach(&Attachment {
                    log_time: 0,
                    create_time: 0,
                    name: name.to_owned(),
                    media_type: media_type.to_owned(),
                    data: Cow::Borrowed(data.as_slice()),
                })
                .map_err(mcap_err)?;
            }
        }
        if let Some(map) = opening.initial_map {
            mcap.attach(&Attachment {
                log_time: 0,
                create_time: 0,
                name: topics::INITIAL_MAP_ATTACHMENT.to_owned(),
                media_type: "application/octet-stream".to_owned(),
                data: Cow::Owned(map.to_bytes()),
            })
            .map_err(mcap_err)?;
        }
        Ok(Self {
            path: path.to_path_buf(),
            mcap,
            channels: HashMap::new(),
            sequence: HashMap::new(),
            jpeg_quality: config.jpeg_quality.clamp(1, 100),
            camera_to_base: None,
            counts: WriterCounts::default(),
        })
    }

    fn mcap_err(&self, source: mcap::McapError) -> RecordError {
        RecordError::Mcap { path: self.path.clone(), source }
    }

    /// Writes every event until the sending side closes, then the closing metadata, the
    /// summary and the index. After an I/O error it keeps draining (so a blocking sender
    /// never waits forever) and returns the error.
    pub fn run(
        mut self,
        rx: Receiver<RecordEvent>,
        dropped: &Arc<Mutex<BTreeMap<String, u64>>>,
    ) -> Result<WriterCounts, RecordError> {
        let mut failure = None;
        for event in rx {
            if failure.is_some() {
                continue;
            }
            if let Err(e) = self.write_event(event) {
                warn!(error = %e, path = %self.path.display(), "recording stopped");
                failure = Some(e);
            }
        }
        if let Some(e) = failure {
            return Err(e);
        }
        let mut end: BTreeMap<String, String> = BTreeMap::new();
        if let Ok(dropped) = dropped.lock() {
            for (kind, n) in dropped.iter() {
                end.insert(format!("dropped_{kind}"), n.to_string());
            }
        }
        end.insert("encode_errors".to_owned(), self.counts.encode_errors.to_string());
        for (topic, n) in &self.counts.messages {
            end.insert(format!("messages{topic}"), n.to_string());
        }
        self.mcap
            .write_metadata(&Metadata {
                name: topics::RECORDING_END_METADATA.to_owned(),
                metadata: end,
            })
            .map_err(|e| self.mcap_err(e))?;
        self.mcap.finish().map_err(|e| self.mcap_err(e))?;
        Ok(self.counts)
    }

    fn channel(
        &mut self,
        topic: &'static str,
        schema_name: &str,
        schema_encoding: &str,
        schema: &[u8],
        message_encoding: &str,
    ) -> Result<u16, RecordError> {
        if let Some(&id) = self.channels.get(topic) {
            return Ok(id);
        }
        let schema_id = self
            .mcap
            .add_schema(schema_name, schema_encoding, schema)
            .map_err(|e| self.mcap_err(e))?;
        let id = self
            .mcap
            .add_channel(schema_id, topic, message_encoding, &BTreeMap::new())
            .map_err(|e| self.mcap_err(e))?;
        self.channels.insert(topic, id);
        Ok(id)
    }

    fn put(
        &mut self,
        channel_id: u16,
        topic: &'static str,
        t: f64,
        data: &[u8],
    ) -> Result<(), RecordError> {
        let seq = self.sequence.entry(channel_id).or_insert(0);
        let header = MessageHeader {
            channel_id,
            sequence: *seq,
            log_time: nanos(t),
            publish_time: nanos(t),
        };
        *seq = seq.wrapping_add(1);
        self.mcap.write_to_known_channel(&header, data).map_err(|e| self.mcap_err(e))?;
        *self.counts.messages.entry(topic.to_owned()).or_default() += 1;
        Ok(())
    }

    /// Writes one ROS 2 message (CDR, `ros2msg` schema with its dependencies embedded).
    fn ros<M: RosMessage>(
        &mut self,
        topic: &'static str,
        t: f64,
        msg: &M,
    ) -> Result<(), RecordError> {
        let bytes = match lac_shared::ros2::encode(msg) {
            Ok(b) => b,
            Err(e) => {
                warn!(topic, error = %e, "message not recorded");
                self.counts.encode_errors += 1;
                return Ok(());
            }
        };
        let id = match self.channels.get(topic) {
            Some(&id) => id,
            None => {
                let schema = ros2msg_schema_text(M::TYPE_NAME).map_err(|e| RecordError::Setup {
                    what: "ros2msg schema",
                    reason: e.to_string(),
                })?;
                self.channel(topic, M::TYPE_NAME, "ros2msg", schema.as_bytes(), "cdr")?
            }
        };
        self.put(id, topic, t, &bytes)
    }

    fn json_text(
        &mut self,
        topic: &'static str,
        t: f64,
        value: serde_json::Value,
    ) -> Result<(), RecordError> {
        self.ros(topic, t, &StringMsg { data: value.to_string() })
    }

    fn edge_input(&mut self, input: &RecordedInput) -> Result<(), RecordError> {
        let bytes = match encode_input(input) {
            Ok(b) => b,
            Err(e) => {
                warn!(error = %e, "edge input not recorded");
                self.counts.encode_errors += 1;
                return Ok(());
            }
        };
        let id = self.channel(
            topics::EDGE_INPUT,
            EDGE_INPUT_SCHEMA_NAME,
            EDGE_INPUT_SCHEMA_ENCODING,
            EDGE_INPUT_SCHEMA_TEXT.as_bytes(),
            EDGE_INPUT_MESSAGE_ENCODING,
        )?;
        self.put(id, topics::EDGE_INPUT, input.time(), &bytes)
    }

    fn write_event(&mut self, event: RecordEvent) -> Result<(), RecordError> {
        match event {
            RecordEvent::Input(input) => self.write_input(input),
            RecordEvent::Output { t, output } => {
                self.ros(topics::CMD_VEL, t, &ros::twist(&output.cmd))?;
                if let PlanState::Following { path, .. } = &output.plan {
                    self.ros(topics::PATH, t, &ros::path(t, path))?;
                }
                if let Some(keyframe) = output.keyframe {
                    let msg =
                        ros::compressed_image(keyframe.stamp, ros::CAMERA_FRAME, keyframe.jpeg);
                    self.ros(topics::KEYFRAME, t, &msg)?;
                }
                Ok(())
            }
            RecordEvent::Map(sample) => self.write_map(&sample),
            RecordEvent::Status { t, status } => match serde_json::to_value(&*status) {
                Ok(v) => self.json_text(topics::STATUS, t, v),
                Err(e) => {
                    warn!(error = %e, "status not recorded");
                    self.counts.encode_errors += 1;
                    Ok(())
                }
            },
            RecordEvent::Command { t, cmd } => self.ros(topics::CMD_VEL, t, &ros::twist(&cmd)),
            RecordEvent::ObservedCostmap { t, map } => {
                self.ros(topics::COSTMAP, t, &occupancy_grid(&map, ros::MAP_FRAME))
            }
            RecordEvent::Pose { topic, t, pose } => self.ros(topic, t, &ros::planar_pose(t, &pose)),
            RecordEvent::Json { topic, t, value } => self.json_text(topic, t, value),
        }
    }

    fn write_input(&mut self, input: ReplayInput) -> Result<(), RecordError> {
        match &input {
            ReplayInput::Frame { t, frame } => self.write_camera(*t, frame)?,
            ReplayInput::Report { t, report } => {
                let value = json!({ "t": t, "status": "received", "report": report });
                self.json_text(topics::HAZARD_REPORTS, *t, value)?;
            }
            ReplayInput::Goal { t, goal } => {
                let (s, c) = (goal.yaw.unwrap_or(0.0) / 2.0).sin_cos();
                let msg = PoseStamped {
                    header: ros::header(*t, ros::MAP_FRAME),
                    pose: Pose {
                        position: Point { x: goal.x, y: goal.y, z: 0.0 },
                        orientation: Quaternion { x: 0.0, y: 0.0, z: s, w: c },
                    },
                };
                self.ros(topics::GOAL, *t, &msg)?;
            }
            ReplayInput::KeyframeFailed { t, seq, reason } => {
                let value = json!({ "t": t, "status": "keyframe_failed", "keyframe_seq": seq, "reason": reason });
                self.json_text(topics::HAZARD_REPORTS, *t, value)?;
            }
        }
        self.edge_input(&RecordedInput::from(input))
    }

    fn write_camera(&mut self, t: f64, frame: &RgbdFrame) -> Result<(), RecordError> {
        match keyframe_jpeg(&frame.color, self.jpeg_quality) {
            Ok(jpeg) => {
                let msg = ros::compressed_image(frame.header.stamp, ros::CAMERA_FRAME, jpeg);
                self.ros(topics::COLOR, t, &msg)?;
            }
            Err(e) => {
                warn!(error = %e, seq = frame.header.seq, "colour image not recorded");
                self.counts.encode_errors += 1;
            }
        }
        self.ros(topics::DEPTH, t, &ros::depth_image(frame))?;
        self.ros(topics::CAMERA_INFO, t, &ros::camera_info(frame))?;
        self.ros(topics::TF, t, &ros::base_tf(frame))?;
        if self.camera_to_base != Some(frame.header.camera_to_base) {
            self.camera_to_base = Some(frame.header.camera_to_base);
            self.ros(topics::TF_STATIC, t, &ros::camera_tf(frame))?;
        }
        Ok(())
    }

    fn write_map(&mut self, sample: &MapSample) -> Result<(), RecordError> {
        let t = sample.t;
        self.ros(topics::COSTMAP, t, &ros::occupancy_grid(sample, &sample.fused))?;
        self.ros(topics::LAYER_HAZARD, t, &ros::occupancy_grid(sample, &sample.hazard_cost))?;
        self.ros(topics::LAYER_OBSTACLE, t, &ros::occupancy_grid(sample, &sample.obstacle))?;
        self.ros(topics::HAZARDS, t, &ros::hazard_markers(sample))
    }
}
