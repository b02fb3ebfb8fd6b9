//! Decoding of TUM RGB-D images: 8-bit colour PNGs and 16-bit depth PNGs whose values are
//! 1/5000 m, 0 meaning no reading.

use std::path::Path;

use image::{DynamicImage, RgbImage};

use super::error::TumError;

/// Depth units per metre in TUM RGB-D depth images.
pub const DEPTH_UNITS_PER_METRE: f32 = 5000.0;

/// A depth image in metres, row-major, NaN where the sensor gave no reading.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthMetres {
    pub width: u32,
    pub height: u32,
    pub metres: Vec<f32>,
}

impl DepthMetres {
    /// Depth at column `x`, row `y`, or `None` outside the image.
    pub fn get(&self, x: u32, y: u32) -> Option<f32> {
        if x >= self.width || y >= self.height {
            return None;
        }
        self.metres.get(y as usize * self.width as usize + x as usize).copied()
    }
}

fn decode(path: &Path) -> Result<DynamicImage, TumError> {
    let reader = image::ImageReader::open(path)
        .map_err(|source| TumError::Io { path: path.to_owned(), source })?;
    let reader = reader
        .with_guessed_format()
        .map_err(|source| TumError::Io { path: path.to_owned(), source })?;
    reader.decode().map_err(|source| TumError::Image { path: path.to_owned(), source })
}

/// Reads a colour image as 8-bit RGB (8-bit grey or RGBA images are converted).
pub fn read_colour(path: &Path) -> Result<RgbImage, TumError> {
    match decode(path)? {
        DynamicImage::ImageRgb8(rgb) => Ok(rgb),
        image @ (DynamicImage::ImageRgba8(_)
        | DynamicImage::ImageLuma8(_)
        | DynamicImage::ImageLumaA8(_)) => Ok(image.into_rgb8()),
        other => Err(TumError::BadImage {
            path: path.to_owned(),
            reason: format!("colour image must be 8-bit, found {:?}", other.color()),
        }),
    }
}

/// Reads a 16-bit depth image and converts it to metres.
pub fn read_depth(path: &Path) -> Result<DepthMetres, TumError> {
    let DynamicImage::ImageLuma16(depth) = decode(path)? else {
        return Err(TumError::BadImage {
            path: path.to_owned(),
            reason: "depth image must be 16-bit single-channel".to_owned(),
        });
    };
    let (width, height) = depth.dimensions();
    let metres = depth
        .into_raw()
        .into_iter()
        .map(|value| if value == 0 { f32::NAN } else { f32::from(value) / DEPTH_UNITS_PER_METRE })
        .collect();
    Ok(DepthMetres { width, height, metres })
}
