//! `lac-bench plan`: D* Lite on an 800x800 cost grid (rooms, walls, hazard blobs) - the
//! initial plan; replans after a new 1 m hazard blob appears on the path of the moving
//! robot near it, half-way and near the goal; and a rolling-window recentre with the search
//! carried across - each against A* from scratch (`pathfinding`) on the same graph and
//! against our own planner built from scratch. Replans also report D* Lite's repair alone
//! and its fresh search in place, the two sides of its fresh-search rule, and the same
//! drive with the planner's bounded replans on (`bounded_ms`); `*_ns_per_expansion` is
//! the median time over the median expansions, for ours and for the fresh search in place;
//! `followup_*` is the replan after each one, with the robot advanced and nothing changed,
//! which does whatever work the replan left queued.

use std::time::Instant;

use anyhow::{Context, bail};
use lac_edge::map::GridGeometry;
use lac_edge::plan::{CostGraph, DStarLite, PlanOutcome, PlannerConfig};
use pathfinding::num_traits::Zero;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const SIZE: usize = 800;
const RESOLUTION: f64 = 0.05;
const SEED: u64 = 7;
const INITIAL_RUNS: usize = 5;
/// Replans per drive: the robot advances, a blob appears ahead, the planner repairs.
const DRIVE_STEPS: usize = 15;
/// Cells the robot advances along its path between replans.
const ADVANCE_CELLS: usize = 8;
/// Where the new blob appears: metres ahead of the robot along its path (near case).
const BLOB_AHEAD_M: f64 = 2.0;
const BLOB_DIAMETER_M: f64 = 1.0;
const BLOB_SIGMA_M: f64 = 0.2;
const RECENTRE_STEPS: usize = 8;
/// Cells the robot drives along its path between recentres (2 m).
const RECENTRE_ADVANCE: usize = 40;

/// Path cost for `pathfinding`, ordered with `total_cmp`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Cost(f64);

impl Eq for Cost {}

