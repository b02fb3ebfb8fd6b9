//! `lac-sim serve --record`: the served dynamic-door run is recorded while a test zenoh
//! peer plays the edge (liveliness token, cost maps, status, hazards, velocity commands).
//! After the process exits (end of run, or SIGINT) the file is read by the independent
//! Python `mcap` reader (channels, schemas, counts against the serve's own final counts
//! and the drop counts the file closes with) and by the LaC reader, whose frame inputs
//! must be the frames the peer received, stamp for stamp. Waits are generous; no
//! assertion depends on how fast the machine is.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use lac_edge::replay::ReplayInput;
use lac_edge::replay::lac_mcap::LacRecording;
use lac_shared::{
    ActiveHazards, CostMapMsg, EdgeStatus, Goal, Limits, Pose2, RgbdFrame, VelocityCommand,
};
use lac_tests::{Spawned, free_port, http_request, loopback_peer, wait_until};
use serde_json::Value;
use zenoh::Wait;

const WAIT: Duration = Duration::from_secs(120);
const POLL: Duration = Duration::from_millis(50);

const CONFIG: &str = r#"
camera = { width = 96, height = 72 }
camera_rate_hz = 10.0
cmd_timeout_s = 2.0
"#;

struct Served {
    process: Spawned,
    http: u16,
    zenoh: u16,
    mcap: PathBuf,
}

fn start(dir: &Path, extra: &[&str]) -> Served {
    std::fs::write(dir.join("serve.toml"), CONFIG).unwrap();
    let (http, zenoh) = (free_port(), free_port());
    let mcap = dir.join("rec/serve.mcap");
    let process = Spawned::builder(env!("CARGO_BIN_EXE_lac-sim"), dir.join("serve.log"))
        .arg("serve")
        .args(["--scenario", "dynamic_door", "--realtime-factor", "1"])
        .arg("--config")
        .arg(dir.join("serve.toml"))
        .arg("--record")
        .arg(&mcap)
        .args(["--http", &format!("127.0.0.1:{http}")])
        .args(["--zenoh-listen", &format!("tcp/127.0.0.1:{zenoh}")])
        .args(extra)
        .spawn();
    let served = Served { process, http, zenoh, mcap };
    wait_until("the HTTP server", WAIT, POLL, || {
        http_request(http, "GET", "/healthz").ok().filter(|r| r.code == 200)
    });
    served
}

fn peer(zenoh_port: u16) -> zenoh::Session {
    let config = loopback_peer(None, &[zenoh_port]).to_config().unwrap();
    zenoh::open(config).wait().unwrap()
}

fn status(port: u16) -> Value {
    let r = http_request(port, "GET", "/status").unwrap();
    assert_eq!(r.code, 200, "{}", r.body);
    serde_json::from_str(&r.body).unwrap()
}

fn count(v: &Value, key: &str) -> u64 {
    v[key].as_u64().unwrap_or_else(|| panic!("{key} is not a count: {v}"))
}

/// Stamps of the frames the peer received, by sequence number.
fn collect_frames(
    session: &zenoh::Session,
) -> (zenoh::pubsub::Subscriber<()>, Arc<Mutex<BTreeMap<u64, f64>>>) {
    let seen = Arc::new(Mutex::new(BTreeMap::new()));
    let sink = seen.clone();
    let sub = session
        .declare_subscriber("lac/robot/go1/rgbd")
        .callback(move |s| {
            let frame = RgbdFrame::decode(&s.payload().to_bytes(), &Limits::default()).unwrap();
            sink.lock().unwrap().insert(frame.header.seq, frame.header.stamp);
        })
        .wait()
        .unwrap();
    (sub, seen)
}

/// `key=value` of the log line containing `marker`, as a number.
fn logged(log: &str, marker: &str, key: &str) -> u64 {
    let line = log
        .lines()
        .rev()
        .find(|l| l.contains(marker))
        .unwrap_or_else(|| panic!("no {marker:?} line in\n{log}"));
    let prefix = format!("{key}=");
    line.split_whitespace()
        .find_map(|w| w.strip_prefix(&prefix))
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no {key} in {line:?}"))
}

