//! Depth projection, obstacle marking and ray clearing, the temporal hazard filter,
//! forgetting, priors and exports, checked against closed-form scenes rendered here by
//! an independent ray caster (floor plane + axis-aligned boxes).

use std::collections::BTreeMap;

use lac_edge::map::export::{
    occupancy_value, read_npy_f32, to_nav2_costs, write_map_server, write_npy,
};
use lac_edge::map::{
    Anxiety, CostMapEngine, DepthFrame, DepthPixels, ForgettingPolicy, GridGeometry, HazardMasks,
    MapConfig, MapError, MaskedHazard, PinholeIntrinsics, PriorMap,
};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

const W: usize = 160;
const H: usize = 120;

fn intrinsics() -> PinholeIntrinsics {
    PinholeIntrinsics { fx: 120.0, fy: 120.0, cx: 79.5, cy: 59.5 }
}

/// Camera at `pos` with yaw and downward pitch (radians), optical frame z forward.
fn camera(pos: [f64; 3], yaw: f64, pitch_down: f64) -> Isometry3<f64> {
    let f =
        Vector3::new(yaw.cos() * pitch_down.cos(), yaw.sin() * pitch_down.cos(), -pitch_down.sin());
    let r = Vector3::new(yaw.sin(), -yaw.cos(), 0.0);
    let up =
        Vector3::new(yaw.cos() * pitch_down.sin(), yaw.sin() * pitch_down.sin(), pitch_down.cos());
    let rot = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[r, -up, f]));
    Isometry3::from_parts(
        Translation3::new(pos[0], pos[1], pos[2]),
        UnitQuaternion::from_rotation_matrix(&rot),
    )
}

#[derive(Clone, Copy)]
struct Box3 {
    min: [f64; 3],
    max: [f64; 3],
}

/// Ray parameter of the first hit of `o + t d` with a box (slab method).
fn hit_box(o: Vector3<f64>, d: Vector3<f64>, b: &Box3) -> Option<f64> {
    let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
    for k in 0..3 {
        if d[k].abs() < 1e-12 {
            if o[k] < b.min[k] || o[k] > b.max[k] {
                return None;
            }
            continue;
        }
        let (a, c) = ((b.min[k] - o[k]) / d[k], (b.max[k] - o[k]) / d[k]);
        t0 = t0.max(a.min(c));
        t1 = t1.min(a.max(c));
    }
    (t0 <= t1 && t0 > 0.0).then_some(t0)
}

/// Renders depth in metres (0 = no return) and, per pixel, which box (0 = none).
fn render(cam: &Isometry3<f64>, boxes: &[Box3], max_range: f64) -> (Vec<f32>, Vec<u8>) {
    let k = intrinsics();
    let mut depth = vec![0.0f32; W * H];
    let mut which = vec![0u8; W * H];
    let o = cam.translation.vector;
    for v in 0..H {
        for u in 0..W {
            let ray = Vector3::new((u as f64 - k.cx) / k.fx, (v as f64 - k.cy) / k.fy, 1.0);
            let d = cam.rotation * ray;
            let mut best = f64::INFINITY;
            let mut id = 0;
            if d.z < 0.0 {
                best = -o.z / d.z;
            }
            for (i, b) in boxes.iter().enumerate() {
                if let Some(t) = hit_box(o, d, b)
                    && t < best
                {
                    best = t;
                    id = i as u8 + 1;
                }
            }
            if best <= max_range {
                depth[v * W + u] = best as f32;
                which[v * W + u] = id;
            }
        }
    }
    (depth, which)
}

fn frame<'a>(depth: &'a [f32], cam: Isometry3<f64>) -> DepthFrame<'a> {
    DepthFrame {
        width: W,
        height: H,
        intrinsics: intrinsics(),
        depth: DepthPixels::F32(depth),
        camera_to_world: cam,
    }
}

fn engine(config: MapConfig) -> CostMapEngine {
    let geometry = GridGeometry::new(120, 120, 0.05, -1.0, -3.0);
    CostMapEngine::with_geometry(config, geometry, None).unwrap()
}

