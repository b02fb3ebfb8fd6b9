//! The map's dirty bounds cover every change its consumers copy: under random sequences
//! of depth frames (obstacles, ray clearing, hazard masks), direct hazard cells, new
//! scores, experience events and window shifts, with consumers looking after some of them
//! only, the cost map values moved with the shifts and refreshed only inside the bounds
//! equal a whole-window conversion, and a coarse route grid fed only the bounds equals one
//! fed the whole window at every look. After each shift, the fused and planning costs the
//! shift recomputed in bands equal, bit for bit, a whole-window rebuild.

use lac_edge::core::occupancy_cache::OccupancyCache;
use lac_edge::map::export::to_occupancy_grid;
use lac_edge::map::{
    Anxiety, CostMapEngine, DepthFrame, DepthPixels, EventGaussian, GridGeometry, HazardMasks,
    MapConfig, MaskedHazard, PinholeIntrinsics,
};
use lac_edge::plan::global::CoarseGrid;
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;

const IMAGE_W: usize = 48;
const IMAGE_H: usize = 36;
const MAP_W: usize = 70;
const MAP_H: usize = 60;
const RES: f64 = 0.05;

fn intrinsics() -> PinholeIntrinsics {
    PinholeIntrinsics { fx: 40.0, fy: 40.0, cx: 23.5, cy: 17.5 }
}

/// Camera 0.5 m up at `(x, y)` looking along `yaw`, pitched down 0.3 rad (optical z forward).
fn camera(x: f64, y: f64, yaw: f64) -> Isometry3<f64> {
    let pitch: f64 = 0.3;
    let f = Vector3::new(yaw.cos() * pitch.cos(), yaw.sin() * pitch.cos(), -pitch.sin());
    let r = Vector3::new(yaw.sin(), -yaw.cos(), 0.0);
    let up = Vector3::new(yaw.cos() * pitch.sin(), yaw.sin() * pitch.sin(), pitch.cos());
    let rot = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[r, -up, f]));
    Isometry3::from_parts(Translation3::new(x, y, 0.5), UnitQuaternion::from_rotation_matrix(&rot))
}

/// Depth of a floor with one 0.3 m cube at `(bx, by)`, and the cube's mask.
fn render(cam: &Isometry3<f64>, (bx, by): (f64, f64)) -> (Vec<f32>, Vec<u8>) {
    let k = intrinsics();
    let (lo, hi) = ([bx - 0.15, by - 0.15, 0.0], [bx + 0.15, by + 0.15, 0.3]);
    let o = cam.translation.vector;
    let mut depth = vec![0.0f32; IMAGE_W * IMAGE_H];
    let mut mask = vec![0u8; IMAGE_W * IMAGE_H];
    for v in 0..IMAGE_H {
        for u in 0..IMAGE_W {
            let ray = Vector3::new((u as f64 - k.cx) / k.fx, (v as f64 - k.cy) / k.fy, 1.0);
            let d = cam.rotation * ray;
            let mut best = if d.z < 0.0 { -o.z / d.z } else { f64::INFINITY };
            let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
            for a in 0..3 {
                let (p, q) = ((lo[a] - o[a]) / d[a], (hi[a] - o[a]) / d[a]);
                t0 = t0.max(p.min(q));
                t1 = t1.min(p.max(q));
            }
            if t0 <= t1 && t0 > 0.0 && t0 < best {
                best = t0;
                mask[v * IMAGE_W + u] = 1;
            }
            if best <= 3.0 {
                depth[v * IMAGE_W + u] = best as f32;
            }
        }
    }
    (depth, mask)
}

#[derive(Debug, Clone)]
enum Op {
    Frame { x: f64, y: f64, yaw: f64, cube: (f64, f64) },
    Cells(Vec<(usize, usize, u8)>),
    Rescore(u8),
    Event { x: f64, y: f64 },
    Shift(i64, i64),
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        4 => (0.5..3.0f64, 0.5..2.5f64, -1.0..1.0f64, (0.8..3.2f64, 0.3..2.7f64))
            .prop_map(|(x, y, yaw, cube)| Op::Frame { x, y, yaw, cube }),
        1 => proptest::collection::vec((0..MAP_W, 0..MAP_H, 0u8..=3), 1..12).prop_map(Op::Cells),
        1 => (1u8..=3).prop_map(Op::Rescore),
        1 => (0.0..3.5f64, 0.0..3.0f64).prop_map(|(x, y)| Op::Event { x, y }),
        1 => (-20i64..=20, -20i64..=20).prop_map(|(dx, dy)| Op::Shift(dx, dy)),
    ]
}

