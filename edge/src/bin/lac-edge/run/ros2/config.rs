//! The `[ros2]` table of `lac-edge run`: off by default; the convention (rmw_zenoh or
//! zenoh-bridge-ros2dds), domain id and namespace, every topic name, the frames, where
//! the pose comes from (TF or odometry plus a static camera extrinsic), colour/depth
//! pairing, the command's message type, and a cost-map-only mode for Nav2 users.

use anyhow::{anyhow, bail};
use lac_edge::ros2::inbound::{AssemblerConfig, PoseSource};
use lac_shared::Pose3;
use lac_shared::ros2::topic_names::{validate_node_name, validate_topic};
use lac_shared::ros2::{Convention, Ros2Naming};
use lac_shared::zenoh_config::ZenohSettings;
use serde::{Deserialize, Serialize};

/// The zenoh setting that puts a timestamp on every publication.
const TIMESTAMPING: &str = "timestamping/enabled";

/// `[ros2]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Ros2Config {
    /// Speak ROS 2: take camera, depth, camera info, pose and goals from ROS topics and
    /// publish cost map, markers, path and velocity commands on ROS topics.
    pub enabled: bool,
    /// `rmw_zenoh` (typed keys, attachment, liveliness tokens) or `bridge`
    /// (zenoh-bridge-ros2dds: topic keys, raw CDR).
    pub convention: Convention,
    /// `ROS_DOMAIN_ID` (rmw_zenoh only).
    pub domain_id: u32,
    /// Node namespace (rmw_zenoh) or the bridge's namespace (prefixes every key).
    pub namespace: String,
    /// The node name `ros2 node list` shows (rmw_zenoh).
    pub node_name: String,
    /// Frame of the cost map, markers and path, and the frame goals must be given in:
    /// the world frame of the pose source.
    pub map_frame: String,
    /// The robot's base frame (`TwistStamped` commands).
    pub base_frame: String,
    /// Where the camera pose comes from.
    pub pose: PoseConfig,
    /// Colour and depth whose stamps differ by more than this are not paired (s).
    pub pair_tolerance_s: f64,
    /// Most images (and pairs) waiting for a partner, pose or camera info; older ones
    /// are dropped and counted.
    pub max_pending: usize,
    /// TF / odometry history kept behind the newest stamp (s).
    pub tf_buffer_s: f64,
    /// Publish `geometry_msgs/TwistStamped` instead of `Twist` on the command topic.
    pub cmd_vel_stamped: bool,
    /// Only produce the cost map (and markers): LaC's planner and controller are off,
    /// goals are ignored, no path or command is published (Nav2 drives the robot).
    pub costmap_only: bool,
    pub topics: TopicsConfig,
}

impl Default for Ros2Config {
    fn default() -> Self {
        let naming = Ros2Naming::default();
        Self {
            enabled: false,
            convention: naming.convention,
            domain_id: naming.domain_id,
            namespace: naming.namespace,
            node_name: "lac_edge".into(),
            map_frame: "map".into(),
            base_frame: "base_link".into(),
            pose: PoseConfig::default(),
            pair_tolerance_s: 0.02,
            max_pending: 16,
            tf_buffer_s: 10.0,
            cmd_vel_stamped: false,
            costmap_only: false,
            topics: TopicsConfig::default(),
        }
    }
}

/// `[ros2.pose]`: TF (`map`/`odom` -> base -> camera on `/tf` and `/tf_static`) or
/// odometry (`/odom`) with a fixed camera-to-base transform.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PoseConfig {
    /// `tf` or `odom`.
    pub source: PoseSourceKind,
    /// Frame of the camera images in the TF tree (a chain up to `base_frame`); unset
    /// takes each colour image's `header.frame_id`.
    pub camera_frame: Option<String>,
    /// Camera optical frame -> base frame, used with `source = "odom"`; rotation is
    /// `[w, x, y, z]`. The default is a forward-looking optical frame at the base origin.
    pub camera_to_base: Pose3,
}

impl Default for PoseConfig {
    fn default() -> Self {
        Self {
            source: PoseSourceKind::Tf,
            camera_frame: None,
            camera_to_base: Pose3 { translation: [0.0; 3], rotation: [0.5, -0.5, 0.5, -0.5] },
        }
    }
}

/// Where the pose comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PoseSourceKind {
    Tf,
    Odom,
}

/// `[ros2.topics]`: every topic name (relative names resolve under `namespace`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TopicsConfig {
    /// `sensor_msgs/Image`, `rgb8` or `bgr8`.
    pub color: String,
    /// `sensor_msgs/CompressedImage` (JPEG) instead of `color` when set.
    pub compressed_color: Option<String>,
    /// `sensor_msgs/Image`, `16UC1` (mm) or `32FC1` (m), aligned to the colour camera.
    pub depth: String,
    pub camera_info: String,
    pub tf: String,
    pub tf_static: String,
    pub odom: String,
    /// `geometry_msgs/PoseStamped` goals.
    pub goal: String,
    pub costmap: String,
    pub hazards: String,
    pub path: String,
    pub cmd_vel: String,
}

