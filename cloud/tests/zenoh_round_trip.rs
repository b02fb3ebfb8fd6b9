//! Over zenoh: a test edge queries a running cloud (scene-oracle backend) and gets the
//! report; bad payloads get a named error; a query in flight during shutdown is still
//! answered; with the cloud stopped a query ends at once with no reply ("unavailable").

mod common;

use common::{cloud_config, edge_session, jpeg, keyframe, query_raw, query_reason, wait_for_cloud};
use lac_cloud::config::BackendKind;
use lac_cloud::service::RunningCloud;
use lac_shared::{Annotation, KeySpace, RobotId};
use lac_tests::free_port;
use std::time::{Duration, Instant};

fn annotated(robot: &str, seq: u64) -> lac_shared::KeyframeRequest {
    let mut kf = keyframe(robot, seq, jpeg(32, 24, [120, 120, 120]), &[]);
    let object = |label: &str, attrs: &[(&str, &str)]| Annotation {
        instance_id: 1,
        label: label.into(),
        attributes: attrs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect(),
    };
    kf.annotations = vec![
        object("door", &[("state", "closed")]),
        object("desk", &[]),
        object("chair", &[("occupied", "true")]),
    ];
    kf
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn edge_query_round_trip_and_unavailable_cloud() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let mut config = cloud_config(port, dir.path());
    config.reasoning.backend = BackendKind::SceneOracle;
    config.reasoning.scene_oracle.sleep = true;
    config.reasoning.scene_oracle.reasoner_latency_s = 0.3;
    config.reasoning.scene_oracle.evaluator_latency_s = 0.1;
    let cloud = RunningCloud::start(config).await.unwrap();
    let edge = edge_session(port).await;
    wait_for_cloud(&edge).await;

    let report =
        query_reason(&edge, &annotated("go1", 7), Duration::from_secs(10)).await.unwrap().unwrap();
    let got: Vec<(&str, u8)> =
        report.hazards.iter().map(|h| (h.label.as_str(), h.anxiety)).collect();
    assert_eq!(got, [("door", 2), ("chair", 3)]);
    assert_eq!((report.robot_id.as_str(), report.keyframe_seq), ("go1", 7));
    assert_eq!(report.source, "scene-oracle");
    assert_eq!(report.latency_ms["reasoner"], 300.0);

    // Garbage, and a keyframe sent on another robot's key, are refused by name.
    let keys = KeySpace::default();
    let key = keys.reason(&RobotId::new("go1").unwrap());
    let err =
        query_raw(&edge, &key, b"garbage".to_vec(), Duration::from_secs(5)).await.unwrap_err();
    assert!(err.contains("invalid_keyframe"), "{err}");
    let other = keys.reason(&RobotId::new("other").unwrap());
    let err =
        query_raw(&edge, &other, annotated("go1", 8).encode().unwrap(), Duration::from_secs(5))
            .await
            .unwrap_err();
    assert!(err.contains("robot_mismatch"), "{err}");

    // A query in flight when shutdown starts is still answered.
    let in_flight = {
        let edge = edge.clone();
        tokio::spawn(async move {
            query_reason(&edge, &annotated("go2", 1), Duration::from_secs(10)).await
        })
    };
    tokio::time::sleep(Duration::from_millis(150)).await;
    let store = cloud.store.clone();
    cloud.shutdown().await;
    let answered = in_flight.await.unwrap().unwrap().unwrap();
    assert_eq!(answered.robot_id, "go2");
    // Both reports reached the durable log before the cloud stopped.
    assert_eq!(store.latest_report("go1").unwrap().keyframe_seq, 7);
    assert_eq!(store.latest_report("go2").unwrap().keyframe_seq, 1);
    drop(store);

    // Cloud gone: the query ends at once with no reply, long before its timeout.
    let started = Instant::now();
    let none = query_reason(&edge, &annotated("go1", 9), Duration::from_secs(10)).await.unwrap();
    assert!(none.is_none());
    assert!(started.elapsed() < Duration::from_secs(3), "took {:?}", started.elapsed());
    let replies = edge.liveliness().get(keys.health_cloud_wildcard()).await.unwrap();
    assert!(replies.recv_async().await.is_err(), "the cloud's liveliness token outlived it");

    // A restarted cloud finds the log again.
    let mut config = cloud_config(port, dir.path());
    config.reasoning.backend = BackendKind::SceneOracle;
    let cloud = RunningCloud::start(config).await.unwrap();
    assert_eq!(cloud.store.latest_report("go1").unwrap().keyframe_seq, 7);
    cloud.shutdown().await;
    edge.close().await.unwrap();
}
