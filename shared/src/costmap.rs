//! The fused cost map the edge publishes on `lac/robot/{id}/costmap`, in ROS
//! OccupancyGrid semantics: `0` free, `1..=99` cost, `100` obstacle, `-1` unknown.
//! Cell `(col, row)` is `data[row * width + col]`; row 0 is the lowest y.

use crate::compact;
use crate::error::WireError;
use crate::geometry::Pose2;
use crate::limits::{Limits, check_finite, check_len, check_positive, check_robot_id};
use serde::{Deserialize, Serialize};

/// OccupancyGrid value of an unknown cell.
pub const COST_UNKNOWN: i8 = -1;
/// OccupancyGrid value of a free cell.
pub const COST_FREE: i8 = 0;
/// OccupancyGrid value of an obstacle.
pub const COST_OBSTACLE: i8 = 100;

/// A grid of costs with its placement in the world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CostMapMsg {
    pub robot_id: String,
    /// Time of the newest input folded into the map, seconds on the robot's clock.
    pub stamp: f64,
    /// Columns (x).
    pub width: u32,
    /// Rows (y).
    pub height: u32,
    /// Cell edge length in metres.
    pub resolution: f64,
    /// World x of the lower-left corner of cell (0, 0), metres.
    pub origin_x: f64,
    /// World y of the lower-left corner of cell (0, 0), metres.
    pub origin_y: f64,
    /// The robot's pose in the world when the map was published.
    pub robot_pose: Pose2,
    /// Row-major cell values.
    #[serde(with = "compact::i8s")]
    pub data: Vec<i8>,
}

impl CostMapMsg {
    /// The value at column `col`, row `row`, if inside the grid.
    pub fn get(&self, col: u32, row: u32) -> Option<i8> {
        if col >= self.width || row >= self.height {
            return None;
        }
        let index = u64::from(row) * u64::from(self.width) + u64::from(col);
        self.data.get(usize::try_from(index).ok()?).copied()
    }

    /// The cell containing world point `(x, y)`, if inside the grid.
    pub fn world_to_cell(&self, x: f64, y: f64) -> Option<(u32, u32)> {
        let col = ((x - self.origin_x) / self.resolution).floor();
        let row = ((y - self.origin_y) / self.resolution).floor();
        let inside = |v: f64, n: u32| v >= 0.0 && v < f64::from(n);
        (inside(col, self.width) && inside(row, self.height)).then_some((col as u32, row as u32))
    }

    /// Checks the robot id, stamp, grid size against `limits`, resolution and origin,
    /// robot pose, the cell count and that every value is `-1..=100`.
    pub fn validate(&self, limits: &Limits) -> Result<(), WireError> {
        check_robot_id("robot_id", &self.robot_id)?;
        check_finite("stamp", self.stamp)?;
        limits.check_grid("grid", self.width, self.height)?;
        check_positive("resolution", self.resolution)?;
        check_finite("origin_x", self.origin_x)?;
        check_finite("origin_y", self.origin_y)?;
        self.robot_pose.validate("robot_pose")?;
        let (w, h) = (self.width, self.height);
        let expected = u64::from(w) * u64::from(h);
        check_len("data", self.data.len(), expected, "cells", || format!("{w}x{h}"))?;
        if let Some(i) = self.data.iter().position(|v| !(COST_UNKNOWN..=COST_OBSTACLE).contains(v))
        {
            return Err(WireError::out_of_range(
                format!("data[{i}]"),
                self.data[i],
                "OccupancyGrid values are -1..=100",
            ));
        }
        Ok(())
    }
}
