//! The final map's layers as files: `map_{layer}.npy` (float32, `a[y, x]`, row 0 at the
//! origin's y) and `map_{layer}.pgm` + `.yaml` (map_server, mode `scale`) per layer.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::OutputError;
use crate::map::CostMapEngine;
use crate::map::export::{write_map_server, write_npy};

/// Layers written, in order.
pub const LAYER_NAMES: [&str; 5] = ["anxiety", "obstacle", "hazard_cost", "experience", "fused"];

/// Writes every layer of `map` into `dir`; returns the files written.
pub fn write_layers(dir: &Path, map: &CostMapEngine) -> Result<Vec<PathBuf>, OutputError> {
    std::fs::create_dir_all(dir).map_err(|e| OutputError::write(dir, e))?;
    let g = *map.geometry();
    let mut extra = BTreeMap::new();
    let gaussian =
        serde_yaml::to_value(map.config().gaussian).map_err(|e| OutputError::write(dir, e))?;
    extra.insert("gaussian".to_string(), gaussian);
    let mut written = Vec::new();
    for name in LAYER_NAMES {
        let data: Vec<f32> = match name {
            "anxiety" => map.anxiety_levels_f32(),
            "obstacle" => map.obstacle_f32(),
            "hazard_cost" => map.hazard_cost().to_vec(),
            "experience" => map.experience().values().to_vec(),
            _ => map.fused().to_vec(),
        };
        let npy = dir.join(format!("map_{name}.npy"));
        write_npy(&npy, &data, &g)?;
        written.push(npy);
        // Anxiety levels 0..3 are scaled to [0, 1] in the image.
        let scaled: Vec<f32> =
            if name == "anxiety" { data.iter().map(|a| a / 3.0).collect() } else { data };
        let yaml = write_map_server(
            dir.join(format!("map_{name}")),
            &scaled,
            |i| map.known(i),
            &g,
            &extra,
        )?;
        written.push(yaml.with_extension("pgm"));
        written.push(yaml);
    }
    Ok(written)
}
