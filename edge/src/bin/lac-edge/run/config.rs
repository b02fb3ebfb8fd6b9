//! The `lac-edge run` configuration file: the top-level `key_prefix` and `robot_id`, the
//! edge core's `[edge]` section, and the zenoh session, wire limits, segmenter, goal,
//! snapshot, recording, publishing and HTTP tables. Unknown keys are rejected, renamed ones by name.

use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow, bail};
use lac_edge::core::EdgeConfig;
use lac_edge::perceive::onnx::GroundedConfig;
use lac_edge::perceive::text_signs::SignReaderConfig;
use lac_shared::{Goal, KeySpace, Limits, Renamed, RobotId, ZenohSettings};
use serde::{Deserialize, Serialize};

pub use super::config_sections::{
    GoalConfig, HttpConfig, PublishConfig, RecordConfig, SnapshotConfig,
};
use super::ros2::Ros2Config;
use super::segmenter::{KNOWN_SEGMENTERS, is_known};

/// Largest configuration file read.
const MAX_CONFIG_BYTES: u64 = 1 << 20;

/// Keys whose old spelling is rejected with a message naming the new one.
pub const RENAMED: &[Renamed] = &[Renamed { old: "edge.robot_id", new: "robot_id" }];

/// Everything `lac-edge run` reads from its TOML file. Every key is optional.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunConfig {
    /// First chunk(s) of every key expression (`lac` -> `lac/robot/{id}/rgbd`).
    pub key_prefix: String,
    /// Robot id, used in every key and checked against each frame's header.
    pub robot_id: String,
    /// Perception backend(s) by name: `label-image`, `onnx-grounded`, `text-signs`, or
    /// several joined by `+` (e.g. `onnx-grounded+text-signs`).
    pub segmenter: String,
    /// Settings of the `onnx-grounded` backend (Grounding DINO + EdgeSAM).
    pub onnx_grounded: GroundedConfig,
    /// Settings of the `text-signs` backend (PP-OCR sign reader).
    pub text_signs: SignReaderConfig,
    /// A goal to drive to from the start; `lac/robot/{id}/goal` replaces it.
    pub goal: Option<GoalConfig>,
    /// The deterministic core: map, planner, controller, keyframes, cloud loss (its robot
    /// id is the top-level `robot_id`, see [`RunConfig::core_config`]).
    pub edge: EdgeConfig,
    pub zenoh: ZenohSettings,
    /// Size limits applied to every decoded payload.
    pub limits: Limits,
    pub snapshot: SnapshotConfig,
    /// An MCAP recording of the run (`[record]`, off unless a path is given).
    pub record: RecordConfig,
    pub publish: PublishConfig,
    pub http: HttpConfig,
    /// ROS 2 over zenoh (`[ros2]`, off by default).
    pub ros2: Ros2Config,
}

impl Default for RunConfig {
    fn default() -> Self {
        let edge = EdgeConfig::default();
        Self {
            key_prefix: lac_shared::keys::DEFAULT_PREFIX.to_string(),
            robot_id: edge.robot_id.clone(),
            segmenter: "label-image".to_string(),
            onnx_grounded: GroundedConfig::default(),
            text_signs: SignReaderConfig::default(),
            goal: None,
            edge,
            zenoh: ZenohSettings::default(),
            limits: Limits::default(),
            snapshot: SnapshotConfig::default(),
            record: RecordConfig::default(),
            publish: PublishConfig::default(),
            http: HttpConfig::default(),
            ros2: Ros2Config::default(),
        }
    }
}

/// Command-line values that replace the file's.
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    pub robot_id: Option<String>,
    pub connect: Vec<String>,
    pub listen: Vec<String>,
    pub snapshot: Option<PathBuf>,
    /// `--record FILE.mcap` (replaces `record.path`).
    pub record: Option<PathBuf>,
    /// `--http LISTEN` / `LAC_EDGE_HTTP`: `off`, or the address to serve HTTP on.
    pub http: Option<String>,
    /// `--ros2 off|rmw_zenoh|bridge`, `--ros2-domain-id`, `--ros2-namespace`, `--costmap-only`.
    pub ros2: super::ros2::config::Ros2Overrides,
}

