//! rmw_zenoh and zenoh-bridge-ros2dds key expressions and liveliness tokens against
//! literal examples worked out by hand from rmw_zenoh_cpp (Jazzy, 0.2.x):
//! - data keys: `TopicInfo::TopicInfo` in rmw_zenoh_cpp/src/detail/liveliness_utils.cpp
//!   (`<domain>/<strip_slashes(topic)>/<type>/<hash>`);
//! - tokens: `Entity::Entity` in the same file (parts joined by `/`, names through
//!   `mangle_name`, `/` -> `%`), QoS through `qos_to_keyexpr` with the defaults of
//!   rmw_zenoh_cpp/src/detail/qos.cpp (keep last 42, reliable, volatile, infinite times);
//! - bridge keys: the `namespace` option of zenoh-bridge-ros2dds's DEFAULT_CONFIG.json5.
//!
//! Type hashes in the literals are the values rosbags computes for ROS 2 Jazzy.

use lac_shared::ros2::msgs::geometry_msgs::Twist;
use lac_shared::ros2::msgs::nav_msgs::OccupancyGrid;
use lac_shared::ros2::msgs::sensor_msgs::Image;
use lac_shared::ros2::rmw_zenoh::qos::{Durability, History, Reliability, RmwDuration};
use lac_shared::ros2::rmw_zenoh::{
    EndpointKind, LivelinessToken, NodeIdentity, QosProfile, TopicIdentity, topic_key,
};
use lac_shared::ros2::{Convention, Ros2Naming, bridge_key, dds_type_name, type_hash};
use proptest::prelude::*;

const ZID: &str = "aac3178e146ba6f1fc6e6a4085e77f21";
const IMAGE_HASH: &str = "RIHS01_d31d41a9a4c4bc8eae9be757b0beed306564f7526c88ea6a4588fb9582527d47";
const GRID_HASH: &str = "RIHS01_8d348150c12913a31ee0ec170fbf25089e4745d17035792a1ba94d6f0bc0cfc7";
const TWIST_HASH: &str = "RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a";

fn edge_node(namespace: &str) -> NodeIdentity {
    NodeIdentity {
        domain_id: 0,
        zid: ZID.to_owned(),
        node_id: 0,
        enclave: "/".to_owned(),
        namespace: namespace.to_owned(),
        name: "lac_edge".to_owned(),
    }
}

#[test]
fn dds_type_names() {
    assert_eq!(dds_type_name("sensor_msgs/msg/Image").unwrap(), "sensor_msgs::msg::dds_::Image_");
    assert_eq!(dds_type_name("tf2_msgs/msg/TFMessage").unwrap(), "tf2_msgs::msg::dds_::TFMessage_");
    assert!(dds_type_name("sensor_msgs/Image").is_err());
}

#[test]
fn rmw_zenoh_data_keys() {
    assert_eq!(
        topic_key(0, "/camera/color/image_raw", "sensor_msgs::msg::dds_::Image_", IMAGE_HASH)
            .unwrap(),
        format!("0/camera/color/image_raw/sensor_msgs::msg::dds_::Image_/{IMAGE_HASH}")
    );
    let naming = Ros2Naming::default();
    assert_eq!(
        naming.data_key::<Image>("/camera/color/image_raw").unwrap(),
        format!("0/camera/color/image_raw/sensor_msgs::msg::dds_::Image_/{IMAGE_HASH}")
    );
    // A relative topic resolves under the namespace; an absolute one stays.
    let namespaced = Ros2Naming { domain_id: 7, namespace: "/robot1".into(), ..naming };
    assert_eq!(
        namespaced.data_key::<Twist>("cmd_vel").unwrap(),
        format!("7/robot1/cmd_vel/geometry_msgs::msg::dds_::Twist_/{TWIST_HASH}")
    );
    assert_eq!(
        namespaced.data_key::<Twist>("/cmd_vel").unwrap(),
        format!("7/cmd_vel/geometry_msgs::msg::dds_::Twist_/{TWIST_HASH}")
    );
    assert_eq!(type_hash("nav_msgs/msg/OccupancyGrid").unwrap(), GRID_HASH);
}