impl Default for TopicsConfig {
    fn default() -> Self {
        Self {
            color: "/camera/color/image_raw".into(),
            compressed_color: None,
            depth: "/camera/aligned_depth_to_color/image_raw".into(),
            camera_info: "/camera/color/camera_info".into(),
            tf: "/tf".into(),
            tf_static: "/tf_static".into(),
            odom: "/odom".into(),
            goal: "/goal_pose".into(),
            costmap: "/lac/costmap".into(),
            hazards: "/lac/hazards".into(),
            path: "/lac/path".into(),
            cmd_vel: "/cmd_vel".into(),
        }
    }
}

impl TopicsConfig {
    fn all(&self) -> Vec<(&'static str, &str)> {
        let mut all = vec![
            ("color", self.color.as_str()),
            ("depth", &self.depth),
            ("camera_info", &self.camera_info),
            ("tf", &self.tf),
            ("tf_static", &self.tf_static),
            ("odom", &self.odom),
            ("goal", &self.goal),
            ("costmap", &self.costmap),
            ("hazards", &self.hazards),
            ("path", &self.path),
            ("cmd_vel", &self.cmd_vel),
        ];
        if let Some(topic) = &self.compressed_color {
            all.push(("compressed_color", topic));
        }
        all
    }
}

impl Ros2Config {
    /// The frame assembler's configuration (topics as fully qualified names).
    pub fn assembler(&self, robot_id: &str) -> anyhow::Result<AssemblerConfig> {
        let naming = self.naming();
        let q = |key: &str, topic: &str| {
            naming.qualified_topic(topic).map_err(|e| anyhow!("`ros2.topics.{key}`: {e}"))
        };
        let t = &self.topics;
        let pose = match self.pose.source {
            PoseSourceKind::Tf => PoseSource::Tf {
                world_frame: self.map_frame.clone(),
                base_frame: self.base_frame.clone(),
                camera_frame: self.pose.camera_frame.clone(),
            },
            PoseSourceKind::Odom => {
                PoseSource::Odometry { camera_to_base: self.pose.camera_to_base }
            }
        };
        let color = match &t.compressed_color {
            Some(topic) => q("compressed_color", topic)?,
            None => q("color", &t.color)?,
        };
        let config = AssemblerConfig {
            robot_id: robot_id.to_owned(),
            color_topic: color,
            depth_topic: q("depth", &t.depth)?,
            camera_info_topic: q("camera_info", &t.camera_info)?,
            tf_topic: q("tf", &t.tf)?,
            tf_static_topic: q("tf_static", &t.tf_static)?,
            odometry_topic: q("odom", &t.odom)?,
            pose,
            pair_tolerance_s: self.pair_tolerance_s,
            max_pending: self.max_pending,
            tf_buffer_s: self.tf_buffer_s,
            ..AssemblerConfig::default()
        };
        config.validate().map_err(|e| anyhow!("`ros2`: {e}"))?;
        Ok(config)
    }

    /// The zenoh settings the session needs for this front end: under rmw_zenoh the
    /// latched cost map is an advanced publisher with a cache, which needs timestamps on
    /// the session (rmw_zenoh's own session configuration enables them too).
    pub fn session_settings(&self, base: &ZenohSettings) -> anyhow::Result<ZenohSettings> {
        let mut settings = base.clone();
        if self.enabled && self.convention == Convention::RmwZenoh {
            let value = settings.extra.entry(TIMESTAMPING.into()).or_insert_with(|| "true".into());
            if value.trim() == "false" {
                bail!(
                    "`zenoh.extra.\"{TIMESTAMPING}\"` is false, but `ros2.convention = \"rmw_zenoh\"` \
                     publishes the latched cost map from a cache that needs timestamps"
                );
            }
        }
        Ok(settings)
    }

    /// The naming part (convention, domain, namespace).
    pub fn naming(&self) -> Ros2Naming {
        Ros2Naming {
            convention: self.convention,
            domain_id: self.domain_id,
            namespace: self.namespace.clone(),
        }
    }

