//! D* Lite against an independent Dijkstra written here from the graph's definition, on
//! random grids under random cost changes, start moves and window shifts (with the repair,
//! the fresh-search rule, the bounded replans after rises and the restart after the goal
//! leaves the window), plus fixed cases with costs worked out by hand.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use lac_edge::map::{CellRect, GridGeometry};
use lac_edge::plan::{
    CornerRule, DStarLite, PlanError, PlanOutcome, PlannerConfig, nearest_free_cell, path_cost,
};
use proptest::prelude::*;

const SQRT2: f64 = std::f64::consts::SQRT_2;

/// The graph definition, restated: 8-connected; a cell is impassable when its cost is at or
/// above `lethal` (unknown NaN cells use `unknown` or are impassable); a step costs its
/// length x (1 + w x max(cost of both cells)); a diagonal is refused when both (NoSqueeze)
/// or either (NoCornerCut) of the two cells it passes between are impassable.
#[derive(Clone, Debug)]
struct Reference {
    width: usize,
    height: usize,
    resolution: f64,
    weight: f64,
    lethal: f32,
    unknown: Option<f32>,
    no_corner_cut: bool,
    costs: Vec<f32>,
}

impl Reference {
    fn new(
        width: usize,
        height: usize,
        resolution: f64,
        costs: &[f32],
        cfg: &PlannerConfig,
    ) -> Self {
        Self {
            width,
            height,
            resolution,
            weight: cfg.cost_weight,
            lethal: cfg.lethal_cost,
            unknown: cfg.unknown_cost,
            no_corner_cut: cfg.corner_rule == CornerRule::NoCornerCut,
            costs: costs.to_vec(),
        }
    }

    fn cost_at(&self, x: i64, y: i64) -> Option<f64> {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 {
            return None;
        }
        let raw = self.costs[y as usize * self.width + x as usize];
        let c = if raw.is_nan() { self.unknown? } else { raw };
        if c >= self.lethal { None } else { Some(c as f64) }
    }

    fn step(&self, (x, y): (usize, usize), (nx, ny): (usize, usize)) -> Option<f64> {
        let (dx, dy) = (nx as i64 - x as i64, ny as i64 - y as i64);
        if dx.abs() > 1 || dy.abs() > 1 || (dx == 0 && dy == 0) {
            return None;
        }
        let a = self.cost_at(x as i64, y as i64)?;
        let b = self.cost_at(nx as i64, ny as i64)?;
        let mut length = self.resolution;
        if dx != 0 && dy != 0 {
            let side1 = self.cost_at(nx as i64, y as i64).is_none();
            let side2 = self.cost_at(x as i64, ny as i64).is_none();
            let refused = if self.no_corner_cut { side1 || side2 } else { side1 && side2 };
            if refused {
                return None;
            }
            length *= SQRT2;
        }
        Some(length * (1.0 + self.weight * a.max(b)))
    }

    fn dijkstra(&self, start: (usize, usize), goal: (usize, usize)) -> Option<f64> {
        #[derive(PartialEq)]
        struct Item(f64, usize);
        impl Eq for Item {}
        impl PartialOrd for Item {
            fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
                Some(self.cmp(o))
            }
        }
        impl Ord for Item {
            fn cmp(&self, o: &Self) -> Ordering {
                o.0.partial_cmp(&self.0).unwrap_or(Ordering::Equal)
            }
        }
        let n = self.width * self.height;
        let mut dist = vec![f64::INFINITY; n];
        let s = start.1 * self.width + start.0;
        dist[s] = 0.0;
        let mut heap = BinaryHeap::from([Item(0.0, s)]);
        while let Some(Item(d, u)) = heap.pop() {
            if d > dist[u] {
                continue;
            }
            let (x, y) = (u % self.width, u / self.width);
            if (x, y) == goal {
                return Some(d);
            }
            for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                    if nx < 0 || ny < 0 || nx >= self.width as i64 || ny >= self.height as i64 {
                        continue;
                    }
                    let v = (nx as usize, ny as usize);
                    if let Some(c) = self.step((x, y), v) {
                        let vi = v.1 * self.width + v.0;
                        if d + c < dist[vi] {
                            dist[vi] = d + c;
                            heap.push(Item(d + c, vi));
                        }
                    }
                }
            }
        }
        (start == goal).then_some(0.0)
    }

    /// Summed cost of a path; panics with a reason when the path is not valid.
    fn check_path(
        &self,
        path: &[(usize, usize)],
        start: (usize, usize),
        goal: (usize, usize),
    ) -> f64 {
        assert_eq!(path.first(), Some(&start), "path must begin at the start");
        assert_eq!(path.last(), Some(&goal), "path must end at the goal");
        let mut total = 0.0;
        for w in path.windows(2) {
            let c = self.step(w[0], w[1]);
            assert!(c.is_some(), "invalid step {:?} -> {:?}", w[0], w[1]);
            total += c.unwrap_or(f64::NAN);
        }
        total
    }
}

fn assert_close(ours: f64, expected: f64, what: &str) {
    let tolerance = 1e-9 * expected.abs().max(f64::MIN_POSITIVE);
    assert!((ours - expected).abs() <= tolerance, "{what}: {ours} vs expected {expected}");
}

/// Runs `compute` to completion (resuming after budget stops) and checks it against Dijkstra.
fn check_against_reference(
    planner: &mut DStarLite,
    reference: &Reference,
) -> Option<Vec<(usize, usize)>> {
    let mut outcome = planner.compute();
    let mut rounds = 0;
    while let PlanOutcome::Incomplete { .. } = outcome {
        rounds += 1;
        assert!(rounds < 100_000, "compute never finished");
        assert!(planner.path().is_none(), "no path may be offered while incomplete");
        outcome = planner.compute();
    }
    let (start, goal) = (planner.start(), planner.goal());
    let expected = reference.dijkstra(start, goal);
    match (outcome, expected) {
        (PlanOutcome::Found { cost, .. }, Some(e)) => {
            assert_close(cost, e, "path cost");
            let path = planner.path().expect("a found plan has a path");
            let summed = reference.check_path(&path, start, goal);
            assert_close(summed, cost, "summed edge cost of the path");
            Some(path)
        }
        (PlanOutcome::NoPath { .. }, None) => {
            assert!(planner.path().is_none());
            None
        }
        (o, e) => panic!("planner {o:?} but Dijkstra {e:?} from {start:?} to {goal:?}"),
    }
}

