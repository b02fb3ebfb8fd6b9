//! `lac-edge run` with `[ros2]` on, against a ROS 2 robot played by a Python peer built
//! from PyPI packages (eclipse-zenoh for the session, rosbags for CDR and RIHS01): in the
//! bridge and the rmw_zenoh conventions the peer publishes camera, depth, camera info and
//! TF, sends a goal and one bad sample, and reports what it decoded of the cost map,
//! markers, path and commands; the expectations here are closed forms of the scene and
//! the configuration. Late joiners get the last cost map (a plain `get`; under rmw_zenoh
//! also a zenoh-ext advanced subscriber with history, as rmw_zenoh_cpp subscribes), and
//! `--costmap-only` publishes the map with no goal, path or command endpoint.
//! Frame-to-cost-map latency over ROS 2 is printed, never asserted.

mod edge_run_support;

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use edge_run_support::*;
use lac_shared::ros2::{dds_type_name, type_hash};
use serde_json::{Value, json};

/// The map of the test config: 120 x 100 cells of 5 cm.
const MAP_W: u32 = 120;
const MAP_H: u32 = 100;
const RES: f64 = 0.05;
/// Where the robot stands (map frame) and where it is sent.
const BASE: (f64, f64) = (0.3, -0.2);
const GOAL: (f64, f64) = (1.5, 0.3);

fn config(test_port: u16, edge_port: u16, convention: &str) -> String {
    format!(
        r#"robot_id = "{ROBOT}"
[edge.map]
width = {MAP_W}
height = {MAP_H}
resolution = {RES}
[edge.controller]
samples = 400
threads = 1
[zenoh]
listen = ["tcp/127.0.0.1:{edge_port}"]
connect = ["tcp/127.0.0.1:{test_port}"]
[publish]
status_interval_s = 0.2
summary_interval_s = 0
[ros2]
enabled = true
convention = "{convention}"
pair_tolerance_s = 0.01
"#
    )
}

