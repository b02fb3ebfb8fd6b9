//! Writing a frame to disk for people to look at: rgb.png, depth.png (16-bit millimetres),
//! depth_preview.png (8-bit), labels.png (false colours), labels_raw.png (16-bit ids) and
//! frame.json (annotations, intrinsics, poses).

use super::frame::RenderedFrame;
use crate::geom::{Pose3, RigidPose};
use image::{ImageBuffer, Luma, Rgb};
use std::path::{Path, PathBuf};

/// Why a frame could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error("cannot create {path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("cannot write {path}: {source}")]
    Image { path: PathBuf, source: image::ImageError },
    #[error("frame buffers do not match {width}x{height}")]
    Shape { width: u32, height: u32 },
    #[error("cannot encode frame.json: {0}")]
    Json(#[from] serde_json::Error),
}

/// A distinct, stable colour per instance id (black for 0).
pub fn label_color(id: u16) -> [u8; 3] {
    if id == 0 {
        return [0, 0, 0];
    }
    // Golden-angle hue walk, full saturation, two brightness levels.
    let h = (f64::from(id) * 137.507_764) % 360.0;
    let v = if id.is_multiple_of(2) { 0.95 } else { 0.75 };
    let c = v;
    let x = c * (1.0 - ((h / 60.0) % 2.0 - 1.0).abs());
    let (r, g, b) = match (h / 60.0) as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    [(r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8]
}

/// Writes the frame's images and `frame.json` into `dir` (created if missing); returns
/// the files written.
pub fn write_frame(frame: &RenderedFrame, dir: &Path) -> Result<Vec<PathBuf>, ExportError> {
    std::fs::create_dir_all(dir).map_err(|source| ExportError::Io { path: dir.into(), source })?;
    let (w, h) = (frame.width, frame.height);
    let shape_err = || ExportError::Shape { width: w, height: h };
    let mut written = Vec::new();
    let mut save = |name: &str, result: Result<(), image::ImageError>| {
        let path = dir.join(name);
        result.map_err(|source| ExportError::Image { path: path.clone(), source })?;
        written.push(path);
        Ok::<_, ExportError>(())
    };

    let rgb: ImageBuffer<Rgb<u8>, _> =
        ImageBuffer::from_raw(w, h, frame.rgb.clone()).ok_or_else(shape_err)?;
    save("rgb.png", rgb.save(dir.join("rgb.png")))?;

    let depth: ImageBuffer<Luma<u16>, _> =
        ImageBuffer::from_raw(w, h, frame.depth_mm.clone()).ok_or_else(shape_err)?;
    save("depth.png", depth.save(dir.join("depth.png")))?;

    let max_mm = frame.depth_mm.iter().copied().max().unwrap_or(0).max(1);
    let preview: ImageBuffer<Luma<u8>, _> =
        ImageBuffer::from_raw(
            w,
            h,
            frame
                .depth_mm
                .iter()
                .map(|&d| {
                    if d == 0 { 0 } else { (255 - (u32::from(d) * 215 / u32::from(max_mm))) as u8 }
                })
                .collect::<Vec<u8>>(),
        )
        .ok_or_else(shape_err)?;
    save("depth_preview.png", preview.save(dir.join("depth_preview.png")))?;

    let labels: ImageBuffer<Rgb<u8>, _> = ImageBuffer::from_raw(
        w,
        h,
        frame.labels.iter().flat_map(|&id| label_color(id)).collect::<Vec<u8>>(),
    )
    .ok_or_else(shape_err)?;
    save("labels.png", labels.save(dir.join("labels.png")))?;

    let raw: ImageBuffer<Luma<u16>, _> =
        ImageBuffer::from_raw(w, h, frame.labels.clone()).ok_or_else(shape_err)?;
    save("labels_raw.png", raw.save(dir.join("labels_raw.png")))?;

    let meta = serde_json::json!({
        "seq": frame.seq,
        "stamp": frame.stamp,
        "width": w,
        "height": h,
        "intrinsics": frame.intrinsics,
        "camera_to_base": pose_json(&frame.camera_to_base),
        "base_in_world": pose_json(&frame.base_in_world),
        "instances": frame.instances,
        "annotations": frame.annotations,
    });
    let path = dir.join("frame.json");
    std::fs::write(&path, serde_json::to_string_pretty(&meta)?)
        .map_err(|source| ExportError::Io { path: path.clone(), source })?;
    written.push(path);
    Ok(written)
}

/// A pose in `frame.json`: translation `{x, y, z}` and rotation `{w, x, y, z}`.
fn pose_json(pose: &Pose3) -> serde_json::Value {
    serde_json::json!({ "translation": pose.translation_vec(), "rotation": pose.rotation_quat() })
}
