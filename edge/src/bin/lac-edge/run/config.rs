//! The `lac-edge run` configuration file: the edge core's `[edge]` section plus the
//! zenoh session, wire limits, segmenter backend, goal, snapshot, publishing and local
//! HTTP endpoint settings. Unknown keys anywhere are rejected, naming the key.

use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow, bail};
use lac_edge::core::EdgeConfig;
use lac_shared::{Goal, KeySpace, Limits, RobotId, ZenohSettings};
use serde::{Deserialize, Serialize};

use lac_edge::perceive::onnx::GroundedConfig;
use lac_edge::perceive::text_signs::SignReaderConfig;

use super::segmenter::{KNOWN_SEGMENTERS, is_known};

/// Largest configuration file read.
const MAX_CONFIG_BYTES: u64 = 1 << 20;

/// Everything `lac-edge run` reads from its TOML file. Every key is optional.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunConfig {
    /// First chunk(s) of every key expression (`lac` -> `lac/robot/{id}/rgbd`).
    pub key_prefix: String,
    /// Perception backend(s) by name: `label-image`, `onnx-grounded`, `text-signs`, or
    /// several joined by `+` (e.g. `onnx-grounded+text-signs`).
    pub segmenter: String,
    /// Settings of the `onnx-grounded` backend (Grounding DINO + EdgeSAM).
    pub onnx_grounded: GroundedConfig,
    /// Settings of the `text-signs` backend (PP-OCR sign reader).
    pub text_signs: SignReaderConfig,
    /// A goal to drive to from the start; `lac/robot/{id}/goal` replaces it.
    pub goal: Option<GoalConfig>,
    /// The deterministic core: robot id, map, planner, controller, keyframes, cloud loss.
    pub edge: EdgeConfig,
    pub zenoh: ZenohSettings,
    /// Size limits applied to every decoded payload.
    pub limits: Limits,
    pub snapshot: SnapshotConfig,
    pub publish: PublishConfig,
    pub http: HttpConfig,
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            key_prefix: lac_shared::keys::DEFAULT_PREFIX.to_string(),
            segmenter: "label-image".to_string(),
            onnx_grounded: GroundedConfig::default(),
            text_signs: SignReaderConfig::default(),
            goal: None,
            edge: EdgeConfig::default(),
            zenoh: ZenohSettings::default(),
            limits: Limits::default(),
            snapshot: SnapshotConfig::default(),
            publish: PublishConfig::default(),
            http: HttpConfig::default(),
        }
    }
}

/// A goal in world coordinates: `goal = { x = 4.0, y = 1.5 }` (optional `yaw`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalConfig {
    pub x: f64,
    pub y: f64,
    #[serde(default)]
    pub yaw: Option<f64>,
}

impl From<GoalConfig> for Goal {
    fn from(g: GoalConfig) -> Self {
        Goal { x: g.x, y: g.y, yaw: g.yaw }
    }
}

/// Periodic crash-safe snapshots of the map's memory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SnapshotConfig {
    /// Snapshot file; none disables snapshots.
    pub path: Option<PathBuf>,
    /// Seconds between snapshots (wall clock); a final one is written at shutdown.
    pub interval_s: f64,
    /// Restore the map from `path` at start when the file exists.
    pub restore: bool,
}

impl Default for SnapshotConfig {
    fn default() -> Self {
        Self { path: None, interval_s: 30.0, restore: true }
    }
}

/// How often the slow outputs go out (wall clock).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PublishConfig {
    /// Seconds between `status` and `hazards` messages.
    pub status_interval_s: f64,
    /// Seconds between one-line summaries in the log (0 disables them).
    pub summary_interval_s: f64,
}

impl Default for PublishConfig {
    fn default() -> Self {
        Self { status_interval_s: 0.5, summary_interval_s: 10.0 }
    }
}

/// The local HTTP endpoint (`/healthz`, `/status`, `/hazards`, `/metrics`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HttpConfig {
    /// Serve the endpoint. Off by default, so several edges on one host do not clash
    /// on the port; `--http LISTEN` (or `LAC_EDGE_HTTP`) turns it on.
    pub enabled: bool,
    /// Socket address to listen on, e.g. `127.0.0.1:9090` (loopback) or `0.0.0.0:9090`.
    pub listen: String,
    /// `/healthz` answers 503 once the core loop has not ticked for this long (s).
    pub unhealthy_after_s: f64,
}

impl Default for HttpConfig {
    fn default() -> Self {
        Self { enabled: false, listen: "127.0.0.1:9090".into(), unhealthy_after_s: 30.0 }
    }
}

impl HttpConfig {
    /// The listen address, parsed.
    pub fn listen_addr(&self) -> anyhow::Result<std::net::SocketAddr> {
        self.listen.parse().map_err(|e| {
            anyhow!(
                "`http.listen`: {:?} is not a socket address like 127.0.0.1:9090 ({e})",
                self.listen
            )
        })
    }

