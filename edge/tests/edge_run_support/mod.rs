//! Test support for `lac-edge run`: a synthetic RGB-D scene (a floor and a wall 2 m
//! ahead, with a label image), the real binary started on a temporary config (a
//! `lac_tests::Spawned`), a zenoh peer on loopback that plays driver, dashboard and
//! cloud, and cost-map geometry helpers. Ports and waiting come from `lac-tests`.

#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use lac_shared::{
    Annotation, CameraIntrinsics, ColorImage, CostMapMsg, DepthImage, EdgeStatus, FrameHeader,
    Hazard, HazardReport, InstanceLabel, KeySpace, KeyframeRequest, LabelImage, Limits, Pose3,
    RgbdFrame, RobotId, VelocityCommand,
};
pub use lac_tests::{Spawned, free_port};
use lac_tests::{loopback_peer, tcp_endpoint, wait_until_async};
use tokio::sync::mpsc::{UnboundedReceiver, unbounded_channel};

pub const ROBOT: &str = "go1";
/// Distance from the camera to the wall, along the optical axis (m).
pub const WALL_X: f64 = 2.01;
/// Height of the top of the wall (m); the camera is at 0.5 m.
pub const WALL_TOP: f64 = 1.2;
pub const CAMERA_HEIGHT: f64 = 0.5;
/// Instance label of the wall in the label image.
pub const WALL_LABEL: &str = "closed door";

pub fn keys() -> KeySpace {
    KeySpace::default()
}

pub fn robot() -> RobotId {
    RobotId::new(ROBOT).unwrap()
}

/// Camera optical frame (x right, y down, z forward) to base (x forward, y left, z up),
/// `CAMERA_HEIGHT` above the base origin.
pub fn camera_to_base() -> Pose3 {
    Pose3 { translation: [0.0, 0.0, CAMERA_HEIGHT], rotation: [0.5, -0.5, 0.5, -0.5] }
}

/// A `width x height` view of the scene from the origin looking along +x: floor at z = 0,
/// a wall at x = `WALL_X` from z = 0 to `WALL_TOP`, nothing above (no depth reading).
/// The wall is instance 1 (`WALL_LABEL`), the floor instance 2.
pub fn scene_frame(robot: &str, seq: u64, stamp: f64, width: u32, height: u32) -> RgbdFrame {
    let f = 40.0 * f64::from(width) / 64.0;
    let intrinsics = CameraIntrinsics {
        width,
        height,
        fx: f,
        fy: f,
        cx: f64::from(width) / 2.0,
        cy: f64::from(height) / 2.0,
    };
    let n = (width * height) as usize;
    let mut rgb = Vec::with_capacity(n * 3);
    let mut depth = Vec::with_capacity(n);
    let mut ids = Vec::with_capacity(n);
    for v in 0..height {
        for u in 0..width {
            let down = (f64::from(v) - intrinsics.cy) / intrinsics.fy;
            let wall_height = CAMERA_HEIGHT - down * WALL_X;
            let floor_depth = if down > 0.0 { CAMERA_HEIGHT / down } else { f64::INFINITY };
            let (d, id, colour) = if floor_depth < WALL_X {
                let checker = ((u / 4 + v / 4) % 2) as u8;
                (floor_depth, 2u16, [110 + 30 * checker, 110 + 30 * checker, 120])
            } else if (0.0..=WALL_TOP).contains(&wall_height) {
                let stripe = ((u / 3) % 2) as u8;
                (WALL_X, 1u16, [150, 95 + 20 * stripe, 60])
            } else {
                (0.0, 0u16, [200, 220, 255])
            };
            rgb.extend_from_slice(&colour);
            depth.push((d * 1000.0).round() as u16);
            ids.push(id);
        }
    }
    RgbdFrame {
        header: FrameHeader {
            robot_id: robot.to_string(),
            seq,
            stamp,
            intrinsics,
            camera_to_base: camera_to_base(),
            base_in_world: Pose3::identity(),
        },
        color: ColorImage::rgb8(width, height, rgb),
        depth: DepthImage::millimetres(width, height, depth),
        labels: Some(LabelImage {
            width,
            height,
            ids,
            names: vec![
                InstanceLabel { id: 1, label: WALL_LABEL.into() },
                InstanceLabel { id: 2, label: "floor".into() },
            ],
        }),
        annotations: vec![Annotation {
            instance_id: 1,
            label: "door".into(),
            attributes: BTreeMap::from([("state".to_string(), "closed".to_string())]),
        }],
    }
}

