//! What the cloud knows live about each robot, for the dashboard and the API: the newest
//! keyframe image, the newest fused cost map and edge status, the edge's liveliness, and
//! how the last reasoning cycle ended.

use crate::reason::CurrentImage;
use lac_shared::{CostMapMsg, EdgeStatus, KeyframeRequest};
use serde::Serialize;
use std::collections::HashMap;
use std::sync::{Arc, RwLock};

/// The newest keyframe image of a robot.
#[derive(Debug, Clone)]
pub struct KeyframeImage {
    pub seq: u64,
    pub stamp: f64,
    pub jpeg: Arc<Vec<u8>>,
    pub received_unix_ms: u64,
}

/// A cost map with the time it arrived.
#[derive(Debug, Clone)]
pub struct ReceivedCostMap {
    pub map: Arc<CostMapMsg>,
    pub received_unix_ms: u64,
}

#[derive(Debug, Default, Clone)]
struct RobotLive {
    keyframe: Option<KeyframeImage>,
    costmap: Option<ReceivedCostMap>,
    status: Option<(EdgeStatus, u64)>,
    edge_alive: Option<bool>,
    last_seen_unix_ms: u64,
    last_error: Option<String>,
    queries: u64,
}

/// How the cloud sees a robot's link.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LinkState {
    /// Liveliness token present, or heard from within the link timeout.
    Online,
    /// Heard from before, but not within the link timeout and no token.
    Stale,
    /// The edge's liveliness token went away.
    Offline,
}

/// A robot as listed by the API.
#[derive(Debug, Clone, Serialize)]
pub struct RobotView {
    pub robot_id: String,
    pub link: LinkState,
    pub edge_alive: Option<bool>,
    pub last_seen_unix_ms: u64,
    pub queries: u64,
    pub latest_keyframe_seq: Option<u64>,
    pub has_keyframe: bool,
    pub has_costmap: bool,
    pub last_error: Option<String>,
    pub status: Option<EdgeStatus>,
}

/// Live state of every robot heard from.
pub struct FleetState {
    robots: RwLock<HashMap<String, RobotLive>>,
    link_timeout_ms: u64,
}

impl FleetState {
    pub fn new(link_timeout_ms: u64) -> Self {
        Self { robots: RwLock::new(HashMap::new()), link_timeout_ms }
    }

    fn update(&self, robot_id: &str, now_ms: u64, f: impl FnOnce(&mut RobotLive)) {
        let mut robots = self.robots.write().unwrap_or_else(|p| p.into_inner());
        let robot = robots.entry(robot_id.to_string()).or_default();
        robot.last_seen_unix_ms = robot.last_seen_unix_ms.max(now_ms);
        f(robot);
    }

    pub fn keyframe_received(&self, keyframe: &KeyframeRequest, now_ms: u64) {
        let image = KeyframeImage {
            seq: keyframe.seq,
            stamp: keyframe.stamp,
            jpeg: Arc::new(keyframe.jpeg.clone()),
            received_unix_ms: now_ms,
        };
        self.update(&keyframe.robot_id, now_ms, |r| {
            r.queries += 1;
            if r.keyframe.as_ref().is_none_or(|k| k.seq <= image.seq) {
                r.keyframe = Some(image);
            }
        });
    }

    pub fn costmap_received(&self, map: CostMapMsg, now_ms: u64) {
        let robot_id = map.robot_id.clone();
        let map = ReceivedCostMap { map: Arc::new(map), received_unix_ms: now_ms };
        self.update(&robot_id, now_ms, |r| r.costmap = Some(map));
    }

    pub fn status_received(&self, status: EdgeStatus, now_ms: u64) {
        let robot_id = status.robot_id.clone();
        self.update(&robot_id, now_ms, |r| r.status = Some((status, now_ms)));
    }

    pub fn edge_liveliness(&self, robot_id: &str, alive: bool, now_ms: u64) {
        self.update(robot_id, if alive { now_ms } else { 0 }, |r| r.edge_alive = Some(alive));
    }

    pub fn cycle_finished(&self, robot_id: &str, error: Option<String>) {
        let mut robots = self.robots.write().unwrap_or_else(|p| p.into_inner());
        if let Some(robot) = robots.get_mut(robot_id) {
            robot.last_error = error;
        }
    }

    pub fn keyframe(&self, robot_id: &str) -> Option<KeyframeImage> {
        self.robots.read().unwrap_or_else(|p| p.into_inner()).get(robot_id)?.keyframe.clone()
    }

    pub fn costmap(&self, robot_id: &str) -> Option<ReceivedCostMap> {
        self.robots.read().unwrap_or_else(|p| p.into_inner()).get(robot_id)?.costmap.clone()
    }

    fn link_of(&self, robot: &RobotLive, now_ms: u64) -> LinkState {
        match robot.edge_alive {
            Some(true) => LinkState::Online,
            _ if now_ms.saturating_sub(robot.last_seen_unix_ms) <= self.link_timeout_ms => {
                LinkState::Online
            }
            Some(false) => LinkState::Offline,
            None => LinkState::Stale,
        }
    }

    pub fn view(&self, robot_id: &str, now_ms: u64) -> Option<RobotView> {
        let robots = self.robots.read().unwrap_or_else(|p| p.into_inner());
        let robot = robots.get(robot_id)?;
        Some(RobotView {
            robot_id: robot_id.to_string(),
            link: self.link_of(robot, now_ms),
            edge_alive: robot.edge_alive,
            last_seen_unix_ms: robot.last_seen_unix_ms,
            queries: robot.queries,
            latest_keyframe_seq: robot.keyframe.as_ref().map(|k| k.seq),
            has_keyframe: robot.keyframe.is_some(),
            has_costmap: robot.costmap.is_some(),
            last_error: robot.last_error.clone(),
            status: robot.status.as_ref().map(|(s, _)| s.clone()),
        })
    }

    /// Ids of every robot heard from, sorted.
    pub fn robot_ids(&self) -> Vec<String> {
        let mut ids: Vec<String> =
            self.robots.read().unwrap_or_else(|p| p.into_inner()).keys().cloned().collect();
        ids.sort();
        ids
    }
}

impl CurrentImage for FleetState {
    fn current_jpeg(&self, robot_id: &str) -> Option<Arc<Vec<u8>>> {
        self.keyframe(robot_id).map(|k| k.jpeg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kf(seq: u64) -> KeyframeRequest {
        KeyframeRequest {
            robot_id: "go1".into(),
            seq,
            stamp: seq as f64,
            jpeg: vec![seq as u8],
            previous_labels: Vec::new(),
            annotations: Vec::new(),
            sign_texts: Vec::new(),
        }
    }

    #[test]
    fn newest_keyframe_wins_and_links_age() {
        let fleet = FleetState::new(1_000);
        fleet.keyframe_received(&kf(5), 10_000);
        fleet.keyframe_received(&kf(3), 10_100);
        assert_eq!(fleet.keyframe("go1").unwrap().seq, 5);
        assert_eq!(fleet.view("go1", 10_500).unwrap().link, LinkState::Online);
        assert_eq!(fleet.view("go1", 12_000).unwrap().link, LinkState::Stale);
        fleet.edge_liveliness("go1", true, 12_000);
        assert_eq!(fleet.view("go1", 60_000).unwrap().link, LinkState::Online);
        fleet.edge_liveliness("go1", false, 60_000);
        assert_eq!(fleet.view("go1", 60_000).unwrap().link, LinkState::Offline);
        assert_eq!(fleet.view("go1", 60_000).unwrap().queries, 2);
        assert!(fleet.view("other", 0).is_none());
    }
}
