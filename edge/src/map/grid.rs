//! Grid geometry shared by every layer: resolution, size, world origin, and the
//! conversions between world metres and cell indices (row-major, x fastest).

use serde::{Deserialize, Serialize};

/// A dense per-cell array with every element written now, so its memory is mapped at
/// construction rather than on first use in the middle of a frame (a zeroed `vec!` is
/// mapped lazily by the allocator and faults page by page when first written).
pub fn dense<T: Copy>(cells: usize, value: T) -> Vec<T> {
    let mut v = Vec::with_capacity(cells);
    v.resize(cells, value);
    std::hint::black_box(v.as_mut_slice());
    v
}

/// A rectangle of cells, half-open: `x0 <= x < x1`, `y0 <= y < y1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct CellRect {
    pub x0: usize,
    pub y0: usize,
    pub x1: usize,
    pub y1: usize,
}

impl CellRect {
    pub fn new(x0: usize, y0: usize, x1: usize, y1: usize) -> Self {
        Self { x0, y0, x1, y1 }
    }

    pub fn is_empty(&self) -> bool {
        self.x0 >= self.x1 || self.y0 >= self.y1
    }

    pub fn width(&self) -> usize {
        self.x1.saturating_sub(self.x0)
    }

    pub fn height(&self) -> usize {
        self.y1.saturating_sub(self.y0)
    }

    pub fn area(&self) -> usize {
        self.width() * self.height()
    }

    /// Smallest rectangle holding both; an empty side is ignored.
    pub fn union(&self, other: &CellRect) -> CellRect {
        if self.is_empty() {
            return *other;
        }
        if other.is_empty() {
            return *self;
        }
        CellRect {
            x0: self.x0.min(other.x0),
            y0: self.y0.min(other.y0),
            x1: self.x1.max(other.x1),
            y1: self.y1.max(other.y1),
        }
    }

    /// Grows the rectangle by `margin` cells on every side, clipped to `width x height`.
    pub fn expand(&self, margin: usize, width: usize, height: usize) -> CellRect {
        if self.is_empty() {
            return *self;
        }
        CellRect {
            x0: self.x0.saturating_sub(margin),
            y0: self.y0.saturating_sub(margin),
            x1: (self.x1 + margin).min(width),
            y1: (self.y1 + margin).min(height),
        }
    }

    /// Grows the rectangle to include cell `(x, y)`.
    pub fn include(&mut self, x: usize, y: usize) {
        if self.is_empty() {
            *self = CellRect::new(x, y, x + 1, y + 1);
        } else {
            self.x0 = self.x0.min(x);
            self.y0 = self.y0.min(y);
            self.x1 = self.x1.max(x + 1);
            self.y1 = self.y1.max(y + 1);
        }
    }
}

/// Size, resolution and placement of a grid in the world frame.
///
/// Cell `(x, y)` covers world `[origin_x + x*s, origin_x + (x+1)*s) x [origin_y + y*s, ...)`;
/// storage is row-major with `index = y * width + x`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GridGeometry {
    pub width: usize,
    pub height: usize,
    /// Metres per cell.
    pub resolution: f64,
    /// World x of the outer corner of cell (0, 0).
    pub origin_x: f64,
    /// World y of the outer corner of cell (0, 0).
    pub origin_y: f64,
}

impl GridGeometry {
    pub fn new(width: usize, height: usize, resolution: f64, origin_x: f64, origin_y: f64) -> Self {
        Self { width, height, resolution, origin_x, origin_y }
    }

    /// A grid of `width x height` cells centred on world point `(cx, cy)`.
    pub fn centered(width: usize, height: usize, resolution: f64, cx: f64, cy: f64) -> Self {
        let origin_x = cx - width as f64 * resolution / 2.0;
        let origin_y = cy - height as f64 * resolution / 2.0;
        Self { width, height, resolution, origin_x, origin_y }
    }

