//! Pictures of an experiment: per scenario a bird's-eye view of the fused cost map with
//! the world's objects and every method's trajectories (as the paper's Fig. 4), and per
//! LaC run a strip of camera frames with hazard masks and the reasoning text.

use image::{Rgb, RgbImage};

use super::method::Method;
use super::runner::{MapLayers, RunResult, StripFrame};
use crate::font;
use crate::geom::Vec2;
use crate::scenario::Scenario;

const PX_PER_M: f64 = 80.0;

/// Draws `text` with the 8x8 font at `scale` pixels per font pixel.
pub fn draw_text(img: &mut RgbImage, x: i64, y: i64, text: &str, scale: i64, color: [u8; 3]) {
    for (k, c) in text.chars().enumerate() {
        let g = font::glyph(c);
        for (row, bits) in g.iter().enumerate() {
            for col in 0..8 {
                if bits & (1 << col) != 0 {
                    for dy in 0..scale {
                        for dx in 0..scale {
                            put(
                                img,
                                x + (k as i64 * 8 + col) * scale + dx,
                                y + row as i64 * scale + dy,
                                color,
                            );
                        }
                    }
                }
            }
        }
    }
}

fn put(img: &mut RgbImage, x: i64, y: i64, c: [u8; 3]) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, Rgb(c));
    }
}

fn blend(img: &mut RgbImage, x: i64, y: i64, c: [u8; 3], a: f64) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        let p = img.get_pixel_mut(x as u32, y as u32);
        for (channel, &target) in p.0.iter_mut().zip(&c) {
            *channel = (f64::from(*channel) * (1.0 - a) + f64::from(target) * a).round() as u8;
        }
    }
}

/// Heat colour of a cost in [0, 1] (white, yellow, red), black for obstacles.
fn cost_color(cost: f32) -> [u8; 3] {
    if cost >= 1.0 {
        return [20, 20, 20];
    }
    let c = f64::from(cost.clamp(0.0, 1.0));
    let g = 255.0 * (1.0 - c * 0.85);
    let b = 255.0 * (1.0 - c).powi(2);
    [255, g as u8, b as u8]
}

struct View {
    lo: Vec2,
    height_px: u32,
}

impl View {
    fn px(&self, p: Vec2) -> (i64, i64) {
        (
            ((p.x - self.lo.x) * PX_PER_M) as i64,
            self.height_px as i64 - 1 - ((p.y - self.lo.y) * PX_PER_M) as i64,
        )
    }

    fn world(&self, x: u32, y: u32) -> Vec2 {
        Vec2::new(
            self.lo.x + (f64::from(x) + 0.5) / PX_PER_M,
            self.lo.y + (f64::from(self.height_px - 1 - y) + 0.5) / PX_PER_M,
        )
    }
}

fn line(img: &mut RgbImage, a: (i64, i64), b: (i64, i64), c: [u8; 3], thick: i64) {
    let n = (b.0 - a.0).abs().max((b.1 - a.1).abs()).max(1);
    for i in 0..=n {
        let x = a.0 + (b.0 - a.0) * i / n;
        let y = a.1 + (b.1 - a.1) * i / n;
        for dy in -thick / 2..=thick / 2 {
            for dx in -thick / 2..=thick / 2 {
                put(img, x + dx, y + dy, c);
            }
        }
    }
}

