//! Carrying a D* Lite search across a shift of the rolling map window: `g`, `rhs`, the
//! queue and the graph move by the cell offset, cells that leave are dropped and cells that
//! enter arrive as cost changes, so the next `compute` only repairs what the shift touched.

use super::PlanError;
use super::dstar_lite::DStarLite;
use super::values::Values;
use crate::map::grid::shift_rows_into;

/// Share of the rows of the shifted values that the helper thread copies: this thread
/// first translates the graph and the queue and diffs the costs, about a third of the work.
const HELPER_ROWS_NUM: usize = 3;
const HELPER_ROWS_DEN: usize = 4;

/// A half-open rectangle of cells `[x0, x1) x [y0, y1)`.
#[derive(Debug, Clone, Copy)]
struct Rect {
    x0: usize,
    x1: usize,
    y0: usize,
    y1: usize,
}

impl Rect {
    /// The cells of a `w` x `h` grid that a shift by `(dx, dy)` keeps, in the coordinates
    /// before the shift; `None` when it keeps none.
    fn kept(w: usize, h: usize, dx: i64, dy: i64) -> Option<Rect> {
        let span = |n: usize, d: i64| {
            let n = n as i64;
            let (a, b) = (d.max(0), (n + d).min(n));
            (a < b).then_some((a as usize, b as usize))
        };
        let ((x0, x1), (y0, y1)) = (span(w, dx)?, span(h, dy)?);
        Some(Rect { x0, x1, y0, y1 })
    }

    /// The rectangle translated by `(-dx, -dy)` (its place after the shift).
    fn moved(self, dx: i64, dy: i64) -> Rect {
        let m = |v: usize, d: i64| (v as i64 - d) as usize;
        Rect { x0: m(self.x0, dx), x1: m(self.x1, dx), y0: m(self.y0, dy), y1: m(self.y1, dy) }
    }

    /// Chebyshev distance from `(x, y)` to the rectangle (0 inside).
    #[inline]
    fn distance(&self, x: usize, y: usize) -> usize {
        let gap = |v: usize, a: usize, b: usize| {
            if v < a {
                a - v
            } else if v >= b {
                v + 1 - b
            } else {
                0
            }
        };
        gap(x, self.x0, self.x1).max(gap(y, self.y0, self.y1))
    }

    /// Cells outside the rectangle at Chebyshev distance 1 from it, inside a `w` x `h` grid.
    fn ring(&self, w: usize, h: usize) -> impl Iterator<Item = (usize, usize)> + use<> {
        let r = *self;
        let (ys, ye) = (r.y0.saturating_sub(1), (r.y1 + 1).min(h));
        let (xs, xe) = (r.x0.saturating_sub(1), (r.x1 + 1).min(w));
        (ys..ye).flat_map(move |y| {
            let inner = (r.y0..r.y1).contains(&y);
            (xs..xe).filter(move |&x| !(inner && (r.x0..r.x1).contains(&x))).map(move |x| (x, y))
        })
    }
}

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
        let kept = Rect::kept(w, h, dx, dy).filter(|_| inside(goal.0, goal.1));
        let Some(kept) = kept else {
            return Err(PlanError::GoalLeftWindow { dx, dy, width: w, height: h });
        };
        // Check every value before touching anything, so a bad one leaves the planner as
        // it was.
        self.graph.check_costs(costs)?;
        if (dx, dy) == (0, 0) {
            let changes = self.diff(costs, |_| true);
            self.apply_effective(&changes);
            return Ok(changes.len());
        }
        self.sync_key_modifier();
        self.bounds.invalidate();
        self.potential.invalidate();
        // Leaving cells next to the kept ones become impassable first, so the kept cells
        // stop relying on them (cells further out are no neighbours of kept ones and are
        // dropped as they are); only reached cells (finite g) can be relied on.
        let leaving: Vec<(usize, f32)> = kept
            .ring(w, h)
            .map(|(x, y)| y * w + x)
            .filter(|&i| self.values[i].g.is_finite())
            .map(|i| (i, f32::INFINITY))
            .collect();
        // Removals at the window's edge are not rises on the route: the fresh-search rule
        // ignores them.
        let rises = self.rises.len();
        self.apply_effective(&leaving);
        self.rises.truncate(rises);

        // The values (the larger half of the state) are copied, shifted, into the spare
        // buffer: most rows on a scoped helper thread while this one translates the graph
        // and the queue and diffs the new costs (none of which reads the values), the rest
        // on this one after that. The copies are memory-bound.
        let goal_index = goal.1 as usize * w + goal.0 as usize;
        let old = std::mem::take(&mut self.values);
        let mut new = std::mem::take(&mut self.spare);
        // A planner made by `new` has a spare of the same size; keep that true anyway.
        new.resize(old.len(), Values::UNREACHED);
        let helper_rows = h * HELPER_ROWS_NUM / HELPER_ROWS_DEN;
        let (head, tail) = new.split_at_mut(helper_rows * w);
        let changes = std::thread::scope(|scope| {
            let src = &old;
            scope.spawn(move || {
                shift_rows_into(src, head, 0, (w, h), (dx, dy), Values::UNREACHED);
            });
            self.translate_graph_and_queue((dx, dy), goal_index);
            // Entering cells (impassable after the translation) more than two cells from the
            // kept ones have no reached cell in their 5x5 block: they only update the graph.
            let kept = kept.moved(dx, dy);
            let mut direct = 0;
            let changes = self.diff(costs, |i| {
                let near = kept.distance(i % w, i / w) <= 2;
                direct += usize::from(!near);
                near
            });
            shift_rows_into(src, tail, helper_rows, (w, h), (dx, dy), Values::UNREACHED);
            (changes, direct)
        });
        self.values = new;
        self.spare = old;
        let (changes, direct) = changes;
        self.apply_effective(&changes);
        Ok(changes.len() + direct)
    }

    /// The part of a shift by `(dx, dy)` that does not touch `g` and `rhs`: the graph, the
    /// queue, the goal (now at `goal`), the start, `k_m` and the geometry.
    fn translate_graph_and_queue(&mut self, (dx, dy): (i64, i64), goal: usize) {
        let geometry = *self.graph.geometry();
        let (w, h) = (geometry.width, geometry.height);
        let inside = |x: i64, y: i64| x >= 0 && y >= 0 && x < w as i64 && y < h as i64;
        // A cell's index after the shift, `None` when it leaves the window.
        let moved = |i: usize| {
            let (x, y) = (i % w, i / w);
            let (nx, ny) = (x as i64 - dx, y as i64 - dy);
            inside(nx, ny).then(|| ny as usize * w + nx as usize)
        };
        self.graph.translate(dx, dy);
        self.queue.remap(moved);
        self.goal = goal;
        // Kept cells all move by the same index offset, so the route stays sorted.
        let move_cells = |cells: &mut Vec<u32>| {
            cells.retain_mut(|c| match moved(*c as usize) {
                Some(n) => {
                    *c = n as u32;
                    true
                }
                None => false,
            })
        };
        move_cells(&mut self.route);
        move_cells(&mut self.raised);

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
    }

    /// The cells whose effective cost in `costs` (already checked) differs from the graph's.
    /// Those `through` accepts are returned; the others are set in the graph at once.
    fn diff(&mut self, costs: &[f32], mut through: impl FnMut(usize) -> bool) -> Vec<(usize, f32)> {
        let mut changes = Vec::new();
        for (index, value) in self.graph.differences(costs) {
            if through(index) {
                changes.push((index, value));
            } else {
                self.graph.set_effective(index, value);
            }
        }
        changes
    }
}
