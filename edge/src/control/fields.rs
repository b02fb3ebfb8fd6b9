//! Per-call critic fields on a window of the cost grid around the robot: hazard cost,
//! distance to and progress along the reference path, distance to lethal cells, their
//! weighted sum per rollout step (sampled bilinearly) and the footprint collision mask, so
//! every critic costs O(1) per rollout point.

use std::f64::consts::SQRT_2;

use crate::map::GridGeometry;

use super::distance::{DistanceScratch, bounded_nearest_payload, bounded_squared_distance};
use super::error::ControlError;

/// How far (m) from the path a point still gets credit for progress along it.
pub const PROGRESS_RANGE: f64 = 1.0;

/// Largest window the fields may cover (cells); keeps a tiny resolution from asking for
/// gigabytes.
pub const MAX_WINDOW_CELLS: usize = 16 << 20;

/// A borrowed fused cost grid: values in [0, 1], 1 = obstacle.
#[derive(Debug, Clone, Copy)]
pub struct CostGridRef<'a> {
    geometry: GridGeometry,
    cells: &'a [f32],
}

impl<'a> CostGridRef<'a> {
    /// Checks that `cells` matches the geometry and that the geometry is usable.
    pub fn new(geometry: GridGeometry, cells: &'a [f32]) -> Result<Self, ControlError> {
        if !(geometry.resolution.is_finite() && geometry.resolution > 0.0) {
            return Err(ControlError::CostGridGeometry("resolution must be finite and > 0"));
        }
        if !(geometry.origin_x.is_finite() && geometry.origin_y.is_finite()) {
            return Err(ControlError::CostGridGeometry("origin must be finite"));
        }
        let expected = geometry.width.checked_mul(geometry.height);
        if expected != Some(cells.len()) {
            return Err(ControlError::CostGridSize {
                width: geometry.width,
                height: geometry.height,
                expected: expected.unwrap_or(usize::MAX),
                actual: cells.len(),
            });
        }
        Ok(Self { geometry, cells })
    }

    pub fn geometry(&self) -> &GridGeometry {
        &self.geometry
    }

    pub fn cells(&self) -> &'a [f32] {
        self.cells
    }

    /// Cost of cell `(x, y)` (may lie outside the grid): clamped to [0, 1]; `unknown` outside
    /// the grid and for non-finite values.
    pub fn cost(&self, x: i64, y: i64, unknown: f32) -> f32 {
        let g = &self.geometry;
        if x < 0 || y < 0 || x as u64 >= g.width as u64 || y as u64 >= g.height as u64 {
            return unknown;
        }
        let c = self.cells[y as usize * g.width + x as usize];
        if c.is_finite() { c.clamp(0.0, 1.0) } else { unknown }
    }
}

/// Marks the path's cells: given the seed domain's world box `[x0, y0, x1, y1]`, calls
/// `mark(wx, wy, s)` at points along the path inside it (`s`: arc length from the robot's
/// projection on the path).
pub(crate) type PathSeeder<'a> = &'a dyn Fn([f64; 4], &mut dyn FnMut(f64, f64, f64));

/// Moves window point `(u, v)` (cell centres at integers) up the gradient of the lethal
/// distance field in half-cell steps until its cell is at least `need` metres from every
/// lethal cell; `None` when the gradient vanishes (inside a wall, or a passage narrower than
/// the footprint) or after moving 40 half-cells.
fn push_out(
    dist: &[f32],
    width: usize,
    height: usize,
    need: f32,
    res: f32,
    mut u: f32,
    mut v: f32,
) -> Option<(f32, f32)> {
    if width < 3 || height < 3 {
        return None;
    }
    for _ in 0..40 {
        let i = ((u + 0.5).max(1.0) as usize).min(width - 2);
        let j = ((v + 0.5).max(1.0) as usize).min(height - 2);
        let k = j * width + i;
        if dist[k] >= need {
            return Some((i as f32, j as f32));
        }
        let gx = dist[k + 1] - dist[k - 1];
        let gy = dist[k + width] - dist[k - width];
        let norm = (gx * gx + gy * gy).sqrt();
        if norm < 1e-3 * res {
            return None;
        }
        u += 0.5 * gx / norm;
        v += 0.5 * gy / norm;
    }
    None
}

