//! What a map changed since a consumer last looked: a few rectangles of cells whose fused
//! cost, planning cost or known state may differ, and the window shift in between, so a
//! consumer keeping a copy (the published cost map, the coarse route grid) moves it and
//! refreshes only those cells.

use super::grid::CellRect;

/// More rectangles than this are merged into their bounding box.
const MAX_RECTS: usize = 12;

/// Changed cells since the last take, in the window's current cell coordinates.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct DirtyCells {
    /// Window shift `(dx, dy)` since the last take (new cell `(x, y)` = old `(x + dx, y + dy)`);
    /// a copy of the old window moves by it before the rectangles are refreshed.
    pub shift: (i64, i64),
    /// Rectangles holding every changed cell; cells outside them are unchanged, or only
    /// moved by `shift`.
    pub rects: Vec<CellRect>,
}

impl DirtyCells {
    /// Every cell of a `w x h` window.
    pub fn whole(w: usize, h: usize) -> Self {
        Self { shift: (0, 0), rects: vec![CellRect::new(0, 0, w, h)] }
    }

    /// Adds a rectangle of changed cells.
    pub fn add(&mut self, rect: CellRect) {
        if rect.is_empty() || self.rects.iter().any(|r| contains(r, &rect)) {
            return;
        }
        self.rects.retain(|r| !contains(&rect, r));
        self.rects.push(rect);
        if self.rects.len() > MAX_RECTS {
            let merged = self.rects.iter().fold(CellRect::default(), |a, r| a.union(r));
            self.rects = vec![merged];
        }
    }

    /// Follows a window shift: the rectangles move with their cells (the parts that leave
    /// are dropped) and the shift accumulates.
    pub fn shift(&mut self, dx: i64, dy: i64, w: usize, h: usize) {
        self.shift = (self.shift.0 + dx, self.shift.1 + dy);
        let clip = |v: i64, max: usize| v.clamp(0, max as i64) as usize;
        let moved = self.rects.iter().map(|r| {
            CellRect::new(
                clip(r.x0 as i64 - dx, w),
                clip(r.y0 as i64 - dy, h),
                clip(r.x1 as i64 - dx, w),
                clip(r.y1 as i64 - dy, h),
            )
        });
        self.rects = moved.filter(|r| !r.is_empty()).collect();
    }

    pub fn is_empty(&self) -> bool {
        self.shift == (0, 0) && self.rects.is_empty()
    }
}

fn contains(outer: &CellRect, inner: &CellRect) -> bool {
    outer.x0 <= inner.x0 && outer.y0 <= inner.y0 && outer.x1 >= inner.x1 && outer.y1 >= inner.y1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangles_merge_past_the_limit_and_move_with_a_shift() {
        let mut d = DirtyCells::default();
        d.add(CellRect::new(2, 2, 4, 4));
        d.add(CellRect::new(3, 3, 4, 4));
        assert_eq!(d.rects, vec![CellRect::new(2, 2, 4, 4)], "a contained rectangle adds nothing");
        d.add(CellRect::new(0, 0, 10, 10));
        assert_eq!(d.rects, vec![CellRect::new(0, 0, 10, 10)], "a containing one replaces");
        // One more rectangle than the limit: all merge into their bounding box.
        for k in 0..MAX_RECTS {
            d.add(CellRect::new(20 + 2 * k, 0, 21 + 2 * k, 1));
        }
        assert_eq!(d.rects, vec![CellRect::new(0, 0, 21 + 2 * (MAX_RECTS - 1), 10)]);
        let mut d = DirtyCells::default();
        d.add(CellRect::new(5, 5, 8, 9));
        d.add(CellRect::new(0, 0, 2, 2));
        d.shift(3, -2, 10, 10);
        assert_eq!(d.shift, (3, -2));
        // (5..8, 5..9) moves to (2..5, 7..11) clipped to the window; (0..2) leaves.
        assert_eq!(d.rects, vec![CellRect::new(2, 7, 5, 10)]);
    }
}
