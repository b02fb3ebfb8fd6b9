//! Zenoh key expressions of the LaC wire, built from a configurable prefix (default `lac`).
//! Builders take a validated [`RobotId`], so every key they return is a concrete key;
//! [`KeySpace::parse`] goes the other way and recovers the topic and id from a key.

use serde::{Deserialize, Serialize};
use std::fmt;

/// Longest robot or cloud instance id, in bytes.
pub const MAX_ID_BYTES: usize = 64;
/// Longest key prefix, in bytes.
pub const MAX_PREFIX_BYTES: usize = 128;
/// The default key prefix.
pub const DEFAULT_PREFIX: &str = "lac";

/// Characters an id may not contain: key separators and zenoh wildcard/reserved symbols.
const FORBIDDEN_ID_CHARS: [char; 5] = ['/', '*', '$', '?', '#'];

/// Why an id, prefix or key was rejected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum KeyError {
    #[error("id is empty")]
    EmptyId,
    #[error("id is {len} bytes, limit {MAX_ID_BYTES}")]
    IdTooLong { len: usize },
    #[error("id {id:?} contains the forbidden character {ch:?}")]
    ForbiddenChar { id: String, ch: char },
    #[error(
        "prefix {0:?} is invalid: must be 1..=128 bytes of non-empty `/`-separated chunks without `* $ ? #` or whitespace"
    )]
    BadPrefix(String),
    #[error("key {0:?} is not under this key space's prefix")]
    ForeignKey(String),
    #[error("key {0:?} is not a known LaC key")]
    UnknownKey(String),
}

/// Checks an id: non-empty, at most [`MAX_ID_BYTES`], no `/ * $ ? #`, no whitespace or
/// control characters.
pub fn validate_id(id: &str) -> Result<(), KeyError> {
    if id.is_empty() {
        return Err(KeyError::EmptyId);
    }
    if id.len() > MAX_ID_BYTES {
        return Err(KeyError::IdTooLong { len: id.len() });
    }
    if let Some(ch) =
        id.chars().find(|c| FORBIDDEN_ID_CHARS.contains(c) || c.is_whitespace() || c.is_control())
    {
        return Err(KeyError::ForbiddenChar { id: id.to_string(), ch });
    }
    Ok(())
}

/// A robot (or cloud instance) id that is safe to place in a key expression chunk.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct RobotId(String);

impl RobotId {
    /// Validates and wraps an id.
    pub fn new(id: impl Into<String>) -> Result<Self, KeyError> {
        let id = id.into();
        validate_id(&id)?;
        Ok(RobotId(id))
    }

    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl TryFrom<String> for RobotId {
    type Error = KeyError;
    fn try_from(id: String) -> Result<Self, KeyError> {
        RobotId::new(id)
    }
}

impl std::str::FromStr for RobotId {
    type Err = KeyError;
    fn from_str(id: &str) -> Result<Self, KeyError> {
        RobotId::new(id)
    }
}

impl From<RobotId> for String {
    fn from(id: RobotId) -> String {
        id.0
    }
}

impl AsRef<str> for RobotId {
    fn as_ref(&self) -> &str {
        &self.0
    }
}

impl fmt::Display for RobotId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// The per-robot topics under `{prefix}/robot/{id}/`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RobotTopic {
    Rgbd,
    CmdVel,
    Costmap,
    Hazards,
    Status,
    Goal,
}

impl RobotTopic {
    pub const ALL: [RobotTopic; 6] = [
        RobotTopic::Rgbd,
        RobotTopic::CmdVel,
        RobotTopic::Costmap,
        RobotTopic::Hazards,
        RobotTopic::Status,
        RobotTopic::Goal,
    ];

    /// The last key chunk of the topic.
    pub fn suffix(self) -> &'static str {
        match self {
            RobotTopic::Rgbd => "rgbd",
            RobotTopic::CmdVel => "cmd_vel",
            RobotTopic::Costmap => "costmap",
            RobotTopic::Hazards => "hazards",
            RobotTopic::Status => "status",
            RobotTopic::Goal => "goal",
        }
    }

    fn from_suffix(suffix: &str) -> Option<Self> {
        RobotTopic::ALL.into_iter().find(|t| t.suffix() == suffix)
    }
}

