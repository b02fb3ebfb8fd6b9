//! Obstacle layer: per-cell log-odds evidence from depth. Points in the height band
//! mark their cell; every ray clears the cells it crosses before its endpoint, so an
//! obstacle that moves away (a door swinging open) is cleared. A static prior is kept.

use super::config::ObstacleConfig;
use super::grid::{CellRect, GridGeometry, dense};
use super::projection::FrameObservation;

/// Prior cell states from a static map.
pub const PRIOR_UNKNOWN: u8 = 255;
pub const PRIOR_FREE: u8 = 0;
pub const PRIOR_OCCUPIED: u8 = 100;

/// Occupancy evidence of every cell of the window.
#[derive(Debug, Clone)]
pub struct ObstacleLayer {
    pub(crate) log_odds: Vec<f32>,
    /// Whether any ray or point ever observed the cell.
    pub(crate) observed: Vec<bool>,
    pub(crate) occupied: Vec<bool>,
    /// Static prior in window cells (`PRIOR_*`).
    pub(crate) prior: Vec<u8>,
    stamp: Vec<u32>,
    frame: u32,
    /// Bounds of the cells observed for the first time since the last `take_newly_observed`.
    newly_observed: CellRect,
}

/// A cell's obstacle cost from its sensed state and its prior: 1 when either says
/// occupied, else 0 (without branches, for row passes).
#[inline(always)]
pub(super) fn obstacle_cost(occupied: bool, prior: u8) -> f32 {
    f32::from(u8::from(occupied | (prior == PRIOR_OCCUPIED)))
}

/// Whether a cell's state is known: observed, or given by the prior.
#[inline(always)]
pub(super) fn is_known(observed: bool, prior: u8) -> bool {
    observed | (prior != PRIOR_UNKNOWN)
}

impl ObstacleLayer {
    pub fn new(cells: usize) -> Self {
        Self {
            log_odds: dense(cells, 0.0),
            observed: dense(cells, false),
            occupied: dense(cells, false),
            prior: dense(cells, PRIOR_UNKNOWN),
            stamp: dense(cells, 0),
            frame: 0,
            newly_observed: CellRect::default(),
        }
    }

    /// Cost contribution of a cell: 1 when an obstacle (sensed or prior), else 0.
    #[inline]
    pub fn cost(&self, i: usize) -> f32 {
        obstacle_cost(self.occupied[i], self.prior[i])
    }

    /// Whether the cell's state is known (observed or given by the prior).
    #[inline]
    pub fn known(&self, i: usize) -> bool {
        is_known(self.observed[i], self.prior[i])
    }

    /// Bounds of the cells first observed since the last call (then forgotten).
    pub fn take_newly_observed(&mut self) -> CellRect {
        std::mem::take(&mut self.newly_observed)
    }

    pub fn is_occupied(&self, i: usize) -> bool {
        self.cost(i) >= 1.0
    }

    /// Applies one frame: clears along every ray (once per cell), then marks hits.
    /// Returns the rectangle of cells whose obstacle state changed.
    pub fn integrate(
        &mut self,
        config: &ObstacleConfig,
        grid: &GridGeometry,
        obs: &FrameObservation,
    ) -> CellRect {
        self.frame = self.frame.wrapping_add(1);
        if self.frame == 0 {
            self.stamp.fill(0);
            self.frame = 1;
        }
        let stamp = self.frame;
        let mut changed = CellRect::default();
        // Cells hit this frame are not cleared by rays passing over them.
        for &c in &obs.obstacle_hits {
            self.stamp[c as usize] = stamp;
        }
        let (sx, sy) = obs.sensor_cell;
        let width = grid.width;
        for &end in &obs.ray_ends {
            let (ex, ey) =
                ((end as usize % width) as f64 + 0.5, (end as usize / width) as f64 + 0.5);
            walk_ray(grid, (sx, sy), (ex, ey), |cell| {
                if cell == end as usize {
                    return;
                }
                if self.stamp[cell] == stamp {
                    return;
                }
                self.stamp[cell] = stamp;
                self.observe(config, cell, config.miss_log_odds, width, &mut changed);
            });
            let e = end as usize;
            if self.stamp[e] != stamp {
                // A floor (or out-of-band) point: the endpoint itself is seen free.
                self.stamp[e] = stamp;
                self.observe(config, e, config.miss_log_odds, width, &mut changed);
            }
        }
        for &c in &obs.obstacle_hits {
            self.observe(config, c as usize, config.hit_log_odds, width, &mut changed);
        }
        changed
    }

