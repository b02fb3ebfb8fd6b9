//! `lac-bench map`: the map engine against the reference algorithm on identical
//! inputs in the same run. Grid cases apply a sequence of local hazard changes (one
//! camera view per frame); the `frame` case integrates 640x480 depth frames end to end.

use std::time::Instant;

use lac_edge::map::{
    Anxiety, CostMapEngine, DepthFrame, DepthPixels, GridGeometry, HazardMasks, MapConfig,
    MaskedHazard, NO_LABEL, PinholeIntrinsics,
};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng, rngs::SmallRng};
use serde_json::json;

use crate::reference_map::ReferenceMap;

/// Side of the square region a frame changes (a 3 m camera view at 0.05 m).
const VIEW_CELLS: usize = 60;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { f64::NAN } else { v[v.len() / 2] }
}

fn ms(start: Instant) -> f64 {
    start.elapsed().as_secs_f64() * 1e3
}

/// Draws a hazard level 1..3 for cell `(x, y)` under the case's distribution.
fn draw_level(
    rng: &mut SmallRng,
    fraction: f64,
    clustered: bool,
    x: usize,
    y: usize,
    blobs: &[(f64, f64, f64)],
) -> u8 {
    let inside = if clustered {
        blobs.iter().any(|&(bx, by, r)| (x as f64 - bx).hypot(y as f64 - by) <= r)
    } else {
        rng.random_bool(fraction)
    };
    if inside { rng.random_range(1..=3) } else { 0 }
}

/// Blobs covering about `fraction` of an `n x n` grid.
fn blobs_for(rng: &mut SmallRng, n: usize, fraction: f64) -> Vec<(f64, f64, f64)> {
    let radius = 6.0;
    let count =
        ((fraction * (n * n) as f64) / (std::f64::consts::PI * radius * radius)).ceil() as usize;
    (0..count.max(1))
        .map(|_| (rng.random_range(0.0..n as f64), rng.random_range(0.0..n as f64), radius))
        .collect()
}

struct GridCase {
    n: usize,
    fraction: f64,
    clustered: bool,
    frames: usize,
    reference_frames: usize,
}

