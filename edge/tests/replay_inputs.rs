//! Replay building blocks on their own: the recorded-report matching rule (exact
//! keyframe seq first, else the lowest unused, latency from the report) against
//! hand-worked expectations, the camera-pose split against its defining identity, and the
//! rosbag2 reader on arbitrary and near-MCAP bytes (errors, never a panic).

use std::path::Path;

use lac_edge::replay::camera_pose::split_camera_pose;
use lac_edge::replay::reports::{Answer, ReportSchedule};
use lac_edge::replay::rosbag2::Rosbag2Reader;
use lac_edge::replay::rosbag2::records::MAGIC;
use lac_edge::ros2::inbound::AssemblerConfig;
use lac_shared::Pose3;
use proptest::prelude::*;
use serde_json::json;

fn log_line(seq: u64, label: &str, latency_ms: f64) -> String {
    json!({"robot_id": "other", "keyframe_seq": seq, "time_unix_ms": 1,
           "report": {"robot_id": "other", "keyframe_seq": seq, "stamp": 1.0,
                      "hazards": [{"label": label, "anxiety": 2, "reasoning": "r"}],
                      "latency_ms": {"reasoner": latency_ms, "evaluator": 500.0}}})
    .to_string()
}

fn label_of(answer: &Answer) -> (f64, String, u64) {
    match answer {
        Answer::Report { at, report } => {
            (*at, report.hazards[0].label.clone(), report.keyframe_seq)
        }
        Answer::Failed { at, reason } => (*at, format!("failed: {reason}"), 0),
    }
}

#[test]
fn keyframes_take_their_own_seq_first_then_the_lowest_unused() {
    let text = [
        log_line(5, "door", 1500.0),
        json!({"robot_id": "other", "keyframe_seq": 2, "time_unix_ms": 1, "error": "timeout"})
            .to_string(),
        log_line(9, "chair", 3500.0),
        String::new(),
    ]
    .join("\n");
    let mut s = ReportSchedule::parse(&text, Path::new("r.jsonl")).unwrap();
    assert_eq!(s.len(), 3);
    // Keyframe 9 exists: it answers 9 after 3.5 + 0.5 s, as robot go1, seq 9, stamp 20.
    let a = s.answer(9, 20.0, 20.0, "go1");
    assert_eq!(label_of(&a), (24.0, "chair".into(), 9));
    let Answer::Report { report, .. } = &a else { unreachable!() };
    assert_eq!((report.robot_id.as_str(), report.stamp), ("go1", 20.0));
    // Keyframe 0 has none: the lowest unused is seq 2, a failure, at the keyframe's time.
    assert_eq!(label_of(&s.answer(0, 21.0, 21.0, "go1")), (21.0, "failed: timeout".into(), 0));
    // Keyframe 1: seq 5 is what is left, renumbered 1, after 2 s.
    assert_eq!(label_of(&s.answer(1, 22.0, 22.0, "go1")), (24.0, "door".into(), 1));
    assert_eq!(s.remaining(), 0);
    assert!(matches!(s.answer(3, 30.0, 30.0, "go1"), Answer::Failed { at: 30.0, .. }));
}

#[test]
fn a_bad_report_line_is_named() {
    let text = format!("{}\n{{\"keyframe_seq\": 1, \"report\": 5}}\n", log_line(1, "x", 1.0));
    let e = ReportSchedule::parse(&text, Path::new("r.jsonl")).unwrap_err();
    assert!(e.to_string().starts_with("r.jsonl:2:"), "{e}");
}

proptest! {
    #[test]
    fn a_camera_pose_splits_into_a_z_up_base_and_extrinsics(
        t in prop::array::uniform3(-5.0f64..5.0),
        q in prop::array::uniform4(-1.0f64..1.0),
    ) {
        let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        prop_assume!(n > 0.1);
        let camera = Pose3 { translation: t, rotation: q.map(|v| v / n) };
        let (camera_to_base, base) = split_camera_pose(&camera);
        let back = base.compose(&camera_to_base);
        for p in [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] {
            let (a, b) = (back.transform_point(p), camera.transform_point(p));
            for i in 0..3 {
                prop_assert!((a[i] - b[i]).abs() < 1e-9);
            }
        }
        prop_assert_eq!(base.translation[2], 0.0);
        let up = base.rotate([0.0, 0.0, 1.0]);
        prop_assert!((up[2] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn arbitrary_bytes_never_panic_the_bag_reader(
        tail in prop::collection::vec(any::<u8>(), 0..300),
        with_magic in any::<bool>(),
    ) {
        let mut bytes = if with_magic { MAGIC.to_vec() } else { Vec::new() };
        bytes.extend(tail);
        if let Ok(reader) = Rosbag2Reader::from_reader(
            Path::new("fuzz.mcap"), bytes.as_slice(), AssemblerConfig::default(), 1 << 16,
        ) {
            let mut errors = 0;
            for item in reader.take(1000) {
                if let Err(e) = item {
                    errors += 1;
                    prop_assert!(e.to_string().contains("offset"), "{}", e);
                }
            }
            prop_assert!(errors <= 1);
        }
    }
}
