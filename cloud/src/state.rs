//! What the cloud knows live about each robot, for the dashboard and the API: the newest
//! keyframe image, the newest fused cost map and edge status, the edge's liveliness, and
//! how the last reasoning cycle ended. Bounded: robots idle too long are evicted and a
//! new robot past the cap is refused. Time is passed in, so eviction is deterministic.

use crate::metrics::Metrics;
use crate::reason::CurrentImage;
use lac_shared::{CostMapMsg, EdgeStatus, KeyframeRequest};
use serde::Serialize;
use std::collections::HashMap;
use std::sync::{Arc, RwLock};

/// How many robots the cloud tracks and for how long (from `[service]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FleetLimits {
    /// A robot is shown online this long after it was last heard from.
    pub link_timeout_ms: u64,
    /// A robot not heard from for longer than this is evicted.
    pub idle_evict_ms: u64,
    /// Most robots tracked at once.
    pub max_robots: usize,
}

impl Default for FleetLimits {
    fn default() -> Self {
        Self { link_timeout_ms: 10_000, idle_evict_ms: 600_000, max_robots: 1024 }
    }
}

/// A new robot that the fleet state would not take.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "the cloud already tracks its maximum of {max_robots} robots (service.max_robots); robot `{robot_id}` is refused until one has been idle for service.robot_idle_evict_s"
)]
pub struct FleetFull {
    pub robot_id: String,
    pub max_robots: usize,
}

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

#[derive(Default)]
struct Robots {
    by_id: HashMap<String, RobotLive>,
    /// Newest time seen; eviction never runs backwards.
    now_ms: u64,
    /// When the next sweep for idle robots is due.
    next_sweep_ms: u64,
}

/// Live state of every robot heard from, bounded by [`FleetLimits`].
pub struct FleetState {
    robots: RwLock<Robots>,
    limits: FleetLimits,
    metrics: Arc<Metrics>,
}

impl FleetState {
    pub fn new(limits: FleetLimits, metrics: Arc<Metrics>) -> Self {
        Self { robots: RwLock::new(Robots::default()), limits, metrics }
    }

    pub fn limits(&self) -> FleetLimits {
        self.limits
    }

