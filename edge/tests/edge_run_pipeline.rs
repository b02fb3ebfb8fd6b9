//! `lac-edge run` as a process on loopback zenoh: synthetic frames in, cost maps,
//! velocity commands and status out on the right keys with the contents the scene
//! implies; a goal over zenoh; no cloud; corrupted and oversized payloads.

mod edge_run_support;

use std::time::Duration;

use edge_run_support::*;
use lac_shared::{CloudLink, Goal, Limits};
use zenoh::qos::CongestionControl;

fn stamp_of(seq: u64) -> f64 {
    100.0 + 0.1 * seq as f64
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn frames_in_costmap_cmd_and_status_out() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let session = test_session(port).await;
    let k = keys();
    let id = robot();
    let mut cmds = collect(&session, k.cmd_vel(&id)).await;
    let mut maps = collect(&session, k.costmap(&id)).await;
    let mut statuses = collect(&session, k.status(&id)).await;
    let config = config_toml(port, "", "[edge.keyframe]\nmin_interval_s = 5.0");
    let mut edge = start_edge(dir.path(), "edge", &config, &[]);
    wait_for_edge(&session, &mut edge).await;

    send_frames(&session, 0..12, 100.0, Duration::from_millis(80)).await;
    let sent: Vec<f64> = (0..12).map(stamp_of).collect();

    // One command per processed frame, stamped with that frame's robot time; no goal
    // yet, so the robot is told to stand still.
    tokio::time::sleep(Duration::from_millis(300)).await;
    let commands: Vec<_> = drain(&mut cmds).iter().filter_map(|b| decode_cmd(b)).collect();
    assert!(commands.len() >= 6, "{} commands:\n{}", commands.len(), edge.log());
    for c in &commands {
        assert!(sent.iter().any(|s| (s - c.stamp).abs() < 1e-9), "stamp {}", c.stamp);
        assert_eq!((c.linear_x, c.linear_y, c.angular_z), (0.0, 0.0, 0.0));
    }

    // The cost map: the wall 2.01 m ahead is an obstacle (100), the floor between robot
    // and wall is free (0), behind the wall is unknown (-1).
    let maps_now: Vec<_> = drain(&mut maps).iter().filter_map(|b| decode_costmap(b)).collect();
    let map = maps_now.last().expect("no cost map");
    assert_eq!(map.robot_id, ROBOT);
    assert_eq!(map.resolution, 0.05);
    assert_eq!((map.width, map.height), (400, 400));
    assert!(sent.contains(&map.stamp));
    for y in [-1.2, -0.5, 0.0, 0.5, 1.2] {
        assert_eq!(cell_at(map, WALL_X + 0.01, y), 100, "wall at y = {y}");
        assert_eq!(cell_at(map, 1.9, y), 0, "floor at y = {y}");
        assert_eq!(cell_at(map, 3.0, y), -1, "behind the wall at y = {y}");
    }
    for x in [0.9, 1.5, 1.95] {
        assert_eq!(cell_at(map, x, 0.0), 0, "floor at x = {x}");
    }
    // Beside the field of view (about +-39 degrees) nothing was seen.
    assert_eq!(cell_at(map, 1.0, 1.8), -1);

    // Status: robot, rates, per-stage timings, no rejections, cloud down (nobody answers).
    let status = wait_for(&mut statuses, Duration::from_secs(3), decode_status, |s| {
        s.counters.contains_key("reason_failures")
    })
    .await
    .unwrap_or_else(|| panic!("no status:\n{}", edge.log()));
    assert_eq!(status.robot_id, ROBOT);
    for stage in ["segment", "map", "plan", "control", "total", "decode", "frame_to_cmd"] {
        assert!(status.stage_ms.contains_key(stage), "stage {stage}: {:?}", status.stage_ms);
    }
    assert_eq!(counter(&status, "frames_rejected"), 0);
    assert_eq!(status.cloud_link, CloudLink::Down);
    assert_eq!(status.report_age_s, None);

    // A goal over zenoh: 1 m straight ahead on free floor -> the robot is told to go.
    let goal = Goal { x: 1.0, y: 0.0, yaw: None };
    session.put(k.goal(&id), goal.to_json().unwrap()).await.unwrap();
    tokio::time::sleep(Duration::from_millis(200)).await;
    drain(&mut cmds);
    send_frames(&session, 12..24, 100.0, Duration::from_millis(80)).await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    let commands: Vec<_> = drain(&mut cmds).iter().filter_map(|b| decode_cmd(b)).collect();
    let last = commands.last().unwrap_or_else(|| panic!("no commands:\n{}", edge.log()));
    assert!(last.stamp > stamp_of(12) - 1e-9);
    assert!(last.linear_x > 0.05, "{last:?}");
    assert!(last.angular_z.abs() < 0.5, "{last:?}");
    assert!(edge.running());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn without_a_cloud_mapping_goes_on_and_failures_are_counted() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let session = test_session(port).await;
    let k = keys();
    let id = robot();
    let mut maps = collect(&session, k.costmap(&id)).await;
    let mut statuses = collect(&session, k.status(&id)).await;
    let extra = "[edge.keyframe]\nmin_interval_s = 0.2\n[edge.cloud]\nquery_timeout_s = 0.4\nretry_after_s = 0.1";
    let mut edge = start_edge(dir.path(), "edge", &config_toml(port, "", extra), &[]);
    wait_for_edge(&session, &mut edge).await;

    // Nobody serves the reason key: every query ends at once without a reply.
    send_frames(&session, 0..10, 100.0, Duration::from_millis(100)).await;
    let status = wait_for(&mut statuses, Duration::from_secs(3), decode_status, |s| {
        counter(s, "reason_failures") >= 2
    })
    .await
    .unwrap_or_else(|| panic!("no failures counted:\n{}", edge.log()));
    assert!(counter(&status, "reason_unanswered") >= 2, "{:?}", status.counters);
    assert_eq!(counter(&status, "reason_timeouts"), 0);
    assert_eq!(status.cloud_link, CloudLink::Down);
    assert!(counter(&status, "keyframes_sent") >= counter(&status, "reason_failures"));
    let maps_now: Vec<_> = drain(&mut maps).iter().filter_map(|b| decode_costmap(b)).collect();
    assert!(maps_now.len() >= 5, "{} cost maps", maps_now.len());
    assert_eq!(cell_at(maps_now.last().unwrap(), WALL_X + 0.01, 0.0), 100);

    // A cloud that takes queries but never answers: they time out, mapping goes on.
    let held = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let keep = held.clone();
    let _queryable = session
        .declare_queryable(k.reason(&id))
        .callback(move |query| keep.lock().unwrap().push(query))
        .await
        .unwrap();
    tokio::time::sleep(Duration::from_millis(200)).await;
    let before = counter(&status, "reason_failures");
    send_frames(&session, 10..30, 100.0, Duration::from_millis(100)).await;
    let status = wait_for(&mut statuses, Duration::from_secs(3), decode_status, |s| {
        counter(s, "reason_timeouts") >= 2
    })
    .await
    .unwrap_or_else(|| panic!("no timeouts counted:\n{}", edge.log()));
    assert!(counter(&status, "reason_failures") >= before + 2);
    assert!(!held.lock().unwrap().is_empty());
    let maps_now: Vec<_> = drain(&mut maps).iter().filter_map(|b| decode_costmap(b)).collect();
    assert!(maps_now.len() >= 10, "{} cost maps while the cloud hangs", maps_now.len());
    assert_eq!(cell_at(maps_now.last().unwrap(), WALL_X + 0.01, 0.0), 100);
    assert_eq!(counter(&status, "frames_rejected"), 0);
    assert!(edge.running());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_payloads_are_counted_and_the_process_keeps_running() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let session = test_session(port).await;
    let k = keys();
    let id = robot();
    let mut maps = collect(&session, k.costmap(&id)).await;
    let mut statuses = collect(&session, k.status(&id)).await;
    let extra = "[edge.keyframe]\nmin_interval_s = 5.0\n[limits]\nmax_payload_bytes = 100000\nmax_image_side = 128";
    let mut edge = start_edge(dir.path(), "edge", &config_toml(port, "", extra), &[]);
    wait_for_edge(&session, &mut edge).await;
    let key = k.rgbd(&id);

    send_frames(&session, 0..3, 100.0, Duration::from_millis(100)).await;
    let good = frame_bytes(3, stamp_of(3));
    let mut wrong_shape = scene_frame(ROBOT, 4, stamp_of(4), 64, 48);
    wrong_shape.color.data.truncate(100);
    let mut nan_pose = scene_frame(ROBOT, 5, stamp_of(5), 64, 48);
    nan_pose.header.base_in_world.translation[1] = f64::NAN;
    let big = scene_frame(ROBOT, 6, stamp_of(6), 160, 120).encode().unwrap();
    assert!(big.len() > 100_000);
    let wide = scene_frame(ROBOT, 7, stamp_of(7), 130, 20).encode().unwrap();
    assert!(wide.len() < 100_000);
    let bad: Vec<(&str, Vec<u8>)> = vec![
        ("garbage", b"definitely not a frame".to_vec()),
        ("empty", Vec::new()),
        ("truncated", good[..good.len() / 2].to_vec()),
        ("shape", wrong_shape.encode().unwrap()),
        ("nan", nan_pose.encode().unwrap()),
        ("payload size", big),
        ("image side", wide),
        ("other robot", scene_frame("go2", 8, stamp_of(8), 64, 48).encode().unwrap()),
    ];
    for (_, payload) in &bad {
        session.put(&key, payload.clone()).await.unwrap();
        tokio::time::sleep(Duration::from_millis(150)).await;
    }
    // An old stamp after newer frames is not fed to the core either.
    session.put(&key, frame_bytes(9, stamp_of(1))).await.unwrap();
    tokio::time::sleep(Duration::from_millis(150)).await;
    assert!(edge.running(), "{}", edge.log());

    drain(&mut maps);
    send_frames(&session, 10..14, 100.0, Duration::from_millis(100)).await;
    let map =
        wait_for(&mut maps, Duration::from_secs(3), decode_costmap, |m| m.stamp >= stamp_of(10))
            .await
            .unwrap_or_else(|| panic!("no cost map after the bad payloads:\n{}", edge.log()));
    assert_eq!(cell_at(&map, WALL_X + 0.01, 0.0), 100);

    // A status published after the last frame, so it has seen every payload.
    drain(&mut statuses);
    let status =
        wait_for(&mut statuses, Duration::from_secs(3), decode_status, |s| s.stamp > stamp_of(13))
            .await
            .unwrap_or_else(|| panic!("rejections not counted:\n{}", edge.log()));
    assert_eq!(counter(&status, "frames_rejected"), bad.len() as u64, "{:?}", status.counters);
    assert_eq!(counter(&status, "frames_out_of_order"), 1, "{:?}\n{}", status.counters, edge.log());
    assert_eq!(counter(&status, "frames_dropped"), 0);
    let log = edge.log();
    assert!(log.contains("rgbd payload rejected"), "{log}");
    assert!(log.contains("magic"), "{log}");
    assert!(edge.running(), "{log}");
    // The limits come from the config, not the defaults.
    assert!(Limits::default().max_payload_bytes > 100_000);
}

