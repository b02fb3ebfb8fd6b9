//! Zenoh session settings as they appear in LaC configuration files (`[zenoh]` table),
//! and, with the `zenoh` cargo feature, their translation into a `zenoh::Config`.
//! Multicast scouting is off by default: peers find each other through explicit
//! `listen`/`connect` endpoints (or a router), which is what works across subnets and
//! containers and what keeps tests on one host from discovering each other by accident.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The role of a zenoh session.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ZenohMode {
    /// Talks directly to other peers and routers.
    #[default]
    Peer,
    /// Talks only through one router (or peer) it connects to.
    Client,
    /// Routes for clients and other routers.
    Router,
}

impl ZenohMode {
    pub fn as_str(self) -> &'static str {
        match self {
            ZenohMode::Peer => "peer",
            ZenohMode::Client => "client",
            ZenohMode::Router => "router",
        }
    }
}

/// How a LaC process opens its zenoh session.
///
/// ```toml
/// [zenoh]
/// mode = "peer"
/// listen = ["tcp/0.0.0.0:7447"]
/// connect = ["tcp/10.0.0.2:7447"]
/// multicast_scouting = false
/// gossip = true
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ZenohSettings {
    pub mode: ZenohMode,
    /// Endpoints to listen on, e.g. `tcp/0.0.0.0:7447`; empty keeps zenoh's default for
    /// the mode.
    pub listen: Vec<String>,
    /// Endpoints to connect to, e.g. `tcp/192.168.1.10:7447`.
    pub connect: Vec<String>,
    /// UDP multicast discovery (off by default).
    pub multicast_scouting: bool,
    /// Discovery of further peers through the ones already connected (on by default, as
    /// in zenoh).
    pub gossip: bool,
    /// Whether opening the session fails when a `connect` endpoint is unreachable;
    /// `None` keeps zenoh's default (fail for clients, retry in the background otherwise).
    pub exit_on_connect_failure: Option<bool>,
    /// Further zenoh settings as JSON5 values by config key, applied last, e.g.
    /// `"transport/link/tls/root_ca_certificate" = "\"/etc/lac/ca.pem\""`.
    pub extra: BTreeMap<String, String>,
}

impl Default for ZenohSettings {
    fn default() -> Self {
        ZenohSettings {
            mode: ZenohMode::Peer,
            listen: Vec::new(),
            connect: Vec::new(),
            multicast_scouting: false,
            gossip: true,
            exit_on_connect_failure: None,
            extra: BTreeMap::new(),
        }
    }
}

/// Why zenoh settings cannot be turned into a session configuration.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ConfigError {
    #[error("zenoh endpoint {endpoint:?} in `{field}` is not of the form `proto/address`")]
    BadEndpoint { field: &'static str, endpoint: String },
    #[error(
        "zenoh client mode needs at least one `connect` endpoint when multicast scouting is off"
    )]
    ClientWithoutConnect,
    #[error("zenoh rejected `{key}` = {value}: {reason}")]
    Rejected { key: String, value: String, reason: String },
}

impl ZenohSettings {
    /// A peer listening on `listen` and connecting to `connect`, multicast off.
    pub fn peer(listen: &[&str], connect: &[&str]) -> Self {
        ZenohSettings {
            listen: listen.iter().map(|s| s.to_string()).collect(),
            connect: connect.iter().map(|s| s.to_string()).collect(),
            ..ZenohSettings::default()
        }
    }

    /// A client of the routers (or peers) at `connect`.
    pub fn client(connect: &[&str]) -> Self {
        ZenohSettings { mode: ZenohMode::Client, ..ZenohSettings::peer(&[], connect) }
    }

    /// Checks endpoint syntax (`proto/address`, no whitespace) and that a client without
    /// multicast has somewhere to connect. Zenoh checks the rest in `to_config`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (field, endpoints) in [("listen", &self.listen), ("connect", &self.connect)] {
            for endpoint in endpoints {
                let well_formed = endpoint.split_once('/').is_some_and(|(proto, address)| {
                    !proto.is_empty()
                        && !address.is_empty()
                        && proto.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
                });
                if !well_formed || endpoint.chars().any(char::is_whitespace) {
                    return Err(ConfigError::BadEndpoint { field, endpoint: endpoint.clone() });
                }
            }
        }
        if self.mode == ZenohMode::Client && self.connect.is_empty() && !self.multicast_scouting {
            return Err(ConfigError::ClientWithoutConnect);
        }
        Ok(())
    }

    /// The `(key, JSON5 value)` pairs `to_config` inserts, in order.
    pub fn json5_entries(&self) -> Vec<(String, String)> {
        let mut entries = vec![("mode".to_string(), json(self.mode.as_str()))];
        if !self.listen.is_empty() {
            entries.push(("listen/endpoints".into(), json(&self.listen)));
        }
        if !self.connect.is_empty() {
            entries.push(("connect/endpoints".into(), json(&self.connect)));
        }
        entries.push(("scouting/multicast/enabled".into(), json(&self.multicast_scouting)));
        entries.push(("scouting/gossip/enabled".into(), json(&self.gossip)));
        if let Some(exit) = self.exit_on_connect_failure {
            entries.push(("connect/exit_on_failure".into(), json(&exit)));
        }
        entries.extend(self.extra.iter().map(|(k, v)| (k.clone(), v.clone())));
        entries
    }

    /// Builds the zenoh configuration through zenoh's own JSON5 config API. Zenoh checks
    /// keys, value types and endpoint syntax here; unreachable or unbindable addresses
    /// surface when the session opens.
    #[cfg(feature = "zenoh")]
    pub fn to_config(&self) -> Result<zenoh::Config, ConfigError> {
        self.validate()?;
        let mut config = zenoh::Config::default();
        for (key, value) in self.json5_entries() {
            config.insert_json5(&key, &value).map_err(|e| ConfigError::Rejected {
                key: key.clone(),
                value: value.clone(),
                reason: e.to_string(),
            })?;
        }
        Ok(config)
    }
}

