//! A faithful re-implementation of the public reference's map update, used as the
//! baseline: hash-map cells, a temporal filter over the last frames' cell sets,
//! per-hazard-cell square kernel stamping and a full rebuild every frame.

use std::collections::{HashMap, HashSet, VecDeque};

use lac_edge::map::{GaussianConfig, GridGeometry};
use nalgebra::{Isometry3, Point3};

/// The reference's map state.
pub struct ReferenceMap {
    pub grid: GridGeometry,
    pub gaussian: GaussianConfig,
    /// Accepted anxiety per cell (the anxiety score map as a dictionary).
    pub anxiety: HashMap<(i32, i32), u8>,
    pub obstacles: HashSet<(i32, i32)>,
    recent: VecDeque<HashMap<(i32, i32), u8>>,
    window: usize,
    min_hits: usize,
}

impl ReferenceMap {
    pub fn new(grid: GridGeometry, gaussian: GaussianConfig) -> Self {
        Self {
            grid,
            gaussian,
            anxiety: HashMap::new(),
            obstacles: HashSet::new(),
            recent: VecDeque::new(),
            window: 6,
            min_hits: 3,
        }
    }

    /// Sets or removes cells: `(cell index, level, label)` on an `n`-wide grid.
    pub fn apply_changes(&mut self, changes: &[(usize, u8, u16)], n: usize) {
        for &(i, l, _) in changes {
            let key = ((i % n) as i32, (i / n) as i32);
            if l > 0 {
                self.anxiety.insert(key, l);
            } else {
                self.anxiety.remove(&key);
            }
        }
    }

    /// Rebuilds the whole cost map from the dictionaries: stamp a square kernel (cut at
    /// the truncation radius) around every hazard cell, keep the max, fuse with obstacles.
    pub fn rebuild(&self) -> Vec<f32> {
        let res = self.grid.resolution;
        let mut cost: HashMap<(i32, i32), f32> = HashMap::new();
        for (&(x, y), &a) in &self.anxiety {
            if a == 0 {
                continue;
            }
            let sigma = self.gaussian.sigma_for_level(a);
            let cut = self.gaussian.truncation_sigmas * sigma * (1.0 + 1e-9);
            let r = (cut / res).floor() as i32;
            for dy in -r..=r {
                for dx in -r..=r {
                    let (tx, ty) = (x + dx, y + dy);
                    if tx < 0
                        || ty < 0
                        || tx >= self.grid.width as i32
                        || ty >= self.grid.height as i32
                    {
                        continue;
                    }
                    let d = f64::from(dx * dx + dy * dy).sqrt() * res;
                    if d > cut {
                        continue;
                    }
                    let v = ((-(d * d) / (2.0 * sigma * sigma)).exp() * f64::from(a) / 3.0)
                        .clamp(0.0, 1.0) as f32;
                    let e = cost.entry((tx, ty)).or_insert(0.0);
                    if v > *e {
                        *e = v;
                    }
                }
            }
        }
        let mut fused = vec![0.0f32; self.grid.len()];
        for (&(x, y), &v) in &cost {
            fused[y as usize * self.grid.width + x as usize] = v;
        }
        for &(x, y) in &self.obstacles {
            fused[y as usize * self.grid.width + x as usize] = 1.0;
        }
        fused
    }

    /// The reference's per-frame path: project every pixel, collect obstacle and hazard
    /// cells, apply the 3-of-6 filter over the recent frames, then rebuild everything.
    #[allow(clippy::too_many_arguments)]
    pub fn integrate_frame(
        &mut self,
        width: usize,
        height: usize,
        (fx, fy, cx, cy): (f64, f64, f64, f64),
        depth_mm: &[u16],
        pixel_hazard: &[u8],
        hazard_levels: &[u8],
        camera_to_world: &Isometry3<f64>,
    ) -> Vec<f32> {
        let mut seen: HashMap<(i32, i32), u8> = HashMap::new();
        for v in 0..height {
            for u in 0..width {
                let i = v * width + u;
                let z = f64::from(depth_mm[i]) * 0.001;
                if !(0.1..=3.0).contains(&z) {
                    continue;
                }
                let p = camera_to_world
                    * Point3::new((u as f64 - cx) / fx * z, (v as f64 - cy) / fy * z, z);
                let Some((gx, gy)) = self.grid.world_to_cell(p.x, p.y) else { continue };
                let key = (gx as i32, gy as i32);
                if (0.05..=1.3).contains(&p.z) {
                    self.obstacles.insert(key);
                }
                let k = pixel_hazard[i];
                if k != 0 {
                    let a = hazard_levels[usize::from(k) - 1];
                    let e = seen.entry(key).or_insert(0);
                    *e = (*e).max(a);
                }
            }
        }
        self.recent.push_back(seen);
        if self.recent.len() > self.window {
            self.recent.pop_front();
        }
        let mut counts: HashMap<(i32, i32), (usize, u8)> = HashMap::new();
        for frame in &self.recent {
            for (&k, &a) in frame {
                let e = counts.entry(k).or_insert((0, 0));
                e.0 += 1;
                e.1 = e.1.max(a);
            }
        }
        for (k, (n, a)) in counts {
            if n >= self.min_hits {
                let e = self.anxiety.entry(k).or_insert(0);
                *e = (*e).max(a);
            }
        }
        self.rebuild()
    }
}
