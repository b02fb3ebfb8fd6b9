//! CDR decoding of ROS 2 messages is total and bounded: arbitrary or corrupted bytes are
//! errors naming the message type, never panics, and a length field larger than the
//! bytes left (a 4 GB `data`) is rejected before anything is allocated. Round trips hold
//! for generated messages.

use lac_shared::ros2::msgs::builtin_interfaces::{Duration, Time};
use lac_shared::ros2::msgs::geometry_msgs::{
    Point, Pose, PoseStamped, PoseWithCovariance, Quaternion, Transform, TransformStamped, Twist,
    TwistStamped, TwistWithCovariance, Vector3,
};
use lac_shared::ros2::msgs::nav_msgs::{MapMetaData, OccupancyGrid, Odometry, Path};
use lac_shared::ros2::msgs::sensor_msgs::{CameraInfo, CompressedImage, Image, RegionOfInterest};
use lac_shared::ros2::msgs::std_msgs::{ColorRGBA, Header, StringMsg};
use lac_shared::ros2::msgs::tf2_msgs::TFMessage;
use lac_shared::ros2::msgs::visualization_msgs::{Marker, MarkerArray, MeshFile, UVCoordinate};
use lac_shared::ros2::{decode, encode};
use proptest::prelude::*;

/// Decodes `bytes` as every message type; only the absence of panics matters.
fn decode_as_every_type(bytes: &[u8]) {
    macro_rules! all {
        ($($t:ty),* $(,)?) => { $( let _ = decode::<$t>(bytes); )* };
    }
    all!(
        Time,
        Duration,
        Header,
        StringMsg,
        ColorRGBA,
        Image,
        CompressedImage,
        RegionOfInterest,
        CameraInfo,
        Vector3,
        Point,
        Quaternion,
        Pose,
        PoseStamped,
        Transform,
        TransformStamped,
        Twist,
        TwistStamped,
        PoseWithCovariance,
        TwistWithCovariance,
        TFMessage,
        MapMetaData,
        OccupancyGrid,
        Path,
        Odometry,
        UVCoordinate,
        MeshFile,
        Marker,
        MarkerArray,
    );
}

fn finite() -> impl Strategy<Value = f64> {
    -1.0e6..1.0e6f64
}

fn text() -> impl Strategy<Value = String> {
    "\\PC{0,12}"
}

prop_compose! {
    fn header()(sec in any::<i32>(), nanosec in 0u32..1_000_000_000, frame_id in text()) -> Header {
        Header { stamp: Time { sec, nanosec }, frame_id }
    }
}

prop_compose! {
    fn pose()(p in (finite(), finite(), finite()), q in (finite(), finite(), finite(), finite())) -> Pose {
        Pose {
            position: Point { x: p.0, y: p.1, z: p.2 },
            orientation: Quaternion { x: q.0, y: q.1, z: q.2, w: q.3 },
        }
    }
}

prop_compose! {
    fn transform_stamped()(header in header(), child in text(), t in (finite(), finite(), finite()), pose in pose())
        -> TransformStamped {
        TransformStamped {
            header,
            child_frame_id: child,
            transform: Transform { translation: Vector3 { x: t.0, y: t.1, z: t.2 }, rotation: pose.orientation },
        }
    }
}

prop_compose! {
    fn image()(header in header(), encoding in text(), width in 0u32..9, height in 0u32..9,
               big in 0u8..2, data in proptest::collection::vec(any::<u8>(), 0..300)) -> Image {
        Image { header, height, width, encoding, is_bigendian: big, step: width * 3, data }
    }
}

prop_compose! {
    fn camera_info()(header in header(), model in text(),
                     d in proptest::collection::vec(finite(), 0..8),
                     k in proptest::array::uniform9(finite()), p in proptest::array::uniform12(finite()),
                     roi in (any::<u32>(), any::<u32>(), any::<bool>())) -> CameraInfo {
        CameraInfo {
            header, height: roi.0, width: roi.1, distortion_model: model, d, k, r: k, p,
            binning_x: 1, binning_y: 0,
            roi: RegionOfInterest { x_offset: roi.1, y_offset: 0, height: 1, width: 2, do_rectify: roi.2 },
        }
    }
}

prop_compose! {
    fn grid()(header in header(), resolution in 0.01f32..1.0, width in 0u32..20, height in 0u32..20,
              origin in pose(), data in proptest::collection::vec(-1i8..=100, 0..400)) -> OccupancyGrid {
        OccupancyGrid {
            header,
            info: MapMetaData { map_load_time: Time::default(), resolution, width, height, origin },
            data,
        }
    }
}

prop_compose! {
    fn marker()(header in header(), ns in text(), id in any::<i32>(), pose in pose(), text in text(),
                points in proptest::collection::vec((finite(), finite()), 0..6),
                colors in proptest::collection::vec((0.0f32..1.0, 0.0f32..1.0), 0..6),
                locked in any::<bool>()) -> Marker {
        Marker {
            header, ns, id, marker_type: Marker::TEXT_VIEW_FACING, action: Marker::ADD, pose,
            scale: Vector3 { x: 1.0, y: 1.0, z: 1.0 },
            color: ColorRGBA { r: 1.0, g: 0.0, b: 0.0, a: 1.0 },
            lifetime: Duration::default(), frame_locked: locked,
            points: points.into_iter().map(|(x, y)| Point { x, y, z: 0.0 }).collect(),
            colors: colors.into_iter().map(|(r, g)| ColorRGBA { r, g, b: 0.5, a: 1.0 }).collect(),
            text,
            uv_coordinates: vec![UVCoordinate { u: 0.0, v: 1.0 }],
            ..Marker::default()
        }
    }
}