/// Per-call parameters of the fields.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FieldParams {
    /// Half-size of the window around the robot (m).
    pub reach: f64,
    pub footprint_radius: f64,
    pub lethal_cost: f32,
    pub unknown_cost: f32,
    pub clearance_distance: f64,
    pub path_distance_cap: f64,
    pub path_hazard_threshold: f32,
    pub path_blocked_ratio: f64,
    /// Weights per step (already divided by the number of steps).
    pub hazard_weight: f32,
    pub hazard_power: f32,
    pub path_weight: f32,
    pub clearance_weight: f32,
}

/// The fields of one control call. Window cell `(i, j)` is grid cell `(x0 + i, y0 + j)`;
/// sampling coordinates put cell centres at integers.
#[derive(Debug, Default)]
pub(crate) struct CriticFields {
    pub x0: i64,
    pub y0: i64,
    pub width: usize,
    pub height: usize,
    pub resolution: f64,
    pub origin: (f64, f64),
    /// Weighted per-step cost: hazard + path alignment + clearance.
    pub stage: Vec<f32>,
    /// 1 where a footprint centred anywhere in the cell may touch a lethal cell.
    pub collide: Vec<u8>,
    /// Components, for the breakdown of a single trajectory: raw cost in [0, 1], its
    /// `hazard_power`, path distance (m, capped) and clearance ramp in [0, 1].
    pub hazard: Vec<f32>,
    pub hazard_powered: Vec<f32>,
    pub path_distance: Vec<f32>,
    pub clearance: Vec<f32>,
    /// Lethal if the cell centre is closer than this to a lethal cell centre (m).
    pub inflated_radius: f64,
    /// Distance (m) from each window cell centre to the nearest lethal cell centre, capped.
    pub lethal_distance: Vec<f32>,
    /// Arc length along the path (m, from the robot's projection) of the path cell nearest
    /// each window cell, 0 where no path cell lies within `PROGRESS_RANGE`.
    pub path_progress: Vec<f32>,
    seed_arc: Vec<f32>,
    /// Whether the path-alignment term is in `stage` (off without a path, or when too
    /// much of the path in the window is blocked by hazards or the footprint).
    pub path_align_active: bool,
    seeds_lethal: Vec<bool>,
    seeds_path: Vec<bool>,
    d2: Vec<f32>,
    scratch: DistanceScratch,
}

/// What a point of a rollout sees in the fields.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FieldSample {
    pub hazard: f32,
    pub hazard_powered: f32,
    pub path_distance: f32,
    pub clearance: f32,
    /// Path progress of the cell holding the point (nearest, not interpolated).
    pub progress: f32,
    pub collides: bool,
}