#[test]
fn bad_config_is_refused_with_the_key_named() {
    let dir = tempfile::tempdir().unwrap();
    for (text, needle) in [
        ("[edge]\nrobot_idd = \"x\"\n", "robot_idd"),
        ("segmenter = \"no-such-backend\"\n", "no-such-backend"),
        ("[limits]\nmax_payload = 5\n", "max_payload"),
        ("[edge.cloud]\nquery_timeout_s = -1\n", "query_timeout_s"),
        ("[edge]\nrobot_id = \"go1\"\n", "`edge.robot_id` was renamed to `robot_id`"),
        ("[http]\nlisten = \"localhost\"\n", "http.listen"),
    ] {
        let path = dir.path().join("bad.toml");
        std::fs::write(&path, text).unwrap();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_lac-edge"))
            .args(["run", "--config"])
            .arg(&path)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{text}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(needle), "{text}: {stderr}");
    }
}

#[test]
fn check_prints_the_layout_with_top_level_robot_id() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("edge.toml");
    std::fs::write(&path, "robot_id = \"r2\"\n[http]\nlisten = \"127.0.0.1:9191\"\n").unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_lac-edge"))
        .args(["run", "--check", "--config"])
        .arg(&path)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let printed: toml::Table = stdout.parse().unwrap();
    assert_eq!(printed["robot_id"].as_str(), Some("r2"), "{stdout}");
    assert_eq!(printed["key_prefix"].as_str(), Some("lac"), "{stdout}");
    assert!(!printed["edge"].as_table().unwrap().contains_key("robot_id"), "{stdout}");
    assert_eq!(printed["http"]["listen"].as_str(), Some("127.0.0.1:9191"), "{stdout}");
    // What it prints is itself a valid configuration.
    std::fs::write(&path, stdout.as_bytes()).unwrap();
    let again = std::process::Command::new(env!("CARGO_BIN_EXE_lac-edge"))
        .args(["run", "--check", "--config"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(again.status.success(), "{}", String::from_utf8_lossy(&again.stderr));
    assert_eq!(String::from_utf8_lossy(&again.stdout), stdout);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_burst_is_processed_newest_first_and_every_frame_is_accounted_for() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let session = test_session(port).await;
    let k = keys();
    let id = robot();
    let mut cmds = collect(&session, k.cmd_vel(&id)).await;
    let mut statuses = collect(&session, k.status(&id)).await;
    let extra = "[edge.keyframe]\nmin_interval_s = 100.0";
    let top = "goal = { x = 1.5, y = 0.0 }";
    let mut edge = start_edge(dir.path(), "edge", &config_toml(port, top, extra), &[]);
    wait_for_edge(&session, &mut edge).await;

    // 640x480 frames back to back, faster than the edge processes them.
    let key = k.rgbd(&id);
    let n = 24u64;
    let frames: Vec<Vec<u8>> = (0..n)
        .map(|seq| scene_frame(ROBOT, seq, stamp_of(seq), 640, 480).encode().unwrap())
        .collect();
    // Blocking congestion control: under load zenoh's default (drop) may shed a frame
    // before it reaches the edge, which is the transport's loss, not the edge's.
    for bytes in frames {
        session.put(&key, bytes).congestion_control(CongestionControl::Block).await.unwrap();
    }
    // Commands in arrival order until the newest frame's.
    let last = stamp_of(n - 1);
    let mut stamps = Vec::new();
    while stamps.last() != Some(&last) {
        let c = wait_for(&mut cmds, Duration::from_secs(10), decode_cmd, |_| true)
            .await
            .unwrap_or_else(|| panic!("the newest frame was not processed:\n{}", edge.log()));
        stamps.push(c.stamp);
    }
    tokio::time::sleep(Duration::from_millis(300)).await;
    drain(&mut statuses);
    let status =
        wait_for(&mut statuses, Duration::from_secs(3), decode_status, |_| true).await.unwrap();
    // Frames are processed in order, never twice, and every frame is either processed
    // (one command each) or counted as dropped.
    assert!(stamps.windows(2).all(|w| w[0] < w[1]), "{stamps:?}");
    assert!(stamps.iter().all(|s| (0..n).any(|seq| stamp_of(seq) == *s)));
    let dropped = counter(&status, "frames_dropped");
    assert_eq!(stamps.len() as u64 + dropped, n, "{stamps:?} and {dropped} dropped");
    assert_eq!(counter(&status, "frames_rejected"), 0);
    println!("burst of {n} 640x480 frames: {} processed, {dropped} dropped", stamps.len());
    assert!(edge.running());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_corrupt_snapshot_is_set_aside_and_the_edge_starts_empty() {
    let dir = tempfile::tempdir().unwrap();
    let snapshot = dir.path().join("map.snap");
    std::fs::write(&snapshot, b"LACMAP01 torn write").unwrap();
    let port = free_port();
    let session = test_session(port).await;
    let k = keys();
    let id = robot();
    let mut maps = collect(&session, k.costmap(&id)).await;
    let mut statuses = collect(&session, k.status(&id)).await;
    let extra = format!("[snapshot]\npath = {:?}", snapshot.display().to_string());
    let mut edge = start_edge(dir.path(), "edge", &config_toml(port, "", &extra), &[]);
    wait_for_edge(&session, &mut edge).await;
    send_frames(&session, 0..3, 100.0, Duration::from_millis(80)).await;
    let map = wait_for(&mut maps, Duration::from_secs(3), decode_costmap, |_| true).await.unwrap();
    assert_eq!(cell_at(&map, WALL_X + 0.01, 0.0), 100);
    let status =
        wait_for(&mut statuses, Duration::from_secs(3), decode_status, |_| true).await.unwrap();
    assert_eq!(counter(&status, "snapshot_rejected"), 1, "{:?}", status.counters);
    assert!(dir.path().join("map.snap.rejected").exists());
    assert_eq!(
        std::fs::read(dir.path().join("map.snap.rejected")).unwrap(),
        b"LACMAP01 torn write"
    );
    assert!(edge.log().contains("map snapshot not restored"), "{}", edge.log());
    // Shutting down writes a good snapshot in its place.
    let exit = edge.signal_and_wait("TERM", Duration::from_secs(10));
    assert!(exit.is_some_and(|s| s.success()), "{}", edge.log());
    let restored = lac_edge::map::MapSnapshot::read(&snapshot).unwrap();
    assert_eq!(restored.geometry.width, map.width as usize);
}
