//! Gaussian propagation of the anxiety score map into hazard cost, exactly as the
//! paper: `cost(p) = max_i (a_i/3) exp(-|p-mu_i|^2 / (2 sigma_a^2))`, cut at a number of
//! sigmas, recomputed only inside a dirty rectangle by kernel stamping or per-level EDT.

use super::config::{GaussianConfig, PropagationAlgorithm};
use super::edt::{DistanceTransform, FAR};
use super::grid::CellRect;

/// Relative tolerance of the truncation test `distance <= k * sigma`.
pub const TRUNCATION_TOLERANCE: f64 = 1e-9;

/// Precomputed kernel of one anxiety level.
#[derive(Debug, Clone)]
pub struct LevelKernel {
    pub level: u8,
    pub sigma_m: f64,
    /// Largest squared distance (in cells^2) inside the truncation.
    pub max_d2: u64,
    /// Largest offset in cells along an axis.
    pub radius: usize,
    /// Cost by squared distance in cells, `0..=max_d2`.
    lut: Vec<f32>,
    /// Per row offset `dy` in `-radius..=radius`: kernel values for `dx` in `-hw..=hw`.
    rows: Vec<Vec<f32>>,
    /// Number of cells in the disc.
    area: usize,
}

impl LevelKernel {
    /// The kernel of `level`; with `offset_m > 0` every distance is first reduced by the
    /// offset (the cost a disc of that radius touches: the kernel dilated by the footprint).
    fn new(
        level: u8,
        sigma_m: f64,
        truncation_sigmas: f64,
        resolution: f64,
        offset_m: f64,
    ) -> Self {
        let cut_m = truncation_sigmas * sigma_m * (1.0 + TRUNCATION_TOLERANCE);
        let reach = (cut_m + offset_m) / resolution;
        let max_d2 = (reach * reach).floor() as u64;
        let radius = max_d2.isqrt() as usize;
        let amplitude = f64::from(level) / 3.0;
        let inv = 1.0 / (2.0 * sigma_m * sigma_m);
        let lut: Vec<f32> = (0..=max_d2)
            .map(|d2| {
                let d = ((d2 as f64).sqrt() * resolution - offset_m).max(0.0);
                if d > cut_m {
                    0.0
                } else {
                    (amplitude * (-(d * d) * inv).exp()).clamp(0.0, 1.0) as f32
                }
            })
            .collect();
        let mut rows = Vec::with_capacity(2 * radius + 1);
        let mut area = 0;
        for dy in -(radius as i64)..=(radius as i64) {
            let rem = max_d2 - (dy * dy) as u64;
            let hw = rem.isqrt() as i64;
            let row: Vec<f32> = (-hw..=hw).map(|dx| lut[(dx * dx + dy * dy) as usize]).collect();
            area += row.len();
            rows.push(row);
        }
        Self { level, sigma_m, max_d2, radius, lut, rows, area }
    }

    /// Cost at squared cell distance `d2` (0 beyond the truncation).
    #[inline]
    pub fn value(&self, d2: u64) -> f32 {
        self.lut.get(d2 as usize).copied().unwrap_or(0.0)
    }
}

/// Work done by one propagation call, for status and the algorithm choice.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PropagationStats {
    pub cells_written: usize,
    pub sources: usize,
    pub used_stamp: bool,
}

/// Exact propagation with reusable scratch space.
#[derive(Debug)]
pub struct Propagator {
    kernels: [LevelKernel; 3],
    algorithm: PropagationAlgorithm,
    edt: DistanceTransform,
    acc: Vec<f32>,
    d2: Vec<u32>,
}

/// Estimated relative cost of one EDT cell visit versus one stamped kernel cell.
const EDT_CELL_COST: usize = 6;

impl Propagator {
    pub fn new(config: &GaussianConfig, resolution: f64) -> Self {
        Self::with_footprint(config, resolution, 0.0)
    }

    /// Propagation of the cost a robot of radius `footprint_m` centred at each cell
    /// touches: each kernel evaluated at `max(d - footprint, 0)`.
    pub fn with_footprint(config: &GaussianConfig, resolution: f64, footprint_m: f64) -> Self {
        let k = |l: u8| {
            LevelKernel::new(
                l,
                config.sigma_for_level(l),
                config.truncation_sigmas,
                resolution,
                footprint_m,
            )
        };
        Self {
            kernels: [k(1), k(2), k(3)],
            algorithm: config.algorithm,
            edt: DistanceTransform::default(),
            acc: Vec::new(),
            d2: Vec::new(),
        }
    }

