//! A copy of the map taken in the frame loop at the recording's map cadence: the fused
//! cost and the layers worth looking at, plus the hazard cells' labels and levels for
//! the markers. Copying is cheap (a few plain arrays); converting happens on the writer.

use crate::map::{CostMapEngine, GridGeometry};

/// The map at robot time `t`.
#[derive(Debug, Clone, PartialEq)]
pub struct MapSample {
    pub t: f64,
    pub geometry: GridGeometry,
    /// Fused cost in [0, 1] (what the planner sees before inflation).
    pub fused: Vec<f32>,
    /// Whether each cell has been observed (or given by a prior).
    pub known: Vec<bool>,
    /// Propagated hazard cost in [0, 1].
    pub hazard_cost: Vec<f32>,
    /// Obstacle cost (0 or 1).
    pub obstacle: Vec<f32>,
    /// Anxiety level 0..=3 of each hazard cell.
    pub hazard_level: Vec<u8>,
    /// Label id of each hazard cell (an index into `label_names`).
    pub hazard_label: Vec<u16>,
    pub label_names: Vec<String>,
}

impl MapSample {
    /// Copies what the recorder writes out of `engine`.
    pub fn capture(engine: &CostMapEngine, t: f64) -> Self {
        let geometry = *engine.geometry();
        Self {
            t,
            geometry,
            fused: engine.fused().to_vec(),
            known: (0..geometry.len()).map(|i| engine.known(i)).collect(),
            hazard_cost: engine.hazard_cost().to_vec(),
            obstacle: engine.obstacle_f32(),
            hazard_level: engine.hazard().level().to_vec(),
            hazard_label: engine.hazard().labels().to_vec(),
            label_names: engine.labels().names().to_vec(),
        }
    }
}
