//! Bounded exact Euclidean distance transform: for every cell of a window, the distance
//! (cell centre to cell centre) to the nearest seed cell, exact up to a range of R cells.
//! Row pass then column pass (the separable EDT), with the column pass limited to +-R rows
//! and skipping rows without a seed in range.

/// Reused buffers of [`bounded_squared_distance`] and [`bounded_nearest_payload`].
#[derive(Debug, Default, Clone)]
pub struct DistanceScratch {
    rows: Vec<f32>,
    row_payload: Vec<f32>,
    line: Vec<u32>,
    line_payload: Vec<f32>,
    /// Per seed-domain row: whether any of its output columns has a seed within range.
    live: Vec<bool>,
}

/// Computes squared distances (in cells^2) for an `out_w x out_h` window whose seed mask
/// covers the window grown by `range` cells on every side (`(out_w + 2R) x (out_h + 2R)`,
/// row-major, output cell `(x, y)` is seed cell `(x + R, y + R)`).
///
/// Cells with a seed within `range` cells get their exact squared distance; all others get
/// a value `> range^2` (so `min(sqrt(d2), range)` is exact everywhere).
pub fn bounded_squared_distance(
    seeds: &[bool],
    out_w: usize,
    out_h: usize,
    range: usize,
    scratch: &mut DistanceScratch,
    out: &mut [f32],
) {
    transform::<false>(seeds, &[], out_w, out_h, range, scratch, out, &mut []);
}

/// As [`bounded_squared_distance`], and also the `payload` (one value per seed-domain
/// cell) of a nearest seed for every output cell within range (ties: any nearest seed);
/// cells without a seed within range get `f32::NAN`.
#[allow(clippy::too_many_arguments)]
pub fn bounded_nearest_payload(
    seeds: &[bool],
    payload: &[f32],
    out_w: usize,
    out_h: usize,
    range: usize,
    scratch: &mut DistanceScratch,
    out: &mut [f32],
    out_payload: &mut [f32],
) {
    transform::<true>(seeds, payload, out_w, out_h, range, scratch, out, out_payload);
    let r2 = (range * range) as f32;
    for (p, &d2) in out_payload.iter_mut().zip(out.iter()) {
        if d2 > r2 {
            *p = f32::NAN;
        }
    }
}

/// [`transform_in`] compiled for AVX2 when the CPU has it (the same bits either way: the
/// column pass is element-wise adds, compares and selects).
#[allow(clippy::too_many_arguments)]
fn transform<const PAYLOAD: bool>(
    seeds: &[bool],
    payload: &[f32],
    out_w: usize,
    out_h: usize,
    range: usize,
    scratch: &mut DistanceScratch,
    out: &mut [f32],
    out_payload: &mut [f32],
) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above), the only requirement of a
            // `target_feature` function.
            return unsafe {
                transform_avx2::<PAYLOAD>(
                    seeds,
                    payload,
                    out_w,
                    out_h,
                    range,
                    scratch,
                    out,
                    out_payload,
                )
            };
        }
    }
    transform_in::<PAYLOAD>(seeds, payload, out_w, out_h, range, scratch, out, out_payload)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
