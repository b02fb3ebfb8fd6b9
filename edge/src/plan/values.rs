//! D* Lite's per-cell estimates, `g` and `rhs` side by side: an expansion reads and writes
//! both for each neighbour, so one array of pairs touches half the cache lines of two.

const INF: f64 = f64::INFINITY;

/// A cell's goal distance `g` and its one-step lookahead `rhs`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Values {
    pub g: f64,
    pub rhs: f64,
}

impl Values {
    /// Neither value known: a cell the search has not reached.
    pub const UNREACHED: Values = Values { g: INF, rhs: INF };

    /// `min(g, rhs)`, the second part of the cell's key.
    #[inline]
    pub fn min(&self) -> f64 {
        self.g.min(self.rhs)
    }
}
