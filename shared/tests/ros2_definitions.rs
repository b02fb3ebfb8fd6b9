//! The `.msg` parser, ROS 2 name validation and time stamps: arbitrary definition text
//! never panics, failures name the type and line, and names follow rmw's rules.

use lac_shared::ros2::msg_spec::{BaseType, Multiplicity, Primitive, parse_definition};
use lac_shared::ros2::msgs::builtin_interfaces::Time;
use lac_shared::ros2::schema::{Schema, embedded_schema};
use lac_shared::ros2::topic_names::{resolve_topic, validate_node_name, validate_topic};
use proptest::prelude::*;

#[test]
fn fields_types_and_bounds() {
    let spec = parse_definition(
        "pkg/msg/T",
        "# c\nint32 A=1\nstring NAME = \"x # y\"\nfloat64[9] k\nuint8[] data # bytes\n\
         string<=3[<=2] s\nHeader header\nOther o\ngeometry_msgs/Point p 0\nchar c\n",
    )
    .unwrap();
    let fields: Vec<(&str, &BaseType, Multiplicity)> =
        spec.fields.iter().map(|f| (f.name.as_str(), &f.base, f.multiplicity)).collect();
    assert_eq!(
        fields,
        vec![
            ("k", &BaseType::Primitive(Primitive::Float64), Multiplicity::Array(9)),
            ("data", &BaseType::Primitive(Primitive::UInt8), Multiplicity::Sequence),
            ("s", &BaseType::String { bound: Some(3) }, Multiplicity::BoundedSequence(2)),
            ("header", &BaseType::Nested("std_msgs/msg/Header".into()), Multiplicity::Single),
            ("o", &BaseType::Nested("pkg/msg/Other".into()), Multiplicity::Single),
            ("p", &BaseType::Nested("geometry_msgs/msg/Point".into()), Multiplicity::Single),
            ("c", &BaseType::Primitive(Primitive::UInt8), Multiplicity::Single),
        ]
    );
}

#[test]
fn errors_name_type_and_line() {
    let err = parse_definition("pkg/msg/T", "int32 a\nfloat64[x] b\n").unwrap_err();
    assert_eq!((err.type_name.as_str(), err.line), ("pkg/msg/T", 2));
    assert!(parse_definition("pkg/msg/T", "wstring w\n").is_err());
    assert!(parse_definition("pkg/msg/T", "int32 Bad\n").is_err());
    assert!(parse_definition("pkg/msg/T", "int32\n").is_err());
    let missing = Schema::from_definitions([("pkg/msg/T", "Other o\n")]).unwrap_err();
    assert!(missing.reason.contains("pkg/msg/Other"), "{missing}");
}

#[test]
fn every_embedded_definition_parses() {
    let schema = embedded_schema().unwrap();
    assert_eq!(schema.type_names().count(), lac_shared::ros2::definitions::DEFINITIONS.len());
    let marker = schema.get("visualization_msgs/msg/Marker").unwrap();
    assert_eq!(marker.fields.len(), 19, "Jazzy's Marker has 19 fields");
}

#[test]
fn ros_names() {
    for good in ["/camera/color/image_raw", "cmd_vel", "/a_b/c1", "/tf"] {
        assert!(validate_topic(good).is_ok(), "{good}");
    }
    for bad in ["", "/", "//a", "/a/", "/1a", "/a-b", "/a b", "/a/*", "~/x"] {
        assert!(validate_topic(bad).is_err(), "{bad}");
    }
    assert!(validate_node_name("lac_edge").is_ok());
    assert!(validate_node_name("lac/edge").is_err());
    assert_eq!(resolve_topic("/", "tf").unwrap(), "/tf");
    assert_eq!(resolve_topic("/r1", "tf").unwrap(), "/r1/tf");
    assert_eq!(resolve_topic("/r1", "/tf").unwrap(), "/tf");
    assert!(resolve_topic("r1", "tf").is_err());
}

#[test]
fn time_from_seconds() {
    assert_eq!(Time::from_seconds(1.5), Time { sec: 1, nanosec: 500_000_000 });
    assert_eq!(Time::from_seconds(-1.25), Time { sec: -2, nanosec: 750_000_000 });
    assert_eq!(Time::from_seconds(f64::NAN), Time::default());
    assert_eq!(Time::from_seconds(1e12).sec, i32::MAX);
    assert!((Time { sec: 3, nanosec: 250_000_000 }.as_seconds() - 3.25).abs() < 1e-12);
}

proptest! {
    #[test]
    fn parser_never_panics(text in "\\PC{0,300}", lines in proptest::collection::vec("[a-zA-Z0-9_/\\[\\]<=# \"]{0,24}", 0..12)) {
        let _ = parse_definition("pkg/msg/T", &text);
        let joined = lines.join("\n");
        let _ = parse_definition("pkg/msg/T", &joined);
        let _ = Schema::from_definitions([("pkg/msg/T", joined.as_str())]);
    }

    #[test]
    fn time_round_trips(sec in -1_000_000i32..1_000_000, nanosec in 0u32..1_000_000_000) {
        let t = Time { sec, nanosec };
        let back = Time::from_seconds(t.as_seconds());
        let error = (i64::from(back.sec) - i64::from(sec)) * 1_000_000_000
            + i64::from(back.nanosec) - i64::from(nanosec);
        prop_assert!(error.abs() <= 1_000, "{t:?} -> {back:?}");
    }
}
