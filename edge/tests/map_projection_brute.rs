//! Depth projection against a brute-force projection written from the pinhole model:
//! every sampled pixel is back-projected on its own with nalgebra and binned into cells.
//! Random images (both depth encodings, holes, jumps, non-finite values), poses, grids,
//! masks, strides and filters; large images take the multi-threaded path.

use std::collections::{BTreeMap, BTreeSet};

use lac_edge::map::config::{DepthEdgeFilter, ProjectionConfig};
use lac_edge::map::projection::{FrameObservation, Projector};
use lac_edge::map::{
    Anxiety, DepthFrame, DepthPixels, GridGeometry, HazardMasks, MaskedHazard, PinholeIntrinsics,
};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion};
use proptest::prelude::*;

/// What the brute force expects one frame to produce.
#[derive(Debug, Default, PartialEq)]
struct Expected {
    ray_ends: BTreeSet<u32>,
    obstacle_hits: BTreeSet<u32>,
    /// Cell -> (label, anxiety) of the first highest-anxiety hazard in row-major order.
    hazards: BTreeMap<u32, (u16, Anxiety)>,
    valid: usize,
    dropped_edge: usize,
    out_of_grid: usize,
}

fn rank(a: Anxiety) -> u8 {
    match a {
        Anxiety::Unscored => 0,
        Anxiety::Level(l) => l,
    }
}

/// Depth of pixel `i` in metres as the map reads it (0 = no return).
fn metres(depth: &DepthPixels<'_>, i: usize) -> f32 {
    match *depth {
        DepthPixels::U16 { values, metres_per_unit } => {
            if values[i] == 0 {
                0.0
            } else {
                values[i] as f32 * metres_per_unit
            }
        }
        DepthPixels::F32(values) => {
            if values[i].is_finite() && values[i] > 0.0 {
                values[i]
            } else {
                0.0
            }
        }
    }
}

fn brute_force(
    config: &ProjectionConfig,
    grid: &GridGeometry,
    frame: &DepthFrame<'_>,
    masks: Option<&HazardMasks>,
) -> Expected {
    let (w, h) = (frame.width, frame.height);
    let k = frame.intrinsics;
    let z_at = |u: usize, v: usize| metres(&frame.depth, v * w + u);
    let stride = config.pixel_stride.max(1);
    let max_depth = config.obstacle_max_depth_m.max(config.hazard_max_depth_m) as f32;
    let mut e = Expected::default();
    for v in (0..h).step_by(stride) {
        for u in (0..w).step_by(stride) {
            let z = z_at(u, v);
            if !(z >= config.min_depth_m as f32 && z <= max_depth) {
                continue;
            }
            if let Some(filter) = config.depth_edge_filter {
                let limit = filter.edge_abs_m as f32 + filter.edge_rel as f32 * z;
                let mut neighbours = Vec::new();
                if u > 0 {
                    neighbours.push(z_at(u - 1, v));
                }
                if u + 1 < w {
                    neighbours.push(z_at(u + 1, v));
                }
                if v > 0 {
                    neighbours.push(z_at(u, v - 1));
                }
                if v + 1 < h {
                    neighbours.push(z_at(u, v + 1));
                }
                if neighbours.iter().any(|&n| (n - z).abs() > limit) {
                    e.dropped_edge += 1;
                    continue;
                }
            }
            e.valid += 1;
            let zf = f64::from(z);
            let camera_point =
                Point3::new(zf * (u as f64 - k.cx) / k.fx, zf * (v as f64 - k.cy) / k.fy, zf);
            let p = frame.camera_to_world * camera_point;
            let cx = ((p.x - grid.origin_x) / grid.resolution).floor();
            let cy = ((p.y - grid.origin_y) / grid.resolution).floor();
            if !(cx >= 0.0 && cy >= 0.0 && cx < grid.width as f64 && cy < grid.height as f64) {
                e.out_of_grid += 1;
                continue;
            }
            let cell = (cy as usize * grid.width + cx as usize) as u32;
            let height = p.z as f32;
            if z <= config.obstacle_max_depth_m as f32 {
                e.ray_ends.insert(cell);
                let band =
                    config.obstacle_min_height_m as f32..=config.obstacle_max_height_m as f32;
                if band.contains(&height) {
                    e.obstacle_hits.insert(cell);
                }
            }
            let hazard_band = config.hazard_min_height_m as f32..=config.hazard_max_height_m as f32;
            if let Some(m) = masks
                && z <= config.hazard_max_depth_m as f32
                && hazard_band.contains(&height)
                && m.pixel_hazard[v * w + u] != 0
            {
                let hazard = m.hazards[usize::from(m.pixel_hazard[v * w + u]) - 1];
                let seen = (hazard.label_id, hazard.anxiety);
                e.hazards
                    .entry(cell)
                    .and_modify(|kept| {
                        if rank(seen.1) > rank(kept.1) {
                            *kept = seen;
                        }
                    })
                    .or_insert(seen);
            }
        }
    }
    e
}

