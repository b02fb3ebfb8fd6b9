//! Hazard layer (the anxiety score map): per cell the accepted anxiety level 0..3 and
//! the label it came from, behind a temporal filter (seen in k of the last n frames)
//! and an optional forgetting policy for cells in view but no longer seen.

use std::collections::HashMap;

use lac_shared::normalize_label;

use super::anxiety::Anxiety;
use super::config::{ForgettingPolicy, HazardConfig};
use super::grid::{CellRect, dense, shift_span};
use super::projection::HazardHit;

/// No label in a cell.
pub const NO_LABEL: u16 = u16::MAX;

/// Interns hazard label strings as small ids shared by masks and cells.
#[derive(Debug, Clone, Default)]
pub struct LabelTable {
    ids: HashMap<String, u16>,
    names: Vec<String>,
}

impl LabelTable {
    /// Id of `label` (normalised with [`normalize_label`]), adding it if new.
    pub fn intern(&mut self, label: &str) -> u16 {
        let key = normalize_label(label);
        if let Some(&id) = self.ids.get(&key) {
            return id;
        }
        let id = self.names.len().min(usize::from(NO_LABEL) - 1) as u16;
        if usize::from(id) == self.names.len() {
            self.names.push(key.clone());
            self.ids.insert(key, id);
        }
        id
    }

    pub fn get(&self, label: &str) -> Option<u16> {
        self.ids.get(&normalize_label(label)).copied()
    }

    pub fn name(&self, id: u16) -> Option<&str> {
        self.names.get(usize::from(id)).map(String::as_str)
    }

    pub fn names(&self) -> &[String] {
        &self.names
    }
}

/// Dense per-cell hazard state of the window.
#[derive(Debug, Clone)]
pub struct HazardLayer {
    /// Accepted anxiety level (0 = none or detected-but-unscored).
    pub(crate) level: Vec<u8>,
    /// Label of the accepted (or pending) hazard; `NO_LABEL` if none.
    pub(crate) label: Vec<u16>,
    pub(crate) accepted: Vec<bool>,
    /// Seen-as-hazard bits of recent frames (bit 0 = frame `history_frame`).
    pub(crate) history: Vec<u16>,
    pub(crate) history_frame: Vec<u32>,
    /// Highest anxiety observed while the history is non-empty.
    pub(crate) pending: Vec<u8>,
    pub(crate) pending_label: Vec<u16>,
    pub(crate) misses: Vec<u16>,
    seen_stamp: Vec<u32>,
    frame: u32,
    /// Cell indices `lo..hi` outside which every cell holds the defaults, so a window shift
    /// moves only that span (hazards are usually a few square metres of the window).
    extent: (usize, usize),
}

impl HazardLayer {
    pub fn new(cells: usize) -> Self {
        Self {
            level: dense(cells, 0),
            label: dense(cells, NO_LABEL),
            accepted: dense(cells, false),
            history: dense(cells, 0),
            history_frame: dense(cells, 0),
            pending: dense(cells, 0),
            pending_label: dense(cells, NO_LABEL),
            misses: dense(cells, 0),
            seen_stamp: dense(cells, 0),
            frame: 0,
            extent: (0, 0),
        }
    }

    /// Notes that cell `c` may hold more than the defaults.
    #[inline]
    fn touch(&mut self, c: usize) {
        let (lo, hi) = self.extent;
        self.extent = if lo >= hi { (c, c + 1) } else { (lo.min(c), hi.max(c + 1)) };
    }

    /// Replaces the accepted state of every cell (a restored snapshot).
    pub(crate) fn set_accepted_cells(
        &mut self,
        level: Vec<u8>,
        label: Vec<u16>,
        accepted: Vec<bool>,
    ) {
        self.level = level;
        self.label = label;
        self.accepted = accepted;
        self.extent = (0, self.level.len());
    }

    /// Moves every field with a window shift of a `w` x `h` grid by `(dx, dy)` (new cell
    /// `(x, y)` = old `(x + dx, y + dy)`), entering cells at the defaults; only the span of
    /// cells that may hold more than the defaults is moved.
    pub(crate) fn shift(&mut self, (w, h): (usize, usize), (dx, dy): (i64, i64)) {
        let span = self.extent;
        if span.0 >= span.1 {
            return;
        }
        let grid = (w, h, dx, dy);
        shift_span(&mut self.level, grid, 0, span);
        shift_span(&mut self.label, grid, NO_LABEL, span);
        shift_span(&mut self.accepted, grid, false, span);
        shift_span(&mut self.history, grid, 0, span);
        shift_span(&mut self.history_frame, grid, 0, span);
        shift_span(&mut self.pending, grid, 0, span);
        shift_span(&mut self.pending_label, grid, NO_LABEL, span);
        self.extent = shift_span(&mut self.misses, grid, 0, span);
    }

