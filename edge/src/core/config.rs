//! Configuration of the edge core: the map, planner and controller sections plus the
//! keyframe schedule, cloud-loss handling and goal behaviour. Loadable from TOML.

use serde::{Deserialize, Serialize};

use crate::control::MppiConfig;
use crate::map::MapConfig;
use crate::plan::PlannerConfig;

/// Everything the deterministic edge core needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EdgeConfig {
    /// Robot id, checked against frames and reports. Not a key of the core's table:
    /// configuration files give it at their top level (`robot_id`), the loader fills it.
    #[serde(skip)]
    pub robot_id: String,
    pub map: MapConfig,
    pub planner: PlannerConfig,
    pub controller: MppiConfig,
    pub keyframe: KeyframeConfig,
    pub cloud: CloudConfig,
    /// Seconds between D* Lite replans (0 = every frame).
    pub replan_interval_s: f64,
    /// The goal counts as reached within this distance.
    pub goal_tolerance_m: f64,
    /// Publish the cost map every n-th frame.
    pub costmap_every_n_frames: u32,
    /// Seed of the controller's sampling noise.
    pub seed: u64,
}

/// The planner's expansion budget per frame in the default configuration: about 3 ms of a
/// search from scratch on `lac-bench plan`'s machine (repairs cost more per expansion).
pub const FRAME_EXPANSIONS: usize = 12_000;

impl Default for EdgeConfig {
    fn default() -> Self {
        Self {
            robot_id: "go1".into(),
            map: MapConfig::default(),
            // Bound one frame's search; an unfinished search resumes on the next frame.
            planner: PlannerConfig {
                max_expansions: Some(FRAME_EXPANSIONS),
                ..PlannerConfig::default()
            },
            controller: MppiConfig::default(),
            keyframe: KeyframeConfig::default(),
            cloud: CloudConfig::default(),
            replan_interval_s: 0.0,
            goal_tolerance_m: 0.25,
            costmap_every_n_frames: 1,
            seed: 1,
        }
    }
}

/// When keyframes go to the cloud and how they are encoded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KeyframeConfig {
    /// Send keyframes at all (off for methods without a reasoner).
    pub enabled: bool,
    /// A new request starts when the previous one finished and at least this long after
    /// the previous request started (the paper: as soon as the VLM is free).
    pub min_interval_s: f64,
    /// JPEG quality 1..=100.
    pub jpeg_quality: u8,
}

impl Default for KeyframeConfig {
    fn default() -> Self {
        Self { enabled: true, min_interval_s: 0.0, jpeg_quality: 85 }
    }
}

/// Cloud loss handling.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CloudConfig {
    /// A keyframe query with no answer after this long counts as failed.
    pub query_timeout_s: f64,
    /// The hazard report in use is stale once older than this.
    pub stale_after_s: f64,
    /// After a failed or timed-out query, wait this long before the next keyframe.
    pub retry_after_s: f64,
}

impl Default for CloudConfig {
    fn default() -> Self {
        Self { query_timeout_s: 15.0, stale_after_s: 20.0, retry_after_s: 2.0 }
    }
}

/// A bad edge configuration value.
#[derive(Debug, thiserror::Error)]
#[error("edge config `{field}`: {reason}")]
pub struct EdgeConfigError {
    pub field: String,
    pub reason: String,
}

impl EdgeConfig {
    /// Checks every section; the error names the field.
    pub fn validate(&self) -> Result<(), EdgeConfigError> {
        let bad = |field: &str, reason: String| EdgeConfigError { field: field.into(), reason };
        lac_shared::keys::validate_id(&self.robot_id)
            .map_err(|e| bad("robot_id", e.to_string()))?;
        self.map.validate().map_err(|e| bad("map", e.to_string()))?;
        self.planner.validate().map_err(|e| bad("planner", e.to_string()))?;
        self.controller.validate().map_err(|e| bad("controller", e.to_string()))?;
        let nonneg = |field: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(bad(field, format!("{v} must be >= 0")))
            }
        };
        nonneg("keyframe.min_interval_s", self.keyframe.min_interval_s)?;
        nonneg("replan_interval_s", self.replan_interval_s)?;
        nonneg("goal_tolerance_m", self.goal_tolerance_m)?;
        if !(1..=100).contains(&self.keyframe.jpeg_quality) {
            return Err(bad("keyframe.jpeg_quality", "must be in 1..=100".into()));
        }
        if !(self.cloud.query_timeout_s.is_finite() && self.cloud.query_timeout_s > 0.0) {
            return Err(bad("cloud.query_timeout_s", "must be > 0".into()));
        }
        nonneg("cloud.stale_after_s", self.cloud.stale_after_s)?;
        nonneg("cloud.retry_after_s", self.cloud.retry_after_s)?;
        if self.costmap_every_n_frames == 0 {
            return Err(bad("costmap_every_n_frames", "must be >= 1".into()));
        }
        Ok(())
    }
}
