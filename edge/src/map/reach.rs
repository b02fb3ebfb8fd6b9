//! Hazard reach: how far each hazard cell's object can move before its cost falls off.
//! A hazard's reach is the one set for its label (`CostMapEngine::set_label_reach`), else
//! the extent of its footprint (the diameter of its 8-connected cluster of same-label
//! cells, plus one cell), cut at `max_reach_m` and rounded to whole cells.
//!
//! The extent covers every motion that keeps some point of the object inside the
//! footprint it had: a door leaf swinging about its hinge, a chair turning about its
//! base, anything pushed by up to its own size. Moves further than that (a chair rolling
//! across a room) need the reasoner's `reach_m`.

use super::grid::{CellRect, dense};
use super::hazard::NO_LABEL;

/// Per-cell reach of the hazard layer, kept in whole cells.
#[derive(Debug, Clone)]
pub struct ReachLayer {
    resolution: f64,
    max_cells: u16,
    /// Reach reported for each label id, in metres; `None`: the extent rule.
    reported: Vec<Option<f64>>,
    /// Reach in cells of every cell's hazard (0 where there is none).
    pub(crate) cells: Vec<u16>,
    scratch: Vec<u16>,
    visited: Vec<bool>,
    stack: Vec<usize>,
    cluster: Vec<usize>,
}

impl ReachLayer {
    /// A layer of `cells` cells of `resolution` metres whose reach never exceeds
    /// `max_reach_m`.
    pub fn new(cells: usize, resolution: f64, max_reach_m: f64) -> Self {
        Self {
            resolution,
            max_cells: to_cells(max_reach_m, resolution, u16::MAX),
            reported: Vec::new(),
            cells: dense(cells, 0),
            scratch: dense(cells, 0),
            visited: dense(cells, false),
            stack: Vec::new(),
            cluster: Vec::new(),
        }
    }

    /// The largest reach in cells.
    pub fn max_cells(&self) -> u16 {
        self.max_cells
    }

    /// Reach in cells of each cell's hazard (0 where there is none).
    pub fn cells(&self) -> &[u16] {
        &self.cells
    }

    /// Reach in cells of `reach_m` metres (rounded, cut at the maximum).
    pub fn cells_for(&self, reach_m: f64) -> u16 {
        to_cells(reach_m, self.resolution, self.max_cells)
    }

    /// Sets the reach the reasoner gave for `label` (`None`: use the extent rule).
    /// Returns whether it changed. Non-finite or negative values count as `None`.
    pub fn set_reported(&mut self, label: u16, reach_m: Option<f64>) -> bool {
        let reach_m = reach_m.filter(|r| r.is_finite() && *r >= 0.0);
        let i = usize::from(label);
        if i >= self.reported.len() {
            if reach_m.is_none() {
                return false;
            }
            self.reported.resize(i + 1, None);
        }
        let changed = self.reported[i] != reach_m;
        self.reported[i] = reach_m;
        changed
    }

    /// The reach reported for `label`, if any.
    pub fn reported(&self, label: u16) -> Option<f64> {
        self.reported.get(usize::from(label)).copied().flatten()
    }

    /// Recomputes every cell's reach from the hazard `levels` and `labels` (row-major,
    /// `width` wide) and returns the bounds of the cells whose reach changed.
    pub fn update(&mut self, levels: &[u8], labels: &[u16], width: usize) -> CellRect {
        let n = levels.len();
        self.scratch.fill(0);
        self.visited.fill(false);
        let is_hazard = |i: usize| levels[i] > 0 && labels[i] != NO_LABEL;
        for start in 0..n {
            if self.visited[start] || !is_hazard(start) {
                continue;
            }
            let label = labels[start];
            self.cluster.clear();
            self.stack.push(start);
            self.visited[start] = true;
            while let Some(c) = self.stack.pop() {
                self.cluster.push(c);
                let (x, y) = ((c % width) as i64, (c / width) as i64);
                for (dx, dy) in NEIGHBOURS {
                    let (nx, ny) = (x + dx, y + dy);
                    if nx < 0 || ny < 0 || nx >= width as i64 {
                        continue;
                    }
                    let j = ny as usize * width + nx as usize;
                    if j < n && !self.visited[j] && is_hazard(j) && labels[j] == label {
                        self.visited[j] = true;
                        self.stack.push(j);
                    }
                }
            }
            let reach = match self.reported(label) {
                Some(r) => self.cells_for(r),
                None => {
                    let extent = cluster_extent_cells(self.cluster.iter().copied(), width);
                    self.cells_for(extent * self.resolution)
                }
            };
            for &c in &self.cluster {
                self.scratch[c] = reach;
            }
        }
        let mut changed = CellRect::default();
        for (i, (&new, old)) in self.scratch.iter().zip(self.cells.iter_mut()).enumerate() {
            if new != *old {
                *old = new;
                changed.include(i % width, i / width);
            }
        }
        changed
    }
}