fn occupied_cells(e: &CostMapEngine) -> Vec<(usize, usize)> {
    let g = e.geometry();
    (0..g.len())
        .filter(|&i| e.obstacle().is_occupied(i))
        .map(|i| (i % g.width, i / g.width))
        .collect()
}

#[test]
fn a_wall_lands_in_its_column_and_the_floor_before_it_is_cleared() {
    // Wall face at x = 2.025 m (a cell centre), camera at the origin, 0.5 m high, level.
    let wall = Box3 { min: [2.025, -5.0, 0.0], max: [2.5, 5.0, 3.0] };
    let cam = camera([0.0, 0.0, 0.5], 0.0, 0.0);
    let (depth, _) = render(&cam, &[wall], 10.0);
    let mut e = engine(MapConfig::default());
    let summary = e.integrate_frame(&frame(&depth, cam), None).unwrap();
    assert!(summary.valid_pixels > 0);
    let g = *e.geometry();
    let (wall_x, _) = g.world_to_cell(2.03, 0.0).unwrap();
    let occ = occupied_cells(&e);
    assert!(!occ.is_empty());
    assert!(occ.iter().all(|&(x, _)| x == wall_x), "only the wall column is occupied: {occ:?}");
    // Its lateral extent is the field of view at 2.025 m: |y| <= 2.025 * cx / fx.
    let half = 2.025 * intrinsics().cx / intrinsics().fx;
    let ys: Vec<usize> = occ.iter().map(|&(_, y)| y).collect();
    let (lo, hi) = (
        g.world_to_cell(2.03, -half + 1e-6).unwrap().1,
        g.world_to_cell(2.03, half - 1e-6).unwrap().1,
    );
    assert_eq!(*ys.iter().min().unwrap(), lo);
    assert_eq!(*ys.iter().max().unwrap(), hi);
    assert_eq!(ys.len(), hi - lo + 1, "contiguous");
    // The floor seen between camera and wall is known and free.
    let (x1, y1) = g.world_to_cell(1.5, 0.0).unwrap();
    let i = g.index(x1, y1);
    assert!(e.obstacle().known(i) && !e.obstacle().is_occupied(i));
    // Behind the wall stays unknown.
    let (x2, y2) = g.world_to_cell(2.3, 0.0).unwrap();
    assert!(!e.obstacle().known(g.index(x2, y2)));
}

#[test]
fn floor_points_and_points_beyond_range_do_not_mark() {
    let cam = camera([0.0, 0.0, 0.5], 0.0, 30f64.to_radians());
    let (depth, _) = render(&cam, &[], 10.0);
    let mut e = engine(MapConfig::default());
    e.integrate_frame(&frame(&depth, cam), None).unwrap();
    assert!(occupied_cells(&e).is_empty());
    let g = *e.geometry();
    // The optical axis meets the floor 0.5 / tan(30 deg) ahead: that cell is seen free.
    let ahead = 0.5 / 30f64.to_radians().tan();
    let (x, y) = g.world_to_cell(ahead, 0.0).unwrap();
    assert!(e.obstacle().known(g.index(x, y)));
    // Floor beyond the 3 m depth limit is not observed.
    let (x, y) = g.world_to_cell(3.4, 0.0).unwrap();
    assert!(!e.obstacle().known(g.index(x, y)));
}