#[test]
fn bridge_keys() {
    assert_eq!(bridge_key("/", "/camera/color/image_raw").unwrap(), "camera/color/image_raw");
    assert_eq!(bridge_key("/bot1", "/cmd_vel").unwrap(), "bot1/cmd_vel");
    assert_eq!(bridge_key("/fleet/bot1", "tf").unwrap(), "fleet/bot1/tf");
    let naming =
        Ros2Naming { convention: Convention::Bridge, domain_id: 3, namespace: "/bot1".into() };
    assert_eq!(naming.data_key::<OccupancyGrid>("/lac/costmap").unwrap(), "bot1/lac/costmap");
    assert!(!naming.uses_rmw_metadata());
    assert!(bridge_key("/", "/bad//name").is_err());
    assert!(bridge_key("bot1", "/x").is_err(), "a namespace is absolute");
}

#[test]
fn qos_encodings() {
    assert_eq!(QosProfile::default().to_keyexpr(), "::,:,:,:,,");
    assert_eq!(QosProfile::keep_last(10).to_keyexpr(), "::,10:,:,:,,");
    assert_eq!(QosProfile::transient_local(1).to_keyexpr(), ":1:,1:,:,:,,");
    let sensor = QosProfile { reliability: Reliability::BestEffort, ..QosProfile::keep_last(5) };
    assert_eq!(sensor.to_keyexpr(), "2::,5:,:,:,,");
    let keep_all = QosProfile { history: History::KeepAll, ..QosProfile::default() };
    assert_eq!(keep_all.to_keyexpr(), "::2,:,:,:,,");
    let deadline =
        QosProfile { deadline: RmwDuration { sec: 1, nsec: 500 }, ..QosProfile::keep_last(10) };
    assert_eq!(deadline.to_keyexpr(), "::,10:1,500:,:,,");
    assert_eq!(QosProfile::from_keyexpr(":1:,1:,:,:,,"), Some(QosProfile::transient_local(1)));
    assert_eq!(
        QosProfile::from_keyexpr("::,:,:,:,,").map(|q| q.durability),
        Some(Durability::Volatile)
    );
    assert_eq!(QosProfile::from_keyexpr("::,10:,:,:"), None);
    assert_eq!(QosProfile::from_keyexpr("9::,10:,:,:,,"), None);
}

#[test]
fn node_tokens() {
    let token = LivelinessToken::node(edge_node("/"));
    let key = format!("@ros2_lv/0/{ZID}/0/0/NN/%/%/lac_edge");
    assert_eq!(token.to_keyexpr().unwrap(), key);
    assert_eq!(LivelinessToken::parse(&key).unwrap(), token);
    assert_eq!(
        LivelinessToken::node(edge_node("/robot1/front")).to_keyexpr().unwrap(),
        format!("@ros2_lv/0/{ZID}/0/0/NN/%/%robot1%front/lac_edge")
    );
}

#[test]
fn publisher_and_subscription_tokens() {
    let costmap = LivelinessToken::endpoint(
        edge_node("/"),
        3,
        EndpointKind::Publisher,
        TopicIdentity {
            topic: "/lac/costmap".to_owned(),
            dds_type: "nav_msgs::msg::dds_::OccupancyGrid_".to_owned(),
            type_hash: GRID_HASH.to_owned(),
            qos: QosProfile::transient_local(1),
        },
    );
    let key = format!(
        "@ros2_lv/0/{ZID}/0/3/MP/%/%/lac_edge/%lac%costmap/nav_msgs::msg::dds_::OccupancyGrid_/\
         {GRID_HASH}/:1:,1:,:,:,,"
    );
    assert_eq!(costmap.to_keyexpr().unwrap(), key);
    assert_eq!(LivelinessToken::parse(&key).unwrap(), costmap);

    let camera = LivelinessToken::endpoint(
        edge_node("/"),
        4,
        EndpointKind::Subscription,
        TopicIdentity {
            topic: "/camera/color/image_raw".to_owned(),
            dds_type: "sensor_msgs::msg::dds_::Image_".to_owned(),
            type_hash: IMAGE_HASH.to_owned(),
            qos: QosProfile { reliability: Reliability::BestEffort, ..QosProfile::keep_last(5) },
        },
    );
    assert_eq!(
        camera.to_keyexpr().unwrap(),
        format!(
            "@ros2_lv/0/{ZID}/0/4/MS/%/%/lac_edge/%camera%color%image_raw/\
             sensor_msgs::msg::dds_::Image_/{IMAGE_HASH}/2::,5:,:,:,,"
        )
    );
}

