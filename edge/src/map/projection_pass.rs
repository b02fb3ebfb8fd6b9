//! The per-pixel half of depth projection: back-projects a band of image rows into grid
//! cells with range, height-band and depth-edge tests. Each row is first turned into one
//! packed point per pixel by a branch-free loop the compiler vectorises, then compacted;
//! bands are independent, so the caller may split rows across threads and merge in order.

use std::ops::Range;

use super::depth_frame::PinholeIntrinsics;
use super::masks::HazardMasks;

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

    /// Fills `points` with one packed point per sampled column (0 = nothing to record),
    /// with the widest vectors the CPU has.
    fn project_row(&self, row: &RowView<'_>, points: &mut [u64]) -> RowCounts {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512vl")
                && std::arch::is_x86_feature_detected!("avx512bw")
                && std::arch::is_x86_feature_detected!("avx512dq")
            {
                // SAFETY: the CPU has every feature the function is compiled for (checked
                // just above), the only requirement of a `target_feature` function.
                return unsafe { self.project_row_avx512(row, points) };
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: as above, for AVX2.
                return unsafe { self.project_row_avx2(row, points) };
            }
        }
        self.project_row_portable(row, points)
    }

    /// The portable loop compiled with 512-bit vectors (eight f64 lanes).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq")]
    fn project_row_avx512(&self, row: &RowView<'_>, points: &mut [u64]) -> RowCounts {
        self.project_row_portable(row, points)
    }

    /// The portable loop compiled with 256-bit vectors (four f64 lanes).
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
    let mut visit = |p: u64| {
        if !PixelPoint(p).matters() {
            return;
        }
        let slot = ((p as u32).wrapping_mul(0x9E37_79B1) >> 24) as usize % recent.len();
        if recent[slot] != p {
            recent[slot] = p;
            out.push(PixelPoint(p));
        }
    };
    let Some((&first, rest)) = row_points.split_first() else {
        return;
    };
    visit(first);
    // A block whose every point equals the one before it repeats a point already visited,
    // so it is skipped whole (a vectorised test); most of a row is such blocks.
    for (block, before) in rest.chunks(COMPACT_BLOCK).zip(row_points.chunks(COMPACT_BLOCK)) {
        let changed = block.iter().zip(before).fold(0, |acc, (p, q)| acc | (p ^ q));
        if changed != 0 {
            block.iter().for_each(|&p| visit(p));
        }
    }
}

/// Points [`compact`] tests together for repeats.
const COMPACT_BLOCK: usize = 8;

#[cfg(test)]
mod tests {
    use super::*;

    /// Every compiled variant of the row loop gives the same points and counts as the
    /// portable one (the brute-force projection test only reaches the CPU's widest).
    #[test]
    fn row_loop_variants_agree() {
        let (w, h) = (203usize, 3usize);
        let mut seed = 0x2545_F491_4F6C_DD1Du64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        // A smooth ramp with noise, holes and far pixels (depth jumps).
        let depth: Vec<f32> = (0..w * h)
            .map(|i| match next() % 20 {
                0 => 0.0,
                1 => 4.0,
                _ => 0.5 + 0.01 * (i % w) as f32 + (next() % 10) as f32 * 0.001,
            })
            .collect();
        let hazard: Vec<u8> = (0..w).map(|_| (next() % 3) as u8).collect();
        let col_ray: Vec<f64> = (0..w).map(|u| (u as f64 - 101.0) / 150.0).collect();
        let zeros = vec![0u8; w];
        for edge in [None, Some((0.02, 0.01))] {
            let pass = PixelPass {
                depth: &depth,
                col_ray: &col_ray,
                width: w,
                height: h,
                stride: 1,
                min_d: 0.3,
                obs_max: 2.0,
                haz_max: 2.5,
                obstacle_band: (0.1, 0.9),
                hazard_band: (-0.2, 1.5),
                edge,
                grid_size: (120.0, 90.0),
                grid_width: 120,
                axes: ([0.0, -20.0, 0.0], [0.0, 0.0, -1.0], [20.0, 0.0, 0.0]),
                origin: [30.0, 45.0, 0.6],
                intrinsics: PinholeIntrinsics { fx: 150.0, fy: 150.0, cx: 101.0, cy: 1.0 },
                masks: None,
                no_hazard_row: &zeros,
            };
            let row = RowView {
                z: &depth[w..2 * w],
                up: &depth[..w],
                down: &depth[2 * w..],
                hazard: &hazard,
                dir: [20.0, 0.0, 0.0],
            };
            let run = |f: &dyn Fn(&mut [u64]) -> RowCounts| {
                let mut points = vec![0u64; w];
                let c = f(&mut points);
                (points, (c.valid, c.dropped_edge, c.out_of_grid))
            };
            let portable = run(&|p| pass.project_row_portable(&row, p));
            assert!(portable.0.iter().filter(|&&p| p != 0).count() > w / 2);
            assert_eq!(run(&|p| pass.project_row(&row, p)), portable);
            #[cfg(target_arch = "x86_64")]
            {
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: AVX2 is present (checked just above).
                    assert_eq!(run(&|p| unsafe { pass.project_row_avx2(&row, p) }), portable);
                }
                if std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512vl")
                    && std::arch::is_x86_feature_detected!("avx512bw")
                    && std::arch::is_x86_feature_detected!("avx512dq")
                {
                    // SAFETY: every feature of the function is present (checked above).
                    assert_eq!(run(&|p| unsafe { pass.project_row_avx512(&row, p) }), portable);
                }
            }
        }
    }
}