#[test]
fn a_box_marks_its_footprint_and_is_cleared_when_it_moves_away() {
    let door = Box3 { min: [1.51, -0.4, 0.0], max: [1.6, 0.4, 1.0] };
    let wall = Box3 { min: [2.51, -5.0, 0.0], max: [2.6, 5.0, 2.0] };
    let cam = camera([0.0, 0.0, 0.5], 0.0, 0.0);
    let (with_door, _) = render(&cam, &[door, wall], 10.0);
    let (without_door, _) = render(&cam, &[wall], 10.0);
    let mut e = engine(MapConfig::default());
    e.integrate_frame(&frame(&with_door, cam), None).unwrap();
    let g = *e.geometry();
    let (door_x, _) = g.world_to_cell(1.52, 0.0).unwrap();
    let door_cells: Vec<_> = occupied_cells(&e).into_iter().filter(|&(x, _)| x == door_x).collect();
    assert!(!door_cells.is_empty());
    for &(x, y) in &door_cells {
        let (wx, wy) = g.cell_center(x, y);
        assert!((1.5..=1.65).contains(&wx) && (-0.45..=0.45).contains(&wy), "{wx},{wy}");
    }
    // The door swings away: rays now reach the wall through its cells and clear them.
    for _ in 0..8 {
        e.integrate_frame(&frame(&without_door, cam), None).unwrap();
    }
    for &(x, y) in &door_cells {
        assert!(!e.obstacle().is_occupied(g.index(x, y)), "door cell {x},{y} cleared");
    }
    let (wall_x, _) = g.world_to_cell(2.52, 0.0).unwrap();
    assert!(occupied_cells(&e).iter().any(|&(x, _)| x == wall_x));
}

#[test]
fn depth_edges_are_dropped_unless_the_filter_is_off() {
    let pole = Box3 { min: [1.0, -0.1, 0.0], max: [1.2, 0.1, 2.0] };
    let cam = camera([0.0, 0.0, 0.5], 0.0, 0.0);
    let (depth, _) = render(&cam, &[pole], 10.0);
    let mut on = engine(MapConfig::default());
    let s = on.integrate_frame(&frame(&depth, cam), None).unwrap();
    assert!(s.dropped_edge_pixels > 0);
    let mut config = MapConfig::default();
    config.projection.depth_edge_filter = None;
    let mut off = engine(config);
    let s = off.integrate_frame(&frame(&depth, cam), None).unwrap();
    assert_eq!(s.dropped_edge_pixels, 0);
}

/// Masks marking every pixel of box 1 with the given hazards.
fn box_masks(which: &[u8], hazards: &[MaskedHazard]) -> HazardMasks {
    let masks: Vec<Vec<u8>> =
        hazards.iter().map(|_| which.iter().map(|&b| u8::from(b == 1)).collect()).collect();
    let pairs: Vec<(MaskedHazard, &[u8])> =
        hazards.iter().copied().zip(masks.iter().map(|m| m.as_slice())).collect();
    HazardMasks::merge(W, H, &pairs).unwrap()
}

fn hazard_scene() -> (Vec<f32>, Vec<f32>, Vec<u8>, Isometry3<f64>) {
    let chair = Box3 { min: [1.01, -0.3, 0.0], max: [1.4, 0.3, 0.9] };
    let cam = camera([0.0, 0.0, 0.5], 0.0, 0.0);
    let (depth, which) = render(&cam, &[chair], 10.0);
    let (empty, _) = render(&cam, &[], 10.0);
    (depth, empty, which, cam)
}

#[test]
fn temporal_filter_accepts_three_of_the_last_six_frames() {
    let (depth, empty, which, cam) = hazard_scene();
    let mut e = engine(MapConfig::default());
    let label = e.labels_mut().intern("chair with a seated person");
    let masks = box_masks(&which, &[MaskedHazard { label_id: label, anxiety: Anxiety::Level(3) }]);
    let seen = |e: &mut CostMapEngine, yes: bool| {
        e.integrate_frame(&frame(if yes { &depth } else { &empty }, cam), yes.then_some(&masks))
            .unwrap();
        e.hazard().count()
    };
    // Seen, seen, gap of five frames, seen: never 3 within 6 frames.
    assert_eq!(seen(&mut e, true), 0);
    assert_eq!(seen(&mut e, true), 0);
    for _ in 0..5 {
        assert_eq!(seen(&mut e, false), 0);
    }
    assert_eq!(seen(&mut e, true), 0);
    // Sightings on alternate frames: the third lands 5 frames after the first.
    assert_eq!(seen(&mut e, false), 0);
    assert_eq!(seen(&mut e, true), 0);
    assert_eq!(seen(&mut e, false), 0);
    assert!(seen(&mut e, true) > 0, "third sighting within six frames");
    let levels = e.hazard().level();
    assert!(levels.iter().all(|&l| l == 0 || l == 3));
    assert!(e.hazard_cost().contains(&1.0));
}

