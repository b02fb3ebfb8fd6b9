//! The replay's summary JSON: input, frames, per-frame wall times, hazards per label with
//! their cells, report replay counts, the core's and the reader's counters, the map grid.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use super::OutputError;
use super::hazards::HazardRegion;

/// Wall-clock milliseconds per frame through the core.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct FrameTimings {
    pub mean_ms: f64,
    pub p50_ms: f64,
    pub p95_ms: f64,
    pub max_ms: f64,
}

impl FrameTimings {
    pub fn from_samples(samples: &[f64]) -> Self {
        if samples.is_empty() {
            return Self::default();
        }
        let mut sorted = samples.to_vec();
        sorted.sort_by(f64::total_cmp);
        let at = |q: f64| sorted[((sorted.len() - 1) as f64 * q).round() as usize];
        Self {
            mean_ms: sorted.iter().sum::<f64>() / sorted.len() as f64,
            p50_ms: at(0.5),
            p95_ms: at(0.95),
            max_ms: at(1.0),
        }
    }
}

/// Hazard label summary without the cell list.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HazardSummary {
    pub label: String,
    pub cells: usize,
    pub max_anxiety: u8,
    pub centroid: [f64; 2],
    pub bbox: [f64; 4],
}

impl From<&HazardRegion> for HazardSummary {
    fn from(r: &HazardRegion) -> Self {
        Self {
            label: r.label.clone(),
            cells: r.cells,
            max_anxiety: r.max_anxiety,
            centroid: r.centroid,
            bbox: r.bbox,
        }
    }
}

/// Report replay counts.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ReportCounts {
    /// What answered keyframes: `reports` (a file), `cloud`, `openai`, or `recording`
    /// (nothing but a LaC recording's own reports).
    pub source: String,
    /// Outcomes in the report file.
    pub recorded: usize,
    /// Reports applied to the core.
    pub applied: u64,
    /// Keyframes answered with a failure.
    pub failed: u64,
    /// Answers scheduled after the last frame (never applied).
    pub pending_at_end: usize,
    /// Recorded outcomes never asked for.
    pub unused: usize,
}

/// Everything `summary.json` holds.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ReplaySummary {
    pub input: String,
    /// `rosbag2`, `tum` or `lac`.
    pub input_kind: String,
    pub segmenter: String,
    /// Frames read from the input.
    pub frames_read: u64,
    /// Frames the core processed.
    pub frames_processed: u64,
    pub frames_rejected: u64,
    pub keyframes_sent: u64,
    /// Robot time from the first to the last frame (s).
    pub duration_s: f64,
    /// Wall time of the whole replay (s), reading and decoding included.
    pub wall_s: f64,
    /// Frames processed per wall second.
    pub frames_per_s: f64,
    pub frame_timings: FrameTimings,
    pub hazards: Vec<HazardSummary>,
    pub reports: ReportCounts,
    /// The core's counters by name.
    pub counters: BTreeMap<String, u64>,
    /// The reader's counters (e.g. the frame assembler's) by name.
    pub reader: BTreeMap<String, u64>,
    /// `[width, height]` cells, resolution (m), origin (m).
    pub map: Option<MapInfo>,
    /// Files written, relative to the output folder.
    pub outputs: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapInfo {
    pub width: usize,
    pub height: usize,
    pub resolution: f64,
    pub origin: [f64; 2],
}

impl ReplaySummary {
    pub fn write(&self, path: &Path) -> Result<(), OutputError> {
        let text = serde_json::to_string_pretty(self).map_err(|e| OutputError::write(path, e))?;
        std::fs::write(path, text).map_err(|e| OutputError::write(path, e))
    }
}
