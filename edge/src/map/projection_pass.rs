//! The per-pixel half of depth projection: back-projects a band of image rows into grid
//! cells with range, height-band and depth-edge tests. Bands are independent, so a frame's
//! rows can be split across threads; the caller merges the bands in row order.

use std::ops::Range;

use super::projection::{HazardMasks, PinholeIntrinsics};

/// Below this many sampled pixels a frame is projected on the calling thread.
pub const PARALLEL_MIN_PIXELS: usize = 32 * 1024;
/// Row bands a large frame is split into (a few per core keeps threads busy).
pub const ROW_CHUNKS: usize = 8;

/// `PixelPoint::flags`: the point is a ray end within obstacle range.
pub const RAY_END: u8 = 1;
/// `PixelPoint::flags`: the point lies in the obstacle height band.
pub const OBSTACLE_HIT: u8 = 2;

/// One sampled pixel that landed in the grid and matters to some layer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelPoint {
    pub cell: u32,
    pub flags: u8,
    /// 0, or `k + 1` for hazard mask `k` when the point counts as that hazard.
    pub hazard: u8,
}

/// What one band of rows produced.
#[derive(Debug, Default)]
pub struct RowChunk {
    pub points: Vec<PixelPoint>,
    pub valid: usize,
    pub dropped_edge: usize,
    pub out_of_grid: usize,
}

/// Everything the pixel loop needs for one frame, in grid-relative cell units.
pub struct PixelPass<'a> {
    /// Depth in metres (0 = no return), row-major.
    pub depth: &'a [f32],
    /// `(u - cx) / fx` per column.
    pub col_ray: &'a [f64],
    pub width: usize,
    pub height: usize,
    pub stride: usize,
    pub min_d: f32,
    pub obs_max: f32,
    pub haz_max: f32,
    pub obstacle_band: (f32, f32),
    pub hazard_band: (f32, f32),
    /// Depth-edge filter: absolute and relative jump limits.
    pub edge: Option<(f32, f32)>,
    pub grid_size: (f64, f64),
    pub grid_width: usize,
    /// Camera axes in world, x and y scaled to cells.
    pub axes: ([f64; 3], [f64; 3], [f64; 3]),
    /// Sensor position: x and y in cells from the grid origin, z in metres.
    pub origin: [f64; 3],
    pub intrinsics: PinholeIntrinsics,
    pub masks: Option<&'a HazardMasks>,
}

impl PixelPass<'_> {
    /// Projects the sampled rows of `rows` (row indices; each a multiple of the stride)
    /// into `out`, replacing what it held.
    pub fn run(&self, rows: Range<usize>, out: &mut RowChunk) {
        out.points.clear();
        out.valid = 0;
        out.dropped_edge = 0;
        out.out_of_grid = 0;
        let (w, h) = (self.width, self.height);
        let (rc0, rc1, rc2) = self.axes;
        let max_d = self.obs_max.max(self.haz_max);
        let (ob_lo, ob_hi) = self.obstacle_band;
        let (hz_lo, hz_hi) = self.hazard_band;
        let (gw, gh) = self.grid_size;
        let depth = self.depth;
        for v in rows.step_by(self.stride) {
            let b = (v as f64 - self.intrinsics.cy) / self.intrinsics.fy;
            // Direction for u: rc0 * a_u + rc1 * b + rc2.
            let row_dir = [rc1[0] * b + rc2[0], rc1[1] * b + rc2[1], rc1[2] * b + rc2[2]];
            let row = &depth[v * w..(v + 1) * w];
            let up = (v > 0).then(|| &depth[(v - 1) * w..v * w]);
            let down = (v + 1 < h).then(|| &depth[(v + 1) * w..(v + 2) * w]);
            let mask_row = self.masks.map(|m| &m.pixel_hazard[v * w..(v + 1) * w]);
            for u in (0..w).step_by(self.stride) {
                let z = row[u];
                if !(z >= self.min_d && z <= max_d) {
                    continue;
                }
                if let Some((abs, rel)) = self.edge {
                    let limit = abs + rel * z;
                    // Loaded depths are finite (no return = 0), so the difference is never NaN.
                    let far = |n: f32| (n - z).abs() > limit;
                    let l = u > 0 && far(row[u - 1]);
                    let r = u + 1 < w && far(row[u + 1]);
                    let above = up.is_some_and(|r| far(r[u]));
                    let below = down.is_some_and(|r| far(r[u]));
                    if l || r || above || below {
                        out.dropped_edge += 1;
                        continue;
                    }
                }
                out.valid += 1;
                let a = self.col_ray[u];
                let zf = f64::from(z);
                let px = self.origin[0] + zf * (rc0[0] * a + row_dir[0]);
                let py = self.origin[1] + zf * (rc0[1] * a + row_dir[1]);
                let pz = (self.origin[2] + zf * (rc0[2] * a + row_dir[2])) as f32;
                // Truncation equals floor for the non-negative coordinates kept here.
                if !(px >= 0.0 && py >= 0.0 && px < gw && py < gh) {
                    out.out_of_grid += 1;
                    continue;
                }
                let mut flags = 0;
                if z <= self.obs_max {
                    flags |= RAY_END;
                    if pz >= ob_lo && pz <= ob_hi {
                        flags |= OBSTACLE_HIT;
                    }
                }
                let hazard = match mask_row {
                    Some(mrow) if z <= self.haz_max && pz >= hz_lo && pz <= hz_hi => mrow[u],
                    _ => 0,
                };
                if flags != 0 || hazard != 0 {
                    let cell = (py as usize * self.grid_width + px as usize) as u32;
                    let point = PixelPoint { cell, flags, hazard };
                    // Neighbouring pixels mostly land in the same cell; a repeat of the
                    // previous point changes nothing in the merge, so it is not kept.
                    if out.points.last() != Some(&point) {
                        out.points.push(point);
                    }
                }
            }
        }
    }
}
