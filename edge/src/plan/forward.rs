//! A* from the start to the goal guided by goal-distance lower bounds: with the exact
//! distances of an earlier search as the heuristic it only expands cells whose route
//! through them is within the cost rise of the best one. Per-cell arrays are stamped per
//! search, so a search costs what it expands, not what the grid holds.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::CostGraph;

/// One heap entry: `f = d + h`, the start distance `d` it was pushed with, the cell.
#[derive(Debug, Clone, Copy)]
struct Open {
    f: f64,
    d: f64,
    cell: u32,
}

impl PartialEq for Open {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Open {}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Open {
    /// Smallest `f` first (reversed for the max-heap); among equal `f` the larger `d`,
    /// the entry nearer the goal, so ties along a near-perfect heuristic end quickly.
    fn cmp(&self, other: &Self) -> Ordering {
        match other.f.partial_cmp(&self.f) {
            Some(Ordering::Equal) | None => self.d.partial_cmp(&other.d).unwrap_or(Ordering::Equal),
            Some(order) => order,
        }
    }
}

/// Result of a [`ForwardSearch::run`] that reached the goal.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct ForwardPath {
    pub cost: f64,
    /// Cell indices from start to goal, both included.
    pub cells: Vec<usize>,
    pub expanded: usize,
}

/// Reusable A* state over a grid of a fixed size.
#[derive(Debug, Clone, Default)]
pub(super) struct ForwardSearch {
    dist: Vec<f64>,
    parent: Vec<u32>,
    /// `epoch` marks a cell seen in the current search; `epoch | CLOSED_BIT` expanded.
    stamp: Vec<u32>,
    epoch: u32,
    heap: BinaryHeap<Open>,
    /// Cells expanded by the last search, in expansion order (may repeat after reopening).
    expanded_cells: Vec<u32>,
}

const CLOSED_BIT: u32 = 1 << 31;

impl ForwardSearch {
    /// Shortest path from `start` to `goal` on `graph` with `h` an admissible estimate of
    /// each cell's distance to the goal. A consistent `h` expands each cell once; cells
    /// are reopened when a shorter way to them turns up, so an `h` that is only admissible
    /// (rounding) still gives the optimum. `None` when the goal is unreachable.
    pub fn run(
        &mut self,
        graph: &CostGraph,
        start: usize,
        goal: usize,
        h: impl Fn(usize) -> f64,
    ) -> (Option<ForwardPath>, usize) {
        let n = graph.len();
        if self.dist.len() != n {
            self.dist = vec![f64::INFINITY; n];
            self.parent = vec![u32::MAX; n];
            self.stamp = vec![0; n];
            self.epoch = 0;
        }
        self.next_epoch();
        let epoch = self.epoch;
        self.heap.clear();
        self.expanded_cells.clear();
        self.dist[start] = 0.0;
        self.parent[start] = u32::MAX;
        self.stamp[start] = epoch;
        self.heap.push(Open { f: h(start), d: 0.0, cell: start as u32 });
        while let Some(Open { d, cell, .. }) = self.heap.pop() {
            let u = cell as usize;
            if d > self.dist[u] || self.stamp[u] == epoch | CLOSED_BIT {
                continue;
            }
            self.stamp[u] = epoch | CLOSED_BIT;
            self.expanded_cells.push(cell);
            if u == goal {
                let expanded = self.expanded_cells.len();
                return (
                    Some(ForwardPath { cost: d, cells: self.trace(goal), expanded }),
                    expanded,
                );
            }
            for (v, c) in graph.edges(u) {
                if !c.is_finite() {
                    continue;
                }
                let v = v as usize;
                let through = d + c;
                let seen = self.stamp[v] & !CLOSED_BIT == epoch;
                if seen && through >= self.dist[v] {
                    continue;
                }
                let hv = h(v);
                if !hv.is_finite() {
                    continue;
                }
                self.dist[v] = through;
                self.parent[v] = cell;
                self.stamp[v] = epoch;
                self.heap.push(Open { f: through + hv, d: through, cell: v as u32 });
            }
        }
        (None, self.expanded_cells.len())
    }

    /// Cells expanded (and not reopened since) by the last search with their exact
    /// distance from its start.
    pub fn settled(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        let closed = self.epoch | CLOSED_BIT;
        self.expanded_cells
            .iter()
            .map(|&c| c as usize)
            .filter(move |&u| self.stamp[u] == closed)
            .map(|u| (u, self.dist[u]))
    }

    fn trace(&self, goal: usize) -> Vec<usize> {
        let mut cells = vec![goal];
        let mut current = goal;
        while self.parent[current] != u32::MAX && cells.len() <= self.dist.len() {
            current = self.parent[current] as usize;
            cells.push(current);
        }
        cells.reverse();
        cells
    }

    fn next_epoch(&mut self) {
        self.epoch += 1;
        if self.epoch >= CLOSED_BIT {
            self.stamp.fill(0);
            self.epoch = 1;
        }
    }
}