const NEIGHBOURS: [(i64, i64); 8] =
    [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)];

/// Reach in whole cells of `metres` (rounded to the nearest), at most `max`.
fn to_cells(metres: f64, resolution: f64, max: u16) -> u16 {
    if !(metres.is_finite() && metres > 0.0) {
        return 0;
    }
    (metres / resolution).round().min(f64::from(max)) as u16
}

/// Extent of a cluster of cells (row-major indices, `width` wide), in cells: the largest
/// distance between two cell centres plus one cell, so a straight run of `n` cells along
/// an axis spans `n`. The farthest pair lies among each row's end cells, so only those
/// are compared.
pub fn cluster_extent_cells(cells: impl IntoIterator<Item = usize>, width: usize) -> f64 {
    let mut rows = std::collections::BTreeMap::<usize, (usize, usize)>::new();
    for c in cells {
        let (x, y) = (c % width, c / width);
        let span = rows.entry(y).or_insert((x, x));
        span.0 = span.0.min(x);
        span.1 = span.1.max(x);
    }
    if rows.is_empty() {
        return 0.0;
    }
    let ends: Vec<(i64, i64)> = rows
        .iter()
        .flat_map(|(&y, &(x0, x1))| [(x0 as i64, y as i64), (x1 as i64, y as i64)])
        .collect();
    let mut best = 0i64;
    for (i, a) in ends.iter().enumerate() {
        for b in &ends[i + 1..] {
            best = best.max((a.0 - b.0).pow(2) + (a.1 - b.1).pow(2));
        }
    }
    (best as f64).sqrt() + 1.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extent_of_runs_and_boxes() {
        let w = 50;
        assert_eq!(cluster_extent_cells([7], w), 1.0);
        assert_eq!(cluster_extent_cells((0..16).map(|x| 3 * w + x), w), 16.0);
        let square: Vec<usize> = (0..10).flat_map(|y| (0..10).map(move |x| y * w + x)).collect();
        assert!((cluster_extent_cells(square, w) - (1.0 + 162f64.sqrt())).abs() < 1e-12);
    }

    #[test]
    fn reported_reach_overrides_the_extent_and_is_cut() {
        let w = 20;
        let mut levels = vec![0u8; w * w];
        let mut labels = vec![NO_LABEL; w * w];
        for x in 2..6 {
            levels[5 * w + x] = 2;
            labels[5 * w + x] = 0;
        }
        let mut reach = ReachLayer::new(w * w, 0.05, 0.5);
        let changed = reach.update(&levels, &labels, w);
        assert_eq!(reach.cells()[5 * w + 3], 4);
        assert_eq!(changed, CellRect::new(2, 5, 6, 6));
        assert!(reach.set_reported(0, Some(2.0)));
        reach.update(&levels, &labels, w);
        assert_eq!(reach.cells()[5 * w + 2], 10, "cut at max_reach_m");
        assert!(reach.set_reported(0, Some(f64::NAN)), "NaN falls back to the extent");
        reach.update(&levels, &labels, w);
        assert_eq!(reach.cells()[5 * w + 2], 4);
        assert!(reach.update(&levels, &labels, w).is_empty());
    }
}
