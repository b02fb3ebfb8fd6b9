//! The node's frame path in-process: what it checks before the core sees a frame
//! (payload size, decoding, robot id, stamp order), dropped frames, the order of its
//! outputs, robot time, and reproducible stage timings on a manual clock.

mod node_support;

use lac_edge::core::Counter;
use lac_edge::node::{Input, PayloadGate, Topic};
use lac_shared::{Limits, VelocityCommand};
use node_support::*;

#[test]
fn a_good_frame_publishes_the_command_first_then_the_cost_map_and_a_keyframe_query() {
    let mut h = Harness::default();
    let actions = h.frame(1, 0.0);
    assert_eq!(topics(&actions), vec![Topic::CmdVel, Topic::Costmap]);
    assert_eq!(keyframe_query(&actions), Some(1));
    assert!(
        VelocityCommand::decode(published(&actions, Topic::CmdVel).unwrap(), &Limits::default())
            .is_ok()
    );
    assert_eq!(h.counter("frames_processed"), 1);
    assert_eq!(h.counter("keyframes_sent"), 1);
}

#[test]
fn a_frame_of_another_robot_is_rejected_before_the_core() {
    let mut h = Harness::default();
    let bytes = frame_bytes("other", 1, 0.0);
    let actions =
        h.node.handle(Input::Frame { payload: &bytes, arrived_at: h.now(), dropped_before: 0 });
    assert!(actions.is_empty());
    assert_eq!(h.counter("frames_rejected"), 1);
    assert_eq!(h.counter("frames_processed"), 0);
    assert!(h.node.core().map().is_none(), "the core never saw it");
}

#[test]
fn undecodable_payloads_are_rejected_and_the_next_frame_still_runs() {
    let mut h = Harness::default();
    let actions =
        h.node.handle(Input::Frame { payload: b"garbage", arrived_at: h.now(), dropped_before: 0 });
    assert!(actions.is_empty());
    assert_eq!(h.counter("frames_rejected"), 1);
    assert!(!h.frame(1, 0.0).is_empty());
    assert_eq!(h.counter("frames_processed"), 1);
}

#[test]
fn stamps_must_increase() {
    let mut h = Harness::default();
    h.frame(1, 1.0);
    assert!(h.frame(2, 1.0).is_empty(), "same stamp");
    assert!(h.frame(3, 0.5).is_empty(), "older stamp");
    assert_eq!(h.counter("frames_out_of_order"), 2);
    assert_eq!(h.counter("frames_rejected"), 0);
    assert!(!h.frame(4, 1.1).is_empty());
    assert_eq!(h.counter("frames_processed"), 2);
}

#[test]
fn frames_replaced_before_they_were_taken_count_as_dropped() {
    let mut h = Harness::default();
    let bytes = frame_bytes("go1", 1, 0.0);
    h.node.handle(Input::Frame { payload: &bytes, arrived_at: h.now(), dropped_before: 3 });
    assert_eq!(h.node.counter(Counter::FramesDropped), 3);
    assert_eq!(h.counter("frames_dropped"), 3);
}

#[test]
fn oversized_payloads_are_turned_away_at_the_gate_and_counted() {
    let limits = Limits { max_payload_bytes: 1000, ..Limits::default() };
    let gate = PayloadGate::new(&limits);
    assert!(gate.admits(1000));
    assert!(!gate.admits(1001));
    let mut h = Harness::default();
    assert!(h.node.handle(Input::PayloadOversized { bytes: 5000 }).is_empty());
    assert_eq!(h.counter("payloads_oversized"), 1);
    assert_eq!(h.counter("frames_rejected"), 1);
}

#[test]
fn robot_time_follows_the_last_frame_stamp_plus_elapsed_clock_time() {
    let mut h = Harness::default();
    h.clock.advance(ms(1500));
    assert!((h.node.now() - 1.5).abs() < 1e-9, "before any frame: time since start");
    h.frame(1, 40.0);
    assert_eq!(h.node.now(), 40.0);
    h.clock.advance(ms(250));
    assert!((h.node.now() - 40.25).abs() < 1e-9);
    assert!((h.node.status().stamp - 40.25).abs() < 1e-9);
}

#[test]
fn stage_timings_are_reproducible_on_a_manual_clock() {
    let mut h = Harness::default();
    let arrived = h.now();
    h.clock.advance(ms(4));
    let bytes = frame_bytes("go1", 1, 0.0);
    h.node.handle(Input::Frame { payload: &bytes, arrived_at: arrived, dropped_before: 0 });
    h.clock.advance(ms(2));
    h.node.handle(Input::ActionsDone);
    let stages = h.node.status().stage_ms;
    for (stage, expected) in [
        ("queue", 4.0),
        ("decode", 0.0),
        ("publish", 2.0),
        ("frame_to_cmd", 6.0),
        ("segment", 0.0),
        ("map", 0.0),
        ("recentre", 0.0),
        ("plan", 0.0),
        ("control", 0.0),
        ("total", 0.0),
    ] {
        let got = stages.get(stage).copied();
        assert!(got.is_some_and(|v| (v - expected).abs() < 1e-9), "{stage}: {got:?} in {stages:?}");
    }
}

#[test]
fn a_costmap_only_every_n_frames_but_a_command_every_frame() {
    let mut config = small_config();
    config.costmap_every_n_frames = 2;
    let mut h = Harness::new(config, periods());
    let topics: Vec<Vec<Topic>> = (0..4).map(|i| topics(&h.frame(i + 1, i as f64 * 0.1))).collect();
    assert_eq!(topics[0], vec![Topic::CmdVel, Topic::Costmap]);
    assert_eq!(topics[1], vec![Topic::CmdVel]);
    assert_eq!(topics[2], vec![Topic::CmdVel, Topic::Costmap]);
}