fn run_grid_case(case: &GridCase, json_out: bool) -> anyhow::Result<()> {
    let mut rng = SmallRng::seed_from_u64(42 + case.n as u64);
    let n = case.n;
    let geometry = GridGeometry::new(n, n, 0.05, 0.0, 0.0);
    let config = MapConfig::default();
    let mut ours = CostMapEngine::with_geometry(config.clone(), geometry, None)?;
    let mut reference = ReferenceMap::new(geometry, config.gaussian);
    let blobs = blobs_for(&mut rng, n, case.fraction);
    let mut initial = Vec::new();
    for y in 0..n {
        for x in 0..n {
            let l = draw_level(&mut rng, case.fraction, case.clustered, x, y, &blobs);
            if l > 0 {
                initial.push((geometry.index(x, y), l, 0u16));
                reference.anxiety.insert((x as i32, y as i32), l);
            }
        }
    }
    let t = Instant::now();
    ours.set_hazard_cells(&initial)?;
    let ours_full_ms = ms(t);
    let hazard_cells = initial.len();
    // Frames: each re-observes one view region (new blobs there when clustered).
    let mut ours_ms = Vec::new();
    let mut reference_ms = Vec::new();
    let mut max_abs_err = 0.0f32;
    for f in 0..case.frames {
        let view = VIEW_CELLS.min(n);
        let (x0, y0) = (rng.random_range(0..=n - view), rng.random_range(0..=n - view));
        let local_blobs = blobs_for(&mut rng, view, case.fraction)
            .into_iter()
            .map(|(bx, by, r)| (bx + x0 as f64, by + y0 as f64, r))
            .collect::<Vec<_>>();
        let mut changes = Vec::new();
        for y in y0..y0 + view {
            for x in x0..x0 + view {
                let l = draw_level(&mut rng, case.fraction, case.clustered, x, y, &local_blobs);
                changes.push((geometry.index(x, y), l, if l > 0 { 0 } else { NO_LABEL }));
            }
        }
        let t = Instant::now();
        ours.set_hazard_cells(&changes)?;
        ours_ms.push(ms(t));
        // The reference applies the same changes; it is timed (with its full rebuild)
        // on the first `reference_frames` frames and kept in step on the others.
        let t = Instant::now();
        reference.apply_changes(&changes, n);
        if f < case.reference_frames {
            let fused = reference.rebuild();
            reference_ms.push(ms(t));
            let err =
                fused.iter().zip(ours.fused()).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
            max_abs_err = max_abs_err.max(err);
        }
    }
    let final_err = reference
        .rebuild()
        .iter()
        .zip(ours.fused())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    max_abs_err = max_abs_err.max(final_err);
    let ours_med = median(&mut ours_ms);
    let ref_med = median(&mut reference_ms);
    let t = Instant::now();
    ours.rebuild();
    let ours_rebuild_ms = ms(t);
    let row = json!({
        "case": format!("grid-{}-{}", if case.clustered { "clustered" } else { "uniform" }, case.fraction),
        "grid": format!("{n}x{n}"),
        "hazard_fraction": case.fraction,
        "hazard_cells": hazard_cells,
        "distribution": if case.clustered { "clustered" } else { "uniform" },
        "frame_change": format!("{VIEW_CELLS}x{VIEW_CELLS} cells"),
        "ours_ms": ours_med,
        "reference_ms": ref_med,
        "speedup": ref_med / ours_med,
        "ours_full_rebuild_ms": ours_rebuild_ms,
        "full_rebuild_speedup": ref_med / ours_rebuild_ms,
        "ours_initial_build_ms": ours_full_ms,
        "frames": case.frames,
        "reference_frames": case.reference_frames,
        "max_abs_err": max_abs_err,
    });
    print_row(&row, json_out);
    Ok(())
}

fn print_row(row: &serde_json::Value, json_out: bool) {
    if json_out {
        println!("{row}");
    } else {
        let get = |k: &str| row.get(k).cloned().unwrap_or_default();
        println!(
            "{:<28} {:>9} ours {:>9.3} ms  reference {:>10.2} ms  speedup {:>8.1}x  max_abs_err {:.2e}",
            get("case").as_str().unwrap_or(""),
            get("grid").as_str().unwrap_or(""),
            get("ours_ms").as_f64().unwrap_or(f64::NAN),
            get("reference_ms").as_f64().unwrap_or(f64::NAN),
            get("speedup").as_f64().unwrap_or(f64::NAN),
            get("max_abs_err").as_f64().unwrap_or(f64::NAN),
        );
    }
}

/// Camera-to-world of a camera at `(x, y, h)` looking along `yaw`, pitched down.
pub(crate) fn camera_pose(x: f64, y: f64, h: f64, yaw: f64, pitch: f64) -> Isometry3<f64> {
    let f = Vector3::new(yaw.cos() * pitch.cos(), yaw.sin() * pitch.cos(), -pitch.sin());
    let right = Vector3::new(yaw.sin(), -yaw.cos(), 0.0);
    let up = Vector3::new(yaw.cos() * pitch.sin(), yaw.sin() * pitch.sin(), pitch.cos());
    let rot = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[right, -up, f]));
    Isometry3::from_parts(Translation3::new(x, y, h), UnitQuaternion::from_rotation_matrix(&rot))
}

