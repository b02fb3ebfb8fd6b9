//! The node's non-frame inputs in-process: goals, cloud liveliness token sets with
//! several clouds, status and hazards publication on the status timer, snapshot offers,
//! results and shutdown, and status reproducible from the same inputs.

mod node_support;

use lac_edge::map::MapSnapshot;
use lac_edge::node::{Action, Input, Periods, SnapshotWrite, Topic};
use lac_shared::{ActiveHazards, CloudLink, EdgeStatus, Goal, Limits};
use node_support::*;

fn token(h: &mut Harness, key: &str, alive: bool) {
    assert!(h.node.handle(Input::CloudToken { key: key.into(), alive }).is_empty());
}

#[test]
fn valid_goals_are_set_and_invalid_ones_counted() {
    let mut h = Harness::default();
    let goal = Goal { x: 2.0, y: 0.5, yaw: None }.to_json().unwrap();
    assert!(h.node.handle(Input::Goal(&goal)).is_empty());
    assert_eq!(h.counter("goals_rejected"), 0);
    for bad in [&b"{\"x\": 1"[..], b"{\"x\": \"far\", \"y\": 0}", b"{\"x\": NaN, \"y\": 0}"] {
        h.node.handle(Input::Goal(bad));
    }
    assert_eq!(h.counter("goals_rejected"), 3);
    // The valid goal is the one being planned to.
    let actions = h.frame(1, 0.0);
    assert!(published(&actions, Topic::CmdVel).is_some());
    assert!(h.counter("replans") >= 1, "a goal makes the core plan");
}

#[test]
fn the_cloud_link_is_up_while_any_cloud_token_is_alive() {
    let mut h = Harness::default();
    assert_eq!(h.node.status().cloud_link, CloudLink::Unknown);
    token(&mut h, "lac/health/cloud/a", true);
    assert_eq!(h.node.status().cloud_link, CloudLink::Up);
    token(&mut h, "lac/health/cloud/b", true);
    token(&mut h, "lac/health/cloud/a", false);
    assert_eq!(h.node.status().cloud_link, CloudLink::Up, "b is still there");
    // A repeated token (history replay) changes nothing.
    token(&mut h, "lac/health/cloud/b", true);
    token(&mut h, "lac/health/cloud/b", false);
    assert_eq!(h.node.status().cloud_link, CloudLink::Down);
    assert_eq!(h.counter("cloud_link_lost"), 1);
    // A token that was never seen going away keeps the link down, counted once.
    token(&mut h, "lac/health/cloud/c", false);
    assert_eq!(h.counter("cloud_link_lost"), 1);
}

#[test]
fn status_and_hazards_are_published_and_shared_on_the_status_timer() {
    let mut h = Harness::default();
    h.frame(1, 3.0);
    assert!(h.node.handle(Input::Tick).is_empty(), "not due yet");
    h.clock.advance(ms(1000));
    let actions = h.node.handle(Input::Tick);
    assert_eq!(topics(&actions), vec![Topic::Status, Topic::Hazards]);
    let status =
        EdgeStatus::from_json(published(&actions, Topic::Status).unwrap(), &Limits::default())
            .unwrap();
    assert!((status.stamp - 4.0).abs() < 1e-9, "robot time: last stamp + 1 s");
    assert_eq!(status.counters.get("frames_processed"), Some(&1));
    let hazards =
        ActiveHazards::from_json(published(&actions, Topic::Hazards).unwrap(), &Limits::default())
            .unwrap();
    assert_eq!(hazards.robot_id, "go1");
    let share = shared_status(&actions).expect("shared with local readers");
    assert_eq!(share.status_json, published(&actions, Topic::Status).unwrap());
    assert_eq!(share.status, status);
    assert_eq!(h.node.next_deadline(), h.now() + ms(1000));
}

#[test]
fn publish_failures_are_counted() {
    let mut h = Harness::default();
    for _ in 0..3 {
        h.node.handle(Input::PublishFailed { topic: Topic::CmdVel, error: "closed".into() });
    }
    assert_eq!(h.counter("publish_failures"), 3);
}

fn offered(actions: &[Action]) -> Option<&MapSnapshot> {
    actions.iter().find_map(|a| match a {
        Action::OfferSnapshot(s) => Some(s.as_ref()),
        _ => None,
    })
}

#[test]
fn snapshots_are_offered_on_their_timer_and_their_results_counted() {
    let mut h = Harness::default();
    h.clock.advance(ms(5000));
    assert!(offered(&h.node.handle(Input::Tick)).is_none(), "no map before the first frame");
    h.frame(1, 0.0);
    h.clock.advance(ms(5000));
    let actions = h.node.handle(Input::Tick);
    let snapshot = offered(&actions).expect("a snapshot offer");
    assert_eq!(Some(snapshot.clone()), h.node.core().snapshot());
    h.node.handle(Input::SnapshotOffered { accepted: false });
    h.node.handle(Input::SnapshotOffered { accepted: true });
    assert_eq!(h.counter("snapshots_skipped"), 1);
    h.node.handle(Input::SnapshotWritten(SnapshotWrite { duration: ms(12), error: None }));
    h.node.handle(Input::SnapshotWritten(SnapshotWrite {
        duration: ms(3),
        error: Some("disk full".into()),
    }));
    assert_eq!(h.counter("snapshots_written"), 1);
    assert_eq!(h.counter("snapshot_failures"), 1);
    assert_eq!(h.node.status().stage_ms.get("snapshot"), Some(&3.0));
}

#[test]
fn shutdown_asks_for_the_final_snapshot_then_finish_publishes_the_last_status() {
    let mut h = Harness::default();
    h.frame(1, 0.0);
    let actions = h.node.handle(Input::Shutdown);
    match actions.as_slice() {
        [Action::FinishSnapshots { last: Some(last) }] => {
            assert_eq!(Some(last.as_ref().clone()), h.node.core().snapshot());
        }
        other => panic!("{other:?}"),
    }
    h.node.handle(Input::SnapshotWritten(SnapshotWrite { duration: ms(5), error: None }));
    let actions = h.node.handle(Input::Finish);
    assert_eq!(topics(&actions), vec![Topic::Status, Topic::Hazards]);
    let status = shared_status(&actions).unwrap().status.clone();
    assert_eq!(status.counters.get("snapshots_written"), Some(&1), "the final write is in it");

    // Without a snapshot writer, shutdown asks for nothing.
    let periods = Periods { snapshot: None, ..periods() };
    let mut h = Harness::new(small_config(), periods);
    h.frame(1, 0.0);
    assert!(h.node.handle(Input::Shutdown).is_empty());
    h.clock.advance(ms(60_000));
    assert!(offered(&h.node.handle(Input::Tick)).is_none());
}

#[test]
fn the_same_inputs_give_the_same_status() {
    let run = || {
        let mut h = Harness::default();
        let goal = Goal { x: 2.0, y: 0.0, yaw: None }.to_json().unwrap();
        h.node.handle(Input::Goal(&goal));
        token(&mut h, "lac/health/cloud/a", true);
        for i in 0..5u64 {
            h.clock.advance(ms(100));
            h.frame(i + 1, i as f64 * 0.1);
        }
        h.clock.advance(ms(1000));
        let actions = h.node.handle(Input::Tick);
        published(&actions, Topic::Status).unwrap().to_vec()
    };
    assert_eq!(run(), run());
}
