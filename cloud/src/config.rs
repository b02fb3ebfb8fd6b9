//! The `cloud.toml` configuration: zenoh session and key prefix, HTTP server, report
//! log, VLM endpoint, reasoning backend and its settings, wire limits. Every key is
//! optional; the defaults are the paper's and a local, safe deployment's.

use crate::reason::{OpenAiSettings, OracleSettings, ReplaySettings};
use crate::store::StoreSettings;
use crate::vlm::VlmSettings;
use lac_shared::{KeySpace, Limits, ZenohSettings};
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
    /// How long shutdown waits for running cycles before leaving.
    pub shutdown_grace_ms: u64,
    /// A robot is shown online this long after it was last heard from.
    pub link_timeout_ms: u64,
}

impl Default for ServiceSettings {
    fn default() -> Self {
        Self { cloud_id: "cloud".into(), shutdown_grace_ms: 10_000, link_timeout_ms: 10_000 }
    }
}

/// The whole configuration file.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CloudConfig {
    pub service: ServiceSettings,
    pub zenoh: ZenohSettings,
    pub keys: KeySpace,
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
        let config: Self = toml::from_str(text)
            .map_err(|e| ConfigFileError::Parse { path: PathBuf::new(), message: e.to_string() })?;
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
    }
}
