//! The protocol decisions of a keyframe query, with no I/O: which key and payload are
//! acceptable, whether the robot may be tracked, what error body a refusal or a failed
//! cycle is answered with, and which rejections are worth a warning. The zenoh shell
//! ([`crate::service`]) only moves bytes through this.

use crate::metrics::Metrics;
use crate::reason::ReasonError;
use crate::state::{FleetFull, FleetState};
use lac_shared::codec::{decode_json, encode_json};
use lac_shared::process::WarnThrottle;
use lac_shared::{
    CostMapMsg, EdgeStatus, HazardReport, KeySpace, KeyframeRequest, Limits, ParsedKey,
};
use serde_json::json;
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// One warning per cause per this long; the rest go to debug, counted in the next line.
pub const WARN_INTERVAL: Duration = Duration::from_secs(1);

/// Why a keyframe query is refused before reasoning.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Rejection {
    #[error("`{0}` is not a reason key")]
    BadKey(String),
    #[error("the query carries no keyframe")]
    NoPayload,
    #[error("{0}")]
    InvalidKeyframe(String),
    #[error("keyframe of robot `{sent}` sent on the key of `{key}`")]
    RobotMismatch { sent: String, key: String },
    #[error("{0}")]
    FleetFull(#[from] FleetFull),
    #[error("cost map of robot `{sent}` published on the key of `{key}`")]
    CostmapMismatch { sent: String, key: String },
    #[error("invalid cost map: {0}")]
    CostmapInvalid(String),
    #[error("invalid edge status, or one of another robot: {0}")]
    StatusInvalid(String),
    #[error("{0}")]
    CostmapFleetFull(FleetFull),
    #[error("{0}")]
    StatusFleetFull(FleetFull),
    #[error("{0}")]
    LivelinessFleetFull(FleetFull),
}

impl Rejection {
    /// The cause as counted in `lac_cloud_rejected_queries_total` and named in the reply.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::BadKey(_) => "bad_key",
            Self::NoPayload => "no_payload",
            Self::InvalidKeyframe(_) => "invalid_keyframe",
            Self::RobotMismatch { .. } => "robot_mismatch",
            Self::FleetFull(_) => "too_many_robots",
            Self::CostmapMismatch { .. } => "costmap_robot_mismatch",
            Self::CostmapInvalid(_) => "costmap_invalid",
            Self::StatusInvalid(_) => "status_invalid",
            Self::CostmapFleetFull(_) => "costmap_too_many_robots",
            Self::StatusFleetFull(_) => "status_too_many_robots",
            Self::LivelinessFleetFull(_) => "liveliness_too_many_robots",
        }
    }

    /// The error reply's body.
    pub fn reply_body(&self) -> Vec<u8> {
        error_body(self.kind(), &self.to_string())
    }
}

/// `{"error": kind, "message": ...}`, the body of every error reply.
pub fn error_body(kind: &str, message: &str) -> Vec<u8> {
    serde_json::to_vec(&json!({ "error": kind, "message": message })).unwrap_or_default()
}

/// What to answer a query with once its cycle ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Answer {
    /// A reply carrying the report JSON.
    Report(Vec<u8>),
    /// An error reply carrying [`error_body`].
    Error(Vec<u8>),
}

impl Answer {
    pub fn of(result: &Result<HazardReport, ReasonError>) -> Self {
        match result {
            Ok(report) => match encode_json(report) {
                Ok(bytes) => Self::Report(bytes),
                Err(e) => Self::Error(error_body("encode", &e.to_string())),
            },
            Err(e) => Self::Error(error_body(e.kind(), &e.to_string())),
        }
    }
}

/// Checks keyframe queries, cost maps, edge status and edge liveliness, and admits their
/// robots to the fleet state. Messages on keys of another kind are ignored.
pub struct ReasonIntake {
    keys: KeySpace,
    limits: Limits,
    fleet: Arc<FleetState>,
    metrics: Arc<Metrics>,
    throttle: Mutex<WarnThrottle>,
}

/// A refused query: the reason, how many of its kind there were so far, and whether it
/// is logged as a warning (`Some(warnings of its kind held back since the last one)`),
/// so a flood of bad input cannot flood the log.
#[derive(Debug, Clone, PartialEq)]
pub struct Refused {
    pub rejection: Rejection,
    pub count: u64,
    pub warn: Option<u64>,
}

impl ReasonIntake {
    pub fn new(
        keys: KeySpace,
        limits: Limits,
        fleet: Arc<FleetState>,
        metrics: Arc<Metrics>,
    ) -> Self {
        Self {
            keys,
            limits,
            fleet,
            metrics,
            throttle: Mutex::new(WarnThrottle::new(WARN_INTERVAL)),
        }
    }

    pub fn fleet(&self) -> &Arc<FleetState> {
        &self.fleet
    }