#[test]
fn overlapping_masks_keep_the_highest_anxiety_and_its_label() {
    let (depth, _, which, cam) = hazard_scene();
    let mut e = engine(MapConfig::default());
    let a = e.labels_mut().intern("chair");
    let b = e.labels_mut().intern("person");
    let masks = box_masks(
        &which,
        &[
            MaskedHazard { label_id: a, anxiety: Anxiety::Level(2) },
            MaskedHazard { label_id: b, anxiety: Anxiety::Level(3) },
        ],
    );
    for _ in 0..3 {
        e.integrate_frame(&frame(&depth, cam), Some(&masks)).unwrap();
    }
    let hz = e.hazard();
    let cells: Vec<usize> = (0..hz.level().len()).filter(|&i| hz.is_hazard(i)).collect();
    assert!(!cells.is_empty());
    assert!(cells.iter().all(|&i| hz.level()[i] == 3 && hz.labels()[i] == b));
}

#[test]
fn unscored_hazards_get_cost_when_their_score_arrives() {
    let (depth, _, which, cam) = hazard_scene();
    let mut e = engine(MapConfig::default());
    let door = e.labels_mut().intern("closed door");
    let masks = box_masks(&which, &[MaskedHazard { label_id: door, anxiety: Anxiety::Unscored }]);
    for _ in 0..3 {
        e.integrate_frame(&frame(&depth, cam), Some(&masks)).unwrap();
    }
    assert!(e.hazard().count() > 0);
    assert!(e.hazard_cost().iter().all(|&c| c == 0.0), "unscored cells carry no cost");
    e.rescore_label("Closed  Door", Anxiety::Level(2));
    assert!(e.hazard().level().contains(&2));
    let peak = e.hazard_cost().iter().copied().fold(0.0, f32::max);
    assert!((peak - 2.0 / 3.0).abs() < 1e-6);
}

#[test]
fn forgetting_removes_hazards_in_view_but_no_longer_seen_only_when_enabled() {
    let (depth, _, which, cam) = hazard_scene();
    for (policy, expect_kept) in
        [(ForgettingPolicy::Off, true), (ForgettingPolicy::AfterMisses { frames: 2 }, false)]
    {
        let mut config = MapConfig::default();
        config.hazard.forgetting = policy;
        let mut e = engine(config);
        let label = e.labels_mut().intern("chair");
        let masks =
            box_masks(&which, &[MaskedHazard { label_id: label, anxiety: Anxiety::Level(2) }]);
        for _ in 0..3 {
            e.integrate_frame(&frame(&depth, cam), Some(&masks)).unwrap();
        }
        assert!(e.hazard().count() > 0);
        // The same view without any mask: the chair is in view but not a hazard.
        for _ in 0..2 {
            e.integrate_frame(&frame(&depth, cam), None).unwrap();
        }
        assert_eq!(e.hazard().count() > 0, expect_kept, "{policy:?}");
        assert_eq!(e.hazard_cost().iter().any(|&c| c > 0.0), expect_kept);
    }
}

