//! Settings of `lac-sim serve`: the optional TOML file (`[zenoh]` and `[http]` tables,
//! camera, rates, ids, the recording) with defaults; command-line flags override it field
//! by field.

use std::net::{Ipv4Addr, SocketAddr, SocketAddrV4};
use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow};
use lac_edge::record::{Backpressure, RecorderConfig};
use lac_shared::{KeySpace, RenamedKeyError, RobotId, ZenohSettings};
use serde::Deserialize;

use super::observed::DEFAULT_COSTMAP_RING;
use crate::render::{CameraConfig, DEFAULT_CAMERA_RATE_HZ};
use crate::stepper::{DEFAULT_CMD_TIMEOUT_S, DEFAULT_PHYSICS_DT_S, StepperSettings};

/// Default HTTP address of the status server.
pub const DEFAULT_HTTP: SocketAddr =
    SocketAddr::V4(SocketAddrV4::new(Ipv4Addr::new(127, 0, 0, 1), 8090));

/// The `[http]` table: where the status server listens.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HttpSettings {
    pub listen: SocketAddr,
}

impl Default for HttpSettings {
    fn default() -> Self {
        Self { listen: DEFAULT_HTTP }
    }
}

/// The serve configuration file; every key optional.
///
/// ```toml
/// robot_id = "go1"
/// key_prefix = "lac"
/// realtime_factor = 1.0
/// camera_rate_hz = 10.0
/// physics_dt_s = 0.02
/// cmd_timeout_s = 0.5
/// status_rate_hz = 2.0
/// camera = { width = 320, height = 240 }
/// record = "serve.mcap"
/// [recorder]
/// queue_capacity = 64
/// [http]
/// listen = "127.0.0.1:8090"
/// [zenoh]
/// listen = ["tcp/0.0.0.0:7448"]
/// ```
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ServeConfig {
    pub robot_id: String,
    pub key_prefix: String,
    /// Simulated seconds per wall second.
    pub realtime_factor: f64,
    pub camera_rate_hz: f64,
    pub physics_dt_s: f64,
    /// The robot stops when no command arrived for this long (simulated seconds).
    pub cmd_timeout_s: f64,
    /// Rate of the `{prefix}/sim/{id}/status` publication, Hz (wall clock).
    pub status_rate_hz: f64,
    /// The HTTP status server.
    pub http: HttpSettings,
    /// Window of `costmap_rate_hz` in `/status`, wall seconds.
    pub costmap_rate_window_s: f64,
    /// Cost-map arrival times kept for `/costmaps`.
    pub costmap_ring: usize,
    pub camera: CameraConfig,
    pub zenoh: ZenohSettings,
    /// Record the robot side of the run to this MCAP file (docs/recordings.md).
    pub record: Option<PathBuf>,
    /// The recorder's queue, JPEG and compression settings; `backpressure` must stay
    /// `drop` (the serve loop is real time).
    pub recorder: RecorderConfig,
}

impl Default for ServeConfig {
    fn default() -> Self {
        Self {
            robot_id: "go1".into(),
            key_prefix: lac_shared::keys::DEFAULT_PREFIX.into(),
            realtime_factor: 1.0,
            camera_rate_hz: DEFAULT_CAMERA_RATE_HZ,
            physics_dt_s: DEFAULT_PHYSICS_DT_S,
            cmd_timeout_s: DEFAULT_CMD_TIMEOUT_S,
            status_rate_hz: 2.0,
            http: HttpSettings::default(),
            costmap_rate_window_s: 2.0,
            costmap_ring: DEFAULT_COSTMAP_RING,
            camera: CameraConfig::default(),
            zenoh: ZenohSettings::default(),
            record: None,
            recorder: RecorderConfig::default(),
        }
    }
}

