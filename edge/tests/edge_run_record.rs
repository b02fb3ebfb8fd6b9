//! `lac-edge run --record` as a process on loopback zenoh: frames, a goal and a cloud's
//! hazard reports go in, SIGINT ends it; the independent Python `mcap` reader lists the
//! file's channels, schemas and counts against the edge's own counters, and the LaC
//! reader's inputs replayed into a fresh core rebuild the map the edge wrote at shutdown.

mod edge_run_support;

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use edge_run_support::*;
use lac_edge::core::EdgeCore;
use lac_edge::map::{CostMapEngine, MapSnapshot};
use lac_edge::perceive::LabelImageSegmenter;
use lac_edge::replay::ReplayInput;
use lac_edge::replay::lac_mcap::{LacRecording, is_lac_recording};
use lac_shared::{EdgeStatus, Goal};
use serde_json::Value;

/// Frames published; stamps `100 + 0.1 * seq`.
const FRAMES: u64 = 30;

fn python_read(path: &Path) -> Value {
    let python = lac_tests::venv_python("mcap and rosbags");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/read_mcap.py");
    let out = Command::new(python).arg(script).arg(path).output().expect("python runs");
    assert!(out.status.success(), "read_mcap.py failed:\n{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("read_mcap.py prints JSON")
}

/// Frames the core saw, dropped (latest-slot replacements) and rejected.
fn frames_accounted(s: &EdgeStatus) -> u64 {
    counter(s, "frames_processed") + counter(s, "frames_dropped") + counter(s, "frames_rejected")
}

/// Replays the recording into a fresh core set up as the recording says.
fn replay(recording: &Path) -> EdgeCore {
    let (setup, inputs) = LacRecording::read_all(recording).expect("recording reads");
    let config = setup.config.expect("the recording carries its edge config");
    let mut core = EdgeCore::new(config, Box::new(LabelImageSegmenter::new())).expect("core");
    if let Some(map) = setup.initial_map {
        core.restore_snapshot(map).expect("initial map restores");
    }
    for input in inputs {
        match input {
            ReplayInput::Frame { t, frame } => {
                let _ = core.on_frame(&frame, t);
            }
            ReplayInput::Report { t, report } => {
                let _ = core.on_report(*report, t);
            }
            ReplayInput::Goal { goal, .. } => core.set_goal(goal),
            ReplayInput::KeyframeFailed { t, seq, reason } => {
                core.on_keyframe_failed(seq, t, &reason)
            }
        }
    }
    core
}

fn max_abs_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_recorded_live_run_reads_back_and_replays_to_the_map_it_wrote() {
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("live.mcap");
    let table_path = dir.path().join("from_the_table.mcap");
    let snapshot = dir.path().join("map.snap");
    let port = free_port();
    let session = test_session(port).await;
    let k = keys();
    let id = robot();
    let mut statuses = collect(&session, k.status(&id)).await;
    let cloud = TestCloud::start(&session).await;
    let extra = format!(
        "[edge.keyframe]\nmin_interval_s = 0.5\n[snapshot]\npath = {:?}\ninterval_s = 600\n\
         [record]\npath = {:?}\nmap_period_s = 0.5\nqueue_capacity = 4096",
        snapshot.display().to_string(),
        table_path.display().to_string()
    );
    let config = config_toml(port, "", &extra);
    let mut edge = start_edge(dir.path(), "edge", &config, &["--record", mcap.to_str().unwrap()]);
    wait_for_edge(&session, &mut edge).await;

    send_frames(&session, 0..FRAMES / 2, 100.0, Duration::from_millis(100)).await;
    let goal = Goal { x: 1.0, y: 0.0, yaw: None };
    session.put(k.goal(&id), goal.to_json().unwrap()).await.unwrap();
    tokio::time::sleep(Duration::from_millis(200)).await;
    send_frames(&session, FRAMES / 2..FRAMES, 100.0, Duration::from_millis(100)).await;

    // Wait until every frame is accounted for and every keyframe query has ended.
    let status = wait_for(&mut statuses, Duration::from_secs(20), decode_status, |s| {
        frames_accounted(s) == FRAMES
            && counter(s, "keyframes_sent")
                <= counter(s, "reports_applied")
                    + counter(s, "reports_out_of_order")
                    + counter(s, "reason_failures")
    })
    .await
    .unwrap_or_else(|| panic!("the edge did not settle:\n{}", edge.log()));
    assert_eq!(status.counters.get("record_dropped"), Some(&0), "{:?}", status.counters);
    let processed = counter(&status, "frames_processed");
    let reports = counter(&status, "reports_applied") + counter(&status, "reports_out_of_order");
    let failures = counter(&status, "reason_failures");
    let keyframes = counter(&status, "keyframes_sent");
    assert!(processed >= FRAMES / 2, "{processed} of {FRAMES} frames processed");
    assert!(reports >= 1, "the cloud answered: {:?}", status.counters);

    let exit = edge.signal_and_wait("INT", Duration::from_secs(30));
    let log = edge.log();
    assert!(exit.is_some_and(|s| s.success()), "{exit:?}\n{log}");
    assert!(log.contains("recording finished"), "{log}");
    assert!(log.contains("final snapshot written"), "{log}");
    assert!(!table_path.exists(), "--record replaces `record.path`");
    cloud.stop().await;

    // (a) The independent reader: every channel, schema and count.
    let py = python_read(&mcap);
    let channels = py["channels"].as_object().expect("channels");
    let count = |t: &str| channels.get(t).and_then(|c| c["count"].as_u64()).unwrap_or(0);
    for (topic, schema) in [
        ("/camera/color/image_raw/compressed", "sensor_msgs/msg/CompressedImage"),
        ("/camera/aligned_depth_to_color/image_raw", "sensor_msgs/msg/Image"),
        ("/camera/color/camera_info", "sensor_msgs/msg/CameraInfo"),
        ("/tf", "tf2_msgs/msg/TFMessage"),
        ("/tf_static", "tf2_msgs/msg/TFMessage"),
        ("/goal_pose", "geometry_msgs/msg/PoseStamped"),
        ("/cmd_vel", "geometry_msgs/msg/Twist"),
        ("/lac/costmap", "nav_msgs/msg/OccupancyGrid"),
        ("/lac/layers/hazard", "nav_msgs/msg/OccupancyGrid"),
        ("/lac/layers/obstacle", "nav_msgs/msg/OccupancyGrid"),
        ("/lac/hazards", "visualization_msgs/msg/MarkerArray"),
        ("/lac/keyframe/compressed", "sensor_msgs/msg/CompressedImage"),
        ("/lac/hazard_reports", "std_msgs/msg/String"),
        ("/lac/status", "std_msgs/msg/String"),
    ] {
        let c = channels.get(topic).unwrap_or_else(|| panic!("{topic} missing: {channels:?}"));
        assert_eq!(c["schema"], schema, "{topic}");
        assert_eq!(c["message_encoding"], "cdr", "{topic}");
        assert_eq!(py["decoded_counts"][topic], c["count"], "{topic} decoded");
    }
    assert_eq!(channels["/lac/edge_input"]["message_encoding"], "postcard");
    for (topic, c) in channels {
        assert_eq!(py["summary_counts"][topic], c["count"], "{topic} summary count");
    }
    for t in [
        "/camera/color/image_raw/compressed",
        "/camera/aligned_depth_to_color/image_raw",
        "/camera/color/camera_info",
        "/tf",
        "/cmd_vel",
    ] {
        assert_eq!(count(t), processed, "{t}: one per frame the core processed");
    }
    assert_eq!(count("/tf_static"), 1);
    assert_eq!(count("/goal_pose"), 1);
    assert_eq!(py["decoded"]["/goal_pose"]["x"], 1.0);
    assert_eq!(count("/lac/keyframe/compressed"), keyframes);
    assert_eq!(count("/lac/hazard_reports"), reports + failures);
    assert_eq!(count("/lac/edge_input"), processed + reports + failures + 1);
    assert!(count("/lac/path") <= processed);
    // Map channels every 0.5 s of robot time (about 3 s of frames), plus the final map.
    let maps = count("/lac/costmap");
    assert!((4..=9).contains(&maps), "{maps} maps");
    for t in ["/lac/layers/hazard", "/lac/layers/obstacle", "/lac/hazards", "/lac/status"] {
        assert_eq!(count(t), maps, "{t}");
    }
    let end = &py["metadata"]["lac_recording_end"];
    assert!(end.is_object(), "the end metadata is written: {:?}", py["metadata"]);
    assert_eq!(py["metadata"]["lac_recording"]["robot_id"], ROBOT);

    // (b) Replayed into a fresh core, the recording rebuilds the map the edge wrote.
    assert!(is_lac_recording(&mcap).expect("readable"));
    let core = replay(&mcap);
    let replayed = core.snapshot().expect("the replay built a map");
    let live = MapSnapshot::read(&snapshot).expect("the final snapshot reads");
    assert_eq!(replayed.geometry, live.geometry);
    assert_eq!(replayed.labels, live.labels);
    assert_eq!(replayed.hazard_level, live.hazard_level);
    assert_eq!(replayed.hazard_label, live.hazard_label);
    assert_eq!(replayed.hazard_accepted, live.hazard_accepted);
    assert_eq!(replayed.obstacle_observed, live.obstacle_observed);
    let err = max_abs_diff(&replayed.obstacle_log_odds, &live.obstacle_log_odds);
    assert!(err <= 1e-6, "obstacle log-odds differ by {err}");
    assert!(live.hazard_level.contains(&3), "the wall's hazard is in the map");
    let map_config = core.config().map.clone();
    let fused = |s: MapSnapshot| {
        CostMapEngine::restore(map_config.clone(), s).expect("restores").fused().to_vec()
    };
    let (live_fused, replayed_fused) = (fused(live), fused(replayed));
    let err = max_abs_diff(&live_fused, &replayed_fused);
    assert!(err <= 1e-6, "fused maps differ by {err}");
    assert!(live_fused.iter().any(|&v| v > 0.0 && v < 1.0), "hazard cost to compare");
}

#[test]
fn a_recording_that_cannot_be_created_stops_the_start_naming_the_path() {
    let dir = tempfile::tempdir().unwrap();
    // A directory cannot be made below a plain file.
    let file = dir.path().join("plain-file");
    std::fs::write(&file, b"not a directory").unwrap();
    let bad = file.join("run.mcap");
    let config = config_toml(free_port(), "", "");
    let mut edge = start_edge(dir.path(), "edge", &config, &["--record", bad.to_str().unwrap()]);
    let exit = edge.wait(Duration::from_secs(60));
    let log = edge.log();
    assert!(exit.is_some_and(|s| !s.success()), "{exit:?}\n{log}");
    assert!(log.contains(&bad.display().to_string()), "{log}");
}
