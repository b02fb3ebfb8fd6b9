//! How the node ends keyframe queries, in-process: a report applied, a report for
//! another keyframe, rejected reports, error replies, no cloud, a timeout counted once
//! whichever side notices it first, and how raw replies are sorted into an outcome.

mod node_support;

use std::time::Duration;

use lac_edge::node::{Input, QueryOutcome, ReplyCollector};
use lac_shared::CloudLink;
use node_support::*;

fn ended(h: &mut Harness, seq: u64, outcome: QueryOutcome) {
    let actions = h.node.handle(Input::QueryEnded { seq, outcome, round_trip: ms(1200) });
    assert!(actions.is_empty());
}

fn reply(report: &lac_shared::HazardReport) -> QueryOutcome {
    QueryOutcome::Reply(report.to_json())
}

/// A harness whose first frame sent keyframe 1.
fn waiting_for_one() -> Harness {
    let mut h = Harness::default();
    assert_eq!(keyframe_query(&h.frame(1, 0.0)), Some(1));
    assert_eq!(h.node.core().query_in_flight(), Some(1));
    h
}

#[test]
fn a_report_is_applied_and_its_round_trip_is_in_the_status() {
    let mut h = waiting_for_one();
    let mut r = report(1, "closed door");
    r.latency_ms.insert("reasoner".into(), 900.0);
    ended(&mut h, 1, reply(&r));
    assert_eq!(h.node.core().query_in_flight(), None);
    assert_eq!(h.counter("reports_applied"), 1);
    assert_eq!(h.counter("reason_failures"), 0);
    let status = h.node.status();
    assert_eq!(status.cloud_link, CloudLink::Up);
    assert_eq!(status.report_keyframe_seq, Some(1));
    assert_eq!(status.stage_ms.get("keyframe_rtt"), Some(&1200.0));
    assert_eq!(status.stage_ms.get("keyframe_overhead"), Some(&300.0));
}

#[test]
fn a_reply_for_another_keyframe_is_applied_but_ends_this_query_as_failed() {
    let mut h = waiting_for_one();
    ended(&mut h, 1, reply(&report(0, "closed door")));
    assert_eq!(h.counter("reports_applied"), 1);
    assert_eq!(h.node.core().query_in_flight(), None);
    assert_eq!(h.counter("reason_failures"), 1);
}

#[test]
fn unparsable_and_foreign_reports_are_rejected_and_end_the_query() {
    let mut h = waiting_for_one();
    ended(&mut h, 1, QueryOutcome::Reply(b"{not json".to_vec()));
    assert_eq!(h.counter("reports_rejected"), 1);
    assert_eq!(h.counter("reason_failures"), 1);
    assert_eq!(h.node.core().query_in_flight(), None);

    let mut h = waiting_for_one();
    let mut foreign = report(1, "closed door");
    foreign.robot_id = "other".into();
    ended(&mut h, 1, reply(&foreign));
    assert_eq!(h.counter("reports_rejected"), 1);
    assert_eq!(h.counter("reports_applied"), 0);
    assert_eq!(h.counter("reason_failures"), 1);
}

#[test]
fn error_replies_and_send_failures_count_as_reason_errors() {
    let mut h = waiting_for_one();
    ended(&mut h, 1, QueryOutcome::ErrorReply("model overloaded".into()));
    assert_eq!(h.counter("reason_errors"), 1);
    assert_eq!(h.counter("reason_failures"), 1);
    assert_eq!(h.node.status().cloud_link, CloudLink::Down);

    let mut h = waiting_for_one();
    ended(&mut h, 1, QueryOutcome::Failed("session closed".into()));
    assert_eq!(h.counter("reason_errors"), 1);
    assert_eq!(h.counter("reason_failures"), 1);
}

#[test]
fn no_cloud_answering_is_unanswered_not_a_timeout() {
    let mut h = waiting_for_one();
    ended(&mut h, 1, QueryOutcome::NoReply { timed_out: false });
    assert_eq!(h.counter("reason_unanswered"), 1);
    assert_eq!(h.counter("reason_timeouts"), 0);
    assert_eq!(h.counter("reason_failures"), 1);
}

#[test]
fn an_outcome_for_a_query_no_longer_in_flight_counts_nothing() {
    let mut h = waiting_for_one();
    ended(&mut h, 7, QueryOutcome::ErrorReply("late".into()));
    ended(&mut h, 7, QueryOutcome::NoReply { timed_out: true });
    assert_eq!(h.counter("reason_errors"), 0);
    assert_eq!(h.counter("reason_timeouts"), 0);
    assert_eq!(h.counter("reason_failures"), 0);
    assert_eq!(h.node.core().query_in_flight(), Some(1));
}

#[test]
fn a_transport_timeout_is_counted_once() {
    let mut h = waiting_for_one();
    ended(&mut h, 1, QueryOutcome::NoReply { timed_out: true });
    assert_eq!(h.counter("reason_timeouts"), 1);
    // Later frames past the core's own deadline find nothing left to time out.
    for (i, t) in [5.5, 6.0].iter().enumerate() {
        h.frame(2 + i as u64, *t);
    }
    assert_eq!(h.counter("reason_timeouts"), 1);
    assert_eq!(h.counter("reason_failures"), 1);
}

#[test]
fn the_core_deadline_then_the_transport_timeout_is_counted_once() {
    let mut h = waiting_for_one();
    // A frame after the 5 s query timeout: the core ends the query.
    h.frame(2, 5.5);
    assert_eq!(h.counter("reason_timeouts"), 1);
    // The transport's own timeout arrives afterwards for the same query.
    ended(&mut h, 1, QueryOutcome::NoReply { timed_out: true });
    assert_eq!(h.counter("reason_timeouts"), 1);
    assert_eq!(h.counter("reason_failures"), 1);
}

#[test]
fn replies_are_sorted_into_one_outcome() {
    let timeout = Duration::from_secs(5);
    // The first successful reply wins at once.
    let mut c = ReplyCollector::new();
    assert_eq!(c.on_reply(Err(b"busy")), None);
    assert_eq!(c.on_reply(Ok(b"{}")), Some(QueryOutcome::Reply(b"{}".to_vec())));
    // Error replies only: the first one's text.
    let mut c = ReplyCollector::new();
    assert_eq!(c.on_reply(Err(b"first")), None);
    assert_eq!(c.on_reply(Err(b"second")), None);
    assert_eq!(c.finish(ms(10), timeout), QueryOutcome::ErrorReply("first".into()));
    // The transport's timeout reply is no reply, timed out.
    let mut c = ReplyCollector::new();
    assert_eq!(c.on_reply(Err(b"Timeout")), None);
    assert_eq!(c.finish(ms(10), timeout), QueryOutcome::NoReply { timed_out: true });
    // Nothing at all: timed out only when the whole timeout passed.
    assert_eq!(
        ReplyCollector::new().finish(ms(10), timeout),
        QueryOutcome::NoReply { timed_out: false }
    );
    assert_eq!(
        ReplyCollector::new().finish(timeout, timeout),
        QueryOutcome::NoReply { timed_out: true }
    );
}