impl ServeConfig {
    /// Reads a configuration file; unknown keys are rejected.
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        Self::parse(&text).with_context(|| format!("{}", path.display()))
    }

    /// Parses the file's text; a renamed key is rejected naming its new spelling.
    pub fn parse(text: &str) -> anyhow::Result<Self> {
        let table: toml::Table = toml::from_str(text)?;
        check_renamed_keys(&table)?;
        // Parsed again from the text so that errors point at a line.
        Ok(toml::from_str(text)?)
    }

    /// Checks rates, ids, the camera and the zenoh settings.
    pub fn validate(&self) -> anyhow::Result<()> {
        for (field, value) in [
            ("realtime_factor", self.realtime_factor),
            ("camera_rate_hz", self.camera_rate_hz),
            ("physics_dt_s", self.physics_dt_s),
            ("cmd_timeout_s", self.cmd_timeout_s),
            ("status_rate_hz", self.status_rate_hz),
            ("costmap_rate_window_s", self.costmap_rate_window_s),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(anyhow!("`{field}` must be a positive finite number, got {value}"));
            }
        }
        self.keys()?;
        self.robot()?;
        self.camera.validate().map_err(|e| anyhow!("`camera`: {e}"))?;
        self.zenoh.validate().map_err(|e| anyhow!("`zenoh`: {e}"))?;
        if self.recorder.backpressure != Backpressure::Drop {
            return Err(anyhow!(
                "`recorder.backpressure` must be \"drop\": the serve loop is real time and never waits for the recorder"
            ));
        }
        Ok(())
    }

    pub fn keys(&self) -> anyhow::Result<KeySpace> {
        KeySpace::new(self.key_prefix.clone()).map_err(|e| anyhow!("`key_prefix`: {e}"))
    }

    pub fn robot(&self) -> anyhow::Result<RobotId> {
        RobotId::new(self.robot_id.clone()).map_err(|e| anyhow!("`robot_id`: {e}"))
    }

    pub fn stepper_settings(&self) -> StepperSettings {
        StepperSettings { physics_dt_s: self.physics_dt_s, cmd_timeout_s: Some(self.cmd_timeout_s) }
    }
}

/// Old spellings still in `table`. `http` as a string is the old address; as a table it
/// is the new `[http]`, which `lac_shared::check_renamed` (path presence) cannot tell apart.
fn check_renamed_keys(table: &toml::Table) -> Result<(), RenamedKeyError> {
    match table.get("http") {
        Some(toml::Value::String(_)) => {
            Err(RenamedKeyError { old: "http".into(), new: "http.listen".into() })
        }
        _ => Ok(()),
    }
}

/// `{prefix}/sim/{id}/status`: the simulator's run state as JSON.
pub fn sim_status_key(keys: &KeySpace, id: &RobotId) -> String {
    format!("{}/sim/{id}/status", keys.prefix())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partial_file_keeps_defaults_and_rejects_typos() {
        let config: ServeConfig = toml::from_str(
            "camera_rate_hz = 5.0\ncamera = { width = 64, height = 48 }\n[zenoh]\nlisten = [\"tcp/127.0.0.1:0\"]\n",
        )
        .unwrap();
        assert_eq!(config.camera_rate_hz, 5.0);
        assert_eq!(config.camera.width, 64);
        assert_eq!(config.cmd_timeout_s, 0.5);
        assert!(!config.zenoh.multicast_scouting);
        config.validate().unwrap();
        assert!(toml::from_str::<ServeConfig>("camera_rate = 5.0").is_err());
        assert_eq!(config.record, None);
        let bad = ServeConfig { realtime_factor: 0.0, ..ServeConfig::default() };
        assert!(bad.validate().is_err());
    }

    #[test]
    fn http_is_a_table_with_a_socket_address() {
        let config = ServeConfig::parse("[http]\nlisten = \"0.0.0.0:9000\"\n").unwrap();
        assert_eq!(config.http.listen, "0.0.0.0:9000".parse::<SocketAddr>().unwrap());
        assert_eq!(ServeConfig::parse("").unwrap().http.listen, DEFAULT_HTTP);
        assert_eq!(DEFAULT_HTTP.to_string(), "127.0.0.1:8090");
        for bad in ["[http]\nlisten = \"not an address\"\n", "[http]\nport = 9000\n"] {
            assert!(ServeConfig::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_old_http_string_names_its_new_key() {
        let err = ServeConfig::parse("http = \"127.0.0.1:8090\"\n").unwrap_err();
        assert_eq!(err.to_string(), "key `http` was renamed to `http.listen`");
        // Anything else under `http` is not the old spelling; serde judges it.
        let err = ServeConfig::parse("http = 8090\n").unwrap_err();
        assert!(!err.to_string().contains("renamed"), "{err}");
    }

    #[test]
    fn record_path_and_recorder_table_with_a_real_time_backpressure_only() {
        let config = ServeConfig::parse(
            "record = \"out/serve.mcap\"\n[recorder]\nqueue_capacity = 8\njpeg_quality = 70\n",
        )
        .unwrap();
        assert_eq!(config.record.as_deref(), Some(Path::new("out/serve.mcap")));
        assert_eq!(config.recorder.queue_capacity, 8);
        assert_eq!(config.recorder.backpressure, Backpressure::Drop);
        config.validate().unwrap();
        let blocking = ServeConfig::parse("[recorder]\nbackpressure = \"block\"\n").unwrap();
        assert!(blocking.validate().unwrap_err().to_string().contains("recorder.backpressure"));
        assert!(ServeConfig::parse("[recorder]\nqueue = 8\n").is_err());
    }
}
