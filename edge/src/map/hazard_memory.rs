//! Accepted hazard cells that the rolling window has left behind, kept by world cell so
//! they come back (level and label, scored as the label is now) when the window returns
//! over them; the experience layer keeps its events in world coordinates the same way.

use std::collections::HashMap;

use super::anxiety::Anxiety;
use super::grid::CellRect;
use super::hazard::{HazardLayer, NO_LABEL};

/// Most hazard cells remembered outside the window (about 2 500 m² of hazard at 5 cm);
/// cells leaving beyond it are forgotten, as they were before there was a memory.
pub const MAX_REMEMBERED_CELLS: usize = 1_000_000;

/// Hazard cells outside the window, by world cell (window cell plus the window's offset).
#[derive(Debug, Clone, Default)]
pub struct HazardMemory {
    /// Cells the window has moved by since the engine was made.
    offset: (i64, i64),
    cells: HashMap<(i64, i64), (u8, u16)>,
    /// Cells not kept because the memory was full.
    forgotten: u64,
}

impl HazardMemory {
    /// Remembered cells.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Cells that left the window while the memory was full.
    pub fn forgotten(&self) -> u64 {
        self.forgotten
    }

    /// Before the window moves by `(dx, dy)` cells (new cell (x, y) = old (x+dx, y+dy)):
    /// keeps the accepted hazard cells of `hazard` that leave a `w x h` window.
    pub fn keep_leaving(&mut self, hazard: &HazardLayer, w: usize, h: usize, dx: i64, dy: i64) {
        for rect in leaving_strips(w, h, dx, dy) {
            for y in rect.y0..rect.y1 {
                for x in rect.x0..rect.x1 {
                    let c = y * w + x;
                    if !hazard.accepted[c] || hazard.label[c] == NO_LABEL {
                        continue;
                    }
                    let key = (self.offset.0 + x as i64, self.offset.1 + y as i64);
                    if self.cells.len() >= MAX_REMEMBERED_CELLS && !self.cells.contains_key(&key) {
                        self.forgotten += 1;
                        continue;
                    }
                    self.cells.insert(key, (hazard.level[c], hazard.label[c]));
                }
            }
        }
        self.offset = (self.offset.0 + dx, self.offset.1 + dy);
    }

    /// After the move: puts remembered cells inside `exposed` (new window cells, `w`
    /// wide) back into `hazard`, and forgets them here.
    pub fn restore_exposed(&mut self, hazard: &mut HazardLayer, w: usize, exposed: &[CellRect]) {
        if self.cells.is_empty() {
            return;
        }
        for rect in exposed {
            for y in rect.y0..rect.y1 {
                for x in rect.x0..rect.x1 {
                    let key = (self.offset.0 + x as i64, self.offset.1 + y as i64);
                    if let Some((level, label)) = self.cells.remove(&key) {
                        hazard.set_cell(y * w + x, level, label);
                    }
                }
            }
        }
    }

    /// A new score for `label`: remembered cells take it too.
    pub fn rescore_label(&mut self, label: u16, anxiety: Anxiety) {
        let level = anxiety.level();
        for (l, lab) in self.cells.values_mut() {
            if *lab == label {
                *l = level;
            }
        }
    }

    /// Forgets every remembered cell (the window's hazards were cleared).
    pub fn clear(&mut self) {
        self.cells.clear();
    }
}

/// Old-window rectangles of the cells a `w x h` window loses when it moves by `(dx, dy)`.
fn leaving_strips(w: usize, h: usize, dx: i64, dy: i64) -> Vec<CellRect> {
    let (wi, hi) = (w as i64, h as i64);
    if dx.abs() >= wi || dy.abs() >= hi {
        return vec![CellRect::new(0, 0, w, h)];
    }
    let mut out = Vec::new();
    if dx > 0 {
        out.push(CellRect::new(0, 0, dx as usize, h));
    } else if dx < 0 {
        out.push(CellRect::new((wi + dx) as usize, 0, w, h));
    }
    if dy > 0 {
        out.push(CellRect::new(0, 0, w, dy as usize));
    } else if dy < 0 {
        out.push(CellRect::new(0, (hi + dy) as usize, w, h));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force: old cells whose new coordinates fall outside the window.
    fn leaving_brute(w: usize, h: usize, dx: i64, dy: i64) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let (nx, ny) = (x as i64 - dx, y as i64 - dy);
                if nx < 0 || ny < 0 || nx >= w as i64 || ny >= h as i64 {
                    out.push((x, y));
                }
            }
        }
        out
    }

    #[test]
    fn leaving_strips_cover_exactly_the_cells_that_leave() {
        for (dx, dy) in
            [(0, 0), (3, 0), (-2, 0), (0, 4), (0, -1), (2, -3), (-5, 5), (9, 1), (-1, -9)]
        {
            let (w, h) = (7, 6);
            let mut got: Vec<(usize, usize)> = leaving_strips(w, h, dx, dy)
                .iter()
                .flat_map(|r| (r.y0..r.y1).flat_map(move |y| (r.x0..r.x1).map(move |x| (x, y))))
                .collect();
            got.sort_by_key(|&(x, y)| (y, x));
            got.dedup();
            assert_eq!(got, leaving_brute(w, h, dx, dy), "shift ({dx}, {dy})");
        }
    }
}
