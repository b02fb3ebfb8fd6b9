//! The coarse grid of the global layer: world-fixed cells, each holding the max of the
//! rolling window's planning cost over the window cells whose centres fall in it, NaN for
//! a cell the window never covered with a known cell.

use crate::map::{CellRect, GridGeometry};

/// A world-fixed coarse cost grid fed by the rolling window (max-pooling).
#[derive(Debug, Clone)]
pub struct CoarseGrid {
    geometry: GridGeometry,
    /// Pooled cost per coarse cell; NaN = never seen.
    costs: Vec<f32>,
    /// Scratch of one [`absorb`](Self::absorb): pooled max and "any known cell" per
    /// touched coarse cell.
    pooled: Vec<f32>,
    seen: Vec<bool>,
    columns: Vec<Option<usize>>,
}

impl CoarseGrid {
    /// A `side x side` grid of `resolution` m cells centred on world `(cx, cy)`, every cell
    /// unknown.
    pub fn new(side: usize, resolution: f64, cx: f64, cy: f64) -> Self {
        let geometry = GridGeometry::centered(side, side, resolution, cx, cy);
        Self {
            geometry,
            costs: vec![f32::NAN; geometry.len()],
            pooled: Vec::new(),
            seen: Vec::new(),
            columns: Vec::new(),
        }
    }

    pub fn geometry(&self) -> &GridGeometry {
        &self.geometry
    }

    /// Pooled cost per cell (row-major), NaN where never seen.
    pub fn costs(&self) -> &[f32] {
        &self.costs
    }

    /// The pooled cost of coarse cell `(x, y)`; `None` outside the grid.
    pub fn cost(&self, x: usize, y: usize) -> Option<f32> {
        (x < self.geometry.width && y < self.geometry.height)
            .then(|| self.costs[self.geometry.index(x, y)])
    }

    /// Takes in the window's planning costs. A coarse cell gets the max of the planning cost
    /// over the window cells whose centres it holds, when at least one of them is known
    /// (`known(index)`). A cell the window covers whole takes that max; one it covers in
    /// part keeps the larger of its old value and the max (it may hold cost the window no
    /// longer shows); a cell with no known window cell keeps its value. `planning` must
    /// have the window's length; a mismatch leaves the grid unchanged.
    pub fn absorb(
        &mut self,
        window: &GridGeometry,
        planning: &[f32],
        known: impl Fn(usize) -> bool,
    ) {
        self.absorb_rect(window, planning, known, window.full_rect());
    }

    /// [`absorb`](Self::absorb) for the coarse cells holding a window cell of `changed`
    /// only, each pooled over all its window cells: the same result as a whole absorb when
    /// the window cells outside `changed` hold what they held at the last absorb (moved
    /// with the window, if it moved). Coarse cells those cells alone cover keep their
    /// values: a whole absorb would give them the same pooled max, or the max of their
    /// value and a smaller one where the window now covers them in part.
    pub fn absorb_changed(
        &mut self,
        window: &GridGeometry,
        planning: &[f32],
        known: impl Fn(usize) -> bool,
        changed: &[CellRect],
    ) {
        for &rect in changed {
            self.absorb_rect(window, planning, &known, rect);
        }
    }

    fn absorb_rect(
        &mut self,
        window: &GridGeometry,
        planning: &[f32],
        known: impl Fn(usize) -> bool,
        changed: CellRect,
    ) {
        let Some(span) = self.pool(window, planning, known, changed) else { return };
        let g = self.geometry;
        // A coarse cell is covered whole when its square lies inside the window's.
        let eps = 1e-9 * g.resolution.max(window.resolution);
        let wx1 = window.origin_x + window.width as f64 * window.resolution;
        let wy1 = window.origin_y + window.height as f64 * window.resolution;
        let whole = |c: usize, origin: f64, w0: f64, w1: f64| {
            let lo = origin + c as f64 * g.resolution;
            lo >= w0 - eps && lo + g.resolution <= w1 + eps
        };
        for cy in span.y0..=span.y1 {
            let whole_y = whole(cy, g.origin_y, window.origin_y, wy1);
            for cx in span.x0..=span.x1 {
                let t = span.touched(cx, cy);
                if !self.seen[t] {
                    continue;
                }
                let pooled = self.pooled[t];
                let cell = &mut self.costs[cy * g.width + cx];
                *cell = if (whole_y && whole(cx, g.origin_x, window.origin_x, wx1)) || cell.is_nan()
                {
                    pooled
                } else {
                    cell.max(pooled)
                };
            }
        }
    }