/// The 64x48 scene frame, encoded.
pub fn frame_bytes(seq: u64, stamp: f64) -> Vec<u8> {
    scene_frame(ROBOT, seq, stamp, 64, 48).encode().unwrap()
}

/// Value of the cost-map cell containing world point `(x, y)`.
pub fn cell_at(map: &CostMapMsg, x: f64, y: f64) -> i8 {
    let (col, row) = cell_index(map, x, y);
    map.data[row * map.width as usize + col]
}

pub fn cell_index(map: &CostMapMsg, x: f64, y: f64) -> (usize, usize) {
    let col = ((x - map.origin_x) / map.resolution).floor();
    let row = ((y - map.origin_y) / map.resolution).floor();
    assert!(col >= 0.0 && row >= 0.0, "({x}, {y}) outside the map");
    let (col, row) = (col as usize, row as usize);
    assert!(col < map.width as usize && row < map.height as usize, "({x}, {y}) outside the map");
    (col, row)
}

pub fn cell_value(map: &CostMapMsg, col: usize, row: usize) -> i8 {
    map.data[row * map.width as usize + col]
}

/// The OccupancyGrid value a cell `d` metres from the nearest hazard cell of anxiety
/// `a` should have: `round(100 * (a/3) * exp(-d^2 / (2 sigma^2)))` (DESIGN.md, step 5).
pub fn expected_hazard_value(d: f64, anxiety: u8, sigma: f64) -> i8 {
    let cost = f64::from(anxiety) / 3.0 * (-(d * d) / (2.0 * sigma * sigma)).exp();
    (cost * 100.0).round().clamp(0.0, 99.0) as i8
}

/// Column of the wall in `map`, and the row of y = 0.
pub fn wall_cell(map: &CostMapMsg) -> (usize, usize) {
    cell_index(map, WALL_X, 0.0 + map.resolution * 0.5)
}

/// A zenoh peer listening on `127.0.0.1:port`, multicast off.
pub async fn test_session(port: u16) -> zenoh::Session {
    zenoh::open(loopback_peer(Some(port), &[]).to_config().unwrap()).await.unwrap()
}

/// Raw payloads received on `key`.
pub async fn collect(session: &zenoh::Session, key: String) -> UnboundedReceiver<Vec<u8>> {
    let (tx, rx) = unbounded_channel();
    session
        .declare_subscriber(key)
        .callback(move |sample| {
            let _ = tx.send(sample.payload().to_bytes().into_owned());
        })
        .background()
        .await
        .unwrap();
    rx
}

/// The first message from `rx` within `timeout` that decodes and satisfies `pred`.
pub async fn wait_for<T>(
    rx: &mut UnboundedReceiver<Vec<u8>>,
    timeout: Duration,
    decode: impl Fn(&[u8]) -> Option<T>,
    pred: impl Fn(&T) -> bool,
) -> Option<T> {
    let deadline = tokio::time::Instant::now() + timeout;
    loop {
        let bytes = tokio::time::timeout_at(deadline, rx.recv()).await.ok()??;
        if let Some(value) = decode(&bytes)
            && pred(&value)
        {
            return Some(value);
        }
    }
}

/// Everything `rx` holds right now.
pub fn drain(rx: &mut UnboundedReceiver<Vec<u8>>) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    while let Ok(bytes) = rx.try_recv() {
        out.push(bytes);
    }
    out
}

pub fn decode_costmap(bytes: &[u8]) -> Option<CostMapMsg> {
    CostMapMsg::decode(bytes, &Limits::default()).ok()
}

pub fn decode_status(bytes: &[u8]) -> Option<EdgeStatus> {
    EdgeStatus::from_json(bytes, &Limits::default()).ok()
}

pub fn decode_cmd(bytes: &[u8]) -> Option<VelocityCommand> {
    VelocityCommand::decode(bytes, &Limits::default()).ok()
}

pub fn counter(status: &EdgeStatus, name: &str) -> u64 {
    status.counters.get(name).copied().unwrap_or(0)
}

