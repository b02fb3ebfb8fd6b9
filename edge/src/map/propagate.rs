//! Gaussian propagation of the anxiety score map into hazard cost, exactly as the
//! paper: `cost(p) = max_i (a_i/3) exp(-|p-mu_i|^2 / (2 sigma_a^2))`, cut at a number of
//! sigmas, recomputed only inside a dirty rectangle by kernel stamping or per-level EDT.
//! With hazard reach each cell's distance is first reduced by its reach `r_i`
//! ([`super::reach`]): sources are grouped by (level, reach), one kernel or EDT each.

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
    config: GaussianConfig,
    resolution: f64,
    footprint_m: f64,
    /// Kernels of reach 0, levels 1..=3.
    kernels: [LevelKernel; 3],
    /// Kernels of reach `r >= 1` cells at index `(r - 1) * 3 + level - 1`, built when used.
    reaching: Vec<Option<LevelKernel>>,
    max_reach_cells: u16,
    algorithm: PropagationAlgorithm,
    edt: DistanceTransform,
    acc: Vec<f32>,
    d2: Vec<u32>,
    counts: Vec<usize>,
}

/// Estimated relative cost of one EDT cell visit versus one stamped kernel cell.
const EDT_CELL_COST: usize = 6;

/// Index of the (level, reach) source class.
#[inline]
fn class_of(level: u8, reach: u16) -> usize {
    usize::from(reach) * 3 + usize::from(level.min(3)) - 1
}

/// The kernel of a source class; classes beyond reach 0 are built by
/// `Propagator::ensure_kernel` before any use.
fn kernel_of<'a>(
    kernels: &'a [LevelKernel; 3],
    reaching: &'a [Option<LevelKernel>],
    class: usize,
) -> &'a LevelKernel {
    match class.checked_sub(3) {
        None => &kernels[class],
        Some(i) => reaching.get(i).and_then(Option::as_ref).unwrap_or(&kernels[class % 3]),
    }
}

impl Propagator {
    pub fn new(config: &GaussianConfig, resolution: f64) -> Self {
        Self::with_footprint(config, resolution, 0.0)
    }

    /// Propagation of the cost a robot of radius `footprint_m` centred at each cell
    /// touches: each kernel evaluated at `max(d - footprint, 0)`.
    pub fn with_footprint(config: &GaussianConfig, resolution: f64, footprint_m: f64) -> Self {
        Self::with_reach(config, resolution, footprint_m, 0)
    }

