//! Bounded per-robot state: 20,000 invented robot ids flood the cloud's keyframe query
//! path (the intake and scheduler the zenoh shell drives, with the scene oracle and a
//! virtual clock) while a real robot keeps querying; and over zenoh, a robot past the cap
//! gets an error reply naming the cause.

mod common;

use common::{cloud_config, edge_session, jpeg, keyframe, query_reason, wait_for_cloud};
use lac_cloud::config::BackendKind;
use lac_cloud::intake::ReasonIntake;
use lac_cloud::metrics::Metrics;
use lac_cloud::reason::{OracleSettings, SceneOracle};
use lac_cloud::schedule::Scheduler;
use lac_cloud::service::RunningCloud;
use lac_cloud::state::{FleetLimits, FleetState};
use lac_shared::{KeySpace, Limits, RobotId};
use lac_tests::free_port;
use std::sync::Arc;
use std::time::Duration;

const CAP: usize = 64;
const INVENTED: u64 = 20_000;

fn metric(text: &str, name: &str) -> u64 {
    text.lines().find_map(|l| l.strip_prefix(name)?.trim().parse::<f64>().ok()).unwrap_or(0.0)
        as u64
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_flood_of_invented_robots_stays_capped_while_a_real_robot_is_served() {
    let metrics = Arc::new(Metrics::new());
    let limits = FleetLimits { link_timeout_ms: 1_000, idle_evict_ms: 2_000, max_robots: CAP };
    let fleet = Arc::new(FleetState::new(limits, metrics.clone()));
    let oracle =
        SceneOracle::from_settings(OracleSettings::default(), std::path::Path::new(".")).unwrap();
    let scheduler = Scheduler::new(Arc::new(oracle), metrics.clone());
    let keys = KeySpace::default();
    let intake = ReasonIntake::new(keys.clone(), Limits::default(), fleet.clone(), metrics.clone());
    let image = jpeg(16, 12, [90, 90, 90]);
    let query = |robot: &str, seq: u64| {
        let key = keys.reason(&RobotId::new(robot).unwrap());
        (key, keyframe(robot, seq, image.clone(), &[]).encode().unwrap())
    };

    let (mut admitted, mut refused, mut real_reports, mut max_tracked) = (0u64, 0u64, 0u64, 0);
    let mut pending = Vec::new();
    for i in 0..INVENTED {
        // 5 ms of virtual time per invented robot: 100 s in all, ~400 robots per idle window.
        let now_ms = i * 5;
        if i % 100 == 0 {
            let seq = i / 100 + 1;
            let (key, bytes) = query("go1", seq);
            let keyframe = intake.accept(&key, Some(&bytes), now_ms).expect("go1 is never refused");
            let report = scheduler.submit(keyframe).await.expect("go1 gets a report");
            assert_eq!((report.robot_id.as_str(), report.keyframe_seq), ("go1", seq));
            real_reports += 1;
        }
        let robot = format!("invented-{i}");
        let (key, bytes) = query(&robot, 1);
        match intake.accept(&key, Some(&bytes), now_ms) {
            Ok(keyframe) => {
                admitted += 1;
                let scheduler = scheduler.clone();
                pending.push(tokio::spawn(async move { scheduler.submit(keyframe).await }));
            }
            Err(r) => {
                assert_eq!(r.rejection.kind(), "too_many_robots");
                assert!(r.rejection.to_string().contains("service.max_robots"));
                refused += 1;
            }
        }
        let tracked = fleet.len();
        max_tracked = max_tracked.max(tracked);
        assert!(tracked <= CAP, "{tracked} robots tracked after invented robot {i}");
        assert!(scheduler.tracked_robots() <= CAP + 1);
        if pending.len() >= 200 {
            for task in pending.drain(..) {
                assert!(task.await.unwrap().is_ok());
            }
        }
    }
    for task in pending.drain(..) {
        assert!(task.await.unwrap().is_ok());
    }
    assert!(scheduler.drain(Duration::from_secs(5)).await);
    assert_eq!(scheduler.tracked_robots(), 0);
    assert!(fleet.robot_ids().contains(&"go1".to_string()), "the real robot is still tracked");

    let text = metrics.encode();
    let evicted = metric(&text, "lac_cloud_robots_evicted_total");
    let refused_metric = metric(&text, "lac_cloud_robots_refused_total");
    eprintln!(
        "flood: {INVENTED} invented ids, cap {CAP}: admitted {admitted}, refused {refused}, \
         evicted {evicted}, max tracked {max_tracked}, go1 reports {real_reports}"
    );
    assert_eq!(max_tracked, CAP);
    assert_eq!(admitted + refused, INVENTED);
    assert!(refused > 0 && admitted > CAP as u64);
    assert_eq!(refused_metric, refused);
    // Everything admitted beyond what is tracked now was evicted.
    assert_eq!(evicted, admitted + 1 - fleet.len() as u64);
    assert_eq!(real_reports, INVENTED / 100);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn over_zenoh_a_robot_past_the_cap_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let mut config = cloud_config(port, dir.path());
    config.reasoning.backend = BackendKind::SceneOracle;
    config.service.max_robots = 2;
    let cloud = RunningCloud::start(config).await.unwrap();
    let edge = edge_session(port).await;
    wait_for_cloud(&edge).await;
    let ask = |robot: &'static str, seq| {
        let edge = edge.clone();
        async move {
            query_reason(
                &edge,
                &keyframe(robot, seq, jpeg(16, 12, [0, 0, 0]), &[]),
                Duration::from_secs(10),
            )
            .await
        }
    };
    assert!(ask("go1", 1).await.unwrap().is_some());
    assert!(ask("spot", 1).await.unwrap().is_some());
    let err = ask("intruder", 1).await.unwrap_err();
    assert!(err.contains("too_many_robots") && err.contains("service.max_robots"), "{err}");
    for seq in 2..5 {
        assert_eq!(ask("go1", seq).await.unwrap().unwrap().keyframe_seq, seq);
    }
    assert_eq!(cloud.fleet.len(), 2);
    let text = cloud.metrics.encode();
    assert!(
        text.contains(r#"lac_cloud_rejected_queries_total{reason="too_many_robots"} 1"#),
        "{text}"
    );
    assert!(text.contains("lac_cloud_robots_refused_total 1"), "{text}");
    cloud.shutdown().await;
}
