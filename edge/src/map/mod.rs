//! The hazard cost-map engine: grid geometry, depth projection, the obstacle, hazard
//! and experience layers, Gaussian propagation of anxiety into cost, and fusion into
//! the navigation map, all with bounded incremental updates on dense arrays.

pub mod anxiety;
pub mod config;
pub mod depth_frame;
pub mod dirty;
pub mod edt;
pub mod engine;
pub mod error;
pub mod experience;
pub mod export;
pub mod grid;
pub mod hazard;
pub mod hazard_memory;
pub mod inflation;
pub mod masks;
pub mod obstacle;
pub mod prior;
pub mod prior_files;
pub mod projection;
mod projection_bands;
mod projection_pass;
pub mod propagate;
pub mod reach;
pub mod snapshot;

pub use anxiety::Anxiety;
pub use config::{
    ForgettingPolicy, GaussianConfig, HazardConfig, MAX_REACH_LIMIT_M, MapConfig,
    PropagationAlgorithm, ReachMode, SigmaMethod,
};
pub use depth_frame::{DepthFrame, DepthPixels, PinholeIntrinsics};
pub use dirty::DirtyCells;
pub use engine::{CostMapEngine, UpdateSummary};
pub use error::MapError;
pub use experience::EventGaussian;
pub use grid::{CellRect, GridGeometry};
pub use hazard::{LabelTable, NO_LABEL};
pub use inflation::InflationConfig;
pub use masks::{HazardMasks, MaskedHazard};
pub use prior::PriorMap;
pub use prior_files::PriorMapFiles;
pub use reach::ReachLayer;
pub use snapshot::MapSnapshot;
