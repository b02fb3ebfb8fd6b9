//! Exact squared Euclidean distance transform (Felzenszwalb & Huttenlocher) on a
//! rectangle of cells, in integer cell units, with distances beyond a cap reported as
//! "far". Used to propagate each anxiety level's Gaussian through its nearest cell.

/// Squared distance meaning "farther than the cap".
pub const FAR: u32 = u32::MAX;

/// Scratch buffers reused between calls.
#[derive(Debug, Default)]
pub struct DistanceTransform {
    column: Vec<u32>,
    envelope_pos: Vec<i32>,
    envelope_start: Vec<f64>,
    row_f: Vec<u32>,
}

impl DistanceTransform {
    /// For the `src_w x src_h` source mask (row-major, `is_source(i)`), writes into `out`
    /// (`dst_w x dst_h`, placed at `dst_off` inside the source) the squared distance in
    /// cells to the nearest source, or [`FAR`] when it exceeds `cap2` (squared cells).
    #[allow(clippy::too_many_arguments)]
    pub fn compute(
        &mut self,
        src_w: usize,
        src_h: usize,
        is_source: impl Fn(usize, usize) -> bool,
        dst_off: (usize, usize),
        dst_w: usize,
        dst_h: usize,
        cap2: u64,
        out: &mut [u32],
    ) {
        debug_assert!(out.len() >= dst_w * dst_h);
        let cap = cap2.isqrt().min(u64::from(u32::MAX - 1)) as u32;
        let far_col = cap.saturating_add(1);
        // Pass 1: per column, distance to the nearest source in that column.
        self.column.clear();
        self.column.resize(src_w * src_h, far_col);
        for x in 0..src_w {
            let mut last: Option<usize> = None;
            for y in 0..src_h {
                if is_source(x, y) {
                    last = Some(y);
                }
                if let Some(l) = last {
                    self.column[y * src_w + x] = ((y - l) as u32).min(far_col);
                }
            }
            let mut next: Option<usize> = None;
            for y in (0..src_h).rev() {
                if self.column[y * src_w + x] == 0 {
                    next = Some(y);
                }
                if let Some(n) = next {
                    let d = ((n - y) as u32).min(far_col);
                    let slot = &mut self.column[y * src_w + x];
                    if d < *slot {
                        *slot = d;
                    }
                }
            }
        }
        // Pass 2: per destination row, lower envelope of parabolas over the source row.
        for dy in 0..dst_h {
            let y = dy + dst_off.1;
            self.row_f.clear();
            self.row_f.extend((0..src_w).map(|x| {
                let g = self.column[y * src_w + x];
                if g > cap { FAR } else { g * g }
            }));
            let out_row = &mut out[dy * dst_w..(dy + 1) * dst_w];
            lower_envelope(
                &self.row_f,
                dst_off.0,
                out_row,
                cap2,
                &mut self.envelope_pos,
                &mut self.envelope_start,
            );
        }
    }
}

/// 1-D squared distance transform of sampled function `f` (FAR = absent), evaluated
/// at `off .. off + out.len()`; results above `cap2` become FAR.
fn lower_envelope(
    f: &[u32],
    off: usize,
    out: &mut [u32],
    cap2: u64,
    pos: &mut Vec<i32>,
    start: &mut Vec<f64>,
) {
    pos.clear();
    start.clear();
    for (q, &fq) in f.iter().enumerate() {
        if fq == FAR {
            continue;
        }
        let q = q as i32;
        let fq = f64::from(fq);
        loop {
            let Some(&p) = pos.last() else {
                pos.push(q);
                start.push(f64::NEG_INFINITY);
                break;
            };
            let fp = f64::from(f[p as usize]);
            // Intersection of the parabolas rooted at p and q.
            let s = ((fq + f64::from(q * q)) - (fp + f64::from(p * p))) / f64::from(2 * (q - p));
            if s <= *start.last().unwrap_or(&f64::NEG_INFINITY) {
                pos.pop();
                start.pop();
                continue;
            }
            pos.push(q);
            start.push(s);
            break;
        }
    }
    if pos.is_empty() {
        out.fill(FAR);
        return;
    }
    let mut k = 0;
    for (i, slot) in out.iter_mut().enumerate() {
        let x = (off + i) as i32;
        while k + 1 < pos.len() && start[k + 1] < f64::from(x) {
            k += 1;
        }
        // Ties at the boundary: check the neighbour too so the integer result is exact.
        let mut best = u64::MAX;
        for j in [k, (k + 1).min(pos.len() - 1)] {
            let p = pos[j];
            let d = i64::from(x - p);
            let v = (d * d) as u64 + u64::from(f[p as usize]);
            best = best.min(v);
        }
        *slot = if best > cap2 { FAR } else { best as u32 };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng, rngs::SmallRng};

    #[test]
    fn matches_brute_force_on_random_masks() {
        let mut rng = SmallRng::seed_from_u64(7);
        let mut dt = DistanceTransform::default();
        for _ in 0..200 {
            let (w, h) = (rng.random_range(1..40), rng.random_range(1..40));
            let density = rng.random_range(0.0..0.2);
            let mask: Vec<bool> = (0..w * h).map(|_| rng.random_bool(density)).collect();
            let cap2 = rng.random_range(0..400u64);
            let ox = rng.random_range(0..w);
            let oy = rng.random_range(0..h);
            let dw = rng.random_range(1..=w - ox);
            let dh = rng.random_range(1..=h - oy);
            let mut out = vec![0; dw * dh];
            dt.compute(w, h, |x, y| mask[y * w + x], (ox, oy), dw, dh, cap2, &mut out);
            for dy in 0..dh {
                for dx in 0..dw {
                    let (x, y) = (dx + ox, dy + oy);
                    let mut best = u64::MAX;
                    for sy in 0..h {
                        for sx in 0..w {
                            if mask[sy * w + sx] {
                                let ddx = sx as i64 - x as i64;
                                let ddy = sy as i64 - y as i64;
                                best = best.min((ddx * ddx + ddy * ddy) as u64);
                            }
                        }
                    }
                    let expect = if best > cap2 { FAR } else { best as u32 };
                    assert_eq!(out[dy * dw + dx], expect, "cell {x},{y} cap2 {cap2}");
                }
            }
        }
    }
}
