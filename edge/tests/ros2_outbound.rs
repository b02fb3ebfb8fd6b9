//! The ROS 2 output conversions against independent expectations: hazard regions against
//! a brute-force union-find over random grids, goal headings against the closed form of
//! a yaw quaternion, path headings against the segment directions, markers' layout.

use lac_edge::map::grid::GridGeometry;
use lac_edge::map::hazard::NO_LABEL;
use lac_edge::ros2::outbound::hazard_regions::find_regions;
use lac_edge::ros2::outbound::{
    GoalError, HazardRegion, goal_from_pose, hazard_markers, occupancy_grid, path_message,
};
use lac_shared::ros2::msgs::geometry_msgs::{PoseStamped, Quaternion};
use lac_shared::ros2::msgs::visualization_msgs::Marker;
use lac_shared::{CostMapMsg, Pose2};
use proptest::prelude::*;

/// Brute force: repeatedly merge 4-neighbours of one label until nothing changes.
fn brute_regions(
    w: usize,
    h: usize,
    labels: &[u16],
    levels: &[u8],
) -> Vec<(u16, usize, u8, [usize; 4])> {
    let n = w * h;
    let mut group: Vec<usize> = (0..n).collect();
    loop {
        let mut changed = false;
        for i in 0..n {
            if labels[i] == NO_LABEL {
                continue;
            }
            let (x, y) = (i % w, i / w);
            let mut neighbours = vec![];
            if x + 1 < w {
                neighbours.push(i + 1);
            }
            if y + 1 < h {
                neighbours.push(i + w);
            }
            for j in neighbours {
                if labels[j] == labels[i] && group[j] != group[i] {
                    let g = group[i].min(group[j]);
                    group[i] = g;
                    group[j] = g;
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    let mut out = std::collections::BTreeMap::new();
    for i in 0..n {
        if labels[i] == NO_LABEL {
            continue;
        }
        let (x, y) = (i % w, i / w);
        let e =
            out.entry(group[i]).or_insert((labels[i], 0usize, 0u8, [usize::MAX, usize::MAX, 0, 0]));
        e.1 += 1;
        e.2 = e.2.max(levels[i]);
        e.3 = [e.3[0].min(x), e.3[1].min(y), e.3[2].max(x), e.3[3].max(y)];
    }
    let mut v: Vec<_> = out.into_values().collect();
    v.sort();
    v
}

proptest! {
    #[test]
    fn regions_match_brute_force(
        w in 1usize..9, h in 1usize..9,
        cells in proptest::collection::vec((0u16..3, 0u8..4), 64),
    ) {
        let n = w * h;
        let labels: Vec<u16> = cells[..n].iter().map(|&(l, _)| if l == 2 { NO_LABEL } else { l }).collect();
        let levels: Vec<u8> = cells[..n].iter().map(|&(_, a)| a).collect();
        let grid = GridGeometry::new(w, h, 0.5, -1.0, 2.0);
        let regions = find_regions(&grid, &labels, &levels, |_| true, |id| format!("l{id}"));
        let mut got: Vec<_> = regions
            .iter()
            .map(|r| {
                let id: u16 = r.label[1..].parse().unwrap();
                let x0 = ((r.min.0 + 1.0) / 0.5).round() as usize;
                let y0 = ((r.min.1 - 2.0) / 0.5).round() as usize;
                let x1 = ((r.max.0 + 1.0) / 0.5).round() as usize - 1;
                let y1 = ((r.max.1 - 2.0) / 0.5).round() as usize - 1;
                (id, r.cells, r.anxiety, [x0, y0, x1, y1])
            })
            .collect();
        got.sort();
        prop_assert_eq!(got, brute_regions(w, h, &labels, &levels));
    }

    #[test]
    fn goal_yaw_is_the_quaternion_heading(yaw in -3.1f64..3.1, x in -50.0f64..50.0, y in -50.0f64..50.0) {
        let mut msg = PoseStamped::default();
        msg.header.frame_id = "map".into();
        msg.pose.position.x = x;
        msg.pose.position.y = y;
        msg.pose.orientation = Quaternion { x: 0.0, y: 0.0, z: (yaw / 2.0).sin(), w: (yaw / 2.0).cos() };
        let goal = goal_from_pose(&msg, "map").unwrap();
        prop_assert_eq!((goal.x, goal.y), (x, y));
        prop_assert!((goal.yaw.unwrap() - yaw).abs() < 1e-9);
    }
}

#[test]
fn goals_in_another_frame_or_with_nan_are_refused() {
    let mut msg = PoseStamped::default();
    msg.header.frame_id = "odom".into();
    assert!(matches!(goal_from_pose(&msg, "map"), Err(GoalError::WrongFrame { .. })));
    msg.header.frame_id = String::new();
    msg.pose.position.x = f64::NAN;
    assert_eq!(goal_from_pose(&msg, "map"), Err(GoalError::NotFinite("pose.position.x")));
    msg.pose.position.x = 1.0;
    msg.pose.orientation = Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 0.0 };
    assert_eq!(goal_from_pose(&msg, "map").unwrap().yaw, None);
}

#[test]
fn path_poses_head_along_their_segments() {
    let points = [(0.0, 0.0), (1.0, 0.0), (1.0, 2.0), (1.0, 2.0)];
    let path = path_message(&points, "map", 12.25);
    assert_eq!(path.header.frame_id, "map");
    assert_eq!((path.header.stamp.sec, path.header.stamp.nanosec), (12, 250_000_000));
    let yaws: Vec<f64> =
        path.poses.iter().map(|p| 2.0 * p.pose.orientation.z.atan2(p.pose.orientation.w)).collect();
    let expected = [
        0.0,
        std::f64::consts::FRAC_PI_2,
        std::f64::consts::FRAC_PI_2,
        std::f64::consts::FRAC_PI_2,
    ];
    for (got, want) in yaws.iter().zip(expected) {
        assert!((got - want).abs() < 1e-12, "{yaws:?}");
    }
}

#[test]
fn markers_are_delete_all_then_cube_and_text_per_region() {
    let regions = [HazardRegion {
        label: "wet floor".into(),
        anxiety: 2,
        cells: 4,
        min: (1.0, 2.0),
        max: (2.0, 2.5),
    }];
    let array = hazard_markers(&regions, "map", 3.0);
    let kinds: Vec<(i32, i32, i32)> =
        array.markers.iter().map(|m| (m.id, m.marker_type, m.action)).collect();
    assert_eq!(
        kinds,
        [
            (0, 0, Marker::DELETEALL),
            (1, Marker::CUBE, Marker::ADD),
            (2, Marker::TEXT_VIEW_FACING, Marker::ADD)
        ]
    );
    let cube = &array.markers[1];
    assert_eq!((cube.pose.position.x, cube.pose.position.y), (1.5, 2.25));
    assert_eq!((cube.scale.x, cube.scale.y), (1.0, 0.5));
    assert_eq!(array.markers[2].text, "wet floor (anxiety 2)");
}

#[test]
fn occupancy_grid_keeps_cells_and_places_the_origin() {
    let map = CostMapMsg {
        robot_id: "go1".into(),
        stamp: 5.5,
        width: 3,
        height: 2,
        resolution: 0.1,
        origin_x: -0.15,
        origin_y: 0.2,
        robot_pose: Pose2::default(),
        data: vec![-1, 0, 50, 100, 99, 1],
    };
    let grid = occupancy_grid(&map, "odom");
    assert_eq!(grid.header.frame_id, "odom");
    assert_eq!(grid.data, map.data);
    assert_eq!((grid.info.width, grid.info.height), (3, 2));
    assert_eq!(grid.info.resolution, 0.1f32);
    assert_eq!((grid.info.origin.position.x, grid.info.origin.position.y), (-0.15, 0.2));
    assert_eq!(grid.info.origin.orientation.w, 1.0);
}
