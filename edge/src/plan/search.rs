//! The D* Lite main loop (ComputeShortestPath of Fig. 4): expands over- and underconsistent
//! cells in key order until the start is consistent and no queued key is below its own.
//! Neighbours' `(x, y)` come from the expanded cell's, so keys need no index division.

use super::dstar_lite::DStarLite;
use super::graph::NEIGHBOUR_OFFSETS;
use super::potential::round_key;
use super::queue::Key;

const INF: f64 = f64::INFINITY;

/// Relative size of an improvement a differential search ignores: about a hundred times the
/// rounding of one sum, so a route of 10 000 steps stays within 1e-9 of its cost.
const NOISE_IMPROVEMENT: f64 = 1e-13;

impl DStarLite {
    /// Expands cells until the start's cost is known or proven infinite, or `budget`
    /// expansions are done. Returns the expansions and whether the search finished.
    pub(super) fn search(&mut self, budget: usize) -> (usize, bool) {
        let (start, goal) = (self.start, self.goal);
        let mut expanded = 0usize;
        while let Some((k_old, u)) = self.queue.top() {
            let s = self.values[start];
            if !(k_old.less_than(&self.start_key()) || s.rhs > s.g) {
                break;
            }
            if expanded >= budget {
                return (expanded, false);
            }
            let (x, y) = self.graph.cell_of(u);
            let k_new = self.key_at(u, x, y);
            if k_old.less_than(&k_new) {
                self.queue.push_or_update(u, k_new);
                continue;
            }
            expanded += 1;
            let edges = self.graph.edges_at(u, x, y);
            let vu = self.values[u];
            if vu.g > vu.rhs {
                // Overconsistent: settle g(u) and relax its predecessors.
                let gu = vu.rhs;
                self.values[u].g = gu;
                self.queue.pop();
                // A differential search ignores improvements at the level of rounding
                // noise, which would otherwise redo its deep-first routes (see `potential`).
                let slack = if self.differential.is_some() { gu * NOISE_IMPROVEMENT } else { 0.0 };
                for (&(v, c), &(dx, dy)) in edges.iter().zip(&NEIGHBOUR_OFFSETS) {
                    let v = v as usize;
                    // A finite cost implies a neighbour inside the grid.
                    if c.is_finite() && v != goal {
                        let through = c + gu;
                        if through + slack < self.values[v].rhs {
                            self.values[v].rhs = through;
                            self.update_vertex_at(
                                v,
                                x.wrapping_add_signed(dx),
                                y.wrapping_add_signed(dy),
                            );
                        }
                    }
                }
            } else {
                // Underconsistent: raise g(u) to infinity and repair whoever relied on it.
                let g_old = vu.g;
                self.values[u].g = INF;
                for (&(v, c), &(dx, dy)) in edges.iter().zip(&NEIGHBOUR_OFFSETS) {
                    let v = v as usize;
                    if c.is_finite() && v != goal && self.values[v].rhs == c + g_old {
                        let (vx, vy) = (x.wrapping_add_signed(dx), y.wrapping_add_signed(dy));
                        self.values[v].rhs = self.best_rhs_at(v, vx, vy);
                        self.update_vertex_at(v, vx, vy);
                    }
                }
                self.update_vertex_at(u, x, y);
            }
        }
        (expanded, true)
    }

    /// The start's key: the search goes on while some queued key lies below it.
    #[inline(always)]
    pub(super) fn start_key(&self) -> Key {
        self.key_at(self.start, self.start_xy.0, self.start_xy.1)
    }

    /// The key of cell `s` at `(x, y)`.
    #[inline(always)]
    pub(super) fn key_at(&self, s: usize, x: usize, y: usize) -> Key {
        let m = self.values[s].min();
        if m.is_finite() {
            let h = self.graph.octile(x.abs_diff(self.start_xy.0), y.abs_diff(self.start_xy.1));
            if let Some(base) = self.differential {
                // Rounded, and ties deepest first (see `potential`).
                let h = h.max(self.potential.lower_bound(base, s));
                return Key(round_key(m + h + self.km), -m);
            }
            Key(m + h + self.km, m)
        } else {
            Key::INFINITE
        }
    }

    /// Queues cell `u` (at `(x, y)`) with its key when it is inconsistent, else dequeues it.
    #[inline(always)]
    pub(super) fn update_vertex_at(&mut self, u: usize, x: usize, y: usize) {
        let v = self.values[u];
        if v.g != v.rhs {
            let key = self.key_at(u, x, y);
            self.queue.push_or_update(u, key);
        } else {
            self.queue.remove(u);
        }
    }

    /// [`update_vertex_at`](Self::update_vertex_at) for a cell given by index only.
    pub(super) fn update_vertex(&mut self, u: usize) {
        let (x, y) = self.graph.cell_of(u);
        self.update_vertex_at(u, x, y);
    }

    /// `min over successors s' of c(u, s') + g(s')`, `u` at `(x, y)`.
    #[inline]
    pub(super) fn best_rhs_at(&self, u: usize, x: usize, y: usize) -> f64 {
        let mut best = INF;
        for (v, c) in self.graph.edges_at(u, x, y) {
            if c.is_finite() {
                best = best.min(c + self.values[v as usize].g);
            }
        }
        best
    }

    /// [`best_rhs_at`](Self::best_rhs_at) for a cell given by index only.
    pub(super) fn best_rhs(&self, u: usize) -> f64 {
        let (x, y) = self.graph.cell_of(u);
        self.best_rhs_at(u, x, y)
    }
}