    pub fn kernels(&self) -> &[LevelKernel; 3] {
        &self.kernels
    }

    /// Largest kernel radius in cells: how far a change of one cell reaches.
    pub fn max_radius(&self) -> usize {
        self.kernels.iter().map(|k| k.radius).max().unwrap_or(0)
    }

    /// Recomputes `cost` (row-major, `width x height`) inside `dirty` from the levels.
    pub fn update(
        &mut self,
        levels: &[u8],
        width: usize,
        height: usize,
        dirty: CellRect,
        cost: &mut [f32],
    ) -> PropagationStats {
        if dirty.is_empty() {
            return PropagationStats::default();
        }
        let reach = self.max_radius();
        let src = dirty.expand(reach, width, height);
        let mut counts = [0usize; 3];
        for y in src.y0..src.y1 {
            for &l in &levels[y * width + src.x0..y * width + src.x1] {
                if l > 0 {
                    counts[usize::from(l.min(3)) - 1] += 1;
                }
            }
        }
        let (dw, dh) = (dirty.width(), dirty.height());
        self.acc.clear();
        self.acc.resize(dw * dh, 0.0);
        let sources: usize = counts.iter().sum();
        let stamp_cost: usize = (0..3).map(|i| counts[i] * self.kernels[i].area).sum();
        let edt_cost: usize =
            (0..3).filter(|&i| counts[i] > 0).map(|_| (src.area() + dw * dh) * EDT_CELL_COST).sum();
        let use_stamp = match self.algorithm {
            PropagationAlgorithm::Stamp => true,
            PropagationAlgorithm::DistanceTransform => false,
            PropagationAlgorithm::Auto => stamp_cost <= edt_cost,
        };
        if sources > 0 {
            if use_stamp {
                self.stamp(levels, width, src, dirty);
            } else {
                self.transform(levels, width, src, dirty, counts);
            }
        }
        for (dy, y) in (dirty.y0..dirty.y1).enumerate() {
            cost[y * width + dirty.x0..y * width + dirty.x1]
                .copy_from_slice(&self.acc[dy * dw..(dy + 1) * dw]);
        }
        PropagationStats { cells_written: dw * dh, sources, used_stamp: use_stamp }
    }

    fn stamp(&mut self, levels: &[u8], width: usize, src: CellRect, dirty: CellRect) {
        let dw = dirty.width();
        for sy in src.y0..src.y1 {
            for sx in src.x0..src.x1 {
                let l = levels[sy * width + sx];
                if l == 0 {
                    continue;
                }
                let kernel = &self.kernels[usize::from(l.min(3)) - 1];
                let r = kernel.radius as i64;
                for (row_index, row) in kernel.rows.iter().enumerate() {
                    let ty = sy as i64 + row_index as i64 - r;
                    if ty < dirty.y0 as i64 || ty >= dirty.y1 as i64 {
                        continue;
                    }
                    let hw = (row.len() / 2) as i64;
                    let x_lo = (sx as i64 - hw).max(dirty.x0 as i64);
                    let x_hi = (sx as i64 + hw + 1).min(dirty.x1 as i64);
                    if x_lo >= x_hi {
                        continue;
                    }
                    let k0 = (x_lo - (sx as i64 - hw)) as usize;
                    let n = (x_hi - x_lo) as usize;
                    let base = (ty as usize - dirty.y0) * dw + (x_lo as usize - dirty.x0);
                    let target = &mut self.acc[base..base + n];
                    for (t, &v) in target.iter_mut().zip(&row[k0..k0 + n]) {
                        *t = t.max(v);
                    }
                }
            }
        }
    }

    fn transform(
        &mut self,
        levels: &[u8],
        width: usize,
        src: CellRect,
        dirty: CellRect,
        counts: [usize; 3],
    ) {
        let (dw, dh) = (dirty.width(), dirty.height());
        self.d2.clear();
        self.d2.resize(dw * dh, FAR);
        for (i, kernel) in self.kernels.iter().enumerate() {
            if counts[i] == 0 {
                continue;
            }
            let level = kernel.level;
            self.edt.compute(
                src.width(),
                src.height(),
                |x, y| levels[(y + src.y0) * width + x + src.x0] == level,
                (dirty.x0 - src.x0, dirty.y0 - src.y0),
                dw,
                dh,
                kernel.max_d2,
                &mut self.d2,
            );
            for (a, &d2) in self.acc.iter_mut().zip(&self.d2) {
                if d2 != FAR {
                    *a = a.max(kernel.value(u64::from(d2)));
                }
            }
        }
    }
}
