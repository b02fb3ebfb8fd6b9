//! The global layer the edge core drives: it keeps the coarse grid fed from the window,
//! searches the coarse route to a goal outside the window, and picks the window's
//! subgoal on it, held steady between replans so D* Lite keeps its incremental state.

use tracing::debug;

use super::coarse::CoarseGrid;
use super::config::GlobalRouteConfig;
use super::prior_seed::PriorCost;
use super::route::search_route;
use crate::map::{DirtyCells, GridGeometry, InflationConfig, PriorMap};
use crate::plan::{CostGraph, PlanError, PlannerConfig, nearest_cell_below, nearest_passable_cell};

/// How far (coarse cells) the route's start and goal are moved to a passable coarse cell.
const COARSE_SNAP_CELLS: usize = 10;

/// The target the window's D* Lite plans to instead of a goal outside the window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Subgoal {
    /// Window cell.
    pub cell: (usize, usize),
    /// World coordinates of that cell's centre.
    pub world: (f64, f64),
}

/// The last coarse route: world points (coarse cell centres, robot first).
#[derive(Debug, Clone, PartialEq)]
pub struct CoarseRoute {
    pub points: Vec<(f64, f64)>,
    /// Coarse cells of the points.
    pub cells: Vec<usize>,
    /// Summed edge cost on the coarse graph.
    pub cost: f64,
    /// Polyline length in metres.
    pub length_m: f64,
    /// The goal it leads to and when it was searched.
    goal: (f64, f64),
    searched_at: f64,
}

/// The coarse global layer of one robot.
#[derive(Debug, Clone)]
pub struct GlobalRoute {
    config: GlobalRouteConfig,
    /// The window planner's settings, whose costs and rules the coarse graph shares.
    planner: PlannerConfig,
    grid: Option<CoarseGrid>,
    route: Option<CoarseRoute>,
    held: Option<(f64, f64)>,
    searches: u64,
    /// Whether the prior map has been pooled into the grid.
    prior_seeded: bool,
}

impl GlobalRoute {
    /// A layer with `planner.global` as its settings; fails on a bad configuration.
    pub fn new(planner: PlannerConfig) -> Result<Self, PlanError> {
        planner.validate()?;
        Ok(Self {
            config: planner.global,
            planner,
            grid: None,
            route: None,
            held: None,
            searches: 0,
            prior_seeded: false,
        })
    }

    pub fn config(&self) -> &GlobalRouteConfig {
        &self.config
    }

    /// The coarse grid, once a window has been absorbed.
    pub fn grid(&self) -> Option<&CoarseGrid> {
        self.grid.as_ref()
    }

    /// The last coarse route.
    pub fn route(&self) -> Option<&CoarseRoute> {
        self.route.as_ref()
    }

    /// The subgoal the window plans to, while one is held.
    pub fn subgoal(&self) -> Option<(f64, f64)> {
        self.held
    }

    /// How many route searches ran.
    pub fn searches(&self) -> u64 {
        self.searches
    }

    /// Forgets the route and the subgoal (a new goal or none); the grid stays.
    pub fn reset_route(&mut self) {
        self.route = None;
        self.held = None;
    }

    /// Feeds the window's planning costs into the coarse grid, creating the grid centred
    /// on the first window it sees.
    pub fn absorb(
        &mut self,
        window: &GridGeometry,
        planning: &[f32],
        known: impl Fn(usize) -> bool,
    ) {
        self.grid_for(window).absorb(window, planning, known);
    }

    /// [`absorb`](Self::absorb) restricted to the coarse cells holding a cell the map
    /// changed (see [`CoarseGrid::absorb_changed`]); a new grid takes the whole window.
    pub fn absorb_changed(
        &mut self,
        window: &GridGeometry,
        planning: &[f32],
        known: impl Fn(usize) -> bool,
        changed: &DirtyCells,
    ) {
        if self.grid.is_none() {
            self.absorb(window, planning, known);
        } else {
            self.grid_for(window).absorb_changed(window, planning, known, &changed.rects);
        }
    }

    /// Pools a prior map (a building's floor plan) into the coarse grid's unknown cells,
    /// once, with its obstacles inflated by `inflation` as the window inflates them
    /// (creating the grid centred on `window` if none exists yet). Cells the window has
    /// already shown keep their value. Off with `seed_from_prior = false`.
    pub fn seed_prior(
        &mut self,
        window: &GridGeometry,
        prior: &PriorMap,
        inflation: &InflationConfig,
    ) {
        if self.prior_seeded || !self.config.seed_from_prior {
            return;
        }
        self.prior_seeded = true;
        let grid = self.grid_for(window);
        let Some(seed) = PriorCost::of(prior, grid.geometry(), inflation) else {
            debug!("the prior map does not overlap the coarse grid");
            return;
        };
        grid.seed(&seed.geometry, &seed.cost, |i| seed.known[i]);
        debug!(cells = seed.geometry.len(), "coarse grid seeded from the prior map");
    }