#[test]
fn bad_inputs_are_rejected_with_the_field_named() {
    let mut e = engine(MapConfig::default());
    let cam = camera([0.0, 0.0, 0.5], 0.0, 0.0);
    let depth = vec![1.0f32; W * H];
    let err = |r: Result<_, MapError>| r.err().map(|e| e.to_string()).unwrap_or_default();
    let short = vec![1.0f32; 10];
    assert!(err(e.integrate_frame(&frame(&short, cam), None)).contains("depth.data"));
    let mut f = frame(&depth, cam);
    f.intrinsics.fx = 0.0;
    assert!(err(e.integrate_frame(&f, None)).contains("intrinsics.fx"));
    let mut f = frame(&depth, cam);
    f.camera_to_world.translation.vector.x = f64::NAN;
    assert!(err(e.integrate_frame(&f, None)).contains("camera_to_world"));
    let u16s = vec![1000u16; W * H];
    let f = DepthFrame {
        depth: DepthPixels::U16 { values: &u16s, metres_per_unit: -1.0 },
        ..frame(&depth, cam)
    };
    assert!(err(e.integrate_frame(&f, None)).contains("metres_per_unit"));
    let wrong = HazardMasks { width: 3, height: 3, pixel_hazard: vec![0; 9], hazards: vec![] };
    assert!(err(e.integrate_frame(&frame(&depth, cam), Some(&wrong))).contains("masks"));
    let dangling =
        HazardMasks { width: W, height: H, pixel_hazard: vec![2; W * H], hazards: vec![] };
    assert!(err(e.integrate_frame(&frame(&depth, cam), Some(&dangling))).contains("pixel_hazard"));
    assert!(Anxiety::scored(4).is_err());
    assert!(
        HazardMasks::merge(
            W,
            H,
            &[(MaskedHazard { label_id: 0, anxiety: Anxiety::Level(0) }, &vec![1u8; W * H])]
        )
        .is_err()
    );
    // NaN, infinite, negative and zero depth are no returns, not errors.
    let mut junk = vec![f32::NAN; W * H];
    junk[5] = f32::INFINITY;
    junk[6] = -3.0;
    junk[7] = 0.0;
    let s = e.integrate_frame(&frame(&junk, cam), None).unwrap();
    assert_eq!(s.valid_pixels, 0);
    assert!(e.fused().iter().all(|v| v.is_finite()));
}

#[test]
fn u16_millimetre_depth_matches_f32_metres() {
    let wall = Box3 { min: [2.025, -5.0, 0.0], max: [2.5, 5.0, 3.0] };
    let cam = camera([0.0, 0.0, 0.5], 0.3, 0.2);
    let (depth, _) = render(&cam, &[wall], 10.0);
    let mm: Vec<u16> = depth.iter().map(|&d| (d * 1000.0).round() as u16).collect();
    let rounded: Vec<f32> = mm.iter().map(|&d| d as f32 * 0.001).collect();
    let mut a = engine(MapConfig::default());
    let mut b = engine(MapConfig::default());
    a.integrate_frame(&frame(&rounded, cam), None).unwrap();
    let f = DepthFrame {
        depth: DepthPixels::U16 { values: &mm, metres_per_unit: 0.001 },
        ..frame(&depth, cam)
    };
    b.integrate_frame(&f, None).unwrap();
    assert_eq!(occupied_cells(&a), occupied_cells(&b));
    assert!(!occupied_cells(&a).is_empty());
}

#[test]
fn following_the_robot_keeps_hazards_at_their_world_position() {
    let config = MapConfig { recenter_distance_m: 0.5, ..MapConfig::default() };
    let geometry = GridGeometry::new(100, 100, 0.05, 0.0, 0.0);
    let mut e = CostMapEngine::with_geometry(config, geometry, None).unwrap();
    e.set_hazard_cells(&[(geometry.index(60, 55), 2, 0)]).unwrap();
    let world = geometry.cell_center(60, 55);
    assert_eq!(e.follow(2.6, 2.6), None, "within the recentre distance");
    let shift = e.follow(3.5, 2.5).expect("moved");
    assert_eq!(shift, (20, 0));
    let g = *e.geometry();
    let (x, y) = g.world_to_cell(world.0, world.1).unwrap();
    assert_eq!(e.hazard().level()[g.index(x, y)], 2);
    assert_eq!(e.hazard().count(), 1);
    assert!((e.fused()[g.index(x, y)] - 2.0 / 3.0).abs() < 1e-6);
    assert!(e.take_changes().1, "planner is told the window moved");
}

