//! Moving a start or goal that lands in an impassable cell to the nearest passable cell,
//! for callers that prefer that to a `NoPath` answer.

use super::{CostGraph, PlanError};

/// The passable cell nearest (Euclidean, in cells) to `cell` within `max_radius` cells
/// (Chebyshev ring bound), `cell` itself when passable. Ties go to the lower cell index.
/// Connectivity to the rest of the map is not considered.
pub fn nearest_free_cell(
    graph: &CostGraph,
    cell: (usize, usize),
    max_radius: usize,
) -> Result<(usize, usize), PlanError> {
    let index = graph.index_of("snap", cell)?;
    if graph.is_passable(index) {
        return Ok(cell);
    }
    let g = graph.geometry();
    let (x, y) = cell;
    let mut best: Option<(usize, usize)> = None; // (squared distance, index)
    for ny in y.saturating_sub(max_radius)..=(y + max_radius).min(g.height - 1) {
        for nx in x.saturating_sub(max_radius)..=(x + max_radius).min(g.width - 1) {
            let n = g.index(nx, ny);
            if !graph.is_passable(n) {
                continue;
            }
            let d2 = nx.abs_diff(x).pow(2) + ny.abs_diff(y).pow(2);
            if best.is_none_or(|(bd, bi)| (d2, n) < (bd, bi)) {
                best = Some((d2, n));
            }
        }
    }
    best.map(|(_, n)| graph.cell_of(n)).ok_or(PlanError::NoFreeCell { x, y, radius: max_radius })
}
