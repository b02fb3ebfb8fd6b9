//! What an offline replay leaves in its output folder: the final map layers (`.npy` and
//! map_server PGM+YAML), a bird's-eye PNG with the trajectory and the hazard regions, and
//! a summary JSON of frames, hazards per label, timings and counters.

pub mod birdseye;
pub mod hazards;
pub mod layers;
pub mod summary;

pub use birdseye::write_birdseye;
pub use hazards::{HazardRegion, hazard_regions};
pub use layers::{LAYER_NAMES, write_layers};
pub use summary::{FrameTimings, ReplaySummary};

/// Why an output could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error(transparent)]
    Map(#[from] crate::map::MapError),
    #[error("cannot write {path}: {reason}")]
    Write { path: std::path::PathBuf, reason: String },
}

impl OutputError {
    pub(crate) fn write(path: &std::path::Path, reason: impl std::fmt::Display) -> Self {
        OutputError::Write { path: path.to_owned(), reason: reason.to_string() }
    }
}
