//! Static prior maps in the ROS map_server format (a YAML file naming a PGM or PNG
//! image, resolution, origin, thresholds and mode), sampled into the rolling window.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::error::MapError;
use super::export::write_map_server;
use super::grid::GridGeometry;
use super::obstacle::{PRIOR_FREE, PRIOR_OCCUPIED, PRIOR_UNKNOWN};

/// Largest accepted prior image side in pixels.
const MAX_PRIOR_SIDE: u32 = 20_000;

#[derive(Debug, Deserialize)]
struct MapServerYaml {
    image: String,
    resolution: f64,
    origin: [f64; 3],
    #[serde(default)]
    negate: i64,
    #[serde(default = "default_occupied")]
    occupied_thresh: f64,
    #[serde(default = "default_free")]
    free_thresh: f64,
    #[serde(default = "default_mode")]
    mode: String,
}

fn default_occupied() -> f64 {
    0.65
}
fn default_free() -> f64 {
    0.196
}
fn default_mode() -> String {
    "trinary".into()
}

/// A world-fixed occupancy prior (`PRIOR_FREE`, `PRIOR_OCCUPIED`, `PRIOR_UNKNOWN`).
#[derive(Debug, Clone, PartialEq)]
pub struct PriorMap {
    pub width: usize,
    pub height: usize,
    pub resolution: f64,
    pub origin: [f64; 3],
    /// Row-major with row 0 at the origin's y (the image's bottom row).
    pub cells: Vec<u8>,
}

impl PriorMap {
    /// Loads a map_server YAML and its image (path relative to the YAML's folder).
    pub fn load(yaml_path: impl AsRef<Path>) -> Result<Self, MapError> {
        let yaml_path = yaml_path.as_ref();
        let text = std::fs::read_to_string(yaml_path).map_err(|e| MapError::file(yaml_path, e))?;
        let meta: MapServerYaml =
            serde_yaml::from_str(&text).map_err(|e| MapError::file(yaml_path, e))?;
        if !(meta.resolution.is_finite() && meta.resolution > 0.0) {
            return Err(MapError::file(
                yaml_path,
                format!("resolution {} must be > 0", meta.resolution),
            ));
        }
        if !meta.origin.iter().all(|v| v.is_finite()) {
            return Err(MapError::file(yaml_path, "origin is not finite"));
        }
        if !(0.0..=1.0).contains(&meta.free_thresh)
            || !(0.0..=1.0).contains(&meta.occupied_thresh)
            || meta.free_thresh > meta.occupied_thresh
        {
            return Err(MapError::file(yaml_path, "need 0 <= free_thresh <= occupied_thresh <= 1"));
        }
        let image_path = image_path(yaml_path, &meta.image);
        let reader =
            image::ImageReader::open(&image_path).map_err(|e| MapError::file(&image_path, e))?;
        let reader = reader.with_guessed_format().map_err(|e| MapError::file(&image_path, e))?;
        let (iw, ih) = reader.into_dimensions().map_err(|e| MapError::file(&image_path, e))?;
        if iw == 0 || ih == 0 || iw > MAX_PRIOR_SIDE || ih > MAX_PRIOR_SIDE {
            return Err(MapError::file(&image_path, format!("image {iw}x{ih} out of range")));
        }
        let img = image::ImageReader::open(&image_path)
            .and_then(|r| r.with_guessed_format())
            .map_err(|e| MapError::file(&image_path, e))?
            .decode()
            .map_err(|e| MapError::file(&image_path, e))?
            .to_luma8();
        let (w, h) = (img.width() as usize, img.height() as usize);
        let mut cells = vec![PRIOR_UNKNOWN; w * h];
        for (px, py, pixel) in img.enumerate_pixels() {
            let value = pixel.0[0];
            let y = h - 1 - py as usize;
            cells[y * w + px as usize] = classify(value, &meta).ok_or_else(|| {
                MapError::file(yaml_path, format!("unknown mode `{}`", meta.mode))
            })?;
        }
        Ok(Self { width: w, height: h, resolution: meta.resolution, origin: meta.origin, cells })
    }

    /// Writes the prior as `{stem}.pgm` + `{stem}.yaml` in map_server form (occupied
    /// black, free white, unknown grey), which [`load`](Self::load) reads back to the same
    /// cells; returns the YAML path. The origin's yaw is kept.
    pub fn write_map_server(&self, stem: impl AsRef<Path>) -> Result<PathBuf, MapError> {
        let geometry = GridGeometry::new(
            self.width,
            self.height,
            self.resolution,
            self.origin[0],
            self.origin[1],
        );
        let cost: Vec<f32> =
            self.cells.iter().map(|&c| if c == PRIOR_OCCUPIED { 1.0 } else { 0.0 }).collect();
        let mut extra = BTreeMap::new();
        if self.origin[2] != 0.0 {
            let origin =
                serde_yaml::to_value(self.origin).map_err(|e| MapError::file(stem.as_ref(), e))?;
            extra.insert("origin".to_string(), origin);
        }
        write_map_server(stem, &cost, |i| self.cells[i] != PRIOR_UNKNOWN, &geometry, &extra)
    }

    /// Prior state at a world point (nearest cell); unknown outside the map.
    pub fn sample(&self, wx: f64, wy: f64) -> u8 {
        let (s, c) = (-self.origin[2]).sin_cos();
        let (dx, dy) = (wx - self.origin[0], wy - self.origin[1]);
        let (lx, ly) = (c * dx - s * dy, s * dx + c * dy);
        let (fx, fy) = (lx / self.resolution, ly / self.resolution);
        if !(fx >= 0.0 && fy >= 0.0) {
            return PRIOR_UNKNOWN;
        }
        let (x, y) = (fx as usize, fy as usize);
        if x >= self.width || y >= self.height {
            return PRIOR_UNKNOWN;
        }
        self.cells[y * self.width + x]
    }
}

/// The image a map_server YAML at `yaml_path` names: `image` itself when absolute, else
/// relative to the YAML's folder.
pub(super) fn image_path(yaml_path: &Path, image: &str) -> PathBuf {
    let p = PathBuf::from(image);
    if p.is_absolute() { p } else { yaml_path.parent().unwrap_or(Path::new(".")).join(p) }
}

/// The prior map `config` names (`[map.obstacle] prior_map_yaml`), loaded; `None` without one.
pub fn configured_prior(config: &super::MapConfig) -> Result<Option<PriorMap>, MapError> {
    config.obstacle.prior_map_yaml.as_ref().map(PriorMap::load).transpose()
}

fn classify(value: u8, meta: &MapServerYaml) -> Option<u8> {
    let p = if meta.negate != 0 {
        f64::from(value) / 255.0
    } else {
        (255.0 - f64::from(value)) / 255.0
    };
    match meta.mode.as_str() {
        "trinary" | "scale" => Some(if p > meta.occupied_thresh {
            PRIOR_OCCUPIED
        } else if p < meta.free_thresh {
            PRIOR_FREE
        } else {
            PRIOR_UNKNOWN
        }),
        "raw" => Some(match value {
            255 => PRIOR_UNKNOWN,
            v if f64::from(v) >= meta.occupied_thresh * 100.0 => PRIOR_OCCUPIED,
            _ => PRIOR_FREE,
        }),
        _ => None,
    }
}
