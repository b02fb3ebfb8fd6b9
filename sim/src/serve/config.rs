//! Settings of `lac-sim serve`: the optional TOML file (`[zenoh]` table, camera, rates,
//! ids) with defaults; command-line flags override it field by field.

use std::path::Path;

use anyhow::{Context, anyhow};
use lac_shared::{KeySpace, RobotId, ZenohSettings};
use serde::Deserialize;

use super::observed::DEFAULT_COSTMAP_RING;
use crate::render::{CameraConfig, DEFAULT_CAMERA_RATE_HZ};
use crate::stepper::{DEFAULT_CMD_TIMEOUT_S, DEFAULT_PHYSICS_DT_S, StepperSettings};

/// Default HTTP address of the status server.
pub const DEFAULT_HTTP: &str = "127.0.0.1:8090";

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
/// http = "127.0.0.1:8090"
/// camera = { width = 320, height = 240 }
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
    /// Address of the HTTP status server.
    pub http: String,
    /// Window of `costmap_rate_hz` in `/status`, wall seconds.
    pub costmap_rate_window_s: f64,
    /// Cost-map arrival times kept for `/costmaps`.
    pub costmap_ring: usize,
    pub camera: CameraConfig,
    pub zenoh: ZenohSettings,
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
            http: DEFAULT_HTTP.into(),
            costmap_rate_window_s: 2.0,
            costmap_ring: DEFAULT_COSTMAP_RING,
            camera: CameraConfig::default(),
            zenoh: ZenohSettings::default(),
        }
    }
}

impl ServeConfig {
    /// Reads a configuration file; unknown keys are rejected.
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        toml::from_str(&text).with_context(|| format!("{}", path.display()))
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
        let bad = ServeConfig { realtime_factor: 0.0, ..ServeConfig::default() };
        assert!(bad.validate().is_err());
    }
}
