//! Hazard regions as `visualization_msgs/MarkerArray` for RViz and Foxglove: a
//! DELETEALL first (so regions that are gone disappear), then per region a flat cube
//! over its bounding box coloured by anxiety and a text marker "label (anxiety N)".

use lac_shared::ros2::msgs::geometry_msgs::{Point, Pose, Quaternion, Vector3};
use lac_shared::ros2::msgs::std_msgs::{ColorRGBA, Header};
use lac_shared::ros2::msgs::visualization_msgs::{Marker, MarkerArray};

use super::hazard_regions::HazardRegion;
use super::stamp::header;

/// The `ns` of every marker.
pub const MARKER_NAMESPACE: &str = "lac_hazards";
/// Height of a region's cube (m).
const REGION_HEIGHT_M: f64 = 0.05;
/// Height of the text above the floor (m), and its letter height.
const TEXT_Z_M: f64 = 0.6;
const TEXT_SIZE_M: f64 = 0.25;

/// Yellow (not scored) through orange to red (anxiety 3), half transparent.
fn anxiety_color(anxiety: u8) -> ColorRGBA {
    let (r, g, b) = match anxiety {
        0 => (1.0, 0.9, 0.2),
        1 => (1.0, 0.7, 0.1),
        2 => (1.0, 0.4, 0.0),
        _ => (0.9, 0.0, 0.0),
    };
    ColorRGBA { r, g, b, a: 0.5 }
}

fn marker(header: &Header, id: i32, marker_type: i32, x: f64, y: f64, z: f64) -> Marker {
    Marker {
        header: header.clone(),
        ns: MARKER_NAMESPACE.to_owned(),
        id,
        marker_type,
        action: Marker::ADD,
        pose: Pose { position: Point { x, y, z }, orientation: Quaternion::default() },
        ..Marker::default()
    }
}

/// The markers of `regions` in `frame_id` stamped `seconds`: marker 0 is DELETEALL, then
/// region `k` is cube `2k + 1` and text `2k + 2`.
pub fn hazard_markers(regions: &[HazardRegion], frame_id: &str, seconds: f64) -> MarkerArray {
    let header = header(frame_id, seconds);
    let mut markers = Vec::with_capacity(1 + 2 * regions.len());
    markers.push(Marker {
        header: header.clone(),
        ns: MARKER_NAMESPACE.to_owned(),
        action: Marker::DELETEALL,
        ..Marker::default()
    });
    for (k, region) in regions.iter().enumerate() {
        let id = 2 * k as i32 + 1;
        let (cx, cy) = region.center();
        let mut cube = marker(&header, id, Marker::CUBE, cx, cy, REGION_HEIGHT_M / 2.0);
        cube.scale = Vector3 {
            x: region.max.0 - region.min.0,
            y: region.max.1 - region.min.1,
            z: REGION_HEIGHT_M,
        };
        cube.color = anxiety_color(region.anxiety);
        markers.push(cube);
        let mut text = marker(&header, id + 1, Marker::TEXT_VIEW_FACING, cx, cy, TEXT_Z_M);
        text.scale = Vector3 { x: 0.0, y: 0.0, z: TEXT_SIZE_M };
        text.color = ColorRGBA { r: 1.0, g: 1.0, b: 1.0, a: 1.0 };
        text.text = format!("{} (anxiety {})", region.label, region.anxiety);
        markers.push(text);
    }
    MarkerArray { markers }
}
