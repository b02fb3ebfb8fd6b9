//! `lac-bench plan`: D* Lite on an 800x800 cost grid (rooms, walls, hazard blobs) - the
//! initial plan, and replans after a new 1 m hazard blob appears on the path ahead of the
//! moving robot - each against A* from scratch (`pathfinding`) on the same graph.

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

/// Rooms 8 m apart with 0.2 m walls and 1.2 m doors, and random hazard blobs.
fn build_world(rng: &mut StdRng) -> Vec<f32> {
    let mut costs = vec![0.0f32; SIZE * SIZE];
    let (spacing, thick, door) = (160usize, 4usize, 24usize);
    for i in (0..=SIZE).step_by(spacing) {
        let line = i.min(SIZE - thick);
        for seg in (0..SIZE).step_by(spacing) {
            let gap = seg + thick + rng.random_range(0..spacing - 2 * thick - door);
            let outer = i == 0 || i == SIZE;
            for along in seg..(seg + spacing).min(SIZE) {
                if !outer && (gap..gap + door).contains(&along) {
                    continue;
                }
                for t in line..line + thick {
                    costs[t * SIZE + along] = 1.0; // horizontal wall
                    costs[along * SIZE + t] = 1.0; // vertical wall
                }
            }
        }
    }
    for _ in 0..120 {
        let cx = rng.random_range(0..SIZE);
        let cy = rng.random_range(0..SIZE);
        let sigma = rng.random_range(0.15..0.6);
        let peak = rng.random_range(0.2f32..0.9);
        stamp_blob(&mut costs, (cx, cy), sigma, 3.0 * sigma, peak);
    }
    costs
}

/// Raises costs to `peak x exp(-d^2 / 2 sigma^2)` within `radius_m`; returns the changes.
fn stamp_blob(
    costs: &mut [f32],
    (cx, cy): (usize, usize),
    sigma: f64,
    radius_m: f64,
    peak: f32,
) -> Vec<(usize, f32)> {
    let r = (radius_m / RESOLUTION).ceil() as usize;
    let mut changes = Vec::new();
    for y in cy.saturating_sub(r)..(cy + r + 1).min(SIZE) {
        for x in cx.saturating_sub(r)..(cx + r + 1).min(SIZE) {
            let d = (x.abs_diff(cx).pow(2) + y.abs_diff(cy).pow(2)) as f64;
            let d = d.sqrt() * RESOLUTION;
            if d > radius_m {
                continue;
            }
            let value = (f64::from(peak) * (-d * d / (2.0 * sigma * sigma)).exp()) as f32;
            let cell = &mut costs[y * SIZE + x];
            if value > *cell {
                *cell = value;
                changes.push((y * SIZE + x, value));
            }
        }
    }
    changes
}

fn clear_square(costs: &mut [f32], (cx, cy): (usize, usize), r: usize) {
    for y in cy - r..=cy + r {
        for x in cx - r..=cx + r {
            costs[y * SIZE + x] = 0.0;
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
    expanded: Vec<f64>,
    astar_expanded: Vec<f64>,
    changed_cells: Vec<f64>,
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
        let mut out = serde_json::json!({
            "case": case,
            "grid": format!("{SIZE}x{SIZE}"),
            "resolution_m": RESOLUTION,
            "runs": self.ours_ms.len(),
            "ours_ms": round(ours),
            "astar_ms": round(astar),
            "speedup": round(astar / ours),
            "expanded": median(&mut self.expanded),
            "astar_expanded": median(&mut self.astar_expanded),
            "max_cost_rel_err": self.max_rel_err,
            "costs_agree": self.max_rel_err <= 1e-9,
        });
        if !self.scratch_ms.is_empty() {
            out["ours_from_scratch_ms"] = round(median(&mut self.scratch_ms)).into();
            out["changed_cells"] = median(&mut self.changed_cells).into();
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
    let mut world = build_world(&mut rng);
    let (start, goal) = ((20, 20), (SIZE - 21, SIZE - 21));
    clear_square(&mut world, start, 3);
    clear_square(&mut world, goal, 3);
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

    for (case, ahead_fraction) in [("replan_near", None), ("replan_mid", Some(0.5))] {
        let mut world = world.clone();
        let mut planner = DStarLite::new(geometry, &world, start, goal, config)?;
        planner.compute();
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
            let changes = stamp_blob(&mut world, centre, BLOB_SIGMA_M, BLOB_DIAMETER_M / 2.0, 1.0);

            let t = Instant::now();
            planner.move_start(robot)?;
            planner.update_costs(&changes)?;
            let outcome = planner.compute();
            let replanned = planner.path();
            samples.ours_ms.push(ms(t));
            if !matches!(outcome, PlanOutcome::Found { .. }) || replanned.is_none() {
                bail!("{case}: replan found no path");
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
            samples.astar_expanded.push(astar_expanded as f64);
            samples.changed_cells.push(changes.len() as f64);
            samples.agree(outcome.cost(), astar_cost)?;
            samples.agree(outcome.cost(), fresh_outcome.cost())?;
        }
        if samples.ours_ms.is_empty() {
            bail!("{case}: the path was too short to place a blob");
        }
        samples.print(case, json);
    }
    Ok(())
}