#[test]
fn malformed_tokens_are_errors() {
    for bad in [
        "",
        "@ros2_lv/0",
        "@other/0/abc/0/0/NN/%/%/n",
        "@ros2_lv/x/abc/0/0/NN/%/%/n",
        "@ros2_lv/0/abc/0/0/XX/%/%/n",
        "@ros2_lv/0/abc/0/0/NN/%//n",
        "@ros2_lv/0/abc/0/1/MP/%/%/n/%t/T_/RIHS01_x",
        "@ros2_lv/0/abc/0/1/MP/%/%/n/%t/T_/RIHS01_x/bad-qos",
        "@ros2_lv/0/abc/0/0/NN/%/%/n/extra",
    ] {
        assert!(LivelinessToken::parse(bad).is_err(), "{bad:?} parsed");
    }
    // rmw_zenoh releases after Jazzy may add a `backends:` part; it is accepted.
    let newer =
        format!("@ros2_lv/0/{ZID}/0/3/MP/%/%/lac_edge/%t/T_/RIHS01_x/::,10:,:,:,,/backends:cpu:");
    assert!(LivelinessToken::parse(&newer).is_ok());
}

fn qos_strategy() -> impl Strategy<Value = QosProfile> {
    (
        prop_oneof![
            Just(Reliability::Reliable),
            Just(Reliability::BestEffort),
            Just(Reliability::SystemDefault)
        ],
        prop_oneof![Just(Durability::Volatile), Just(Durability::TransientLocal)],
        prop_oneof![Just(History::KeepLast), Just(History::KeepAll)],
        0u64..100,
        (0u64..5, 0u64..1_000_000_000),
    )
        .prop_map(|(reliability, durability, history, depth, (sec, nsec))| QosProfile {
            reliability,
            durability,
            history,
            depth,
            lifespan: RmwDuration { sec, nsec },
            ..QosProfile::default()
        })
}

proptest! {
    #[test]
    fn tokens_round_trip(
        domain_id in 0u32..233,
        zid in "[0-9a-f]{1,32}",
        node_id in 0u64..1000,
        entity_id in 0u64..1000,
        namespace in prop_oneof![Just("/".to_owned()), "(/[a-z][a-z0-9]{0,6}){1,3}"],
        name in "[a-z][a-z0-9_]{0,10}",
        topic in "(/[a-z][a-z0-9]{0,6}){1,4}",
        publisher in any::<bool>(),
        qos in qos_strategy(),
    ) {
        let node = NodeIdentity { domain_id, zid, node_id, enclave: "/".into(), namespace, name };
        let node_token = LivelinessToken::node(node.clone());
        let key = node_token.to_keyexpr().unwrap();
        prop_assert_eq!(LivelinessToken::parse(&key).unwrap(), node_token);
        let kind = if publisher { EndpointKind::Publisher } else { EndpointKind::Subscription };
        let topic = TopicIdentity {
            topic,
            dds_type: "nav_msgs::msg::dds_::Path_".into(),
            type_hash: "RIHS01_00".into(),
            qos,
        };
        let endpoint = LivelinessToken::endpoint(node, entity_id, kind, topic);
        let key = endpoint.to_keyexpr().unwrap();
        prop_assert_eq!(LivelinessToken::parse(&key).unwrap(), endpoint);
        prop_assert_eq!(QosProfile::from_keyexpr(&qos.to_keyexpr()), Some(qos));
    }

    #[test]
    fn token_parser_never_panics(text in "\\PC{0,200}", parts in proptest::collection::vec("[%@a-zA-Z0-9:,_]{0,8}", 0..16)) {
        let _ = LivelinessToken::parse(&text);
        let _ = LivelinessToken::parse(&parts.join("/"));
        let _ = QosProfile::from_keyexpr(&text);
    }
}
