//! Draws a fused cost map as a PNG for the dashboard: unknown grey, free white, cost
//! from yellow to red, obstacles black, north up, and the robot as a blue disc with a
//! heading line. Large maps are downsampled (max-pooled) to a bounded size.

use image::{ImageEncoder, Rgb, RgbImage, codecs::png::PngEncoder};
use lac_shared::CostMapMsg;

/// Largest side of the drawn image, in pixels.
pub const MAX_SIDE: u32 = 1024;

/// Colour of one OccupancyGrid value.
pub fn colour(value: i8) -> Rgb<u8> {
    match value {
        v if v < 0 => Rgb([128, 128, 128]),
        0 => Rgb([255, 255, 255]),
        v if v >= 100 => Rgb([0, 0, 0]),
        v => {
            // 1..99: yellow (255,230,0) -> red (200,0,0).
            let t = f32::from(v - 1) / 98.0;
            Rgb([(255.0 - 55.0 * t) as u8, (230.0 * (1.0 - t)) as u8, 0])
        }
    }
}

/// Renders the map; `None` for an empty grid.
pub fn render(map: &CostMapMsg) -> Option<RgbImage> {
    if map.width == 0 || map.height == 0 {
        return None;
    }
    let step = map.width.max(map.height).div_ceil(MAX_SIDE).max(1);
    let (w, h) = (map.width.div_ceil(step), map.height.div_ceil(step));
    let mut img = RgbImage::new(w, h);
    for py in 0..h {
        // Image row 0 is the top, i.e. the highest grid row.
        let row_hi = map.height - 1 - py * step;
        for px in 0..w {
            // Max-pool so that a single obstacle or hazard cell stays visible.
            let mut worst: Option<i8> = None;
            for dy in 0..step {
                let Some(row) = row_hi.checked_sub(dy) else { break };
                for dx in 0..step {
                    if let Some(v) = map.get(px * step + dx, row) {
                        worst = Some(worst.map_or(v, |w: i8| w.max(v)));
                    }
                }
            }
            img.put_pixel(px, py, colour(worst.unwrap_or(-1)));
        }
    }
    draw_robot(&mut img, map, step);
    Some(img)
}

fn draw_robot(img: &mut RgbImage, map: &CostMapMsg, step: u32) {
    let pose = &map.robot_pose;
    let scale = map.resolution * f64::from(step);
    let cx = (pose.x - map.origin_x) / scale;
    let cy = f64::from(img.height()) - (pose.y - map.origin_y) / scale;
    let radius = (0.25 / scale).max(2.5);
    let blue = Rgb([20, 90, 230]);
    let mut plot = |x: f64, y: f64| {
        if x >= 0.0 && y >= 0.0 && x < f64::from(img.width()) && y < f64::from(img.height()) {
            img.put_pixel(x as u32, y as u32, blue);
        }
    };
    let r = radius.ceil() as i64;
    for dy in -r..=r {
        for dx in -r..=r {
            if ((dx * dx + dy * dy) as f64) <= radius * radius {
                plot(cx + dx as f64, cy + dy as f64);
            }
        }
    }
    let length = radius * 2.5;
    let steps = (length * 2.0).ceil() as usize;
    for i in 0..=steps {
        let s = length * i as f64 / steps as f64;
        plot(cx + s * pose.yaw.cos(), cy - s * pose.yaw.sin());
    }
}

/// The map as PNG bytes.
pub fn render_png(map: &CostMapMsg) -> Option<Vec<u8>> {
    let img = render(map)?;
    let mut out = Vec::new();
    PngEncoder::new(&mut out)
        .write_image(img.as_raw(), img.width(), img.height(), image::ExtendedColorType::Rgb8)
        .ok()?;
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use lac_shared::Pose2;

    fn map(width: u32, height: u32) -> CostMapMsg {
        CostMapMsg {
            robot_id: "go1".into(),
            stamp: 0.0,
            width,
            height,
            resolution: 0.05,
            origin_x: -1.0,
            origin_y: -1.0,
            robot_pose: Pose2 { x: 0.0, y: 0.0, yaw: 0.0 },
            data: vec![0; (width * height) as usize],
        }
    }

    #[test]
    fn cells_land_north_up_and_the_robot_is_drawn() {
        let mut m = map(40, 40);
        m.data[39 * 40] = 100; // column 0, top row (highest y)
        m.data[39] = -1; // column 39, bottom row
        let img = render(&m).unwrap();
        assert_eq!(*img.get_pixel(0, 0), Rgb([0, 0, 0]));
        assert_eq!(*img.get_pixel(39, 39), Rgb([128, 128, 128]));
        // Robot at world (0,0) = cell (20,20) -> image (20, 20), heading +x.
        assert_eq!(*img.get_pixel(20, 20), Rgb([20, 90, 230]));
        assert_eq!(*img.get_pixel(28, 20), Rgb([20, 90, 230]));
        assert_eq!(*img.get_pixel(20, 28), Rgb([255, 255, 255]));
    }

    #[test]
    fn big_maps_are_max_pooled() {
        let mut m = map(4000, 10);
        m.robot_pose = Pose2 { x: 1e6, y: 1e6, yaw: 0.0 };
        m.data[3999] = 100;
        let img = render(&m).unwrap();
        assert_eq!(img.width(), 1000);
        assert_eq!(*img.get_pixel(999, img.height() - 1), Rgb([0, 0, 0]));
        assert!(render_png(&m).unwrap().starts_with(b"\x89PNG"));
    }

    #[test]
    fn cost_colours_go_from_yellow_to_red() {
        assert_eq!(colour(1), Rgb([255, 230, 0]));
        assert_eq!(colour(99), Rgb([200, 0, 0]));
    }
}