/// Room scene for the frame case: floor, a far wall and three upright boxes that are
/// hazards (levels 1, 2, 3). Returns depth in mm and the per-pixel hazard index.
pub(crate) fn render_room(
    cam: &Isometry3<f64>,
    w: usize,
    h: usize,
    k: (f64, f64, f64, f64),
) -> (Vec<u16>, Vec<u8>) {
    let boxes = [
        ([1.2, -0.9, 0.0], [1.6, -0.4, 0.9], 1u8),
        ([1.8, 0.1, 0.0], [2.1, 0.6, 1.1], 2u8),
        ([2.3, -0.2, 0.0], [2.5, 0.1, 1.4], 3u8),
        ([3.5, -9.0, 0.0], [3.6, 9.0, 2.5], 0u8),
    ];
    let o = cam.translation.vector;
    let mut depth = vec![0u16; w * h];
    let mut hazard = vec![0u8; w * h];
    for v in 0..h {
        for u in 0..w {
            let d =
                cam.rotation * Vector3::new((u as f64 - k.2) / k.0, (v as f64 - k.3) / k.1, 1.0);
            let mut best = if d.z < 0.0 { -o.z / d.z } else { f64::INFINITY };
            let mut id = 0u8;
            for (min, max, level) in &boxes {
                let (mut t0, mut t1) = (1e-9f64, f64::INFINITY);
                for a in 0..3 {
                    if d[a].abs() < 1e-12 {
                        if o[a] < min[a] || o[a] > max[a] {
                            t0 = f64::INFINITY;
                        }
                        continue;
                    }
                    let (p, q) = ((min[a] - o[a]) / d[a], (max[a] - o[a]) / d[a]);
                    t0 = t0.max(p.min(q));
                    t1 = t1.min(p.max(q));
                }
                if t0 <= t1 && t0 < best {
                    best = t0;
                    id = *level;
                }
            }
            if best.is_finite() && best < 60.0 {
                depth[v * w + u] = (best * 1000.0).round() as u16;
                hazard[v * w + u] = id;
            }
        }
    }
    (depth, hazard)
}