/// What a concrete key addresses, as recovered by [`KeySpace::parse`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ParsedKey {
    /// `{prefix}/robot/{id}/{topic}`
    Robot { id: RobotId, topic: RobotTopic },
    /// `{prefix}/cloud/reason/{id}`
    Reason(RobotId),
    /// `{prefix}/health/edge/{id}`
    HealthEdge(RobotId),
    /// `{prefix}/health/cloud/{id}`
    HealthCloud(RobotId),
}

impl ParsedKey {
    /// The id the key carries (robot id, or cloud instance id for cloud health).
    pub fn id(&self) -> &RobotId {
        match self {
            ParsedKey::Robot { id, .. }
            | ParsedKey::Reason(id)
            | ParsedKey::HealthEdge(id)
            | ParsedKey::HealthCloud(id) => id,
        }
    }
}

/// The key expressions of one LaC deployment, all under one prefix.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "KeySpaceConfig", into = "KeySpaceConfig")]
pub struct KeySpace {
    prefix: String,
}

/// The configuration form of [`KeySpace`]: `prefix = "lac"`.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct KeySpaceConfig {
    #[serde(default = "default_prefix")]
    prefix: String,
}

fn default_prefix() -> String {
    DEFAULT_PREFIX.to_string()
}

impl TryFrom<KeySpaceConfig> for KeySpace {
    type Error = KeyError;
    fn try_from(config: KeySpaceConfig) -> Result<Self, KeyError> {
        KeySpace::new(config.prefix)
    }
}

impl From<KeySpace> for KeySpaceConfig {
    fn from(space: KeySpace) -> Self {
        KeySpaceConfig { prefix: space.prefix }
    }
}

impl Default for KeySpace {
    fn default() -> Self {
        KeySpace { prefix: default_prefix() }
    }
}

impl KeySpace {
    /// A key space under `prefix`, which may itself have several chunks (`site1/lac`).
    pub fn new(prefix: impl Into<String>) -> Result<Self, KeyError> {
        let prefix = prefix.into();
        let chunks_ok = prefix.split('/').all(|chunk| validate_id(chunk).is_ok());
        if prefix.is_empty() || prefix.len() > MAX_PREFIX_BYTES || !chunks_ok {
            return Err(KeyError::BadPrefix(prefix));
        }
        Ok(KeySpace { prefix })
    }

    pub fn prefix(&self) -> &str {
        &self.prefix
    }

    /// `{prefix}/robot/{id}/{topic}`
    pub fn robot_topic(&self, id: &RobotId, topic: RobotTopic) -> String {
        format!("{}/robot/{id}/{}", self.prefix, topic.suffix())
    }

    /// `{prefix}/robot/*/{topic}`: one topic of every robot.
    pub fn robot_topic_wildcard(&self, topic: RobotTopic) -> String {
        format!("{}/robot/*/{}", self.prefix, topic.suffix())
    }

    /// `{prefix}/robot/{id}/rgbd`: RGB-D frames, driver/sim -> edge.
    pub fn rgbd(&self, id: &RobotId) -> String {
        self.robot_topic(id, RobotTopic::Rgbd)
    }

    /// `{prefix}/robot/{id}/cmd_vel`: velocity commands, edge -> driver/sim.
    pub fn cmd_vel(&self, id: &RobotId) -> String {
        self.robot_topic(id, RobotTopic::CmdVel)
    }

    /// `{prefix}/robot/{id}/costmap`: fused cost map, edge -> any.
    pub fn costmap(&self, id: &RobotId) -> String {
        self.robot_topic(id, RobotTopic::Costmap)
    }

    /// `{prefix}/robot/{id}/hazards`: the hazard report in use, edge -> any.
    pub fn hazards(&self, id: &RobotId) -> String {
        self.robot_topic(id, RobotTopic::Hazards)
    }

    /// `{prefix}/robot/{id}/status`: rates, timings, link state, edge -> any.
    pub fn status(&self, id: &RobotId) -> String {
        self.robot_topic(id, RobotTopic::Status)
    }

