//! The per-pixel half of depth projection: back-projects a band of image rows into grid
//! cells with range, height-band and depth-edge tests. Each row is first turned into one
//! packed point per pixel by a branch-free loop the compiler vectorises, then compacted;
//! bands are independent, so the caller may split rows across threads and merge in order.

use std::ops::Range;

use super::projection::{HazardMasks, PinholeIntrinsics};

/// `PixelPoint::flags`: the point is a ray end within obstacle range.
pub const RAY_END: u8 = 1;
/// `PixelPoint::flags`: the point lies in the obstacle height band.
pub const OBSTACLE_HIT: u8 = 2;

/// One sampled pixel that landed in the grid and matters to some layer, packed as
/// `cell | flags << 32 | hazard << 40` (hazard: 0, or `k + 1` for hazard mask `k`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelPoint(u64);

impl PixelPoint {
    pub fn cell(self) -> u32 {
        self.0 as u32
    }

    pub fn flags(self) -> u8 {
        (self.0 >> 32) as u8
    }

    pub fn hazard(self) -> u8 {
        (self.0 >> 40) as u8
    }

    /// Whether the point matters to any layer (a ray end, an obstacle or a hazard).
    fn matters(self) -> bool {
        self.0 >> 32 != 0
    }
}

/// What one band of rows produced.
#[derive(Debug, Default)]
pub struct RowChunk {
    pub points: Vec<PixelPoint>,
    pub valid: usize,
    pub dropped_edge: usize,
    pub out_of_grid: usize,
    /// One packed point per sampled pixel of the row in progress.
    row_points: Vec<u64>,
    /// Points appended recently (see [`compact`]); 0 = empty.
    recent: Vec<u64>,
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
    /// A row of zeros as long as the image is wide (the hazard row when there are no masks).
    pub no_hazard_row: &'a [u8],
}

/// One image row and its neighbours (a missing neighbour row is the row itself, which
/// never counts as a depth jump).
struct RowView<'a> {
    z: &'a [f32],
    up: &'a [f32],
    down: &'a [f32],
    hazard: &'a [u8],
    /// Ray direction for column ray `a`: `axes.0 * a + dir`.
    dir: [f64; 3],
}

/// Per-pixel counters of one row.
#[derive(Default)]
struct RowCounts {
    valid: u32,
    dropped_edge: u32,
    out_of_grid: u32,
}

impl RowCounts {
    #[inline(always)]
    fn add(&mut self, (valid, edge, out): (bool, bool, bool)) {
        self.valid += u32::from(valid);
        self.dropped_edge += u32::from(edge);
        self.out_of_grid += u32::from(out);
    }
}

