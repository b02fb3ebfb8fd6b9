//! Property tests: every wire message survives encode -> decode unchanged, with the
//! default limits, and its encoding has the documented size for the bulky arrays.

mod common;

use common::*;
use lac_shared::codec::{self, ENVELOPE_HEADER_LEN};
use lac_shared::{
    ActiveHazards, AnyBinary, CostMapMsg, DepthData, DepthImage, EdgeStatus, Goal, HazardReport,
    KeyframeRequest, Limits, RgbdFrame, VelocityCommand,
};
use proptest::prelude::*;
use proptest::strategy::ValueTree;

proptest! {
    #[test]
    fn rgbd_frame_round_trips(frame in rgbd_frame()) {
        let bytes = frame.encode().unwrap();
        prop_assert_eq!(RgbdFrame::decode(&bytes, &Limits::default()), Ok(frame.clone()));
        prop_assert_eq!(
            codec::decode_any(&bytes, &Limits::default()),
            Ok(AnyBinary::RgbdFrame(Box::new(frame)))
        );
    }

    #[test]
    fn keyframe_round_trips(request in keyframe()) {
        let bytes = request.encode().unwrap();
        prop_assert_eq!(KeyframeRequest::decode(&bytes, &Limits::default()), Ok(request));
    }

    #[test]
    fn costmap_round_trips(map in costmap()) {
        let bytes = map.encode().unwrap();
        prop_assert_eq!(CostMapMsg::decode(&bytes, &Limits::default()), Ok(map));
    }

    #[test]
    fn velocity_round_trips(cmd in velocity()) {
        let bytes = cmd.encode().unwrap();
        prop_assert_eq!(bytes.len(), ENVELOPE_HEADER_LEN + 32);
        prop_assert_eq!(VelocityCommand::decode(&bytes, &Limits::default()), Ok(cmd));
    }

    #[test]
    fn hazard_report_round_trips(report in hazard_report()) {
        let json = report.to_json();
        prop_assert_eq!(HazardReport::from_json(&json), Ok(report.clone()));
        prop_assert_eq!(codec::decode_json::<HazardReport>(&json, &Limits::default()), Ok(report.clone()));
        // Without the version key, as a producer following only DESIGN.md writes it.
        let plain = serde_json::to_vec(&report).unwrap();
        prop_assert_eq!(HazardReport::from_json(&plain), Ok(report));
    }

    #[test]
    fn edge_status_round_trips(status in edge_status()) {
        let json = status.to_json().unwrap();
        prop_assert_eq!(EdgeStatus::from_json(&json, &Limits::default()), Ok(status));
    }

    #[test]
    fn active_hazards_round_trip(hazards in active_hazards()) {
        let json = hazards.to_json().unwrap();
        prop_assert_eq!(ActiveHazards::from_json(&json, &Limits::default()), Ok(hazards));
    }

    #[test]
    fn goal_round_trips(goal in goal()) {
        let json = goal.to_json().unwrap();
        prop_assert_eq!(Goal::from_json(&json, &Limits::default()), Ok(goal));
    }

    #[test]
    fn binary_messages_also_round_trip_through_json(mut frame in rgbd_frame(), map in costmap()) {
        // Debug tools may dump frames and maps as JSON; the packed arrays become numbers.
        // JSON has no infinity: +inf depth comes back as NaN (both "no reading"), which never
        // compares equal, so this test uses 0 ("no reading" too) instead.
        if let DepthData::F32 { metres } = &mut frame.depth.data {
            metres.iter_mut().filter(|d| d.is_infinite()).for_each(|d| *d = 0.0);
        }
        let json = serde_json::to_string(&frame).unwrap();
        prop_assert_eq!(serde_json::from_str::<RgbdFrame>(&json).unwrap(), frame);
        let json = serde_json::to_string(&map).unwrap();
        prop_assert_eq!(serde_json::from_str::<CostMapMsg>(&json).unwrap(), map);
    }
}

#[test]
fn packed_arrays_cost_their_raw_size() {
    let (w, h) = (640u32, 480u32);
    let n = (w * h) as usize;
    let mut frame = {
        let mut runner = proptest::test_runner::TestRunner::deterministic();
        rgbd_frame().new_tree(&mut runner).unwrap().current()
    };
    let k = &mut frame.header.intrinsics;
    k.width = w;
    k.height = h;
    frame.color = lac_shared::ColorImage::rgb8(w, h, vec![9; n * 3]);
    frame.depth = DepthImage::millimetres(w, h, vec![40000; n]);
    frame.labels = None;
    frame.annotations.clear();
    let with_u16 = frame.encode().unwrap().len();
    frame.depth = DepthImage::metres(w, h, vec![1.25; n]);
    let with_f32 = frame.encode().unwrap().len();
    // Image bytes plus a bounded header: 3 bytes/pixel colour, 2 or 4 bytes/pixel depth.
    assert!(with_u16 >= n * 5 && with_u16 < n * 5 + 256, "{with_u16}");
    assert!(with_f32 >= n * 7 && with_f32 < n * 7 + 256, "{with_f32}");
    assert_eq!(with_f32 - with_u16, n * 2 - 4, "the f32 variant has no scale field (4 bytes)");
}

#[test]
fn nan_depth_survives_bit_exactly() {
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let mut frame = rgbd_frame().new_tree(&mut runner).unwrap().current();
    let (w, h) = (frame.header.intrinsics.width, frame.header.intrinsics.height);
    let mut metres = vec![1.0f32; (w * h) as usize];
    metres[0] = f32::from_bits(0x7fc0_1234);
    frame.depth = DepthImage::metres(w, h, metres.clone());
    let decoded = RgbdFrame::decode(&frame.encode().unwrap(), &Limits::default()).unwrap();
    let DepthData::F32 { metres: got } = &decoded.depth.data else { panic!("variant changed") };
    assert_eq!(
        got.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        metres.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    assert_eq!(decoded.depth.depth_m(0), None);
}
