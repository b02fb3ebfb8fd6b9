//! Measures envelope size and encode/decode (with validation) time of typical messages:
//! a 640x480 RGB8 + millimetre-depth frame with labels, and an 800x800 cost map.
//! Run: `cargo run --release -p lac-shared --example wire_bench`; prints one JSON line per case.

use lac_shared::{
    CameraIntrinsics, ColorImage, CostMapMsg, DepthImage, FrameHeader, InstanceLabel, LabelImage,
    Limits, Pose2, Pose3, RgbdFrame,
};
use std::time::Instant;

fn median_ms(runs: usize, mut f: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[runs / 2]
}

fn report(case: &str, bytes: usize, encode_ms: f64, decode_ms: f64) {
    println!(
        "{{\"case\":\"{case}\",\"bytes\":{bytes},\"encode_ms\":{encode_ms:.3},\"decode_ms\":{decode_ms:.3}}}"
    );
}

fn main() {
    let limits = Limits::default();
    let (w, h) = (640u32, 480u32);
    let n = (w * h) as usize;
    let frame = RgbdFrame {
        header: FrameHeader {
            robot_id: "go1".into(),
            seq: 1,
            stamp: 0.0,
            intrinsics: CameraIntrinsics::from_hfov(w, h, 1.2),
            camera_to_base: Pose3::from_xyz_yaw(0.2, 0.0, 0.4, 0.0),
            base_in_world: Pose3::identity(),
        },
        color: ColorImage::rgb8(w, h, (0..n * 3).map(|i| i as u8).collect()),
        depth: DepthImage::millimetres(w, h, (0..n).map(|i| (i % 5000) as u16).collect()),
        labels: Some(LabelImage {
            width: w,
            height: h,
            ids: (0..n).map(|i| (i % 4) as u16).collect(),
            names: (1..4).map(|id| InstanceLabel { id, label: format!("object {id}") }).collect(),
        }),
        annotations: vec![],
    };
    let bytes = frame.encode().unwrap();
    let encode_ms = median_ms(31, || drop(frame.encode().unwrap()));
    let decode_ms = median_ms(31, || drop(RgbdFrame::decode(&bytes, &limits).unwrap()));
    report("rgbd_640x480_rgb8_mm_labels", bytes.len(), encode_ms, decode_ms);

    let side = 800u32;
    let map = CostMapMsg {
        robot_id: "go1".into(),
        stamp: 0.0,
        width: side,
        height: side,
        resolution: 0.05,
        origin_x: -20.0,
        origin_y: -20.0,
        robot_pose: Pose2::default(),
        data: (0..side * side).map(|i| (i % 101) as i8).collect(),
    };
    let bytes = map.encode().unwrap();
    let encode_ms = median_ms(31, || drop(map.encode().unwrap()));
    let decode_ms = median_ms(31, || drop(CostMapMsg::decode(&bytes, &limits).unwrap()));
    report("costmap_800x800", bytes.len(), encode_ms, decode_ms);
}
