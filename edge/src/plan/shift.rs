//! Carrying a D* Lite search across a shift of the rolling map window: `g`, `rhs`, the
//! queue and the graph move by the cell offset, cells that leave are dropped and cells that
//! enter arrive as cost changes, so the next `compute` only repairs what the shift touched.

use super::PlanError;
use super::dstar_lite::DStarLite;
use crate::map::grid::shift_grid;

impl DStarLite {
    /// Follows a window shift: new cell `(x, y)` is old cell `(x + dx, y + dy)` (the map
    /// engine's convention) and `costs` is the whole new grid (same layout and values as for
    /// [`DStarLite::new`]). Every cell whose cost differs from the planner's translated copy,
    /// entering cells included, is applied as a change. A start that leaves the window is
    /// clamped to its edge (move it afterwards). Returns how many cells changed cost.
    ///
    /// Errors, with nothing changed: a bad cost grid, or [`PlanError::GoalLeftWindow`] when
    /// the goal is not in the new window; then start a new planner.
    pub fn shift_window(
        &mut self,
        (dx, dy): (i64, i64),
        costs: &[f32],
    ) -> Result<usize, PlanError> {
        let geometry = *self.graph.geometry();
        let (w, h) = (geometry.width, geometry.height);
        if costs.len() != self.graph.len() {
            return Err(PlanError::CostsLength {
                expected: self.graph.len(),
                got: costs.len(),
                width: w,
                height: h,
            });
        }
        let inside = |x: i64, y: i64| x >= 0 && y >= 0 && x < w as i64 && y < h as i64;
        let (gx, gy) = self.graph.cell_of(self.goal);
        let goal = (gx as i64 - dx, gy as i64 - dy);
        if !inside(goal.0, goal.1) {
            return Err(PlanError::GoalLeftWindow { dx, dy, width: w, height: h });
        }
        // Diff against the translated copy before touching anything, so a bad value leaves
        // the planner as it was.
        let mut changes = Vec::new();
        for y in 0..h {
            let (oy, row) = (y as i64 + dy, y * w);
            for x in 0..w {
                let index = row + x;
                let value = self.graph.effective_cost(index, costs[index])?;
                let ox = x as i64 + dx;
                let old = if inside(ox, oy) {
                    self.graph.effective(oy as usize * w + ox as usize)
                } else {
                    f32::INFINITY
                };
                if value != old {
                    changes.push((index, value));
                }
            }
        }
        if (dx, dy) == (0, 0) {
            self.apply_effective(&changes);
            return Ok(changes.len());
        }
        self.sync_key_modifier();
        self.bounds.invalidate();
        // Leaving cells become impassable first, so the cells that stay stop relying on
        // them; only reached cells (finite g) can be relied on.
        let leaving: Vec<(usize, f32)> = (0..self.graph.len())
            .filter(|&i| self.g[i].is_finite() && i != self.goal)
            .filter(|&i| {
                let (x, y) = self.graph.cell_of(i);
                !inside(x as i64 - dx, y as i64 - dy)
            })
            .map(|i| (i, f32::INFINITY))
            .collect();
        // Removals at the window's edge are not rises on the route: the fresh-search rule
        // ignores them.
        let rises = self.rises.len();
        self.apply_effective(&leaving);
        self.rises.truncate(rises);

        shift_grid(&mut self.g, w, h, dx, dy, f64::INFINITY);
        shift_grid(&mut self.rhs, w, h, dx, dy, f64::INFINITY);
        self.graph.translate(dx, dy);
        self.queue.remap(|i| {
            let (x, y) = (i % w, i / w);
            let (nx, ny) = (x as i64 - dx, y as i64 - dy);
            inside(nx, ny).then(|| ny as usize * w + nx as usize)
        });
        self.goal = goal.1 as usize * w + goal.0 as usize;

        // The start keeps its place in the world; when that is outside the window it is
        // clamped, and k_m grows by the heuristic step so queued keys stay lower bounds.
        let (sx, sy) = self.start_xy;
        let virtual_start = (sx as i64 - dx, sy as i64 - dy);
        let clamped = (
            virtual_start.0.clamp(0, w as i64 - 1) as usize,
            virtual_start.1.clamp(0, h as i64 - 1) as usize,
        );
        self.km += self.graph.octile(
            (virtual_start.0 - clamped.0 as i64).unsigned_abs() as usize,
            (virtual_start.1 - clamped.1 as i64).unsigned_abs() as usize,
        );
        self.start = clamped.1 * w + clamped.0;
        self.start_xy = clamped;
        self.last_start = self.start;
        self.outcome = None;

        let mut next = geometry;
        next.origin_x += dx as f64 * geometry.resolution;
        next.origin_y += dy as f64 * geometry.resolution;
        self.graph.set_geometry(next);
        self.apply_effective(&changes);
        Ok(changes.len())
    }
}
