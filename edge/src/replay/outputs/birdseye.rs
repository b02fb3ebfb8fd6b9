//! A bird's-eye PNG of a replayed map: fused cost in grey (unknown cells mid-grey,
//! obstacles black), hazard cells tinted by label, the trajectory as a blue line with its
//! start (green) and end (red). North (+y) is up.

use std::path::Path;

use image::{Rgb, RgbImage};

use super::OutputError;
use crate::map::CostMapEngine;

/// Largest side of the picture in pixels (cells are drawn as squares of whole pixels).
const TARGET_SIDE: usize = 800;

/// Hazard tints, by label index.
const PALETTE: [[u8; 3]; 6] =
    [[230, 120, 0], [200, 0, 160], [220, 30, 30], [0, 150, 150], [150, 90, 0], [120, 60, 220]];

fn put(img: &mut RgbImage, x: i64, y: i64, colour: [u8; 3]) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, Rgb(colour));
    }
}

/// Writes the picture; `trajectory` is the base positions (m) in time order.
pub fn write_birdseye(
    path: &Path,
    map: &CostMapEngine,
    trajectory: &[(f64, f64)],
) -> Result<(), OutputError> {
    let g = *map.geometry();
    let scale = (TARGET_SIDE / g.width.max(g.height).max(1)).clamp(1, 8);
    let (w, h) = (g.width * scale, g.height * scale);
    let mut img = RgbImage::new(w as u32, h as u32);
    let fused = map.fused();
    let hazard = map.hazard();
    for cy in 0..g.height {
        for cx in 0..g.width {
            let i = g.index(cx, cy);
            let colour = if hazard.is_hazard(i) {
                let tint = PALETTE[usize::from(hazard.labels()[i]) % PALETTE.len()];
                let level = f32::from(hazard.level()[i].max(1)) / 3.0;
                tint.map(|c| (255.0 - (255.0 - f32::from(c)) * (0.5 + 0.5 * level)) as u8)
            } else if fused[i] >= 1.0 {
                [0, 0, 0]
            } else if !map.known(i) && fused[i] <= 0.0 {
                [205, 205, 205]
            } else {
                let v = (255.0 * (1.0 - fused[i].clamp(0.0, 1.0))) as u8;
                [v, v, v]
            };
            let py0 = (g.height - 1 - cy) * scale;
            for dy in 0..scale {
                for dx in 0..scale {
                    img.put_pixel((cx * scale + dx) as u32, (py0 + dy) as u32, Rgb(colour));
                }
            }
        }
    }
    let to_px = |(x, y): (f64, f64)| {
        let fx = (x - g.origin_x) / g.resolution * scale as f64;
        let fy = h as f64 - (y - g.origin_y) / g.resolution * scale as f64;
        (fx, fy)
    };
    for pair in trajectory.windows(2) {
        let (a, b) = (to_px(pair[0]), to_px(pair[1]));
        let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).clamp(1, 100_000);
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            let (x, y) = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
            put(&mut img, x as i64, y as i64, [30, 60, 230]);
        }
    }
    let marker = |img: &mut RgbImage, p: (f64, f64), colour: [u8; 3]| {
        let (x, y) = to_px(p);
        let r = (scale as i64 * 2).max(3);
        for dy in -r..=r {
            for dx in -r..=r {
                if dx * dx + dy * dy <= r * r {
                    put(img, x as i64 + dx, y as i64 + dy, colour);
                }
            }
        }
    };
    if let (Some(&first), Some(&last)) = (trajectory.first(), trajectory.last()) {
        marker(&mut img, first, [0, 170, 0]);
        marker(&mut img, last, [220, 0, 0]);
    }
    img.save(path).map_err(|e| OutputError::write(path, e))
}