impl PixelPass<'_> {
    fn max_depth(&self) -> f32 {
        self.obs_max.max(self.haz_max)
    }

    /// Projects the sampled rows of `rows` (row indices; each a multiple of the stride)
    /// into `out`, replacing what it held.
    pub fn run(&self, rows: Range<usize>, out: &mut RowChunk) {
        out.points.clear();
        out.valid = 0;
        out.dropped_edge = 0;
        out.out_of_grid = 0;
        out.recent.clear();
        out.recent.resize(RECENT_POINTS, 0);
        let (w, h) = (self.width, self.height);
        let (_, rc1, rc2) = self.axes;
        let depth = self.depth;
        let mut row_points = std::mem::take(&mut out.row_points);
        row_points.resize(w.div_ceil(self.stride), 0);
        for v in rows.step_by(self.stride) {
            let b = (v as f64 - self.intrinsics.cy) / self.intrinsics.fy;
            let z = &depth[v * w..(v + 1) * w];
            let view = RowView {
                z,
                up: if v > 0 { &depth[(v - 1) * w..v * w] } else { z },
                down: if v + 1 < h { &depth[(v + 1) * w..(v + 2) * w] } else { z },
                hazard: self
                    .masks
                    .map_or(self.no_hazard_row, |m| &m.pixel_hazard[v * w..(v + 1) * w]),
                dir: [rc1[0] * b + rc2[0], rc1[1] * b + rc2[1], rc1[2] * b + rc2[2]],
            };
            let counts = self.project_row(&view, &mut row_points);
            out.valid += counts.valid as usize;
            out.dropped_edge += counts.dropped_edge as usize;
            out.out_of_grid += counts.out_of_grid as usize;
            compact(&row_points, &mut out.recent, &mut out.points);
        }
        out.row_points = row_points;
    }

    /// Fills `points` with one packed point per sampled column (0 = nothing to record).
    fn project_row(&self, row: &RowView<'_>, points: &mut [u64]) -> RowCounts {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above), the only requirement
            // of a `target_feature(enable = "avx2")` function.
            return unsafe { self.project_row_avx2(row, points) };
        }
        self.project_row_portable(row, points)
    }

    /// The same loop compiled with 256-bit vectors (four f64 lanes).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn project_row_avx2(&self, row: &RowView<'_>, points: &mut [u64]) -> RowCounts {
        self.project_row_portable(row, points)
    }

    #[inline(always)]
    fn project_row_portable(&self, row: &RowView<'_>, points: &mut [u64]) -> RowCounts {
        let w = self.width;
        let mut counts = RowCounts::default();
        if self.stride != 1 || w < 3 {
            for (slot, u) in points.iter_mut().zip((0..w).step_by(self.stride)) {
                let left = row.z[u.saturating_sub(1)];
                let right = row.z[(u + 1).min(w - 1)];
                let (point, c) = self.pixel(row, u, left, right);
                *slot = point;
                counts.add(c);
            }
            return counts;
        }
        for u in [0, w - 1] {
            let (point, c) =
                self.pixel(row, u, row.z[u.saturating_sub(1)], row.z[(u + 1).min(w - 1)]);
            points[u] = point;
            counts.add(c);
        }
        // Interior columns: every neighbour exists, so the loop has no data-dependent
        // branch and no bounds checks once the slices are cut to one length.
        let n = w - 2;
        let (left, centre, right) = (&row.z[..n], &row.z[1..n + 1], &row.z[2..n + 2]);
        let (up, down) = (&row.up[1..n + 1], &row.down[1..n + 1]);
        let (rays, hazard) = (&self.col_ray[1..n + 1], &row.hazard[1..n + 1]);
        let out = &mut points[1..n + 1];
        for i in 0..n {
            let (point, c) = self.classify(
                centre[i],
                [left[i], right[i], up[i], down[i]],
                rays[i],
                hazard[i],
                row.dir,
            );
            out[i] = point;
            counts.add(c);
        }
        counts
    }

    /// One pixel with explicit horizontal neighbours (vertical ones come from `row`).
    #[inline(always)]
    fn pixel(
        &self,
        row: &RowView<'_>,
        u: usize,
        left: f32,
        right: f32,
    ) -> (u64, (bool, bool, bool)) {
        self.classify(
            row.z[u],
            [left, right, row.up[u], row.down[u]],
            self.col_ray[u],
            row.hazard[u],
            row.dir,
        )
    }

    /// Range, depth-edge, grid and height tests of one pixel, without branches. Returns the
    /// packed point (0 when nothing is recorded) and (valid, dropped as edge, out of grid).
    #[inline(always)]
    fn classify(
        &self,
        z: f32,
        neighbours: [f32; 4],
        ray: f64,
        hazard_id: u8,
        dir: [f64; 3],
    ) -> (u64, (bool, bool, bool)) {
        let in_range = (z >= self.min_d) & (z <= self.max_depth());
        // Loaded depths are finite (no return = 0), so no difference is NaN; without the
        // filter the limit is infinite and no jump is ever seen.
        let (abs, rel) = self.edge.unwrap_or((f32::INFINITY, 0.0));
        let limit = abs + rel * z;
        let jump = neighbours.iter().fold(false, |any, &n| any | ((n - z).abs() > limit));
        let valid = in_range & !jump;
        let rc0 = self.axes.0;
        let zf = f64::from(z);
        let px = self.origin[0] + zf * (rc0[0] * ray + dir[0]);
        let py = self.origin[1] + zf * (rc0[1] * ray + dir[1]);
        let pz = (self.origin[2] + zf * (rc0[2] * ray + dir[2])) as f32;
        let (gw, gh) = self.grid_size;
        let in_grid = (px >= 0.0) & (py >= 0.0) & (px < gw) & (py < gh);
        let obstacle_range = z <= self.obs_max;
        let (ob_lo, ob_hi) = self.obstacle_band;
        let (hz_lo, hz_hi) = self.hazard_band;
        let obstacle_hit = obstacle_range & (pz >= ob_lo) & (pz <= ob_hi);
        let flags = (u64::from(obstacle_range) * u64::from(RAY_END))
            | (u64::from(obstacle_hit) * u64::from(OBSTACLE_HIT));
        let hazard_seen = (z <= self.haz_max) & (pz >= hz_lo) & (pz <= hz_hi);
        // A mask rather than a select keeps the loop vectorisable.
        let hazard = u64::from(hazard_id & 0u8.wrapping_sub(u8::from(hazard_seen)));
        // Truncation equals floor for the non-negative coordinates kept here; the casts
        // saturate, so lanes outside the grid compute a harmless value that is discarded.
        let cell =
            (py as i32 as u32).wrapping_mul(self.grid_width as u32).wrapping_add(px as i32 as u32);
        let point = u64::from(cell) | flags << 32 | hazard << 40;
        let kept = valid & in_grid;
        (point * u64::from(kept), (valid, in_range & jump, valid & !in_grid))
    }
}

/// Points remembered by [`compact`] (a power of two).
const RECENT_POINTS: usize = 256;

/// Appends the row's points that matter, dropping a point equal to one seen recently:
/// neighbouring pixels (in a row and between rows) mostly land in the same few cells, and
/// an exact repeat changes nothing in the merge. `recent` is a small direct-mapped table
/// of points already appended, indexed by a hash of the cell.
fn compact(row_points: &[u64], recent: &mut [u64], out: &mut Vec<PixelPoint>) {
    for &p in row_points {
        if !PixelPoint(p).matters() {
            continue;
        }
        let slot = ((p as u32).wrapping_mul(0x9E37_79B1) >> 24) as usize % recent.len();
        if recent[slot] != p {
            recent[slot] = p;
            out.push(PixelPoint(p));
        }
    }
}