#[test]
fn prior_map_round_trips_through_map_server_files() {
    let dir = tempfile::tempdir().unwrap();
    let geometry = GridGeometry::new(40, 30, 0.05, -1.0, 0.5);
    let mut cost = vec![0.0f32; geometry.len()];
    for x in 5..35 {
        cost[geometry.index(x, 20)] = 1.0;
    }
    cost[geometry.index(2, 2)] = 0.4;
    let unknown = geometry.index(39, 29);
    let yaml = write_map_server(
        dir.path().join("room"),
        &cost,
        |i| i != unknown,
        &geometry,
        &BTreeMap::new(),
    )
    .unwrap();
    let prior = PriorMap::load(&yaml).unwrap();
    assert_eq!((prior.width, prior.height), (40, 30));
    for y in 0..30 {
        for x in 0..40 {
            let (wx, wy) = geometry.cell_center(x, y);
            let i = geometry.index(x, y);
            let expect = if cost[i] >= 1.0 {
                100
            } else if i == unknown || cost[i] > 0.196 {
                255 // between the thresholds or unknown
            } else {
                0
            };
            assert_eq!(prior.sample(wx, wy), expect, "cell {x},{y}");
        }
    }
    // Used as a prior, its walls are obstacles in the fused map of a window elsewhere.
    let window = GridGeometry::new(50, 50, 0.05, -1.5, 0.0);
    let e = CostMapEngine::with_geometry(MapConfig::default(), window, Some(prior)).unwrap();
    let (wx, wy) = geometry.cell_center(10, 20);
    let (x, y) = window.world_to_cell(wx, wy).unwrap();
    assert_eq!(e.fused()[window.index(x, y)], 1.0);
    // A missing image names the file.
    std::fs::remove_file(dir.path().join("room.pgm")).unwrap();
    let err = PriorMap::load(&yaml).unwrap_err().to_string();
    assert!(err.contains("room.pgm"), "{err}");
}

#[test]
fn occupancy_and_nav2_values_follow_their_conventions() {
    assert_eq!(occupancy_value(0.0, false), -1);
    assert_eq!(occupancy_value(0.0, true), 0);
    assert_eq!(occupancy_value(0.001, true), 1);
    assert_eq!(occupancy_value(0.5, false), 50);
    assert_eq!(occupancy_value(0.999, true), 99);
    assert_eq!(occupancy_value(1.0, true), 100);
    let g = GridGeometry::new(21, 21, 0.05, 0.0, 0.0);
    let mut cost = vec![0.0f32; g.len()];
    cost[g.index(10, 10)] = 1.0;
    cost[g.index(0, 0)] = 0.5;
    let nav2 = to_nav2_costs(&cost, |i| i != g.index(20, 20), &g, 0.1);
    for y in 0..21usize {
        for x in 0..21usize {
            let d2 = (x as i64 - 10).pow(2) + (y as i64 - 10).pow(2);
            let v = nav2[g.index(x, y)];
            let expect = if d2 == 0 {
                254
            } else if d2 <= 4 {
                253
            } else if (x, y) == (0, 0) {
                126
            } else if (x, y) == (20, 20) {
                255
            } else {
                0
            };
            assert_eq!(v, expect, "cell {x},{y}");
        }
    }
}

#[test]
fn npy_layers_are_written_row_by_y() {
    let dir = tempfile::tempdir().unwrap();
    let g = GridGeometry::new(7, 3, 0.05, 0.0, 0.0);
    let data: Vec<f32> = (0..21).map(|i| i as f32 * 0.5).collect();
    let path = dir.path().join("layer.npy");
    write_npy(&path, &data, &g).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert!(bytes.starts_with(b"\x93NUMPY"));
    let header = String::from_utf8_lossy(&bytes[10..80]);
    assert!(header.contains("'shape': (3, 7)") && header.contains("<f4"), "{header}");
    let (h, w, back) = read_npy_f32(&path).unwrap();
    assert_eq!((h, w), (3, 7));
    assert_eq!(back, data);
}

