//! `lac-edge run` with a test peer playing the cloud: keyframe queries carry the robot
//! id, a JPEG and the previous labels; the report's hazard becomes Gaussian cost around
//! the wall; the map survives a SIGTERM and a restart through the snapshot file.

mod edge_run_support;

use std::time::Duration;

use edge_run_support::*;
use lac_shared::{ActiveHazards, CloudLink, CostMapMsg, Limits};
use tokio::sync::mpsc::UnboundedReceiver;

const SIGMA_3: f64 = 0.25;

/// Checks the Gaussian cost in front of the wall on the row of y = 0 against the closed
/// form, for cells 1..=12 in front of it (distance <= 0.6 m < 3 sigma).
fn assert_hazard_cost(map: &CostMapMsg) {
    let (col, row) = wall_cell(map);
    assert_eq!(cell_value(map, col, row), 100, "the wall is still an obstacle");
    for k in 1..=12usize {
        let expected = expected_hazard_value(k as f64 * map.resolution, 3, SIGMA_3);
        let got = cell_value(map, col - k, row);
        assert!(
            (i32::from(got) - i32::from(expected)).abs() <= 1,
            "cell {k} in front: {got} vs {expected}"
        );
    }
    // Beyond 3 sigma (16 cells = 0.8 m) the floor is free again.
    assert_eq!(cell_value(map, col - 16, row), 0);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cloud_reports_become_hazard_cost() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let session = test_session(port).await;
    let k = keys();
    let id = robot();
    let mut maps = collect(&session, k.costmap(&id)).await;
    let mut statuses = collect(&session, k.status(&id)).await;
    let mut hazards = collect(&session, k.hazards(&id)).await;
    let cloud = TestCloud::start(&session).await;
    let extra = "[edge.keyframe]\nmin_interval_s = 0.3";
    let mut edge = start_edge(dir.path(), "edge", &config_toml(port, "", extra), &[]);
    wait_for_edge(&session, &mut edge).await;

    // Before any report the floor in front of the wall is free.
    send_frames(&session, 0..1, 100.0, Duration::from_millis(50)).await;
    let first = wait_for(&mut maps, Duration::from_secs(3), decode_costmap, |_| true)
        .await
        .unwrap_or_else(|| panic!("no cost map:\n{}", edge.log()));
    let (col, row) = wall_cell(&first);
    assert_eq!(cell_value(&first, col - 1, row), 0);

    send_frames(&session, 1..25, 100.0, Duration::from_millis(80)).await;
    let map = wait_for(&mut maps, Duration::from_secs(3), decode_costmap, |m| {
        cell_value(m, col - 12, row) > 0
    })
    .await
    .unwrap_or_else(|| panic!("no hazard cost:\n{}", edge.log()));
    assert_hazard_cost(&map);

    let received = cloud.received.lock().unwrap().clone();
    assert!(received.len() >= 2, "{} keyframes", received.len());
    let frame = scene_frame(ROBOT, 0, 100.0, 64, 48);
    for (i, keyframe) in received.iter().enumerate() {
        assert_eq!(keyframe.robot_id, ROBOT);
        assert!((keyframe.stamp - (100.0 + 0.1 * keyframe.seq as f64)).abs() < 1e-9);
        let jpeg = image::load_from_memory_with_format(&keyframe.jpeg, image::ImageFormat::Jpeg)
            .expect("keyframe is not a JPEG");
        assert_eq!((jpeg.width(), jpeg.height()), (64, 48));
        assert_eq!(keyframe.annotations, frame.annotations);
        let expected: Vec<String> = if i == 0 { vec![] } else { vec![WALL_LABEL.to_string()] };
        assert_eq!(keyframe.previous_labels, expected, "keyframe {i}");
    }
    // Keyframes follow the configured minimum interval (0.3 s = 3 frames).
    for pair in received.windows(2) {
        assert!(pair[1].seq >= pair[0].seq + 3, "{} then {}", pair[0].seq, pair[1].seq);
    }
    // The JPEG shows the scene: the wall is brown, the floor grey.
    let jpeg = image::load_from_memory(&received[0].jpeg).unwrap().to_rgb8();
    let wall = jpeg.get_pixel(32, 20);
    let floor = jpeg.get_pixel(32, 44);
    assert!(wall[0] > wall[2] + 50, "wall {wall:?}");
    assert!((i32::from(floor[0]) - i32::from(floor[2])).abs() < 30, "floor {floor:?}");

    let status = wait_for(&mut statuses, Duration::from_secs(3), decode_status, |s| {
        s.report_keyframe_seq.is_some()
    })
    .await
    .unwrap();
    assert_eq!(status.cloud_link, CloudLink::Up);
    let age = status.report_age_s.unwrap();
    assert!((0.0..5.0).contains(&age), "report age {age}");
    assert!(!status.report_stale);
    assert!(counter(&status, "reports_applied") >= 1);
    assert_eq!(counter(&status, "reason_failures"), 0);
    let seq = status.report_keyframe_seq.unwrap();
    assert!(received.iter().any(|k| k.seq == seq));

    let active = wait_for(
        &mut hazards,
        Duration::from_secs(3),
        |b| ActiveHazards::from_json(b, &Limits::default()).ok(),
        |h| h.report.is_some(),
    )
    .await
    .unwrap();
    assert_eq!(active.labels(), [WALL_LABEL]);
    assert_eq!(active.report.unwrap().hazards[0].anxiety, 3);

    // The cloud goes away: its liveliness token disappears and the link goes down;
    // the hazard memory stays in the map.
    cloud.stop().await;
    let status = wait_for(&mut statuses, Duration::from_secs(3), decode_status, |s| {
        s.cloud_link == CloudLink::Down
    })
    .await
    .unwrap_or_else(|| panic!("cloud loss not seen:\n{}", edge.log()));
    assert!(counter(&status, "cloud_link_lost") >= 1);
    drain(&mut maps);
    send_frames(&session, 25..28, 100.0, Duration::from_millis(80)).await;
    let map = wait_for(&mut maps, Duration::from_secs(3), decode_costmap, |m| m.stamp >= 102.5)
        .await
        .unwrap();
    assert_hazard_cost(&map);
    assert!(edge.running());
}

