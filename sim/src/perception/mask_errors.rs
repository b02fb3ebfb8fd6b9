//! Errors of the simulated segmenter, applied to the label image the edge segments
//! from: a frame where nothing is found, masks eroded or dilated by k pixels (a square
//! window, clipped at the image border), a false-positive blob, and an instance named by
//! its head noun instead of the reasoner's label.

use rand::Rng;

use super::profile::MaskErrorParams;

/// Words that join two objects in a compound label ("chair with a seated person").
const RELATIONS: &[&str] = &["with", "on", "holding", "carrying", "near", "beside", "and", "in"];

/// A row-major label image: instance ids, 0 for none.
pub struct LabelImageMut<'a> {
    pub ids: &'a mut [u16],
    pub width: usize,
    pub height: usize,
    /// (id, label) of the instances in view.
    pub names: &'a mut Vec<(u16, String)>,
}

/// The head noun of a label: the last word before any relation word
/// ("closed door" -> "door", "chair with a seated person" -> "chair").
pub fn head_noun(label: &str) -> String {
    let words: Vec<String> = label.split_whitespace().map(str::to_lowercase).collect();
    let end = words.iter().position(|w| RELATIONS.contains(&w.as_str())).unwrap_or(words.len());
    words[..end].last().cloned().unwrap_or_else(|| label.trim().to_string())
}

/// Pixel bounds `[u0, v0, u1, v1]` (inclusive) of `id`, if present.
fn bounds(ids: &[u16], width: usize, id: u16) -> Option<[usize; 4]> {
    let mut b: Option<[usize; 4]> = None;
    for (i, _) in ids.iter().enumerate().filter(|(_, v)| **v == id) {
        let (u, v) = (i % width, i / width);
        b = Some(match b {
            None => [u, v, u, v],
            Some([a, c, d, e]) => [a.min(u), c.min(v), d.max(u), e.max(v)],
        });
    }
    b
}

/// Counts of `mask` over a clipped window of half-width `k` along one axis, as a test:
/// `all` -> every pixel in the window is set; otherwise any pixel is.
fn filter_line(line: &[bool], k: usize, all: bool, out: &mut Vec<bool>) {
    let n = line.len();
    let mut prefix = vec![0u32; n + 1];
    for (i, &m) in line.iter().enumerate() {
        prefix[i + 1] = prefix[i] + u32::from(m);
    }
    out.clear();
    for i in 0..n {
        let (lo, hi) = (i.saturating_sub(k), (i + k).min(n - 1));
        let count = prefix[hi + 1] - prefix[lo];
        out.push(if all { count as usize == hi - lo + 1 } else { count > 0 });
    }
}

/// Separable square-window filter of a `w x h` mask: erosion (`all`) or dilation.
fn filter_square(mask: &[bool], w: usize, h: usize, k: usize, all: bool) -> Vec<bool> {
    let mut rows = vec![false; w * h];
    let mut line = Vec::with_capacity(w.max(h));
    for y in 0..h {
        filter_line(&mask[y * w..(y + 1) * w], k, all, &mut line);
        rows[y * w..(y + 1) * w].copy_from_slice(&line);
    }
    let mut out = vec![false; w * h];
    let mut column = Vec::with_capacity(h);
    for x in 0..w {
        column.clear();
        column.extend((0..h).map(|y| rows[y * w + x]));
        filter_line(&column, k, all, &mut line);
        for (y, &v) in line.iter().enumerate() {
            out[y * w + x] = v;
        }
    }
    out
}

/// Grows (`offset > 0`, into pixels with no instance) or shrinks (`offset < 0`, leaving
/// no instance) the pixels of `id` by `|offset|` pixels with a square window clipped at
/// the image border: erosion keeps a pixel whose whole window is `id`, dilation takes a
/// free pixel whose window holds an `id` pixel.
pub fn morph_instance(ids: &mut [u16], width: usize, height: usize, id: u16, offset: i32) {
    let k = offset.unsigned_abs() as usize;
    if k == 0 || id == 0 || width == 0 {
        return;
    }
    let Some([u0, v0, u1, v1]) = bounds(ids, width, id) else { return };
    // The region the result can differ in, clipped to the image.
    let (x0, y0) = (u0.saturating_sub(k), v0.saturating_sub(k));
    let (x1, y1) = ((u1 + k).min(width - 1), (v1 + k).min(height - 1));
    let (w, h) = (x1 - x0 + 1, y1 - y0 + 1);
    let mask: Vec<bool> =
        (0..w * h).map(|i| ids[(y0 + i / w) * width + x0 + i % w] == id).collect();
    // Erosion windows that leave the region leave the instance too (or the image, where
    // the region is clipped like the window), so filtering the region alone is exact.
    let filtered = filter_square(&mask, w, h, k, offset < 0);
    for (i, &keep) in filtered.iter().enumerate() {
        let p = (y0 + i / w) * width + x0 + i % w;
        if offset < 0 && ids[p] == id && !keep {
            ids[p] = 0;
        } else if offset > 0 && ids[p] == 0 && keep {
            ids[p] = id;
        }
    }
}

/// Paints a filled disc of `id` centred at (cu, cv).
pub fn paint_blob(
    ids: &mut [u16],
    width: usize,
    height: usize,
    centre: (usize, usize),
    r: usize,
    id: u16,
) {
    let (cu, cv) = (centre.0 as i64, centre.1 as i64);
    let r = r as i64;
    for v in (cv - r).max(0)..=(cv + r).min(height as i64 - 1) {
        for u in (cu - r).max(0)..=(cu + r).min(width as i64 - 1) {
            if (u - cu).pow(2) + (v - cv).pow(2) <= r * r {
                ids[v as usize * width + u as usize] = id;
            }
        }
    }
}

/// Applies every segmentation error of `params` to one frame's label image.
pub fn apply(params: &MaskErrorParams, image: LabelImageMut<'_>, rng: &mut impl Rng) {
    let LabelImageMut { ids, width, height, names } = image;
    if rng.random_bool(params.frame_miss_rate) {
        ids.iter_mut().for_each(|id| *id = 0);
        return;
    }
    for (_, label) in names.iter_mut() {
        if rng.random_bool(params.label_mismatch_rate) {
            *label = head_noun(label);
        }
    }
    if params.mask_boundary_px > 0 {
        let k = params.mask_boundary_px as i32;
        let instances: Vec<u16> = names.iter().map(|n| n.0).collect();
        for id in instances {
            let offset = rng.random_range(-k..=k);
            morph_instance(ids, width, height, id, offset);
        }
    }
    if !names.is_empty() && width > 0 && height > 0 && rng.random_bool(params.false_blob_rate) {
        let id = names[rng.random_range(0..names.len())].0;
        let centre = (rng.random_range(0..width), rng.random_range(0..height));
        paint_blob(ids, width, height, centre, params.false_blob_radius_px as usize, id);
    }
}