impl RunConfig {
    /// Reads, parses and validates a configuration file.
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let len = std::fs::metadata(path)
            .with_context(|| format!("cannot read config {}", path.display()))?
            .len();
        if len > MAX_CONFIG_BYTES {
            bail!("config {} is {len} bytes, limit {MAX_CONFIG_BYTES}", path.display());
        }
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read config {}", path.display()))?;
        Self::parse(&text).with_context(|| format!("config {}", path.display()))
    }

    /// Parses TOML text (not validated); an old key spelling is an error naming the new.
    pub fn parse(text: &str) -> anyhow::Result<Self> {
        let table: toml::Table = toml::from_str(text).map_err(|e| anyhow!("{e}"))?;
        lac_shared::check_renamed(&table, RENAMED)?;
        RunConfig::deserialize(toml::Value::Table(table)).map_err(|e| anyhow!("{e}"))
    }

    /// Applies command-line overrides; a bad `--http` address is an error.
    pub fn apply(&mut self, overrides: Overrides) -> anyhow::Result<()> {
        if let Some(id) = overrides.robot_id {
            self.robot_id = id;
        }
        if !overrides.connect.is_empty() {
            self.zenoh.connect = overrides.connect;
        }
        if !overrides.listen.is_empty() {
            self.zenoh.listen = overrides.listen;
        }
        if let Some(path) = overrides.snapshot {
            self.snapshot.path = Some(path);
        }
        if let Some(path) = overrides.record {
            self.record.path = Some(path);
        }
        if let Some(http) = overrides.http {
            self.http.apply(&http)?;
        }
        overrides.ros2.apply(&mut self.ros2)?;
        Ok(())
    }

    /// The core's configuration, with the file's top-level `robot_id`.
    pub fn core_config(&self) -> EdgeConfig {
        EdgeConfig { robot_id: self.robot_id.clone(), ..self.edge.clone() }
    }

    /// Checks every value; the error names the key.
    pub fn validate(&self) -> anyhow::Result<()> {
        self.keys()?;
        self.robot_id()?;
        self.core_config().validate()?;
        self.zenoh.validate().map_err(|e| anyhow!("`zenoh`: {e}"))?;
        if !is_known(&self.segmenter) {
            bail!(
                "`segmenter`: unknown backend {:?}; known: {}",
                self.segmenter,
                KNOWN_SEGMENTERS.join(", ")
            );
        }
        if let Some(goal) = self.goal {
            Goal::from(goal).validate().map_err(|e| anyhow!("`goal`: {e}"))?;
        }
        let positive = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 { Ok(()) } else { Err(anyhow!("`{key}`: {v} must be > 0")) }
        };
        positive("snapshot.interval_s", self.snapshot.interval_s)?;
        positive("publish.status_interval_s", self.publish.status_interval_s)?;
        let summary = self.publish.summary_interval_s;
        if !(summary.is_finite() && summary >= 0.0) {
            bail!("`publish.summary_interval_s`: {summary} must be >= 0");
        }
        if self.snapshot.path.as_ref().is_some_and(|p| p.as_os_str().is_empty()) {
            bail!("`snapshot.path` is empty");
        }
        positive("http.unhealthy_after_s", self.http.unhealthy_after_s)?;
        self.record.validate()?;
        self.ros2.validate()?;
        Ok(())
    }

    pub fn keys(&self) -> anyhow::Result<KeySpace> {
        KeySpace::new(self.key_prefix.clone()).map_err(|e| anyhow!("`key_prefix`: {e}"))
    }

    pub fn robot_id(&self) -> anyhow::Result<RobotId> {
        RobotId::new(self.robot_id.clone()).map_err(|e| anyhow!("`robot_id`: {e}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn empty_file_is_the_defaults_and_valid() {
        let config = RunConfig::parse("").unwrap();
        assert_eq!(config, RunConfig::default());
        config.validate().unwrap();
        assert_eq!(config.robot_id, "go1");
        assert_eq!(config.core_config().robot_id, "go1");
        assert!(!config.zenoh.multicast_scouting);
    }

    #[test]
    fn sections_parse() {
        let config = RunConfig::parse(
            r#"
            key_prefix = "site1/lac"
            segmenter = "label-image"
            robot_id = "go2"
            goal = { x = 4.0, y = -1.5 }
            [edge.cloud]
            query_timeout_s = 2.5
            [edge.map]
            resolution = 0.1
            [zenoh]
            connect = ["tcp/127.0.0.1:7447"]
            [limits]
            max_payload_bytes = 1000
            [snapshot]
            path = "/var/lib/lac/map.snap"
            interval_s = 5
            [publish]
            status_interval_s = 0.25
            "#,
        )
        .unwrap();
        config.validate().unwrap();
        assert_eq!(config.key_prefix, "site1/lac");
        assert_eq!(config.goal, Some(GoalConfig { x: 4.0, y: -1.5, yaw: None }));
        assert_eq!(config.core_config().robot_id, "go2");
        assert_eq!(config.edge.cloud.query_timeout_s, 2.5);
        assert_eq!(config.edge.cloud.stale_after_s, 20.0);
        assert_eq!(config.edge.map.resolution, 0.1);
        assert_eq!(config.zenoh.connect, ["tcp/127.0.0.1:7447"]);
        assert_eq!(config.limits.max_payload_bytes, 1000);
        assert_eq!(config.limits.max_json_bytes, Limits::default().max_json_bytes);
        assert_eq!(config.snapshot.path.as_deref(), Some(Path::new("/var/lib/lac/map.snap")));
        assert_eq!(config.snapshot.interval_s, 5.0);
        assert_eq!(config.publish.status_interval_s, 0.25);
        assert_eq!(config.publish.summary_interval_s, 10.0);
    }

    #[test]
    fn unknown_keys_are_named() {
        for (text, key) in [
            ("segmentr = \"label-image\"", "segmentr"),
            ("[edge]\nrobot = \"x\"", "robot"),
            ("[edge.map]\nresolutoin = 0.1", "resolutoin"),
            ("[zenoh]\nlisen = []", "lisen"),
            ("[limits]\nmax_payload = 5", "max_payload"),
            ("[snapshot]\npth = \"x\"", "pth"),
            ("[publish]\nstatus_hz = 2", "status_hz"),
            ("[http]\nport = 9090", "port"),
            ("[record]\nfile = \"a.mcap\"", "file"),
            ("goal = { x = 1.0, y = 2.0, z = 0.0 }", "z"),
            (
                "[edge.map.gaussian.sigma]\nmethod = \"fixed\"\nsigmas_m = [1, 2, 3]\nsigma = 1",
                "sigma",
            ),
            (
                "[edge.map.hazard.forgetting]\npolicy = \"after-misses\"\nframes = 3\nframe = 1",
                "frame",
            ),
            ("[edge.keyframe]\nmin_interval = 1", "min_interval"),
            ("[onnx_grounded]\nbox_thresh = 0.3", "box_thresh"),
            ("[text_signs]\nanxeity = 3", "anxeity"),
        ] {
            let err = format!("{:#}", RunConfig::parse(text).unwrap_err());
            assert!(err.contains(&format!("`{key}`")), "{text:?}: {err}");
        }
    }

    #[test]
    fn renamed_keys_name_the_new_spelling() {
        let err = format!("{:#}", RunConfig::parse("[edge]\nrobot_id = \"go2\"\n").unwrap_err());
        assert!(err.contains("`edge.robot_id` was renamed to `robot_id`"), "{err}");
        // The core's id is not a key of `[edge]` under any spelling.
        let printed = toml::to_string(&RunConfig::default()).unwrap();
        let reparsed: toml::Table = printed.parse().unwrap();
        assert_eq!(reparsed["robot_id"].as_str(), Some("go1"));
        assert!(!reparsed["edge"].as_table().unwrap().contains_key("robot_id"));
        assert_eq!(RunConfig::parse(&printed).unwrap(), RunConfig::default());
    }

    #[test]
    fn a_bad_http_override_is_named() {
        let mut config = RunConfig::default();
        let err = config.apply(Overrides { http: Some("localhost".into()), ..Default::default() });
        assert!(format!("{:#}", err.unwrap_err()).contains("--http"));
        assert!(!config.http.enabled);
    }

    #[test]
    fn bad_values_are_named() {
        let bad = |text: &str| {
            let config = RunConfig::parse(text).unwrap();
            format!("{:#}", config.validate().unwrap_err())
        };
        assert!(bad("segmenter = \"sam\"").contains("unknown backend \"sam\""));
        assert!(bad("segmenter = \"sam\"").contains("label-image"));
        assert!(bad("key_prefix = \"a//b\"").contains("key_prefix"));
        assert!(bad("robot_id = \"a/b\"").contains("robot_id"));
        assert!(bad("[edge.cloud]\nquery_timeout_s = 0").contains("query_timeout_s"));
        assert!(bad("[zenoh]\nconnect = [\"localhost\"]").contains("zenoh"));
        assert!(bad("[snapshot]\ninterval_s = -1").contains("snapshot.interval_s"));
        assert!(bad("[publish]\nstatus_interval_s = 0").contains("status_interval_s"));
        assert!(bad("goal = { x = nan, y = 0 }").contains("goal"));
        let unparsable = |text: &str| format!("{:#}", RunConfig::parse(text).unwrap_err());
        assert!(
            unparsable("[http]\nenabled = true\nlisten = \"localhost\"").contains("http.listen")
        );
        assert!(bad("[http]\nunhealthy_after_s = 0").contains("http.unhealthy_after_s"));
        assert!(bad("[record]\npath = \"\"").contains("record.path"));
        assert!(bad("[record]\nmap_period_s = -1").contains("record.map_period_s"));
        assert!(bad("[record]\nqueue_capacity = 0").contains("record.queue_capacity"));
    }

    #[test]
    fn overrides_replace_the_file() {
        let mut config = RunConfig::parse("[zenoh]\nconnect = [\"tcp/10.0.0.1:7447\"]").unwrap();
        config
            .apply(Overrides {
                robot_id: Some("r7".into()),
                connect: vec!["tcp/127.0.0.1:9".into()],
                listen: vec![],
                snapshot: Some("m.snap".into()),
                http: Some("127.0.0.1:9191".into()),
                ..Default::default()
            })
            .unwrap();
        assert_eq!(config.core_config().robot_id, "r7");
        assert_eq!(config.zenoh.connect, ["tcp/127.0.0.1:9"]);
        assert!(config.zenoh.listen.is_empty());
        assert_eq!(config.snapshot.path.as_deref(), Some(Path::new("m.snap")));
        assert!(config.http.enabled);
        assert_eq!(config.http.listen, "127.0.0.1:9191".parse().unwrap());
        config.validate().unwrap();
    }

    #[test]
    fn the_http_table_parses_and_off_disables_it() {
        let mut config = RunConfig::parse(
            "[http]\nenabled = true\nlisten = \"0.0.0.0:9100\"\nunhealthy_after_s = 2.5",
        )
        .unwrap();
        config.validate().unwrap();
        assert!(config.http.enabled);
        assert_eq!(config.http.listen, "0.0.0.0:9100".parse().unwrap());
        assert_eq!(config.http.unhealthy_after_s, 2.5);
        config.apply(Overrides { http: Some("off".into()), ..Default::default() }).unwrap();
        assert!(!config.http.enabled);
        assert_eq!(RunConfig::default().http.listen, "127.0.0.1:9090".parse().unwrap());
        assert!(!RunConfig::default().http.enabled);
    }

    #[test]
    fn the_record_table_parses_and_the_option_replaces_its_path() {
        let mut config =
            RunConfig::parse("[record]\npath = \"a.mcap\"\nmap_period_s = 0.5\nqueue_capacity = 8")
                .unwrap();
        config.validate().unwrap();
        assert_eq!(config.record.path.as_deref(), Some(Path::new("a.mcap")));
        let recorder = config.record.recorder_config();
        assert_eq!((recorder.map_period_s, recorder.queue_capacity), (0.5, 8));
        assert_eq!(recorder.backpressure, lac_edge::record::Backpressure::Drop);
        config.apply(Overrides { record: Some("b.mcap".into()), ..Default::default() }).unwrap();
        assert_eq!(config.record.path.as_deref(), Some(Path::new("b.mcap")));
        assert_eq!(config.record.map_period_s, 0.5);
        assert_eq!(RunConfig::default().record.path, None);
        assert_eq!(RunConfig::default().record.map_period_s, 1.0);
    }

    #[test]
    fn the_example_config_is_valid() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../deploy/edge.example.toml");
        let config = RunConfig::load(&path).unwrap();
        config.validate().unwrap();
    }

    proptest! {
        #[test]
        fn arbitrary_text_never_panics(text in "\\PC{0,200}") {
            if let Ok(config) = RunConfig::parse(&text) {
                let _ = config.validate();
            }
        }

        #[test]
        fn arbitrary_limits_tables_never_panic(
            key in "[a-z_]{1,20}",
            value in prop_oneof![Just("1".to_string()), Just("\"x\"".to_string()), Just("[1]".to_string())],
        ) {
            let _ = RunConfig::parse(&format!("[limits]\n{key} = {value}"));
        }
    }
}