impl PartialOrd for Cost {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Cost {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

impl std::ops::Add for Cost {
    type Output = Cost;
    fn add(self, other: Cost) -> Cost {
        Cost(self.0 + other.0)
    }
}

impl Zero for Cost {
    fn zero() -> Self {
        Cost(0.0)
    }
    fn is_zero(&self) -> bool {
        self.0 == 0.0
    }
}

/// A* from scratch with the same successors and the same (octile) heuristic; returns the
/// cost and the number of expanded nodes.
fn astar(graph: &CostGraph, start: usize, goal: usize) -> (Option<f64>, usize) {
    let mut expanded = 0usize;
    let result = pathfinding::directed::astar::astar(
        &start,
        |&u| {
            expanded += 1;
            graph.successors(u).map(|(v, c)| (v, Cost(c)))
        },
        |&u| Cost(graph.heuristic(u, goal)),
        |&u| u == goal,
    );
    (result.map(|(_, c)| c.0), expanded)
}

/// Rooms 8 m apart with 0.2 m walls and 1.2 m doors, and random hazard blobs, on a square
/// world of `size` cells.
fn build_world_of(rng: &mut StdRng, size: usize) -> Vec<f32> {
    let mut costs = vec![0.0f32; size * size];
    let (spacing, thick, door) = (160usize, 4usize, 24usize);
    for i in (0..=size).step_by(spacing) {
        let line = i.min(size - thick);
        for seg in (0..size).step_by(spacing) {
            let gap = seg + thick + rng.random_range(0..spacing - 2 * thick - door);
            let outer = i == 0 || i == size;
            for along in seg..(seg + spacing).min(size) {
                if !outer && (gap..gap + door).contains(&along) {
                    continue;
                }
                for t in line..line + thick {
                    costs[t * size + along] = 1.0; // horizontal wall
                    costs[along * size + t] = 1.0; // vertical wall
                }
            }
        }
    }
    for _ in 0..120 {
        let cx = rng.random_range(0..size);
        let cy = rng.random_range(0..size);
        let sigma = rng.random_range(0.15..0.6);
        let peak = rng.random_range(0.2f32..0.9);
        stamp_blob(&mut costs, size, (cx, cy), sigma, 3.0 * sigma, peak);
    }
    costs
}

/// Raises costs to `peak x exp(-d^2 / 2 sigma^2)` within `radius_m`; returns the changes.
fn stamp_blob(
    costs: &mut [f32],
    size: usize,
    (cx, cy): (usize, usize),
    sigma: f64,
    radius_m: f64,
    peak: f32,
) -> Vec<(usize, f32)> {
    let r = (radius_m / RESOLUTION).ceil() as usize;
    let mut changes = Vec::new();
    for y in cy.saturating_sub(r)..(cy + r + 1).min(size) {
        for x in cx.saturating_sub(r)..(cx + r + 1).min(size) {
            let d = (x.abs_diff(cx).pow(2) + y.abs_diff(cy).pow(2)) as f64;
            let d = d.sqrt() * RESOLUTION;
            if d > radius_m {
                continue;
            }
            let value = (f64::from(peak) * (-d * d / (2.0 * sigma * sigma)).exp()) as f32;
            let cell = &mut costs[y * size + x];
            if value > *cell {
                *cell = value;
                changes.push((y * size + x, value));
            }
        }
    }
    changes
}

fn clear_square(costs: &mut [f32], size: usize, (cx, cy): (usize, usize), r: usize) {
    for y in cy - r..=cy + r {
        for x in cx - r..=cx + r {
            costs[y * size + x] = 0.0;
        }
    }
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 { values[n / 2] } else { 0.5 * (values[n / 2 - 1] + values[n / 2]) }
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

#[derive(Default)]
struct Samples {
    ours_ms: Vec<f64>,
    astar_ms: Vec<f64>,
    scratch_ms: Vec<f64>,
    repair_ms: Vec<f64>,
    /// The same drive with bounded replans on.
    bounded_ms: Vec<f64>,
    bounded_expanded: Vec<f64>,
    fresh_in_place_ms: Vec<f64>,
    expanded: Vec<f64>,
    /// Expansions of our fresh search on the same problem.
    fresh_expanded: Vec<f64>,
    astar_expanded: Vec<f64>,
    changed_cells: Vec<f64>,
    /// The next replan after each one: the robot advances, nothing else changes.
    followup_ms: Vec<f64>,
    followup_expanded: Vec<f64>,
    max_rel_err: f64,
}

impl Samples {
    fn agree(&mut self, ours: Option<f64>, astar: Option<f64>) -> anyhow::Result<()> {
        match (ours, astar) {
            (Some(a), Some(b)) => {
                self.max_rel_err = self.max_rel_err.max((a - b).abs() / b.abs().max(1e-300));
                Ok(())
            }
            (None, None) => Ok(()),
            _ => bail!("D* Lite {ours:?} and A* {astar:?} disagree on whether a path exists"),
        }
    }

    fn print(&mut self, case: &str, json: bool) {
        let ours = median(&mut self.ours_ms);
        let astar = median(&mut self.astar_ms);
        let expanded = median(&mut self.expanded);
        // Per-expansion cost of a search taking `ms` for `expanded` expansions.
        let ns_per = |ms: f64, expanded: f64| (expanded > 0.0).then(|| round(ms * 1e6 / expanded));
        let mut out = serde_json::json!({
            "case": case,
            "grid": format!("{SIZE}x{SIZE}"),
            "resolution_m": RESOLUTION,
            "runs": self.ours_ms.len(),
            "ours_ms": round(ours),
            "ours_max_ms": round(self.ours_ms.iter().copied().fold(0.0, f64::max)),
            "astar_ms": round(astar),
            "speedup": round(astar / ours),
            "expanded": expanded,
            "ours_ns_per_expansion": ns_per(ours, expanded),
            "astar_expanded": median(&mut self.astar_expanded),
            "max_cost_rel_err": self.max_rel_err,
            "costs_agree": self.max_rel_err <= 1e-9,
        });
        if !self.scratch_ms.is_empty() {
            let scratch = median(&mut self.scratch_ms);
            out["ours_from_scratch_ms"] = round(scratch).into();
            out["speedup_vs_scratch"] = round(scratch / ours).into();
            out["changed_cells"] = median(&mut self.changed_cells).into();
        }
        if !self.followup_ms.is_empty() {
            out["followup_ms"] = round(median(&mut self.followup_ms)).into();
            out["followup_max_ms"] =
                round(self.followup_ms.iter().copied().fold(0.0, f64::max)).into();
            out["followup_expanded"] = median(&mut self.followup_expanded).into();
        }
        if !self.repair_ms.is_empty() {
            out["bounded_ms"] = round(median(&mut self.bounded_ms)).into();
            out["bounded_expanded"] = median(&mut self.bounded_expanded).into();
            out["repair_only_ms"] = round(median(&mut self.repair_ms)).into();
            let fresh_in_place = median(&mut self.fresh_in_place_ms);
            out["fresh_in_place_ms"] = round(fresh_in_place).into();
            out["fresh_in_place_ns_per_expansion"] =
                ns_per(fresh_in_place, median(&mut self.fresh_expanded)).into();
        }
        if json {
            println!("{out}");
        } else {
            println!(
                "{case:<12} ours {ours:9.3} ms   A* {astar:9.3} ms   speedup {:7.1}x   expanded {}   rel err {:.1e}",
                astar / ours,
                out["expanded"],
                self.max_rel_err
            );
        }
    }
}

fn round(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}

pub fn run(json: bool) -> anyhow::Result<()> {
    let mut rng = StdRng::seed_from_u64(SEED);
    let geometry = GridGeometry::new(SIZE, SIZE, RESOLUTION, 0.0, 0.0);
    let config = PlannerConfig::default();
    let mut world = build_world_of(&mut rng, SIZE);
    let (start, goal) = ((20, 20), (SIZE - 21, SIZE - 21));
    clear_square(&mut world, SIZE, start, 3);
    clear_square(&mut world, SIZE, goal, 3);
    let index = |(x, y): (usize, usize)| y * SIZE + x;

    // Initial plan: D* Lite (allocation + search + path) vs A* on a prebuilt graph.
    let base_graph = CostGraph::new(geometry, &world, &config)?;
    let mut initial = Samples::default();
    for _ in 0..INITIAL_RUNS {
        let t = Instant::now();
        let mut planner = DStarLite::new(geometry, &world, start, goal, config)?;
        let outcome = planner.compute();
        let path = planner.path();
        initial.ours_ms.push(ms(t));
        let t = Instant::now();
        let (astar_cost, astar_expanded) = astar(&base_graph, index(start), index(goal));
        initial.astar_ms.push(ms(t));
        initial.expanded.push(outcome.expanded() as f64);
        initial.astar_expanded.push(astar_expanded as f64);
        initial.agree(outcome.cost(), astar_cost)?;
        path.context("initial plan found no path")?;
    }
    initial.print("initial", json);

    let cases = [("replan_near", None), ("replan_mid", Some(0.5)), ("replan_far", Some(0.9))];
    for (case, ahead_fraction) in cases {
        let mut world = world.clone();
        let mut planner = DStarLite::new(geometry, &world, start, goal, config)?;
        planner.compute();
        // The same drive with bounded replans on (forward A* on the first search's bounds).
        let mut bounded = planner.clone();
        bounded.set_bounded_replans(true);
        let mut samples = Samples::default();
        for _ in 0..DRIVE_STEPS {
            let Some(path) = planner.path() else { bail!("{case}: the drive lost its path") };
            let ahead_cells = match ahead_fraction {
                None => (BLOB_AHEAD_M / RESOLUTION) as usize,
                Some(f) => ((path.len() - ADVANCE_CELLS) as f64 * f) as usize,
            };
            if path.len() < ADVANCE_CELLS + ahead_cells + 30 {
                break;
            }
            let robot = path[ADVANCE_CELLS];
            let centre = path[ADVANCE_CELLS + ahead_cells];
            let changes =
                stamp_blob(&mut world, SIZE, centre, BLOB_SIGMA_M, BLOB_DIAMETER_M / 2.0, 1.0);

            // The two sides of the fresh-search rule, on copies of the same state.
            for (fraction, out) in
                [(0.0, &mut samples.repair_ms), (f64::INFINITY, &mut samples.fresh_in_place_ms)]
            {
                let mut copy = planner.clone();
                copy.set_fresh_fraction(fraction);
                let t = Instant::now();
                copy.move_start(robot)?;
                copy.update_costs(&changes)?;
                let side = copy.compute();
                let _ = copy.path();
                out.push(ms(t));
                if side.cost().is_none() {
                    bail!("{case}: a side of the fresh-search rule found no path");
                }
            }
            let t = Instant::now();
            bounded.move_start(robot)?;
            bounded.update_costs(&changes)?;
            let bounded_outcome = bounded.compute();
            let _ = bounded.path();
            samples.bounded_ms.push(ms(t));
            samples.bounded_expanded.push(bounded_outcome.expanded() as f64);

            let t = Instant::now();
            planner.move_start(robot)?;
            planner.update_costs(&changes)?;
            let outcome = planner.compute();
            let replanned = planner.path();
            samples.ours_ms.push(ms(t));
            let Some(replanned) =
                replanned.filter(|_| matches!(outcome, PlanOutcome::Found { .. }))
            else {
                bail!("{case}: replan found no path");
            };
            // The replan after this one, on a copy: the robot advances along the new path
            // and nothing else changes, so it does whatever work this one left queued.
            let mut next = planner.clone();
            next.move_start(replanned[ADVANCE_CELLS.min(replanned.len() - 1)])?;
            let t = Instant::now();
            let followup = next.compute();
            samples.followup_ms.push(ms(t));
            samples.followup_expanded.push(followup.expanded() as f64);
            if followup.cost().is_none() {
                bail!("{case}: the replan after the replan found no path");
            }

            let graph = CostGraph::new(geometry, &world, &config)?;
            let t = Instant::now();
            let (astar_cost, astar_expanded) = astar(&graph, index(robot), index(goal));
            samples.astar_ms.push(ms(t));

            let t = Instant::now();
            let mut fresh = DStarLite::new(geometry, &world, robot, goal, config)?;
            let fresh_outcome = fresh.compute();
            let _ = fresh.path();
            samples.scratch_ms.push(ms(t));

            samples.expanded.push(outcome.expanded() as f64);
            samples.fresh_expanded.push(fresh_outcome.expanded() as f64);
            samples.astar_expanded.push(astar_expanded as f64);
            samples.changed_cells.push(changes.len() as f64);
            samples.agree(outcome.cost(), astar_cost)?;
            samples.agree(outcome.cost(), fresh_outcome.cost())?;
            samples.agree(outcome.cost(), bounded_outcome.cost())?;
        }
        if samples.ours_ms.is_empty() {
            bail!("{case}: the path was too short to place a blob");
        }
        samples.print(case, json);
    }
    recentre(json, &config)
}

/// The rolling window recentres as the robot drives: the window (800x800) over a larger
/// world follows the robot, moving by its displacement after every [`RECENTRE_ADVANCE`]
/// cells (about the map's 2 m recentre distance), and the planner follows with
/// `shift_window`, against a new planner on the shifted window and A* on it.
fn recentre(json: bool, config: &PlannerConfig) -> anyhow::Result<()> {
    let mut rng = StdRng::seed_from_u64(SEED + 1);
    // A whole number of rooms (160 cells), so the first window cuts no room off its doors.
    let margin = (RECENTRE_ADVANCE * (RECENTRE_STEPS + 1)).div_ceil(160) * 160;
    let big = SIZE + 2 * margin;
    let mut world = build_world_of(&mut rng, big);
    let (start, goal) = ((60, 60), (SIZE - 21, SIZE - 21));
    clear_square(&mut world, big, (start.0 + margin, start.1 + margin), 3);
    clear_square(&mut world, big, (goal.0 + margin, goal.1 + margin), 3);
    let window = |(ox, oy): (usize, usize)| {
        let mut out = Vec::with_capacity(SIZE * SIZE);
        for y in 0..SIZE {
            let row = (y + oy) * big + ox;
            out.extend_from_slice(&world[row..row + SIZE]);
        }
        out
    };
    let geometry = |(ox, oy): (usize, usize)| {
        GridGeometry::new(SIZE, SIZE, RESOLUTION, ox as f64 * RESOLUTION, oy as f64 * RESOLUTION)
    };
    let index = |(x, y): (usize, usize)| y * SIZE + x;
    let mut offset = (margin, margin);
    let mut planner = DStarLite::new(geometry(offset), &window(offset), start, goal, *config)?;
    planner.compute();
    let mut samples = Samples::default();
    for _ in 0..RECENTRE_STEPS {
        // A later window may cut a room off its doors; the drive ends there.
        let Some(path) = planner.path() else { break };
        let Some(&(rx, ry)) = path.get(RECENTRE_ADVANCE) else { break };
        // The window moves so the robot is back where it started in the window.
        let (dx, dy) = (rx as i64 - start.0 as i64, ry as i64 - start.1 as i64);
        offset = ((offset.0 as i64 + dx) as usize, (offset.1 as i64 + dy) as usize);
        let (gx, gy) = planner.goal();
        let (gx, gy) = (gx as i64 - dx, gy as i64 - dy);
        if gx < 0 || gy < 0 || gx >= SIZE as i64 || gy >= SIZE as i64 {
            break;
        }
        let (robot, goal) = (start, (gx as usize, gy as usize));
        let costs = window(offset);

        let t = Instant::now();
        let changed = planner.shift_window((dx, dy), &costs)?;
        planner.move_start(robot)?;
        let outcome = planner.compute();
        let carried = planner.path();
        samples.ours_ms.push(ms(t));
        if carried.is_none() {
            bail!("recentre: the carried planner found no path");
        }

        let graph = CostGraph::new(geometry(offset), &costs, config)?;
        let t = Instant::now();
        let (astar_cost, astar_expanded) = astar(&graph, index(robot), index(goal));
        samples.astar_ms.push(ms(t));

        let t = Instant::now();
        let mut fresh = DStarLite::new(geometry(offset), &costs, robot, goal, *config)?;
        let fresh_outcome = fresh.compute();
        let _ = fresh.path();
        samples.scratch_ms.push(ms(t));

        samples.expanded.push(outcome.expanded() as f64);
        samples.astar_expanded.push(astar_expanded as f64);
        samples.changed_cells.push(changed as f64);
        samples.agree(outcome.cost(), astar_cost)?;
        samples.agree(outcome.cost(), fresh_outcome.cost())?;
    }
    if samples.ours_ms.is_empty() {
        bail!("recentre: no window shift was measured");
    }
    samples.print("recentre", json);
    Ok(())
}
