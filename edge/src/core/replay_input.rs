//! What a recording hands the edge core during replay: frames, hazard reports, goals and
//! reasoning failures, each with the robot time it reached the core, plus the set-up a
//! recording may carry (the edge configuration it ran with and the map it started from).

use lac_shared::{Goal, HazardReport, RgbdFrame};

use super::EdgeConfig;
use crate::map::PriorMapFiles;
use crate::map::snapshot::MapSnapshot;

/// One input to [`crate::core::EdgeCore`], in the order the recording delivers it.
#[derive(Debug, Clone)]
pub enum ReplayInput {
    /// A colour/depth frame with its pose; `t` is the core's time for `on_frame`.
    Frame { t: f64, frame: Box<RgbdFrame> },
    /// A hazard report that reached the core at `t`.
    Report { t: f64, report: Box<HazardReport> },
    /// A goal set at `t`.
    Goal { t: f64, goal: Goal },
    /// The reasoning cycle of keyframe `seq` failed at `t`.
    KeyframeFailed { t: f64, seq: u64, reason: String },
}

impl ReplayInput {
    /// The robot time the input reaches the core.
    pub fn time(&self) -> f64 {
        match self {
            Self::Frame { t, .. }
            | Self::Report { t, .. }
            | Self::Goal { t, .. }
            | Self::KeyframeFailed { t, .. } => *t,
        }
    }
}

/// What a recording says about how the run was set up; a plain sensor recording has none.
#[derive(Debug, Clone, Default)]
pub struct ReplaySetup {
    /// The edge configuration the recorded run used.
    pub config: Option<EdgeConfig>,
    /// The map the recorded run started from (e.g. a prior map).
    pub initial_map: Option<MapSnapshot>,
    /// The static prior map (`[map.obstacle] prior_map_yaml`) the recorded run loaded.
    pub prior_map: Option<PriorMapFiles>,
}
