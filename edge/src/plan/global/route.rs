//! The route search of the global layer: A* with the octile heuristic on a planner graph
//! (the coarse grid's), exact for its edge costs, returning the cells from start to goal.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use crate::plan::CostGraph;

/// A least-cost route on a graph: its cells (indices, start first) and summed edge cost.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteCells {
    pub cells: Vec<usize>,
    pub cost: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Open {
    f: f64,
    g: f64,
    cell: usize,
}

impl Eq for Open {}

impl Ord for Open {
    // The smallest f first; ties to the largest g (deeper), then the lower cell index.
    fn cmp(&self, other: &Self) -> Ordering {
        other.f.total_cmp(&self.f).then(self.g.total_cmp(&other.g)).then(other.cell.cmp(&self.cell))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The least-cost route from `start` to `goal` on `graph`, `None` when either cell is
/// impassable or outside the graph, or when no route joins them. The heuristic is the
/// graph's consistent octile bound, so every cell is settled at most once.
pub fn search_route(graph: &CostGraph, start: usize, goal: usize) -> Option<RouteCells> {
    if !(graph.is_passable(start) && graph.is_passable(goal)) {
        return None;
    }
    let n = graph.len();
    let mut g = vec![f64::INFINITY; n];
    let mut parent = vec![usize::MAX; n];
    let mut closed = vec![false; n];
    let mut open = BinaryHeap::new();
    g[start] = 0.0;
    open.push(Open { f: graph.heuristic(start, goal), g: 0.0, cell: start });
    while let Some(Open { g: gu, cell: u, .. }) = open.pop() {
        if closed[u] || gu > g[u] {
            continue;
        }
        closed[u] = true;
        if u == goal {
            break;
        }
        for (v, c) in graph.successors(u) {
            let gv = gu + c;
            if gv < g[v] && !closed[v] {
                g[v] = gv;
                parent[v] = u;
                open.push(Open { f: gv + graph.heuristic(v, goal), g: gv, cell: v });
            }
        }
    }
    if !g[goal].is_finite() {
        return None;
    }
    let mut cells = vec![goal];
    let mut at = goal;
    while at != start {
        at = parent[at];
        if at == usize::MAX {
            return None;
        }
        cells.push(at);
    }
    cells.reverse();
    Some(RouteCells { cells, cost: g[goal] })
}