    pub fn level(&self) -> &[u8] {
        &self.level
    }

    pub fn labels(&self) -> &[u16] {
        &self.label
    }

    pub fn is_hazard(&self, i: usize) -> bool {
        self.accepted[i]
    }

    /// Number of accepted hazard cells.
    pub fn count(&self) -> usize {
        self.accepted.iter().filter(|&&a| a).count()
    }

    /// Each label that has accepted cells, with the highest level among them (0 = detected
    /// but not yet scored), in label-id order.
    pub fn label_levels(&self) -> Vec<(u16, u8)> {
        let mut levels = std::collections::BTreeMap::<u16, u8>::new();
        for ((&accepted, &label), &level) in self.accepted.iter().zip(&self.label).zip(&self.level)
        {
            if accepted && label != NO_LABEL {
                let kept = levels.entry(label).or_insert(level);
                *kept = (*kept).max(level);
            }
        }
        levels.into_iter().collect()
    }

    /// Applies one frame's hazard observations and, with forgetting on, its in-view
    /// cells. Returns the rectangle of cells whose level changed.
    pub fn integrate(
        &mut self,
        config: &HazardConfig,
        width: usize,
        hits: &[HazardHit],
        in_view: &[u32],
    ) -> CellRect {
        self.frame = self.frame.wrapping_add(1);
        if self.frame == 0 {
            self.seen_stamp.fill(0);
            self.history.fill(0);
            self.frame = 1;
        }
        let frame = self.frame;
        let window_mask: u16 =
            if config.window >= 16 { u16::MAX } else { (1u16 << config.window) - 1 };
        let mut changed = CellRect::default();
        for hit in hits {
            let c = hit.cell as usize;
            self.touch(c);
            self.seen_stamp[c] = frame;
            let age = frame.wrapping_sub(self.history_frame[c]);
            let old = if age >= 16 { 0 } else { self.history[c] << age };
            let recent = old & window_mask;
            if recent == 0 {
                self.pending[c] = 0;
                self.pending_label[c] = NO_LABEL;
            }
            let bits = (old | 1) & window_mask;
            self.history[c] = bits;
            self.history_frame[c] = frame;
            if self.pending_label[c] == NO_LABEL || hit.anxiety.level() > self.pending[c] {
                self.pending[c] = hit.anxiety.level();
                self.pending_label[c] = hit.label_id;
            }
            self.misses[c] = 0;
            if bits.count_ones() >= config.min_hits {
                let before = self.level[c];
                if !self.accepted[c] || self.pending[c] > self.level[c] {
                    self.level[c] = self.pending[c];
                    self.label[c] = self.pending_label[c];
                }
                self.accepted[c] = true;
                if self.level[c] != before {
                    changed.include(c % width, c / width);
                }
            }
        }
        if let ForgettingPolicy::AfterMisses { frames } = config.forgetting {
            for &cell in in_view {
                let c = cell as usize;
                if !self.accepted[c] || self.seen_stamp[c] == frame {
                    continue;
                }
                self.misses[c] = self.misses[c].saturating_add(1);
                if u32::from(self.misses[c]) >= frames {
                    if self.level[c] != 0 {
                        changed.include(c % width, c / width);
                    }
                    self.clear_cell(c);
                }
            }
        }
        changed
    }

    fn clear_cell(&mut self, c: usize) {
        self.level[c] = 0;
        self.label[c] = NO_LABEL;
        self.accepted[c] = false;
        self.history[c] = 0;
        self.pending[c] = 0;
        self.pending_label[c] = NO_LABEL;
        self.misses[c] = 0;
    }

    /// Sets the anxiety of every accepted cell of `label` (a new score from the cloud,
    /// including for cells detected before they were scored). Returns changed cells' bounds.
    pub fn rescore_label(&mut self, width: usize, label: u16, anxiety: Anxiety) -> CellRect {
        let mut changed = CellRect::default();
        let level = anxiety.level();
        for c in 0..self.level.len() {
            if self.accepted[c] && self.label[c] == label && self.level[c] != level {
                self.level[c] = level;
                changed.include(c % width, c / width);
            }
        }
        changed
    }

