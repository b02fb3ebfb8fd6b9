//! The edge core's keyframe schedule and cloud-loss handling, driven with explicit
//! times: one query in flight, the paper's "next request when the previous finished",
//! timeouts, retry delay, stale reports, and frames that keep flowing through failures.

use lac_edge::core::{EdgeConfig, EdgeCore};
use lac_edge::perceive::LabelImageSegmenter;
use lac_shared::{CloudLink, RgbdFrame};
use node_support::{labels_all, report};

mod node_support;

fn frame(seq: u64, stamp: f64, with_labels: bool) -> RgbdFrame {
    node_support::frame_with_labels("go1", seq, stamp, with_labels.then(|| labels_all(0, &[])))
}

fn core(config: EdgeConfig) -> EdgeCore {
    EdgeCore::new(config, Box::new(LabelImageSegmenter::new())).unwrap()
}

fn small_config() -> EdgeConfig {
    let mut c = EdgeConfig::default();
    c.map.width = 80;
    c.map.height = 80;
    c.controller.samples = 64;
    c.controller.steps = 8;
    c.cloud.query_timeout_s = 5.0;
    c.cloud.retry_after_s = 2.0;
    c.cloud.stale_after_s = 10.0;
    c
}

#[test]
fn one_query_in_flight_and_the_next_starts_when_the_report_arrives() {
    let mut core = core(small_config());
    let first = core.on_frame(&frame(1, 0.0, true), 0.0).unwrap();
    let kf = first.keyframe.expect("first frame is a keyframe");
    assert_eq!(kf.seq, 1);
    assert!(kf.jpeg.starts_with(&[0xFF, 0xD8]), "JPEG");
    assert!(kf.previous_labels.is_empty());
    for (i, t) in [0.1, 0.2, 0.3, 3.9].iter().enumerate() {
        let out = core.on_frame(&frame(2 + i as u64, *t, true), *t).unwrap();
        assert!(out.keyframe.is_none(), "still waiting at t = {t}");
    }
    core.on_report(report(1, "closed door"), 4.0).unwrap();
    assert_eq!(core.status(4.0).cloud_link, CloudLink::Up);
    let next = core.on_frame(&frame(7, 4.1, true), 4.1).unwrap().keyframe.expect("next keyframe");
    assert_eq!(next.previous_labels, vec!["closed door".to_string()]);
    assert_eq!(core.hazard_queries().len(), 1);
}

#[test]
fn a_timed_out_query_is_counted_retried_after_the_delay_and_hazards_go_stale() {
    let mut core = core(small_config());
    assert!(core.on_frame(&frame(1, 0.0, true), 0.0).unwrap().keyframe.is_some());
    core.on_report(report(1, "closed door"), 1.0).unwrap();
    assert!(core.on_frame(&frame(2, 1.1, true), 1.1).unwrap().keyframe.is_some());
    // No answer: at 6.2 s the query (sent at 1.1 s) has timed out.
    let mut t = 1.2;
    let mut sent_again = None;
    let mut seq = 3;
    while t < 12.0 {
        let out = core.on_frame(&frame(seq, t, true), t).unwrap();
        assert!(out.costmap.is_some(), "cost maps keep coming");
        if out.keyframe.is_some() {
            sent_again = Some(t);
            break;
        }
        seq += 1;
        t += 0.1;
    }
    let counters = core.status(t).counters;
    assert_eq!(counters.get("reason_timeouts"), Some(&1));
    let again = sent_again.expect("retried");
    assert!(again >= 1.1 + 5.0 + 2.0 - 1e-6, "retry waited: {again}");
    assert_eq!(core.status(t).cloud_link, CloudLink::Down);
    assert!(core.status(11.5).report_stale, "report from t = 1 is older than 10 s");
    assert_eq!(core.hazard_queries().len(), 1, "last hazards kept");
}

#[test]
fn a_failed_query_waits_before_the_next_keyframe() {
    let mut core = core(small_config());
    let kf = core.on_frame(&frame(1, 0.0, true), 0.0).unwrap().keyframe.unwrap();
    core.on_keyframe_failed(kf.seq, 0.5, "no cloud answered");
    assert!(core.on_frame(&frame(2, 1.0, true), 1.0).unwrap().keyframe.is_none());
    assert!(core.on_frame(&frame(3, 2.6, true), 2.6).unwrap().keyframe.is_some());
    assert_eq!(core.status(2.6).counters.get("reason_failures"), Some(&1));
}

#[test]
fn segmentation_failures_do_not_stop_mapping_and_bad_reports_are_rejected() {
    let mut core = core(small_config());
    core.on_frame(&frame(1, 0.0, true), 0.0).unwrap();
    core.on_report(report(1, "closed door"), 0.5).unwrap();
    // Hazards to look for but no label image: the frame is still mapped.
    let out = core.on_frame(&frame(2, 0.6, false), 0.6).unwrap();
    assert!(out.costmap.is_some());
    assert_eq!(core.status(0.6).counters.get("segment_failures"), Some(&1));
    let mut bad = report(2, "door");
    bad.hazards[0].anxiety = 7;
    assert!(core.on_report(bad, 0.7).is_err());
    let mut other = report(2, "door");
    other.robot_id = "someone-else".into();
    assert!(core.on_report(other, 0.7).is_err());
    assert_eq!(core.status(0.7).counters.get("reports_rejected"), Some(&2));
}
