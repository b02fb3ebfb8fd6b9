//! The coarse global layer: its route search against a brute-force Dijkstra written here
//! from the edge-cost definition, its max-pooling against a brute-force downsample, and
//! the core driving a 30 m corridor whose goal lies far outside the map window, past a
//! hazard placed where the old clamped goal landed.

use std::f64::consts::SQRT_2;

use lac_edge::core::PlanState;
use lac_edge::map::obstacle::{PRIOR_FREE, PRIOR_OCCUPIED, PRIOR_UNKNOWN};
use lac_edge::map::{CostMapEngine, GridGeometry, InflationConfig, PriorMap};
use lac_edge::plan::global::{CoarseGrid, PriorCost, search_route};
use lac_edge::plan::{CornerRule, CostGraph, PlannerConfig};
use lac_shared::Pose3;
use proptest::prelude::*;

mod node_support;

// ---------------------------------------------------------------- brute-force Dijkstra

/// Effective cost of a raw cell under `config`, `None` when impassable.
fn passable_cost(raw: f32, config: &PlannerConfig) -> Option<f32> {
    let value = if raw.is_nan() { config.unknown_cost? } else { raw };
    (value < config.lethal_cost).then_some(value)
}

/// Least cost from `start` to every cell by O(n^2) Dijkstra over the 8-connected grid.
fn brute_force_costs(
    w: usize,
    h: usize,
    raw: &[f32],
    config: &PlannerConfig,
    start: usize,
) -> Vec<f64> {
    let n = w * h;
    let cell = |i: usize| passable_cost(raw[i], config);
    let mut dist = vec![f64::INFINITY; n];
    let mut done = vec![false; n];
    if cell(start).is_none() {
        return dist;
    }
    dist[start] = 0.0;
    let r = 1.0; // the test grids use 1 m cells
    while let Some(u) = (0..n)
        .filter(|&i| !done[i] && dist[i].is_finite())
        .min_by(|&a, &b| dist[a].total_cmp(&dist[b]))
    {
        done[u] = true;
        let (ux, uy) = ((u % w) as i64, (u / w) as i64);
        let cu = cell(u).unwrap_or(f32::INFINITY);
        for dy in -1i64..=1 {
            for dx in -1i64..=1 {
                if (dx, dy) == (0, 0) {
                    continue;
                }
                let (vx, vy) = (ux + dx, uy + dy);
                if vx < 0 || vy < 0 || vx >= w as i64 || vy >= h as i64 {
                    continue;
                }
                let v = vy as usize * w + vx as usize;
                let Some(cv) = cell(v) else { continue };
                if dx != 0 && dy != 0 {
                    let side_a = cell(uy as usize * w + vx as usize).is_none();
                    let side_b = cell(vy as usize * w + ux as usize).is_none();
                    let refused = match config.corner_rule {
                        CornerRule::NoSqueeze => side_a && side_b,
                        CornerRule::NoCornerCut => side_a || side_b,
                    };
                    if refused {
                        continue;
                    }
                }
                let step = if dx != 0 && dy != 0 { r * SQRT_2 } else { r };
                let c = step * (1.0 + config.cost_weight * f64::from(cu.max(cv)));
                if dist[u] + c < dist[v] {
                    dist[v] = dist[u] + c;
                }
            }
        }
    }
    dist
}