/// Waits for a status from the (re)started edge: its token can be seen before its
/// publishers know this test's subscriptions, and a single frame's map would be lost.
async fn wait_for_publications(statuses: &mut UnboundedReceiver<Vec<u8>>, edge: &Spawned) {
    drain(statuses);
    wait_for(statuses, Duration::from_secs(5), decode_status, |_| true)
        .await
        .unwrap_or_else(|| panic!("no status from the edge:\n{}", edge.log()));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_map_survives_sigterm_and_restart() {
    let dir = tempfile::tempdir().unwrap();
    let snapshot = dir.path().join("state/map.snap");
    let port = free_port();
    let session = test_session(port).await;
    let k = keys();
    let id = robot();
    let mut maps = collect(&session, k.costmap(&id)).await;
    let mut statuses = collect(&session, k.status(&id)).await;
    let cloud = TestCloud::start(&session).await;
    let extra = format!(
        "[edge.keyframe]\nmin_interval_s = 0.3\n[snapshot]\npath = {:?}\ninterval_s = 600",
        snapshot.display().to_string()
    );
    let config = config_toml(port, "", &extra);
    let mut edge = start_edge(dir.path(), "first", &config, &[]);
    wait_for_edge(&session, &mut edge).await;
    send_frames(&session, 0..20, 100.0, Duration::from_millis(80)).await;
    tokio::time::sleep(Duration::from_millis(400)).await;
    let before = drain(&mut maps).iter().filter_map(|b| decode_costmap(b)).next_back().unwrap();
    assert_eq!(before.stamp, 100.0 + 0.1 * 19.0, "the last frame's map");
    assert_hazard_cost(&before);
    assert!(!snapshot.exists(), "no periodic snapshot is due yet");

    let exit = edge.signal_and_wait("TERM", Duration::from_secs(10));
    let log = edge.log();
    assert!(exit.is_some_and(|s| s.success()), "{exit:?}\n{log}");
    assert!(log.contains("final snapshot written"), "{log}");
    assert!(snapshot.exists());
    cloud.stop().await;

    // Restarted without any cloud: the first cost map already has the hazard cost.
    let mut edge = start_edge(dir.path(), "second", &config, &[]);
    wait_for_edge(&session, &mut edge).await;
    wait_for_publications(&mut statuses, &edge).await;
    send_frames(&session, 20..21, 100.0, Duration::from_millis(10)).await;
    let after = wait_for(&mut maps, Duration::from_secs(5), decode_costmap, |_| true)
        .await
        .unwrap_or_else(|| panic!("no cost map after restart:\n{}", edge.log()));
    assert_eq!(after.stamp, 102.0);
    assert_eq!((after.origin_x, after.origin_y), (before.origin_x, before.origin_y));
    assert_eq!(after.data, before.data, "the restored map differs");
    assert!(edge.log().contains("map restored"), "{}", edge.log());
    let exit = edge.signal_and_wait("INT", Duration::from_secs(10));
    assert!(exit.is_some_and(|s| s.success()), "{exit:?}\n{}", edge.log());

    // The same frame on an empty snapshot path shows no hazard: the cost came from the file.
    let fresh = dir.path().join("fresh.snap");
    let args = ["--snapshot", fresh.to_str().unwrap()];
    let mut edge = start_edge(dir.path(), "third", &config, &args);
    wait_for_edge(&session, &mut edge).await;
    wait_for_publications(&mut statuses, &edge).await;
    send_frames(&session, 21..22, 100.0, Duration::from_millis(10)).await;
    let empty =
        wait_for(&mut maps, Duration::from_secs(5), decode_costmap, |_| true).await.unwrap();
    let (col, row) = wall_cell(&empty);
    assert_eq!(cell_value(&empty, col, row), 100);
    assert_eq!(cell_value(&empty, col - 1, row), 0);
}
