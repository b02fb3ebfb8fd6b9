//! `lac-edge run` with its HTTP endpoint on loopback: `/healthz`, `/status` with the
//! map summary, `/hazards` and `/metrics` while frames and a cloud report come in; bad
//! and oversized rgbd payloads counted; after a SIGTERM and a restart on the same
//! snapshot the restored hazard memory has the same cells and digest as before.

mod edge_run_support;

use std::time::Duration;

use edge_run_support::*;
use lac_shared::{ActiveHazards, EdgeStatus, Limits};
use lac_tests::{HttpResponse, http_get, wait_until_async};

fn stamp_of(seq: u64) -> f64 {
    100.0 + 0.1 * seq as f64
}

/// `GET path` on `127.0.0.1:port` (the blocking client, off the runtime's workers).
async fn get(port: u16, path: &'static str) -> std::io::Result<HttpResponse> {
    tokio::task::spawn_blocking(move || http_get(port, path)).await.expect("the GET ran")
}

/// The first `/status` within `timeout` that decodes and satisfies `pred`.
async fn poll_status(
    port: u16,
    what: &str,
    timeout: Duration,
    pred: impl Fn(&EdgeStatus) -> bool,
) -> EdgeStatus {
    let pred = &pred;
    wait_until_async(what, timeout, Duration::from_millis(100), move || async move {
        let response = get(port, "/status").await.ok().filter(|r| r.code == 200)?;
        let status = EdgeStatus::from_json(response.body.as_bytes(), &Limits::default())
            .unwrap_or_else(|e| panic!("/status does not decode: {e}\n{}", response.body));
        pred(&status).then_some(status)
    })
    .await
}