fn python() -> PathBuf {
    lac_tests::venv_python("mcap and rosbags")
}

/// The edge's MCAP reader script: channels, schemas, counts, metadata, decoded fields.
fn python_read(path: &Path) -> Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../edge/tests/python/read_mcap.py");
    let out = Command::new(python()).arg(script).arg(path).output().expect("python runs");
    assert!(out.status.success(), "read_mcap.py failed:\n{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("read_mcap.py prints JSON")
}

/// Every `std_msgs/String` on `topic`, decoded from CDR by hand in Python (encapsulation
/// header, uint32 length with the NUL, the bytes) and parsed as JSON.
fn python_json_texts(path: &Path, topic: &str) -> Vec<Value> {
    let script = r#"
import json, struct, sys
from mcap.reader import make_reader
out = []
with open(sys.argv[1], "rb") as f:
    for schema, channel, message in make_reader(f).iter_messages(topics=[sys.argv[2]]):
        n = struct.unpack_from("<I", message.data, 4)[0]
        out.append(json.loads(message.data[8:8 + n - 1].decode()))
print(json.dumps(out))
"#;
    let out = Command::new(python()).args(["-c", script]).arg(path).arg(topic).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

fn costmap(stamp: f64) -> CostMapMsg {
    let (width, height) = (20u32, 10u32);
    CostMapMsg {
        robot_id: "go1".into(),
        stamp,
        width,
        height,
        resolution: 0.1,
        origin_x: -1.0,
        origin_y: -0.5,
        robot_pose: Pose2::new(0.8, 0.65, 0.0),
        data: (0..width * height).map(|i| (i % 101) as i8 - 1).collect(),
    }
}

fn forward(speed: f64) -> Vec<u8> {
    VelocityCommand { stamp: 0.0, linear_x: speed, linear_y: 0.0, angular_z: 0.0 }.encode().unwrap()
}

/// What the recording's closing metadata says was dropped, by event kind.
fn dropped(read: &Value, kind: &str) -> u64 {
    read["metadata"]["lac_recording_end"][format!("dropped_{kind}")]
        .as_str()
        .map_or(0, |v| v.parse().unwrap())
}

fn channel<'a>(read: &'a Value, topic: &str) -> &'a Value {
    let c = &read["channels"][topic];
    assert!(c.is_object(), "no channel {topic}: {}", read["channels"]);
    c
}

fn channel_count(read: &Value, topic: &str) -> u64 {
    count(channel(read, topic), "count")
}