/// A report naming the wall's label with anxiety 3, answering `keyframe`.
pub fn wall_report(keyframe: &KeyframeRequest) -> HazardReport {
    HazardReport {
        robot_id: keyframe.robot_id.clone(),
        keyframe_seq: keyframe.seq,
        stamp: keyframe.stamp,
        description: "A corridor ending in a closed door.".into(),
        object_list: vec![WALL_LABEL.into(), "floor".into()],
        hazard_reasoning: "The closed door may swing open towards the robot.".into(),
        hazards: vec![Hazard::new(WALL_LABEL, 3, "Someone may open it any moment.")],
        source: "test-cloud".into(),
        ..Default::default()
    }
}

/// The TOML of a test config: connects to the test peer at `test_port`, listens on a
/// free loopback port, status every 0.2 s; `top` goes before every table, `extra` is
/// appended (sections of its own).
pub fn config_toml(test_port: u16, top: &str, extra: &str) -> String {
    let listen = tcp_endpoint(free_port());
    let connect = tcp_endpoint(test_port);
    format!(
        r#"robot_id = "{ROBOT}"
{top}
[edge.controller]
samples = 400
threads = 1
[zenoh]
listen = ["{listen}"]
connect = ["{connect}"]
[publish]
status_interval_s = 0.2
summary_interval_s = 1.0
{extra}
"#
    )
}

/// Writes `config` into `dir` and starts `lac-edge run --config` on it, with `args`;
/// its stderr goes to `{name}.log` in `dir`.
pub fn start_edge(dir: &Path, name: &str, config: &str, args: &[&str]) -> Spawned {
    let config_path = dir.join(format!("{name}.toml"));
    std::fs::write(&config_path, config).unwrap();
    Spawned::builder(env!("CARGO_BIN_EXE_lac-edge"), dir.join(format!("{name}.log")))
        .arg("run")
        .arg("--config")
        .arg(&config_path)
        .args(args)
        .spawn()
}

/// Waits until the edge's liveliness token is visible from `session`; fails at once if
/// the edge exits.
pub async fn wait_for_edge(session: &zenoh::Session, edge: &mut Spawned) {
    let key = keys().health_edge(&robot());
    wait_until_async(
        "the edge's liveliness token",
        Duration::from_secs(15),
        Duration::from_millis(50),
        || {
            assert!(edge.running(), "lac-edge exited early:\n{}", edge.log());
            let key = key.clone();
            async move {
                let replies = session.liveliness().get(&key).await.ok()?;
                replies.recv_async().await.ok().map(|_| ())
            }
        },
    )
    .await;
}

/// Publishes the 64x48 scene frames `seqs` at `period`, stamps `base + 0.1 * seq`.
pub async fn send_frames(
    session: &zenoh::Session,
    seqs: std::ops::Range<u64>,
    base: f64,
    period: Duration,
) {
    let key = keys().rgbd(&robot());
    for seq in seqs {
        session.put(&key, frame_bytes(seq, base + 0.1 * seq as f64)).await.unwrap();
        tokio::time::sleep(period).await;
    }
}

/// A queryable on `lac/cloud/reason/go1` answering every keyframe with [`wall_report`],
/// recording what it received, plus the cloud's liveliness token.
pub struct TestCloud {
    pub received: Arc<Mutex<Vec<KeyframeRequest>>>,
    queryable: zenoh::query::Queryable<()>,
    token: zenoh::liveliness::LivelinessToken,
}

impl TestCloud {
    pub async fn start(session: &zenoh::Session) -> Self {
        let received = Arc::new(Mutex::new(Vec::new()));
        let log = received.clone();
        let runtime = tokio::runtime::Handle::current();
        let queryable = session
            .declare_queryable(keys().reason(&robot()))
            .callback(move |query| {
                let log = log.clone();
                runtime.spawn(async move {
                    let bytes = query.payload().map(|p| p.to_bytes().into_owned());
                    let keyframe = KeyframeRequest::decode(&bytes.unwrap(), &Limits::default())
                        .expect("the edge sent an invalid keyframe");
                    let report = wall_report(&keyframe);
                    log.lock().unwrap().push(keyframe);
                    query.reply(query.key_expr().clone(), report.to_json()).await.unwrap();
                });
            })
            .await
            .unwrap();
        let token = session
            .liveliness()
            .declare_token(keys().health_cloud(&lac_shared::RobotId::new("test-cloud").unwrap()))
            .await
            .unwrap();
        Self { received, queryable, token }
    }

    pub async fn stop(self) {
        self.token.undeclare().await.unwrap();
        self.queryable.undeclare().await.unwrap();
    }
}
