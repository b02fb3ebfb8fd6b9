//! Side-by-side images for the evaluator: the keyframe on the left and the robot's
//! current view on the right, scaled to one height and re-encoded as JPEG.

use image::codecs::jpeg::JpegEncoder;
use image::imageops::FilterType;
use image::{ImageReader, Limits, RgbImage};
use std::io::Cursor;

/// Largest side of an image accepted for composition.
pub const MAX_SIDE: u32 = 4096;

fn decode(jpeg: &[u8], what: &str) -> Result<RgbImage, String> {
    let mut reader = ImageReader::with_format(Cursor::new(jpeg), image::ImageFormat::Jpeg);
    let mut limits = Limits::default();
    limits.max_image_width = Some(MAX_SIDE);
    limits.max_image_height = Some(MAX_SIDE);
    limits.max_alloc = Some(256 << 20);
    reader.limits(limits);
    reader
        .decode()
        .map(|img| img.to_rgb8())
        .map_err(|e| format!("cannot decode the {what} JPEG: {e}"))
}

/// `left | right` as one JPEG; `right` is scaled to `left`'s height.
pub fn side_by_side(left: &[u8], right: &[u8], quality: u8) -> Result<Vec<u8>, String> {
    let left = decode(left, "keyframe")?;
    let right = decode(right, "current")?;
    let height = left.height();
    let right_width = ((u64::from(right.width()) * u64::from(height))
        / u64::from(right.height().max(1)))
    .max(1) as u32;
    let right = if right.height() == height {
        right
    } else {
        image::imageops::resize(&right, right_width, height, FilterType::Triangle)
    };
    let width = left.width() + right.width();
    if width > 2 * MAX_SIDE {
        return Err(format!("side-by-side image would be {width} pixels wide"));
    }
    let mut canvas = RgbImage::new(width, height);
    image::imageops::replace(&mut canvas, &left, 0, 0);
    image::imageops::replace(&mut canvas, &right, i64::from(left.width()), 0);
    let mut out = Vec::new();
    JpegEncoder::new_with_quality(&mut out, quality.clamp(1, 100))
        .encode_image(&canvas)
        .map_err(|e| format!("cannot encode the side-by-side JPEG: {e}"))?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn jpeg(width: u32, height: u32, rgb: [u8; 3]) -> Vec<u8> {
        let img = RgbImage::from_pixel(width, height, image::Rgb(rgb));
        let mut out = Vec::new();
        JpegEncoder::new_with_quality(&mut out, 95).encode_image(&img).unwrap();
        out
    }

    #[test]
    fn left_and_right_halves_keep_their_content() {
        let out =
            side_by_side(&jpeg(64, 48, [250, 10, 10]), &jpeg(32, 24, [10, 10, 250]), 95).unwrap();
        let img = decode(&out, "out").unwrap();
        assert_eq!((img.width(), img.height()), (64 + 64, 48));
        let left = img.get_pixel(20, 20);
        let right = img.get_pixel(100, 20);
        assert!(left[0] > 200 && left[2] < 50, "{left:?}");
        assert!(right[2] > 200 && right[0] < 50, "{right:?}");
    }

    #[test]
    fn garbage_is_an_error() {
        assert!(
            side_by_side(b"not a jpeg", &jpeg(8, 8, [0, 0, 0]), 80)
                .unwrap_err()
                .contains("keyframe")
        );
    }
}
