//! The goal distances of a finished search, frozen, as a differential heuristic for the
//! fresh searches that follow cost rises near the goal: while costs only rise, the start
//! lies at least `d0(start) - d0(cell)` from every cell (triangle inequality on the frozen
//! distances `d0`, which rises can only lengthen).
//!
//! A search from start `S0` that ended with cost `C` leaves exact `g` on the cells with
//! `g + octile(cell, S0) < C` (see `goal_bounds`); they are certified with a relative
//! margin of 1e-12 against rounding, and every other cell lies at least
//! `C - octile(cell, S0)` from the goal, to within that margin. For a start `S`, let `b` be
//! a lower bound on its frozen distance and `m` the excess `b + octile(S0, S) - C` (at
//! least 0). Then `max(octile(S, cell), b - m - d0(cell))` over certified cells, and octile
//! alone elsewhere, is admissible and consistent to within the margin: inside the certified
//! set `d0` changes by at most an edge's cost, and at its border the bound on the
//! uncertified neighbour's distance keeps the step in check.
//!
//! After a rise at a bottleneck near the goal every route behind it grows by the same
//! amount, so every cell there has the same `g + h`, the new cost of the start. The search
//! takes such ties deepest first (largest `g`), so it follows one route to the start
//! instead of expanding the whole tie. So that rounding noise in the sums does not break
//! the ties, keys are rounded to 40 mantissa bits and improvements below 1e-13 of a value
//! are ignored (see `search`); a route of 10 000 steps stays within 1e-9 of its cost.

use super::CostGraph;
use super::values::Values;

const INF: f64 = f64::INFINITY;

/// Relative margin below the search's cost under which a cell is certified: well above
/// the rounding in sums of thousands of edge costs, well below the octile heuristic's
/// own slack (1e-9 of its value).
const CERTIFY_MARGIN: f64 = 1e-12;

/// Mantissa bits cleared from the first part of a key in a differential search.
const ROUNDED_BITS: u32 = 12;

#[derive(Debug, Clone, Default)]
pub(super) struct GoalPotential {
    /// Frozen goal distance of each certified cell, infinite elsewhere.
    distance: Vec<f64>,
    /// Whether the distances are still lower bounds (no cost fell since the capture).
    valid: bool,
    source_start_xy: (usize, usize),
    goal_xy: (usize, usize),
    cost: f64,
}

impl GoalPotential {
    /// Freezes the certified goal distances of a search from `start_xy` to `goal_xy` that
    /// finished with `cost`; `values` are that search's.
    pub fn capture(
        &mut self,
        values: &[Values],
        graph: &CostGraph,
        start_xy: (usize, usize),
        goal_xy: (usize, usize),
        cost: f64,
    ) {
        let threshold = cost * (1.0 - CERTIFY_MARGIN);
        let width = graph.geometry().width;
        self.distance.clear();
        self.distance.reserve(values.len());
        for (row, cells) in values.chunks(width).enumerate() {
            let dy = row.abs_diff(start_xy.1);
            self.distance.extend(cells.iter().enumerate().map(|(x, v)| {
                let certified = v.g + graph.octile(x.abs_diff(start_xy.0), dy) < threshold;
                if certified { v.g } else { INF }
            }));
        }
        self.valid = cost.is_finite();
        self.source_start_xy = start_xy;
        self.goal_xy = goal_xy;
        self.cost = cost;
    }

    /// A cost fell, the window moved or the goal changed: the distances no longer bound.
    pub fn invalidate(&mut self) {
        self.valid = false;
    }

    /// `b(S) - m` for start `S` at `start_xy`, the constant of the heuristic's differential
    /// part: `b(S)` is the start's frozen distance when it is certified, else the lower
    /// bound `max(octile to the goal, C - octile(S, S0))`. `None` when the potential is
    /// invalid.
    pub fn base_for(
        &self,
        graph: &CostGraph,
        start: usize,
        start_xy: (usize, usize),
    ) -> Option<f64> {
        let certified = *self.distance.get(start)?;
        if !self.valid {
            return None;
        }
        let (sx, sy) = self.source_start_xy;
        let to_source = graph.octile(start_xy.0.abs_diff(sx), start_xy.1.abs_diff(sy));
        let (gx, gy) = self.goal_xy;
        let to_goal = graph.octile(start_xy.0.abs_diff(gx), start_xy.1.abs_diff(gy));
        let bound =
            if certified.is_finite() { certified } else { to_goal.max(self.cost - to_source) };
        let margin = (bound + to_source - self.cost).max(0.0);
        Some(bound - margin)
    }