fn http_config(zenoh_port: u16, http_port: u16, extra: &str) -> String {
    let extra = format!(
        "{extra}\n[http]\nenabled = true\nlisten = \"127.0.0.1:{http_port}\"\nunhealthy_after_s = 30.0"
    );
    config_toml(zenoh_port, "", &extra)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn status_over_http_and_the_hazard_memory_survives_a_restart() {
    let dir = tempfile::tempdir().unwrap();
    let snapshot = dir.path().join("map.snap");
    let port = free_port();
    let http_port = free_port();
    let session = test_session(port).await;
    let cloud = TestCloud::start(&session).await;
    // One keyframe only: the report arrives once, so the map settles once frames stop.
    let extra = format!(
        "[edge.keyframe]\nmin_interval_s = 1000.0\n[snapshot]\npath = {:?}",
        snapshot.display().to_string()
    );
    let config = http_config(port, http_port, &extra);
    let mut edge = start_edge(dir.path(), "edge", &config, &[]);
    wait_for_edge(&session, &mut edge).await;

    let healthz = get(http_port, "/healthz").await.expect("no HTTP answer");
    assert_eq!((healthz.code, healthz.body.as_str()), (200, "ok\n"), "{}", edge.log());

    let n = 25u64;
    send_frames(&session, 0..n, 100.0, Duration::from_millis(80)).await;
    // Every frame accounted for, the report applied, the wall remembered as a hazard.
    let before = poll_status(http_port, "hazard cells in /status", Duration::from_secs(20), |s| {
        counter(s, "frames_processed") + counter(s, "frames_dropped") == n
            && counter(s, "reports_applied") == 1
            && s.map.as_ref().is_some_and(|m| m.hazard_cells > 0)
    })
    .await;
    let map = before.map.clone().unwrap();
    assert_eq!(before.robot_id, ROBOT);
    assert_eq!((map.width, map.height, map.resolution), (400, 400, 0.05));
    // The report scored the wall's label 3; every accepted cell carries it.
    assert_eq!(map.hazard_cells_by_level[3], map.hazard_cells, "{map:?}");
    assert!(map.obstacle_cells > 0, "{map:?}");

    // Nothing arrives any more: the summary stays put.
    tokio::time::sleep(Duration::from_millis(600)).await;
    let settled = poll_status(http_port, "a later /status", Duration::from_secs(5), |s| {
        s.stamp > before.stamp
    })
    .await;
    assert_eq!(settled.map, before.map);

    let response = get(http_port, "/hazards").await.unwrap();
    assert_eq!(response.code, 200);
    let hazards = ActiveHazards::from_json(response.body.as_bytes(), &Limits::default()).unwrap();
    let report = hazards.report.expect("no report in /hazards");
    assert_eq!(report.labels(), vec![WALL_LABEL.to_string()]);

    let HttpResponse { code, body: metrics } = get(http_port, "/metrics").await.unwrap();
    assert_eq!(code, 200);
    let processed = counter(&settled, "frames_processed");
    for line in [
        "lac_edge_core_alive 1".to_string(),
        format!("lac_edge_frames_total {processed}"),
        format!("lac_edge_events_total{{counter=\"frames_processed\"}} {processed}"),
        "lac_edge_events_total{counter=\"reports_applied\"} 1".to_string(),
        "lac_edge_cloud_link_up 1".to_string(),
        format!("lac_edge_map_hazard_cells {}", map.hazard_cells),
        "# TYPE lac_edge_frames_total counter".to_string(),
    ] {
        assert!(metrics.lines().any(|l| l == line), "no {line:?} in\n{metrics}");
    }
    for name in ["lac_edge_costmap_rate_hz ", "lac_edge_report_age_seconds "] {
        assert!(metrics.lines().any(|l| l.starts_with(name)), "no {name} in\n{metrics}");
    }
    assert_eq!(get(http_port, "/no-such-page").await.unwrap().code, 404);

    cloud.stop().await;
    let exit = edge.signal_and_wait("TERM", Duration::from_secs(20));
    assert!(exit.is_some_and(|s| s.success()), "{}", edge.log());
    // The file holds as many accepted hazard cells as the status reported.
    let saved = lac_edge::map::MapSnapshot::read(&snapshot).unwrap();
    let saved_cells = saved.hazard_accepted.iter().filter(|&&a| a).count() as u64;
    assert_eq!(saved_cells, map.hazard_cells);

    // Restart on the same snapshot; no frame is sent.
    let config = http_config(port, http_port, &extra);
    let mut edge = start_edge(dir.path(), "edge2", &config, &[]);
    wait_for_edge(&session, &mut edge).await;
    let after = poll_status(
        http_port,
        "a map in /status after the restart",
        Duration::from_secs(10),
        |s| s.map.is_some(),
    )
    .await;
    assert_eq!(counter(&after, "frames_processed"), 0);
    let restored = after.map.unwrap();
    assert_eq!(restored.hazard_cells, map.hazard_cells);
    assert_eq!(restored.hazard_cells_by_level, map.hazard_cells_by_level);
    assert_eq!(restored.hazard_digest, map.hazard_digest);
    assert_eq!(restored.obstacle_cells, map.obstacle_cells);
    assert_eq!((restored.origin_x, restored.origin_y), (map.origin_x, map.origin_y));
    assert!(edge.log().contains("map restored"), "{}", edge.log());
    assert_eq!(get(http_port, "/healthz").await.unwrap().code, 200);
    let exit = edge.signal_and_wait("TERM", Duration::from_secs(20));
    assert!(exit.is_some_and(|s| s.success()), "{}", edge.log());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn corrupted_and_oversized_frames_are_counted_in_http_status() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let http_port = free_port();
    let session = test_session(port).await;
    let extra = "[edge.keyframe]\nmin_interval_s = 1000.0\n[limits]\nmax_payload_bytes = 100000";
    let mut edge = start_edge(dir.path(), "edge", &http_config(port, http_port, extra), &[]);
    wait_for_edge(&session, &mut edge).await;
    let key = keys().rgbd(&robot());

    send_frames(&session, 0..2, 100.0, Duration::from_millis(150)).await;
    let good = frame_bytes(2, stamp_of(2));
    assert!(good.len() < 100_000);
    // The envelope intact, the body's first bytes overwritten (an overlong varint).
    let mut overwritten = good.clone();
    overwritten[8..40].fill(0xFF);
    let mut trailing = good.clone();
    trailing.extend_from_slice(b"extra");
    let corrupted: Vec<Vec<u8>> = vec![
        b"not a frame at all".to_vec(),
        good[..good.len() / 3].to_vec(),
        overwritten,
        trailing,
    ];
    let oversized: Vec<Vec<u8>> =
        vec![vec![0u8; 100_001], scene_frame(ROBOT, 3, stamp_of(3), 160, 120).encode().unwrap()];
    assert!(oversized.iter().all(|p| p.len() > 100_000));
    for payload in corrupted.iter().chain(&oversized) {
        session.put(&key, payload.clone()).await.unwrap();
        tokio::time::sleep(Duration::from_millis(150)).await;
    }
    send_frames(&session, 4..6, 100.0, Duration::from_millis(150)).await;

    let rejected = (corrupted.len() + oversized.len()) as u64;
    let status = poll_status(http_port, "rejections in /status", Duration::from_secs(20), |s| {
        counter(s, "frames_processed") == 4 && counter(s, "frames_rejected") >= rejected
    })
    .await;
    assert_eq!(counter(&status, "frames_rejected"), rejected, "{:?}", status.counters);
    assert_eq!(counter(&status, "payloads_oversized"), oversized.len() as u64);
    assert_eq!(counter(&status, "frames_dropped"), 0);
    let HttpResponse { code, body: metrics } = get(http_port, "/metrics").await.unwrap();
    assert_eq!(code, 200);
    let line =
        format!("lac_edge_events_total{{counter=\"payloads_oversized\"}} {}", oversized.len());
    assert!(metrics.lines().any(|l| l == line), "no {line:?} in\n{metrics}");
    assert_eq!(get(http_port, "/healthz").await.unwrap().code, 200);
    assert!(edge.running(), "{}", edge.log());
    let log = edge.log();
    assert!(log.contains("larger than the payload limit"), "{log}");
    assert!(log.contains("rgbd payload rejected"), "{log}");
}