fn grid_case() -> impl Strategy<Value = (usize, usize, Vec<f32>, PlannerConfig, usize, usize)> {
    (2usize..=24, 2usize..=24, 0.0f64..12.0, prop::option::of(0.0f32..0.8), any::<bool>())
        .prop_flat_map(|(w, h, weight, unknown, strict)| {
            let cell = prop_oneof![
                6 => 0.0f32..0.95,
                2 => Just(1.0f32),
                1 => Just(f32::NAN),
            ];
            (
                Just(w),
                Just(h),
                prop::collection::vec(cell, w * h),
                Just(PlannerConfig {
                    cost_weight: weight,
                    unknown_cost: unknown,
                    corner_rule: if strict {
                        CornerRule::NoCornerCut
                    } else {
                        CornerRule::NoSqueeze
                    },
                    ..PlannerConfig::default()
                }),
                0..w * h,
                0..w * h,
            )
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// The route's cost equals the brute-force least cost, the route is a chain of
    /// neighbouring steps from start to goal whose summed cost (computed here) is that
    /// cost, and no route is reported exactly when the brute force finds none.
    #[test]
    fn route_search_is_exact((w, h, raw, config, start, goal) in grid_case()) {
        let geometry = GridGeometry::new(w, h, 1.0, 0.0, 0.0);
        let graph = CostGraph::new(geometry, &raw, &config).unwrap();
        let expected = brute_force_costs(w, h, &raw, &config, start)[goal];
        match search_route(&graph, start, goal) {
            None => prop_assert!(expected.is_infinite(), "no route, brute force {expected}"),
            Some(route) => {
                prop_assert!(expected.is_finite());
                prop_assert!((route.cost - expected).abs() <= 1e-9 * expected.max(1.0),
                    "route {} brute force {expected}", route.cost);
                prop_assert_eq!(route.cells.first(), Some(&start));
                prop_assert_eq!(route.cells.last(), Some(&goal));
                let mut total = 0.0;
                for pair in route.cells.windows(2) {
                    let (a, b) = (pair[0], pair[1]);
                    let (dx, dy) = ((a % w).abs_diff(b % w), (a / w).abs_diff(b / w));
                    prop_assert!(dx <= 1 && dy <= 1 && (dx, dy) != (0, 0));
                    let ca = passable_cost(raw[a], &config).unwrap();
                    let cb = passable_cost(raw[b], &config).unwrap();
                    let step = if dx == 1 && dy == 1 { SQRT_2 } else { 1.0 };
                    total += step * (1.0 + config.cost_weight * f64::from(ca.max(cb)));
                }
                prop_assert!((total - expected).abs() <= 1e-9 * expected.max(1.0));
            }
        }
    }
}

// ------------------------------------------------------------ brute-force downsampling

/// The pooling rule applied one coarse cell at a time over every window cell.
fn brute_force_pool(
    coarse: &GridGeometry,
    before: &[f32],
    window: &GridGeometry,
    planning: &[f32],
    known: &[bool],
) -> Vec<f32> {
    let wx1 = window.origin_x + window.width as f64 * window.resolution;
    let wy1 = window.origin_y + window.height as f64 * window.resolution;
    let mut out = before.to_vec();
    for cy in 0..coarse.height {
        for cx in 0..coarse.width {
            let x0 = coarse.origin_x + cx as f64 * coarse.resolution;
            let y0 = coarse.origin_y + cy as f64 * coarse.resolution;
            let (x1, y1) = (x0 + coarse.resolution, y0 + coarse.resolution);
            let mut max = 0.0f32;
            let mut seen = false;
            for fy in 0..window.height {
                for fx in 0..window.width {
                    let (px, py) = window.cell_center(fx, fy);
                    let inside = ((px - coarse.origin_x) / coarse.resolution).floor() == cx as f64
                        && ((py - coarse.origin_y) / coarse.resolution).floor() == cy as f64;
                    if inside {
                        let i = fy * window.width + fx;
                        max = max.max(planning[i]);
                        seen |= known[i];
                    }
                }
            }
            if !seen {
                continue;
            }
            let eps = 1e-9;
            let whole = x0 >= window.origin_x - eps
                && x1 <= wx1 + eps
                && y0 >= window.origin_y - eps
                && y1 <= wy1 + eps;
            let i = cy * coarse.width + cx;
            out[i] = if whole || out[i].is_nan() { max } else { out[i].max(max) };
        }
    }
    out
}

/// A coarse grid's centre, off the fine cells' lattice.
const COARSE_CENTRE: (f64, f64) = (0.37 * 0.05, -0.21 * 0.05);

type PoolCase = (GridGeometry, Vec<f32>, Vec<bool>, Vec<f32>, Vec<bool>, usize, f64);

fn pool_case() -> impl Strategy<Value = PoolCase> {
    (2usize..=5, 3usize..=20, 3usize..=20, -3.0f64..3.0, -3.0f64..3.0, 0usize..4).prop_flat_map(
        |(ratio, w, h, ox, oy, side_extra)| {
            let fine = 0.05;
            let window = GridGeometry::new(w, h, fine, ox * fine, oy * fine);
            let coarse_side = (w.max(h) / ratio) + 2 + side_extra;
            let level = prop_oneof![3 => 0.0f32..1.0, 1 => Just(0.0f32), 1 => Just(1.0f32)];
            (
                Just(window),
                prop::collection::vec(level.clone(), w * h),
                prop::collection::vec(prop::bool::weighted(0.6), w * h),
                prop::collection::vec(level, w * h),
                prop::collection::vec(prop::bool::weighted(0.6), w * h),
                Just(coarse_side),
                Just(fine * ratio as f64),
            )
        },
    )
}

fn same(a: &[f32], b: &[f32]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x == y || (x.is_nan() && y.is_nan()))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Two windows absorbed in turn (the second shifted by a few cells, so some coarse
    /// cells hold old values when it arrives) give the brute-force result of the pooling
    /// rule applied twice.
    #[test]
    fn max_pooling_matches_brute_force(
        (window, first, first_known, second, second_known, side, resolution) in pool_case(),
        (sx, sy) in (-4i64..=4, -4i64..=4),
    ) {
        let mut grid = CoarseGrid::new(side, resolution, COARSE_CENTRE.0, COARSE_CENTRE.1);
        let grid_geometry = *grid.geometry();
        prop_assert_eq!(grid_geometry, GridGeometry::centered(side, side, resolution, COARSE_CENTRE.0, COARSE_CENTRE.1));
        let unknown = vec![f32::NAN; grid_geometry.len()];
        grid.absorb(&window, &first, |i| first_known[i]);
        let expected_first = brute_force_pool(&grid_geometry, &unknown, &window, &first, &first_known);
        prop_assert!(same(grid.costs(), &expected_first));

        let mut moved = window;
        moved.origin_x += sx as f64 * window.resolution;
        moved.origin_y += sy as f64 * window.resolution;
        grid.absorb(&moved, &second, |i| second_known[i]);
        let expected = brute_force_pool(&grid_geometry, &expected_first, &moved, &second, &second_known);
        prop_assert!(same(grid.costs(), &expected));
    }
}

#[test]
fn a_window_with_no_known_cell_leaves_the_grid_unknown() {
    let window = GridGeometry::new(8, 8, 0.05, 0.0, 0.0);
    let mut grid = CoarseGrid::new(10, 0.2, 0.0, 0.0);
    grid.absorb(&window, &[0.7; 64], |_| false);
    assert!(grid.costs().iter().all(|c| c.is_nan()));
    // A planning grid of the wrong length is ignored.
    grid.absorb(&window, &[0.7; 10], |_| true);
    assert!(grid.costs().iter().all(|c| c.is_nan()));
}

// ------------------------------------------------------------------- prior seeding

/// The inflated planning cost of every prior cell by brute force: the distance from its
/// centre to the nearest occupied cell's centre, through Nav2's inflation formula.
fn brute_force_prior_cost(prior: &PriorMap, inflation: &InflationConfig) -> Vec<f32> {
    let (w, h, r) = (prior.width, prior.height, prior.resolution);
    let occupied: Vec<(usize, usize)> =
        (0..w * h).filter(|&i| prior.cells[i] == PRIOR_OCCUPIED).map(|i| (i % w, i / w)).collect();
    (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            let d = occupied
                .iter()
                .map(|&(ox, oy)| (x.abs_diff(ox) as f64).hypot(y.abs_diff(oy) as f64) * r)
                .fold(f64::INFINITY, f64::min);
            if d <= inflation.inscribed_radius_m + 1e-9 {
                1.0
            } else if d <= inflation.inflation_radius_m + 1e-9 {
                (0.99 * (-inflation.cost_scaling_factor * (d - inflation.inscribed_radius_m)).exp())
                    as f32
            } else {
                0.0
            }
        })
        .collect()
}

fn prior_case() -> impl Strategy<Value = (PriorMap, f64, (f64, f64))> {
    (4usize..=30, 4usize..=30, 2usize..=4, -1.0f64..1.0, -1.0f64..1.0).prop_flat_map(
        |(w, h, ratio, ox, oy)| {
            let state = prop_oneof![
                6 => Just(PRIOR_FREE),
                2 => Just(PRIOR_OCCUPIED),
                1 => Just(PRIOR_UNKNOWN),
            ];
            (
                prop::collection::vec(state, w * h).prop_map(move |cells| PriorMap {
                    width: w,
                    height: h,
                    resolution: 0.05,
                    origin: [ox, oy, 0.0],
                    cells,
                }),
                Just(0.05 * ratio as f64),
                (-1.0f64..1.0, -1.0f64..1.0),
            )
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]

    /// A prior pooled into an empty coarse grid gives each coarse cell the max, over the
    /// prior cells whose centres it holds, of the inflated cost computed here by brute
    /// force; unknown when the prior knows none of them.
    #[test]
    fn seeding_from_a_prior_pools_its_inflated_cost((prior, resolution, centre) in prior_case()) {
        let inflation = InflationConfig::default();
        let mut grid = CoarseGrid::new(12, resolution, centre.0, centre.1);
        let g = *grid.geometry();
        let seed = PriorCost::of(&prior, &g, &inflation);
        if let Some(seed) = &seed {
            grid.seed(&seed.geometry, &seed.cost, |i| seed.known[i]);
        }
        let fine = brute_force_prior_cost(&prior, &inflation);
        let mut expected = vec![f32::NAN; g.len()];
        let mut seen = vec![false; g.len()];
        for y in 0..prior.height {
            for x in 0..prior.width {
                let px = prior.origin[0] + (x as f64 + 0.5) * prior.resolution;
                let py = prior.origin[1] + (y as f64 + 0.5) * prior.resolution;
                let Some((cx, cy)) = g.world_to_cell(px, py) else { continue };
                let i = y * prior.width + x;
                let c = g.index(cx, cy);
                let known = prior.cells[i] != PRIOR_UNKNOWN;
                expected[c] = if expected[c].is_nan() { fine[i] } else { expected[c].max(fine[i]) };
                seen[c] |= known;
            }
        }
        for c in 0..g.len() {
            let got = grid.costs()[c];
            if !seen[c] {
                prop_assert!(got.is_nan(), "cell {c}: {got}, expected unknown");
            } else {
                prop_assert!((got - expected[c]).abs() < 1e-5, "cell {c}: {got} vs {}", expected[c]);
            }
        }
    }
}

#[test]
fn cells_the_window_has_shown_keep_their_value_when_a_prior_is_pooled() {
    let window = GridGeometry::new(8, 8, 0.05, 0.0, 0.0);
    let mut grid = CoarseGrid::new(4, 0.2, 0.4, 0.4);
    grid.absorb(&window, &[0.25; 64], |_| true);
    let before = grid.costs().to_vec();
    // A prior that is wall everywhere over the same square.
    let prior = PriorMap {
        width: 16,
        height: 16,
        resolution: 0.05,
        origin: [0.0, 0.0, 0.0],
        cells: vec![PRIOR_OCCUPIED; 256],
    };
    let seed = PriorCost::of(&prior, grid.geometry(), &InflationConfig::default()).unwrap();
    grid.seed(&seed.geometry, &seed.cost, |i| seed.known[i]);
    for (c, (&after, &was)) in grid.costs().iter().zip(&before).enumerate() {
        if was.is_nan() {
            assert_eq!(after, 1.0, "cell {c} was unknown and is wall in the prior");
        } else {
            assert_eq!(after, was, "cell {c} was shown by the window");
        }
    }
}

// ------------------------------------------------------------------- core in a corridor

/// Corridor interior x 0.1 .. 33.9, y 0.1 .. 4.9 (5 m wide, 34 m long); everything else
/// in the prior is wall.
fn corridor_prior() -> PriorMap {
    let resolution = 0.05;
    let origin = [-8.0, -8.0, 0.0];
    let (width, height) = (1000usize, 420usize);
    let mut cells = vec![PRIOR_OCCUPIED; width * height];
    for y in 0..height {
        for x in 0..width {
            let wx = origin[0] + (x as f64 + 0.5) * resolution;
            let wy = origin[1] + (y as f64 + 0.5) * resolution;
            if wx > 0.1 && wx < 33.9 && wy > 0.1 && wy < 4.9 {
                cells[y * width + x] = PRIOR_FREE;
            }
        }
    }
    PriorMap { width, height, resolution, origin, cells }
}

struct Drive {
    reached: bool,
    final_pose: (f64, f64),
    min_wall_clearance: f64,
    subgoal_costs: Vec<f32>,
}

/// Drives a unicycle robot with the core's commands from (1.5, 2.5) to (31.5, 2.5), a
/// hazard (level 3, radius 0.6 m) centred where the goal clamped to the first window
/// lands.
fn drive(global: bool) -> Drive {
    let mut config = node_support::rolling_window_config(240, 3.0, (256, 24));
    config.controller.dt = 0.1;
    config.planner.global.enabled = global;
    let start = (1.5, 2.5);
    let goal = (31.5, 2.5);
    let geometry = GridGeometry::centered(240, 240, 0.05, start.0, start.1);
    let engine =
        CostMapEngine::with_geometry(config.map.clone(), geometry, Some(corridor_prior())).unwrap();
    // The goal clamped to this window: its east edge on the corridor's centre line.
    let clamped = (geometry.origin_x + 240.0 * 0.05 - 0.025, goal.1);
    let mut core =
        node_support::core_with_hazard_discs(config, engine, &[(clamped.0, clamped.1, 0.6)], goal);

    let (mut x, mut y, mut yaw) = (start.0, start.1, 0.0f64);
    let dt = 0.1;
    let mut min_wall_clearance = f64::INFINITY;
    let mut subgoal_costs = Vec::new();
    for seq in 0..1500u64 {
        let t = seq as f64 * dt;
        let mut frame = node_support::frame_with_labels("go1", seq, t, None);
        frame.header.base_in_world = Pose3::from_xyz_yaw(x, y, 0.0, yaw);
        let out = core.on_frame(&frame, t).unwrap();
        if matches!(out.plan, PlanState::Reached) {
            return Drive { reached: true, final_pose: (x, y), min_wall_clearance, subgoal_costs };
        }
        if let (Some(sub), Some(map)) = (core.global_route().and_then(|g| g.subgoal()), core.map())
        {
            let g = map.geometry();
            if let Some((cx, cy)) = g.world_to_cell(sub.0, sub.1) {
                subgoal_costs.push(map.planning_cost()[g.index(cx, cy)]);
            }
        }
        let c = out.cmd;
        x += (c.linear_x * yaw.cos() - c.linear_y * yaw.sin()) * dt;
        y += (c.linear_x * yaw.sin() + c.linear_y * yaw.cos()) * dt;
        yaw += c.angular_z * dt;
        let clearance = (y - 0.1).min(4.9 - y).min(x - 0.1).min(33.9 - x);
        min_wall_clearance = min_wall_clearance.min(clearance);
    }
    Drive { reached: false, final_pose: (x, y), min_wall_clearance, subgoal_costs }
}

#[test]
fn the_core_reaches_a_goal_30_m_down_a_corridor_past_the_hazard_at_the_clamped_goal() {
    let run = drive(true);
    assert!(run.reached, "stopped at {:?}", run.final_pose);
    // The robot (0.3 m radius in the controller's footprint) never touched a wall.
    assert!(run.min_wall_clearance > 0.3, "wall clearance {}", run.min_wall_clearance);
    // The subgoals the window planned to were all low-cost cells, never the hazard.
    assert!(!run.subgoal_costs.is_empty());
    let max_cost = PlannerConfig::default().global.subgoal_max_cost;
    assert!(run.subgoal_costs.iter().all(|&c| c < max_cost), "{:?}", run.subgoal_costs);
}
