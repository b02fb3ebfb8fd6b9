//! The `cloud.toml` configuration: zenoh session and key prefix, HTTP server, report
//! log, VLM endpoint, reasoning backend and its settings, wire limits. Every key is
//! optional; the defaults are the paper's and a local, safe deployment's. Durations are
//! seconds (`_s`, f64); a key that was renamed is rejected with its new name.

use crate::reason::{OpenAiSettings, OracleSettings, ReplaySettings};
use crate::seconds::{check_s, millis_s};
use crate::state::FleetLimits;
use crate::store::StoreSettings;
use crate::vlm::VlmSettings;
use lac_shared::{KeySpace, Limits, Renamed, ZenohSettings};
use serde::{Deserialize, Serialize};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};

/// Which backend answers keyframes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BackendKind {
    #[default]
    Openai,
    SceneOracle,
    Replay,
}

impl BackendKind {
    pub fn name(self) -> &'static str {
        match self {
            Self::Openai => "openai",
            Self::SceneOracle => "scene-oracle",
            Self::Replay => "replay",
        }
    }
}

/// `[reasoning]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReasoningSettings {
    pub backend: BackendKind,
    pub openai: OpenAiSettings,
    pub scene_oracle: OracleSettings,
    pub replay: ReplaySettings,
}

/// `[http]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HttpSettings {
    /// Set `enabled = false` to run without the HTTP server.
    pub enabled: bool,
    pub listen: SocketAddr,
    /// Environment variable holding the bearer token required by everything but `/healthz`.
    pub bearer_token_env: String,
    /// File holding the bearer token (wins over the environment variable).
    pub bearer_token_file: Option<PathBuf>,
    /// Largest accepted request body (the JPEG of `POST /api/v1/reason`).
    pub max_body_bytes: usize,
    /// Most reports one history request returns.
    pub max_history: usize,
}

impl Default for HttpSettings {
    fn default() -> Self {
        Self {
            enabled: true,
            listen: SocketAddr::from(([127, 0, 0, 1], 8088)),
            bearer_token_env: "LAC_CLOUD_TOKEN".into(),
            bearer_token_file: None,
            max_body_bytes: 8 << 20,
            max_history: 1000,
        }
    }
}

/// `[service]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ServiceSettings {
    /// Id of this cloud instance, in its liveliness key `lac/health/cloud/{id}`.
    pub cloud_id: String,
    /// How long shutdown waits for running cycles before leaving, seconds.
    pub shutdown_grace_s: f64,
    /// A robot is shown online this long after it was last heard from, seconds.
    pub link_timeout_s: f64,
    /// A robot not heard from for this long is forgotten (its image, cost map, status), seconds.
    pub robot_idle_evict_s: f64,
    /// Most robots tracked at once; a new robot past this is refused until one is evicted.
    pub max_robots: usize,
}

impl Default for ServiceSettings {
    fn default() -> Self {
        Self {
            cloud_id: "cloud".into(),
            shutdown_grace_s: 10.0,
            link_timeout_s: 10.0,
            robot_idle_evict_s: 600.0,
            max_robots: 1024,
        }
    }
}

impl ServiceSettings {
    /// The per-robot bounds of the fleet state and the scheduler.
    pub fn fleet_limits(&self) -> FleetLimits {
        FleetLimits {
            link_timeout_ms: millis_s(self.link_timeout_s),
            idle_evict_ms: millis_s(self.robot_idle_evict_s),
            max_robots: self.max_robots,
        }
    }
}

/// Keys renamed since earlier releases: an old spelling is an error naming the new one.
pub const RENAMED_KEYS: &[Renamed] = &[
    Renamed { old: "keys.prefix", new: "key_prefix" },
    Renamed { old: "keys", new: "key_prefix" },
    Renamed { old: "service.shutdown_grace_ms", new: "service.shutdown_grace_s" },
    Renamed { old: "service.link_timeout_ms", new: "service.link_timeout_s" },
    Renamed { old: "vlm.connect_timeout_ms", new: "vlm.connect_timeout_s" },
    Renamed { old: "vlm.request_timeout_ms", new: "vlm.request_timeout_s" },
    Renamed { old: "vlm.retry.initial_backoff_ms", new: "vlm.retry.initial_backoff_s" },
    Renamed { old: "vlm.retry.max_backoff_ms", new: "vlm.retry.max_backoff_s" },
    Renamed { old: "vlm.retry.max_retry_after_ms", new: "vlm.retry.max_retry_after_s" },
    Renamed {
        old: "reasoning.scene_oracle.reasoner_latency_ms",
        new: "reasoning.scene_oracle.reasoner_latency_s",
    },
    Renamed {
        old: "reasoning.scene_oracle.evaluator_latency_ms",
        new: "reasoning.scene_oracle.evaluator_latency_s",
    },
];