    fn observe(
        &mut self,
        config: &ObstacleConfig,
        cell: usize,
        delta: f32,
        width: usize,
        changed: &mut CellRect,
    ) {
        let lo = (self.log_odds[cell] + delta).clamp(config.min_log_odds, config.max_log_odds);
        self.log_odds[cell] = lo;
        if !self.observed[cell] {
            self.observed[cell] = true;
            self.newly_observed.include(cell % width, cell / width);
        }
        let occ = lo > config.occupied_log_odds;
        if occ != self.occupied[cell] {
            self.occupied[cell] = occ;
            changed.include(cell % width, cell / width);
        }
    }
}

/// Visits every cell a segment crosses, from the start cell to the end cell inclusive
/// (Amanatides-Woo traversal in continuous cell coordinates), skipping cells outside.
pub fn walk_ray(
    grid: &GridGeometry,
    from: (f64, f64),
    to: (f64, f64),
    mut visit: impl FnMut(usize),
) {
    let (w, h) = (grid.width as i64, grid.height as i64);
    let (mut x, mut y) = (from.0.floor() as i64, from.1.floor() as i64);
    let (tx, ty) = (to.0.floor() as i64, to.1.floor() as i64);
    let (dx, dy) = (to.0 - from.0, to.1 - from.1);
    let step_x = if dx > 0.0 { 1 } else { -1 };
    let step_y = if dy > 0.0 { 1 } else { -1 };
    let t_delta_x = if dx != 0.0 { (1.0 / dx).abs() } else { f64::INFINITY };
    let t_delta_y = if dy != 0.0 { (1.0 / dy).abs() } else { f64::INFINITY };
    let frac = |p: f64, step: i64| if step > 0 { p.floor() + 1.0 - p } else { p - p.floor() };
    let mut t_max_x = if dx != 0.0 { frac(from.0, step_x) * t_delta_x } else { f64::INFINITY };
    let mut t_max_y = if dy != 0.0 { frac(from.1, step_y) * t_delta_y } else { f64::INFINITY };
    let max_steps = ((tx - x).abs() + (ty - y).abs() + 1) as usize;
    for _ in 0..max_steps {
        if x >= 0 && y >= 0 && x < w && y < h {
            visit((y * w + x) as usize);
        }
        if x == tx && y == ty {
            break;
        }
        if t_max_x < t_max_y {
            t_max_x += t_delta_x;
            x += step_x;
        } else {
            t_max_y += t_delta_y;
            y += step_y;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_walk_visits_a_connected_chain_from_start_to_end() {
        let g = GridGeometry::new(50, 50, 0.05, 0.0, 0.0);
        for &(from, to) in &[
            ((0.5, 0.5), (40.5, 10.5)),
            ((25.2, 25.7), (3.1, 44.9)),
            ((10.5, 10.5), (10.5, 30.5)),
            ((30.9, 2.2), (30.1, 2.8)),
        ] {
            let mut cells = vec![];
            walk_ray(&g, from, to, |c| cells.push(c));
            let xy: Vec<(i64, i64)> =
                cells.iter().map(|&c| ((c % 50) as i64, (c / 50) as i64)).collect();
            assert_eq!(xy[0], (from.0 as i64, from.1 as i64));
            assert_eq!(*xy.last().unwrap(), (to.0 as i64, to.1 as i64));
            for pair in xy.windows(2) {
                let d = (pair[1].0 - pair[0].0).abs() + (pair[1].1 - pair[0].1).abs();
                assert_eq!(d, 1, "4-connected chain {pair:?}");
            }
            // Every visited cell is crossed by the segment (distance from its centre
            // to the line <= half diagonal).
            let (dx, dy) = (to.0 - from.0, to.1 - from.1);
            let len = (dx * dx + dy * dy).sqrt();
            for &(x, y) in &xy {
                let (px, py) = (x as f64 + 0.5 - from.0, y as f64 + 0.5 - from.1);
                let dist = (px * dy - py * dx).abs() / len;
                assert!(dist <= 0.7072, "cell {x},{y} is {dist} from the ray");
            }
        }
    }
}
