//! Accepted hazard cells that the rolling window has left behind, kept by world cell so
//! they come back (level and label, scored as the label is now) when the window returns
//! over them; the experience layer keeps its events in world coordinates the same way.

use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use super::anxiety::Anxiety;
use super::grid::CellRect;
use super::hazard::{HazardLayer, NO_LABEL};

/// Most hazard cells remembered outside the window (about 2 500 m² of hazard at 5 cm);
/// cells leaving beyond it are forgotten, as they were before there was a memory.
pub const MAX_REMEMBERED_CELLS: usize = 1_000_000;

/// One remembered hazard cell as a snapshot stores it: its cell relative to the window's
/// cell (0, 0) (outside the window), its anxiety level and its label id.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct RememberedCell {
    pub x: i64,
    pub y: i64,
    pub level: u8,
    pub label: u16,
}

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

    /// A memory holding `cells` (relative to the window as it is now, as
    /// [`relative_cells`](Self::relative_cells) gives them); a repeated cell takes its last
    /// entry.
    pub fn from_relative_cells(cells: &[RememberedCell]) -> Self {
        let cells = cells.iter().map(|c| ((c.x, c.y), (c.level, c.label))).collect();
        Self { offset: (0, 0), cells, forgotten: 0 }
    }

    /// The remembered cells relative to the window's cell (0, 0), sorted by row then column.
    pub fn relative_cells(&self) -> Vec<RememberedCell> {
        let (ox, oy) = self.offset;
        let mut out: Vec<RememberedCell> = self
            .cells
            .iter()
            .map(|(&(x, y), &(level, label))| RememberedCell { x: x - ox, y: y - oy, level, label })
            .collect();
        out.sort_unstable_by_key(|c| (c.y, c.x));
        out
    }

    /// Cells that left the window while the memory was full.
    pub fn forgotten(&self) -> u64 {
        self.forgotten
    }

    /// Before the window moves by `(dx, dy)` cells (new cell (x, y) = old (x+dx, y+dy)):
    /// keeps the accepted hazard cells of `hazard` (`w` wide) inside `leaving`, the old
    /// window's cells that the move takes out of it.
    pub fn keep_leaving(
        &mut self,
        hazard: &HazardLayer,
        w: usize,
        leaving: &[CellRect],
        (dx, dy): (i64, i64),
    ) {
        for rect in leaving {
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
}
