//! The published cost map's OccupancyGrid values, kept between frames and refreshed only
//! over the cells the map reports as changed, so a frame's cost map costs a copy rather
//! than a pass over the whole window.

use crate::map::export::occupancy_value;
use crate::map::grid::shift_grid;
use crate::map::{CellRect, CostMapEngine, DirtyCells};

/// OccupancyGrid values of one map's window (row-major), as `to_occupancy_grid` gives them.
#[derive(Debug, Clone, Default)]
pub struct OccupancyCache {
    values: Vec<i8>,
}

impl OccupancyCache {
    /// Moves the values with the window's shift and recomputes them inside the changed
    /// rectangles (what the map reports since the last refresh); a window of another size
    /// is recomputed whole.
    pub fn refresh(&mut self, engine: &CostMapEngine, changed: &DirtyCells) {
        let geometry = engine.geometry();
        let (w, h) = (geometry.width, geometry.height);
        if self.values.len() != geometry.len() {
            self.values = vec![-1; geometry.len()];
            self.refresh_rect(engine, geometry.full_rect());
            return;
        }
        let (dx, dy) = changed.shift;
        if (dx, dy) != (0, 0) {
            shift_grid(&mut self.values, w, h, dx, dy, -1);
        }
        for &rect in &changed.rects {
            self.refresh_rect(engine, rect);
        }
    }

    fn refresh_rect(&mut self, engine: &CostMapEngine, rect: CellRect) {
        let geometry = engine.geometry();
        let (x1, y1) = (rect.x1.min(geometry.width), rect.y1.min(geometry.height));
        let fused = engine.fused();
        for y in rect.y0..y1 {
            let start = y * geometry.width + rect.x0.min(x1);
            let end = y * geometry.width + x1;
            for (i, value) in (start..end).zip(&mut self.values[start..end]) {
                *value = occupancy_value(fused[i], engine.known(i));
            }
        }
    }

    /// The values as of the last refresh.
    pub fn values(&self) -> &[i8] {
        &self.values
    }
}
