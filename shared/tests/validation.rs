//! Each validation rule of the cost map, keyframe, command, status, hazards and goal
//! messages, checked through the public decoders: the error names the offending field.

use lac_shared::codec::{self, FORMAT_VERSION};
use lac_shared::{
    ActiveHazards, Annotation, CostMapMsg, EdgeStatus, Goal, Hazard, HazardReport, KeyframeRequest,
    Limits, Pose2, VelocityCommand, WireError,
};
use std::collections::BTreeMap;

fn costmap() -> CostMapMsg {
    CostMapMsg {
        robot_id: "go1".into(),
        stamp: 3.0,
        width: 4,
        height: 2,
        resolution: 0.05,
        origin_x: -1.0,
        origin_y: 2.0,
        robot_pose: Pose2 { x: 0.0, y: 2.01, yaw: 0.5 },
        data: vec![0, 1, 50, 99, 100, -1, 0, 0],
    }
}

fn jpeg(width: u16, height: u16) -> Vec<u8> {
    let mut data = vec![0xFF, 0xD8, 0xFF, 0xC0, 0x00, 0x08, 0x08];
    data.extend(height.to_be_bytes());
    data.extend(width.to_be_bytes());
    data.push(3);
    data
}

fn keyframe() -> KeyframeRequest {
    KeyframeRequest {
        robot_id: "go1".into(),
        seq: 8,
        stamp: 4.0,
        jpeg: jpeg(640, 480),
        previous_labels: vec!["closed door".into()],
        annotations: vec![Annotation {
            instance_id: 2,
            label: "sign".into(),
            ..Default::default()
        }],
        sign_texts: vec!["WET FLOOR".into()],
    }
}

/// Encodes, decodes with `limits` and returns the field the error names.
fn binary_error_field<M: codec::BinaryMessage>(message: &M, limits: &Limits) -> String {
    let bytes = codec::encode(message).unwrap();
    match codec::decode::<M>(&bytes, limits) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.field().unwrap_or_else(|| panic!("no field in {e}")).to_string(),
    }
}

/// The field the encoder's error names; when the decoder can see the problem too (it
/// cannot when NaN turned into `null`), its error must be the same.
fn json_error_field<M: codec::JsonMessage>(message: &M) -> String {
    let encoder_error = codec::encode_json(message).expect_err("the encoder validates");
    let bytes = serde_json::to_vec(message).unwrap();
    match codec::decode_json::<M>(&bytes, &Limits::default()) {
        Err(e) if e.field().is_some() => assert_eq!(e, encoder_error),
        Err(WireError::Json { .. }) => {} // a NaN in a required field: `null` is not a number
        Ok(_) => assert!(bytes.windows(4).any(|w| w == b"null"), "accepted without NaN"),
        Err(e) => panic!("unexpected {e}"),
    }
    encoder_error.field().expect("a field").to_string()
}

#[test]
fn costmap_rules() {
    let limits = Limits::default();
    let map = costmap();
    assert_eq!(CostMapMsg::decode(&map.encode().unwrap(), &limits), Ok(map.clone()));
    assert_eq!(map.get(3, 0), Some(99));
    assert_eq!(map.get(4, 0), None);
    assert_eq!(map.world_to_cell(-0.99, 2.06), Some((0, 1)));
    assert_eq!(map.world_to_cell(-1.01, 2.0), None);
    assert_eq!(map.world_to_cell(-0.79, 2.0), None, "the grid ends at x = -0.8");

    let cases: Vec<(CostMapMsg, &str)> = vec![
        (CostMapMsg { data: vec![0; 7], ..costmap() }, "data"),
        (CostMapMsg { data: vec![0, 0, 0, 101, 0, 0, 0, 0], ..costmap() }, "data[3]"),
        (CostMapMsg { data: vec![0, 0, 0, 0, -2, 0, 0, 0], ..costmap() }, "data[4]"),
        (CostMapMsg { resolution: 0.0, ..costmap() }, "resolution"),
        (CostMapMsg { resolution: f64::NAN, ..costmap() }, "resolution"),
        (CostMapMsg { origin_y: f64::INFINITY, ..costmap() }, "origin_y"),
        (CostMapMsg { stamp: f64::NAN, ..costmap() }, "stamp"),
        (CostMapMsg { width: 0, data: vec![], ..costmap() }, "grid.width"),
        (CostMapMsg { robot_id: "".into(), ..costmap() }, "robot_id"),
        (
            CostMapMsg { robot_pose: Pose2 { yaw: f64::NAN, ..Pose2::default() }, ..costmap() },
            "robot_pose.yaw",
        ),
    ];
    for (map, field) in cases {
        assert_eq!(binary_error_field(&map, &limits), field);
    }
    let small = Limits { max_grid_cells: 7, ..Limits::default() };
    assert_eq!(binary_error_field(&costmap(), &small), "grid.width x grid.height");
    let err = CostMapMsg::decode(
        &CostMapMsg { data: vec![0; 7], ..costmap() }.encode().unwrap(),
        &limits,
    );
    assert_eq!(err.unwrap_err().to_string(), "data: expected 8 cells (4x2), got 7");
}

