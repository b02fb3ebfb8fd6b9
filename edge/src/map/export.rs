//! Map outputs: OccupancyGrid values (0 free, 1..99 cost, 100 obstacle, -1 unknown),
//! Nav2 costmap values (0..252, 253 inscribed, 254 lethal, 255 unknown), ROS
//! map_server PGM+YAML files, and `.npy` float32 arrays of every layer.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::edt::{DistanceTransform, FAR};
use super::error::MapError;
use super::grid::GridGeometry;

/// Fused cost in [0, 1] to an OccupancyGrid value.
pub fn occupancy_value(cost: f32, known: bool) -> i8 {
    if !known && cost <= 0.0 {
        -1
    } else if cost >= 1.0 {
        100
    } else if cost <= 0.0 {
        0
    } else {
        (cost * 100.0).round().clamp(1.0, 99.0) as i8
    }
}

/// OccupancyGrid values of a whole grid.
pub fn to_occupancy_grid(cost: &[f32], known: impl Fn(usize) -> bool) -> Vec<i8> {
    cost.iter().enumerate().map(|(i, &c)| occupancy_value(c, known(i))).collect()
}

pub const NAV2_FREE: u8 = 0;
pub const NAV2_INSCRIBED: u8 = 253;
pub const NAV2_LETHAL: u8 = 254;
pub const NAV2_UNKNOWN: u8 = 255;

/// Nav2 costmap values; cells within `inscribed_radius_m` of a lethal cell are 253.
pub fn to_nav2_costs(
    cost: &[f32],
    known: impl Fn(usize) -> bool,
    grid: &GridGeometry,
    inscribed_radius_m: f64,
) -> Vec<u8> {
    let (w, h) = (grid.width, grid.height);
    let reach = inscribed_radius_m / grid.resolution;
    let mut inscribed = vec![FAR; w * h];
    if reach > 0.0 {
        let cap2 = (reach * reach * (1.0 + 1e-9)).floor() as u64;
        DistanceTransform::default().compute(
            w,
            h,
            |x, y| cost[y * w + x] >= 1.0,
            (0, 0),
            w,
            h,
            cap2,
            &mut inscribed,
        );
    }
    cost.iter()
        .enumerate()
        .map(|(i, &c)| {
            if c >= 1.0 {
                NAV2_LETHAL
            } else if inscribed[i] != FAR {
                NAV2_INSCRIBED
            } else if !known(i) && c <= 0.0 {
                NAV2_UNKNOWN
            } else if c <= 0.0 {
                NAV2_FREE
            } else {
                (c * 252.0).round().clamp(1.0, 252.0) as u8
            }
        })
        .collect()
}

/// Writes a `height x width` float32 `.npy` array (`a[y, x]`, row 0 at the origin's y).
pub fn write_npy(
    path: impl AsRef<Path>,
    data: &[f32],
    grid: &GridGeometry,
) -> Result<(), MapError> {
    let path = path.as_ref();
    let array = ndarray::Array2::from_shape_vec((grid.height, grid.width), data.to_vec())
        .map_err(|e| MapError::file(path, e))?;
    ndarray_npy::write_npy(path, &array).map_err(|e| MapError::file(path, e))
}

/// Reads a 2-D float32 or float64 `.npy` array as `(height, width, values)`.
pub fn read_npy_f32(path: impl AsRef<Path>) -> Result<(usize, usize, Vec<f32>), MapError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|e| MapError::file(path, e))?;
    if let Ok(a) = ndarray_npy::ReadNpyExt::read_npy::<&[u8]>(bytes.as_slice()) {
        let a: ndarray::Array2<f32> = a;
        let (h, w) = a.dim();
        return Ok((h, w, a.iter().copied().collect()));
    }
    let a: ndarray::Array2<f64> = ndarray_npy::ReadNpyExt::read_npy(bytes.as_slice())
        .map_err(|e| MapError::file(path, format!("not a 2-D float32/float64 array: {e}")))?;
    let (h, w) = a.dim();
    Ok((h, w, a.iter().map(|&v| v as f32).collect()))
}

/// Writes `{stem}.pgm` and `{stem}.yaml` in map_server form (mode `scale`): known cells
/// as `255 * (1 - cost)`, unknown as 205. `extra` keys (e.g. Gaussian parameters) are
/// added to the YAML; map_server ignores them. Returns the YAML path.
pub fn write_map_server(
    stem: impl AsRef<Path>,
    cost: &[f32],
    known: impl Fn(usize) -> bool,
    grid: &GridGeometry,
    extra: &BTreeMap<String, serde_yaml::Value>,
) -> Result<PathBuf, MapError> {
    let stem = stem.as_ref();
    let pgm_path = stem.with_extension("pgm");
    let yaml_path = stem.with_extension("yaml");
    let (w, h) = (grid.width, grid.height);
    let mut pixels = Vec::with_capacity(w * h);
    for row in (0..h).rev() {
        for x in 0..w {
            let i = row * w + x;
            let c = cost[i];
            pixels.push(if !known(i) && c <= 0.0 {
                205
            } else {
                (255.0 * (1.0 - c.clamp(0.0, 1.0))).round() as u8
            });
        }
    }
    let mut file = format!("P5\n{w} {h}\n255\n").into_bytes();
    file.extend_from_slice(&pixels);
    std::fs::write(&pgm_path, file).map_err(|e| MapError::file(&pgm_path, e))?;
    let image_name =
        pgm_path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let mut yaml = BTreeMap::<String, serde_yaml::Value>::new();
    yaml.insert("image".into(), image_name.into());
    yaml.insert("mode".into(), "scale".into());
    yaml.insert("resolution".into(), grid.resolution.into());
    yaml.insert(
        "origin".into(),
        serde_yaml::to_value([grid.origin_x, grid.origin_y, 0.0]).unwrap_or_default(),
    );
    yaml.insert("negate".into(), 0.into());
    yaml.insert("occupied_thresh".into(), 0.65.into());
    yaml.insert("free_thresh".into(), 0.196.into());
    for (k, v) in extra {
        yaml.insert(k.clone(), v.clone());
    }
    let text = serde_yaml::to_string(&yaml).map_err(|e| MapError::file(&yaml_path, e))?;
    std::fs::write(&yaml_path, text).map_err(|e| MapError::file(&yaml_path, e))?;
    Ok(yaml_path)
}