fn observed(out: &FrameObservation) -> Expected {
    let set = |cells: &[u32]| {
        let s: BTreeSet<u32> = cells.iter().copied().collect();
        assert_eq!(s.len(), cells.len(), "a cell is listed twice");
        s
    };
    let hazards: BTreeMap<u32, (u16, Anxiety)> =
        out.hazard_hits.iter().map(|h| (h.cell, (h.label_id, h.anxiety))).collect();
    assert_eq!(hazards.len(), out.hazard_hits.len(), "a hazard cell is listed twice");
    Expected {
        ray_ends: set(&out.ray_ends),
        obstacle_hits: set(&out.obstacle_hits),
        hazards,
        valid: out.valid_pixels,
        dropped_edge: out.dropped_edge_pixels,
        out_of_grid: out.out_of_grid_points,
    }
}

/// A random scene: image size, depth, masks, pose, grid and projection settings.
#[derive(Debug, Clone)]
struct Scene {
    width: usize,
    height: usize,
    intrinsics: PinholeIntrinsics,
    /// Depth in metres before encoding; NaN / infinity stand for no return.
    depth_m: Vec<f32>,
    millimetres: bool,
    pixel_hazard: Vec<u8>,
    hazards: Vec<MaskedHazard>,
    with_masks: bool,
    pose: Isometry3<f64>,
    grid: GridGeometry,
    config: ProjectionConfig,
}

impl Scene {
    fn frame<'a>(&self, depth: DepthPixels<'a>) -> DepthFrame<'a> {
        DepthFrame {
            width: self.width,
            height: self.height,
            intrinsics: self.intrinsics,
            depth,
            camera_to_world: self.pose,
        }
    }

    fn masks(&self) -> HazardMasks {
        HazardMasks {
            width: self.width,
            height: self.height,
            pixel_hazard: self.pixel_hazard.clone(),
            hazards: self.hazards.clone(),
        }
    }
}

fn scene() -> impl Strategy<Value = Scene> {
    let size = prop_oneof![
        3 => (1usize..48, 1usize..40),
        1 => Just((256usize, 160usize)),
    ];
    (size, any::<u64>(), 0.3f64..2.5, 0.3f64..1.2, any::<bool>(), any::<bool>(), 1usize..4)
        .prop_map(|((width, height), seed, plane_depth, fov, millimetres, with_masks, stride)| {
            let mut rng = SplitMix(seed);
            let f = width.max(height) as f64 / (2.0 * (fov / 2.0).tan());
            let intrinsics = PinholeIntrinsics {
                fx: f * rng.range(0.9, 1.1),
                fy: f * rng.range(0.9, 1.1),
                cx: width as f64 * rng.range(0.3, 0.7),
                cy: height as f64 * rng.range(0.3, 0.7),
            };
            // A tilted plane with noise, rectangular blocks in front of it (depth jumps),
            // holes and non-finite pixels.
            let (gu, gv) = (rng.range(-0.01, 0.01), rng.range(-0.005, 0.02));
            let mut depth_m: Vec<f32> = (0..width * height)
                .map(|i| {
                    let (u, v) = ((i % width) as f64, (i / width) as f64);
                    (plane_depth + gu * u + gv * v + rng.range(-0.004, 0.004)).max(0.0) as f32
                })
                .collect();
            let mut pixel_hazard = vec![0u8; width * height];
            let hazard_count = (rng.next() % 4) as u8;
            for block in 0..1 + rng.next() % 6 {
                let (u0, v0) = ((rng.next() as usize) % width, (rng.next() as usize) % height);
                let bw = 1 + rng.next() as usize % width.div_ceil(2);
                let bh = 1 + rng.next() as usize % height.div_ceil(2);
                let near = rng.range(0.2, 1.5) as f32;
                let id = if hazard_count > 0 { 1 + block as u8 % hazard_count } else { 0 };
                for v in v0..(v0 + bh).min(height) {
                    for u in u0..(u0 + bw).min(width) {
                        depth_m[v * width + u] = near + rng.range(-0.002, 0.002) as f32;
                        pixel_hazard[v * width + u] = id;
                    }
                }
            }
            for d in depth_m.iter_mut() {
                match rng.next() % 40 {
                    0 => *d = 0.0,
                    1 if !millimetres => *d = f32::NAN,
                    2 if !millimetres => *d = f32::INFINITY,
                    3 => *d = rng.range(3.0, 6.0) as f32,
                    _ => {}
                }
            }
            let hazards = (0..hazard_count)
                .map(|k| MaskedHazard {
                    label_id: 10 + u16::from(k),
                    anxiety: match rng.next() % 4 {
                        0 => Anxiety::Unscored,
                        l => Anxiety::Level(l as u8),
                    },
                })
                .collect();
            let pose = Isometry3::from_parts(
                Translation3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(0.2, 1.0)),
                UnitQuaternion::from_euler_angles(
                    rng.range(-1.8, -1.4),
                    rng.range(-0.2, 0.2),
                    rng.range(-3.1, 3.1),
                ),
            );
            let resolution = rng.range(0.02, 0.1);
            let (gw, gh) = (20 + rng.next() as usize % 150, 20 + rng.next() as usize % 150);
            let grid = GridGeometry::new(
                gw,
                gh,
                resolution,
                -(gw as f64) * resolution * rng.range(0.2, 0.8),
                -(gh as f64) * resolution * rng.range(0.2, 0.8),
            );
            let edge = (!rng.next().is_multiple_of(3)).then(|| DepthEdgeFilter {
                edge_abs_m: rng.range(0.0, 0.08),
                edge_rel: rng.range(0.0, 0.05),
            });
            let config = ProjectionConfig {
                min_depth_m: rng.range(0.05, 0.4),
                obstacle_max_depth_m: rng.range(1.0, 3.5),
                hazard_max_depth_m: rng.range(1.0, 3.5),
                obstacle_min_height_m: rng.range(-0.5, 0.4),
                obstacle_max_height_m: rng.range(0.5, 1.5),
                hazard_min_height_m: rng.range(-0.5, 0.3),
                hazard_max_height_m: rng.range(0.4, 2.0),
                depth_edge_filter: edge,
                pixel_stride: stride,
            };
            Scene {
                width,
                height,
                intrinsics,
                depth_m,
                millimetres,
                pixel_hazard,
                hazards,
                with_masks,
                pose,
                grid,
                config,
            }
        })
}