    /// The differential lower bound on the distance from the start to `cell`, `base` from
    /// [`base_for`](Self::base_for); `-inf` for an uncertified cell.
    #[inline(always)]
    pub fn lower_bound(&self, base: f64, cell: usize) -> f64 {
        base - self.distance[cell]
    }
}

/// A differential key's first part, rounded down to 40 mantissa bits (monotone, so rounded
/// keys keep their order up to ties).
#[inline(always)]
pub(super) fn round_key(k: f64) -> f64 {
    f64::from_bits(k.to_bits() & !((1u64 << ROUNDED_BITS) - 1))
}

#[cfg(test)]
mod tests {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;

    use proptest::prelude::*;

    use crate::plan::test_grids::cell_value;

    use crate::map::GridGeometry;
    use crate::plan::{CostGraph, DStarLite, PlannerConfig};

    /// Plain Dijkstra from `source` over `graph`: the independent distances.
    fn distances_from(graph: &CostGraph, source: usize) -> Vec<f64> {
        let mut dist = vec![f64::INFINITY; graph.len()];
        let mut heap = BinaryHeap::new();
        dist[source] = 0.0;
        heap.push(Reverse((0u64, source)));
        while let Some(Reverse((bits, u))) = heap.pop() {
            let du = f64::from_bits(bits);
            if du > dist[u] {
                continue;
            }
            for (v, c) in graph.successors(u) {
                if du + c < dist[v] {
                    dist[v] = du + c;
                    heap.push(Reverse(((du + c).to_bits(), v)));
                }
            }
        }
        dist
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

        /// Frozen after a finished search and used after rises from any start, the
        /// differential heuristic never exceeds the true distance from the start (Dijkstra
        /// on the risen costs) and changes by at most an edge's cost along every edge.
        #[test]
        fn differential_heuristic_is_admissible_and_consistent_after_rises(
            (w, h, costs, rises, start_pick) in (4usize..20, 4usize..20).prop_flat_map(|(w, h)| {
                let cell = cell_value();
                (
                    Just(w),
                    Just(h),
                    prop::collection::vec(cell, w * h),
                    prop::collection::vec((0..w * h, 0.0f32..=1.0), 0..25),
                    0..w * h,
                )
            })
        ) {
            let geometry = GridGeometry::new(w, h, 0.05, 0.0, 0.0);
            let config = PlannerConfig::default();
            let (start, goal) = ((0, 0), (w - 1, h - 1));
            let mut planner = DStarLite::new(geometry, &costs, start, goal, config).unwrap();
            planner.compute();
            let Some((source, cost)) = planner.bounds.certified_search() else {
                return Ok(()); // no path: nothing is certified
            };
            let mut potential = super::GoalPotential::default();
            let goal_xy = planner.graph.cell_of(planner.goal);
            potential.capture(&planner.values, &planner.graph, source, goal_xy, cost);

            let mut risen = costs.clone();
            for &(i, v) in &rises {
                risen[i] = risen[i].max(v);
            }
            let graph = CostGraph::new(geometry, &risen, &config).unwrap();
            let s = start_pick;
            let s_xy = graph.cell_of(s);
            let base = potential.base_for(&graph, s, s_xy).unwrap();
            let heuristic = |cell: usize| {
                let (x, y) = graph.cell_of(cell);
                let octile = graph.octile(x.abs_diff(s_xy.0), y.abs_diff(s_xy.1));
                octile.max(potential.lower_bound(base, cell))
            };
            let dist = distances_from(&graph, s);
            let tolerance = 1e-9 * cost.max(1.0);
            for (u, &du) in dist.iter().enumerate() {
                let hu = heuristic(u);
                prop_assert!(hu <= du + tolerance, "h({}) = {} above the distance {}", u, hu, du);
                for (v, c) in graph.successors(u) {
                    let hv = heuristic(v);
                    prop_assert!(hu <= c + hv + tolerance, "h({}) = {} > c {} + h({}) = {}", u, hu, c, v, hv);
                }
            }
        }
    }
}