    /// Whether a prior map has been pooled into the grid.
    pub fn prior_seeded(&self) -> bool {
        self.prior_seeded
    }

    /// The coarse grid, created centred on `window` when none exists yet.
    fn grid_for(&mut self, window: &GridGeometry) -> &mut CoarseGrid {
        self.grid.get_or_insert_with(|| {
            let cx = window.origin_x + window.width as f64 * window.resolution / 2.0;
            let cy = window.origin_y + window.height as f64 * window.resolution / 2.0;
            CoarseGrid::new(self.config.cells_per_side(), self.config.resolution_m, cx, cy)
        })
    }

    /// Whether a goal at `goal` is planned through the layer: it is on and the goal lies
    /// outside `window` by at least `engage_beyond_m`.
    pub fn engages(&self, window: &GridGeometry, goal: (f64, f64)) -> bool {
        if !self.config.enabled || window.world_to_cell(goal.0, goal.1).is_some() {
            return false;
        }
        let outside = distance_outside(window, goal);
        outside.is_finite() && outside >= self.config.engage_beyond_m
    }

    /// The window cell D* Lite should plan to for `goal` from `robot` at time `now`, on
    /// `window`'s `planning` costs; `None` when the coarse grid has no route (the caller
    /// then clamps the goal to the window as without the layer).
    pub fn plan_subgoal(
        &mut self,
        window: &GridGeometry,
        planning: &[f32],
        robot: (f64, f64),
        goal: (f64, f64),
        now: f64,
    ) -> Option<Subgoal> {
        if planning.len() != window.len() {
            return None;
        }
        if self.route_due(robot, goal, now) {
            self.route = self.search(robot, goal, now);
            self.searches += 1;
        }
        let route = self.route.as_ref()?;
        let from = nearest_point(&route.points, robot)?;
        let margin = self.config.margin_m;
        let inner = |p: (f64, f64)| distance_inside(window, p) >= margin;
        // The last route point before the route first leaves the window (with margin).
        let mut last_inside = None;
        for (k, &p) in route.points.iter().enumerate().skip(from) {
            if !inner(p) {
                break;
            }
            last_inside = Some(k);
        }
        let last_inside = last_inside?;
        let max_cost = self.config.subgoal_max_cost;
        let snap_cells = (margin / window.resolution).floor().max(1.0) as usize;
        let candidate = (from..=last_inside).rev().find_map(|k| {
            let (px, py) = route.points[k];
            let cell = window.world_to_cell(px, py)?;
            nearest_cell_below(window, planning, cell, max_cost, snap_cells)
        })?;
        let candidate_world = window.cell_center(candidate.0, candidate.1);
        let rest = &route.points[from..];
        let keep = self.held.and_then(|held| {
            let cell = window.world_to_cell(held.0, held.1)?;
            let ok = distance_inside(window, held) >= margin / 2.0
                && planning[window.index(cell.0, cell.1)] < max_cost
                && distance_to_polyline(rest, held) <= self.config.route_deviation_m
                && dist(held, candidate_world) < self.config.hold_distance_m;
            ok.then_some(Subgoal { cell, world: window.cell_center(cell.0, cell.1) })
        });
        let chosen = keep.unwrap_or(Subgoal { cell: candidate, world: candidate_world });
        if keep.is_none() {
            debug!(x = chosen.world.0, y = chosen.world.1, "new subgoal on the coarse route");
        }
        self.held = Some(chosen.world);
        Some(chosen)
    }

    /// Whether the route must be searched now: none yet, another goal, its interval passed,
    /// a cell on it became impassable, or the robot strayed from it.
    fn route_due(&self, robot: (f64, f64), goal: (f64, f64), now: f64) -> bool {
        let Some(route) = &self.route else { return true };
        if route.goal != goal || now - route.searched_at >= self.config.replan_interval_s {
            return true;
        }
        if distance_to_polyline(&route.points, robot) > self.config.route_deviation_m {
            return true;
        }
        let lethal = self.planner.lethal_cost;
        let Some(grid) = &self.grid else { return true };
        route.cells.iter().any(|&c| grid.costs().get(c).is_some_and(|&v| v >= lethal))
    }

