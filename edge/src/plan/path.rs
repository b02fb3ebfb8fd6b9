//! Helpers on extracted paths: their summed edge cost on a graph and their conversion to
//! world coordinates of the cell centres.

use super::CostGraph;
use crate::map::GridGeometry;

/// Summed edge cost of a path of cells on `graph`; `None` when two consecutive cells are
/// not neighbours or a step is refused (blocked cell, corner rule).
pub fn path_cost(graph: &CostGraph, path: &[(usize, usize)]) -> Option<f64> {
    let mut total = 0.0;
    let mut previous: Option<usize> = None;
    for &cell in path {
        let index = graph.index_of("path", cell).ok()?;
        if let Some(p) = previous {
            let c = graph.edge_cost(p, index)?;
            if !c.is_finite() {
                return None;
            }
            total += c;
        }
        previous = Some(index);
    }
    Some(total)
}

/// World coordinates of the centres of the path's cells.
pub fn path_to_world(geometry: &GridGeometry, path: &[(usize, usize)]) -> Vec<(f64, f64)> {
    path.iter().map(|&(x, y)| geometry.cell_center(x, y)).collect()
}