    /// Removes every hazard cell (e.g. on an operator's reset).
    pub fn clear(&mut self) {
        for c in 0..self.level.len() {
            self.clear_cell(c);
        }
        // Only the history frames may differ from the defaults now.
        let (lo, hi) = self.extent;
        if lo < hi {
            self.history_frame[lo..hi].fill(0);
        }
        self.extent = (0, 0);
    }

    /// Sets a cell directly (restoring a snapshot, tests, benchmarks); level 0 with a
    /// label is a detected but unscored hazard, level 0 without a label removes it.
    pub fn set_cell(&mut self, c: usize, level: u8, label: u16) {
        if level == 0 && label == NO_LABEL {
            self.clear_cell(c);
        } else {
            self.touch(c);
            self.level[c] = level.min(3);
            self.label[c] = label;
            self.accepted[c] = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;
    use crate::map::grid::shift_grid;

    const W: usize = 9;
    const H: usize = 7;

    #[derive(Debug, Clone)]
    enum Op {
        Hits(Vec<usize>, u16, u8),
        Set(usize, u8, u16),
        Shift(i64, i64),
        Clear,
    }

    fn op() -> impl Strategy<Value = Op> {
        let cells = prop::collection::vec(0..W * H, 0..6);
        prop_oneof![
            4 => (cells, 0u16..3, 0u8..4).prop_map(|(c, l, a)| Op::Hits(c, l, a)),
            2 => (0..W * H, 0u8..4, prop_oneof![Just(NO_LABEL), 0u16..3])
                .prop_map(|(c, level, label)| Op::Set(c, level, label)),
            3 => (-10i64..=10, -8i64..=8).prop_map(|(dx, dy)| Op::Shift(dx, dy)),
            1 => Just(Op::Clear),
        ]
    }

    /// The window shift of every field in full, the reference for the span shift.
    fn shift_whole(z: &mut HazardLayer, dx: i64, dy: i64) {
        shift_grid(&mut z.level, W, H, dx, dy, 0);
        shift_grid(&mut z.label, W, H, dx, dy, NO_LABEL);
        shift_grid(&mut z.accepted, W, H, dx, dy, false);
        shift_grid(&mut z.history, W, H, dx, dy, 0);
        shift_grid(&mut z.history_frame, W, H, dx, dy, 0);
        shift_grid(&mut z.pending, W, H, dx, dy, 0);
        shift_grid(&mut z.pending_label, W, H, dx, dy, NO_LABEL);
        shift_grid(&mut z.misses, W, H, dx, dy, 0);
        z.extent = (0, W * H);
    }

    fn fields(z: &HazardLayer) -> impl PartialEq + std::fmt::Debug {
        let z = z.clone();
        (
            z.level,
            z.label,
            z.accepted,
            z.history,
            z.history_frame,
            z.pending,
            z.pending_label,
            z.misses,
        )
    }

    proptest! {
        #[test]
        fn shifting_the_span_equals_shifting_the_whole_window(ops in prop::collection::vec(op(), 0..40)) {
            let config = HazardConfig {
                window: 4,
                min_hits: 2,
                forgetting: ForgettingPolicy::AfterMisses { frames: 2 },
            };
            let mut span = HazardLayer::new(W * H);
            let mut whole = span.clone();
            for op in ops {
                match op {
                    Op::Hits(cells, label_id, level) => {
                        let mut cells = cells;
                        cells.sort_unstable();
                        cells.dedup();
                        let anxiety = if level == 0 { Anxiety::Unscored } else { Anxiety::Level(level) };
                        let hits: Vec<HazardHit> = cells
                            .iter()
                            .map(|&c| HazardHit { cell: c as u32, label_id, anxiety })
                            .collect();
                        // Every cell is in view, so forgetting runs too.
                        let in_view: Vec<u32> = (0..(W * H) as u32).collect();
                        let a = span.integrate(&config, W, &hits, &in_view);
                        let b = whole.integrate(&config, W, &hits, &in_view);
                        prop_assert_eq!(a, b);
                    }
                    Op::Set(c, level, label) => {
                        span.set_cell(c, level, label);
                        whole.set_cell(c, level, label);
                    }
                    Op::Shift(dx, dy) => {
                        span.shift((W, H), (dx, dy));
                        shift_whole(&mut whole, dx, dy);
                    }
                    Op::Clear => {
                        span.clear();
                        whole.clear();
                    }
                }
                prop_assert_eq!(fields(&span), fields(&whole));
            }
        }
    }
}
