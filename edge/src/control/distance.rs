//! Bounded exact Euclidean distance transform: for every cell of a window, the distance
//! (cell centre to cell centre) to the nearest seed cell, exact up to a range of R cells.
//! Row pass then column pass (the separable EDT), with the column pass limited to +-R rows.

/// Reused buffers of [`bounded_squared_distance`].
#[derive(Debug, Default, Clone)]
pub struct DistanceScratch {
    rows: Vec<f32>,
    line: Vec<u32>,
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
    let seed_w = out_w + 2 * range;
    let seed_h = out_h + 2 * range;
    debug_assert_eq!(seeds.len(), seed_w * seed_h);
    debug_assert_eq!(out.len(), out_w * out_h);
    let far = (range + 1) as u32;
    let DistanceScratch { rows, line } = scratch;
    rows.clear();
    rows.resize(seed_h * out_w, 0.0);
    line.clear();
    line.resize(seed_w, far);
    // Row pass: 1-D distance to the nearest seed in the same row, capped at R + 1.
    for yy in 0..seed_h {
        let seed_row = &seeds[yy * seed_w..(yy + 1) * seed_w];
        let mut d = far;
        for (x, &s) in seed_row.iter().enumerate() {
            d = if s { 0 } else { (d + 1).min(far) };
            line[x] = d;
        }
        d = far;
        for x in (0..seed_w).rev() {
            d = if seed_row[x] { 0 } else { (d + 1).min(far) };
            line[x] = line[x].min(d);
        }
        let row = &mut rows[yy * out_w..(yy + 1) * out_w];
        for (r, &g) in row.iter_mut().zip(&line[range..range + out_w]) {
            *r = (g * g) as f32;
        }
    }
    // Column pass: min over the +-R rows of (row distance^2 + dy^2).
    for y in 0..out_h {
        let o = &mut out[y * out_w..(y + 1) * out_w];
        o.fill(f32::MAX);
        for k in 0..=2 * range {
            let dy = k as f32 - range as f32;
            let dy2 = dy * dy;
            let r = &rows[(y + k) * out_w..(y + k + 1) * out_w];
            for (o, &g) in o.iter_mut().zip(r) {
                *o = o.min(g + dy2);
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
}