    /// Checks names and numbers; the error names the key.
    pub fn validate(&self) -> anyhow::Result<()> {
        self.naming().validate().map_err(|e| anyhow!("`ros2.namespace`: {e}"))?;
        validate_node_name(&self.node_name).map_err(|e| anyhow!("`ros2.node_name`: {e}"))?;
        for (key, topic) in self.topics.all() {
            validate_topic(topic).map_err(|e| anyhow!("`ros2.topics.{key}`: {e}"))?;
        }
        let camera = self.pose.camera_frame.as_deref().unwrap_or("-");
        for (key, frame) in [
            ("map_frame", self.map_frame.as_str()),
            ("base_frame", &self.base_frame),
            ("pose.camera_frame", camera),
        ] {
            if frame.trim().is_empty() {
                bail!("`ros2.{key}` is empty");
            }
        }
        for (key, v) in
            [("pair_tolerance_s", self.pair_tolerance_s), ("tf_buffer_s", self.tf_buffer_s)]
        {
            if !(v.is_finite() && v > 0.0) {
                bail!("`ros2.{key}`: {v} must be > 0");
            }
        }
        if self.max_pending == 0 {
            bail!("`ros2.max_pending` must be >= 1");
        }
        self.pose
            .camera_to_base
            .validate("ros2.pose.camera_to_base")
            .map_err(|e| anyhow!("`ros2.pose.camera_to_base`: {e}"))?;
        Ok(())
    }
}

/// Command-line values that replace the `[ros2]` table's.
#[derive(Debug, Clone, Default)]
pub struct Ros2Overrides {
    /// `off`, `rmw_zenoh` or `bridge`.
    pub convention: Option<String>,
    pub domain_id: Option<u32>,
    pub namespace: Option<String>,
    pub costmap_only: bool,
}

impl Ros2Overrides {
    /// Applies the overrides; an unknown `--ros2` value is an error naming it.
    pub fn apply(self, config: &mut Ros2Config) -> anyhow::Result<()> {
        if let Some(value) = self.convention {
            match value.trim().to_ascii_lowercase().as_str() {
                "off" => config.enabled = false,
                "rmw_zenoh" | "rmw-zenoh" => {
                    config.enabled = true;
                    config.convention = Convention::RmwZenoh;
                }
                "bridge" => {
                    config.enabled = true;
                    config.convention = Convention::Bridge;
                }
                other => bail!("`--ros2`: {other:?} is not off, rmw_zenoh or bridge"),
            }
        }
        if let Some(id) = self.domain_id {
            config.domain_id = id;
        }
        if let Some(namespace) = self.namespace {
            config.namespace = namespace;
        }
        if self.costmap_only {
            config.costmap_only = true;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_off_and_valid() {
        let config = Ros2Config::default();
        assert!(!config.enabled);
        config.validate().unwrap();
        assert_eq!(config.topics.costmap, "/lac/costmap");
    }

    #[test]
    fn bad_values_are_named() {
        let bad = |f: &dyn Fn(&mut Ros2Config)| {
            let mut c = Ros2Config::default();
            f(&mut c);
            format!("{:#}", c.validate().unwrap_err())
        };
        assert!(bad(&|c| c.topics.depth = "a//b".into()).contains("ros2.topics.depth"));
        assert!(bad(&|c| c.namespace = "bot".into()).contains("ros2.namespace"));
        assert!(bad(&|c| c.pair_tolerance_s = 0.0).contains("pair_tolerance_s"));
        assert!(bad(&|c| c.node_name = "a/b".into()).contains("node_name"));
        assert!(bad(&|c| c.map_frame = " ".into()).contains("map_frame"));
    }

    #[test]
    fn the_table_parses() {
        let config: Ros2Config = toml::from_str(
            r#"
            enabled = true
            convention = "bridge"
            namespace = "/bot1"
            costmap_only = true
            [pose]
            source = "odom"
            [topics]
            cmd_vel = "/bot1/cmd_vel"
            "#,
        )
        .unwrap();
        config.validate().unwrap();
        assert_eq!(config.convention, Convention::Bridge);
        assert_eq!(config.pose.source, PoseSourceKind::Odom);
        assert_eq!(config.topics.cmd_vel, "/bot1/cmd_vel");
        assert!(toml::from_str::<Ros2Config>("convention = \"dds\"").is_err());
    }

    #[test]
    fn overrides_turn_it_on_and_off() {
        let mut config = Ros2Config::default();
        let on = Ros2Overrides {
            convention: Some("bridge".into()),
            domain_id: Some(7),
            ..Default::default()
        };
        on.apply(&mut config).unwrap();
        assert!(config.enabled);
        assert_eq!(config.convention, Convention::Bridge);
        assert_eq!(config.domain_id, 7);
        let off = Ros2Overrides { convention: Some("off".into()), ..Default::default() };
        off.apply(&mut config).unwrap();
        assert!(!config.enabled);
        let bad = Ros2Overrides { convention: Some("dds".into()), ..Default::default() };
        assert!(format!("{:#}", bad.apply(&mut config).unwrap_err()).contains("--ros2"));
    }
}
