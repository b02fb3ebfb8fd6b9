//! The navigation methods compared in the experiment: a reactive geometric map, an
//! E2Map-style posterior map (prebuilt map, costs only after an event), LaC, and LaC
//! with the posterior experience layer on top.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
pub enum Method {
    /// Obstacle layer only, updated online from depth.
    #[serde(rename = "geometric")]
    Geometric,
    /// A prebuilt map of the scene before any event; experience Gaussians after events.
    #[serde(rename = "e2map")]
    E2Map,
    /// The full pipeline: VLM hazards, segmentation, Gaussian costs, online obstacles.
    #[serde(rename = "lac")]
    Lac,
    /// LaC's prior plus the posterior experience layer.
    #[serde(rename = "lac+e2map")]
    LacE2Map,
}

impl Method {
    pub const ALL: [Method; 4] = [Method::Geometric, Method::E2Map, Method::Lac, Method::LacE2Map];

    pub fn name(self) -> &'static str {
        match self {
            Method::Geometric => "geometric",
            Method::E2Map => "e2map",
            Method::Lac => "lac",
            Method::LacE2Map => "lac+e2map",
        }
    }

    pub fn parse(s: &str) -> Result<Self, String> {
        Method::ALL.into_iter().find(|m| m.name() == s.trim()).ok_or_else(|| {
            format!("unknown method {s:?} (known: geometric, e2map, lac, lac+e2map)")
        })
    }

    /// Whether the method asks the reasoner about keyframes.
    pub fn uses_reasoner(self) -> bool {
        matches!(self, Method::Lac | Method::LacE2Map)
    }

    /// Whether the method learns from events (collisions, near misses).
    pub fn learns_from_events(self) -> bool {
        matches!(self, Method::E2Map | Method::LacE2Map)
    }

    /// Whether the method senses obstacles online (E2Map plans on its prebuilt map).
    pub fn senses_obstacles(self) -> bool {
        !matches!(self, Method::E2Map)
    }

    /// Plot colour.
    pub fn color(self) -> [u8; 3] {
        match self {
            Method::Geometric => [230, 60, 40],
            Method::E2Map => [240, 170, 20],
            Method::Lac => [30, 110, 230],
            Method::LacE2Map => [150, 60, 200],
        }
    }
}
