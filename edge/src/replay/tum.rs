//! Reader of TUM RGB-D sequence folders (`rgb.txt`, `depth.txt`, `groundtruth.txt` and PNGs):
//! colour and depth associated by time stamp, each pair posed from the interpolated ground
//! truth, frames decoded lazily in time order.

pub mod associate;
pub mod error;
pub mod images;
pub mod lists;
pub mod trajectory;

use std::path::{Path, PathBuf};

use image::RgbImage;
use nalgebra::Isometry3;

pub use associate::{DEFAULT_MAX_DIFFERENCE, associate};
pub use error::TumError;
pub use images::{DEPTH_UNITS_PER_METRE, DepthMetres};
pub use trajectory::Trajectory;

/// One associated colour/depth pair with its ground-truth pose.
#[derive(Debug, Clone)]
pub struct TumFrame {
    /// Colour image time stamp (s); the pose is taken at this time.
    pub stamp: f64,
    /// Depth image time stamp (s).
    pub depth_stamp: f64,
    pub rgb: RgbImage,
    pub depth: DepthMetres,
    /// Camera pose in the ground-truth world frame.
    pub pose: Isometry3<f64>,
}

/// A pair found by association whose images are not decoded yet.
#[derive(Debug, Clone)]
struct PendingFrame {
    stamp: f64,
    depth_stamp: f64,
    rgb_file: PathBuf,
    depth_file: PathBuf,
    pose: Isometry3<f64>,
}

/// An opened TUM RGB-D sequence: the lists are parsed and associated, images are read
/// only when a frame is asked for.
#[derive(Debug, Clone)]
pub struct TumSequence {
    frames: Vec<PendingFrame>,
    unmatched_colour: usize,
    outside_groundtruth: usize,
}

fn read_text(path: &Path) -> Result<String, TumError> {
    std::fs::read_to_string(path).map_err(|source| TumError::Io { path: path.to_owned(), source })
}

fn read_list<T>(
    root: &Path,
    name: &str,
    parse: fn(&str, &str) -> Result<Vec<T>, TumError>,
) -> Result<Vec<T>, TumError> {
    let path = root.join(name);
    let label = path.display().to_string();
    let rows = parse(&read_text(&path)?, &label)?;
    if rows.is_empty() {
        return Err(TumError::Empty { file: label });
    }
    Ok(rows)
}

impl TumSequence {
    /// Opens a sequence folder with the TUM tools' default association bound (0.02 s).
    pub fn open(root: &Path) -> Result<Self, TumError> {
        Self::open_with(root, DEFAULT_MAX_DIFFERENCE)
    }

    /// Opens a sequence folder, pairing colour and depth stamps closer than `max_difference` s.
    pub fn open_with(root: &Path, max_difference: f64) -> Result<Self, TumError> {
        let colour = read_list(root, "rgb.txt", lists::parse_image_list)?;
        let depth = read_list(root, "depth.txt", lists::parse_image_list)?;
        let trajectory =
            Trajectory::new(read_list(root, "groundtruth.txt", lists::parse_groundtruth)?);

        let colour_stamps: Vec<f64> = colour.iter().map(|row| row.stamp).collect();
        let depth_stamps: Vec<f64> = depth.iter().map(|row| row.stamp).collect();
        let pairs = associate(&colour_stamps, &depth_stamps, max_difference);
        let unmatched_colour = colour.len() - pairs.len();

        let mut frames = Vec::with_capacity(pairs.len());
        let mut outside_groundtruth = 0;
        for (i, j) in pairs {
            let Some(pose) = trajectory.pose_at(colour[i].stamp) else {
                outside_groundtruth += 1;
                continue;
            };
            frames.push(PendingFrame {
                stamp: colour[i].stamp,
                depth_stamp: depth[j].stamp,
                rgb_file: root.join(&colour[i].file),
                depth_file: root.join(&depth[j].file),
                pose,
            });
        }
        if outside_groundtruth > 0 {
            tracing::info!(
                outside_groundtruth,
                "dropped frames outside the ground-truth time range"
            );
        }
        Ok(Self { frames, unmatched_colour, outside_groundtruth })
    }

    /// Number of frames the sequence yields.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Colour images that found no depth image within the association bound.
    pub fn unmatched_colour(&self) -> usize {
        self.unmatched_colour
    }

    /// Associated pairs dropped because their colour stamp lies outside the ground truth.
    pub fn outside_groundtruth(&self) -> usize {
        self.outside_groundtruth
    }

    /// Time stamps (colour, s) of the frames, in order.
    pub fn stamps(&self) -> impl Iterator<Item = f64> + '_ {
        self.frames.iter().map(|frame| frame.stamp)
    }

    /// Decodes frame `index` (in time order), or `None` past the end.
    pub fn frame(&self, index: usize) -> Option<Result<TumFrame, TumError>> {
        self.frames.get(index).map(load)
    }

    /// All frames in time order, each decoded when the iterator reaches it.
    pub fn frames(&self) -> impl Iterator<Item = Result<TumFrame, TumError>> + '_ {
        self.frames.iter().map(load)
    }
}

fn load(pending: &PendingFrame) -> Result<TumFrame, TumError> {
    let rgb = images::read_colour(&pending.rgb_file)?;
    let depth = images::read_depth(&pending.depth_file)?;
    if rgb.dimensions() != (depth.width, depth.height) {
        return Err(TumError::BadImage {
            path: pending.depth_file.clone(),
            reason: format!(
                "depth is {}x{} but its colour image {} is {}x{}",
                depth.width,
                depth.height,
                pending.rgb_file.display(),
                rgb.width(),
                rgb.height()
            ),
        });
    }
    Ok(TumFrame {
        stamp: pending.stamp,
        depth_stamp: pending.depth_stamp,
        rgb,
        depth,
        pose: pending.pose,
    })
}
