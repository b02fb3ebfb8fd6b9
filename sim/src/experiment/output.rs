//! Writing an experiment's outputs: the JSON result file, pictures, and for single
//! runs the final map layers as `.npy` arrays and map_server PGM+YAML files with the
//! Gaussian parameters recorded.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;
use lac_edge::map::export::{write_map_server, write_npy};

use super::method::Method;
use super::pictures::{birds_eye, strip};
use super::plan::ExperimentResult;
use super::runner::{MapLayers, RunConfig};
use crate::perception::PerceptionProfile;
use crate::scenario::Scenario;

/// The result as `results.json` holds it: the experiment with the perception profile
/// (name and every parameter) its runs used.
pub fn experiment_json(
    result: &ExperimentResult,
    perception: &PerceptionProfile,
) -> anyhow::Result<serde_json::Value> {
    let mut json = serde_json::to_value(result)?;
    if let Some(object) = json.as_object_mut() {
        object.insert("perception".into(), serde_json::to_value(perception)?);
    }
    Ok(json)
}

/// Writes `results.json`, one bird's-eye PNG per scenario and one strip per LaC run.
pub fn write_experiment(
    dir: &Path,
    result: &ExperimentResult,
    scenarios: &[Scenario],
    perception: &PerceptionProfile,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let json = serde_json::to_vec_pretty(&experiment_json(result, perception)?)?;
    std::fs::write(dir.join("results.json"), json).context("writing results.json")?;
    for scenario in scenarios {
        let runs: Vec<_> = result.runs.iter().filter(|r| r.scenario == scenario.name).collect();
        let map = runs
            .iter()
            .rev()
            .find(|r| r.method == Method::Lac)
            .or_else(|| runs.last())
            .and_then(|r| r.final_map.as_ref());
        let img = birds_eye(scenario, map, &runs);
        let path = dir.join(format!("{}_birds_eye.png", scenario.name));
        img.save(&path).with_context(|| format!("writing {}", path.display()))?;
        for r in runs.iter().filter(|r| r.method.uses_reasoner()) {
            if let Some(img) = strip(&r.strip) {
                let name = format!(
                    "{}_{}_run{}_strip.png",
                    scenario.name,
                    r.method.name().replace('+', "_"),
                    r.run
                );
                img.save(dir.join(&name)).with_context(|| format!("writing {name}"))?;
            }
        }
    }
    Ok(())
}

/// Writes the layers of a run's final map: `.npy` and map_server files per layer.
pub fn write_layers(
    dir: &Path,
    stem: &str,
    layers: &MapLayers,
    config: &RunConfig,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)?;
    let g = &layers.geometry;
    let mut extra = BTreeMap::new();
    extra.insert("gaussian".to_string(), serde_yaml::to_value(config.edge.map.gaussian)?);
    extra.insert("resolution_m".to_string(), g.resolution.into());
    for (name, data) in [
        ("anxiety", &layers.anxiety),
        ("obstacle", &layers.obstacle),
        ("hazard_cost", &layers.hazard_cost),
        ("experience", &layers.experience),
        ("fused", &layers.fused),
    ] {
        write_npy(dir.join(format!("{stem}_{name}.npy")), data, g)?;
        // Anxiety levels 0..3 are written scaled to [0, 1] in the image.
        let scaled: Vec<f32> =
            if name == "anxiety" { data.iter().map(|a| a / 3.0).collect() } else { data.clone() };
        write_map_server(
            dir.join(format!("{stem}_{name}")),
            &scaled,
            |i| layers.known[i],
            g,
            &extra,
        )?;
    }
    Ok(())
}
