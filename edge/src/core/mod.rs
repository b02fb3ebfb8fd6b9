//! The deterministic edge core and its configuration: the same state machine runs in
//! the protocol node ([`crate::node`]) and inside the simulator with a virtual clock.

pub mod clock;
pub mod config;
pub mod convert;
pub mod counter;
pub mod edge_core;
pub mod hazard_reach;
pub mod map_summary;
pub mod occupancy_cache;
pub mod query_failure;
pub mod rates;
pub mod replay_input;

pub use clock::{Clock, ManualClock, SharedClock};
pub use config::{CloudConfig, EdgeConfig, EdgeConfigError, KeyframeConfig};
pub use counter::{Counter, Counters};
pub use edge_core::{CoreError, EdgeCore, FrameOutput, PlanState};
pub use query_failure::QueryFailure;