    /// The keyframe of a query on `key` with `payload` received at `now_ms`, recorded in
    /// the fleet state; or why it is refused (counted in the metrics).
    pub fn accept(
        &self,
        key: &str,
        payload: Option<&[u8]>,
        now_ms: u64,
    ) -> Result<KeyframeRequest, Refused> {
        self.check(key, payload, now_ms).map_err(|rejection| self.refused(rejection, now_ms))
    }

    /// A cost map published on `key`, recorded in the fleet state.
    pub fn costmap(&self, key: &str, bytes: &[u8], now_ms: u64) -> Result<(), Refused> {
        let Ok(ParsedKey::Robot { id, .. }) = self.keys.parse(key) else { return Ok(()) };
        let checked = match CostMapMsg::decode(bytes, &self.limits) {
            Ok(map) if map.robot_id == id.as_str() => {
                self.fleet.costmap_received(map, now_ms).map_err(Rejection::CostmapFleetFull)
            }
            Ok(map) => {
                Err(Rejection::CostmapMismatch { sent: map.robot_id, key: id.as_str().to_string() })
            }
            Err(e) => Err(Rejection::CostmapInvalid(e.to_string())),
        };
        self.counted(checked, now_ms)
    }

    /// An edge status published on `key`, recorded in the fleet state.
    pub fn status(&self, key: &str, bytes: &[u8], now_ms: u64) -> Result<(), Refused> {
        let Ok(ParsedKey::Robot { id, .. }) = self.keys.parse(key) else { return Ok(()) };
        let checked = match decode_json::<EdgeStatus>(bytes, &self.limits) {
            Ok(status) if status.robot_id == id.as_str() => {
                self.fleet.status_received(status, now_ms).map_err(Rejection::StatusFleetFull)
            }
            Ok(status) => Err(Rejection::StatusInvalid(format!(
                "status of robot `{}` on the key of `{id}`",
                status.robot_id
            ))),
            Err(e) => Err(Rejection::StatusInvalid(e.to_string())),
        };
        self.counted(checked, now_ms)
    }

    /// An edge's liveliness token on `key` appearing (`alive`) or going away.
    pub fn liveliness(&self, key: &str, alive: bool, now_ms: u64) -> Result<(), Refused> {
        let Ok(ParsedKey::HealthEdge(id)) = self.keys.parse(key) else { return Ok(()) };
        let checked = self
            .fleet
            .edge_liveliness(id.as_str(), alive, now_ms)
            .map_err(Rejection::LivelinessFleetFull);
        self.counted(checked, now_ms)
    }

    fn counted(&self, checked: Result<(), Rejection>, now_ms: u64) -> Result<(), Refused> {
        checked.map_err(|rejection| self.refused(rejection, now_ms))
    }

    /// Counts a refusal and decides whether it is worth a warning at `now_ms`.
    fn refused(&self, rejection: Rejection, now_ms: u64) -> Refused {
        let count = self.metrics.rejected(rejection.kind());
        let warn = match self.throttle.lock() {
            Ok(mut throttle) => throttle.allow(rejection.kind(), Duration::from_millis(now_ms)),
            // A poisoned throttle only loses log lines, never the count.
            Err(_) => None,
        };
        Refused { rejection, count, warn }
    }

    fn check(
        &self,
        key: &str,
        payload: Option<&[u8]>,
        now_ms: u64,
    ) -> Result<KeyframeRequest, Rejection> {
        let robot = match self.keys.parse(key) {
            Ok(ParsedKey::Reason(id)) => id,
            _ => return Err(Rejection::BadKey(key.to_string())),
        };
        let bytes = payload.ok_or(Rejection::NoPayload)?;
        let keyframe = KeyframeRequest::decode(bytes, &self.limits)
            .map_err(|e| Rejection::InvalidKeyframe(e.to_string()))?;
        if keyframe.robot_id != robot.as_str() {
            return Err(Rejection::RobotMismatch {
                sent: keyframe.robot_id,
                key: robot.as_str().to_string(),
            });
        }
        self.fleet.keyframe_received(&keyframe, now_ms)?;
        Ok(keyframe)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::FleetLimits;
    use lac_shared::RobotId;

    fn intake(max_robots: usize) -> ReasonIntake {
        let metrics = Arc::new(Metrics::new());
        let limits = FleetLimits { max_robots, ..Default::default() };
        let fleet = Arc::new(FleetState::new(limits, metrics.clone()));
        ReasonIntake::new(KeySpace::default(), Limits::default(), fleet, metrics)
    }

    fn tiny_jpeg() -> Vec<u8> {
        let img = image::RgbImage::from_pixel(8, 8, image::Rgb([0, 0, 0]));
        let mut out = Vec::new();
        image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, 80)
            .encode_image(&img)
            .unwrap();
        out
    }