fn run_frame_case(json_out: bool, frames: usize) -> anyhow::Result<()> {
    let (w, h) = (640usize, 480usize);
    let k = (525.0, 525.0, 319.5, 239.5);
    let n = 800;
    let geometry = GridGeometry::new(n, n, 0.05, -20.0, -20.0);
    let mut config = MapConfig { rolling: false, ..MapConfig::default() };
    // Same rules as the reference: no depth-edge filter, mm depth up to 3 m.
    config.projection.depth_edge_filter = None;
    let mut ours = CostMapEngine::with_geometry(config.clone(), geometry, None)?;
    let mut reference = ReferenceMap::new(geometry, config.gaussian);
    // Hazard memory from earlier in the run: 0.5% of the map in blobs, away from the view.
    let mut rng = SmallRng::seed_from_u64(7);
    let mut memory = Vec::new();
    for (bx, by, r) in blobs_for(&mut rng, n, 0.005) {
        for y in (by - r).max(0.0) as usize..((by + r) as usize + 1).min(n) {
            for x in (bx - r).max(0.0) as usize..((bx + r) as usize + 1).min(n) {
                let (wx, wy) = geometry.cell_center(x, y);
                if (x as f64 - bx).hypot(y as f64 - by) <= r
                    && !(wx > -1.0 && wx < 8.0 && wy.abs() < 5.0)
                {
                    memory.push((geometry.index(x, y), 2u8, 0u16));
                    reference.anxiety.insert((x as i32, y as i32), 2);
                }
            }
        }
    }
    ours.set_hazard_cells(&memory)?;
    let labels: Vec<u16> =
        ["low box", "mid box", "tall box"].iter().map(|l| ours.labels_mut().intern(l)).collect();
    let hazards: Vec<MaskedHazard> = labels
        .iter()
        .enumerate()
        .map(|(i, &l)| MaskedHazard { label_id: l, anxiety: Anxiety::Level(i as u8 + 1) })
        .collect();
    let mut ours_ms = Vec::new();
    let mut reference_ms = Vec::new();
    let mut max_abs_err = 0.0f32;
    for f in 0..frames {
        // The robot walks towards the boxes at 0.5 m/s, 10 Hz, turning slightly.
        let x = -0.5 + 0.05 * f as f64;
        let yaw = 0.15 * (f as f64 * 0.3).sin();
        let cam = camera_pose(x, 0.02 * f as f64, 0.45, yaw, 0.25);
        let (depth, pixel_hazard) = render_room(&cam, w, h, k);
        let masks = HazardMasks {
            width: w,
            height: h,
            pixel_hazard: pixel_hazard.clone(),
            hazards: hazards.clone(),
        };
        let frame = DepthFrame {
            width: w,
            height: h,
            intrinsics: PinholeIntrinsics { fx: k.0, fy: k.1, cx: k.2, cy: k.3 },
            depth: DepthPixels::U16 { values: &depth, metres_per_unit: 0.001 },
            camera_to_world: cam,
        };
        let t = Instant::now();
        ours.integrate_frame(&frame, Some(&masks))?;
        ours_ms.push(ms(t));
        let t = Instant::now();
        let fused = reference.integrate_frame(w, h, k, &depth, &pixel_hazard, &[1, 2, 3], &cam);
        reference_ms.push(ms(t));
        debug_assert_eq!(fused.len(), geometry.len());
    }
    // Compare hazard cost (both maps hold the same hazard cells; obstacles differ by
    // design: ours clears along rays, the reference never clears).
    let mut ref_hazard = vec![0.0f32; geometry.len()];
    let reference_obstacles = reference.obstacles.len();
    reference.obstacles.clear();
    for (i, v) in reference.rebuild().into_iter().enumerate() {
        ref_hazard[i] = v;
    }
    for (a, b) in ref_hazard.iter().zip(ours.hazard_cost()) {
        max_abs_err = max_abs_err.max((a - b).abs());
    }
    let ours_obstacles = (0..geometry.len()).filter(|&i| ours.obstacle().is_occupied(i)).count();
    let ours_p99 = {
        let mut v = ours_ms.clone();
        v.sort_by(f64::total_cmp);
        v[(v.len() * 99 / 100).min(v.len() - 1)]
    };
    let ours_med = median(&mut ours_ms);
    let ref_med = median(&mut reference_ms);
    let row = json!({
        "case": "frame",
        "grid": format!("{n}x{n}"),
        "image": format!("{w}x{h}"),
        "hazard_fraction": ours.hazard().count() as f64 / geometry.len() as f64,
        "hazard_cells": ours.hazard().count(),
        "frames": frames,
        "ours_ms": ours_med,
        "ours_p99_ms": ours_p99,
        "reference_ms": ref_med,
        "speedup": ref_med / ours_med,
        "max_abs_err": max_abs_err,
        "obstacle_cells_ours": ours_obstacles,
        "obstacle_cells_reference": reference_obstacles,
    });
    print_row(&row, json_out);
    Ok(())
}

/// Runs every case (or those whose name starts with `only`); `quick` shortens the
/// frame sequences.
pub fn run(json_out: bool, quick: bool, only: Option<&str>) -> anyhow::Result<()> {
    let frames = if quick { 5 } else { 30 };
    let wanted = |name: &str| only.is_none_or(|p| name.starts_with(p));
    for &n in &[200usize, 800] {
        for &fraction in &[0.005, 0.02, 0.2] {
            for &clustered in &[false, true] {
                let heavy = n == 800 && fraction >= 0.2;
                let case = GridCase {
                    n,
                    fraction,
                    clustered,
                    frames,
                    reference_frames: if heavy {
                        2
                    } else if n == 800 {
                        5
                    } else {
                        frames.min(10)
                    },
                };
                let name = format!(
                    "grid-{}-{}-{n}",
                    if clustered { "clustered" } else { "uniform" },
                    fraction
                );
                if wanted(&name) {
                    run_grid_case(&case, json_out)?;
                }
            }
        }
    }
    if wanted("frame") {
        run_frame_case(json_out, if quick { 12 } else { 40 })?;
    }
    Ok(())
}