    /// Propagation whose sources may reach up to `max_reach_cells` cells (see
    /// [`update_reaching`](Self::update_reaching)): each kernel is evaluated at
    /// `max(d - footprint - reach, 0)`.
    pub fn with_reach(
        config: &GaussianConfig,
        resolution: f64,
        footprint_m: f64,
        max_reach_cells: u16,
    ) -> Self {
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
            config: *config,
            resolution,
            footprint_m,
            kernels: [k(1), k(2), k(3)],
            reaching: Vec::new(),
            max_reach_cells,
            algorithm: config.algorithm,
            edt: DistanceTransform::default(),
            acc: Vec::new(),
            d2: Vec::new(),
            counts: Vec::new(),
        }
    }

    pub fn kernels(&self) -> &[LevelKernel; 3] {
        &self.kernels
    }

    /// Largest kernel radius in cells, with the largest reach: how far a change of one
    /// cell reaches.
    pub fn max_radius(&self) -> usize {
        let base = self.kernels.iter().map(|k| k.radius).max().unwrap_or(0);
        if self.max_reach_cells == 0 {
            return base;
        }
        let widest = (1..=3u8)
            .map(|l| {
                self.config.sigma_for_level(l)
                    * self.config.truncation_sigmas
                    * (1.0 + TRUNCATION_TOLERANCE)
            })
            .fold(0.0, f64::max);
        let reach_m = self.footprint_m + f64::from(self.max_reach_cells) * self.resolution;
        base.max(((widest + reach_m) / self.resolution).floor() as usize)
    }

    fn kernel(&self, class: usize) -> &LevelKernel {
        kernel_of(&self.kernels, &self.reaching, class)
    }

    fn ensure_kernel(&mut self, class: usize) {
        if class < 3 {
            return;
        }
        if self.reaching.len() <= class - 3 {
            self.reaching.resize(class - 2, None);
        }
        if self.reaching[class - 3].is_none() {
            let level = (class % 3) as u8 + 1;
            let reach_m = (class / 3) as f64 * self.resolution;
            self.reaching[class - 3] = Some(LevelKernel::new(
                level,
                self.config.sigma_for_level(level),
                self.config.truncation_sigmas,
                self.resolution,
                self.footprint_m + reach_m,
            ));
        }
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
        self.update_inner(levels, None, width, height, dirty, cost)
    }

    /// As [`update`](Self::update), each cell reaching `reach[i]` cells (cut at the
    /// propagator's largest reach): its kernel is evaluated at the distance beyond that.
    pub fn update_reaching(
        &mut self,
        levels: &[u8],
        reach: &[u16],
        width: usize,
        height: usize,
        dirty: CellRect,
        cost: &mut [f32],
    ) -> PropagationStats {
        self.update_inner(levels, Some(reach), width, height, dirty, cost)
    }

    fn update_inner(
        &mut self,
        levels: &[u8],
        reach: Option<&[u16]>,
        width: usize,
        height: usize,
        dirty: CellRect,
        cost: &mut [f32],
    ) -> PropagationStats {
        if dirty.is_empty() {
            return PropagationStats::default();
        }
        let src = dirty.expand(self.max_radius(), width, height);
        let max_reach = self.max_reach_cells;
        let reach_at = |i: usize| reach.map_or(0, |r| r[i].min(max_reach));
        self.counts.clear();
        self.counts.resize(3 * (usize::from(max_reach) + 1), 0);
        for y in src.y0..src.y1 {
            let row = y * width + src.x0..y * width + src.x1;
            for (i, &l) in row.clone().zip(&levels[row]) {
                if l > 0 {
                    self.counts[class_of(l, reach_at(i))] += 1;
                }
            }
        }
        for class in 0..self.counts.len() {
            if self.counts[class] > 0 {
                self.ensure_kernel(class);
            }
        }
        let (dw, dh) = (dirty.width(), dirty.height());
        self.acc.clear();
        self.acc.resize(dw * dh, 0.0);
        let sources: usize = self.counts.iter().sum();
        let present = || (0..self.counts.len()).filter(|&k| self.counts[k] > 0);
        let stamp_cost: usize = present().map(|k| self.counts[k] * self.kernel(k).area).sum();
        let edt_cost: usize = present().count() * (src.area() + dw * dh) * EDT_CELL_COST;
        let use_stamp = match self.algorithm {
            PropagationAlgorithm::Stamp => true,
            PropagationAlgorithm::DistanceTransform => false,
            PropagationAlgorithm::Auto => stamp_cost <= edt_cost,
        };
        if sources > 0 {
            if use_stamp {
                self.stamp(levels, reach_at, width, src, dirty);
            } else {
                self.transform(levels, reach_at, width, src, dirty);
            }
        }
        for (dy, y) in (dirty.y0..dirty.y1).enumerate() {
            cost[y * width + dirty.x0..y * width + dirty.x1]
                .copy_from_slice(&self.acc[dy * dw..(dy + 1) * dw]);
        }
        PropagationStats { cells_written: dw * dh, sources, used_stamp: use_stamp }
    }

    fn stamp(
        &mut self,
        levels: &[u8],
        reach_at: impl Fn(usize) -> u16,
        width: usize,
        src: CellRect,
        dirty: CellRect,
    ) {
        let dw = dirty.width();
        for sy in src.y0..src.y1 {
            for sx in src.x0..src.x1 {
                let i = sy * width + sx;
                let l = levels[i];
                if l == 0 {
                    continue;
                }
                let kernel = kernel_of(&self.kernels, &self.reaching, class_of(l, reach_at(i)));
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
        reach_at: impl Fn(usize) -> u16,
        width: usize,
        src: CellRect,
        dirty: CellRect,
    ) {
        let (dw, dh) = (dirty.width(), dirty.height());
        self.d2.clear();
        self.d2.resize(dw * dh, FAR);
        for class in 0..self.counts.len() {
            if self.counts[class] == 0 {
                continue;
            }
            let level = (class % 3) as u8 + 1;
            let reach = (class / 3) as u16;
            let kernel = kernel_of(&self.kernels, &self.reaching, class);
            self.edt.compute(
                src.width(),
                src.height(),
                |x, y| {
                    let i = (y + src.y0) * width + x + src.x0;
                    levels[i] == level && reach_at(i) == reach
                },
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
