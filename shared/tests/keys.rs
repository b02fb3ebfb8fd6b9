//! Key builders and the key parser agree for random ids and prefixes, and the parser
//! and id validation accept exactly what the rules say on arbitrary input.

use lac_shared::keys::{KeySpace, ParsedKey, RobotId, RobotTopic, validate_id};
use proptest::prelude::*;

fn valid_id() -> impl Strategy<Value = String> {
    "[^/*$?#\\s\\p{Cc}]{1,20}".prop_filter("at most 64 bytes", |s| s.len() <= 64)
}

fn prefix() -> impl Strategy<Value = String> {
    proptest::collection::vec("[a-z0-9_-]{1,8}", 1..4).prop_map(|chunks| chunks.join("/"))
}

proptest! {
    #[test]
    fn builders_parse_back(prefix in prefix(), id in valid_id()) {
        let keys = KeySpace::new(prefix.clone()).unwrap();
        let id = RobotId::new(id).unwrap();
        for topic in RobotTopic::ALL {
            let key = keys.robot_topic(&id, topic);
            let expected_start = format!("{prefix}/robot/");
            prop_assert!(key.starts_with(&expected_start));
            prop_assert_eq!(keys.parse(&key), Ok(ParsedKey::Robot { id: id.clone(), topic }));
        }
        prop_assert_eq!(keys.parse(&keys.reason(&id)), Ok(ParsedKey::Reason(id.clone())));
        prop_assert_eq!(keys.parse(&keys.health_edge(&id)), Ok(ParsedKey::HealthEdge(id.clone())));
        prop_assert_eq!(keys.parse(&keys.health_cloud(&id)), Ok(ParsedKey::HealthCloud(id.clone())));
        // Another deployment's prefix never parses as ours.
        let other = KeySpace::new(format!("{prefix}x")).unwrap();
        prop_assert!(keys.parse(&other.rgbd(&id)).is_err());
    }

    #[test]
    fn id_rules_match_a_direct_reading(id in "\\PC{0,80}|[a-z/*$?# ]{0,8}") {
        let expected = !id.is_empty()
            && id.len() <= 64
            && !id.chars().any(|c| "/*$?#".contains(c) || c.is_whitespace() || c.is_control());
        prop_assert_eq!(validate_id(&id).is_ok(), expected);
    }

    #[test]
    fn arbitrary_keys_never_panic(key in "\\PC{0,80}|lac/[a-z/*]{0,20}") {
        let keys = KeySpace::default();
        if let Ok(parsed) = keys.parse(&key) {
            // Whatever parses is rebuilt identically by the builders.
            let rebuilt = match &parsed {
                ParsedKey::Robot { id, topic } => keys.robot_topic(id, *topic),
                ParsedKey::Reason(id) => keys.reason(id),
                ParsedKey::HealthEdge(id) => keys.health_edge(id),
                ParsedKey::HealthCloud(id) => keys.health_cloud(id),
            };
            prop_assert_eq!(rebuilt, key);
        }
    }
}