    fn keyframe(robot: &str) -> Vec<u8> {
        KeyframeRequest {
            robot_id: robot.into(),
            seq: 1,
            stamp: 0.5,
            jpeg: tiny_jpeg(),
            previous_labels: Vec::new(),
            annotations: Vec::new(),
            sign_texts: Vec::new(),
        }
        .encode()
        .unwrap()
    }

    fn key(robot: &str) -> String {
        KeySpace::default().reason(&RobotId::new(robot).unwrap()).to_string()
    }

    fn kind(refused: Refused) -> &'static str {
        refused.rejection.kind()
    }

    #[test]
    fn every_check_of_the_query_path() {
        let intake = intake(2);
        let go1 = keyframe("go1");
        assert_eq!(intake.accept(&key("go1"), Some(&go1), 0).unwrap().robot_id, "go1");
        assert_eq!(
            kind(intake.accept("lac/robot/go1/rgbd", Some(&go1), 0).unwrap_err()),
            "bad_key"
        );
        assert_eq!(kind(intake.accept(&key("go1"), None, 0).unwrap_err()), "no_payload");
        assert_eq!(
            kind(intake.accept(&key("go1"), Some(b"junk"), 0).unwrap_err()),
            "invalid_keyframe"
        );
        let mismatch = intake.accept(&key("spot"), Some(&go1), 0).unwrap_err();
        assert_eq!(
            mismatch.rejection.to_string(),
            "keyframe of robot `go1` sent on the key of `spot`"
        );
        // Refused queries leave no trace in the fleet state.
        assert_eq!(intake.fleet().robot_ids(), ["go1"]);
    }

    #[test]
    fn a_robot_past_the_cap_gets_an_error_naming_the_cause() {
        let intake = intake(1);
        intake.accept(&key("go1"), Some(&keyframe("go1")), 0).unwrap();
        let refused = intake.accept(&key("spot"), Some(&keyframe("spot")), 1).unwrap_err();
        assert_eq!((refused.rejection.kind(), refused.count), ("too_many_robots", 1));
        let body: serde_json::Value =
            serde_json::from_slice(&refused.rejection.reply_body()).unwrap();
        assert_eq!(body["error"], "too_many_robots");
        assert!(body["message"].as_str().unwrap().contains("service.max_robots"), "{body}");
        // The tracked robot is still served.
        assert!(intake.accept(&key("go1"), Some(&keyframe("go1")), 2).is_ok());
    }

    #[test]
    fn published_messages_are_checked_and_bounded() {
        let intake = intake(1);
        let keys = KeySpace::default();
        let go1 = RobotId::new("go1").unwrap();
        let status = |robot: &str| {
            encode_json(&EdgeStatus { robot_id: robot.into(), ..Default::default() }).unwrap()
        };
        intake.status(&keys.status(&go1), &status("go1"), 0).unwrap();
        let other = intake.status(&keys.status(&go1), &status("spot"), 0).unwrap_err();
        assert_eq!(other.rejection.kind(), "status_invalid");
        let spot = RobotId::new("spot").unwrap();
        let full = intake.status(&keys.status(&spot), &status("spot"), 0).unwrap_err();
        assert_eq!(full.rejection.kind(), "status_too_many_robots");
        let full = intake.liveliness(&keys.health_edge(&spot), true, 0).unwrap_err();
        assert_eq!(full.rejection.kind(), "liveliness_too_many_robots");
        let bad = intake.costmap(&keys.costmap(&go1), b"junk", 0).unwrap_err();
        assert_eq!(bad.rejection.kind(), "costmap_invalid");
        // Keys of another kind are not this intake's business.
        assert!(intake.costmap("lac/cloud/reason/go1", b"junk", 0).is_ok());
        assert_eq!(intake.fleet().robot_ids(), ["go1"]);
    }

    #[test]
    fn answers_and_log_throttling() {
        let report = HazardReport { robot_id: "go1".into(), ..Default::default() };
        assert!(matches!(Answer::of(&Ok(report)), Answer::Report(_)));
        let Answer::Error(body) = Answer::of(&Err(ReasonError::ShuttingDown)) else {
            panic!("an error is an error reply")
        };
        let body: serde_json::Value = serde_json::from_slice(&body).unwrap();
        assert_eq!(body["error"], "shutting_down");
    }

    #[test]
    fn refusals_warn_once_per_interval_with_the_count_held_back() {
        let metrics = Arc::new(Metrics::new());
        let fleet = Arc::new(FleetState::new(Default::default(), metrics.clone()));
        let intake = ReasonIntake::new(KeySpace::default(), Limits::default(), fleet, metrics);
        let refuse = |now_ms| intake.accept("lac/not/a/reason/key", None, now_ms).unwrap_err();
        assert_eq!(refuse(1_000).warn, Some(0));
        assert_eq!(refuse(1_500).warn, None);
        assert_eq!(refuse(1_900).warn, None);
        let third = refuse(2_000);
        assert_eq!((third.warn, third.count), (Some(2), 4));
    }
}