prop_compose! {
    fn odometry()(header in header(), child in text(), pose in pose(), c in finite()) -> Odometry {
        Odometry {
            header,
            child_frame_id: child,
            pose: PoseWithCovariance { pose, covariance: [c; 36] },
            twist: TwistWithCovariance { twist: Twist::default(), covariance: std::array::from_fn(|i| i as f64 * c) },
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn round_trips(image in image(), info in camera_info(), grid in grid(),
                   tf in proptest::collection::vec(transform_stamped(), 0..5),
                   markers in proptest::collection::vec(marker(), 0..4), odom in odometry(),
                   goal_header in header(), goal in pose(), s in text()) {
        prop_assert_eq!(decode::<Image>(&encode(&image).unwrap()).unwrap(), image);
        prop_assert_eq!(decode::<CameraInfo>(&encode(&info).unwrap()).unwrap(), info);
        prop_assert_eq!(decode::<OccupancyGrid>(&encode(&grid).unwrap()).unwrap(), grid);
        let tf = TFMessage { transforms: tf };
        prop_assert_eq!(decode::<TFMessage>(&encode(&tf).unwrap()).unwrap(), tf);
        let markers = MarkerArray { markers };
        prop_assert_eq!(decode::<MarkerArray>(&encode(&markers).unwrap()).unwrap(), markers);
        prop_assert_eq!(decode::<Odometry>(&encode(&odom).unwrap()).unwrap(), odom);
        let goal = PoseStamped { header: goal_header.clone(), pose: goal };
        prop_assert_eq!(decode::<PoseStamped>(&encode(&goal).unwrap()).unwrap(), goal.clone());
        let path = Path { header: goal_header, poses: vec![goal.clone(), goal] };
        prop_assert_eq!(decode::<Path>(&encode(&path).unwrap()).unwrap(), path);
        let s = StringMsg { data: s };
        prop_assert_eq!(decode::<StringMsg>(&encode(&s).unwrap()).unwrap(), s);
        let cmd = TwistStamped::default();
        prop_assert_eq!(decode::<TwistStamped>(&encode(&cmd).unwrap()).unwrap(), cmd);
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        decode_as_every_type(&bytes);
        let mut with_header = vec![0, 1, 0, 0];
        with_header.extend_from_slice(&bytes);
        decode_as_every_type(&with_header);
    }

    #[test]
    fn corrupted_messages_never_panic(markers in proptest::collection::vec(marker(), 1..3),
                                      flips in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8),
                                      cut in any::<prop::sample::Index>()) {
        let mut bytes = encode(&MarkerArray { markers }).unwrap();
        for (at, value) in flips {
            let i = at.index(bytes.len());
            bytes[i] = value;
        }
        decode_as_every_type(&bytes);
        decode_as_every_type(&bytes[..cut.index(bytes.len())]);
    }
}

#[test]
fn a_4gb_data_length_is_an_error_naming_the_type_and_field() {
    let image = Image { encoding: "rgb8".into(), data: vec![1, 2, 3], ..Image::default() };
    let mut bytes = encode(&image).unwrap();
    let at = bytes.len() - 3 - 4;
    bytes[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
    let err = decode::<Image>(&bytes).unwrap_err();
    assert_eq!(err.type_name, "sensor_msgs/msg/Image");
    assert!(err.reason.starts_with("data: "), "{err}");
    assert!(err.to_string().contains("4294967295"), "{err}");
}

#[test]
fn a_huge_string_length_is_an_error_naming_the_field() {
    let header = Header { frame_id: "map".into(), ..Header::default() };
    let mut bytes = encode(&PoseStamped { header, pose: Pose::default() }).unwrap();
    // Header: 4-byte encapsulation, sec, nanosec, then the frame_id length.
    bytes[12..16].copy_from_slice(&0xFFFF_FFF0u32.to_le_bytes());
    let err = decode::<PoseStamped>(&bytes).unwrap_err();
    assert_eq!(err.type_name, "geometry_msgs/msg/PoseStamped");
    assert!(err.reason.starts_with("header.frame_id: string length 4294967280"), "{err}");
}

#[test]
fn a_huge_sequence_of_messages_is_an_error() {
    let mut bytes = vec![0, 1, 0, 0];
    bytes.extend_from_slice(&0x7FFF_FFFFu32.to_le_bytes());
    bytes.extend_from_slice(&[0; 16]);
    let err = decode::<MarkerArray>(&bytes).unwrap_err();
    assert!(err.to_string().starts_with("visualization_msgs/msg/MarkerArray: markers: "), "{err}");
}

#[test]
fn encapsulation_and_trailing_bytes_are_checked() {
    let bytes = encode(&Vector3 { x: 1.0, y: 2.0, z: 3.0 }).unwrap();
    assert_eq!(&bytes[..4], &[0, 1, 0, 0]);
    assert_eq!(bytes.len(), 4 + 24);
    let mut padded = bytes.clone();
    padded.extend_from_slice(&[0, 0, 0]);
    assert!(decode::<Vector3>(&padded).is_ok(), "DDS padding up to 3 bytes is accepted");
    padded.push(0);
    assert!(decode::<Vector3>(&padded).unwrap_err().reason.contains("4 bytes after the end"));
    let mut pl_cdr = bytes.clone();
    pl_cdr[1] = 3;
    assert!(decode::<Vector3>(&pl_cdr).unwrap_err().reason.contains("not plain CDR"));
    assert!(decode::<Vector3>(&bytes[..2]).is_err());
    assert!(decode::<Vector3>(&bytes[..20]).is_err());
    let mut bad_bool = encode(&RegionOfInterest::default()).unwrap();
    bad_bool[4 + 16] = 2;
    assert!(decode::<RegionOfInterest>(&bad_bool).unwrap_err().reason.contains("do_rectify"));
}
