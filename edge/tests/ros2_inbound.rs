//! The ROS 2 frame assembler: messages serialised by Python `rosbags` (bgr8 with padded
//! rows, big-endian 32FC1, TF chains) decode and assemble into the frame the construction
//! implies; poses interpolated between TF stamps match the closed form; pairing by stamp;
//! arbitrary messages never panic and frames always leave in increasing stamp order.

use std::f64::consts::FRAC_PI_2;
use std::process::Command;

use lac_edge::ros2::inbound::{AssemblerConfig, FrameAssembler, InboundMessage, PoseSource};
use lac_shared::Pose3;
use lac_shared::ros2::msgs::builtin_interfaces::Time;
use lac_shared::ros2::msgs::geometry_msgs::{Quaternion, Transform, TransformStamped, Vector3};
use lac_shared::ros2::msgs::sensor_msgs::{CameraInfo, CompressedImage, Image};
use lac_shared::ros2::msgs::std_msgs::Header;
use lac_shared::ros2::msgs::tf2_msgs::TFMessage;
use lac_shared::{ColorEncoding, DepthData};
use proptest::prelude::*;
use serde_json::Value;

fn time(t: f64) -> Time {
    let sec = t.floor();
    Time { sec: sec as i32, nanosec: ((t - sec) * 1e9).round() as u32 }
}

fn header(t: f64, frame: &str) -> Header {
    Header { stamp: time(t), frame_id: frame.into() }
}

fn transform(parent: &str, child: &str, t: f64, xyz: [f64; 3], wxyz: [f64; 4]) -> TransformStamped {
    TransformStamped {
        header: header(t, parent),
        child_frame_id: child.into(),
        transform: Transform {
            translation: Vector3 { x: xyz[0], y: xyz[1], z: xyz[2] },
            rotation: Quaternion { x: wxyz[1], y: wxyz[2], z: wxyz[3], w: wxyz[0] },
        },
    }
}

fn yaw_q(yaw: f64) -> [f64; 4] {
    [(yaw / 2.0).cos(), 0.0, 0.0, (yaw / 2.0).sin()]
}

fn rgb_image(t: f64, w: u32, h: u32) -> Image {
    Image {
        header: header(t, "cam"),
        height: h,
        width: w,
        encoding: "rgb8".into(),
        is_bigendian: 0,
        step: w * 3,
        data: vec![7; (w * h * 3) as usize],
    }
}

fn depth_image(t: f64, w: u32, h: u32) -> Image {
    Image {
        header: header(t, "cam"),
        height: h,
        width: w,
        encoding: "16UC1".into(),
        is_bigendian: 0,
        step: w * 2,
        data: vec![1; (w * h * 2) as usize],
    }
}

