//! Proptest strategies producing valid instances of every wire message, shared by the
//! round-trip and robustness tests.
#![allow(dead_code)]

use lac_shared::frame::DEPTH_SCALE_MM;
use lac_shared::status::CloudLink;
use lac_shared::{
    ActiveHazards, Annotation, CameraIntrinsics, ColorImage, CostMapMsg, DepthData, DepthImage,
    EdgeStatus, FrameHeader, Goal, Hazard, HazardReport, InstanceLabel, KeyframeRequest,
    LabelImage, MapSummary, Pose2, Pose3, RgbdFrame, VelocityCommand,
};
use proptest::collection::{btree_map, vec};
use proptest::num::f64 as f64s;
use proptest::prelude::*;

/// Any finite f64, including subnormals, zeros and extremes.
pub fn finite() -> impl Strategy<Value = f64> {
    f64s::POSITIVE | f64s::NEGATIVE | f64s::NORMAL | f64s::SUBNORMAL | f64s::ZERO
}

/// Any finite f64 that is zero or more.
pub fn non_negative() -> impl Strategy<Value = f64> {
    f64s::POSITIVE | f64s::NORMAL | f64s::SUBNORMAL | f64s::ZERO
}

pub fn robot_id() -> impl Strategy<Value = String> {
    "[a-zA-Z0-9_.-]{1,16}"
}

pub fn text() -> impl Strategy<Value = String> {
    "\\PC{0,16}"
}

pub fn label() -> impl Strategy<Value = String> {
    "[a-z][a-z ]{0,15}"
}

pub fn unit_quaternion() -> impl Strategy<Value = [f64; 4]> {
    [-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64].prop_filter_map(
        "quaternion too short to normalise",
        |q| {
            let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
            (norm > 0.1).then(|| q.map(|v| v / norm))
        },
    )
}

pub fn pose3() -> impl Strategy<Value = Pose3> {
    ([finite(), finite(), finite()], unit_quaternion())
        .prop_map(|(translation, rotation)| Pose3 { translation, rotation })
}

pub fn pose2() -> impl Strategy<Value = Pose2> {
    (finite(), finite(), finite()).prop_map(|(x, y, yaw)| Pose2 { x, y, yaw })
}

pub fn intrinsics() -> impl Strategy<Value = CameraIntrinsics> {
    (1u32..7, 1u32..6, 1e-3..1e5f64, 1e-3..1e5f64, finite(), finite()).prop_map(
        |(width, height, fx, fy, cx, cy)| CameraIntrinsics { width, height, fx, fy, cx, cy },
    )
}

/// A minimal JPEG (SOI + APP0 + SOF0) declaring `width x height`, with filler after it.
pub fn jpeg_bytes(width: u16, height: u16, filler: &[u8]) -> Vec<u8> {
    let mut data =
        vec![0xFF, 0xD8, 0xFF, 0xE0, 0x00, 0x04, 0xAB, 0xCD, 0xFF, 0xC0, 0x00, 0x08, 0x08];
    data.extend(height.to_be_bytes());
    data.extend(width.to_be_bytes());
    data.push(3);
    data.extend_from_slice(filler);
    data
}

pub fn color(width: u32, height: u32) -> impl Strategy<Value = ColorImage> {
    let n = (width * height * 3) as usize;
    prop_oneof![
        vec(any::<u8>(), n).prop_map(move |data| ColorImage::rgb8(width, height, data)),
        vec(any::<u8>(), 0..32).prop_map(move |filler| {
            ColorImage::jpeg(width, height, jpeg_bytes(width as u16, height as u16, &filler))
        }),
    ]
}

/// Depth samples: positive, zero ("no reading") or +inf; NaN is tested separately since
/// it never compares equal.
pub fn depth(width: u32, height: u32) -> impl Strategy<Value = DepthImage> {
    let n = (width * height) as usize;
    let metre = prop_oneof![8 => 0.0f32..100.0, 1 => Just(0.0f32), 1 => Just(f32::INFINITY)];
    prop_oneof![
        (prop_oneof![Just(DEPTH_SCALE_MM), 1e-6f32..1.0], vec(any::<u16>(), n)).prop_map(
            move |(scale_m_per_unit, values)| DepthImage {
                width,
                height,
                data: DepthData::U16 { scale_m_per_unit, values },
            }
        ),
        vec(metre, n).prop_map(move |metres| DepthImage::metres(width, height, metres)),
    ]
}

pub fn labels(width: u32, height: u32) -> impl Strategy<Value = LabelImage> {
    let n = (width * height) as usize;
    btree_map(1u16..=u16::MAX, label(), 0..4).prop_flat_map(move |names| {
        let mut palette: Vec<u16> = names.keys().copied().collect();
        palette.push(0);
        let names: Vec<InstanceLabel> =
            names.into_iter().map(|(id, label)| InstanceLabel { id, label }).collect();
        vec(proptest::sample::select(palette), n).prop_map(move |ids| LabelImage {
            width,
            height,
            ids,
            names: names.clone(),
        })
    })
}

pub fn annotation() -> impl Strategy<Value = Annotation> {
    (any::<u16>(), label(), btree_map(label(), text(), 0..3))
        .prop_map(|(instance_id, label, attributes)| Annotation { instance_id, label, attributes })
}

