//! Hazard regions of the map: 4-connected groups of accepted hazard cells sharing one
//! label, each with its bounding box in world coordinates and its highest anxiety level.
//! One pass over the grid with an explicit stack; at most [`MAX_REGIONS`] are returned.

use crate::map::engine::CostMapEngine;
use crate::map::grid::GridGeometry;
use crate::map::hazard::NO_LABEL;

/// Most regions reported (largest first); the rest are left out.
pub const MAX_REGIONS: usize = 256;

/// One connected group of hazard cells of one label.
#[derive(Debug, Clone, PartialEq)]
pub struct HazardRegion {
    pub label: String,
    /// Highest accepted anxiety level among the cells (0..=3; 0 = not scored yet).
    pub anxiety: u8,
    pub cells: usize,
    /// World corners of the bounding box: lower-left and upper-right cell corners.
    pub min: (f64, f64),
    pub max: (f64, f64),
}

impl HazardRegion {
    /// Centre of the bounding box.
    pub fn center(&self) -> (f64, f64) {
        ((self.min.0 + self.max.0) / 2.0, (self.min.1 + self.max.1) / 2.0)
    }
}

/// The hazard regions of `engine`'s hazard layer.
pub fn hazard_regions(engine: &CostMapEngine) -> Vec<HazardRegion> {
    let layer = engine.hazard();
    let names = engine.labels();
    find_regions(
        engine.geometry(),
        layer.labels(),
        layer.level(),
        |i| layer.is_hazard(i),
        |id| names.name(id).unwrap_or("hazard").to_owned(),
    )
}

/// Regions of cells where `accepted(i)`, grouped by `labels[i]` (cells without a label
/// are skipped); `name` gives a label id's text. Slices shorter than the grid end the
/// scan at their length.
pub fn find_regions(
    grid: &GridGeometry,
    labels: &[u16],
    levels: &[u8],
    accepted: impl Fn(usize) -> bool,
    name: impl Fn(u16) -> String,
) -> Vec<HazardRegion> {
    let (w, h) = (grid.width, grid.height);
    let cells = grid.len().min(labels.len()).min(levels.len());
    let mut seen = vec![false; cells];
    let mut stack = Vec::new();
    let mut regions = Vec::new();
    for start in 0..cells {
        if seen[start] || labels[start] == NO_LABEL || !accepted(start) {
            continue;
        }
        let label = labels[start];
        seen[start] = true;
        stack.push(start);
        let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
        let (mut count, mut anxiety) = (0usize, 0u8);
        while let Some(i) = stack.pop() {
            let (x, y) = (i % w, i / w);
            count += 1;
            anxiety = anxiety.max(levels[i]);
            (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
            let neighbours = [
                (x > 0).then(|| i - 1),
                (x + 1 < w).then_some(i + 1),
                (y > 0).then(|| i - w),
                (y + 1 < h).then_some(i + w),
            ];
            for j in neighbours.into_iter().flatten() {
                if j < cells && !seen[j] && labels[j] == label && accepted(j) {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
        let s = grid.resolution;
        regions.push(HazardRegion {
            label: name(label),
            anxiety,
            cells: count,
            min: (grid.origin_x + x0 as f64 * s, grid.origin_y + y0 as f64 * s),
            max: (grid.origin_x + (x1 + 1) as f64 * s, grid.origin_y + (y1 + 1) as f64 * s),
        });
    }
    regions.sort_by_key(|r| std::cmp::Reverse(r.cells));
    regions.truncate(MAX_REGIONS);
    regions
}