    /// `{prefix}/robot/{id}/goal`: navigation goal, any -> edge.
    pub fn goal(&self, id: &RobotId) -> String {
        self.robot_topic(id, RobotTopic::Goal)
    }

    /// `{prefix}/cloud/reason/{id}`: reasoning query, edge -> cloud.
    pub fn reason(&self, id: &RobotId) -> String {
        format!("{}/cloud/reason/{id}", self.prefix)
    }

    /// `{prefix}/cloud/reason/**`: what a cloud worker serves.
    pub fn reason_wildcard(&self) -> String {
        format!("{}/cloud/reason/**", self.prefix)
    }

    /// `{prefix}/health/edge/{id}`: liveliness token of a robot's edge.
    pub fn health_edge(&self, id: &RobotId) -> String {
        format!("{}/health/edge/{id}", self.prefix)
    }

    /// `{prefix}/health/edge/*`: every edge's liveliness token.
    pub fn health_edge_wildcard(&self) -> String {
        format!("{}/health/edge/*", self.prefix)
    }

    /// `{prefix}/health/cloud/{id}`: liveliness token of a cloud instance.
    pub fn health_cloud(&self, id: &RobotId) -> String {
        format!("{}/health/cloud/{id}", self.prefix)
    }

    /// `{prefix}/health/cloud/*`: every cloud instance's token (what the edge watches).
    pub fn health_cloud_wildcard(&self) -> String {
        format!("{}/health/cloud/*", self.prefix)
    }

    /// Recovers what a concrete key addresses.
    pub fn parse(&self, key: &str) -> Result<ParsedKey, KeyError> {
        let rest = key
            .strip_prefix(self.prefix.as_str())
            .and_then(|rest| rest.strip_prefix('/'))
            .ok_or_else(|| KeyError::ForeignKey(key.to_string()))?;
        let unknown = || KeyError::UnknownKey(key.to_string());
        let chunks: Vec<&str> = rest.split('/').collect();
        match chunks.as_slice() {
            ["robot", id, suffix] => {
                let topic = RobotTopic::from_suffix(suffix).ok_or_else(unknown)?;
                Ok(ParsedKey::Robot { id: RobotId::new(*id)?, topic })
            }
            ["cloud", "reason", id] => Ok(ParsedKey::Reason(RobotId::new(*id)?)),
            ["health", "edge", id] => Ok(ParsedKey::HealthEdge(RobotId::new(*id)?)),
            ["health", "cloud", id] => Ok(ParsedKey::HealthCloud(RobotId::new(*id)?)),
            _ => Err(unknown()),
        }
    }