fn camera_info(w: u32, h: u32) -> CameraInfo {
    let mut k = [0.0; 9];
    k[0] = 2.0;
    k[2] = 1.0;
    k[4] = 2.0;
    k[5] = 1.0;
    k[8] = 1.0;
    CameraInfo { header: header(0.0, "cam"), width: w, height: h, k, ..CameraInfo::default() }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

#[test]
fn messages_written_by_rosbags_assemble_into_the_frame_they_describe() {
    let python = lac_tests::venv_python("rosbags and numpy");
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/python/write_ros2_messages.py");
    let out = Command::new(python).arg(script).output().expect("python runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let fixture: Value = serde_json::from_slice(&out.stdout).expect("JSON");

    let mut assembler = FrameAssembler::new(AssemblerConfig::default()).unwrap();
    let mut frames = Vec::new();
    for m in fixture["messages"].as_array().unwrap() {
        let bytes: Vec<u8> = (0..m["hex"].as_str().unwrap().len() / 2)
            .map(|i| u8::from_str_radix(&m["hex"].as_str().unwrap()[2 * i..2 * i + 2], 16).unwrap())
            .collect();
        let msg = assembler
            .decode(m["topic"].as_str().unwrap(), m["type"].as_str().unwrap(), &bytes)
            .expect("rosbags CDR decodes")
            .expect("a configured topic");
        frames.extend(assembler.push(msg).expect("usable message"));
    }
    assert_eq!(frames.len(), 1, "{:?}", assembler.counters());
    let f = &frames[0];
    assert!(close(f.header.stamp, 10.05));
    assert_eq!(f.header.intrinsics.width, 4);
    assert_eq!((f.header.intrinsics.fx, f.header.intrinsics.fy), (3.0, 3.5));
    assert_eq!((f.header.intrinsics.cx, f.header.intrinsics.cy), (1.5, 1.0));
    assert_eq!(f.color.encoding, ColorEncoding::Rgb8);
    let want: Vec<u8> = fixture["colour_rgb"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|px| {
            px.as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as u8).collect::<Vec<_>>()
        })
        .collect();
    assert_eq!(f.color.data, want);
    let DepthData::F32 { metres } = &f.depth.data else { panic!("32FC1 gives metres") };
    for (got, want) in metres.iter().zip(fixture["depth"].as_array().unwrap()) {
        match want.as_f64() {
            Some(v) => assert_eq!(*got, v as f32),
            None => assert!(got.is_nan()),
        }
    }
    // A quarter of the way from 10.0 s to 10.2 s: x = 0.5 m, yaw 22.5 degrees, shifted by
    // map -> odom's (1, 2).
    let base = f.header.base_in_world;
    assert!(close(base.translation[0], 1.5) && close(base.translation[1], 2.0), "{base:?}");
    assert!((base.yaw() - FRAC_PI_2 / 4.0).abs() < 1e-9, "{}", base.yaw());
    let cam = f.header.camera_to_base;
    assert_eq!(cam.translation, [0.2, 0.0, 0.5]);
    // The optical frame looks along the base's +x: camera +z maps to base +x.
    let z = cam.rotate([0.0, 0.0, 1.0]);
    assert!(close(z[0], 1.0) && close(z[1], 0.0) && close(z[2], 0.0), "{z:?}");
}

#[test]
fn poses_interpolate_between_tf_stamps_as_the_closed_form() {
    let mut a = FrameAssembler::new(AssemblerConfig::default()).unwrap();
    a.push(InboundMessage::CameraInfo(camera_info(2, 2))).unwrap();
    a.push(InboundMessage::TfStatic(TFMessage {
        transforms: vec![transform("base_link", "cam", 0.0, [0.1, 0.0, 0.3], [1.0, 0.0, 0.0, 0.0])],
    }))
    .unwrap();
    // odom -> base_link turns from yaw 0.2 to 1.4 while moving (1, 1) -> (3, -1) over 2 s.
    let tf = |t: f64, s: f64| {
        InboundMessage::Tf(TFMessage {
            transforms: vec![
                transform("map", "odom", t, [0.5, 0.0, 0.0], yaw_q(0.3)),
                transform(
                    "odom",
                    "base_link",
                    t,
                    [1.0 + 2.0 * s, 1.0 - 2.0 * s, 0.0],
                    yaw_q(0.2 + 1.2 * s),
                ),
            ],
        })
    };
    a.push(tf(5.0, 0.0)).unwrap();
    for s in [0.1, 0.35, 0.8] {
        let t = 5.0 + 2.0 * s;
        assert!(a.push(InboundMessage::Color(rgb_image(t, 2, 2))).unwrap().is_empty());
        assert!(a.push(InboundMessage::Depth(depth_image(t, 2, 2))).unwrap().is_empty());
    }
    let frames = a.push(tf(7.0, 1.0)).unwrap();
    assert_eq!(frames.len(), 3, "{:?}", a.counters());
    let map_odom = Pose3::from_xyz_yaw(0.5, 0.0, 0.0, 0.3);
    for (frame, s) in frames.iter().zip([0.1, 0.35, 0.8]) {
        let want = map_odom.compose(&Pose3::from_xyz_yaw(
            1.0 + 2.0 * s,
            1.0 - 2.0 * s,
            0.0,
            0.2 + 1.2 * s,
        ));
        let got = frame.header.base_in_world;
        for i in 0..3 {
            assert!(close(got.translation[i], want.translation[i]), "{got:?} vs {want:?}");
        }
        assert!((got.yaw() - want.yaw()).abs() < 1e-9);
        assert_eq!(frame.header.camera_to_base.translation, [0.1, 0.0, 0.3]);
    }
    let seqs: Vec<u64> = frames.iter().map(|f| f.header.seq).collect();
    assert_eq!(seqs, [0, 1, 2]);
}

#[test]
fn colour_and_depth_pair_by_nearest_stamp_within_the_tolerance() {
    let config = AssemblerConfig {
        pose: PoseSource::Tf {
            world_frame: "map".into(),
            base_frame: "map".into(),
            camera_frame: Some("map".into()),
        },
        ..AssemblerConfig::default()
    };
    let mut a = FrameAssembler::new(config).unwrap();
    a.push(InboundMessage::CameraInfo(camera_info(2, 2))).unwrap();
    let mut frames = Vec::new();
    // 1.1 has no depth within 20 ms; 1.2 has two candidates waiting, the nearer wins.
    for t in [1.004, 1.135, 1.19, 1.199, 1.31] {
        frames.extend(a.push(InboundMessage::Depth(depth_image(t, 2, 2))).unwrap());
    }
    for t in [1.0, 1.1, 1.2, 1.3] {
        frames.extend(a.push(InboundMessage::Color(rgb_image(t, 2, 2))).unwrap());
    }
    frames.extend(a.finish());
    let stamps: Vec<f64> = frames.iter().map(|f| f.header.stamp).collect();
    assert_eq!(stamps.len(), 3, "{stamps:?} {:?}", a.counters());
    assert!(close(stamps[0], 1.0) && close(stamps[1], 1.2) && close(stamps[2], 1.3));
    let c = a.counters();
    assert_eq!((c.frames, c.unpaired), (3, 3), "{c:?}");
}

#[test]
fn bad_images_are_counted_and_named() {
    let mut a = FrameAssembler::new(AssemblerConfig::default()).unwrap();
    let mut bad = rgb_image(1.0, 4, 4);
    bad.encoding = "yuv422".into();
    let e = a.push(InboundMessage::Color(bad)).unwrap_err();
    assert!(e.to_string().contains("yuv422"), "{e}");
    let mut short = depth_image(1.0, 4, 4);
    short.data.truncate(5);
    let e = a.push(InboundMessage::Depth(short)).unwrap_err();
    assert!(e.to_string().contains("needs"), "{e}");
    let jpeg = CompressedImage {
        header: header(1.0, "cam"),
        format: "jpeg".into(),
        data: vec![0xFF, 0xD8, 1, 2],
    };
    assert!(a.push(InboundMessage::CompressedColor(jpeg)).is_err());
    assert_eq!(a.counters().bad_encoding, 3);
}

#[test]
fn a_compressed_png_colour_image_decodes() {
    let mut png = Vec::new();
    let img = image::RgbImage::from_fn(3, 2, |x, y| image::Rgb([x as u8 * 50, y as u8 * 90, 7]));
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png).unwrap();
    let config = AssemblerConfig {
        pose: PoseSource::Odometry { camera_to_base: Pose3::identity() },
        ..AssemblerConfig::default()
    };
    let mut a = FrameAssembler::new(config).unwrap();
    a.push(InboundMessage::CameraInfo(camera_info(3, 2))).unwrap();
    let msg = CompressedImage {
        header: header(2.0, "cam"),
        format: "rgb8; png compressed rgb8".into(),
        data: png,
    };
    a.push(InboundMessage::CompressedColor(msg)).unwrap();
    a.push(InboundMessage::Depth(depth_image(2.0, 3, 2))).unwrap();
    let mut odom = lac_shared::ros2::msgs::nav_msgs::Odometry {
        header: header(1.0, "odom"),
        ..Default::default()
    };
    odom.pose.pose.orientation.w = 1.0;
    a.push(InboundMessage::Odometry(odom.clone())).unwrap();
    odom.header = header(3.0, "odom");
    odom.pose.pose.position.x = 2.0;
    let frames = a.push(InboundMessage::Odometry(odom)).unwrap();
    assert_eq!(frames.len(), 1);
    assert_eq!(frames[0].color.data, img.into_raw());
    assert!(close(frames[0].header.base_in_world.translation[0], 1.0));
}

