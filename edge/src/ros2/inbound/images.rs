//! `sensor_msgs/Image` and `CompressedImage` to the edge's colour and depth images: colour
//! `rgb8`, `bgr8`, `rgba8`, `bgra8`, `mono8` or a JPEG/PNG, depth `16UC1`/`mono16`
//! (millimetres) or `32FC1` (metres); rows may be padded (`step`), either byte order.

use std::io::Cursor;

use lac_shared::ros2::msgs::sensor_msgs::{CompressedImage, Image};
use lac_shared::{ColorImage, DepthImage};

/// A conversion failure, without the message's context (the caller adds it).
pub type ImageResult<T> = Result<T, String>;

fn checked_rows(image: &Image, bytes_per_pixel: u32, max_side: u32) -> ImageResult<usize> {
    let (w, h) = (image.width, image.height);
    if w == 0 || h == 0 {
        return Err(format!("empty image {w}x{h}"));
    }
    if w > max_side || h > max_side {
        return Err(format!("{w}x{h} exceeds the {max_side}-pixel side limit"));
    }
    let row = u64::from(w) * u64::from(bytes_per_pixel);
    if u64::from(image.step) < row {
        return Err(format!("step {} is shorter than a {w}-pixel row of {row} bytes", image.step));
    }
    let needed = u64::from(image.step) * u64::from(h - 1) + row;
    if (image.data.len() as u64) < needed {
        return Err(format!(
            "data has {} bytes, {w}x{h} with step {} needs {needed}",
            image.data.len(),
            image.step
        ));
    }
    Ok(row as usize)
}

fn rows(image: &Image, row_bytes: usize) -> impl Iterator<Item = &[u8]> {
    let step = image.step as usize;
    (0..image.height as usize).map(move |r| &image.data[r * step..r * step + row_bytes])
}

/// A raw colour image as RGB8.
pub fn color_from_image(image: &Image, max_side: u32) -> ImageResult<ColorImage> {
    let (channels, order): (u32, [usize; 3]) = match image.encoding.as_str() {
        "rgb8" => (3, [0, 1, 2]),
        "bgr8" => (3, [2, 1, 0]),
        "rgba8" => (4, [0, 1, 2]),
        "bgra8" => (4, [2, 1, 0]),
        "mono8" | "8UC1" => (1, [0, 0, 0]),
        other => {
            return Err(format!(
                "colour encoding {other:?} is not supported (rgb8, bgr8, rgba8, bgra8, mono8)"
            ));
        }
    };
    let row_bytes = checked_rows(image, channels, max_side)?;
    let mut data = Vec::with_capacity(image.width as usize * image.height as usize * 3);
    for row in rows(image, row_bytes) {
        for px in row.chunks_exact(channels as usize) {
            data.extend(order.iter().map(|&i| px[i]));
        }
    }
    Ok(ColorImage::rgb8(image.width, image.height, data))
}

/// A compressed colour image (`jpeg`, `png`, or image_transport's `bgr8; jpeg compressed
/// bgr8` form) decoded to RGB8, its size bounded before decoding.
pub fn color_from_compressed(image: &CompressedImage, max_side: u32) -> ImageResult<ColorImage> {
    let format = image.format.to_ascii_lowercase();
    if format.contains("compresseddepth") {
        return Err(format!("format {:?} is compressed depth, not colour", image.format));
    }
    let kind = if format.contains("jpeg") || format.contains("jpg") {
        image::ImageFormat::Jpeg
    } else if format.contains("png") {
        image::ImageFormat::Png
    } else {
        return Err(format!("compressed format {:?} is not supported (jpeg, png)", image.format));
    };
    let mut reader = image::ImageReader::with_format(Cursor::new(&image.data), kind);
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(max_side);
    limits.max_image_height = Some(max_side);
    limits.max_alloc = Some(u64::from(max_side) * u64::from(max_side) * 8);
    reader.limits(limits);
    let decoded = reader.decode().map_err(|e| format!("cannot decode {kind:?}: {e}"))?;
    let rgb = decoded.to_rgb8();
    Ok(ColorImage::rgb8(rgb.width(), rgb.height(), rgb.into_raw()))
}

/// A depth image: `16UC1`/`mono16` as millimetres, `32FC1` as metres.
pub fn depth_from_image(image: &Image, max_side: u32) -> ImageResult<DepthImage> {
    let big_endian = image.is_bigendian != 0;
    match image.encoding.as_str() {
        "16UC1" | "mono16" => {
            let row_bytes = checked_rows(image, 2, max_side)?;
            let mut values = Vec::with_capacity(image.width as usize * image.height as usize);
            for row in rows(image, row_bytes) {
                values.extend(row.chunks_exact(2).map(|b| {
                    let bytes = [b[0], b[1]];
                    if big_endian { u16::from_be_bytes(bytes) } else { u16::from_le_bytes(bytes) }
                }));
            }
            Ok(DepthImage::millimetres(image.width, image.height, values))
        }
        "32FC1" => {
            let row_bytes = checked_rows(image, 4, max_side)?;
            let mut metres = Vec::with_capacity(image.width as usize * image.height as usize);
            for row in rows(image, row_bytes) {
                metres.extend(row.chunks_exact(4).map(|b| {
                    let bytes = [b[0], b[1], b[2], b[3]];
                    let v = if big_endian {
                        f32::from_be_bytes(bytes)
                    } else {
                        f32::from_le_bytes(bytes)
                    };
                    // Negative depth is no reading, as NaN and infinity are.
                    if v.is_finite() && v > 0.0 { v } else { f32::NAN }
                }));
            }
            Ok(DepthImage::metres(image.width, image.height, metres))
        }
        other => Err(format!("depth encoding {other:?} is not supported (16UC1, mono16, 32FC1)")),
    }
}
