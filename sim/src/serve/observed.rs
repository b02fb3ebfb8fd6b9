//! What the edge sends back to the robot, as the simulator sees it: cost-map arrival
//! times (a bounded ring, for rates over any recent window), and the last edge status and
//! hazards messages as raw JSON after validation with the shared decoders.

use std::collections::VecDeque;

use lac_shared::{ActiveHazards, EdgeStatus, Limits};
use serde::Serialize;

/// Cost-map arrival times kept by default.
pub const DEFAULT_COSTMAP_RING: usize = 65_536;

/// Counts and last messages from the edge.
#[derive(Debug, Clone)]
pub struct EdgeObservations {
    ring_capacity: usize,
    /// Arrival times of the newest cost maps, seconds since serve start, ascending.
    costmap_arrivals: VecDeque<f64>,
    costmaps_received: u64,
    edge_status: Option<serde_json::Value>,
    edge_status_received: u64,
    edge_status_rejected: u64,
    hazards: Option<serde_json::Value>,
    hazards_received: u64,
    hazards_rejected: u64,
    edge_alive: bool,
    edge_tokens_seen: u64,
}

/// The counters part of the observations, for `/status`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObservationCounts {
    pub costmaps_received: u64,
    pub costmap_rate_hz: f64,
    pub edge_status_received: u64,
    pub edge_status_rejected: u64,
    pub hazards_received: u64,
    pub hazards_rejected: u64,
    /// The edge's liveliness token is present.
    pub edge_alive: bool,
    /// Times the edge's token appeared.
    pub edge_tokens_seen: u64,
}

/// Cost maps that arrived in a wall-clock window, for `/costmaps`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CostmapWindow {
    pub since_s: f64,
    pub until_s: Option<f64>,
    pub count: usize,
    /// Arrival times in the window, seconds since serve start.
    pub arrivals_s: Vec<f64>,
    pub costmaps_received: u64,
    /// Oldest arrival still kept; windows reaching before it are incomplete.
    pub oldest_kept_s: Option<f64>,
}

impl EdgeObservations {
    pub fn new(ring_capacity: usize) -> Self {
        Self {
            ring_capacity: ring_capacity.max(1),
            costmap_arrivals: VecDeque::new(),
            costmaps_received: 0,
            edge_status: None,
            edge_status_received: 0,
            edge_status_rejected: 0,
            hazards: None,
            hazards_received: 0,
            hazards_rejected: 0,
            edge_alive: false,
            edge_tokens_seen: 0,
        }
    }

    /// A cost map arrived at `at_s` (seconds since serve start).
    pub fn costmap_arrived(&mut self, at_s: f64) {
        self.costmaps_received += 1;
        if self.costmap_arrivals.len() == self.ring_capacity {
            self.costmap_arrivals.pop_front();
        }
        self.costmap_arrivals.push_back(at_s);
    }

    /// Cost maps per second over the `window_s` seconds before `now_s`.
    pub fn costmap_rate(&self, now_s: f64, window_s: f64) -> f64 {
        if window_s <= 0.0 {
            return 0.0;
        }
        let n = self.costmap_arrivals.iter().rev().take_while(|&&t| t > now_s - window_s).count();
        n as f64 / window_s
    }

    /// Arrivals after `since_s` and, if given, not after `until_s`.
    pub fn costmaps_between(&self, since_s: f64, until_s: Option<f64>) -> CostmapWindow {
        let arrivals: Vec<f64> = self
            .costmap_arrivals
            .iter()
            .copied()
            .filter(|&t| t > since_s && until_s.is_none_or(|u| t <= u))
            .collect();
        CostmapWindow {
            since_s,
            until_s,
            count: arrivals.len(),
            arrivals_s: arrivals,
            costmaps_received: self.costmaps_received,
            oldest_kept_s: self.costmap_arrivals.front().copied(),
        }
    }

    /// An edge status payload: kept if the shared decoder accepts it.
    pub fn edge_status_arrived(&mut self, payload: &[u8], limits: &Limits) -> bool {
        self.edge_status_received += 1;
        let ok = EdgeStatus::from_json(payload, limits).is_ok();
        match (ok, serde_json::from_slice(payload)) {
            (true, Ok(value)) => {
                self.edge_status = Some(value);
                true
            }
            _ => {
                self.edge_status_rejected += 1;
                false
            }
        }
    }

    /// A hazards payload: kept if the shared decoder accepts it.
    pub fn hazards_arrived(&mut self, payload: &[u8], limits: &Limits) -> bool {
        self.hazards_received += 1;
        let ok = ActiveHazards::from_json(payload, limits).is_ok();
        match (ok, serde_json::from_slice(payload)) {
            (true, Ok(value)) => {
                self.hazards = Some(value);
                true
            }
            _ => {
                self.hazards_rejected += 1;
                false
            }
        }
    }

    /// The edge's liveliness token appeared (`true`) or went away.
    pub fn edge_token(&mut self, alive: bool) {
        if alive && !self.edge_alive {
            self.edge_tokens_seen += 1;
        }
        self.edge_alive = alive;
    }

    pub fn edge_status(&self) -> Option<&serde_json::Value> {
        self.edge_status.as_ref()
    }

    pub fn hazards(&self) -> Option<&serde_json::Value> {
        self.hazards.as_ref()
    }

    pub fn counts(&self, now_s: f64, rate_window_s: f64) -> ObservationCounts {
        ObservationCounts {
            costmaps_received: self.costmaps_received,
            costmap_rate_hz: self.costmap_rate(now_s, rate_window_s),
            edge_status_received: self.edge_status_received,
            edge_status_rejected: self.edge_status_rejected,
            hazards_received: self.hazards_received,
            hazards_rejected: self.hazards_rejected,
            edge_alive: self.edge_alive,
            edge_tokens_seen: self.edge_tokens_seen,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_rate_and_windows() {
        let mut obs = EdgeObservations::new(3);
        for t in [1.0, 2.0, 2.5, 3.0] {
            obs.costmap_arrived(t);
        }
        assert_eq!(obs.counts(3.0, 2.0).costmaps_received, 4);
        // Over (2, 3]: 2.5 and 3.0; over (1, 3]: all three kept.
        assert!((obs.costmap_rate(3.0, 1.0) - 2.0).abs() < 1e-12);
        assert!((obs.costmap_rate(3.0, 2.0) - 1.5).abs() < 1e-12);
        let w = obs.costmaps_between(2.0, Some(2.9));
        assert_eq!(w.arrivals_s, vec![2.5]);
        assert_eq!(w.oldest_kept_s, Some(2.0));
    }

    #[test]
    fn bad_json_is_counted_not_kept() {
        let mut obs = EdgeObservations::new(4);
        let limits = Limits::default();
        assert!(!obs.edge_status_arrived(b"{nope", &limits));
        assert!(obs.edge_status().is_none());
        let good = EdgeStatus { robot_id: "go1".into(), ..Default::default() }.to_json().unwrap();
        assert!(obs.edge_status_arrived(&good, &limits));
        assert_eq!(obs.edge_status().unwrap()["robot_id"], "go1");
        let c = obs.counts(0.0, 2.0);
        assert_eq!((c.edge_status_received, c.edge_status_rejected), (2, 1));
    }
}
