//! TUM RGB-D reader: association against a brute-force `associate.py` reference, parsers on
//! arbitrary text, and a sequence folder written by Python (numpy + Pillow) read back.
//! The folder test needs the project venv (`$LAC_VENV`, default `.venv`, scripts/setup-python.sh).

use std::path::{Path, PathBuf};
use std::process::Command;

use lac_edge::replay::tum::lists::{parse_groundtruth, parse_image_list};
use lac_edge::replay::tum::{TumError, TumSequence, associate};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use proptest::prelude::*;
use serde_json::Value;

/// `associate.py`'s algorithm written out literally: every pair below the bound, sorted by
/// (difference, first, second), taken greedily while both stamps are unused.
fn brute_force(first: &[f64], second: &[f64], max_difference: f64) -> Vec<(f64, f64)> {
    let mut candidates = Vec::new();
    for &a in first {
        for &b in second {
            if (a - b).abs() < max_difference {
                candidates.push(((a - b).abs(), a, b));
            }
        }
    }
    candidates.sort_by(|x, y| x.partial_cmp(y).expect("finite stamps"));
    let mut first_left: Vec<f64> = first.to_vec();
    let mut second_left: Vec<f64> = second.to_vec();
    let mut matches = Vec::new();
    for (_, a, b) in candidates {
        if let (Some(i), Some(j)) =
            (first_left.iter().position(|&x| x == a), second_left.iter().position(|&x| x == b))
        {
            first_left.remove(i);
            second_left.remove(j);
            matches.push((a, b));
        }
    }
    matches.sort_by(|x, y| x.partial_cmp(y).expect("finite stamps"));
    matches
}

/// Distinct stamps on a 1 ms grid (so equal differences, the tie cases, occur), shuffled.
fn stamp_set() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::btree_set(0u32..400, 0..40)
        .prop_map(|set| {
            set.into_iter().map(|ms| 1_305_031_102.0 + f64::from(ms) * 1e-3).collect::<Vec<_>>()
        })
        .prop_shuffle()
}

proptest! {
    #[test]
    fn association_matches_brute_force(
        first in stamp_set(),
        second in stamp_set(),
        max_ms in 1u32..60,
    ) {
        let max_difference = f64::from(max_ms) * 1e-3;
        let pairs = associate(&first, &second, max_difference);
        let stamps: Vec<(f64, f64)> = pairs.iter().map(|&(i, j)| (first[i], second[j])).collect();
        prop_assert_eq!(stamps, brute_force(&first, &second, max_difference));
    }

    #[test]
    fn parsers_never_panic(text in "(?s).{0,400}") {
        let _ = parse_image_list(&text, "rgb.txt");
        let _ = parse_groundtruth(&text, "groundtruth.txt");
    }

    #[test]
    fn parsers_never_panic_on_near_valid_lines(
        lines in prop::collection::vec(
            prop::collection::vec(
                prop_oneof![
                    Just("0".to_owned()), Just("nan".to_owned()), Just("inf".to_owned()),
                    Just("#".to_owned()), Just("1e308".to_owned()), Just("-0".to_owned()),
                    "[-0-9.e]{1,8}", "[a-z/.]{1,8}",
                ],
                0..10,
            ).prop_map(|fields| fields.join(" ")),
            0..8,
        )
    ) {
        let text = lines.join("\n");
        let _ = parse_image_list(&text, "rgb.txt");
        let _ = parse_groundtruth(&text, "groundtruth.txt");
    }

    #[test]
    fn image_lists_read_back(rows in prop::collection::vec((0u64..2_000_000_000_000, "[a-z]{1,6}/[0-9]{1,6}\\.png"), 0..20)) {
        let text: String = rows
            .iter()
            .map(|(micros, name)| format!("{}.{:06} {name}\n", micros / 1_000_000, micros % 1_000_000))
            .collect();
        let parsed = parse_image_list(&format!("# header\n\n{text}"), "rgb.txt").expect("valid list");
        prop_assert_eq!(parsed.len(), rows.len());
        for (row, (micros, name)) in parsed.iter().zip(&rows) {
            prop_assert!((row.stamp - *micros as f64 * 1e-6).abs() <= 1e-6);
            prop_assert_eq!(&row.file, name);
        }
    }
}