    /// The robot (or cloud instance) id of a concrete key.
    pub fn robot_id_of(&self, key: &str) -> Result<RobotId, KeyError> {
        self.parse(key).map(|parsed| parsed.id().clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn go1() -> RobotId {
        RobotId::new("go1").unwrap()
    }

    #[test]
    fn builders_follow_the_wire_table() {
        let keys = KeySpace::default();
        let id = go1();
        assert_eq!(keys.rgbd(&id), "lac/robot/go1/rgbd");
        assert_eq!(keys.cmd_vel(&id), "lac/robot/go1/cmd_vel");
        assert_eq!(keys.costmap(&id), "lac/robot/go1/costmap");
        assert_eq!(keys.hazards(&id), "lac/robot/go1/hazards");
        assert_eq!(keys.status(&id), "lac/robot/go1/status");
        assert_eq!(keys.goal(&id), "lac/robot/go1/goal");
        assert_eq!(keys.reason(&id), "lac/cloud/reason/go1");
        assert_eq!(keys.reason_wildcard(), "lac/cloud/reason/**");
        assert_eq!(keys.health_edge(&id), "lac/health/edge/go1");
        assert_eq!(keys.health_cloud(&id), "lac/health/cloud/go1");
        assert_eq!(keys.health_cloud_wildcard(), "lac/health/cloud/*");
        assert_eq!(keys.health_edge_wildcard(), "lac/health/edge/*");
        assert_eq!(keys.robot_topic_wildcard(RobotTopic::Status), "lac/robot/*/status");
    }

    #[test]
    fn custom_prefix_with_several_chunks() {
        let keys = KeySpace::new("site1/lac").unwrap();
        assert_eq!(keys.status(&go1()), "site1/lac/robot/go1/status");
        assert_eq!(
            keys.parse("site1/lac/robot/go1/status"),
            Ok(ParsedKey::Robot { id: go1(), topic: RobotTopic::Status })
        );
    }

    #[test]
    fn bad_prefixes_are_rejected() {
        for prefix in ["", "/lac", "lac/", "la*c", "a//b", "lac/**", "l c", "lac#"] {
            assert!(KeySpace::new(prefix).is_err(), "{prefix:?} accepted");
        }
    }

    #[test]
    fn ids_are_validated() {
        assert_eq!(validate_id(""), Err(KeyError::EmptyId));
        assert_eq!(validate_id(&"a".repeat(65)), Err(KeyError::IdTooLong { len: 65 }));
        assert!(validate_id(&"a".repeat(64)).is_ok());
        for (id, ch) in [("a/b", '/'), ("*", '*'), ("a$", '$'), ("a?b", '?'), ("#", '#')] {
            assert_eq!(validate_id(id), Err(KeyError::ForbiddenChar { id: id.into(), ch }));
        }
        assert!(validate_id("go 1").is_err());
        assert!(validate_id("go\n1").is_err());
        assert!(validate_id("go1-west_2.a").is_ok());
        assert!(validate_id("ロボット").is_ok());
    }

    #[test]
    fn parse_recovers_every_builder() {
        let keys = KeySpace::default();
        let id = RobotId::new("r-7").unwrap();
        for topic in RobotTopic::ALL {
            let key = keys.robot_topic(&id, topic);
            assert_eq!(keys.parse(&key), Ok(ParsedKey::Robot { id: id.clone(), topic }));
            assert_eq!(keys.robot_id_of(&key), Ok(id.clone()));
        }
        assert_eq!(keys.parse(&keys.reason(&id)), Ok(ParsedKey::Reason(id.clone())));
        assert_eq!(keys.parse(&keys.health_edge(&id)), Ok(ParsedKey::HealthEdge(id.clone())));
        assert_eq!(keys.parse(&keys.health_cloud(&id)), Ok(ParsedKey::HealthCloud(id.clone())));
    }

    #[test]
    fn parse_rejects_foreign_unknown_and_wildcard_keys() {
        let keys = KeySpace::default();
        assert!(matches!(keys.parse("other/robot/go1/rgbd"), Err(KeyError::ForeignKey(_))));
        assert!(matches!(keys.parse("lacx/robot/go1/rgbd"), Err(KeyError::ForeignKey(_))));
        assert!(matches!(keys.parse("lac/robot/go1/odom"), Err(KeyError::UnknownKey(_))));
        assert!(matches!(keys.parse("lac/robot/go1"), Err(KeyError::UnknownKey(_))));
        assert!(matches!(keys.parse("lac/robot/go1/rgbd/x"), Err(KeyError::UnknownKey(_))));
        assert!(matches!(keys.parse("lac/robot/*/rgbd"), Err(KeyError::ForbiddenChar { .. })));
        assert!(matches!(keys.parse("lac/cloud/reason/**"), Err(KeyError::ForbiddenChar { .. })));
        assert_eq!(keys.parse("lac/robot//rgbd"), Err(KeyError::EmptyId));
    }

    #[test]
    fn key_space_and_ids_deserialize_with_validation() {
        let keys: KeySpace = serde_json::from_str(r#"{"prefix": "fleet/lac"}"#).unwrap();
        assert_eq!(keys.prefix(), "fleet/lac");
        let keys: KeySpace = serde_json::from_str("{}").unwrap();
        assert_eq!(keys, KeySpace::default());
        assert!(serde_json::from_str::<KeySpace>(r#"{"prefix": "a/*"}"#).is_err());
        let id: RobotId = serde_json::from_str(r#""go1""#).unwrap();
        assert_eq!(id.as_str(), "go1");
        assert!(serde_json::from_str::<RobotId>(r#""go/1""#).is_err());
    }
}