/// Maps two uniform numbers to a cell value: obstacle with probability `density`, a few
/// unknown cells, otherwise free or a random cost.
fn cell_value(u: f32, c: f32, density: f32) -> f32 {
    if u < density {
        1.0
    } else if u > 0.97 {
        f32::NAN
    } else if c < 0.4 {
        0.0
    } else {
        ((c - 0.4) / 0.6).min(1.0)
    }
}

#[derive(Debug, Clone)]
enum Op {
    /// Random cells get random values (blocking, unblocking, cost changes).
    Cells(Vec<(f64, f32, f32)>),
    /// Blocks the cell at this fraction of the current path.
    BlockOnPath(f64),
    /// Raises the cost of a square around the cell at this fraction of the path.
    HazardOnPath(f64, usize, f32),
    /// Clears all cells in a square around a random cell.
    Clear(f64, usize),
    /// Moves the start this many cells along the current path.
    MoveAlongPath(usize),
    /// Moves the start to a random cell.
    Jump(f64),
    /// Shifts the window by `(dx, dy)` cells as fractions of its size in (-1, 1); entering
    /// cells take values drawn from the seed.
    Shift(f64, f64, u64),
}

fn op_strategy() -> impl Strategy<Value = (Op, bool)> {
    let unit = 0.0f64..1.0;
    let op = prop_oneof![
        3 => prop::collection::vec((0.0f64..1.0, 0.0f32..1.0, 0.0f32..1.0), 1..12).prop_map(Op::Cells),
        3 => unit.clone().prop_map(Op::BlockOnPath),
        2 => (unit.clone(), 0usize..4, 0.0f32..1.0).prop_map(|(f, r, v)| Op::HazardOnPath(f, r, v)),
        1 => (unit.clone(), 0usize..5).prop_map(|(f, r)| Op::Clear(f, r)),
        3 => (1usize..6).prop_map(Op::MoveAlongPath),
        1 => unit.prop_map(Op::Jump),
        2 => (-0.6f64..0.6, -0.6f64..0.6, any::<u64>()).prop_map(|(x, y, seed)| Op::Shift(x, y, seed)),
    ];
    (op, prop::bool::weighted(0.7))
}

#[derive(Debug, Clone)]
struct Scenario {
    width: usize,
    height: usize,
    cells: Vec<f32>,
    start: f64,
    goal: f64,
    config: PlannerConfig,
    /// The planner's fresh-search fraction: 0 always repairs, infinity always restarts.
    fresh: f64,
    /// Whether replans after cost rises may use the bounded forward search.
    bounded: bool,
    ops: Vec<(Op, bool)>,
}

fn scenario_strategy() -> impl Strategy<Value = Scenario> {
    let config = (
        prop::sample::select(vec![0.0, 1.0, 10.0, 37.5]),
        prop::sample::select(vec![1.0f32, 0.8]),
        prop::option::weighted(0.3, 0.0f32..0.9),
        prop::bool::ANY,
        prop::option::weighted(0.2, 1usize..40),
    )
        .prop_map(|(w, lethal, unknown, strict, budget)| PlannerConfig {
            cost_weight: w,
            lethal_cost: lethal,
            unknown_cost: unknown,
            corner_rule: if strict { CornerRule::NoCornerCut } else { CornerRule::NoSqueeze },
            max_expansions: budget,
            ..PlannerConfig::default()
        });
    (1usize..=60, 1usize..=60, 0.0f32..0.3)
        .prop_flat_map(move |(w, h, density)| {
            let cells = prop::collection::vec((0.0f32..1.0, 0.0f32..1.0), w * h)
                .prop_map(move |v| v.into_iter().map(|(u, c)| cell_value(u, c, density)).collect());
            (
                Just(w),
                Just(h),
                cells,
                0.0f64..1.0,
                0.0f64..1.0,
                config.clone(),
                prop::sample::select(vec![0.0, 0.5, f64::INFINITY]),
                prop::bool::weighted(0.7),
                prop::collection::vec(op_strategy(), 1..14),
            )
        })
        .prop_map(|(width, height, cells, start, goal, config, fresh, bounded, ops)| Scenario {
            width,
            height,
            cells,
            start,
            goal,
            config,
            fresh,
            bounded,
            ops,
        })
}

fn pick(fraction: f64, len: usize) -> usize {
    ((fraction * len as f64) as usize).min(len - 1)
}

