//! The deterministic edge core and its configuration: the same state machine runs in
//! the zenoh binary (`lac-edge run`) and inside the simulator with a virtual clock.

pub mod config;
pub mod convert;
pub mod edge_core;
pub mod map_summary;
pub mod rates;

pub use config::{CloudConfig, EdgeConfig, EdgeConfigError, KeyframeConfig};
pub use edge_core::{CoreError, EdgeCore, FrameOutput, PlanState};
