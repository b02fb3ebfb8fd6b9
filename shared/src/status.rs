//! The edge's status published on `lac/robot/{id}/status` as JSON: input and output
//! rates, per-stage timings, the cloud link state, the age of the hazard report in use,
//! counters (rejected frames, failed queries ...) and a summary of the map's hazard
//! memory, for dashboards, alerting and restart checks.

use crate::codec::{JsonMessage, decode_json, encode_json};
use crate::error::WireError;
use crate::limits::{Limits, check_finite, check_non_negative, check_robot_id};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Whether the edge can currently reach a cloud reasoner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CloudLink {
    /// A cloud liveliness token is present and recent queries were answered.
    Up,
    /// No cloud token, or queries get no replies.
    Down,
    /// Not yet known (just started).
    #[default]
    Unknown,
}

/// One status snapshot of a robot's edge process.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EdgeStatus {
    pub robot_id: String,
    /// Time of the snapshot, seconds on the robot's clock.
    pub stamp: f64,
    /// Rate of accepted RGB-D frames, Hz.
    #[serde(default)]
    pub frame_rate_hz: f64,
    /// Rate of published cost maps, Hz.
    #[serde(default)]
    pub costmap_rate_hz: f64,
    /// Recent duration of each pipeline stage in milliseconds (`segment`, `project`, ...).
    #[serde(default)]
    pub stage_ms: BTreeMap<String, f64>,
    #[serde(default)]
    pub cloud_link: CloudLink,
    /// Age of the hazard report in use, seconds; `None` before the first report.
    #[serde(default)]
    pub report_age_s: Option<f64>,
    /// Keyframe sequence number of the hazard report in use.
    #[serde(default)]
    pub report_keyframe_seq: Option<u64>,
    /// The report in use is older than the configured staleness limit.
    #[serde(default)]
    pub report_stale: bool,
    /// Monotonic counters since start (`frames_rejected`, `reason_timeouts`, ...).
    #[serde(default)]
    pub counters: BTreeMap<String, u64>,
    /// What the map holds; `None` before the map exists (no frame yet, nothing restored).
    #[serde(default)]
    pub map: Option<MapSummary>,
}

/// Counts and a digest of the map's memory, cheap to compare across restarts.
///
/// `hazard_digest` is FNV-1a (64 bit) over the accepted hazard cells sorted by world
/// cell `(ix, iy)`, each fed as `ix` (i64 LE), `iy` (i64 LE), level (u8), label length
/// (u32 LE) and label bytes; world cell `ix = round(origin_x / resolution) + x`
/// (likewise `iy`), so the digest does not depend on where the rolling window sits.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MapSummary {
    /// Window size in cells.
    pub width: u32,
    pub height: u32,
    /// Metres per cell.
    pub resolution: f64,
    /// World position of the outer corner of cell (0, 0), metres.
    pub origin_x: f64,
    pub origin_y: f64,
    /// Accepted hazard cells (any level, including detected but not yet scored).
    #[serde(default)]
    pub hazard_cells: u64,
    /// Accepted hazard cells per anxiety level 0..3; level 0 is detected, not yet scored.
    #[serde(default)]
    pub hazard_cells_by_level: [u64; 4],
    #[serde(default)]
    pub hazard_digest: u64,
    /// Cells that are currently an obstacle (observed or from the prior map).
    #[serde(default)]
    pub obstacle_cells: u64,
    /// Accepted hazard cells the window has left behind, kept for when it returns.
    #[serde(default)]
    pub remembered_hazard_cells: u64,
    /// Hazard cells that left the window while that memory was full, since the edge started.
    #[serde(default)]
    pub forgotten_hazard_cells: u64,
}

impl MapSummary {
    /// Checks the grid size and placement, and that the counts fit the grid and agree.
    pub fn validate(&self, limits: &Limits) -> Result<(), WireError> {
        limits.check_grid("map", self.width, self.height)?;
        check_finite("map.resolution", self.resolution)?;
        if self.resolution <= 0.0 {
            return Err(WireError::out_of_range("map.resolution", self.resolution, "must be > 0"));
        }
        check_finite("map.origin_x", self.origin_x)?;
        check_finite("map.origin_y", self.origin_y)?;
        let cells = u64::from(self.width) * u64::from(self.height);
        for (field, count) in
            [("map.hazard_cells", self.hazard_cells), ("map.obstacle_cells", self.obstacle_cells)]
        {
            if count > cells {
                return Err(WireError::out_of_range(
                    field,
                    count,
                    format!("more than the {cells} cells of the map"),
                ));
            }
        }
        let by_level = self.hazard_cells_by_level.iter().try_fold(0u64, |a, &n| a.checked_add(n));
        if by_level != Some(self.hazard_cells) {
            return Err(WireError::Invalid {
                field: "map.hazard_cells_by_level".into(),
                reason: format!("does not add up to hazard_cells = {}", self.hazard_cells),
            });
        }
        Ok(())
    }
}