fn run_scenario(s: &Scenario) {
    let (w, h) = (s.width, s.height);
    let n = w * h;
    let geometry = GridGeometry::new(w, h, 0.05, -1.0, 2.0);
    let cell = |f: f64| {
        let i = pick(f, n);
        (i % w, i / w)
    };
    let (start, goal) = (cell(s.start), cell(s.goal));
    // Window shifts the planner followed since it was built (for its geometry's origin).
    let mut shift_total = (0i64, 0i64);
    let mut reference = Reference::new(w, h, 0.05, &s.cells, &s.config);
    let new_planner = |cells: &[f32], start, goal| {
        let mut p = DStarLite::new(geometry, cells, start, goal, s.config).expect("valid input");
        p.set_fresh_fraction(s.fresh);
        p.set_bounded_replans(s.bounded);
        p
    };
    let mut planner = new_planner(&s.cells, start, goal);
    let mut path = check_against_reference(&mut planner, &reference);
    for (op, check) in &s.ops {
        let mut changes: Vec<(usize, f32)> = Vec::new();
        let current = path.clone().unwrap_or_else(|| vec![planner.start()]);
        let square =
            |(cx, cy): (usize, usize), r: usize, value: f32, out: &mut Vec<(usize, f32)>| {
                for y in cy.saturating_sub(r)..(cy + r + 1).min(h) {
                    for x in cx.saturating_sub(r)..(cx + r + 1).min(w) {
                        out.push((y * w + x, value));
                    }
                }
            };
        match op {
            Op::Cells(list) => {
                for &(f, u, c) in list {
                    changes.push((pick(f, n), cell_value(u, c, 0.2)));
                }
            }
            Op::BlockOnPath(f) => {
                let (x, y) = current[pick(*f, current.len())];
                changes.push((y * w + x, 1.0));
            }
            Op::HazardOnPath(f, r, v) => {
                square(current[pick(*f, current.len())], *r, *v, &mut changes)
            }
            Op::Clear(f, r) => square(cell(*f), *r, 0.0, &mut changes),
            Op::MoveAlongPath(k) => {
                let next = current[(*k).min(current.len() - 1)];
                planner.move_start(next).expect("in grid");
            }
            Op::Jump(f) => planner.move_start(cell(*f)).expect("in grid"),
            Op::Shift(fx, fy, seed) => {
                let (dx, dy) = ((fx * w as f64) as i64, (fy * h as f64) as i64);
                let shifted = shifted_grid(&reference.costs, w, h, (dx, dy), *seed);
                let inside = |(x, y): (usize, usize)| {
                    let (nx, ny) = (x as i64 - dx, y as i64 - dy);
                    (nx >= 0 && ny >= 0 && nx < w as i64 && ny < h as i64)
                        .then_some((nx as usize, ny as usize))
                };
                let (old_start, old_goal) = (planner.start(), planner.goal());
                match (planner.shift_window((dx, dy), &shifted), inside(old_goal)) {
                    (Ok(_), Some(new_goal)) => {
                        assert_eq!(planner.goal(), new_goal, "the goal keeps its world cell");
                        let clamp = |v: usize, d: i64, n: usize| {
                            (v as i64 - d).clamp(0, n as i64 - 1) as usize
                        };
                        let expected_start = (clamp(old_start.0, dx, w), clamp(old_start.1, dy, h));
                        assert_eq!(planner.start(), expected_start, "start moves or is clamped");
                        let origin = planner.geometry().cell_center(0, 0);
                        let expected = geometry.cell_center(0, 0);
                        let (ex, ey) = (
                            expected.0 + (dx as f64 + shift_total.0 as f64) * 0.05,
                            expected.1 + (dy as f64 + shift_total.1 as f64) * 0.05,
                        );
                        assert!((origin.0 - ex).abs() < 1e-9 && (origin.1 - ey).abs() < 1e-9);
                        shift_total = (shift_total.0 + dx, shift_total.1 + dy);
                    }
                    (Err(PlanError::GoalLeftWindow { .. }), None) => {
                        // The fallback: a new planner on the shifted grid, goal clamped in.
                        assert_eq!(planner.goal(), old_goal, "a refused shift changes nothing");
                        let clamp = |v: usize, d: i64, n: usize| {
                            (v as i64 - d).clamp(0, n as i64 - 1) as usize
                        };
                        let start = (clamp(old_start.0, dx, w), clamp(old_start.1, dy, h));
                        let goal = (clamp(old_goal.0, dx, w), clamp(old_goal.1, dy, h));
                        planner = new_planner(&shifted, start, goal);
                        shift_total = (0, 0);
                    }
                    (result, goal) => {
                        panic!("shift by ({dx}, {dy}): {result:?} with the goal now at {goal:?}")
                    }
                }
                reference.costs = shifted;
            }
        }
        if !changes.is_empty() {
            planner.update_costs(&changes).expect("valid changes");
            for &(i, v) in &changes {
                reference.costs[i] = v;
            }
        }
        if *check {
            path = check_against_reference(&mut planner, &reference);
        } else if s.config.max_expansions.is_some() {
            // One budgeted step, which the next changes interrupt: the search they resume
            // must still end exact.
            planner.compute();
        }
    }
    check_against_reference(&mut planner, &reference);
}