/// JSON text of a value (JSON is valid JSON5).
fn json<T: Serialize + ?Sized>(value: &T) -> String {
    // Strings, booleans and string lists always serialise.
    serde_json::to_string(value).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_have_multicast_off() {
        let settings = ZenohSettings::default();
        assert_eq!(settings.mode, ZenohMode::Peer);
        assert!(!settings.multicast_scouting);
        assert!(settings.gossip);
        let entries = settings.json5_entries();
        assert!(entries.contains(&("scouting/multicast/enabled".into(), "false".into())));
        assert!(entries.contains(&("mode".into(), "\"peer\"".into())));
    }

    #[test]
    fn settings_parse_from_a_partial_table() {
        let settings: ZenohSettings = serde_json::from_str(
            r#"{"mode": "client", "connect": ["tcp/10.0.0.2:7447"], "extra": {"timestamping/enabled": "true"}}"#,
        )
        .unwrap();
        assert_eq!(settings.mode, ZenohMode::Client);
        assert!(!settings.multicast_scouting);
        assert_eq!(settings.validate(), Ok(()));
        let entries = settings.json5_entries();
        assert!(entries.contains(&("connect/endpoints".into(), r#"["tcp/10.0.0.2:7447"]"#.into())));
        assert_eq!(entries.last().unwrap(), &("timestamping/enabled".into(), "true".into()));
        assert!(serde_json::from_str::<ZenohSettings>(r#"{"listn": []}"#).is_err());
    }

    #[test]
    fn validation() {
        assert_eq!(
            ZenohSettings { mode: ZenohMode::Client, ..Default::default() }.validate(),
            Err(ConfigError::ClientWithoutConnect)
        );
        for bad in ["127.0.0.1:7447", "tcp/", "/x", "tcp/a b", ""] {
            assert!(
                matches!(
                    ZenohSettings::peer(&[bad], &[]).validate(),
                    Err(ConfigError::BadEndpoint { field: "listen", .. })
                ),
                "{bad:?} accepted"
            );
        }
        assert!(ZenohSettings::peer(&["tcp/127.0.0.1:0"], &["tls/host:7447"]).validate().is_ok());
    }

    #[cfg(feature = "zenoh")]
    #[test]
    fn to_config_sets_the_keys() {
        let settings = ZenohSettings {
            gossip: false,
            exit_on_connect_failure: Some(true),
            ..ZenohSettings::peer(&["tcp/127.0.0.1:0"], &["tcp/127.0.0.1:9"])
        };
        let config = settings.to_config().unwrap();
        assert_eq!(config.get_json("mode").unwrap(), "\"peer\"");
        assert_eq!(config.get_json("scouting/multicast/enabled").unwrap(), "false");
        assert_eq!(config.get_json("scouting/gossip/enabled").unwrap(), "false");
        assert!(config.get_json("listen/endpoints").unwrap().contains("tcp/127.0.0.1:0"));
        assert!(config.get_json("connect/endpoints").unwrap().contains("tcp/127.0.0.1:9"));
        assert_eq!(config.get_json("connect/exit_on_failure").unwrap(), "true");
    }

    #[cfg(feature = "zenoh")]
    #[test]
    fn zenoh_rejects_what_it_cannot_parse() {
        let mut settings = ZenohSettings::default();
        settings.extra.insert("no/such/key".into(), "1".into());
        assert!(matches!(settings.to_config(), Err(ConfigError::Rejected { .. })));
        let mut settings = ZenohSettings::default();
        settings.extra.insert("scouting/multicast/enabled".into(), "\"yes\"".into());
        let err = settings.to_config().unwrap_err();
        assert!(
            matches!(err, ConfigError::Rejected { ref key, .. } if key == "scouting/multicast/enabled")
        );
    }
}