/// A small deterministic generator for the bulk of a scene's pixels.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn projection_matches_the_per_pixel_brute_force(s in scene()) {
        let millimetre_values: Vec<u16> = s
            .depth_m
            .iter()
            .map(|&d| if d.is_finite() { (d * 1000.0).round().clamp(0.0, 65535.0) as u16 } else { 0 })
            .collect();
        let depth = if s.millimetres {
            DepthPixels::U16 { values: &millimetre_values, metres_per_unit: 0.001 }
        } else {
            DepthPixels::F32(&s.depth_m)
        };
        let frame = s.frame(depth);
        let masks = s.masks();
        let masks = s.with_masks.then_some(&masks);
        let expected = brute_force(&s.config, &s.grid, &frame, masks);
        // The same projector twice: buffers reused between frames must not leak state.
        let mut projector = Projector::default();
        let mut out = FrameObservation::default();
        for _ in 0..2 {
            projector.project(&s.config, &s.grid, &frame, masks, &mut out).unwrap();
            prop_assert_eq!(&observed(&out), &expected);
        }
        let (sx, sy) = out.sensor_cell;
        let t = s.pose.translation.vector;
        prop_assert!((sx - (t.x - s.grid.origin_x) / s.grid.resolution).abs() < 1e-9);
        prop_assert!((sy - (t.y - s.grid.origin_y) / s.grid.resolution).abs() < 1e-9);
    }
}

/// The random scenes exercise every outcome, on small images and on the large ones that
/// take the multi-threaded path, so the property above cannot pass vacuously.
#[test]
fn random_scenes_cover_every_outcome() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let mut seen = BTreeMap::<(bool, &str), usize>::new();
    for _ in 0..64 {
        let s = scene().new_tree(&mut runner).unwrap().current();
        let e = brute_force(
            &s.config,
            &s.grid,
            &s.frame(DepthPixels::F32(&s.depth_m)),
            Some(&s.masks()),
        );
        let large = s.width * s.height >= 32 * 1024;
        for (name, n) in [
            ("ray ends", e.ray_ends.len()),
            ("obstacle hits", e.obstacle_hits.len()),
            ("hazards", e.hazards.len()),
            ("edge drops", e.dropped_edge),
            ("out of grid", e.out_of_grid),
        ] {
            *seen.entry((large, name)).or_default() += usize::from(n > 0);
        }
    }
    for large in [false, true] {
        for name in ["ray ends", "obstacle hits", "hazards", "edge drops", "out of grid"] {
            let n = seen.get(&(large, name)).copied().unwrap_or(0);
            assert!(n >= 2, "{name} in only {n} scenes (large images: {large})");
        }
    }
}