pub fn rgbd_frame() -> impl Strategy<Value = RgbdFrame> {
    (intrinsics(), robot_id(), any::<u64>(), finite(), pose3(), pose3()).prop_flat_map(
        |(intrinsics, robot_id, seq, stamp, camera_to_base, base_in_world)| {
            let (w, h) = (intrinsics.width, intrinsics.height);
            let header =
                FrameHeader { robot_id, seq, stamp, intrinsics, camera_to_base, base_in_world };
            (
                Just(header),
                color(w, h),
                depth(w, h),
                proptest::option::of(labels(w, h)),
                vec(annotation(), 0..3),
            )
                .prop_map(|(header, color, depth, labels, annotations)| RgbdFrame {
                    header,
                    color,
                    depth,
                    labels,
                    annotations,
                })
        },
    )
}

pub fn keyframe() -> impl Strategy<Value = KeyframeRequest> {
    (
        robot_id(),
        any::<u64>(),
        finite(),
        (1u16..4096, 1u16..4096, vec(any::<u8>(), 0..64)),
        vec(label(), 0..4),
        vec(annotation(), 0..3),
        vec(text(), 0..3),
    )
        .prop_map(
            |(robot_id, seq, stamp, (w, h, filler), previous_labels, annotations, sign_texts)| {
                KeyframeRequest {
                    robot_id,
                    seq,
                    stamp,
                    jpeg: jpeg_bytes(w, h, &filler),
                    previous_labels,
                    annotations,
                    sign_texts,
                }
            },
        )
}

pub fn costmap() -> impl Strategy<Value = CostMapMsg> {
    (1u32..20, 1u32..20).prop_flat_map(|(width, height)| {
        (
            robot_id(),
            finite(),
            1e-4..10.0f64,
            finite(),
            finite(),
            pose2(),
            vec(-1i8..=100, (width * height) as usize),
        )
            .prop_map(
                move |(robot_id, stamp, resolution, origin_x, origin_y, robot_pose, data)| {
                    CostMapMsg {
                        robot_id,
                        stamp,
                        width,
                        height,
                        resolution,
                        origin_x,
                        origin_y,
                        robot_pose,
                        data,
                    }
                },
            )
    })
}

pub fn velocity() -> impl Strategy<Value = VelocityCommand> {
    (finite(), finite(), finite(), finite()).prop_map(|(stamp, linear_x, linear_y, angular_z)| {
        VelocityCommand { stamp, linear_x, linear_y, angular_z }
    })
}

pub fn hazard_report() -> impl Strategy<Value = HazardReport> {
    (
        (text(), any::<u64>(), finite(), text(), vec(label(), 0..4), text()),
        vec((label(), 1u8..=3, text(), proptest::option::of(0.0f32..=5.0)), 0..4),
        (text(), btree_map(label(), text(), 0..3), btree_map(label(), non_negative(), 0..3)),
    )
        .prop_map(
            |(
                (robot_id, keyframe_seq, stamp, description, object_list, hazard_reasoning),
                hazards,
                (source, models, latency_ms),
            )| HazardReport {
                robot_id,
                keyframe_seq,
                stamp,
                description,
                object_list,
                hazard_reasoning,
                hazards: hazards
                    .into_iter()
                    .map(|(label, anxiety, reasoning, reach_m)| Hazard {
                        label,
                        anxiety,
                        reasoning,
                        reach_m,
                    })
                    .collect(),
                source,
                models,
                latency_ms,
            },
        )
}

pub fn cloud_link() -> impl Strategy<Value = CloudLink> {
    prop_oneof![Just(CloudLink::Up), Just(CloudLink::Down), Just(CloudLink::Unknown)]
}

pub fn edge_status() -> impl Strategy<Value = EdgeStatus> {
    (
        (robot_id(), finite(), non_negative(), non_negative()),
        btree_map(label(), non_negative(), 0..4),
        (cloud_link(), proptest::option::of(non_negative()), proptest::option::of(any::<u64>())),
        (any::<bool>(), btree_map(label(), any::<u64>(), 0..4)),
        proptest::option::of(map_summary()),
    )
        .prop_map(
            |(
                (robot_id, stamp, frame_rate_hz, costmap_rate_hz),
                stage_ms,
                (cloud_link, report_age_s, report_keyframe_seq),
                (report_stale, counters),
                map,
            )| EdgeStatus {
                robot_id,
                stamp,
                frame_rate_hz,
                costmap_rate_hz,
                stage_ms,
                cloud_link,
                report_age_s,
                report_keyframe_seq,
                report_stale,
                counters,
                map,
            },
        )
}

pub fn map_summary() -> impl Strategy<Value = MapSummary> {
    (
        (64u32..2000, 64u32..2000, 0.001f64..10.0, finite(), finite()),
        [0u64..1000, 0u64..1000, 0u64..1000, 0u64..1000],
        (any::<u64>(), 0u64..1000),
    )
        .prop_map(
            |((width, height, resolution, origin_x, origin_y), by_level, (digest, obstacle))| {
                MapSummary {
                    width,
                    height,
                    resolution,
                    origin_x,
                    origin_y,
                    hazard_cells: by_level.iter().sum(),
                    hazard_cells_by_level: by_level,
                    hazard_digest: digest,
                    obstacle_cells: obstacle,
                    remembered_hazard_cells: digest >> 40,
                    forgotten_hazard_cells: digest & 0xff,
                }
            },
        )
}

pub fn active_hazards() -> impl Strategy<Value = ActiveHazards> {
    (
        robot_id(),
        finite(),
        proptest::option::of(hazard_report()),
        proptest::option::of(non_negative()),
        any::<bool>(),
    )
        .prop_map(|(robot_id, stamp, report, report_age_s, stale)| ActiveHazards {
            robot_id,
            stamp,
            report,
            report_age_s,
            stale,
        })
}

pub fn goal() -> impl Strategy<Value = Goal> {
    (finite(), finite(), proptest::option::of(finite())).prop_map(|(x, y, yaw)| Goal { x, y, yaw })
}