    fn search(&self, robot: (f64, f64), goal: (f64, f64), now: f64) -> Option<CoarseRoute> {
        let grid = self.grid.as_ref()?;
        let geometry = *grid.geometry();
        let config = PlannerConfig {
            unknown_cost: Some(self.config.unknown_cost),
            max_expansions: None,
            ..self.planner
        };
        let graph = match CostGraph::new(geometry, grid.costs(), &config) {
            Ok(g) => g,
            Err(e) => {
                debug!(error = %e, "coarse graph rejected");
                return None;
            }
        };
        let snap = |p: (f64, f64)| {
            let cell = clamp_cell(&geometry, p)?;
            nearest_passable_cell(&geometry, cell, COARSE_SNAP_CELLS, |i| graph.is_passable(i))
                .map(|(x, y)| geometry.index(x, y))
        };
        // A robot outside the coarse grid has no route; a goal outside it is clamped to it.
        geometry.world_to_cell(robot.0, robot.1)?;
        let (start, end) = (snap(robot)?, snap(goal)?);
        let found = search_route(&graph, start, end)?;
        let points: Vec<(f64, f64)> = found
            .cells
            .iter()
            .map(|&c| {
                let (x, y) = graph.cell_of(c);
                geometry.cell_center(x, y)
            })
            .collect();
        let length_m = points.windows(2).map(|w| dist(w[0], w[1])).sum();
        Some(CoarseRoute {
            points,
            cells: found.cells,
            cost: found.cost,
            length_m,
            goal,
            searched_at: now,
        })
    }
}

fn dist(a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.0 - b.0).hypot(a.1 - b.1)
}

/// The grid cell of a world point, clamped to the grid; `None` for a non-finite point.
fn clamp_cell(g: &GridGeometry, p: (f64, f64)) -> Option<(usize, usize)> {
    let (fx, fy) = g.world_to_cell_f(p.0, p.1);
    if !(fx.is_finite() && fy.is_finite()) {
        return None;
    }
    Some((
        (fx.floor().max(0.0) as usize).min(g.width - 1),
        (fy.floor().max(0.0) as usize).min(g.height - 1),
    ))
}

/// How far inside the window's square a point lies (negative outside).
fn distance_inside(g: &GridGeometry, p: (f64, f64)) -> f64 {
    let x1 = g.origin_x + g.width as f64 * g.resolution;
    let y1 = g.origin_y + g.height as f64 * g.resolution;
    (p.0 - g.origin_x).min(x1 - p.0).min(p.1 - g.origin_y).min(y1 - p.1)
}

/// Euclidean distance from a point outside the window's square to it (0 inside).
fn distance_outside(g: &GridGeometry, p: (f64, f64)) -> f64 {
    let (x0, y0) = (g.origin_x, g.origin_y);
    let x1 = g.origin_x + g.width as f64 * g.resolution;
    let y1 = g.origin_y + g.height as f64 * g.resolution;
    let dx = (x0 - p.0).max(p.0 - x1).max(0.0);
    let dy = (y0 - p.1).max(p.1 - y1).max(0.0);
    dx.hypot(dy)
}

/// Index of the polyline vertex nearest to `p` (the first of equals).
fn nearest_point(points: &[(f64, f64)], p: (f64, f64)) -> Option<usize> {
    points.iter().enumerate().min_by(|a, b| dist(*a.1, p).total_cmp(&dist(*b.1, p))).map(|(k, _)| k)
}

/// Distance from `p` to the polyline through `points` (infinite when it is empty).
fn distance_to_polyline(points: &[(f64, f64)], p: (f64, f64)) -> f64 {
    if points.len() == 1 {
        return dist(points[0], p);
    }
    points
        .windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let (vx, vy) = (b.0 - a.0, b.1 - a.1);
            let len2 = vx * vx + vy * vy;
            let t = if len2 > 0.0 {
                (((p.0 - a.0) * vx + (p.1 - a.1) * vy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            dist((a.0 + t * vx, a.1 + t * vy), p)
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_to_the_window_square() {
        let g = GridGeometry::new(10, 10, 1.0, 0.0, 0.0);
        assert_eq!(distance_inside(&g, (5.0, 2.0)), 2.0);
        assert_eq!(distance_inside(&g, (-1.0, 5.0)), -1.0);
        assert_eq!(distance_outside(&g, (13.0, 14.0)), 5.0);
        assert_eq!(distance_outside(&g, (5.0, 5.0)), 0.0);
    }

    #[test]
    fn polyline_distance_projects_onto_segments() {
        let line = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0)];
        assert!((distance_to_polyline(&line, (2.0, 1.0)) - 1.0).abs() < 1e-12);
        assert!((distance_to_polyline(&line, (6.0, 2.0)) - 2.0).abs() < 1e-12);
        assert!((distance_to_polyline(&line, (-3.0, -4.0)) - 5.0).abs() < 1e-12);
        assert_eq!(distance_to_polyline(&[], (0.0, 0.0)), f64::INFINITY);
    }
}