#[test]
fn malformed_lines_name_file_line_and_text() {
    let error = parse_image_list("# c\n1.0 a.png\n2.0\n", "seq/rgb.txt").expect_err("short line");
    let message = error.to_string();
    assert!(message.starts_with("seq/rgb.txt:3:"), "{message}");
    assert!(message.contains("\"2.0\""), "{message}");

    let error =
        parse_groundtruth("1 0 0 0 0 0 0 1\n2 0 0 x 0 0 0 1\n", "gt.txt").expect_err("bad number");
    let message = error.to_string();
    assert!(message.starts_with("gt.txt:2:") && message.contains("tz"), "{message}");

    let error = parse_groundtruth("1 0 0 0 0 0 0 0\n", "gt.txt").expect_err("zero quaternion");
    assert!(matches!(error, TumError::Malformed { line: 1, .. }), "{error}");
}

fn python() -> PathBuf {
    lac_tests::venv_python("numpy and Pillow")
}

fn write_sequence(dir: &Path) -> Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/write_tum.py");
    let output = Command::new(python()).arg(script).arg(dir).output().expect("run write_tum.py");
    assert!(
        output.status.success(),
        "write_tum.py failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let text = std::fs::read_to_string(dir.join("expected.json")).expect("expected.json");
    serde_json::from_str(&text).expect("expected.json is JSON")
}

fn numbers(value: &Value) -> Vec<f64> {
    value.as_array().expect("array").iter().map(|v| v.as_f64().expect("number")).collect()
}

#[test]
fn reads_a_sequence_written_by_python() {
    let dir = tempfile::tempdir().expect("temp dir");
    let expected = write_sequence(dir.path());
    let sequence = TumSequence::open(dir.path()).expect("open sequence");

    let frames = expected["frames"].as_array().expect("frames");
    assert_eq!(sequence.len(), frames.len());
    assert_eq!(
        sequence.unmatched_colour() as u64,
        expected["unmatched_colour"].as_u64().expect("count")
    );
    assert_eq!(
        sequence.outside_groundtruth() as u64,
        expected["outside_groundtruth"].as_u64().expect("count")
    );

    for (frame, want) in sequence.frames().zip(frames) {
        let frame = frame.expect("decode frame");
        assert_eq!(frame.stamp, want["stamp"].as_f64().expect("stamp"));
        assert_eq!(frame.depth_stamp, want["depth_stamp"].as_f64().expect("depth stamp"));

        let rgb: Vec<u8> = numbers(&want["rgb"]).into_iter().map(|v| v as u8).collect();
        assert_eq!(frame.rgb.as_raw(), &rgb, "colour at {}", frame.stamp);

        let raw = numbers(&want["depth_raw"]);
        assert_eq!(frame.depth.metres.len(), raw.len());
        for (got, raw) in frame.depth.metres.iter().zip(raw) {
            if raw == 0.0 {
                assert!(got.is_nan(), "no reading must be NaN, got {got}");
            } else {
                assert_eq!(*got, (raw / 5000.0) as f32);
            }
        }

        let position = numbers(&want["position"]);
        let error =
            frame.pose.translation.vector - Vector3::new(position[0], position[1], position[2]);
        assert!(error.norm() < 1e-6, "position at {}: {error}", frame.stamp);
        let q = numbers(&want["rotation_xyzw"]);
        let rotation = UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[0], q[1], q[2]));
        let angle = frame.pose.rotation.angle_to(&rotation);
        assert!(angle < 1e-6, "rotation at {} off by {angle} rad", frame.stamp);
    }
}

#[test]
fn a_missing_image_is_named() {
    let dir = tempfile::tempdir().expect("temp dir");
    let expected = write_sequence(dir.path());
    let stamp = expected["frames"][0]["stamp"].as_f64().expect("stamp");
    let missing = dir.path().join(format!("rgb/{stamp:.6}.png"));
    std::fs::remove_file(&missing).expect("remove first colour image");

    let sequence = TumSequence::open(dir.path()).expect("lists still parse");
    let error = sequence.frames().next().expect("a frame").expect_err("image is gone");
    assert!(error.to_string().contains(&missing.display().to_string()), "{error}");
    assert!(sequence.frame(1).expect("second frame").is_ok());
}

#[test]
fn a_missing_list_is_named() {
    let dir = tempfile::tempdir().expect("temp dir");
    write_sequence(dir.path());
    std::fs::remove_file(dir.path().join("depth.txt")).expect("remove depth.txt");
    let error = TumSequence::open(dir.path()).expect_err("no depth list");
    assert!(error.to_string().contains("depth.txt"), "{error}");
}