    /// Fills the cells still unknown from another grid's costs (a prior map's planning
    /// cost), pooled as [`absorb`](Self::absorb) pools a window; cells already known keep
    /// their value, so what the window has shown wins over the prior.
    pub fn seed(&mut self, source: &GridGeometry, costs: &[f32], known: impl Fn(usize) -> bool) {
        let Some(span) = self.pool(source, costs, known, source.full_rect()) else { return };
        let width = self.geometry.width;
        for cy in span.y0..=span.y1 {
            for cx in span.x0..=span.x1 {
                let t = span.touched(cx, cy);
                let cell = &mut self.costs[cy * width + cx];
                if self.seen[t] && cell.is_nan() {
                    *cell = self.pooled[t];
                }
            }
        }
    }

    /// Pools `planning` into the scratch (`pooled`, `seen`) over the coarse cells holding
    /// the centre of a window cell in `changed`, each over all the window cells it holds,
    /// returning the touched span; `None` when nothing is touched or the lengths disagree.
    fn pool(
        &mut self,
        window: &GridGeometry,
        planning: &[f32],
        known: impl Fn(usize) -> bool,
        changed: CellRect,
    ) -> Option<Span> {
        if planning.len() != window.len() || window.is_empty() {
            return None;
        }
        let g = self.geometry;
        let coarse_of = |centre: f64, origin: f64, cells: usize| {
            let f = ((centre - origin) / g.resolution).floor();
            (f >= 0.0 && f < cells as f64).then_some(f as usize)
        };
        self.columns.clear();
        self.columns.extend(
            (0..window.width).map(|x| coarse_of(window.cell_center(x, 0).0, g.origin_x, g.width)),
        );
        let rows: Vec<Option<usize>> = (0..window.height)
            .map(|y| coarse_of(window.cell_center(0, y).1, g.origin_y, g.height))
            .collect();
        let range = |v: &[Option<usize>]| {
            let mut it = v.iter().flatten();
            let first = it.next().copied()?;
            Some(it.fold((first, first), |(lo, hi), &c| (lo.min(c), hi.max(c))))
        };
        let (cx1, cy1) = (changed.x1.min(window.width), changed.y1.min(window.height));
        if changed.x0 >= cx1 || changed.y0 >= cy1 {
            return None;
        }
        let ((x0, x1), (y0, y1)) =
            (range(&self.columns[changed.x0..cx1])?, range(&rows[changed.y0..cy1])?);
        // Window cells pool into a coarse cell of the span: the coarse index grows with the
        // cell index, so they form one run per axis.
        let run = |v: &[Option<usize>], lo: usize, hi: usize| {
            let inside = |c: &Option<usize>| c.is_some_and(|c| (lo..=hi).contains(&c));
            let first = v.iter().position(inside).unwrap_or(v.len());
            let end = v.iter().rposition(inside).map_or(first, |last| last + 1);
            first..end
        };
        let (fine_x, fine_y) = (run(&self.columns, x0, x1), run(&rows, y0, y1));
        let span = Span { x0, x1, y0, y1 };
        let tw = span.width();
        let touched = tw * (y1 - y0 + 1);
        self.pooled.clear();
        self.pooled.resize(touched, 0.0);
        self.seen.clear();
        self.seen.resize(touched, false);
        for y in fine_y {
            let Some(cy) = rows[y] else { continue };
            let base = (cy - y0) * tw;
            let fine_row = y * window.width;
            for x in fine_x.clone() {
                let Some(cx) = self.columns[x] else { continue };
                let t = base + (cx - x0);
                let i = fine_row + x;
                let c = planning[i];
                if c > self.pooled[t] {
                    self.pooled[t] = c;
                }
                if !self.seen[t] && known(i) {
                    self.seen[t] = true;
                }
            }
        }
        Some(span)
    }
}

/// The coarse cells one pooling touched (inclusive bounds).
#[derive(Debug, Clone, Copy)]
struct Span {
    x0: usize,
    x1: usize,
    y0: usize,
    y1: usize,
}

impl Span {
    fn width(&self) -> usize {
        self.x1 - self.x0 + 1
    }

    /// Index of coarse cell `(cx, cy)` in the pooling scratch.
    fn touched(&self, cx: usize, cy: usize) -> usize {
        (cy - self.y0) * self.width() + (cx - self.x0)
    }
}
