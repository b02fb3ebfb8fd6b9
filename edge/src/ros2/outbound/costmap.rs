//! The fused cost map as `nav_msgs/OccupancyGrid`. The edge's cost map already has
//! OccupancyGrid semantics (0 free, 1..=99 cost, 100 obstacle, -1 unknown; row 0 at the
//! lowest y), so cells are copied as they are and the origin is cell (0, 0)'s corner.

use lac_shared::CostMapMsg;
use lac_shared::ros2::msgs::geometry_msgs::{Point, Pose, Quaternion};
use lac_shared::ros2::msgs::nav_msgs::{MapMetaData, OccupancyGrid};

use super::stamp::header;

/// `map` in `frame_id` (the world frame the edge maps in), stamped with the map's stamp.
pub fn occupancy_grid(map: &CostMapMsg, frame_id: &str) -> OccupancyGrid {
    let header = header(frame_id, map.stamp);
    OccupancyGrid {
        info: MapMetaData {
            map_load_time: header.stamp,
            resolution: map.resolution as f32,
            width: map.width,
            height: map.height,
            origin: Pose {
                position: Point { x: map.origin_x, y: map.origin_y, z: 0.0 },
                orientation: Quaternion::default(),
            },
        },
        data: map.data.clone(),
        header,
    }
}