impl CriticFields {
    /// Rebuilds the fields for a robot at world `(rx, ry)`. `path_seeds` marks path cells:
    /// it is given the seed-domain box in world coordinates and a `mark(wx, wy)` callback.
    pub fn build(
        &mut self,
        grid: &CostGridRef<'_>,
        robot: (f64, f64),
        p: &FieldParams,
        path_seeds: Option<PathSeeder<'_>>,
    ) -> Result<(), ControlError> {
        let g = grid.geometry();
        let res = g.resolution;
        let (cx, cy) = g.world_to_cell_f(robot.0, robot.1);
        let half = p.reach / res + 2.0;
        let x0 = (cx - half).floor();
        let y0 = (cy - half).floor();
        let width = ((cx + half).ceil() - x0) as usize + 1;
        let height = ((cy + half).ceil() - y0) as usize + 1;
        if !(x0.abs() < 1e15 && y0.abs() < 1e15) {
            return Err(ControlError::CostGridGeometry(
                "robot is more than 1e15 cells from the grid",
            ));
        }
        if width.saturating_mul(height) > MAX_WINDOW_CELLS {
            return Err(ControlError::CostGridGeometry(
                "controller window (horizon reach / resolution) exceeds 16M cells",
            ));
        }
        self.x0 = x0 as i64;
        self.y0 = y0 as i64;
        self.width = width;
        self.height = height;
        self.resolution = res;
        self.origin = (g.origin_x, g.origin_y);
        self.inflated_radius = p.footprint_radius + SQRT_2 * res;

        let lethal_range = self.inflated_radius + p.clearance_distance;
        let path_range = p.path_distance_cap.max(PROGRESS_RANGE);
        let range = ((lethal_range.max(path_range) / res).ceil() as usize + 1).min(4096);
        let (sw, sh) = (width + 2 * range, height + 2 * range);
        if sw.saturating_mul(sh) > MAX_WINDOW_CELLS {
            return Err(ControlError::CostGridGeometry(
                "controller window (horizon reach / resolution) exceeds 16M cells",
            ));
        }
        let (sx0, sy0) = (self.x0 - range as i64, self.y0 - range as i64);
        let n = width * height;

        // Hazard values on the window, lethal seeds on the grown domain.
        self.seeds_lethal.clear();
        self.seeds_lethal.resize(sw * sh, false);
        for j in 0..sh {
            for i in 0..sw {
                let c = grid.cost(sx0 + i as i64, sy0 + j as i64, p.unknown_cost);
                self.seeds_lethal[j * sw + i] = c >= p.lethal_cost;
            }
        }
        self.hazard.clear();
        self.hazard.extend((0..n).map(|k| {
            let (i, j) = ((k % width) as i64, (k / width) as i64);
            grid.cost(self.x0 + i, self.y0 + j, p.unknown_cost).clamp(0.0, 1.0)
        }));

        // Distance to lethal cells.
        self.d2.clear();
        self.d2.resize(n, 0.0);
        bounded_squared_distance(
            &self.seeds_lethal,
            width,
            height,
            range,
            &mut self.scratch,
            &mut self.d2,
        );
        let inflated = self.inflated_radius as f32;
        let res32 = res as f32;
        let cap_l = (range as f32) * res32;
        self.clearance.clear();
        self.collide.clear();
        self.lethal_distance.clear();
        for &d2 in &self.d2 {
            let d = (d2.sqrt() * res32).min(cap_l);
            self.lethal_distance.push(d);
            let free = d - inflated;
            self.collide.push(u8::from(free < 0.0));
            let ramp = if free < 0.0 {
                1.0
            } else if p.clearance_distance > 0.0 {
                (1.0 - free / p.clearance_distance as f32).max(0.0)
            } else {
                0.0
            };
            self.clearance.push(ramp);
        }

        // Distance to the path.
        self.path_distance.clear();
        let mut blocked = false;
        let cap_p = p.path_distance_cap as f32;
        match path_seeds {
            Some(seed_fn) => {
                self.seeds_path.clear();
                self.seeds_path.resize(sw * sh, false);
                self.seed_arc.clear();
                self.seed_arc.resize(sw * sh, 0.0);
                let bounds = [
                    g.origin_x + sx0 as f64 * res,
                    g.origin_y + sy0 as f64 * res,
                    g.origin_x + (sx0 + sw as i64) as f64 * res,
                    g.origin_y + (sy0 + sh as i64) as f64 * res,
                ];
                let seeds = &mut self.seeds_path;
                let arc = &mut self.seed_arc;
                let collide = &self.collide;
                let lethal = &self.lethal_distance;
                let need = (self.inflated_radius + 0.5 * p.clearance_distance) as f32;
                let hazard = &self.hazard;
                let hazard_limit = p.path_hazard_threshold;
                let r = range as i64;
                let (mut marked, mut rejected) = (0usize, 0usize);
                let mut mark = |wx: f64, wy: f64, s: f64| {
                    let (fx, fy) = g.world_to_cell_f(wx, wy);
                    let (i, j) = (fx.floor() as i64 - sx0, fy.floor() as i64 - sy0);
                    if i < 0 || j < 0 || i as usize >= sw || j as usize >= sh {
                        return;
                    }
                    // A path cell where the footprint would touch a lethal cell (a path
                    // hugging an obstacle, as a planner without inflation gives) is pushed
                    // out along the distance gradient; one that cannot be, or whose hazard
                    // cost is above the threshold (a path through a hazard), is no target.
                    let (wi, wj) = (i - r, j - r);
                    // Judged only well inside the window (the push needs room for its
                    // gradient); cells near the border are far beyond the rollouts' reach.
                    let in_window = wi >= 2
                        && wj >= 2
                        && (wi as usize) + 2 < width
                        && (wj as usize) + 2 < height;
                    let (mut si, mut sj) = (i, j);
                    if in_window {
                        let k = wj as usize * width + wi as usize;
                        marked += 1;
                        if hazard[k] > hazard_limit {
                            rejected += 1;
                            return;
                        }
                        if collide[k] != 0 {
                            let (u, v) = ((fx - 0.5 - x0) as f32, (fy - 0.5 - y0) as f32);
                            match push_out(lethal, width, height, need, res32, u, v) {
                                Some((u, v)) => {
                                    si = (u + 0.5) as i64 + r;
                                    sj = (v + 0.5) as i64 + r;
                                }
                                None => {
                                    rejected += 1;
                                    return;
                                }
                            }
                        }
                    }
                    let k = sj as usize * sw + si as usize;
                    if !seeds[k] {
                        seeds[k] = true;
                        arc[k] = s as f32;
                    }
                };
                seed_fn(bounds, &mut mark);
                blocked = marked > 0 && rejected as f64 > p.path_blocked_ratio * marked as f64;
                self.path_progress.clear();
                self.path_progress.resize(n, 0.0);
                bounded_nearest_payload(
                    &self.seeds_path,
                    &self.seed_arc,
                    width,
                    height,
                    range,
                    &mut self.scratch,
                    &mut self.d2,
                    &mut self.path_progress,
                );
                self.path_distance.extend(self.d2.iter().map(|&d2| (d2.sqrt() * res32).min(cap_p)));
                for s in &mut self.path_progress {
                    if s.is_nan() {
                        *s = 0.0;
                    }
                }
            }
            None => {
                self.path_distance.resize(n, cap_p);
                self.path_progress.clear();
                self.path_progress.resize(n, 0.0);
            }
        }

        // Weighted per-step cost.
        self.hazard_powered.clear();
        if p.hazard_power == 1.0 {
            self.hazard_powered.extend_from_slice(&self.hazard);
        } else {
            self.hazard_powered.extend(self.hazard.iter().map(|h| h.powf(p.hazard_power)));
        }
        self.stage.clear();
        self.path_align_active = path_seeds.is_some() && !blocked;
        let path_w = if self.path_align_active { p.path_weight } else { 0.0 };
        for k in 0..n {
            self.stage.push(
                p.hazard_weight * self.hazard_powered[k]
                    + path_w * self.path_distance[k]
                    + p.clearance_weight * self.clearance[k],
            );
        }
        Ok(())
    }