/// The grid after a shift of `(dx, dy)`: new `(x, y)` holds old `(x + dx, y + dy)`, and cells
/// from outside get values from a small generator seeded with `seed`.
fn shifted_grid(costs: &[f32], w: usize, h: usize, (dx, dy): (i64, i64), seed: u64) -> Vec<f32> {
    let mut state = seed | 1;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    let mut out = Vec::with_capacity(w * h);
    for y in 0..h as i64 {
        for x in 0..w as i64 {
            let (ox, oy) = (x + dx, y + dy);
            if ox >= 0 && oy >= 0 && ox < w as i64 && oy < h as i64 {
                out.push(costs[(oy * w as i64 + ox) as usize]);
            } else {
                let (u, c) = (next(), next());
                out.push(cell_value(u, c, 0.2));
            }
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn matches_dijkstra_under_changes_and_moves(s in scenario_strategy()) {
        run_scenario(&s);
    }

    #[test]
    fn goal_changes_match_dijkstra(
        (w, h, cells) in (2usize..=40, 2usize..=40).prop_flat_map(|(w, h)| {
            let cells = prop::collection::vec((0.0f32..1.0, 0.0f32..1.0), w * h)
                .prop_map(|v| v.into_iter().map(|(u, c)| cell_value(u, c, 0.25)).collect::<Vec<_>>());
            (Just(w), Just(h), cells)
        }),
        goals in prop::collection::vec(0.0f64..1.0, 1..5),
    ) {
        let config = PlannerConfig::default();
        let geometry = GridGeometry::new(w, h, 0.1, 0.0, 0.0);
        let reference = Reference::new(w, h, 0.1, &cells, &config);
        let mut planner = DStarLite::new(geometry, &cells, (0, 0), (w - 1, h - 1), config).unwrap();
        check_against_reference(&mut planner, &reference);
        for f in goals {
            let i = pick(f, w * h);
            planner.set_goal((i % w, i / w)).unwrap();
            check_against_reference(&mut planner, &reference);
        }
    }
}

fn open(w: usize, h: usize) -> (GridGeometry, Vec<f32>) {
    (GridGeometry::new(w, h, 0.1, 0.0, 0.0), vec![0.0; w * h])
}

#[test]
fn straight_and_diagonal_costs_on_a_free_grid() {
    let (g, costs) = open(10, 10);
    let mut p = DStarLite::new(g, &costs, (0, 0), (9, 0), PlannerConfig::default()).unwrap();
    assert_close(p.compute().cost().unwrap(), 0.9, "straight");
    assert_eq!(p.path().unwrap().len(), 10);
    p.set_goal((9, 9)).unwrap();
    assert_close(p.compute().cost().unwrap(), 0.9 * SQRT2, "diagonal");
    p.set_goal((9, 4)).unwrap();
    assert_close(p.compute().cost().unwrap(), 0.5 + 0.4 * SQRT2, "octile");
}

#[test]
fn edge_cost_takes_the_worse_cell_of_each_step() {
    let g = GridGeometry::new(3, 1, 0.1, 0.0, 0.0);
    let config = PlannerConfig { cost_weight: 10.0, ..PlannerConfig::default() };
    let mut p = DStarLite::new(g, &[0.0, 0.5, 0.0], (0, 0), (2, 0), config).unwrap();
    // Two steps, each touching the 0.5 cell: 2 x 0.1 x (1 + 10 x 0.5).
    assert_close(p.compute().cost().unwrap(), 1.2, "weighted");
}

#[test]
fn corner_rules() {
    let g = GridGeometry::new(2, 2, 1.0, 0.0, 0.0);
    let squeeze = [0.0, 1.0, 1.0, 0.0];
    let mut p = DStarLite::new(g, &squeeze, (0, 0), (1, 1), PlannerConfig::default()).unwrap();
    assert!(matches!(p.compute(), PlanOutcome::NoPath { .. }), "no squeezing between obstacles");
    let corner = [0.0, 1.0, 0.0, 0.0];
    let mut p = DStarLite::new(g, &corner, (0, 0), (1, 1), PlannerConfig::default()).unwrap();
    assert_close(p.compute().cost().unwrap(), SQRT2, "grazing a corner is allowed by default");
    let strict = PlannerConfig { corner_rule: CornerRule::NoCornerCut, ..PlannerConfig::default() };
    let mut p = DStarLite::new(g, &corner, (0, 0), (1, 1), strict).unwrap();
    assert_close(p.compute().cost().unwrap(), 2.0, "strict rule goes around");
    assert_eq!(p.path().unwrap(), vec![(0, 0), (0, 1), (1, 1)]);
}

#[test]
fn corner_rule_follows_side_cell_changes() {
    // Blocking a side cell changes a diagonal between two other cells.
    let g = GridGeometry::new(2, 2, 1.0, 0.0, 0.0);
    let mut p =
        DStarLite::new(g, &[0.0, 1.0, 0.0, 0.0], (0, 0), (1, 1), PlannerConfig::default()).unwrap();
    assert_close(p.compute().cost().unwrap(), SQRT2, "diagonal open");
    p.update_costs(&[(2, 1.0)]).unwrap();
    assert!(matches!(p.compute(), PlanOutcome::NoPath { .. }));
    p.update_costs(&[(1, 0.0)]).unwrap();
    assert_close(p.compute().cost().unwrap(), SQRT2, "reopened");
}

#[test]
fn start_equal_to_goal_costs_nothing() {
    let (g, costs) = open(5, 5);
    let mut p = DStarLite::new(g, &costs, (2, 3), (2, 3), PlannerConfig::default()).unwrap();
    assert_eq!(p.compute().cost(), Some(0.0));
    assert_eq!(p.path().unwrap(), vec![(2, 3)]);
}

#[test]
fn walled_off_goal_gives_no_path_after_few_expansions() {
    let (g, mut costs) = open(200, 200);
    // A ring of obstacles around a 3x3 pocket holding the goal.
    for y in 148..=152 {
        for x in 148..=152 {
            if x == 148 || x == 152 || y == 148 || y == 152 {
                costs[y * 200 + x] = 1.0;
            }
        }
    }
    let mut p = DStarLite::new(g, &costs, (0, 0), (150, 150), PlannerConfig::default()).unwrap();
    match p.compute() {
        PlanOutcome::NoPath { expanded } => assert!(expanded <= 9, "expanded {expanded} cells"),
        other => panic!("expected no path, got {other:?}"),
    }
    assert!(p.path().is_none());
    // Opening the ring after the fact finds the way out.
    p.update_costs(&[(150 * 200 + 148, 0.0)]).unwrap();
    let reference = Reference::new(
        200,
        200,
        0.1,
        &{
            let mut c = costs.clone();
            c[150 * 200 + 148] = 0.0;
            c
        },
        &PlannerConfig::default(),
    );
    check_against_reference(&mut p, &reference);
}

#[test]
fn blocked_endpoints_give_no_path_at_once() {
    let (g, mut costs) = open(50, 50);
    costs[0] = 1.0;
    let mut p = DStarLite::new(g, &costs, (0, 0), (49, 49), PlannerConfig::default()).unwrap();
    assert_eq!(p.compute(), PlanOutcome::NoPath { expanded: 0 });
    p.move_start((1, 1)).unwrap();
    assert!(p.compute().cost().is_some());
    p.update_costs(&[(49 * 50 + 49, 1.0)]).unwrap();
    assert_eq!(p.compute(), PlanOutcome::NoPath { expanded: 0 });
}

#[test]
fn unknown_cells_blocked_or_priced() {
    let g = GridGeometry::new(3, 1, 0.1, 0.0, 0.0);
    let costs = [0.0, f32::NAN, 0.0];
    let mut p = DStarLite::new(g, &costs, (0, 0), (2, 0), PlannerConfig::default()).unwrap();
    assert!(matches!(p.compute(), PlanOutcome::NoPath { .. }));
    let priced = PlannerConfig { unknown_cost: Some(0.5), ..PlannerConfig::default() };
    let mut p = DStarLite::new(g, &costs, (0, 0), (2, 0), priced).unwrap();
    assert_close(p.compute().cost().unwrap(), 1.2, "unknown at 0.5");
}

#[test]
fn stale_plans_are_not_offered() {
    let (g, costs) = open(10, 10);
    let mut p = DStarLite::new(g, &costs, (0, 0), (9, 9), PlannerConfig::default()).unwrap();
    assert!(p.path().is_none(), "nothing computed yet");
    p.compute();
    assert!(p.path().is_some());
    p.update_costs(&[(55, 0.7)]).unwrap();
    assert!(p.path().is_none(), "costs changed since compute");
    p.compute();
    p.move_start((1, 1)).unwrap();
    assert!(p.path().is_none(), "start moved since compute");
    // A change to the same value is no change.
    p.compute();
    assert_eq!(p.update_costs(&[(55, 0.7), (3, 0.0)]).unwrap(), 0);
    assert!(p.path().is_some());
}

#[test]
fn repeated_index_in_a_batch_takes_the_last_value() {
    let (g, costs) = open(3, 1);
    let mut p = DStarLite::new(g, &costs, (0, 0), (2, 0), PlannerConfig::default()).unwrap();
    p.compute();
    assert_eq!(p.update_costs(&[(1, 1.0), (1, 0.0)]).unwrap(), 0);
    assert_eq!(p.update_costs(&[(1, 0.0), (1, 1.0)]).unwrap(), 1);
    assert!(matches!(p.compute(), PlanOutcome::NoPath { .. }));
}

#[test]
fn update_rect_equals_explicit_changes() {
    let (g, costs) = open(30, 30);
    let mut a = DStarLite::new(g, &costs, (0, 0), (29, 29), PlannerConfig::default()).unwrap();
    let mut b = a.clone();
    a.compute();
    b.compute();
    let mut next = costs.clone();
    let mut explicit = Vec::new();
    for y in 10..20 {
        for x in 12..18 {
            next[y * 30 + x] = if x == 15 { 1.0 } else { 0.6 };
            explicit.push((y * 30 + x, next[y * 30 + x]));
        }
    }
    assert_eq!(a.update_rect(CellRect::new(0, 0, 30, 30), &next).unwrap(), 60);
    b.update_costs(&explicit).unwrap();
    assert_eq!(a.compute().cost(), b.compute().cost());
    assert_eq!(a.path(), b.path());
}

#[test]
fn bad_input_is_rejected_with_a_named_error() {
    let (g, costs) = open(4, 4);
    let cfg = PlannerConfig::default();
    assert!(matches!(
        DStarLite::new(g, &costs[..15], (0, 0), (1, 1), cfg),
        Err(PlanError::CostsLength { expected: 16, got: 15, .. })
    ));
    let mut bad = costs.clone();
    bad[5] = 1.5;
    assert!(matches!(
        DStarLite::new(g, &bad, (0, 0), (1, 1), cfg),
        Err(PlanError::InvalidCost { index: 5, .. })
    ));
    bad[5] = -0.1;
    assert!(matches!(
        DStarLite::new(g, &bad, (0, 0), (1, 1), cfg),
        Err(PlanError::InvalidCost { index: 5, .. })
    ));
    assert!(matches!(
        DStarLite::new(g, &costs, (4, 0), (1, 1), cfg),
        Err(PlanError::CellOutOfGrid { what: "start", x: 4, .. })
    ));
    let bad_cfg = PlannerConfig { cost_weight: f64::NAN, ..cfg };
    assert!(matches!(
        DStarLite::new(g, &costs, (0, 0), (1, 1), bad_cfg),
        Err(PlanError::InvalidConfig { field: "cost_weight", .. })
    ));
    assert!(matches!(
        DStarLite::new(GridGeometry::new(0, 4, 0.1, 0.0, 0.0), &[], (0, 0), (0, 0), cfg),
        Err(PlanError::GridSize { .. })
    ));
    let mut p = DStarLite::new(g, &costs, (0, 0), (3, 3), cfg).unwrap();
    let before = p.compute();
    // A batch with one bad entry changes nothing.
    assert!(matches!(
        p.update_costs(&[(2, 1.0), (16, 0.0)]),
        Err(PlanError::IndexOutOfGrid { index: 16, .. })
    ));
    assert!(matches!(
        p.update_costs(&[(2, 1.0), (3, f32::INFINITY)]),
        Err(PlanError::InvalidCost { .. })
    ));
    assert_eq!(p.compute().cost(), before.cost());
    assert!(p.move_start((0, 4)).is_err());
    assert!(p.set_goal((9, 9)).is_err());
}

#[test]
fn config_defaults_and_serde() {
    let parsed: PlannerConfig = serde_json::from_str("{}").unwrap();
    assert_eq!(parsed, PlannerConfig::default());
    assert_eq!(parsed.cost_weight, 10.0);
    let custom: PlannerConfig = serde_json::from_str(
        r#"{"cost_weight":2.5,"corner_rule":"no_corner_cut","unknown_cost":0.4}"#,
    )
    .unwrap();
    assert_eq!(custom.corner_rule, CornerRule::NoCornerCut);
    assert_eq!(custom.unknown_cost, Some(0.4));
    let round: PlannerConfig =
        serde_json::from_str(&serde_json::to_string(&custom).unwrap()).unwrap();
    assert_eq!(round, custom);
    assert!(serde_json::from_str::<PlannerConfig>(r#"{"weight":2}"#).is_err());
}

#[test]
fn nearest_free_cell_matches_brute_force() {
    let (g, mut costs) = open(21, 21);
    for y in 5..16 {
        for x in 3..14 {
            costs[y * 21 + x] = 1.0;
        }
    }
    let p = DStarLite::new(g, &costs, (0, 0), (20, 20), PlannerConfig::default()).unwrap();
    for &(x, y) in &[(8usize, 10usize), (4, 6), (13, 15), (0, 0)] {
        let found = nearest_free_cell(p.graph(), (x, y), 20).unwrap();
        assert!(costs[found.1 * 21 + found.0] < 1.0);
        let best = (0..21 * 21)
            .filter(|&i| costs[i] < 1.0)
            .map(|i| (i % 21).abs_diff(x).pow(2) + (i / 21).abs_diff(y).pow(2))
            .min()
            .unwrap();
        assert_eq!(found.0.abs_diff(x).pow(2) + found.1.abs_diff(y).pow(2), best);
    }
    assert!(matches!(nearest_free_cell(p.graph(), (8, 10), 2), Err(PlanError::NoFreeCell { .. })));
}

#[test]
fn path_cost_helper_agrees_with_reported_cost() {
    let (g, mut costs) = open(20, 20);
    for (i, c) in costs.iter_mut().enumerate() {
        *c = ((i * 7919) % 97) as f32 / 120.0;
    }
    let mut p = DStarLite::new(g, &costs, (1, 2), (18, 17), PlannerConfig::default()).unwrap();
    let cost = p.compute().cost().unwrap();
    let path = p.path().unwrap();
    assert_close(path_cost(p.graph(), &path).unwrap(), cost, "path_cost");
    assert_eq!(path_cost(p.graph(), &[(0, 0), (2, 0)]), None, "non-adjacent steps are rejected");
    let world = p.path_world().unwrap();
    assert!((world[0].0 - 0.15).abs() < 1e-12 && (world[0].1 - 0.25).abs() < 1e-12);
}

/// A 120x120 grid with walls and a hazard band, the goal near one corner.
fn rooms() -> (GridGeometry, Vec<f32>) {
    let (w, h) = (120usize, 120usize);
    let mut costs = vec![0.0f32; w * h];
    for y in 0..h {
        for x in 0..w {
            if (x == 40 && y % 30 > 5) || (y == 70 && x % 25 > 4) {
                costs[y * w + x] = 1.0;
            } else if (50..60).contains(&x) {
                costs[y * w + x] = 0.4;
            }
        }
    }
    (GridGeometry::new(w, h, 0.05, 0.0, 0.0), costs)
}

#[test]
fn a_carried_search_after_a_shift_matches_dijkstra_and_repairs_less_than_a_fresh_one() {
    let (g, costs) = rooms();
    let config = PlannerConfig::default();
    let mut p = DStarLite::new(g, &costs, (100, 100), (15, 10), config).unwrap();
    p.compute();
    let shifted = shifted_grid(&costs, 120, 120, (8, 5), 3);
    p.shift_window((8, 5), &shifted).unwrap();
    assert_eq!((p.start(), p.goal()), ((92, 95), (7, 5)));
    let carried = p.compute();
    let reference = Reference::new(120, 120, 0.05, &shifted, &config);
    check_against_reference(&mut p, &reference);
    let mut fresh = DStarLite::new(g, &shifted, (92, 95), (7, 5), config).unwrap();
    let fresh_outcome = fresh.compute();
    assert_close(carried.cost().unwrap(), fresh_outcome.cost().unwrap(), "carried vs fresh");
    assert!(
        carried.expanded() * 4 < fresh_outcome.expanded(),
        "carried {} vs fresh {} expansions",
        carried.expanded(),
        fresh_outcome.expanded()
    );
}

#[test]
fn a_shift_that_loses_the_goal_is_refused_and_changes_nothing() {
    let (g, costs) = rooms();
    let mut p = DStarLite::new(g, &costs, (100, 100), (15, 10), PlannerConfig::default()).unwrap();
    let before = p.compute();
    let shifted = shifted_grid(&costs, 120, 120, (20, 0), 3);
    assert!(matches!(
        p.shift_window((20, 0), &shifted),
        Err(PlanError::GoalLeftWindow { dx: 20, dy: 0, .. })
    ));
    assert!(matches!(p.shift_window((1, 0), &shifted[1..]), Err(PlanError::CostsLength { .. })));
    let mut bad = shifted.clone();
    bad[7] = 2.0;
    assert!(matches!(p.shift_window((1, 0), &bad), Err(PlanError::InvalidCost { index: 7, .. })));
    assert_eq!((p.start(), p.goal()), ((100, 100), (15, 10)));
    assert_eq!(p.compute().cost(), before.cost());
    assert_eq!(p.geometry().origin_x, 0.0);
}

/// Two planners after their first search: one searching afresh after every rise on the
/// route, one always repairing.
fn always_and_never(
    g: GridGeometry,
    costs: &[f32],
    start: (usize, usize),
    goal: (usize, usize),
) -> (DStarLite, DStarLite) {
    let mut always = DStarLite::new(g, costs, start, goal, PlannerConfig::default()).unwrap();
    let mut never = always.clone();
    always.set_fresh_fraction(f64::INFINITY);
    never.set_fresh_fraction(0.0);
    always.compute();
    never.compute();
    (always, never)
}

#[test]
fn a_rise_near_the_goal_searches_afresh_exactly_like_a_new_planner() {
    let (g, mut costs) = rooms();
    let config = PlannerConfig::default();
    let (start, goal) = ((100, 100), (15, 10));
    let (mut always, mut never) = always_and_never(g, &costs, start, goal);
    // Block the route two cells from the goal.
    let path = never.path().unwrap();
    let (bx, by) = path[path.len() - 3];
    costs[by * 120 + bx] = 1.0;
    for p in [&mut always, &mut never] {
        p.update_costs(&[(by * 120 + bx, 1.0)]).unwrap();
    }
    let mut fresh = DStarLite::new(g, &costs, start, goal, config).unwrap();
    let expected = fresh.compute();
    // Costs only rose since the last search, so the fresh search in place is guided by that
    // search's frozen goal distances: the same cost for fewer expansions.
    let restarted = always.compute();
    assert_close(restarted.cost().unwrap(), expected.cost().unwrap(), "guided vs fresh");
    assert!(
        restarted.expanded() < expected.expanded(),
        "guided {} vs new planner {} expansions",
        restarted.expanded(),
        expected.expanded()
    );
    let repaired = never.compute();
    assert_close(repaired.cost().unwrap(), expected.cost().unwrap(), "repair vs fresh");
    let reference = Reference::new(120, 120, 0.05, &costs, &config);
    check_against_reference(&mut never, &reference);
    check_against_reference(&mut always, &reference);

    // A cost that falls ends the frozen distances' validity: after the blocked cell clears
    // and the new route is blocked next to the goal, the fresh search in place is again the
    // very search a new planner runs.
    let path = always.path().unwrap();
    let (nx, ny) = path[path.len() - 3];
    assert_ne!((nx, ny), (bx, by));
    let batch = [(by * 120 + bx, 0.0f32), (ny * 120 + nx, 1.0)];
    for &(i, v) in &batch {
        costs[i] = v;
    }
    always.update_costs(&batch).unwrap();
    let mut fresh = DStarLite::new(g, &costs, start, goal, config).unwrap();
    let expected = fresh.compute();
    assert_eq!(always.compute(), expected, "an unguided fresh search in place is the same search");
    assert_eq!(always.path(), fresh.path());
}

#[test]
fn a_rise_near_the_goal_off_the_route_is_repaired_not_searched_afresh() {
    let (g, mut costs) = rooms();
    let config = PlannerConfig::default();
    let (start, goal) = ((100, 100), (15, 10));
    let (mut always, mut never) = always_and_never(g, &costs, start, goal);
    // Raise the free cells beside the last part of the route (not on it), towards the start.
    let path = never.path().unwrap();
    let on_path = |c: (usize, usize)| path.contains(&c);
    let mut changes = Vec::new();
    for &(x, y) in &path[path.len() - 8..path.len() - 2] {
        for c in [(x + 1, y + 1), (x + 2, y + 1), (x + 1, y + 2)] {
            let i = c.1 * 120 + c.0;
            if !on_path(c) && costs[i] == 0.0 && !changes.iter().any(|&(j, _)| j == i) {
                costs[i] = 0.6;
                changes.push((i, 0.6));
            }
        }
    }
    assert!(!changes.is_empty(), "free cells beside the route");
    for p in [&mut always, &mut never] {
        p.update_costs(&changes).unwrap();
    }
    let mut fresh = DStarLite::new(g, &costs, start, goal, config).unwrap();
    let searched = fresh.compute();
    let repaired = never.compute();
    assert_eq!(always.compute(), repaired, "an off-route rise is repaired");
    assert_ne!(repaired.expanded(), searched.expanded(), "not the fresh search");
    let reference = Reference::new(120, 120, 0.05, &costs, &config);
    check_against_reference(&mut always, &reference);
}

/// How [`run_rises`] answers the rises.
#[derive(Clone, Copy)]
enum Rises {
    /// With the bounded replans (forward searches on the goal bounds).
    Bounded,
    /// With fresh searches in place after every rise on the route, guided by the frozen
    /// goal distances of the last search that certified them.
    Fresh,
}

/// Rises only (hazards raised on the route ahead, some blocking) with the start moving
/// along the path: the regime of the bounded replans and of the guided fresh searches,
/// checked after every step.
fn run_rises(cells: &[f32], w: usize, h: usize, steps: &[(usize, f64, usize, f32)], mode: Rises) {
    let geometry = GridGeometry::new(w, h, 0.05, 0.0, 0.0);
    let config = PlannerConfig::default();
    let mut reference = Reference::new(w, h, 0.05, cells, &config);
    let mut planner = DStarLite::new(geometry, cells, (0, 0), (w - 1, h - 1), config).unwrap();
    match mode {
        Rises::Bounded => planner.set_bounded_replans(true),
        Rises::Fresh => planner.set_fresh_fraction(f64::INFINITY),
    }
    let Some(mut path) = check_against_reference(&mut planner, &reference) else { return };
    for &(advance, at, radius, value) in steps {
        let robot = path[advance.min(path.len() - 1)];
        planner.move_start(robot).unwrap();
        let (cx, cy) = path[pick(at, path.len())];
        let mut changes = Vec::new();
        for y in cy.saturating_sub(radius)..(cy + radius + 1).min(h) {
            for x in cx.saturating_sub(radius)..(cx + radius + 1).min(w) {
                let i = y * w + x;
                let old = reference.costs[i];
                if (x, y) != (w - 1, h - 1) && !old.is_nan() && value > old {
                    changes.push((i, value));
                    reference.costs[i] = value;
                }
            }
        }
        planner.update_costs(&changes).unwrap();
        match check_against_reference(&mut planner, &reference) {
            Some(next) => path = next,
            None => return,
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 192, ..ProptestConfig::default() })]

    #[test]
    fn rises_ahead_of_a_moving_start_match_dijkstra(
        (w, h, cells) in (2usize..=50, 2usize..=50).prop_flat_map(|(w, h)| {
            let cells = prop::collection::vec((0.0f32..1.0, 0.0f32..1.0), w * h)
                .prop_map(|v| v.into_iter().map(|(u, c)| cell_value(u, c, 0.15)).collect::<Vec<_>>());
            (Just(w), Just(h), cells)
        }),
        steps in prop::collection::vec(
            (0usize..6, 0.0f64..1.0, 0usize..4, prop::sample::select(vec![0.3f32, 0.7, 0.95, 1.0])),
            1..12,
        ),
    ) {
        run_rises(&cells, w, h, &steps, Rises::Bounded);
        run_rises(&cells, w, h, &steps, Rises::Fresh);
    }
}

#[test]
fn a_bounded_replan_after_a_rise_expands_fewer_cells_than_a_fresh_search() {
    let (g, costs) = rooms();
    let config = PlannerConfig::default();
    let (start, goal) = ((100, 100), (15, 10));
    for fraction in [0.5, 0.9] {
        let mut costs = costs.clone();
        let mut p = DStarLite::new(g, &costs, start, goal, config).unwrap();
        p.set_bounded_replans(true);
        p.compute();
        let path = p.path().unwrap();
        let (cx, cy) = path[(path.len() as f64 * fraction) as usize];
        let mut changes = Vec::new();
        for y in cy - 3..=cy + 3 {
            for x in cx - 3..=cx + 3 {
                let value: f32 = if (x, y) == (cx, cy) { 1.0 } else { 0.8 };
                let value = value.max(costs[y * 120 + x]);
                costs[y * 120 + x] = value;
                changes.push((y * 120 + x, value));
            }
        }
        p.move_start(path[4]).unwrap();
        p.update_costs(&changes).unwrap();
        let replanned = p.compute();
        let reference = Reference::new(120, 120, 0.05, &costs, &config);
        check_against_reference(&mut p, &reference);
        let mut fresh = DStarLite::new(g, &costs, path[4], goal, config).unwrap();
        let fresh_outcome = fresh.compute();
        assert!(
            replanned.expanded() < fresh_outcome.expanded(),
            "at {fraction} of the route: replan {} vs fresh {} expansions",
            replanned.expanded(),
            fresh_outcome.expanded()
        );
        // A fall afterwards goes back to D* Lite's repair, still exact.
        let (fx, fy) = (cx + 1, cy);
        costs[fy * 120 + fx] = 0.0;
        p.update_costs(&[(fy * 120 + fx, 0.0)]).unwrap();
        let reference = Reference::new(120, 120, 0.05, &costs, &config);
        check_against_reference(&mut p, &reference);
    }
}

#[test]
fn repairs_of_rises_on_the_route_are_exact_whatever_budget_interrupts_them() {
    let (g, costs) = rooms();
    let (start, goal) = ((100, 100), (15, 10));
    let mut interrupted = 0;
    for budget in [None, Some(1), Some(4), Some(25), Some(150), Some(900)] {
        let config = PlannerConfig { max_expansions: budget, ..PlannerConfig::default() };
        for fraction in [0.15, 0.5, 0.85] {
            let mut planner = DStarLite::new(g, &costs, start, goal, config).unwrap();
            planner.set_fresh_fraction(0.0);
            let mut reference = Reference::new(120, 120, 0.05, &costs, &config);
            let path = check_against_reference(&mut planner, &reference).expect("a route");
            // A 5x5 patch of raised (passable) cost on the route, its centre impassable, so
            // the cells behind it lose their support and find a dearer one.
            let (cx, cy) = path[((path.len() - 1) as f64 * fraction) as usize];
            let mut changes = Vec::new();
            for y in cy.saturating_sub(2)..(cy + 3).min(120) {
                for x in cx.saturating_sub(2)..(cx + 3).min(120) {
                    let i = y * 120 + x;
                    let value = if (x, y) == (cx, cy) { 1.0 } else { reference.costs[i].max(0.7) };
                    changes.push((i, value));
                    reference.costs[i] = value;
                }
            }
            planner.update_costs(&changes).unwrap();
            if let PlanOutcome::Incomplete { .. } = planner.compute() {
                interrupted += 1;
            }
            check_against_reference(&mut planner, &reference);
            // The cells around the patch, which the repair raised and lowered again, must
            // hold exact distances too: starts moved among them plan exactly.
            for y in (cy.saturating_sub(8)..(cy + 9).min(120)).step_by(2) {
                for x in (cx.saturating_sub(8)..(cx + 9).min(120)).step_by(2) {
                    if reference.costs[y * 120 + x] < 1.0 {
                        planner.move_start((x, y)).unwrap();
                        check_against_reference(&mut planner, &reference);
                    }
                }
            }
        }
    }
    assert!(interrupted >= 9, "the small budgets interrupt the repairs ({interrupted})");
}

/// Hazards appearing one after another on the route just before the goal's doorway, the
/// start advancing between them: each fresh search in place is guided by the frozen goal
/// distances (costs only rose), matches Dijkstra, and expands fewer cells than a new
/// planner on the same costs. With a budget, a guided search that runs out is resumed as
/// an ordinary one and still ends exact.
#[test]
fn rises_near_the_goal_are_searched_afresh_guided_by_the_frozen_distances() {
    for budget in [None, Some(40), Some(900)] {
        let (g, mut costs) = rooms();
        let config = PlannerConfig { max_expansions: budget, ..PlannerConfig::default() };
        let unbounded = PlannerConfig::default();
        let mut planner = DStarLite::new(g, &costs, (100, 100), (15, 10), config).unwrap();
        let mut reference = Reference::new(120, 120, 0.05, &costs, &config);
        let mut path = check_against_reference(&mut planner, &reference).unwrap();
        let (mut ours, mut new_planners) = (0, 0);
        for step in 0..5 {
            let robot = path[3];
            planner.move_start(robot).unwrap();
            let (cx, cy) = path[path.len() - 6 - step];
            let mut changes = Vec::new();
            for y in cy - 1..=cy + 1 {
                for x in cx - 1..=cx + 1 {
                    let i = y * 120 + x;
                    if costs[i] < 0.7 {
                        costs[i] = 0.7;
                        reference.costs[i] = 0.7;
                        changes.push((i, 0.7));
                    }
                }
            }
            planner.update_costs(&changes).unwrap();
            let outcome = planner.compute();
            path = check_against_reference(&mut planner, &reference).unwrap();
            let fresh = DStarLite::new(g, &costs, robot, (15, 10), unbounded).unwrap().compute();
            if budget.is_none() {
                assert_close(outcome.cost().unwrap(), fresh.cost().unwrap(), "guided vs new");
            }
            ours += outcome.expanded();
            new_planners += fresh.expanded();
        }
        if budget.is_none() {
            assert!(
                ours * 4 < new_planners * 3,
                "guided {ours} vs new planners {new_planners} expansions"
            );
        }
    }
}