/// Bird's-eye picture of one scenario: `map` drawn as heat, the world's objects at the
/// end of the last run, and the trajectories of `runs` coloured by method.
pub fn birds_eye(scenario: &Scenario, map: Option<&MapLayers>, runs: &[&RunResult]) -> RgbImage {
    let (lo, hi) = scenario.world.bounds();
    let margin = 0.4;
    let lo = Vec2::new(lo.x - margin, lo.y - margin);
    let hi = Vec2::new(hi.x + margin, hi.y + margin);
    let w = ((hi.x - lo.x) * PX_PER_M).ceil() as u32;
    let h = ((hi.y - lo.y) * PX_PER_M).ceil() as u32 + 40;
    let view = View { lo, height_px: h - 40 };
    let mut img = RgbImage::from_pixel(w, h, Rgb([255, 255, 255]));
    for y in 0..h - 40 {
        for x in 0..w {
            let p = view.world(x, y);
            if let Some(m) = map
                && let Some((cx, cy)) = m.geometry.world_to_cell(p.x, p.y)
            {
                {
                    let i = m.geometry.index(cx, cy);
                    let c = m.fused[i].max(0.0);
                    if c > 0.0 {
                        img.put_pixel(x, y, Rgb(cost_color(c)));
                    } else if !m.known[i] {
                        img.put_pixel(x, y, Rgb([236, 236, 236]));
                    }
                }
            }
            for o in scenario.world.objects().iter().filter(|o| o.visible) {
                if o.placed().signed_distance(p) <= 0.0 {
                    blend(&mut img, x as i64, y as i64, o.color, 0.55);
                }
            }
        }
    }
    for r in runs {
        let color = r.method.color();
        for pair in r.trajectory.windows(2) {
            let a = view.px(Vec2::new(pair[0].0, pair[0].1));
            let b = view.px(Vec2::new(pair[1].0, pair[1].1));
            line(&mut img, a, b, color, 2);
        }
        if let Some(c) = &r.collision {
            let p = view.px(Vec2::new(c.x, c.y));
            line(&mut img, (p.0 - 6, p.1 - 6), (p.0 + 6, p.1 + 6), [0, 0, 0], 3);
            line(&mut img, (p.0 - 6, p.1 + 6), (p.0 + 6, p.1 - 6), [0, 0, 0], 3);
        }
    }
    let mut x = 6;
    draw_text(&mut img, x, h as i64 - 34, &scenario.name, 2, [0, 0, 0]);
    let y = h as i64 - 16;
    for m in Method::EXTENDED {
        if runs.iter().any(|r| r.method == m) {
            line(&mut img, (x, y + 4), (x + 16, y + 4), m.color(), 4);
            draw_text(&mut img, x + 20, y, m.name(), 1, [0, 0, 0]);
            x += 20 + 8 * m.name().len() as i64 + 16;
        }
    }
    img
}

/// A strip of camera frames with hazard masks tinted red and the report's hazards and
/// reasoning written under each frame.
pub fn strip(frames: &[StripFrame]) -> Option<RgbImage> {
    let first = frames.first()?;
    let (fw, fh) = (first.width, first.height);
    let text_h = 96u32;
    let mut img = RgbImage::from_pixel(fw * frames.len() as u32, fh + text_h, Rgb([255, 255, 255]));
    for (k, f) in frames.iter().enumerate() {
        let ox = k as u32 * fw;
        for y in 0..fh.min(f.height) {
            for x in 0..fw.min(f.width) {
                let i = (y * f.width + x) as usize;
                let mut c = [f.rgb[3 * i], f.rgb[3 * i + 1], f.rgb[3 * i + 2]];
                if f.hazard_mask.get(i).copied().unwrap_or(false) {
                    c = [((u16::from(c[0]) + 255) / 2) as u8, c[1] / 2, c[2] / 2];
                }
                img.put_pixel(ox + x, y, Rgb(c));
            }
        }
        let mut y = fh as i64 + 4;
        draw_text(&mut img, ox as i64 + 4, y, &format!("t = {:.1} s", f.time_s), 1, [0, 0, 0]);
        y += 12;
        for (label, a) in &f.hazards {
            draw_text(&mut img, ox as i64 + 4, y, &format!("{label}: anxiety {a}"), 1, [170, 0, 0]);
            y += 10;
        }
        let per_line = (fw as usize / 8).saturating_sub(1).max(8);
        let words: Vec<&str> = f.reasoning.split_whitespace().collect();
        let mut current = String::new();
        for w in words {
            if current.len() + w.len() + 1 > per_line {
                draw_text(&mut img, ox as i64 + 4, y, &current, 1, [60, 60, 60]);
                y += 10;
                current.clear();
                if y > (fh + text_h) as i64 - 10 {
                    break;
                }
            }
            if !current.is_empty() {
                current.push(' ');
            }
            current.push_str(w);
        }
        if !current.is_empty() && y <= (fh + text_h) as i64 - 10 {
            draw_text(&mut img, ox as i64 + 4, y, &current, 1, [60, 60, 60]);
        }
    }
    Some(img)
}
