//! Pictures of a sweep: one PNG per swept parameter, success rate (0..1) against the
//! parameter's values, one line per method in the method's colour, with axes, ticks,
//! axis labels and a legend.

use std::path::{Path, PathBuf};

use image::{Rgb, RgbImage};

use super::pictures::draw_text;
use super::sweep_summary::{SweepResult, short_number};

/// Size of one plot in pixels.
pub const PLOT_WIDTH: u32 = 560;
pub const PLOT_HEIGHT: u32 = 380;

const LEFT: i64 = 56;
const RIGHT: i64 = 24;
const TOP: i64 = 48;
const BOTTOM: i64 = 92;
/// Vertical distance between the lines of different methods, so equal rates stay visible.
const DODGE_PX: i64 = 3;

const BLACK: [u8; 3] = [0, 0, 0];
const GREY: [u8; 3] = [90, 90, 90];
const GRID: [u8; 3] = [225, 225, 225];

fn put(img: &mut RgbImage, x: i64, y: i64, c: [u8; 3]) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, Rgb(c));
    }
}

/// A line from `a` to `b`, `thick` pixels wide.
fn line(img: &mut RgbImage, a: (i64, i64), b: (i64, i64), c: [u8; 3], thick: i64) {
    let n = (b.0 - a.0).abs().max((b.1 - a.1).abs()).max(1);
    for i in 0..=n {
        let (x, y) = (a.0 + (b.0 - a.0) * i / n, a.1 + (b.1 - a.1) * i / n);
        for dy in -(thick / 2)..=thick / 2 {
            for dx in -(thick / 2)..=thick / 2 {
                put(img, x + dx, y + dy, c);
            }
        }
    }
}

/// The plot of `parameter`: success rate against its values, one line per method of the
/// sweep. A parameter the sweep does not hold gives axes without lines.
pub fn plot_parameter(result: &SweepResult, parameter: &str) -> RgbImage {
    let (w, h) = (i64::from(PLOT_WIDTH), i64::from(PLOT_HEIGHT));
    let mut img = RgbImage::from_pixel(PLOT_WIDTH, PLOT_HEIGHT, Rgb([255, 255, 255]));
    let mut values: Vec<f64> = result.points_of(parameter).map(|p| p.value).collect();
    values.sort_by(f64::total_cmp);
    values.dedup();
    let (lo, hi) = (values.first().copied().unwrap_or(0.0), values.last().copied().unwrap_or(1.0));
    let (x0, x1, y0, y1) = (LEFT, w - RIGHT, TOP, h - BOTTOM);
    let to_x = |v: f64| {
        if hi > lo {
            x0 + 12 + ((v - lo) / (hi - lo) * (x1 - x0 - 24) as f64).round() as i64
        } else {
            (x0 + x1) / 2
        }
    };
    let to_y = |rate: f64| y1 - (rate.clamp(0.0, 1.0) * (y1 - y0) as f64).round() as i64;

    // Title, grid, axes and ticks.
    let title_scale = if 16 * parameter.len() as i64 <= w - LEFT - RIGHT { 2 } else { 1 };
    draw_text(&mut img, LEFT, 8, parameter, title_scale, BLACK);
    let subtitle =
        format!("{} run(s) per scenario and method; base: {}", result.runs, result.base_perception);
    draw_text(&mut img, LEFT, 26, &subtitle, 1, GREY);
    for k in 0..=4 {
        let rate = f64::from(k) / 4.0;
        let y = to_y(rate);
        line(&mut img, (x0 + 1, y), (x1, y), GRID, 1);
        let label = short_number(rate);
        draw_text(&mut img, x0 - 8 - 8 * label.len() as i64, y - 4, &label, 1, BLACK);
    }
    draw_text(&mut img, 4, y0 - 11, "success rate", 1, BLACK);
    line(&mut img, (x0, y0), (x0, y1), BLACK, 1);
    line(&mut img, (x0, y1), (x1, y1), BLACK, 1);
    for &v in &values {
        let x = to_x(v);
        line(&mut img, (x, y1), (x, y1 + 4), BLACK, 1);
        let label = short_number(v);
        draw_text(&mut img, x - 4 * label.len() as i64, y1 + 8, &label, 1, BLACK);
    }
    let x_label = format!("{parameter} (value)");
    draw_text(&mut img, (x0 + x1) / 2 - 4 * x_label.len() as i64, y1 + 22, &x_label, 1, BLACK);

    // One line per method, dodged apart so that equal rates stay visible.
    let n = result.methods.len() as i64;
    for (k, &method) in result.methods.iter().enumerate() {
        let dodge = (2 * k as i64 - (n - 1)) * DODGE_PX / 2;
        let mut pts: Vec<(i64, i64)> = result
            .points_of(parameter)
            .filter_map(|p| {
                let m = p.methods.iter().find(|m| m.method == method && m.runs > 0)?;
                Some((to_x(p.value), to_y(m.rate()) + dodge))
            })
            .collect();
        pts.sort();
        pts.dedup_by_key(|p| p.0);
        for pair in pts.windows(2) {
            line(&mut img, pair[0], pair[1], method.color(), 3);
        }
        for &(x, y) in &pts {
            for dy in -3..=3 {
                for dx in -3..=3 {
                    put(&mut img, x + dx, y + dy, method.color());
                }
            }
        }
    }

    // Legend under the axis label.
    let (mut x, mut y) = (LEFT, y1 + 44);
    for &method in &result.methods {
        let width = 24 + 8 * method.name().len() as i64 + 20;
        if x + width > w - RIGHT {
            (x, y) = (LEFT, y + 16);
        }
        line(&mut img, (x, y + 4), (x + 16, y + 4), method.color(), 4);
        draw_text(&mut img, x + 22, y, method.name(), 1, BLACK);
        x += width;
    }
    img
}

/// Writes one `<parameter>.png` per swept parameter into `dir`; returns the paths.
pub fn write_sweep_plots(result: &SweepResult, dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let mut written = Vec::new();
    for parameter in result.parameters() {
        let path = dir.join(format!("{parameter}.png"));
        plot_parameter(result, parameter).save(&path)?;
        written.push(path);
    }
    Ok(written)
}
