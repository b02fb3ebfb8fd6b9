//! Moving a start or goal that lands in an impassable cell to the nearest passable cell,
//! for callers that prefer that to a `NoPath` answer. One search serves the planner graph
//! and raw cost grids alike.

use super::{CostGraph, PlanError};
use crate::map::GridGeometry;

/// The cell nearest (Euclidean, in cells) to `cell` within `max_radius` cells for which
/// `passable(index)` holds, `cell` itself when passable. Ties go to the lower cell index.
/// Connectivity to the rest of the map is not considered; `cell` must lie in the grid.
pub fn nearest_passable_cell(
    g: &GridGeometry,
    cell: (usize, usize),
    max_radius: usize,
    passable: impl Fn(usize) -> bool,
) -> Option<(usize, usize)> {
    let (x, y) = cell;
    if passable(g.index(x, y)) {
        return Some(cell);
    }
    let reach = max_radius.saturating_mul(max_radius);
    let mut best: Option<(usize, usize)> = None; // (squared distance, index)
    for ny in y.saturating_sub(max_radius)..=(y.saturating_add(max_radius)).min(g.height - 1) {
        for nx in x.saturating_sub(max_radius)..=(x.saturating_add(max_radius)).min(g.width - 1) {
            let d2 = nx.abs_diff(x).pow(2) + ny.abs_diff(y).pow(2);
            if d2 > reach || best.is_some_and(|(bd, _)| bd <= d2) {
                continue;
            }
            let n = g.index(nx, ny);
            if passable(n) {
                best = Some((d2, n));
            }
        }
    }
    best.map(|(_, n)| (n % g.width, n / g.width))
}

/// [`nearest_passable_cell`] on raw costs: a cell is passable when its cost is below
/// `lethal`; NaN (unknown) cells are impassable.
pub fn nearest_cell_below(
    g: &GridGeometry,
    costs: &[f32],
    cell: (usize, usize),
    lethal: f32,
    max_radius: usize,
) -> Option<(usize, usize)> {
    nearest_passable_cell(g, cell, max_radius, |i| costs.get(i).is_some_and(|&c| c < lethal))
}

/// [`nearest_passable_cell`] on the planner's graph (its own passability, unknown cells
/// included as configured).
pub fn nearest_free_cell(
    graph: &CostGraph,
    cell: (usize, usize),
    max_radius: usize,
) -> Result<(usize, usize), PlanError> {
    graph.index_of("snap", cell)?;
    let (x, y) = cell;
    nearest_passable_cell(graph.geometry(), cell, max_radius, |i| graph.is_passable(i))
        .ok_or(PlanError::NoFreeCell { x, y, radius: max_radius })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geometry(width: usize, height: usize) -> GridGeometry {
        GridGeometry { width, height, resolution: 0.05, origin_x: 0.0, origin_y: 0.0 }
    }

    #[test]
    fn nan_cells_are_impassable() {
        let g = geometry(5, 1);
        let costs = [1.0, f32::NAN, 1.0, f32::NAN, 0.2];
        assert_eq!(nearest_cell_below(&g, &costs, (1, 0), 0.99, 4), Some((4, 0)));
        assert_eq!(nearest_cell_below(&g, &costs, (1, 0), 0.99, 2), None);
    }

    #[test]
    fn the_search_is_a_disc_with_ties_to_the_lower_index() {
        let g = geometry(5, 5);
        let mut costs = vec![1.0f32; 25];
        // Corner (4, 4) is sqrt(8) from the centre; outside a radius-2 disc.
        costs[24] = 0.0;
        assert_eq!(nearest_cell_below(&g, &costs, (2, 2), 0.99, 2), None);
        assert_eq!(nearest_cell_below(&g, &costs, (2, 2), 0.99, 3), Some((4, 4)));
        costs[2 * 5 + 3] = 0.0;
        costs[2 * 5 + 1] = 0.0;
        assert_eq!(nearest_cell_below(&g, &costs, (2, 2), 0.99, 2), Some((1, 2)));
        assert_eq!(nearest_cell_below(&g, &costs, (1, 2), 0.99, 0), Some((1, 2)));
    }
}