#[test]
fn snapshots_restore_the_same_map_and_reject_corruption() {
    let (depth, _, which, cam) = hazard_scene();
    let mut e = engine(MapConfig::default());
    let label = e.labels_mut().intern("chair with a seated person");
    let masks = box_masks(&which, &[MaskedHazard { label_id: label, anxiety: Anxiety::Level(3) }]);
    for _ in 0..3 {
        e.integrate_frame(&frame(&depth, cam), Some(&masks)).unwrap();
    }
    e.add_event(lac_edge::map::EventGaussian::isotropic(0.5, 0.5, 0.2, 0.7)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("edge").join("map.snap");
    e.snapshot().write_atomic(&path).unwrap();
    let restored = CostMapEngine::restore(
        MapConfig::default(),
        lac_edge::map::MapSnapshot::read(&path).unwrap(),
    )
    .unwrap();
    assert_eq!(restored.hazard().level(), e.hazard().level());
    assert_eq!(restored.hazard().labels(), e.hazard().labels());
    assert_eq!(restored.fused(), e.fused());
    assert_eq!(restored.planning_cost(), e.planning_cost());
    assert_eq!(restored.labels().names(), e.labels().names());
    // Truncated or foreign files are errors naming the file, never a panic.
    let bytes = std::fs::read(&path).unwrap();
    for cut in [0, 4, 8, 20, bytes.len() / 2, bytes.len() - 1] {
        std::fs::write(&path, &bytes[..cut]).unwrap();
        let err = lac_edge::map::MapSnapshot::read(&path).unwrap_err().to_string();
        assert!(err.contains("map.snap"), "{err}");
    }
}

/// Every cell's planning cost with an unknown cost set is the paper's planning cost,
/// raised to `unknown` where no ray has observed the cell.
fn assert_unknown_priced(priced: &CostMapEngine, plain: &CostMapEngine, unknown: f32) {
    assert_eq!(priced.geometry(), plain.geometry());
    for i in 0..priced.geometry().len() {
        let base = plain.planning_cost()[i];
        let want = if plain.obstacle().known(i) { base } else { base.max(unknown) };
        assert_eq!(priced.planning_cost()[i], want, "cell {i}");
        assert_eq!(priced.fused()[i], plain.fused()[i], "fused cost is untouched, cell {i}");
    }
}

#[test]
fn unseen_cells_carry_the_unknown_planning_cost_until_a_ray_sees_them() {
    let wall = Box3 { min: [2.025, -5.0, 0.0], max: [2.5, 5.0, 3.0] };
    let config = MapConfig { unknown_planning_cost: Some(0.3), ..MapConfig::default() };
    let mut priced = engine(config);
    let mut plain = engine(MapConfig::default());
    assert!(priced.planning_cost().iter().all(|&c| c == 0.3), "nothing is seen yet");
    for (x, yaw) in [(0.0, 0.0), (0.3, 0.4), (0.6, -0.5)] {
        let cam = camera([x, 0.0, 0.5], yaw, 0.2);
        let (depth, _) = render(&cam, &[wall], 10.0);
        priced.integrate_frame(&frame(&depth, cam), None).unwrap();
        plain.integrate_frame(&frame(&depth, cam), None).unwrap();
        assert_unknown_priced(&priced, &plain, 0.3);
    }
    // The window moves: cells entering it are unseen again.
    for e in [&mut priced, &mut plain] {
        e.shift(7, -5);
    }
    assert_unknown_priced(&priced, &plain, 0.3);
    let g = *priced.geometry();
    assert_eq!(priced.planning_cost()[g.index(g.width - 1, 0)], 0.3);
    let restored = CostMapEngine::restore(priced.config().clone(), priced.snapshot()).unwrap();
    assert_unknown_priced(&restored, &plain, 0.3);
    let bad = MapConfig { unknown_planning_cost: Some(1.0), ..MapConfig::default() };
    let Err(err) = CostMapEngine::new(bad, 0.0, 0.0) else {
        panic!("1.0 is lethal, not a cost");
    };
    assert!(err.to_string().contains("map.unknown_planning_cost"), "{err}");
}