fn transform_avx2<const PAYLOAD: bool>(
    seeds: &[bool],
    payload: &[f32],
    out_w: usize,
    out_h: usize,
    range: usize,
    scratch: &mut DistanceScratch,
    out: &mut [f32],
    out_payload: &mut [f32],
) {
    transform_in::<PAYLOAD>(seeds, payload, out_w, out_h, range, scratch, out, out_payload)
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn transform_in<const PAYLOAD: bool>(
    seeds: &[bool],
    payload: &[f32],
    out_w: usize,
    out_h: usize,
    range: usize,
    scratch: &mut DistanceScratch,
    out: &mut [f32],
    out_payload: &mut [f32],
) {
    let seed_w = out_w + 2 * range;
    let seed_h = out_h + 2 * range;
    debug_assert_eq!(seeds.len(), seed_w * seed_h);
    debug_assert_eq!(out.len(), out_w * out_h);
    let far = (range + 1) as u32;
    let DistanceScratch { rows, row_payload, line, line_payload, live } = scratch;
    live.clear();
    rows.clear();
    rows.resize(seed_h * out_w, 0.0);
    line.clear();
    line.resize(seed_w, far);
    if PAYLOAD {
        row_payload.clear();
        row_payload.resize(seed_h * out_w, f32::NAN);
        line_payload.clear();
        line_payload.resize(seed_w, f32::NAN);
    }
    // Row pass: 1-D distance to the nearest seed in the same row, capped at R + 1.
    for yy in 0..seed_h {
        let seed_row = &seeds[yy * seed_w..(yy + 1) * seed_w];
        let mut d = far;
        let mut carried = f32::NAN;
        for (x, &s) in seed_row.iter().enumerate() {
            if s {
                d = 0;
                if PAYLOAD {
                    carried = payload[yy * seed_w + x];
                }
            } else {
                d = (d + 1).min(far);
            }
            line[x] = d;
            if PAYLOAD {
                line_payload[x] = carried;
            }
        }
        d = far;
        for x in (0..seed_w).rev() {
            if seed_row[x] {
                d = 0;
                if PAYLOAD {
                    carried = payload[yy * seed_w + x];
                }
            } else {
                d = (d + 1).min(far);
            }
            if d < line[x] {
                line[x] = d;
                if PAYLOAD {
                    line_payload[x] = carried;
                }
            }
        }
        let row = &mut rows[yy * out_w..(yy + 1) * out_w];
        for (r, &g) in row.iter_mut().zip(&line[range..range + out_w]) {
            *r = (g * g) as f32;
        }
        live.push(line[range..range + out_w].iter().any(|&g| g < far));
        if PAYLOAD {
            row_payload[yy * out_w..(yy + 1) * out_w]
                .copy_from_slice(&line_payload[range..range + out_w]);
        }
    }
    // Column pass: min over the +-R rows of (row distance^2 + dy^2).
    for y in 0..out_h {
        let o = &mut out[y * out_w..(y + 1) * out_w];
        o.fill(f32::MAX);
        if PAYLOAD {
            out_payload[y * out_w..(y + 1) * out_w].fill(f32::NAN);
        }
        for k in 0..=2 * range {
            // A row without a seed within range of any output column only offers
            // candidates > range^2, which never decide a cell within range.
            if !live[y + k] {
                continue;
            }
            let dy = k as f32 - range as f32;
            let dy2 = dy * dy;
            let r = &rows[(y + k) * out_w..(y + k + 1) * out_w];
            if PAYLOAD {
                let rp = &row_payload[(y + k) * out_w..(y + k + 1) * out_w];
                let op = &mut out_payload[y * out_w..(y + 1) * out_w];
                for ((o, op), (&g, &p)) in o.iter_mut().zip(op.iter_mut()).zip(r.iter().zip(rp)) {
                    // Selects, not a branch, so the columns vectorise.
                    let cand = g + dy2;
                    let better = cand < *o;
                    *o = if better { cand } else { *o };
                    *op = if better { p } else { *op };
                }
            } else {
                for (o, &g) in o.iter_mut().zip(r) {
                    *o = o.min(g + dy2);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng, rngs::SmallRng};

    #[test]
    fn matches_brute_force_within_range() {
        let mut rng = SmallRng::seed_from_u64(7);
        for case in 0..30 {
            let out_w = rng.random_range(1..30);
            let out_h = rng.random_range(1..30);
            let range = rng.random_range(0..8);
            let density = [0.002, 0.02, 0.2][case % 3];
            let (sw, sh) = (out_w + 2 * range, out_h + 2 * range);
            let seeds: Vec<bool> = (0..sw * sh).map(|_| rng.random_bool(density)).collect();
            let mut scratch = DistanceScratch::default();
            let mut out = vec![0.0; out_w * out_h];
            bounded_squared_distance(&seeds, out_w, out_h, range, &mut scratch, &mut out);
            for y in 0..out_h {
                for x in 0..out_w {
                    let mut best = f64::INFINITY;
                    for sy in 0..sh {
                        for sx in 0..sw {
                            if seeds[sy * sw + sx] {
                                let dx = sx as f64 - (x + range) as f64;
                                let dy = sy as f64 - (y + range) as f64;
                                best = best.min(dx * dx + dy * dy);
                            }
                        }
                    }
                    let got = out[y * out_w + x] as f64;
                    if best <= (range * range) as f64 {
                        assert_eq!(got, best, "case {case} cell ({x},{y})");
                    } else {
                        assert!(got > (range * range) as f64, "case {case} cell ({x},{y}): {got}");
                    }
                }
            }
        }
    }

    #[test]
    fn payload_comes_from_a_nearest_seed() {
        let mut rng = SmallRng::seed_from_u64(8);
        for case in 0..30 {
            let (out_w, out_h, range) =
                (rng.random_range(1..25), rng.random_range(1..25), rng.random_range(0..7));
            let (sw, sh) = (out_w + 2 * range, out_h + 2 * range);
            let seeds: Vec<bool> = (0..sw * sh).map(|_| rng.random_bool(0.03)).collect();
            let payload: Vec<f32> = (0..sw * sh).map(|i| i as f32).collect();
            let mut scratch = DistanceScratch::default();
            let (mut d2, mut pay) = (vec![0.0; out_w * out_h], vec![0.0; out_w * out_h]);
            bounded_nearest_payload(
                &seeds,
                &payload,
                out_w,
                out_h,
                range,
                &mut scratch,
                &mut d2,
                &mut pay,
            );
            for y in 0..out_h {
                for x in 0..out_w {
                    let (cx, cy) = ((x + range) as f64, (y + range) as f64);
                    let dist2 = |i: usize| {
                        let (sx, sy) = ((i % sw) as f64, (i / sw) as f64);
                        (sx - cx).powi(2) + (sy - cy).powi(2)
                    };
                    let best =
                        (0..sw * sh).filter(|&i| seeds[i]).map(dist2).fold(f64::INFINITY, f64::min);
                    let p = pay[y * out_w + x];
                    if best <= (range * range) as f64 {
                        let i = p as usize;
                        assert!(seeds[i] && dist2(i) == best, "case {case} ({x},{y}): payload {p}");
                    } else {
                        assert!(p.is_nan(), "case {case} ({x},{y}): payload {p} beyond range");
                    }
                }
            }
        }
    }
}