    /// Sampling offsets: a point at world `(wx, wy)` has window coordinates
    /// `((wx - robot.0) * inv_res + off.0, ...)` with cell centres at integers.
    pub fn offsets(&self, robot: (f64, f64)) -> (f32, f32, f32) {
        let inv = 1.0 / self.resolution;
        let u = (robot.0 - self.origin.0) * inv - 0.5 - self.x0 as f64;
        let v = (robot.1 - self.origin.1) * inv - 0.5 - self.y0 as f64;
        (inv as f32, u as f32, v as f32)
    }

    /// All components at window coordinates `(u, v)` (bilinear, collision by nearest cell).
    pub fn sample(&self, u: f32, v: f32) -> FieldSample {
        // Off the window (never reached by a rollout, the window covers the reach): a
        // collision without stage cost, as in `sample_stage`.
        let off = FieldSample {
            hazard: 0.0,
            hazard_powered: 0.0,
            path_distance: 0.0,
            clearance: 0.0,
            progress: 0.0,
            collides: true,
        };
        if !(u >= 0.0 && v >= 0.0) {
            return off;
        }
        let (iu, iv) = (u as usize, v as usize);
        if iu + 1 >= self.width || iv + 1 >= self.height {
            return off;
        }
        let (fx, fy) = (u - iu as f32, v - iv as f32);
        let w = self.width;
        let i = iv * w + iu;
        let bilinear = |f: &[f32]| {
            let top = f[i] + fx * (f[i + 1] - f[i]);
            let bottom = f[i + w] + fx * (f[i + w + 1] - f[i + w]);
            top + fy * (bottom - top)
        };
        let near = i + usize::from(fx >= 0.5) + if fy >= 0.5 { w } else { 0 };
        FieldSample {
            hazard: bilinear(&self.hazard),
            hazard_powered: bilinear(&self.hazard_powered),
            path_distance: bilinear(&self.path_distance),
            clearance: bilinear(&self.clearance),
            progress: self.path_progress[near],
            collides: self.collide[near] != 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng, rngs::SmallRng};

    fn params(radius: f64) -> FieldParams {
        FieldParams {
            reach: 1.0,
            footprint_radius: radius,
            lethal_cost: 1.0,
            unknown_cost: 1.0,
            clearance_distance: 0.2,
            path_distance_cap: 0.5,
            path_hazard_threshold: 0.3,
            path_blocked_ratio: 0.07,
            hazard_weight: 1.0,
            hazard_power: 1.0,
            path_weight: 0.0,
            clearance_weight: 0.0,
        }
    }

    /// Brute-force distance from a point to the nearest lethal cell's square (the outside of
    /// the grid counts as lethal).
    fn clearance(g: &GridGeometry, cells: &[f32], px: f64, py: f64) -> f64 {
        let s = g.resolution;
        let mut best = (px - g.origin_x)
            .min(py - g.origin_y)
            .min(g.origin_x + g.width as f64 * s - px)
            .min(g.origin_y + g.height as f64 * s - py);
        for y in 0..g.height {
            for x in 0..g.width {
                if cells[g.index(x, y)] >= 1.0 {
                    let (x0, y0) = (g.origin_x + x as f64 * s, g.origin_y + y as f64 * s);
                    let dx = (x0 - px).max(0.0).max(px - (x0 + s));
                    let dy = (y0 - py).max(0.0).max(py - (y0 + s));
                    best = best.min(dx.hypot(dy));
                }
            }
        }
        best
    }

    #[test]
    fn collision_flag_is_conservative_and_tight_within_two_cell_diagonals() {
        let mut rng = SmallRng::seed_from_u64(3);
        for case in 0..12 {
            let res = [0.05, 0.1][case % 2];
            let g = GridGeometry::new(50, 40, res, -1.0, 0.5);
            let cells: Vec<f32> =
                (0..g.len()).map(|_| if rng.random_bool(0.02) { 1.0 } else { 0.3 }).collect();
            let grid = CostGridRef::new(g, &cells).unwrap();
            let radius = rng.random_range(0.0..0.4);
            let robot = (g.origin_x + 25.0 * res, g.origin_y + 20.0 * res);
            let mut f = CriticFields::default();
            f.build(&grid, robot, &params(radius), None).unwrap();
            let (inv, ou, ov) = f.offsets(robot);
            for _ in 0..400 {
                let (dx, dy) = (rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
                let (px, py) = (robot.0 + dx, robot.1 + dy);
                let s = f.sample(dx as f32 * inv + ou, dy as f32 * inv + ov);
                let c = clearance(&g, &cells, px, py);
                if !s.collides {
                    assert!(
                        c >= radius - 1e-4,
                        "case {case}: free flag at clearance {c} < radius {radius}"
                    );
                }
                if c > radius + 2.0 * SQRT_2 * res + 1e-4 {
                    assert!(!s.collides, "case {case}: flagged at clearance {c} (radius {radius})");
                }
                // Hazard: bilinear between cell centres, independent of the flag.
                assert!((0.0..=1.0).contains(&s.hazard));
            }
        }
    }
}