/// The top-level `key_prefix = "lac"` as a [`KeySpace`].
mod key_prefix {
    use lac_shared::KeySpace;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(keys: &KeySpace, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(keys.prefix())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<KeySpace, D::Error> {
        let prefix = String::deserialize(deserializer)?;
        KeySpace::new(prefix).map_err(serde::de::Error::custom)
    }
}

/// The whole configuration file.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CloudConfig {
    /// Every key lives under `{key_prefix}/...` (top-level `key_prefix`, default `lac`).
    #[serde(rename = "key_prefix", with = "key_prefix")]
    pub keys: KeySpace,
    pub service: ServiceSettings,
    pub zenoh: ZenohSettings,
    pub limits: Limits,
    pub http: HttpSettings,
    pub store: StoreSettings,
    pub vlm: VlmSettings,
    pub reasoning: ReasoningSettings,
    /// Folder relative paths (prompts, tables, replay files, store) are resolved against;
    /// the config file's folder. Not read from the file.
    #[serde(skip)]
    pub base_dir: PathBuf,
}

/// A configuration that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigFileError {
    #[error("cannot read config {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("config {path}: {message}")]
    Parse { path: PathBuf, message: String },
    #[error("config: {0}")]
    Invalid(String),
}

impl CloudConfig {
    /// Reads and checks a TOML config file.
    pub fn load(path: &Path) -> Result<Self, ConfigFileError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| ConfigFileError::Read { path: path.into(), source })?;
        let mut config = Self::parse(&text).map_err(|e| match e {
            ConfigFileError::Parse { message, .. } => {
                ConfigFileError::Parse { path: path.into(), message }
            }
            other => other,
        })?;
        config.base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        config.store.dir = config.resolve(&config.store.dir);
        Ok(config)
    }

    /// Parses TOML text (relative paths stay relative to the working directory).
    pub fn parse(text: &str) -> Result<Self, ConfigFileError> {
        let parse_error =
            |message: String| ConfigFileError::Parse { path: PathBuf::new(), message };
        let table: toml::Table =
            text.parse().map_err(|e: toml::de::Error| parse_error(e.to_string()))?;
        lac_shared::check_renamed(&table, RENAMED_KEYS).map_err(|e| parse_error(e.to_string()))?;
        let config: Self = toml::from_str(text).map_err(|e| parse_error(e.to_string()))?;
        config.validate()?;
        Ok(config)
    }

    /// A path from the config, resolved against the config file's folder.
    pub fn resolve(&self, path: &Path) -> PathBuf {
        self.base_dir.join(path)
    }

    pub fn validate(&self) -> Result<(), ConfigFileError> {
        let invalid = |m: String| Err(ConfigFileError::Invalid(m));
        self.zenoh.validate().map_err(|e| ConfigFileError::Invalid(e.to_string()))?;
        lac_shared::keys::validate_id(&self.service.cloud_id)
            .map_err(|e| ConfigFileError::Invalid(format!("service.cloud_id: {e}")))?;
        for (key, seconds) in [
            ("service.shutdown_grace_s", self.service.shutdown_grace_s),
            ("service.link_timeout_s", self.service.link_timeout_s),
            ("service.robot_idle_evict_s", self.service.robot_idle_evict_s),
            ("vlm.connect_timeout_s", self.vlm.connect_timeout_s),
            ("vlm.request_timeout_s", self.vlm.request_timeout_s),
            ("vlm.retry.initial_backoff_s", self.vlm.retry.initial_backoff_s),
            ("vlm.retry.max_backoff_s", self.vlm.retry.max_backoff_s),
            ("vlm.retry.max_retry_after_s", self.vlm.retry.max_retry_after_s),
            (
                "reasoning.scene_oracle.reasoner_latency_s",
                self.reasoning.scene_oracle.reasoner_latency_s,
            ),
            (
                "reasoning.scene_oracle.evaluator_latency_s",
                self.reasoning.scene_oracle.evaluator_latency_s,
            ),
        ] {
            check_s(key, seconds).map_err(ConfigFileError::Invalid)?;
        }
        if self.service.max_robots == 0 {
            return invalid("service.max_robots must be at least 1".into());
        }
        if self.vlm.max_concurrent_requests == 0 {
            return invalid("vlm.max_concurrent_requests must be at least 1".into());
        }
        if self.vlm.retry.max_attempts == 0 {
            return invalid("vlm.retry.max_attempts must be at least 1".into());
        }
        if self.store.segment_bytes < 4096 {
            return invalid("store.segment_bytes must be at least 4096".into());
        }
        if self.reasoning.backend == BackendKind::Replay
            && self.reasoning.replay.file.as_os_str().is_empty()
        {
            return invalid("reasoning.replay.file is required with backend = \"replay\"".into());
        }
        for stage in [&self.reasoning.openai.reasoner, &self.reasoning.openai.evaluator] {
            if stage.model.trim().is_empty() {
                return invalid("reasoning.openai model names must not be empty".into());
            }
            if !(0.0..=2.0).contains(&stage.temperature) {
                return invalid(format!("temperature {} is outside 0..2", stage.temperature));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_file_gives_the_defaults() {
        let config = CloudConfig::parse("").unwrap();
        assert_eq!(config.reasoning.openai.reasoner.model, "gpt-4o-2024-11-20");
        assert_eq!(config.reasoning.openai.evaluator.model, "gpt-4o-mini");
        assert_eq!(config.reasoning.openai.reasoner.temperature, 0.1);
        assert_eq!(config.http.listen.to_string(), "127.0.0.1:8088");
        assert!(!config.zenoh.multicast_scouting);
        assert_eq!(config.keys.prefix(), "lac");
    }

    #[test]
    fn the_example_config_parses() {
        let text = include_str!("../cloud.example.toml");
        let config = CloudConfig::parse(text).unwrap();
        assert_eq!(config.reasoning.backend, BackendKind::Openai);
    }

    #[test]
    fn mistakes_are_named() {
        let err = CloudConfig::parse("[vlm]\nbase_ur = \"x\"").unwrap_err().to_string();
        assert!(err.contains("base_ur"), "{err}");
        let err = CloudConfig::parse("[reasoning]\nbackend = \"replay\"").unwrap_err().to_string();
        assert!(err.contains("reasoning.replay.file"), "{err}");
        let err = CloudConfig::parse("[service]\ncloud_id = \"a/b\"").unwrap_err().to_string();
        assert!(err.contains("cloud_id"), "{err}");
        let err = CloudConfig::parse("[vlm]\nrequest_timeout_s = -1.0").unwrap_err().to_string();
        assert!(err.contains("vlm.request_timeout_s"), "{err}");
        let err = CloudConfig::parse("[service]\nmax_robots = 0").unwrap_err().to_string();
        assert!(err.contains("service.max_robots"), "{err}");
        let err = CloudConfig::parse("key_prefix = \"a//b\"").unwrap_err().to_string();
        assert!(err.contains("key_prefix"), "{err}");
    }

    #[test]
    fn renamed_keys_name_their_new_spelling() {
        for (old, new) in [
            ("[keys]\nprefix = \"lac\"", "key_prefix"),
            ("[service]\nshutdown_grace_ms = 100", "service.shutdown_grace_s"),
            ("[service]\nlink_timeout_ms = 100", "service.link_timeout_s"),
            ("[vlm]\nconnect_timeout_ms = 100", "vlm.connect_timeout_s"),
            ("[vlm]\nrequest_timeout_ms = 100", "vlm.request_timeout_s"),
            ("[vlm.retry]\ninitial_backoff_ms = 100", "vlm.retry.initial_backoff_s"),
            ("[vlm.retry]\nmax_backoff_ms = 100", "vlm.retry.max_backoff_s"),
            ("[vlm.retry]\nmax_retry_after_ms = 100", "vlm.retry.max_retry_after_s"),
            (
                "[reasoning.scene_oracle]\nreasoner_latency_ms = 1.0",
                "reasoning.scene_oracle.reasoner_latency_s",
            ),
            (
                "[reasoning.scene_oracle]\nevaluator_latency_ms = 1.0",
                "reasoning.scene_oracle.evaluator_latency_s",
            ),
        ] {
            let err = CloudConfig::parse(old).unwrap_err().to_string();
            assert!(err.contains(&format!("was renamed to `{new}`")), "{old}: {err}");
        }
    }

    #[test]
    fn new_spellings_are_read() {
        let config = CloudConfig::parse(
            "key_prefix = \"site1/lac\"\n[service]\nlink_timeout_s = 2.5\nrobot_idle_evict_s = 30.0\nmax_robots = 8\n[vlm]\nrequest_timeout_s = 1.5\n[reasoning.scene_oracle]\nreasoner_latency_s = 0.3\n",
        )
        .unwrap();
        assert_eq!(config.keys.prefix(), "site1/lac");
        assert_eq!(
            config.service.fleet_limits(),
            FleetLimits { link_timeout_ms: 2_500, idle_evict_ms: 30_000, max_robots: 8 }
        );
        assert_eq!(config.vlm.request_timeout_s, 1.5);
        assert_eq!(config.reasoning.scene_oracle.reasoner_latency_s, 0.3);
        // The defaults of the new keys.
        let defaults = CloudConfig::default().service;
        assert_eq!((defaults.robot_idle_evict_s, defaults.max_robots), (600.0, 1024));
    }
}
