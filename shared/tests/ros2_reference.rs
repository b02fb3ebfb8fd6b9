//! The ROS 2 layer against an independent implementation: rosbags (ROS 2 Jazzy type
//! store) computes the RIHS01 hash of every embedded type and serialises and
//! deserialises a sample of every message type; eclipse-zenoh's serializer writes the
//! rmw_zenoh attachment. Both directions must agree byte for byte.
//!
//! Needs the project venv (`$LAC_VENV`, default `.venv`, made by scripts/setup-python.sh).

use std::fmt::Debug;
use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Stdio};

use lac_shared::ros2::definitions::DEFINITIONS;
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
use lac_shared::ros2::rmw_zenoh::Attachment;
use lac_shared::ros2::{RosMessage, decode, encode, type_hash};
use serde_json::{Value, json};

fn python() -> PathBuf {
    lac_tests::venv_python("rosbags and eclipse-zenoh")
}

fn reference(request: &Value) -> Value {
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/python/ros2_reference.py");
    let mut child = Command::new(python())
        .arg(script)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start the reference script");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(request.to_string().as_bytes())
        .expect("write the request");
    let out = child.wait_with_output().expect("run the reference script");
    assert!(
        out.status.success(),
        "reference script failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("reply is JSON")
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn unhex(text: &str) -> Vec<u8> {
    (0..text.len()).step_by(2).map(|i| u8::from_str_radix(&text[i..i + 2], 16).unwrap()).collect()
}

/// Checks one thing the reference produced against the sample.
type Check<T> = Box<dyn Fn(&T) -> Result<(), String>>;

/// One sample: its JSON value, our encoding and checks of what the reference produced.
struct Case {
    type_name: &'static str,
    value: Value,
    ours: Vec<u8>,
    decodes_to_sample: Check<[u8]>,
    json_is_sample: Check<Value>,
}

fn case<T: RosMessage + PartialEq + Debug + Clone + 'static>(msg: T) -> Case {
    let value = serde_json::to_value(&msg).expect("sample to JSON");
    let ours = encode(&msg).expect("encode sample");
    let (a, b) = (msg.clone(), msg);
    Case {
        type_name: T::TYPE_NAME,
        value,
        ours,
        decodes_to_sample: Box::new(move |bytes| match decode::<T>(bytes) {
            Ok(got) if got == a => Ok(()),
            Ok(got) => Err(format!("decoded {got:?}")),
            Err(e) => Err(e.to_string()),
        }),
        json_is_sample: Box::new(move |value| match serde_json::from_value::<T>(value.clone()) {
            Ok(got) if got == b => Ok(()),
            Ok(got) => Err(format!("reference decoded {got:?}")),
            Err(e) => Err(format!("reference JSON {value}: {e}")),
        }),
    }
}

fn header(sec: i32, frame: &str) -> Header {
    Header { stamp: Time { sec, nanosec: 123_456_789 }, frame_id: frame.to_owned() }
}

fn quat(x: f64, y: f64, z: f64, w: f64) -> Quaternion {
    Quaternion { x, y, z, w }
}

fn pose(i: f64) -> Pose {
    Pose {
        position: Point { x: 1.5 * i, y: -2.25 * i, z: 0.125 },
        orientation: quat(0.0, 0.0, (0.3 * i).sin(), (0.3 * i).cos()),
    }
}

fn transform_stamped(i: i32, parent: &str, child: &str) -> TransformStamped {
    TransformStamped {
        header: header(i, parent),
        child_frame_id: child.to_owned(),
        transform: Transform {
            translation: Vector3 { x: f64::from(i), y: 0.5, z: -1.0e-3 },
            rotation: quat(0.5, -0.5, 0.5, 0.5),
        },
    }
}

fn color(r: f32, g: f32, b: f32, a: f32) -> ColorRGBA {
    ColorRGBA { r, g, b, a }
}

fn covariance(scale: f64) -> [f64; 36] {
    std::array::from_fn(|i| i as f64 * scale)
}

fn marker(id: i32, text: &str) -> Marker {
    Marker {
        header: header(id, "map"),
        ns: "hazards".to_owned(),
        id,
        marker_type: Marker::LINE_STRIP,
        action: Marker::ADD,
        pose: pose(f64::from(id)),
        scale: Vector3 { x: 0.05, y: 0.0, z: 0.3 },
        color: color(1.0, 0.25, 0.1, 0.8),
        lifetime: Duration { sec: 2, nanosec: 500_000_000 },
        frame_locked: id % 2 == 0,
        points: (0..id + 2)
            .map(|k| Point { x: f64::from(k), y: f64::from(k * k), z: 0.0 })
            .collect(),
        colors: (0..id + 1).map(|k| color(0.1 * k as f32, 0.5, 0.75, 1.0)).collect(),
        texture_resource: String::new(),
        texture: CompressedImage {
            header: header(0, ""),
            format: "png".into(),
            data: vec![9, 8, 7],
        },
        uv_coordinates: vec![UVCoordinate { u: 0.25, v: 0.75 }],
        text: text.to_owned(),
        mesh_resource: "package://lac/mesh.stl".to_owned(),
        mesh_file: MeshFile { filename: "m.stl".into(), data: vec![1, 2, 3, 4, 5] },
        mesh_use_embedded_materials: true,
    }
}

fn samples() -> Vec<Case> {
    let camera_info = CameraInfo {
        header: header(7, "camera_color_optical_frame"),
        height: 480,
        width: 640,
        distortion_model: "plumb_bob".to_owned(),
        d: vec![0.1, -0.25, 0.001, 0.0005, 0.0],
        k: [615.0, 0.0, 320.5, 0.0, 615.5, 240.25, 0.0, 0.0, 1.0],
        r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        p: [615.0, 0.0, 320.5, 0.0, 0.0, 615.5, 240.25, 0.0, 0.0, 0.0, 1.0, 0.0],
        binning_x: 1,
        binning_y: 2,
        roi: RegionOfInterest { x_offset: 3, y_offset: 4, height: 5, width: 6, do_rectify: true },
    };
    let grid = OccupancyGrid {
        header: header(12, "odom"),
        info: MapMetaData {
            map_load_time: Time { sec: 11, nanosec: 5 },
            resolution: 0.05,
            width: 5,
            height: 4,
            origin: pose(-3.0),
        },
        data: (0..20).map(|i| if i % 7 == 0 { -1 } else { (i * 5) as i8 }).collect(),
    };
    vec![
        case(Time { sec: -5, nanosec: 999_999_999 }),
        case(Duration { sec: 3, nanosec: 7 }),
        case(header(1, "base_link")),
        case(StringMsg { data: "café ✓ hazard".to_owned() }),
        case(StringMsg { data: String::new() }),
        case(color(0.1, 0.2, 0.3, 1.0)),
        case(Image {
            header: header(2, "camera_color_optical_frame"),
            height: 3,
            width: 4,
            encoding: "rgb8".to_owned(),
            is_bigendian: 0,
            step: 12,
            data: (0..36).map(|i| (i * 7) as u8).collect(),
        }),
        case(Image {
            header: header(2, "camera_depth_optical_frame"),
            height: 2,
            width: 3,
            encoding: "16UC1".to_owned(),
            is_bigendian: 1,
            step: 6,
            data: (0..12).map(|i| (255 - i) as u8).collect(),
        }),
        case(CompressedImage {
            header: header(3, "cam"),
            format: "jpeg".to_owned(),
            data: vec![0xff, 0xd8, 0xff, 0xe0, 0, 16, 0x4a],
        }),
        case(RegionOfInterest { x_offset: 1, y_offset: 2, height: 3, width: 4, do_rectify: false }),
        case(camera_info.clone()),
        // An empty float64 sequence right before the 8-byte-aligned `k`.
        case(CameraInfo { d: Vec::new(), distortion_model: String::new(), ..camera_info }),
        case(Vector3 { x: 1.0, y: -2.0, z: 3.5 }),
        case(Point { x: 0.1, y: 0.2, z: 0.3 }),
        case(quat(0.0, 0.0, std::f64::consts::FRAC_1_SQRT_2, std::f64::consts::FRAC_1_SQRT_2)),
        case(pose(1.0)),
        case(PoseStamped { header: header(4, "map"), pose: pose(2.0) }),
        case(Transform {
            translation: Vector3 { x: 1.0, y: 2.0, z: 3.0 },
            rotation: quat(0.0, 0.0, 0.0, 1.0),
        }),
        case(transform_stamped(5, "odom", "base_link")),
        case(Twist {
            linear: Vector3 { x: 0.3, y: 0.0, z: 0.0 },
            angular: Vector3 { x: 0.0, y: 0.0, z: -0.4 },
        }),
        case(TwistStamped {
            header: header(6, "base_link"),
            twist: Twist {
                linear: Vector3 { x: 0.2, y: 0.1, z: 0.0 },
                angular: Vector3::default(),
            },
        }),
        case(PoseWithCovariance { pose: pose(3.0), covariance: covariance(0.5) }),
        case(TwistWithCovariance { twist: Twist::default(), covariance: covariance(-0.25) }),
        case(TFMessage {
            transforms: vec![
                transform_stamped(1, "map", "odom"),
                transform_stamped(2, "odom", "base_link"),
                transform_stamped(3, "base_link", "camera_color_optical_frame"),
            ],
        }),
        case(TFMessage::default()),
        case(grid.info),
        case(grid),
        case(Path {
            header: header(8, "map"),
            poses: (0..3)
                .map(|i| PoseStamped { header: header(i, "map"), pose: pose(f64::from(i)) })
                .collect(),
        }),
        case(Odometry {
            header: header(9, "odom"),
            child_frame_id: "base_link".to_owned(),
            pose: PoseWithCovariance { pose: pose(4.0), covariance: covariance(0.01) },
            twist: TwistWithCovariance {
                twist: Twist {
                    linear: Vector3 { x: 0.5, y: 0.0, z: 0.0 },
                    angular: Vector3::default(),
                },
                covariance: covariance(0.02),
            },
        }),
        case(UVCoordinate { u: 0.5, v: 0.125 }),
        case(MeshFile { filename: "a".into(), data: vec![] }),
        case(marker(1, "wet floor (anxiety 3)")),
        case(MarkerArray { markers: vec![marker(0, "a"), marker(3, "stairs: anxiety 2")] }),
        case(MarkerArray::default()),
    ]
}

#[test]
fn every_type_hash_matches_rosbags() {
    let names: Vec<&str> = DEFINITIONS.iter().map(|(name, _)| *name).collect();
    let reply = reference(&json!({ "hashes": names }));
    for name in names {
        let expected = reply["hashes"][name].as_str().expect("reference hash");
        assert_eq!(type_hash(name).expect("our hash"), expected, "{name}");
    }
}

#[test]
fn samples_cover_every_message_type() {
    let covered: std::collections::BTreeSet<&str> = samples().iter().map(|c| c.type_name).collect();
    for (name, _) in DEFINITIONS {
        assert!(covered.contains(name), "no sample of {name}");
    }
}

#[test]
fn our_cdr_is_byte_identical_to_rosbags_and_decodes_its_bytes() {
    let cases = samples();
    let request: Vec<Value> =
        cases.iter().map(|c| json!({ "type": c.type_name, "value": c.value })).collect();
    let reply = reference(&json!({ "serialize": request }));
    for (case, theirs) in cases.iter().zip(reply["serialize"].as_array().expect("list")) {
        let theirs = unhex(theirs.as_str().expect("hex"));
        assert_eq!(hex(&case.ours), hex(&theirs), "{}: our bytes vs rosbags'", case.type_name);
        (case.decodes_to_sample)(&theirs).unwrap_or_else(|e| panic!("{}: {e}", case.type_name));
    }
}

#[test]
fn rosbags_decodes_our_bytes_to_the_sample() {
    let cases = samples();
    let request: Vec<Value> =
        cases.iter().map(|c| json!({ "type": c.type_name, "hex": hex(&c.ours) })).collect();
    let reply = reference(&json!({ "deserialize": request }));
    for (case, value) in cases.iter().zip(reply["deserialize"].as_array().expect("list")) {
        (case.json_is_sample)(value).unwrap_or_else(|e| panic!("{}: {e}", case.type_name));
    }
}

#[test]
fn big_endian_cdr_from_rosbags_decodes() {
    let cases = samples();
    let request: Vec<Value> = cases
        .iter()
        .map(|c| json!({ "type": c.type_name, "value": c.value, "little_endian": false }))
        .collect();
    let reply = reference(&json!({ "serialize": request }));
    for (case, theirs) in cases.iter().zip(reply["serialize"].as_array().expect("list")) {
        let theirs = unhex(theirs.as_str().expect("hex"));
        assert_eq!(&theirs[..2], &[0, 0], "{}: big-endian header", case.type_name);
        (case.decodes_to_sample)(&theirs).unwrap_or_else(|e| panic!("{}: {e}", case.type_name));
    }
}

#[test]
fn attachment_matches_zenoh_ext_serialization() {
    let samples = [
        Attachment {
            sequence_number: 1,
            source_timestamp: 1_734_000_000_123_456_789,
            source_gid: std::array::from_fn(|i| i as u8),
        },
        Attachment { sequence_number: i64::MAX, source_timestamp: -1, source_gid: [0xff; 16] },
    ];
    let request: Vec<Value> = samples
        .iter()
        .map(|a| {
            json!({
                "sequence_number": a.sequence_number,
                "source_timestamp": a.source_timestamp,
                "gid": a.source_gid.to_vec(),
            })
        })
        .collect();
    let reply = reference(&json!({ "attachments": request }));
    for (ours, theirs) in samples.iter().zip(reply["attachments"].as_array().expect("list")) {
        let theirs = unhex(theirs.as_str().expect("hex"));
        assert_eq!(hex(&ours.encode()), hex(&theirs));
        assert_eq!(Attachment::decode(&theirs), Ok(*ours));
    }
}

/// Definitions exercising what the embedded types do not: bounded strings and
/// sequences, fixed arrays of messages and strings, `byte`, an empty message, defaults
/// and constants. (`char` is left out: rosbags hashes it as its own type id, rosidl as
/// `uint8`.)
const CUSTOM: &[(&str, &str)] = &[
    (
        "lac_test/msg/Bounded",
        "int32 LIMIT=4\nstring<=8 name \"abc\"\nint32[<=4] few\nlac_test/Inner[3] inner\n\
         byte b\nfloat32[] f\nEmpty nothing\nuint64[2] pair [1, 2]\n",
    ),
    ("lac_test/msg/Inner", "# comment\nbool flag\nstring[] names\nstring<=5[2] short_names\n"),
    ("lac_test/msg/Empty", "# no fields\n"),
];

#[test]
fn custom_definition_hashes_match_rosbags() {
    use lac_shared::ros2::schema::Schema;
    use lac_shared::ros2::type_hash::type_hash_in;

    let schema = Schema::from_definitions(CUSTOM.iter().copied()).expect("custom definitions");
    let types: serde_json::Map<String, Value> =
        CUSTOM.iter().map(|(name, text)| (name.to_string(), json!(text))).collect();
    let request: Vec<Value> =
        CUSTOM.iter().map(|(name, _)| json!({ "types": types, "hash": name })).collect();
    let reply = reference(&json!({ "custom_hashes": request }));
    for ((name, _), theirs) in CUSTOM.iter().zip(reply["custom_hashes"].as_array().expect("list")) {
        assert_eq!(
            type_hash_in(&schema, name).expect("our hash"),
            theirs.as_str().unwrap(),
            "{name}"
        );
    }
}