fn run_peer(dir: &Path, edge_port: u16, convention: &str) -> Value {
    let request = json!({
        "connect": format!("tcp/127.0.0.1:{edge_port}"),
        "convention": convention,
        "domain_id": 0,
        "namespace": "/",
        "frames": 30,
        "period_s": 0.1,
        "base": [BASE.0, BASE.1],
        "goal": [GOAL.0, GOAL.1],
        "camera_height": CAMERA_HEIGHT,
        "wall_x": WALL_X,
        "width": 64,
        "height": 48,
    });
    let request_path = dir.join("peer.json");
    std::fs::write(&request_path, request.to_string()).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/ros2_peer.py");
    let python = lac_tests::venv_python("eclipse-zenoh, rosbags and numpy");
    let output =
        Command::new(python).arg(script).arg(&request_path).output().expect("run ros2_peer.py");
    assert!(
        output.status.success(),
        "ros2_peer.py failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).expect("the peer prints JSON")
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

/// Value of the cell holding world `(x, y)` in the reported grid.
fn grid_cell(grid: &Value, x: f64, y: f64) -> i64 {
    let origin = &grid["origin"];
    let col = ((x - f(&origin[0])) / RES).floor() as usize;
    let row = ((y - f(&origin[1])) / RES).floor() as usize;
    grid["data"][row * MAP_W as usize + col].as_i64().unwrap()
}

/// The mapping outputs every mode has (cost map, markers, the latched map for late
/// joiners); returns the median latency (ms).
fn check_map_outputs(report: &Value, edge: &Spawned) -> f64 {
    let log = || edge.log();
    assert_eq!(report["decode_errors"], json!([]), "rosbags could not decode:\n{}", log());
    let grid = &report["costmap_last"];
    assert!(grid.is_object(), "no cost map over ROS 2:\n{}", log());
    assert_eq!(grid["frame_id"], "map");
    assert_eq!(grid["width"], MAP_W);
    assert_eq!(grid["height"], MAP_H);
    assert_eq!(grid["data_len"], MAP_W * MAP_H);
    assert!((f(&grid["resolution"]) - RES).abs() < 1e-7);
    // The window is centred on the robot's first pose; identity orientation.
    let origin = grid["origin"].as_array().unwrap();
    let expected = [BASE.0 - f64::from(MAP_W) * RES / 2.0, BASE.1 - f64::from(MAP_H) * RES / 2.0];
    assert!((f(&origin[0]) - expected[0]).abs() < 1e-9, "origin {origin:?}, expected {expected:?}");
    assert!((f(&origin[1]) - expected[1]).abs() < 1e-9, "origin {origin:?}, expected {expected:?}");
    assert_eq!(
        origin[2..].iter().map(f).collect::<Vec<_>>(),
        [0.0, 0.0, 0.0, 0.0, 1.0],
        "origin z and orientation"
    );
    // The wall (WALL_X ahead of the camera) is an obstacle; the floor before it is free.
    let wall = grid_cell(grid, BASE.0 + WALL_X + RES / 2.0, BASE.1 + RES / 2.0);
    assert_eq!(wall, 100, "the wall's cell");
    let floor = grid_cell(grid, BASE.0 + 0.8, BASE.1 + RES / 2.0);
    assert_eq!(floor, 0, "a floor cell in view");
    // Markers: every array starts with DELETEALL (3), all in the map frame.
    let arrays = report["marker_arrays"].as_array().unwrap();
    assert!(!arrays.is_empty(), "no hazard markers:\n{}", log());
    for array in arrays {
        assert_eq!(array["actions"][0], 3);
        assert!(array["frame_ids"].as_array().unwrap().iter().all(|f| f == "map"));
    }
    // A late joiner gets the latched cost map.
    let late = report["late_joiner"].as_array().unwrap();
    assert_eq!(late.len(), 1, "late joiner replies: {late:?}");
    assert_eq!(late[0]["width"], MAP_W);
    assert_eq!(late[0]["frame_id"], "map");
    let mut latencies: Vec<f64> = report["latency_ms"].as_array().unwrap().iter().map(f).collect();
    assert!(!latencies.is_empty(), "no cost map carried a frame's stamp");
    latencies.sort_by(f64::total_cmp);
    latencies[latencies.len() / 2]
}

/// The driving outputs (path and commands) of the full mode.
fn check_drive_outputs(report: &Value, edge: &Spawned) {
    let log = || edge.log();
    // The path runs from the robot towards the goal in the map frame.
    let paths = report["paths"].as_array().unwrap();
    let path = paths.last().unwrap_or_else(|| panic!("no path:\n{}", log()));
    assert_eq!(path["frame_id"], "map");
    assert_eq!(path["pose_frames"], json!(["map"]));
    let poses = path["poses"].as_array().unwrap();
    assert!(poses.len() >= 2, "{path}");
    let first = &poses[0];
    let last = poses.last().unwrap();
    assert!((f(&first[0]) - BASE.0).hypot(f(&first[1]) - BASE.1) < 0.2, "path starts at {first}");
    assert!((f(&last[0]) - GOAL.0).hypot(f(&last[1]) - GOAL.1) < 0.2, "path ends at {last}");
    // Commands: planar twists, forward towards the goal once it is known.
    let cmds = report["cmd_vel"].as_array().unwrap();
    assert!(!cmds.is_empty(), "no commands:\n{}", log());
    for cmd in cmds {
        let c: Vec<f64> = cmd.as_array().unwrap().iter().map(f).collect();
        assert_eq!((c[2], c[3], c[4]), (0.0, 0.0, 0.0), "linear.z, angular.x, angular.y: {c:?}");
    }
    assert!(cmds.iter().any(|c| f(&c[0]) > 0.0), "never drove forward: {cmds:?}");
}

/// The edge's status once it has counted the peer's bad sample.
async fn status_after_peer(session: &zenoh::Session) -> lac_shared::EdgeStatus {
    let mut statuses = collect(session, keys().status(&robot())).await;
    wait_for(&mut statuses, Duration::from_secs(3), decode_status, |_| true)
        .await
        .expect("a status")
}

fn check_counters(status: &lac_shared::EdgeStatus, goals: u64) {
    assert_eq!(counter(status, "ros2_samples_bad_cdr_depth"), 1, "{:?}", status.counters);
    assert!(counter(status, "ros2_frames_assembled") >= 25, "{:?}", status.counters);
    assert_eq!(counter(status, "ros2_goals"), goals, "{:?}", status.counters);
    assert!(counter(status, "frames_processed") >= 20, "{:?}", status.counters);
}

async fn run_convention(convention: &str) -> (Value, f64) {
    run_mode(convention, false).await
}

/// Runs the edge (with `--costmap-only` when asked) against the peer and checks it.
async fn run_mode(convention: &str, costmap_only: bool) -> (Value, f64) {
    let dir = tempfile::tempdir().unwrap();
    let test_port = free_port();
    let session = test_session(test_port).await;
    let edge_port = free_port();
    let args: &[&str] = if costmap_only { &["--costmap-only"] } else { &[] };
    let mut edge = start_edge(dir.path(), "edge", &config(test_port, edge_port, convention), args);
    wait_for_edge(&session, &mut edge).await;
    let report = {
        let dir = dir.path().to_owned();
        let convention = convention.to_owned();
        tokio::task::spawn_blocking(move || run_peer(&dir, edge_port, &convention)).await.unwrap()
    };
    let median = check_map_outputs(&report, &edge);
    if costmap_only {
        // Nav2 drives: no goal subscription, no path, no commands.
        assert_eq!(report["path_count"], 0, "a path in costmap-only mode");
        assert_eq!(report["cmd_vel"], json!([]), "commands in costmap-only mode");
    } else {
        check_drive_outputs(&report, &edge);
    }
    check_counters(&status_after_peer(&session).await, u64::from(!costmap_only));
    println!(
        "{convention}: frame (depth put by the peer) -> /lac/costmap received, 64x48, {}x{} map: median {median:.2} ms over {} frames",
        MAP_W,
        MAP_H,
        report["latency_ms"].as_array().unwrap().len()
    );
    (report, median)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bridge_convention_round_trip() {
    let (report, _) = run_convention("bridge").await;
    // The bridge convention carries no attachment.
    for (topic, n) in report["attachment_counts"].as_object().unwrap() {
        assert_eq!(n, 0, "{topic} carried attachments");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn rmw_zenoh_convention_round_trip() {
    let (report, _) = run_convention("rmw_zenoh").await;
    // Every sample carries rmw_zenoh's attachment with increasing sequence numbers.
    for (topic, list) in report["attachments"].as_object().unwrap() {
        let list = list.as_array().unwrap();
        assert!(!list.is_empty(), "{topic}: no attachment");
        let seqs: Vec<i64> = list.iter().map(|a| a["sequence_number"].as_i64().unwrap()).collect();
        assert!(seqs.windows(2).all(|w| w[1] > w[0]), "{topic}: {seqs:?}");
        assert!(
            list.iter().all(|a| a["gid_len"] == 16 && a["source_timestamp"].as_i64().unwrap() > 0)
        );
    }
    // Liveliness: the node and one token per publisher and subscription, with the types
    // and hashes rosbags computes.
    let tokens = report["tokens"].as_array().unwrap();
    let ours: Vec<&Value> = tokens.iter().filter(|t| t["node_name"] == "lac_edge").collect();
    let node: Vec<&&Value> = ours.iter().filter(|t| t["kind"] == "NN").collect();
    assert_eq!(node.len(), 1, "{tokens:?}");
    assert_eq!(node[0]["namespace"], "/");
    assert_eq!(node[0]["domain_id"], 0);
    let expected = report["expected_types"].as_object().unwrap();
    let endpoint = |kind: &str, topic: &str| {
        let found: Vec<&&Value> =
            ours.iter().filter(|t| t["kind"] == kind && t["topic"] == topic).collect();
        assert_eq!(found.len(), 1, "{kind} {topic}: {ours:?}");
        let want = &expected[topic];
        assert_eq!(found[0]["type"], want["type"], "{topic}");
        assert_eq!(found[0]["hash"], want["hash"], "{topic}");
        (*found[0]).clone()
    };
    for topic in [
        "/camera/color/image_raw",
        "/camera/aligned_depth_to_color/image_raw",
        "/camera/color/camera_info",
        "/tf",
        "/tf_static",
        "/goal_pose",
    ] {
        endpoint("MS", topic);
    }
    for topic in ["/lac/hazards", "/lac/path", "/cmd_vel"] {
        endpoint("MP", topic);
    }
    // A late rmw_zenoh-style subscription (advanced subscriber with history) gets the last
    // cost map from the edge's publisher cache, with no new publish.
    let history = report["late_history"].as_array().unwrap();
    assert_eq!(history.len(), 1, "history replies: {history:?}");
    assert_eq!(history[0]["width"], MAP_W);
    assert_eq!(history[0]["frame_id"], "map");
    assert_eq!(history[0]["stamp"], report["costmap_last_stamp"], "not the last cost map");
    // The cost map is announced transient local, depth 1 (rmw_zenoh's QoS encoding).
    let costmap = endpoint("MP", "/lac/costmap");
    assert_eq!(costmap["qos"], ":1:,1:,:,:,,", "{costmap}");
    // Our hashes are the ones rosbags computes (independently computed above).
    assert_eq!(
        expected["/lac/costmap"]["hash"].as_str().unwrap(),
        type_hash("nav_msgs/msg/OccupancyGrid").unwrap()
    );
    assert_eq!(
        expected["/cmd_vel"]["type"].as_str().unwrap(),
        dds_type_name("geometry_msgs/msg/Twist").unwrap()
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn costmap_only_maps_and_leaves_driving_to_nav2() {
    let (report, _) = run_mode("rmw_zenoh", true).await;
    // The graph shows what the mode does: the cost map and markers are published; no goal
    // subscription, path or command publisher exists.
    let tokens = report["tokens"].as_array().unwrap();
    let ours: Vec<&Value> = tokens.iter().filter(|t| t["node_name"] == "lac_edge").collect();
    let has =
        |kind: &str, topic: &str| ours.iter().any(|t| t["kind"] == kind && t["topic"] == topic);
    assert!(has("MP", "/lac/costmap") && has("MP", "/lac/hazards"), "{ours:?}");
    assert!(has("MS", "/camera/color/image_raw"), "{ours:?}");
    for (kind, topic) in [("MS", "/goal_pose"), ("MP", "/lac/path"), ("MP", "/cmd_vel")] {
        assert!(!has(kind, topic), "{kind} {topic} declared in costmap-only mode: {ours:?}");
    }
    assert_eq!(report["late_history"].as_array().map(Vec::len), Some(1));
}