fn arbitrary_message() -> impl Strategy<Value = InboundMessage> {
    let stamp = (0u32..40).prop_map(|k| 1.0 + f64::from(k) * 0.01);
    let encoding = prop_oneof![
        Just("rgb8"),
        Just("bgr8"),
        Just("mono8"),
        Just("16UC1"),
        Just("32FC1"),
        Just("rgba8"),
        Just("x")
    ];
    let image = (
        stamp.clone(),
        0u32..4,
        0u32..4,
        0u32..20,
        encoding,
        any::<bool>(),
        prop::collection::vec(any::<u8>(), 0..80),
    )
        .prop_map(|(t, w, h, step, enc, be, data)| Image {
            header: header(t, "cam"),
            width: w,
            height: h,
            step,
            encoding: enc.into(),
            is_bigendian: u8::from(be),
            data,
        });
    let tf = (stamp.clone(), prop::collection::vec(-2.0f64..2.0, 7), any::<bool>()).prop_map(
        |(t, v, to_base)| {
            let (parent, child) = if to_base { ("odom", "base_link") } else { ("map", "odom") };
            TFMessage {
                transforms: vec![transform(
                    parent,
                    child,
                    t,
                    [v[0], v[1], v[2]],
                    [v[3], v[4], v[5], v[6]],
                )],
            }
        },
    );
    prop_oneof![
        image.clone().prop_map(InboundMessage::Color),
        image.prop_map(InboundMessage::Depth),
        (0u32..4, 0u32..4).prop_map(|(w, h)| InboundMessage::CameraInfo(camera_info(w, h))),
        tf.clone().prop_map(InboundMessage::Tf),
        tf.prop_map(InboundMessage::TfStatic),
        (stamp, prop::collection::vec(any::<u8>(), 0..40)).prop_map(|(t, data)| {
            InboundMessage::CompressedColor(CompressedImage {
                header: header(t, "cam"),
                format: "jpeg".into(),
                data,
            })
        }),
    ]
}