    /// Applies `--http`: `off` disables the endpoint, anything else enables it there.
    fn apply(&mut self, value: &str) {
        if value.eq_ignore_ascii_case("off") {
            self.enabled = false;
        } else {
            self.enabled = true;
            self.listen = value.to_string();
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
    /// `--http LISTEN` / `LAC_EDGE_HTTP`: `off`, or the address to serve HTTP on.
    pub http: Option<String>,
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

    /// Parses TOML text (not validated).
    pub fn parse(text: &str) -> anyhow::Result<Self> {
        let table: toml::Table = toml::from_str(text).map_err(|e| anyhow!("{e}"))?;
        check_limits_keys(&table)?;
        RunConfig::deserialize(toml::Value::Table(table)).map_err(|e| anyhow!("{e}"))
    }

    /// Applies command-line overrides.
    pub fn apply(&mut self, overrides: Overrides) {
        if let Some(id) = overrides.robot_id {
            self.edge.robot_id = id;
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
        if let Some(http) = overrides.http {
            self.http.apply(&http);
        }
    }

    /// Checks every value; the error names the key.
    pub fn validate(&self) -> anyhow::Result<()> {
        KeySpace::new(self.key_prefix.clone()).map_err(|e| anyhow!("`key_prefix`: {e}"))?;
        RobotId::new(self.edge.robot_id.clone()).map_err(|e| anyhow!("`edge.robot_id`: {e}"))?;
        self.edge.validate()?;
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
        if self.http.enabled {
            self.http.listen_addr()?;
        }
        positive("http.unhealthy_after_s", self.http.unhealthy_after_s)?;
        Ok(())
    }

    pub fn keys(&self) -> anyhow::Result<KeySpace> {
        KeySpace::new(self.key_prefix.clone()).map_err(|e| anyhow!("`key_prefix`: {e}"))
    }

    pub fn robot_id(&self) -> anyhow::Result<RobotId> {
        RobotId::new(self.edge.robot_id.clone()).map_err(|e| anyhow!("`edge.robot_id`: {e}"))
    }
}

/// `Limits` ignores unknown keys on its own; a misspelt limit must not pass silently.
fn check_limits_keys(table: &toml::Table) -> anyhow::Result<()> {
    let Some(limits) = table.get("limits") else { return Ok(()) };
    let toml::Value::Table(limits) = limits else {
        bail!("`limits` must be a table");
    };
    let known = toml::Value::try_from(Limits::default()).map_err(|e| anyhow!("{e}"))?;
    let toml::Value::Table(known) = known else { bail!("limits do not serialise as a table") };
    if let Some(key) = limits.keys().find(|k| !known.contains_key(k.as_str())) {
        let names: Vec<&str> = known.keys().map(String::as_str).collect();
        bail!("unknown field `{key}` in `limits`, expected one of {}", names.join(", "));
    }
    Ok(())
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
        assert_eq!(config.edge.robot_id, "go1");
        assert!(!config.zenoh.multicast_scouting);
    }

    #[test]
    fn sections_parse() {
        let config = RunConfig::parse(
            r#"
            key_prefix = "site1/lac"
            segmenter = "label-image"
            goal = { x = 4.0, y = -1.5 }
            [edge]
            robot_id = "go2"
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
        assert_eq!(config.edge.robot_id, "go2");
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
            ("goal = { x = 1.0, y = 2.0, z = 0.0 }", "z"),
        ] {
            let err = format!("{:#}", RunConfig::parse(text).unwrap_err());
            assert!(err.contains(&format!("`{key}`")), "{text:?}: {err}");
        }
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
        assert!(bad("[edge]\nrobot_id = \"a/b\"").contains("robot_id"));
        assert!(bad("[edge.cloud]\nquery_timeout_s = 0").contains("query_timeout_s"));
        assert!(bad("[zenoh]\nconnect = [\"localhost\"]").contains("zenoh"));
        assert!(bad("[snapshot]\ninterval_s = -1").contains("snapshot.interval_s"));
        assert!(bad("[publish]\nstatus_interval_s = 0").contains("status_interval_s"));
        assert!(bad("goal = { x = nan, y = 0 }").contains("goal"));
        assert!(bad("[http]\nenabled = true\nlisten = \"localhost\"").contains("http.listen"));
        assert!(bad("[http]\nunhealthy_after_s = 0").contains("http.unhealthy_after_s"));
    }

    #[test]
    fn overrides_replace_the_file() {
        let mut config = RunConfig::parse("[zenoh]\nconnect = [\"tcp/10.0.0.1:7447\"]").unwrap();
        config.apply(Overrides {
            robot_id: Some("r7".into()),
            connect: vec!["tcp/127.0.0.1:9".into()],
            listen: vec![],
            snapshot: Some("m.snap".into()),
            http: Some("127.0.0.1:9191".into()),
        });
        assert_eq!(config.edge.robot_id, "r7");
        assert_eq!(config.zenoh.connect, ["tcp/127.0.0.1:9"]);
        assert!(config.zenoh.listen.is_empty());
        assert_eq!(config.snapshot.path.as_deref(), Some(Path::new("m.snap")));
        assert!(config.http.enabled);
        assert_eq!(config.http.listen_addr().unwrap(), "127.0.0.1:9191".parse().unwrap());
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
        assert_eq!(config.http.listen, "0.0.0.0:9100");
        assert_eq!(config.http.unhealthy_after_s, 2.5);
        config.apply(Overrides { http: Some("off".into()), ..Default::default() });
        assert!(!config.http.enabled);
        assert_eq!(RunConfig::default().http.listen, "127.0.0.1:9090");
        assert!(!RunConfig::default().http.enabled);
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