#[test]
fn keyframe_rules() {
    let limits = Limits::default();
    let request = keyframe();
    assert_eq!(KeyframeRequest::decode(&request.encode().unwrap(), &limits), Ok(request.clone()));
    assert_eq!(request.image_size(), Ok((640, 480)));

    let mut bad = keyframe();
    bad.jpeg = b"\x89PNG\r\n".to_vec();
    assert_eq!(binary_error_field(&bad, &limits), "jpeg");
    let mut bad = keyframe();
    bad.jpeg = jpeg(5000, 10);
    assert_eq!(binary_error_field(&bad, &limits), "jpeg.width");
    let mut bad = keyframe();
    bad.stamp = f64::NEG_INFINITY;
    assert_eq!(binary_error_field(&bad, &limits), "stamp");
    let mut bad = keyframe();
    bad.robot_id = "a*".into();
    assert_eq!(binary_error_field(&bad, &limits), "robot_id");

    let tight = Limits { max_list_len: 1, max_string_bytes: 8, ..Limits::default() };
    let mut bad = keyframe();
    bad.previous_labels.push("chair".into());
    assert_eq!(binary_error_field(&bad, &tight), "previous_labels");
    let mut bad = keyframe();
    bad.previous_labels = vec!["x".into()];
    bad.sign_texts = vec!["WET FLOOR".into()];
    assert_eq!(binary_error_field(&bad, &tight), "sign_texts[0]");
    let mut bad = keyframe();
    bad.previous_labels = vec![];
    bad.sign_texts = vec![];
    bad.annotations[0].label = "a very long label".into();
    assert_eq!(binary_error_field(&bad, &tight), "annotations[0].label");
}

#[test]
fn velocity_rules() {
    let limits = Limits::default();
    for (cmd, field) in [
        (VelocityCommand { stamp: f64::NAN, ..Default::default() }, "stamp"),
        (VelocityCommand { linear_x: f64::INFINITY, ..Default::default() }, "linear_x"),
        (VelocityCommand { linear_y: f64::NAN, ..Default::default() }, "linear_y"),
        (VelocityCommand { angular_z: f64::NEG_INFINITY, ..Default::default() }, "angular_z"),
    ] {
        assert_eq!(binary_error_field(&cmd, &limits), field);
    }
}

fn status() -> EdgeStatus {
    EdgeStatus {
        robot_id: "go1".into(),
        stamp: 10.0,
        frame_rate_hz: 15.0,
        costmap_rate_hz: 5.0,
        stage_ms: BTreeMap::from([("segment".into(), 12.5)]),
        counters: BTreeMap::from([("frames_rejected".into(), 2)]),
        ..Default::default()
    }
}

