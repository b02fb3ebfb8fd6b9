//! The configuration types (`ZenohSettings`, `KeySpace`, `Limits`) read from TOML the way
//! the edge, cloud and simulator config files write them, with every key optional.

use lac_shared::{KeySpace, Limits, ZenohMode, ZenohSettings};
use serde::Deserialize;

#[derive(Deserialize)]
struct Config {
    #[serde(default)]
    zenoh: ZenohSettings,
    #[serde(default)]
    keys: KeySpace,
    #[serde(default)]
    limits: Limits,
}

#[test]
fn full_tables_parse() {
    let config: Config = toml::from_str(
        r#"
        [zenoh]
        mode = "client"
        connect = ["tcp/10.0.0.2:7447", "tls/router.example:7447"]
        multicast_scouting = false
        gossip = false
        exit_on_connect_failure = false

        [zenoh.extra]
        "transport/link/tls/root_ca_certificate" = '"/etc/lac/ca.pem"'

        [keys]
        prefix = "site1/lac"

        [limits]
        max_image_side = 8192
        max_image_pixels = 33554432
        "#,
    )
    .unwrap();
    assert_eq!(config.zenoh.mode, ZenohMode::Client);
    assert_eq!(config.zenoh.connect.len(), 2);
    assert!(!config.zenoh.gossip);
    assert_eq!(config.zenoh.exit_on_connect_failure, Some(false));
    assert_eq!(config.zenoh.extra["transport/link/tls/root_ca_certificate"], "\"/etc/lac/ca.pem\"");
    assert_eq!(config.zenoh.validate(), Ok(()));
    assert_eq!(config.keys.prefix(), "site1/lac");
    assert_eq!(config.limits.max_image_side, 8192);
    assert_eq!(config.limits.max_payload_bytes, Limits::default().max_payload_bytes);
}

#[test]
fn empty_file_gives_defaults_and_bad_values_fail() {
    let config: Config = toml::from_str("").unwrap();
    assert_eq!(config.zenoh, ZenohSettings::default());
    assert!(!config.zenoh.multicast_scouting);
    assert_eq!(config.keys, KeySpace::default());
    assert_eq!(config.limits, Limits::default());

    assert!(toml::from_str::<Config>("[keys]\nprefix = \"lac/*\"").is_err());
    assert!(toml::from_str::<Config>("[zenoh]\nmode = \"satellite\"").is_err());
    assert!(toml::from_str::<Config>("[zenoh]\nlisten = \"tcp/0.0.0.0:7447\"").is_err());
}

#[test]
fn settings_serialise_back_to_toml() {
    let settings = ZenohSettings::peer(&["tcp/0.0.0.0:7447"], &["tcp/10.0.0.3:7447"]);
    let text = toml::to_string(&settings).unwrap();
    assert_eq!(toml::from_str::<ZenohSettings>(&text).unwrap(), settings);
}
