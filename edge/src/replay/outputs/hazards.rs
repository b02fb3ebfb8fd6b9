//! The hazard regions of a final map: per label, the accepted hazard cells, their highest
//! anxiety, centroid and bounding box in world coordinates.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::map::CostMapEngine;

/// One label's cells on the map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HazardRegion {
    pub label: String,
    pub cells: usize,
    /// Highest anxiety level among the cells (0 = seen but not scored).
    pub max_anxiety: u8,
    /// Mean of the cell centres (m).
    pub centroid: [f64; 2],
    /// `[min_x, min_y, max_x, max_y]` of the cell centres (m).
    pub bbox: [f64; 4],
    /// The cell centres (m), row-major order.
    pub cell_centres: Vec<[f64; 2]>,
}

/// Every label with accepted hazard cells, in label order.
pub fn hazard_regions(map: &CostMapEngine) -> Vec<HazardRegion> {
    let g = map.geometry();
    let hazard = map.hazard();
    let mut by_label: BTreeMap<String, HazardRegion> = BTreeMap::new();
    for y in 0..g.height {
        for x in 0..g.width {
            let i = g.index(x, y);
            if !hazard.is_hazard(i) {
                continue;
            }
            let label = map.labels().name(hazard.labels()[i]).unwrap_or("(unlabelled)").to_string();
            let (cx, cy) = g.cell_center(x, y);
            let region = by_label.entry(label.clone()).or_insert_with(|| HazardRegion {
                label,
                cells: 0,
                max_anxiety: 0,
                centroid: [0.0; 2],
                bbox: [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY],
                cell_centres: Vec::new(),
            });
            region.cells += 1;
            region.max_anxiety = region.max_anxiety.max(hazard.level()[i]);
            region.centroid[0] += cx;
            region.centroid[1] += cy;
            region.bbox = [
                region.bbox[0].min(cx),
                region.bbox[1].min(cy),
                region.bbox[2].max(cx),
                region.bbox[3].max(cy),
            ];
            region.cell_centres.push([cx, cy]);
        }
    }
    by_label
        .into_values()
        .map(|mut r| {
            let n = r.cells.max(1) as f64;
            r.centroid = [r.centroid[0] / n, r.centroid[1] / n];
            r
        })
        .collect()
}