#[test]
fn status_rules_and_layout() {
    let json = status().to_json().unwrap();
    let text = std::str::from_utf8(&json).unwrap();
    assert!(text.starts_with(&format!("{{\"format_version\":{FORMAT_VERSION},")), "{text}");
    assert!(text.contains(r#""cloud_link":"unknown""#), "{text}");
    // Minimal producer: only the required keys.
    let minimal = EdgeStatus::from_json(br#"{"robot_id": "go1", "stamp": 1}"#, &Limits::default());
    assert_eq!(minimal.unwrap().cloud_link, lac_shared::CloudLink::Unknown);

    let mut bad = status();
    bad.frame_rate_hz = -1.0;
    assert_eq!(json_error_field(&bad), "frame_rate_hz");
    let mut bad = status();
    bad.stage_ms.insert("plan".into(), -0.1);
    assert_eq!(json_error_field(&bad), "stage_ms.plan");
    let mut bad = status();
    bad.report_age_s = Some(-3.0);
    assert_eq!(json_error_field(&bad), "report_age_s");
    let mut bad = status();
    bad.robot_id = "a/b".into();
    assert_eq!(json_error_field(&bad), "robot_id");
    let err = EdgeStatus::from_json(
        br#"{"format_version": 7, "robot_id": "go1", "stamp": 1}"#,
        &Limits::default(),
    );
    assert_eq!(err, Err(WireError::UnsupportedVersion { found: 7, supported: FORMAT_VERSION }));
    let err = EdgeStatus::from_json(
        br#"{"robot_id": "go1", "stamp": 1, "cloud_link": "sideways"}"#,
        &Limits::default(),
    );
    assert!(matches!(err, Err(WireError::Json { what: "edge status", .. })));
    assert!(matches!(
        EdgeStatus::from_json(b"[1, 2]", &Limits::default()),
        Err(WireError::Json { .. })
    ));
}

#[test]
fn active_hazards_rules() {
    let report = HazardReport {
        robot_id: "go1".into(),
        keyframe_seq: 3,
        stamp: 1.0,
        hazards: vec![Hazard {
            label: "wet floor".into(),
            anxiety: 3,
            reasoning: "slippery".into(),
            reach_m: Some(0.5),
        }],
        ..Default::default()
    };
    let hazards = ActiveHazards {
        robot_id: "go1".into(),
        stamp: 2.0,
        report: Some(report.clone()),
        report_age_s: Some(1.0),
        stale: false,
    };
    let json = hazards.to_json().unwrap();
    assert_eq!(ActiveHazards::from_json(&json, &Limits::default()), Ok(hazards.clone()));
    assert_eq!(hazards.labels(), vec!["wet floor".to_string()]);

    let mut bad = hazards.clone();
    bad.report.as_mut().unwrap().hazards[0].anxiety = 0;
    assert_eq!(json_error_field(&bad), "report.hazards[0].anxiety");
    let mut bad = hazards.clone();
    bad.report_age_s = Some(-1.0);
    assert_eq!(json_error_field(&bad), "report_age_s");
    let none = ActiveHazards { report: None, report_age_s: None, ..hazards };
    assert!(none.labels().is_empty());
    assert_eq!(ActiveHazards::from_json(&none.to_json().unwrap(), &Limits::default()), Ok(none));
}

#[test]
fn goal_rules() {
    let goal = Goal::from_json(br#"{"x": 1.5, "y": -2}"#, &Limits::default()).unwrap();
    assert_eq!(goal, Goal { x: 1.5, y: -2.0, yaw: None });
    assert_eq!(json_error_field(&Goal { x: 0.0, y: 0.0, yaw: Some(f64::NAN) }), "yaw");
    // NaN has no JSON form: the encoder refuses it, and a hand-written null is a JSON
    // error for required fields.
    let err = Goal { x: f64::NAN, y: 0.0, yaw: None }.to_json().unwrap_err();
    assert_eq!(err.field(), Some("x"));
    let err = Goal::from_json(br#"{"x": null, "y": 0}"#, &Limits::default());
    assert!(matches!(err, Err(WireError::Json { what: "goal", .. })));
    assert!(Goal { x: f64::NAN, y: 0.0, yaw: None }.validate().is_err());
}