#[test]
fn records_the_robot_side_of_a_served_run_until_it_finishes() {
    let dir = tempfile::tempdir().unwrap();
    let mut served = start(dir.path(), &["--exit-on-finish"]);
    let http = served.http;
    let session = peer(served.zenoh);
    let (frames_sub, seen) = collect_frames(&session);

    // The edge appears: the serve hands it the route goal.
    let token = session.liveliness().declare_token("lac/health/edge/go1").wait().unwrap();
    wait_until("the goal", WAIT, POLL, || {
        (count(&status(http), "goals_published") >= 1).then_some(())
    });

    // What an edge sends back: three cost maps, one that does not decode, a status, hazards.
    for k in 0..3 {
        session
            .put("lac/robot/go1/costmap", costmap(0.5 * f64::from(k)).encode().unwrap())
            .wait()
            .unwrap();
    }
    session.put("lac/robot/go1/costmap", vec![7u8; 16]).wait().unwrap();
    let edge_status = EdgeStatus { robot_id: "go1".into(), stamp: 1.0, ..Default::default() };
    session.put("lac/robot/go1/status", edge_status.to_json().unwrap()).wait().unwrap();
    let hazards = ActiveHazards { robot_id: "go1".into(), stamp: 1.0, ..Default::default() };
    session.put("lac/robot/go1/hazards", hazards.to_json().unwrap()).wait().unwrap();
    let s = wait_until("the edge's messages", WAIT, POLL, || {
        let s = status(http);
        (count(&s, "costmaps_received") >= 4
            && count(&s, "edge_status_received") >= 1
            && count(&s, "hazards_received") >= 1)
            .then_some(s)
    });
    assert_eq!(s["recording"]["costmaps_undecodable"], 1, "{s}");
    assert_eq!(s["recording"]["finished"], false);

    // Drive straight at the door until the run ends (the door swings into the robot).
    let cmd = session.declare_publisher("lac/robot/go1/cmd_vel").wait().unwrap();
    let deadline = Instant::now() + WAIT;
    while served.process.running() && Instant::now() < deadline {
        cmd.put(forward(0.8)).wait().unwrap();
        std::thread::sleep(Duration::from_millis(50));
    }
    let exit = served.process.wait(WAIT).expect("the process exits at the end of the run");
    assert!(exit.success(), "exit status {exit}\n{}", served.process.log());
    drop((cmd, token, frames_sub));
    session.close().wait().unwrap();

    let log = served.process.log();
    let frames_published = logged(&log, "simulator stopped", "frames_published");
    let cmd_received = logged(&log, "simulator stopped", "cmd_received");
    let goals_published = logged(&log, "simulator stopped", "goals_published");
    assert!(frames_published >= 5 && cmd_received >= 5 && goals_published >= 1, "{log}");

    // The independent reader: every channel with its schema and count.
    let read = python_read(&served.mcap);
    let end = &read["metadata"]["lac_recording_end"];
    assert!(end.is_object(), "the file was closed: {}", read["metadata"]);
    let frames = frames_published - dropped(&read, "input_frame");
    let expected: &[(&str, &str, u64)] = &[
        ("/camera/color/image_raw/compressed", "sensor_msgs/msg/CompressedImage", frames),
        ("/camera/aligned_depth_to_color/image_raw", "sensor_msgs/msg/Image", frames),
        ("/camera/color/camera_info", "sensor_msgs/msg/CameraInfo", frames),
        ("/tf", "tf2_msgs/msg/TFMessage", frames),
        ("/tf_static", "tf2_msgs/msg/TFMessage", 1),
        (
            "/sim/ground_truth",
            "geometry_msgs/msg/PoseStamped",
            frames_published - dropped(&read, "pose"),
        ),
        (
            "/goal_pose",
            "geometry_msgs/msg/PoseStamped",
            goals_published - dropped(&read, "input_other"),
        ),
        ("/cmd_vel", "geometry_msgs/msg/Twist", cmd_received - dropped(&read, "command")),
        ("/lac/costmap", "nav_msgs/msg/OccupancyGrid", 3 - dropped(&read, "observed_costmap")),
        ("/lac/status", "std_msgs/msg/String", 1),
        ("/lac/active_hazards", "std_msgs/msg/String", 1),
    ];
    assert_eq!(dropped(&read, "json"), 0, "{end}");
    for &(topic, schema, n) in expected {
        let c = channel(&read, topic);
        assert_eq!(c["schema"], schema, "{topic}");
        assert_eq!(
            (c["schema_encoding"].as_str(), c["message_encoding"].as_str()),
            (Some("ros2msg"), Some("cdr")),
            "{topic}"
        );
        assert_eq!(count(c, "count"), n, "{topic}");
        assert_eq!(read["decoded_counts"][topic], n, "every {topic} message decodes");
    }
    let edge_input = channel(&read, "/lac/edge_input");
    assert_eq!(edge_input["schema"], "lac_edge/EdgeInput");
    let goals = channel_count(&read, "/goal_pose");
    assert_eq!(count(edge_input, "count"), frames + goals);
    // Nothing else, and the summary's statistics agree with what was read.
    let events = channel_count(&read, "/sim/events");
    let topics: Vec<&String> = read["channels"].as_object().unwrap().keys().collect();
    assert_eq!(topics.len(), expected.len() + 2, "{topics:?}");
    for (topic, c) in read["channels"].as_object().unwrap() {
        assert_eq!(read["summary_counts"][topic], c["count"], "{topic}");
    }
    assert!(read["chunks"].as_u64().unwrap() >= 1);
    assert_eq!(read["compression"], serde_json::json!(["zstd"]));
    let opening = &read["metadata"]["lac_recording"];
    assert_eq!(opening["scenario"], "dynamic_door");
    assert_eq!(opening["route"], "forward");
    assert!(opening["recorded_by"].as_str().unwrap().starts_with("lac-sim serve"));
    assert!(read["attachments"].as_array().unwrap().is_empty(), "no edge config is invented");

    // Decoded contents: the route start as the first true pose, the map as sent, the command.
    let truth = &read["decoded"]["/sim/ground_truth"];
    assert!(
        (truth["x"].as_f64().unwrap() - 0.8).abs() < 1e-6
            && (truth["y"].as_f64().unwrap() - 0.65).abs() < 1e-6,
        "{truth}"
    );
    let grid = &read["decoded"]["/lac/costmap"];
    assert_eq!(
        (grid["width"].as_u64(), grid["height"].as_u64(), grid["cells"].as_u64()),
        (Some(20), Some(10), Some(200))
    );
    assert_eq!((grid["min"].as_i64(), grid["max"].as_i64()), (Some(-1), Some(99)));
    assert_eq!(read["decoded"]["/cmd_vel"]["linear_x"], 0.8);
    assert_eq!(read["decoded"]["/lac/status"]["json"]["robot_id"], "go1");

    // The run's events: the door's event, the collision and the end, in time order.
    let texts = python_json_texts(&served.mcap, "/sim/events");
    assert_eq!(texts.len() as u64, events);
    let kinds: Vec<&str> = texts.iter().filter_map(|e| e["event"].as_str()).collect();
    assert!(kinds.contains(&"scenario_event") && kinds.last() == Some(&"finished"), "{texts:?}");
    assert!(texts.windows(2).all(|w| w[0]["t"].as_f64() <= w[1]["t"].as_f64()));

    // The LaC reader: the frame inputs are the published frames, stamp for stamp.
    let (setup, inputs) = LacRecording::read_all(&served.mcap).unwrap();
    assert!(setup.config.is_none() && setup.initial_map.is_none());
    let times: Vec<f64> = inputs.iter().map(ReplayInput::time).collect();
    assert!(times.windows(2).all(|w| w[0] <= w[1]), "inputs in time order");
    let recorded: BTreeMap<u64, f64> = inputs
        .iter()
        .filter_map(|i| match i {
            ReplayInput::Frame { t, frame } => {
                assert_eq!(*t, frame.header.stamp);
                Some((frame.header.seq, frame.header.stamp))
            }
            _ => None,
        })
        .collect();
    assert_eq!(recorded.len() as u64, frames);
    let seen = seen.lock().unwrap().clone();
    assert!(seen.len() >= 5, "the peer saw {} frames", seen.len());
    for (seq, stamp) in &seen {
        assert_eq!(recorded.get(seq), Some(stamp), "frame {seq} as published");
    }
    let goal_inputs: Vec<Goal> = inputs
        .iter()
        .filter_map(|i| match i {
            ReplayInput::Goal { goal, .. } => Some(*goal),
            _ => None,
        })
        .collect();
    assert_eq!(goal_inputs.len() as u64, goals);
    assert!(goal_inputs.iter().all(|g| *g == Goal { x: 9.2, y: 0.65, yaw: None }));
}

#[test]
fn sigint_closes_the_recording() {
    let dir = tempfile::tempdir().unwrap();
    let mut served = start(dir.path(), &[]);
    let http = served.http;
    wait_until("a few frames", WAIT, POLL, || {
        (count(&status(http), "frames_published") >= 5).then_some(())
    });
    let exit = served.process.signal_and_wait("INT", WAIT).expect("the process exits");
    assert!(exit.success(), "exit status {exit}");
    let frames_published = logged(&served.process.log(), "simulator stopped", "frames_published");
    let read = python_read(&served.mcap);
    assert!(read["metadata"]["lac_recording_end"].is_object(), "{}", read["metadata"]);
    let frames = frames_published - dropped(&read, "input_frame");
    assert_eq!(channel_count(&read, "/camera/color/image_raw/compressed"), frames);
    let (_, inputs) = LacRecording::read_all(&served.mcap).unwrap();
    assert_eq!(inputs.len() as u64, frames, "frames only: no edge, no goal");
}