    /// Robots tracked now.
    pub fn len(&self) -> usize {
        self.robots.read().unwrap_or_else(|p| p.into_inner()).by_id.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Forgets every robot not heard from within the idle limit; returns how many.
    pub fn evict_idle(&self, now_ms: u64) -> usize {
        let mut robots = self.robots.write().unwrap_or_else(|p| p.into_inner());
        self.sweep(&mut robots, now_ms, None)
    }

    /// Evicts idle robots except `hearing_from`, the robot a message just came from.
    fn sweep(&self, robots: &mut Robots, now_ms: u64, hearing_from: Option<&str>) -> usize {
        robots.now_ms = robots.now_ms.max(now_ms);
        let now = robots.now_ms;
        let idle = self.limits.idle_evict_ms;
        let before = robots.by_id.len();
        robots.by_id.retain(|id, r| {
            now.saturating_sub(r.last_seen_unix_ms) <= idle || Some(id.as_str()) == hearing_from
        });
        let evicted = before - robots.by_id.len();
        // Sweep again after a tenth of the idle time (at least every 100 ms of traffic).
        robots.next_sweep_ms = now.saturating_add((idle / 10).max(100));
        if evicted > 0 {
            self.metrics.robots_evicted.inc_by(evicted as u64);
        }
        self.metrics.robots_tracked.set(robots.by_id.len() as i64);
        evicted
    }

    /// Takes `robot_id` if it is tracked or there is room (after evicting idle robots).
    fn admit<'a>(
        &self,
        robots: &'a mut Robots,
        robot_id: &str,
        now_ms: u64,
    ) -> Result<&'a mut RobotLive, FleetFull> {
        if now_ms >= robots.next_sweep_ms
            || (!robots.by_id.contains_key(robot_id)
                && robots.by_id.len() >= self.limits.max_robots)
        {
            self.sweep(robots, now_ms, Some(robot_id));
        }
        if !robots.by_id.contains_key(robot_id) {
            if robots.by_id.len() >= self.limits.max_robots {
                self.metrics.robots_refused.inc();
                return Err(FleetFull {
                    robot_id: robot_id.to_string(),
                    max_robots: self.limits.max_robots,
                });
            }
            robots.by_id.insert(robot_id.to_string(), RobotLive::default());
            self.metrics.robots_tracked.set(robots.by_id.len() as i64);
        }
        robots.by_id.get_mut(robot_id).ok_or_else(|| FleetFull {
            robot_id: robot_id.to_string(),
            max_robots: self.limits.max_robots,
        })
    }

    fn update(
        &self,
        robot_id: &str,
        now_ms: u64,
        f: impl FnOnce(&mut RobotLive),
    ) -> Result<(), FleetFull> {
        let mut robots = self.robots.write().unwrap_or_else(|p| p.into_inner());
        let robot = self.admit(&mut robots, robot_id, now_ms)?;
        robot.last_seen_unix_ms = robot.last_seen_unix_ms.max(now_ms);
        f(robot);
        Ok(())
    }

    /// Records a keyframe query; refused when the robot is new and the fleet is full.
    pub fn keyframe_received(
        &self,
        keyframe: &KeyframeRequest,
        now_ms: u64,
    ) -> Result<(), FleetFull> {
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
        })
    }

    /// Records a cost map; refused when the robot is new and the fleet is full.
    pub fn costmap_received(&self, map: CostMapMsg, now_ms: u64) -> Result<(), FleetFull> {
        let robot_id = map.robot_id.clone();
        let map = ReceivedCostMap { map: Arc::new(map), received_unix_ms: now_ms };
        self.update(&robot_id, now_ms, |r| r.costmap = Some(map))
    }

    /// Records an edge status; refused when the robot is new and the fleet is full.
    pub fn status_received(&self, status: EdgeStatus, now_ms: u64) -> Result<(), FleetFull> {
        let robot_id = status.robot_id.clone();
        self.update(&robot_id, now_ms, |r| r.status = Some((status, now_ms)))
    }

    /// Records the edge's liveliness token appearing or going away.
    pub fn edge_liveliness(
        &self,
        robot_id: &str,
        alive: bool,
        now_ms: u64,
    ) -> Result<(), FleetFull> {
        let mut robots = self.robots.write().unwrap_or_else(|p| p.into_inner());
        let robot = self.admit(&mut robots, robot_id, now_ms)?;
        if alive {
            robot.last_seen_unix_ms = robot.last_seen_unix_ms.max(now_ms);
        }
        robot.edge_alive = Some(alive);
        Ok(())
    }

    pub fn cycle_finished(&self, robot_id: &str, error: Option<String>) {
        let mut robots = self.robots.write().unwrap_or_else(|p| p.into_inner());
        if let Some(robot) = robots.by_id.get_mut(robot_id) {
            robot.last_error = error;
        }
    }

    pub fn keyframe(&self, robot_id: &str) -> Option<KeyframeImage> {
        self.robots.read().unwrap_or_else(|p| p.into_inner()).by_id.get(robot_id)?.keyframe.clone()
    }

    pub fn costmap(&self, robot_id: &str) -> Option<ReceivedCostMap> {
        self.robots.read().unwrap_or_else(|p| p.into_inner()).by_id.get(robot_id)?.costmap.clone()
    }

    fn link_of(&self, robot: &RobotLive, now_ms: u64) -> LinkState {
        match robot.edge_alive {
            Some(true) => LinkState::Online,
            _ if now_ms.saturating_sub(robot.last_seen_unix_ms) <= self.limits.link_timeout_ms => {
                LinkState::Online
            }
            Some(false) => LinkState::Offline,
            None => LinkState::Stale,
        }
    }

    pub fn view(&self, robot_id: &str, now_ms: u64) -> Option<RobotView> {
        let robots = self.robots.read().unwrap_or_else(|p| p.into_inner());
        let robot = robots.by_id.get(robot_id)?;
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
            self.robots.read().unwrap_or_else(|p| p.into_inner()).by_id.keys().cloned().collect();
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

    fn fleet(link_timeout_ms: u64, idle_evict_ms: u64, max_robots: usize) -> FleetState {
        FleetState::new(
            FleetLimits { link_timeout_ms, idle_evict_ms, max_robots },
            Arc::new(Metrics::new()),
        )
    }

    fn kf_of(robot: &str, seq: u64) -> KeyframeRequest {
        KeyframeRequest { robot_id: robot.into(), ..kf(seq) }
    }

    #[test]
    fn newest_keyframe_wins_and_links_age() {
        let fleet = fleet(1_000, 600_000, 16);
        fleet.keyframe_received(&kf(5), 10_000).unwrap();
        fleet.keyframe_received(&kf(3), 10_100).unwrap();
        assert_eq!(fleet.keyframe("go1").unwrap().seq, 5);
        assert_eq!(fleet.view("go1", 10_500).unwrap().link, LinkState::Online);
        assert_eq!(fleet.view("go1", 12_000).unwrap().link, LinkState::Stale);
        fleet.edge_liveliness("go1", true, 12_000).unwrap();
        assert_eq!(fleet.view("go1", 60_000).unwrap().link, LinkState::Online);
        fleet.edge_liveliness("go1", false, 60_000).unwrap();
        assert_eq!(fleet.view("go1", 60_000).unwrap().link, LinkState::Offline);
        assert_eq!(fleet.view("go1", 60_000).unwrap().queries, 2);
        assert!(fleet.view("other", 0).is_none());
    }

    #[test]
    fn idle_robots_are_evicted_and_new_ones_refused_at_the_cap() {
        let fleet = fleet(1_000, 5_000, 2);
        fleet.keyframe_received(&kf_of("a", 1), 0).unwrap();
        fleet.keyframe_received(&kf_of("b", 1), 1_000).unwrap();
        let refused = fleet.keyframe_received(&kf_of("c", 1), 2_000).unwrap_err();
        assert_eq!(refused, FleetFull { robot_id: "c".into(), max_robots: 2 });
        assert!(refused.to_string().contains("service.max_robots"), "{refused}");
        assert_eq!(fleet.robot_ids(), ["a", "b"]);
        // A tracked robot is never refused, and hearing from it keeps it.
        fleet.keyframe_received(&kf_of("a", 2), 5_500).unwrap();
        // `b` has been idle for more than 5 s: it makes room for `c`.
        fleet.keyframe_received(&kf_of("c", 1), 6_100).unwrap();
        assert_eq!(fleet.robot_ids(), ["a", "c"]);
        assert!(fleet.keyframe("b").is_none());
        assert_eq!(fleet.evict_idle(20_000), 2);
        assert!(fleet.is_empty());
        let text = fleet.metrics.encode();
        assert!(text.contains("lac_cloud_robots_evicted_total 3"), "{text}");
        assert!(text.contains("lac_cloud_robots_refused_total 1"), "{text}");
        assert!(text.contains("lac_cloud_robots_tracked 0"), "{text}");
    }

    #[test]
    fn every_kind_of_message_is_bounded() {
        let fleet = fleet(1_000, 60_000, 3);
        for i in 0..100u64 {
            let id = format!("r{i}");
            let _ = fleet.edge_liveliness(&id, true, i);
            let _ =
                fleet.status_received(EdgeStatus { robot_id: id.clone(), ..Default::default() }, i);
            let _ = fleet.keyframe_received(&kf_of(&id, 1), i);
            assert!(fleet.len() <= 3);
        }
        assert_eq!(fleet.robot_ids(), ["r0", "r1", "r2"]);
    }
}
