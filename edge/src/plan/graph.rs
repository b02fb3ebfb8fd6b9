//! The planning graph over a cost grid: 8-connected cells, edge cost = step length in metres
//! x (1 + w x max of the two cells' costs), impassable cells and the diagonal corner rule,
//! and the octile heuristic that is consistent with those costs.

use std::f64::consts::SQRT_2;

use super::{CornerRule, PlanError, PlannerConfig};
use crate::map::GridGeometry;

/// Neighbour offsets `(dx, dy)`: the four orthogonal steps, then the four diagonals.
/// Direction `d` and `(d + 2) % 4` (orthogonal) or `4 + (d - 2) % 4` (diagonal) are opposite.
pub const NEIGHBOUR_OFFSETS: [(isize, isize); 8] =
    [(1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (-1, 1), (-1, -1), (1, -1)];

/// Largest grid the planner accepts: cell indices are stored as `u32`.
pub const MAX_CELLS: usize = u32::MAX as usize;

/// Marks a missing neighbour (outside the grid) in [`CostGraph::edges`].
pub(crate) const NO_CELL: u32 = u32::MAX;

/// Scale on the octile heuristic. Slightly below 1 so that rounding in the edge costs can
/// never make the heuristic inconsistent; the search result stays exact.
const HEURISTIC_SCALE: f64 = 1.0 - 1e-9;

/// An 8-connected grid graph with costs derived from per-cell values in [0, 1].
///
/// The cost of an edge uses the **max** of its two cells' costs, so the graph is undirected
/// (the same cost both ways) and stepping into or out of a hazard costs the same: a path
/// pays for every cell it touches at the worse of the two ends of each step.
#[derive(Debug, Clone)]
pub struct CostGraph {
    geometry: GridGeometry,
    /// Effective cost per cell; `f32::INFINITY` marks an impassable cell.
    cells: Vec<f32>,
    weight: f64,
    lethal: f32,
    unknown: Option<f32>,
    corner_rule: CornerRule,
    step: [f64; 8],
}

impl CostGraph {
    /// Builds the graph from `costs` (row-major, `index = y * width + x`), each in [0, 1] or
    /// NaN for unknown.
    pub fn new(
        geometry: GridGeometry,
        costs: &[f32],
        config: &PlannerConfig,
    ) -> Result<Self, PlanError> {
        config.validate()?;
        let len = geometry.width.checked_mul(geometry.height);
        let Some(len) = len.filter(|&n| n > 0 && n < MAX_CELLS) else {
            return Err(PlanError::GridSize {
                width: geometry.width,
                height: geometry.height,
                max: MAX_CELLS - 1,
            });
        };
        if !(geometry.resolution.is_finite() && geometry.resolution > 0.0) {
            return Err(PlanError::InvalidConfig {
                field: "resolution",
                reason: format!("must be finite and > 0, got {}", geometry.resolution),
            });
        }
        if costs.len() != len {
            return Err(PlanError::CostsLength {
                expected: len,
                got: costs.len(),
                width: geometry.width,
                height: geometry.height,
            });
        }
        let r = geometry.resolution;
        let mut graph = Self {
            geometry,
            cells: Vec::with_capacity(len),
            weight: config.cost_weight,
            lethal: config.lethal_cost,
            unknown: config.unknown_cost,
            corner_rule: config.corner_rule,
            step: [r, r, r, r, r * SQRT_2, r * SQRT_2, r * SQRT_2, r * SQRT_2],
        };
        for (index, &raw) in costs.iter().enumerate() {
            let effective = graph.effective_cost(index, raw)?;
            graph.cells.push(effective);
        }
        Ok(graph)
    }

    pub fn geometry(&self) -> &GridGeometry {
        &self.geometry
    }

    /// Replaces the geometry by one of the same size (a moved window origin).
    pub(crate) fn set_geometry(&mut self, geometry: GridGeometry) {
        debug_assert_eq!(
            (geometry.width, geometry.height),
            (self.geometry.width, self.geometry.height)
        );
        self.geometry = geometry;
    }

    pub fn len(&self) -> usize {
        self.cells.len()
    }

    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// The cost weight `w` of this graph.
    pub fn weight(&self) -> f64 {
        self.weight
    }

    /// Cost a raw cell value stands for: `INFINITY` when impassable. Rejects values outside
    /// [0, 1] other than NaN.
    pub fn effective_cost(&self, index: usize, raw: f32) -> Result<f32, PlanError> {
        if valid_raw(raw) {
            Ok(self.effective_unchecked(raw))
        } else {
            Err(PlanError::InvalidCost { index, value: raw })
        }
    }

    /// [`effective_cost`](Self::effective_cost) of a value known to be valid.
    #[inline]
    pub(crate) fn effective_unchecked(&self, raw: f32) -> f32 {
        let value = if raw.is_nan() {
            match self.unknown {
                Some(c) => c,
                None => return f32::INFINITY,
            }
        } else {
            raw
        };
        if value >= self.lethal { f32::INFINITY } else { value }
    }

    /// Checks a whole grid of raw values; the error names the first bad one. Blocks are
    /// checked without branches, so the usual all-valid grid is one vectorised pass.
    pub(crate) fn check_costs(&self, costs: &[f32]) -> Result<(), PlanError> {
        for (b, block) in costs.chunks(SCAN_BLOCK).enumerate() {
            if !block.iter().fold(true, |ok, &raw| ok & valid_raw(raw)) {
                let at = block.iter().position(|&raw| !valid_raw(raw)).unwrap_or(0);
                let index = b * SCAN_BLOCK + at;
                return Err(PlanError::InvalidCost { index, value: costs[index] });
            }
        }
        Ok(())
    }

    /// The cells whose effective cost for `costs` (checked, same layout) differs from the
    /// graph's, with that cost, in index order. Blocks without a difference are passed over
    /// by a branch-free scan.
    pub(crate) fn differences(&self, costs: &[f32]) -> Vec<(usize, f32)> {
        let unknown = self.unknown.unwrap_or(f32::INFINITY);
        let lethal = self.lethal;
        // `effective_unchecked` as two selects.
        let effective = |raw: f32| {
            let value = if raw.is_nan() { unknown } else { raw };
            if value >= lethal { f32::INFINITY } else { value }
        };
        let mut out = Vec::new();
        for (b, (raw, cells)) in
            costs.chunks(SCAN_BLOCK).zip(self.cells.chunks(SCAN_BLOCK)).enumerate()
        {
            let differs = raw.iter().zip(cells).fold(false, |d, (&r, &c)| d | (effective(r) != c));
            if differs {
                for (k, (&r, &c)) in raw.iter().zip(cells).enumerate() {
                    let value = effective(r);
                    if value != c {
                        out.push((b * SCAN_BLOCK + k, value));
                    }
                }
            }
        }
        out
    }

    /// The cell's effective cost, or `None` when it is impassable.
    pub fn cell_cost(&self, index: usize) -> Option<f32> {
        self.cells.get(index).copied().filter(|c| c.is_finite())
    }

    pub fn is_passable(&self, index: usize) -> bool {
        self.cell_cost(index).is_some()
    }

    /// Sets the effective cost of a cell; returns whether it changed.
    pub(crate) fn set_effective(&mut self, index: usize, effective: f32) -> bool {
        let old = std::mem::replace(&mut self.cells[index], effective);
        old != effective
    }

    pub(crate) fn effective(&self, index: usize) -> f32 {
        self.cells[index]
    }

    /// `(x, y)` of a cell index (32-bit division: indices fit in `u32`, see [`MAX_CELLS`]).
    #[inline]
    pub fn cell_of(&self, index: usize) -> (usize, usize) {
        let (i, w) = (index as u32, self.geometry.width as u32);
        ((i % w) as usize, (i / w) as usize)
    }

    /// The eight neighbours of cell `u` in [`NEIGHBOUR_OFFSETS`] order, each with its edge
    /// cost; `(NO_CELL, INFINITY)` outside the grid, `INFINITY` for a refused step.
    #[inline]
    pub(crate) fn edges(&self, u: usize) -> [(u32, f64); 8] {
        let (x, y) = self.cell_of(u);
        self.edges_at(u, x, y)
    }

    /// [`edges`](Self::edges) of cell `u` at `(x, y)`, for callers that know its place.
    #[inline(always)]
    pub(crate) fn edges_at(&self, u: usize, x: usize, y: usize) -> [(u32, f64); 8] {
        let (w, h) = (self.geometry.width, self.geometry.height);
        if x > 0 && y > 0 && x + 1 < w && y + 1 < h {
            self.interior_edges(u, w)
        } else {
            self.border_edges(u, x, y)
        }
    }

    /// `edges` of a cell with all eight neighbours inside the grid: reads the 3x3 block
    /// once and takes the diagonals' side cells from the orthogonal neighbours.
    #[inline(always)]
    fn interior_edges(&self, u: usize, w: usize) -> [(u32, f64); 8] {
        let v = [u + 1, u + w, u - 1, u - w, u + w + 1, u + w - 1, u - w - 1, u - w + 1];
        let inf = f64::INFINITY;
        let mut out = [
            (v[0] as u32, inf),
            (v[1] as u32, inf),
            (v[2] as u32, inf),
            (v[3] as u32, inf),
            (v[4] as u32, inf),
            (v[5] as u32, inf),
            (v[6] as u32, inf),
            (v[7] as u32, inf),
        ];
        let cu = self.cells[u];
        if !cu.is_finite() {
            return out;
        }
        let c = {
            let rows = &self.cells[u - w - 1..u + w + 2];
            let (up, mid, down) = (0, w, 2 * w);
            [
                rows[mid + 2],
                rows[down + 1],
                rows[mid],
                rows[up + 1],
                rows[down + 2],
                rows[down],
                rows[up],
                rows[up + 2],
            ]
        };
        let blocked =
            [c[0].is_infinite(), c[1].is_infinite(), c[2].is_infinite(), c[3].is_infinite()];
        for d in 0..8 {
            if !c[d].is_finite() {
                continue;
            }
            if d >= 4 {
                // Sides of (1,1), (-1,1), (-1,-1), (1,-1): the orthogonal steps they combine.
                let (a, b) = [(0, 1), (2, 1), (2, 3), (0, 3)][d - 4];
                let refused = match self.corner_rule {
                    CornerRule::NoSqueeze => blocked[a] && blocked[b],
                    CornerRule::NoCornerCut => blocked[a] || blocked[b],
                };
                if refused {
                    continue;
                }
            }
            out[d].1 = self.step[d] * (1.0 + self.weight * f64::from(cu.max(c[d])));
        }
        out
    }

    /// `edges` of a cell on the grid's border, where some neighbours are missing.
    fn border_edges(&self, u: usize, x: usize, y: usize) -> [(u32, f64); 8] {
        let (w, h) = (self.geometry.width, self.geometry.height);
        let cu = self.cells[u];
        let mut out = [(NO_CELL, f64::INFINITY); 8];
        for (d, &(dx, dy)) in NEIGHBOUR_OFFSETS.iter().enumerate() {
            let (Some(nx), Some(ny)) = (x.checked_add_signed(dx), y.checked_add_signed(dy)) else {
                continue;
            };
            if nx >= w || ny >= h {
                continue;
            }
            let v = ny * w + nx;
            out[d].0 = v as u32;
            let cv = self.cells[v];
            if !(cu.is_finite() && cv.is_finite()) {
                continue;
            }
            if d >= 4 {
                let side_a = self.cells[y * w + nx].is_infinite();
                let side_b = self.cells[ny * w + x].is_infinite();
                let refused = match self.corner_rule {
                    CornerRule::NoSqueeze => side_a && side_b,
                    CornerRule::NoCornerCut => side_a || side_b,
                };
                if refused {
                    continue;
                }
            }
            out[d].1 = self.step[d] * (1.0 + self.weight * f64::from(cu.max(cv)));
        }
        out
    }

    /// Passable neighbours of `u` with finite edge costs.
    pub fn successors(&self, u: usize) -> impl Iterator<Item = (usize, f64)> + use<> {
        self.edges(u).into_iter().filter(|e| e.1.is_finite()).map(|(v, c)| (v as usize, c))
    }

    /// Cost of the edge from `a` to `b`: `None` when the cells are not neighbours,
    /// `Some(INFINITY)` when the step is refused.
    pub fn edge_cost(&self, a: usize, b: usize) -> Option<f64> {
        if a >= self.len() || b >= self.len() {
            return None;
        }
        self.edges(a).into_iter().find(|e| e.0 as usize == b).map(|e| e.1)
    }

    /// Octile distance in metres between two cells, a lower bound on any path cost between
    /// them (every edge factor `1 + w x cost` is at least 1).
    pub fn heuristic(&self, a: usize, b: usize) -> f64 {
        let ((ax, ay), (bx, by)) = (self.cell_of(a), self.cell_of(b));
        self.octile(ax.abs_diff(bx), ay.abs_diff(by))
    }

    /// [`heuristic`](Self::heuristic) between cells `dx` columns and `dy` rows apart.
    #[inline]
    pub(crate) fn octile(&self, dx: usize, dy: usize) -> f64 {
        let (lo, hi) = if dx < dy { (dx as f64, dy as f64) } else { (dy as f64, dx as f64) };
        ((hi - lo) + lo * SQRT_2) * self.geometry.resolution * HEURISTIC_SCALE
    }

    /// Checks a cell index against the grid.
    pub fn check_index(&self, index: usize) -> Result<(), PlanError> {
        if index < self.len() {
            Ok(())
        } else {
            Err(PlanError::IndexOutOfGrid { index, len: self.len() })
        }
    }

    /// Index of cell `(x, y)`, or an error naming `what` when it is outside the grid.
    pub fn index_of(&self, what: &'static str, (x, y): (usize, usize)) -> Result<usize, PlanError> {
        let g = &self.geometry;
        if x < g.width && y < g.height {
            Ok(g.index(x, y))
        } else {
            Err(PlanError::CellOutOfGrid { what, x, y, width: g.width, height: g.height })
        }
    }

    /// Translates the cells so new `(x, y)` holds old `(x + dx, y + dy)`; cells that come
    /// from outside the grid become impassable.
    pub(crate) fn translate(&mut self, dx: i64, dy: i64) {
        let (w, h) = (self.geometry.width, self.geometry.height);
        crate::map::grid::shift_grid(&mut self.cells, w, h, dx, dy, f32::INFINITY);
    }

    /// The configured lethal threshold.
    pub fn lethal_cost(&self) -> f32 {
        self.lethal
    }
}

/// Cells per block of the whole-grid scans ([`CostGraph::check_costs`],
/// [`CostGraph::differences`]).
const SCAN_BLOCK: usize = 64;

/// A raw cell value the planner accepts: in [0, 1], or NaN for unknown (without branches).
#[inline]
fn valid_raw(raw: f32) -> bool {
    raw.is_nan() | (0.0..=1.0).contains(&raw)
}
