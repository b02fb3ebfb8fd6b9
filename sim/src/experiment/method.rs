//! The navigation methods compared in the experiment: a reactive geometric map, an
//! E2Map-style posterior map (prebuilt map, costs only after an event), LaC, and LaC
//! with the posterior experience layer on top; beyond the paper, both LaC methods with
//! hazards that reach (`[map.gaussian] reach = "on"`).

use lac_edge::map::{MapConfig, ReachMode};

/// Planning cost of unseen cells for the reaching methods: each unseen step costs
/// `1 + 10 x 0.3 = 4` times a free one, so a seen route up to four times longer wins.
pub const REACH_UNKNOWN_PLANNING_COST: f32 = 0.3;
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
    /// LaC whose hazard costs cover how far each hazard can move.
    #[serde(rename = "lac-reach")]
    LacReach,
    /// `lac-reach` plus the posterior experience layer.
    #[serde(rename = "lac-reach+e2map")]
    LacReachE2Map,
}

impl Method {
    /// The paper's four methods.
    pub const ALL: [Method; 4] = [Method::Geometric, Method::E2Map, Method::Lac, Method::LacE2Map];

    /// The paper's four and the methods beyond it.
    pub const EXTENDED: [Method; 6] = [
        Method::Geometric,
        Method::E2Map,
        Method::Lac,
        Method::LacE2Map,
        Method::LacReach,
        Method::LacReachE2Map,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Method::Geometric => "geometric",
            Method::E2Map => "e2map",
            Method::Lac => "lac",
            Method::LacE2Map => "lac+e2map",
            Method::LacReach => "lac-reach",
            Method::LacReachE2Map => "lac-reach+e2map",
        }
    }

    /// The method named `s` (any of [`EXTENDED`](Self::EXTENDED)).
    pub fn parse(s: &str) -> Result<Self, String> {
        Method::EXTENDED.into_iter().find(|m| m.name() == s.trim()).ok_or_else(|| {
            let known: Vec<&str> = Method::EXTENDED.iter().map(|m| m.name()).collect();
            format!("unknown method {s:?} (known: {})", known.join(", "))
        })
    }

    /// The paper's method this one extends (itself for the paper's four): a reaching method
    /// runs on its base method's seeds, so the two differ in nothing but reach, run for run.
    pub fn base(self) -> Method {
        match self {
            Method::LacReach => Method::Lac,
            Method::LacReachE2Map => Method::LacE2Map,
            m => m,
        }
    }

    /// Whether the method asks the reasoner about keyframes.
    pub fn uses_reasoner(self) -> bool {
        matches!(self, Method::Lac | Method::LacE2Map | Method::LacReach | Method::LacReachE2Map)
    }

    /// Whether the method learns from events (collisions, near misses).
    pub fn learns_from_events(self) -> bool {
        matches!(self, Method::E2Map | Method::LacE2Map | Method::LacReachE2Map)
    }

    /// Whether the method's hazard costs cover how far each hazard can move.
    pub fn hazards_reach(self) -> bool {
        matches!(self, Method::LacReach | Method::LacReachE2Map)
    }

    /// Sets what the method decides in the edge's map configuration: hazard reach on for
    /// the reaching methods, which also plan through unseen space at a cost (a wider
    /// hazard band must not send the robot around through space it never looked at);
    /// the rest keep the configuration's own settings.
    pub fn configure_map(self, map: &mut MapConfig) {
        if self.hazards_reach() {
            map.gaussian.reach = ReachMode::On;
            map.unknown_planning_cost.get_or_insert(REACH_UNKNOWN_PLANNING_COST);
        }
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
            Method::LacReach => [20, 170, 170],
            Method::LacReachE2Map => [60, 160, 60],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_method_parses_by_name_and_only_reaching_ones_turn_reach_and_unknown_cost_on() {
        for m in Method::EXTENDED {
            assert_eq!(Method::parse(&format!(" {} ", m.name())), Ok(m));
            let mut map = MapConfig::default();
            m.configure_map(&mut map);
            assert_eq!(map.gaussian.reach == ReachMode::On, m.hazards_reach(), "{m:?}");
            let unknown = m.hazards_reach().then_some(REACH_UNKNOWN_PLANNING_COST);
            assert_eq!(map.unknown_planning_cost, unknown, "{m:?}");
        }
        assert_eq!(&Method::EXTENDED[..4], &Method::ALL[..]);
        let err = Method::parse("lac-reech").unwrap_err();
        assert!(err.contains("lac-reach+e2map"), "{err}");
    }
}