impl EdgeStatus {
    /// Checks the robot id, finite stamp, non-negative rates, timings and age, the sizes
    /// of both maps, and the map summary.
    pub fn validate(&self, limits: &Limits) -> Result<(), WireError> {
        check_robot_id("robot_id", &self.robot_id)?;
        check_finite("stamp", self.stamp)?;
        check_non_negative("frame_rate_hz", self.frame_rate_hz)?;
        check_non_negative("costmap_rate_hz", self.costmap_rate_hz)?;
        limits.check_list("stage_ms", self.stage_ms.len())?;
        for (stage, ms) in &self.stage_ms {
            limits.check_string("stage_ms key", stage)?;
            check_non_negative(&format!("stage_ms.{stage}"), *ms)?;
        }
        if let Some(age) = self.report_age_s {
            check_non_negative("report_age_s", age)?;
        }
        limits.check_list("counters", self.counters.len())?;
        for name in self.counters.keys() {
            limits.check_string("counters key", name)?;
        }
        if let Some(map) = &self.map {
            map.validate(limits)?;
        }
        Ok(())
    }

    /// Validates (value rules only, see [`crate::codec::encode_json`]) and encodes as JSON
    /// with `format_version`.
    pub fn to_json(&self) -> Result<Vec<u8>, WireError> {
        encode_json(self)
    }

    /// Decodes and validates JSON.
    pub fn from_json(bytes: &[u8], limits: &Limits) -> Result<Self, WireError> {
        decode_json(bytes, limits)
    }
}

impl JsonMessage for EdgeStatus {
    const NAME: &'static str = "edge status";
    fn check(&self, limits: &Limits) -> Result<(), WireError> {
        self.validate(limits)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary() -> MapSummary {
        MapSummary {
            width: 400,
            height: 400,
            resolution: 0.05,
            origin_x: -10.0,
            origin_y: -10.0,
            hazard_cells: 7,
            hazard_cells_by_level: [1, 0, 2, 4],
            hazard_digest: 0xdead_beef_0123_4567,
            obstacle_cells: 120,
            remembered_hazard_cells: 31,
            forgotten_hazard_cells: 2,
        }
    }

    fn status(map: Option<MapSummary>) -> EdgeStatus {
        EdgeStatus { robot_id: "go1".into(), stamp: 1.0, map, ..Default::default() }
    }

    #[test]
    fn the_map_summary_round_trips_and_old_json_decodes() {
        let limits = Limits::default();
        let with_map = status(Some(summary()));
        let json = with_map.to_json().unwrap();
        assert_eq!(EdgeStatus::from_json(&json, &limits), Ok(with_map));
        let old = EdgeStatus::from_json(br#"{"robot_id": "go1", "stamp": 1}"#, &limits).unwrap();
        assert_eq!(old.map, None);
        // The full u64 digest survives JSON.
        let text = String::from_utf8(json).unwrap();
        assert!(text.contains(&format!("\"hazard_digest\":{}", 0xdead_beef_0123_4567u64)));
    }

    #[test]
    fn bad_map_summaries_are_named() {
        let limits = Limits::default();
        let field = |m: MapSummary| match status(Some(m)).validate(&limits) {
            Err(WireError::OutOfRange { field, .. })
            | Err(WireError::Invalid { field, .. })
            | Err(WireError::NonFinite { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        assert_eq!(field(MapSummary { resolution: 0.0, ..summary() }), "map.resolution");
        assert_eq!(field(MapSummary { origin_y: f64::NAN, ..summary() }), "map.origin_y");
        assert_eq!(field(MapSummary { hazard_cells: 8, ..summary() }), "map.hazard_cells_by_level");
        assert_eq!(
            field(MapSummary { obstacle_cells: 160_001, ..summary() }),
            "map.obstacle_cells"
        );
        let huge = MapSummary { hazard_cells_by_level: [u64::MAX, 1, 0, 0], ..summary() };
        assert_eq!(field(huge), "map.hazard_cells_by_level");
        assert!(status(Some(MapSummary { width: 0, ..summary() })).validate(&limits).is_err());
    }
}