proptest! {
    #[test]
    fn arbitrary_messages_never_panic_and_frames_leave_in_stamp_order(
        messages in prop::collection::vec(arbitrary_message(), 0..60)
    ) {
        let config = AssemblerConfig { max_pending: 4, ..AssemblerConfig::default() };
        let mut a = FrameAssembler::new(config).unwrap();
        let mut stamps = Vec::new();
        for m in messages {
            if let Ok(frames) = a.push(m) {
                stamps.extend(frames.iter().map(|f| f.header.stamp));
                for f in &frames {
                    prop_assert!(f.validate(&lac_shared::Limits::default()).is_ok());
                }
            }
            prop_assert!(a.pending() <= 12);
        }
        stamps.extend(a.finish().iter().map(|f| f.header.stamp));
        prop_assert!(stamps.windows(2).all(|w| w[0] < w[1]), "{:?}", stamps);
        prop_assert_eq!(a.counters().frames, stamps.len() as u64);
    }

    #[test]
    fn arbitrary_cdr_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..200), topic in 0usize..6) {
        let a = FrameAssembler::new(AssemblerConfig::default()).unwrap();
        let topics = [
            "/camera/color/image_raw", "/camera/aligned_depth_to_color/image_raw",
            "/camera/color/camera_info", "/tf", "/tf_static", "/other",
        ];
        let _ = a.decode(topics[topic], "sensor_msgs/msg/Image", &bytes);
    }
}