fn apply(e: &mut CostMapEngine, op: &Op) {
    let label = e.labels_mut().intern("box");
    match op {
        Op::Frame { x, y, yaw, cube } => {
            let cam = camera(*x, *y, *yaw);
            let (depth, mask) = render(&cam, *cube);
            let masks = HazardMasks::merge(
                IMAGE_W,
                IMAGE_H,
                &[(MaskedHazard { label_id: label, anxiety: Anxiety::Level(2) }, &mask)],
            )
            .unwrap();
            let frame = DepthFrame {
                width: IMAGE_W,
                height: IMAGE_H,
                intrinsics: intrinsics(),
                depth: DepthPixels::F32(&depth),
                camera_to_world: cam,
            };
            e.integrate_frame(&frame, Some(&masks)).unwrap();
        }
        Op::Cells(cells) => {
            let g = *e.geometry();
            let set: Vec<(usize, u8, u16)> =
                cells.iter().map(|&(x, y, level)| (g.index(x, y), level, label)).collect();
            e.set_hazard_cells(&set).unwrap();
        }
        Op::Rescore(level) => {
            e.rescore_label("box", Anxiety::scored(*level).unwrap());
        }
        Op::Event { x, y } => {
            e.add_event(EventGaussian::isotropic(*x, *y, 0.2, 0.8)).unwrap();
        }
        Op::Shift(dx, dy) => e.shift(*dx, *dy),
    }
}

fn same_bits(a: &[f32], b: &[f32]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    #[test]
    fn consumers_fed_the_dirty_bounds_match_whole_window_copies(
        ops in proptest::collection::vec((op(), any::<bool>()), 1..14),
    ) {
        // Consumers look after some operations only, so changes and shifts pile up between
        // looks, as reports and a window shift do between two frames.
        let geometry = GridGeometry::new(MAP_W, MAP_H, RES, 0.0, 0.0);
        let mut e = CostMapEngine::with_geometry(MapConfig::default(), geometry, None).unwrap();
        let mut cache = OccupancyCache::default();
        // Coarse cells of 0.35 m do not line up with the window, so edge cells are partial.
        let mut incremental = CoarseGrid::new(30, 0.35, 1.6, 1.4);
        let mut whole = incremental.clone();
        let mut feed = |e: &mut CostMapEngine| {
            let dirty = e.take_dirty();
            cache.refresh(e, &dirty);
            let (g, planning) = (*e.geometry(), e.planning_cost());
            incremental.absorb_changed(&g, planning, |i| e.known(i), &dirty.rects);
            whole.absorb(&g, planning, |i| e.known(i));
            (cache.values().to_vec(), incremental.costs().to_vec(), whole.costs().to_vec())
        };
        feed(&mut e);
        for (k, (op, look)) in ops.iter().enumerate() {
            apply(&mut e, op);
            if matches!(op, Op::Shift(..)) {
                // What a shift recomputes equals a whole-window rebuild of what it kept.
                let rebuilt = CostMapEngine::restore(MapConfig::default(), e.snapshot()).unwrap();
                prop_assert!(same_bits(e.fused(), rebuilt.fused()), "fused after op {k} ({op:?})");
                prop_assert!(
                    same_bits(e.planning_cost(), rebuilt.planning_cost()),
                    "planning cost after op {k} ({op:?})"
                );
            }
            if !look && k + 1 < ops.len() {
                continue;
            }
            let (values, coarse_incremental, coarse_whole) = feed(&mut e);
            let expected = to_occupancy_grid(e.fused(), |i| e.known(i));
            prop_assert!(values == expected, "cost map values after op {k} ({op:?})");
            prop_assert!(
                same_bits(&coarse_incremental, &coarse_whole),
                "coarse grid after op {k} ({op:?})"
            );
        }
    }
}