    pub fn len(&self) -> usize {
        self.width * self.height
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn index(&self, x: usize, y: usize) -> usize {
        y * self.width + x
    }

    pub fn full_rect(&self) -> CellRect {
        CellRect::new(0, 0, self.width, self.height)
    }

    /// Cell holding world point `(wx, wy)`, or `None` outside the grid or for non-finite input.
    pub fn world_to_cell(&self, wx: f64, wy: f64) -> Option<(usize, usize)> {
        let (fx, fy) = self.world_to_cell_f(wx, wy);
        if !(fx >= 0.0 && fy >= 0.0) {
            return None;
        }
        let (x, y) = (fx as usize, fy as usize);
        (x < self.width && y < self.height).then_some((x, y))
    }

    /// Continuous cell coordinates of a world point (cell (0,0) spans [0,1) x [0,1)).
    pub fn world_to_cell_f(&self, wx: f64, wy: f64) -> (f64, f64) {
        ((wx - self.origin_x) / self.resolution, (wy - self.origin_y) / self.resolution)
    }

    /// World coordinates of the centre of cell `(x, y)`.
    pub fn cell_center(&self, x: usize, y: usize) -> (f64, f64) {
        (
            self.origin_x + (x as f64 + 0.5) * self.resolution,
            self.origin_y + (y as f64 + 0.5) * self.resolution,
        )
    }
}

/// Moves a row-major grid so that new `(x, y)` holds old `(x + dx, y + dy)`: one
/// memmove of the whole array by `dy * w + dx`, then the cells that came from outside
/// the window (exposed rows and columns) are filled.
pub fn shift_grid<T: Copy>(data: &mut [T], w: usize, h: usize, dx: i64, dy: i64, fill: T) {
    let (wi, hi) = (w as i64, h as i64);
    if dx.abs() >= wi || dy.abs() >= hi {
        data.fill(fill);
        return;
    }
    let n = data.len() as i64;
    let k = dy * wi + dx;
    if k > 0 {
        data.copy_within(k as usize.., 0);
    } else if k < 0 {
        data.copy_within(..(n + k) as usize, (-k) as usize);
    }
    if dy > 0 {
        data[((hi - dy) * wi) as usize..].fill(fill);
    } else if dy < 0 {
        data[..((-dy) * wi) as usize].fill(fill);
    }
    if dx != 0 {
        let (x0, x1) = if dx > 0 { (wi - dx, wi) } else { (0, -dx) };
        for row in data.chunks_exact_mut(w) {
            row[x0 as usize..x1 as usize].fill(fill);
        }
    }
}

/// [`shift_grid`] for a grid whose cells outside the index span `lo..hi` all hold `fill`:
/// only the span moves, the cells it leaves and the exposed ones inside its new place are
/// filled, and the result is the same. `grid` is `(w, h, dx, dy)`. Returns the new span.
pub fn shift_span<T: Copy>(
    data: &mut [T],
    (w, h, dx, dy): (usize, usize, i64, i64),
    fill: T,
    (lo, hi): (usize, usize),
) -> (usize, usize) {
    let (wi, hi_rows, n) = (w as i64, h as i64, data.len() as i64);
    let hi = hi.min(data.len());
    if lo >= hi {
        return (0, 0);
    }
    if dx.abs() >= wi || dy.abs() >= hi_rows {
        data[lo..hi].fill(fill);
        return (0, 0);
    }
    // New cell p holds old cell p + k: the span lands on [dlo, dhi).
    let k = dy * wi + dx;
    let dlo = (lo as i64 - k).clamp(0, n) as usize;
    let dhi = (hi as i64 - k).clamp(0, n) as usize;
    if dlo < dhi {
        data.copy_within((dlo as i64 + k) as usize..(dhi as i64 + k) as usize, dlo);
    }
    // What the span held outside its new place goes back to the fill.
    data[lo..hi.min(dlo).max(lo)].fill(fill);
    data[dhi.max(lo).min(hi)..hi].fill(fill);
    if dlo >= dhi {
        return (0, 0);
    }
    // Exposed rows and columns hold fill everywhere outside [dlo, dhi) already.
    let exposed_rows =
        if dy > 0 { ((hi_rows - dy) * wi) as usize..data.len() } else { 0..((-dy) * wi) as usize };
    let (a, b) = (exposed_rows.start.max(dlo), exposed_rows.end.min(dhi));
    if a < b {
        data[a..b].fill(fill);
    }
    if dx != 0 {
        let (x0, x1) = if dx > 0 { ((wi - dx) as usize, w) } else { (0, (-dx) as usize) };
        for y in dlo / w..=(dhi - 1) / w {
            data[y * w + x0..y * w + x1].fill(fill);
        }
    }
    (dlo, dhi)
}

/// Writes rows `first_row..` of a shifted copy of `src` into `rows` (whole rows of a grid
/// `w` wide and `h` high): new `(x, y)` holds old `(x + dx, y + dy)`, `fill` where that is
/// outside the grid. Disjoint row ranges of one copy can be written on different threads.
pub fn shift_rows_into<T: Copy>(
    src: &[T],
    rows: &mut [T],
    first_row: usize,
    (w, h): (usize, usize),
    (dx, dy): (i64, i64),
    fill: T,
) {
    let (wi, hi) = (w as i64, h as i64);
    // Columns of a new row that come from inside the old one.
    let x0 = (-dx).clamp(0, wi) as usize;
    let x1 = (wi - dx).clamp(0, wi) as usize;
    for (k, row) in rows.chunks_exact_mut(w).enumerate() {
        let sy = (first_row + k) as i64 + dy;
        if !(0..hi).contains(&sy) || x0 >= x1 {
            row.fill(fill);
            continue;
        }
        let from = sy as usize * w;
        let sx0 = (x0 as i64 + dx) as usize;
        row[..x0].fill(fill);
        row[x0..x1].copy_from_slice(&src[from + sx0..from + sx0 + (x1 - x0)]);
        row[x1..].fill(fill);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn world_cell_round_trip_hits_cell_centres() {
        let g = GridGeometry::new(40, 30, 0.05, -1.0, 2.0);
        for y in 0..g.height {
            for x in 0..g.width {
                let (wx, wy) = g.cell_center(x, y);
                assert_eq!(g.world_to_cell(wx, wy), Some((x, y)));
            }
        }
        assert_eq!(g.world_to_cell(-1.0001, 2.5), None);
        assert_eq!(g.world_to_cell(-1.0 + 40.0 * 0.05, 2.5), None);
        assert_eq!(g.world_to_cell(f64::NAN, 2.5), None);
        assert_eq!(g.world_to_cell(-1.0, 2.0), Some((0, 0)));
    }

    #[test]
    fn rect_union_and_expand_clip() {
        let a = CellRect::new(2, 2, 4, 4);
        let b = CellRect::new(10, 1, 11, 3);
        assert_eq!(a.union(&b), CellRect::new(2, 1, 11, 4));
        assert_eq!(a.expand(5, 8, 100), CellRect::new(0, 0, 8, 9));
        assert_eq!(CellRect::default().union(&a), a);
    }

    #[test]
    fn a_span_shift_is_the_whole_grid_shift_when_the_rest_is_fill() {
        let (w, h) = (7usize, 5usize);
        let n = w * h;
        for dx in -8..=8i64 {
            for dy in -6..=6i64 {
                for (lo, hi) in [(0, n), (3, 4), (8, 23), (0, 1), (n - 1, n), (12, 12)] {
                    let old: Vec<i32> = (0..n as i32)
                        .map(|i| if (lo..hi).contains(&(i as usize)) { i } else { -1 })
                        .collect();
                    let mut whole = old.clone();
                    shift_grid(&mut whole, w, h, dx, dy, -1);
                    let mut span = old.clone();
                    let (a, b) = shift_span(&mut span, (w, h, dx, dy), -1, (lo, hi));
                    assert_eq!(span, whole, "dx {dx} dy {dy} span {lo}..{hi}");
                    for (i, v) in span.iter().enumerate() {
                        assert!(*v == -1 || (a..b).contains(&i), "cell {i} outside the new span");
                    }
                }
            }
        }
    }

    #[test]
    fn shift_grid_matches_direct_indexing() {
        let (w, h) = (7usize, 5usize);
        for dx in -8..=8i64 {
            for dy in -6..=6i64 {
                let old: Vec<i32> = (0..(w * h) as i32).collect();
                let mut new = old.clone();
                shift_grid(&mut new, w, h, dx, dy, -1);
                // The same copy written in two row ranges into another buffer.
                for split in [0, 2, h] {
                    let mut copy = vec![7; w * h];
                    let (head, tail) = copy.split_at_mut(split * w);
                    shift_rows_into(&old, head, 0, (w, h), (dx, dy), -1);
                    shift_rows_into(&old, tail, split, (w, h), (dx, dy), -1);
                    assert_eq!(copy, new, "dx {dx} dy {dy} split at row {split}");
                }
                for y in 0..h as i64 {
                    for x in 0..w as i64 {
                        let (sx, sy) = (x + dx, y + dy);
                        let expect = if sx >= 0 && sy >= 0 && sx < w as i64 && sy < h as i64 {
                            old[(sy * w as i64 + sx) as usize]
                        } else {
                            -1
                        };
                        assert_eq!(
                            new[(y * w as i64 + x) as usize],
                            expect,
                            "dx {dx} dy {dy} at {x},{y}"
                        );
                    }
                }
            }
        }
    }
}
