//! Cost rises repaired in bulk before the D* Lite main loop: every cell whose estimate
//! relied on a risen cost and whose key lies below the start's is raised (`g = inf`) by a
//! walk down the search tree instead of through the queue, and then queued once with its
//! new `rhs`. The main loop would raise those same cells one by one (each popped twice:
//! once to raise it, once to lower it again); the walk leaves it one pop each.

use super::dstar_lite::DStarLite;
use super::graph::NEIGHBOUR_OFFSETS;

const INF: f64 = f64::INFINITY;

impl DStarLite {
    /// Raises, in bulk, the underconsistent cells queued by cost rises since the last
    /// search whose keys lie below the start's, and every cell below that bound that
    /// relied on a raised one; at most `budget` cells. Returns the cells raised.
    ///
    /// Every step is one the main loop takes on an underconsistent cell (`g = inf`, the
    /// cells that relied on it recompute `rhs`, each is queued or dequeued), so once the
    /// walk ends D* Lite's invariants hold; only the order differs, which the main loop's
    /// result does not depend on. Cells at or above the bound stay queued for the main loop.
    pub(super) fn raise_in_bulk(&mut self, budget: usize) -> usize {
        let mut pending = std::mem::take(&mut self.raised);
        if pending.is_empty() {
            return 0;
        }
        let bound = self.start_key();
        let goal = self.goal;
        let mut raised = Vec::new();
        while let Some(u) = pending.pop() {
            let u = u as usize;
            if raised.len() >= budget {
                // Out of budget: what is left goes to the queue with its true `rhs`, for
                // the main loop to raise in order.
                pending.push(u as u32);
                for &v in &pending {
                    self.settle_rhs(v as usize);
                }
                break;
            }
            let (x, y) = self.graph.cell_of(u);
            let vu = self.values[u];
            let underconsistent = vu.g < vu.rhs;
            if !underconsistent || !self.key_at(u, x, y).less_than(&bound) {
                continue;
            }
            let g_old = vu.g;
            self.values[u].g = INF;
            raised.push(u);
            let edges = self.graph.edges_at(u, x, y);
            for (&(v, c), &(dx, dy)) in edges.iter().zip(&NEIGHBOUR_OFFSETS) {
                // A finite cost implies a neighbour inside the grid.
                if !c.is_finite() || v as usize == goal {
                    continue;
                }
                let v = v as usize;
                let vv = self.values[v];
                if vv.rhs != c + g_old {
                    continue;
                }
                let (vx, vy) = (x.wrapping_add_signed(dx), y.wrapping_add_signed(dy));
                let below = self.key_at(v, vx, vy).less_than(&bound);
                if vv.g == vv.rhs && below && !self.has_support_at(v, vx, vy, vv.rhs) {
                    // A consistent cell that lost its only support: it is raised in turn,
                    // and its `rhs` (infinite until then) is found once the walk is done.
                    self.values[v].rhs = INF;
                    pending.push(v as u32);
                } else {
                    self.values[v].rhs = self.best_rhs_at(v, vx, vy);
                    let vv = self.values[v];
                    if vv.g < vv.rhs && self.key_at(v, vx, vy).less_than(&bound) {
                        pending.push(v as u32);
                    } else {
                        self.update_vertex_at(v, vx, vy);
                    }
                }
            }
        }
        for &u in &raised {
            let (x, y) = self.graph.cell_of(u);
            if u != goal {
                // Inside the raised region every neighbour is unreached or raised: only
                // cells at its edge have a finite `rhs`.
                self.values[u].rhs =
                    if self.has_reached_neighbour(x, y) { self.best_rhs_at(u, x, y) } else { INF };
            }
            self.update_vertex_at(u, x, y);
        }
        raised.len()
    }

    /// Sets `rhs` of `u` from its successors and queues or dequeues it.
    fn settle_rhs(&mut self, u: usize) {
        if u != self.goal {
            self.values[u].rhs = self.best_rhs(u);
        }
        self.update_vertex(u);
    }

    /// Whether some successor of `u` (at `(x, y)`) gives it exactly `rhs`.
    fn has_support_at(&self, u: usize, x: usize, y: usize, rhs: f64) -> bool {
        self.graph
            .edges_at(u, x, y)
            .into_iter()
            .any(|(v, c)| c.is_finite() && c + self.values[v as usize].g == rhs)
    }

    /// Whether a neighbour of the cell at `(x, y)` has a finite `g` (read without computing
    /// edge costs).
    fn has_reached_neighbour(&self, x: usize, y: usize) -> bool {
        let geometry = self.graph.geometry();
        NEIGHBOUR_OFFSETS.iter().any(|&(dx, dy)| {
            let (nx, ny) = (x.wrapping_add_signed(dx), y.wrapping_add_signed(dy));
            nx < geometry.width
                && ny < geometry.height
                && self.values[ny * geometry.width + nx].g.is_finite()
        })
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use crate::plan::test_grids::cell_value;

    use crate::map::GridGeometry;
    use crate::plan::{DStarLite, PlannerConfig};

    /// D* Lite's invariants (Koenig & Likhachev 2002): every `rhs` but the goal's is the
    /// best one-step lookahead over the current `g`, and exactly the inconsistent cells are
    /// queued.
    fn check_invariants(p: &DStarLite) -> Result<(), TestCaseError> {
        for u in 0..p.graph.len() {
            let v = p.values[u];
            if u != p.goal {
                prop_assert_eq!(v.rhs, p.best_rhs(u), "rhs of cell {}", u);
            }
            prop_assert_eq!(p.queue.contains(u), v.g != v.rhs, "queue membership of {}", u);
        }
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

        /// After a finished search and a batch of changes, the bulk raise leaves D* Lite's
        /// invariants intact whatever budget stops it, and the search it hands over ends
        /// with the cost a new planner finds.
        #[test]
        fn bulk_raise_keeps_the_invariants(
            (w, h, costs, changes, budget) in (4usize..24, 4usize..24).prop_flat_map(|(w, h)| {
                let cell = cell_value();
                (
                    Just(w),
                    Just(h),
                    prop::collection::vec(cell.clone(), w * h),
                    prop::collection::vec((0..w * h, cell), 1..30),
                    0usize..60,
                )
            })
        ) {
            let geometry = GridGeometry::new(w, h, 0.05, 0.0, 0.0);
            let config = PlannerConfig::default();
            let (start, goal) = ((0, 0), (w - 1, h - 1));
            let mut planner = DStarLite::new(geometry, &costs, start, goal, config).unwrap();
            planner.set_fresh_fraction(0.0);
            planner.compute();
            planner.update_costs(&changes).unwrap();
            check_invariants(&planner)?;
            planner.raise_in_bulk(budget);
            check_invariants(&planner)?;
            let repaired = planner.compute();
            check_invariants(&planner)?;
            let mut after = costs.clone();
            for &(i, v) in &changes {
                after[i] = v;
            }
            let mut fresh = DStarLite::new(geometry, &after, start, goal, config).unwrap();
            let expected = fresh.compute();
            match (repaired.cost(), expected.cost()) {
                (Some(a), Some(b)) => prop_assert!((a - b).abs() <= 1e-9 * b.max(1.0), "{} vs {}", a, b),
                (a, b) => prop_assert_eq!(a, b),
            }
        }
    }
}
