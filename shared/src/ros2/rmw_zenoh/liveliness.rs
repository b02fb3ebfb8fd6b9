//! rmw_zenoh liveliness tokens (`Entity` in liveliness_utils.cpp): the key expression
//! `@ros2_lv/<domain>/<zid>/<node id>/<entity id>/<kind>/<enclave>/<namespace>/<node name>`
//! for a node (kind `NN`, node id = entity id), followed by
//! `/<topic>/<DDS type>/<type hash>/<qos>` for a publisher (`MP`) or subscription (`MS`).
//! Names are "mangled": each `/` becomes `%`, so `/` (the root namespace) is `%` and
//! `/camera/color/image_raw` is `%camera%color%image_raw`.

use sha2::{Digest, Sha256};

use super::attachment::GID_LEN;
use super::qos::QosProfile;
use crate::ros2::error::{NameError, ParseError};
use crate::ros2::topic_names::{validate_namespace, validate_node_name, validate_topic};

/// Admin space every token lives under.
pub const ADMIN_SPACE: &str = "@ros2_lv";

/// The kind of entity a token announces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndpointKind {
    Node,
    Publisher,
    Subscription,
    Service,
    Client,
}

impl EndpointKind {
    /// `NN`, `MP`, `MS`, `SS` or `SC`.
    pub fn code(self) -> &'static str {
        match self {
            Self::Node => "NN",
            Self::Publisher => "MP",
            Self::Subscription => "MS",
            Self::Service => "SS",
            Self::Client => "SC",
        }
    }

    fn from_code(code: &str) -> Option<Self> {
        Some(match code {
            "NN" => Self::Node,
            "MP" => Self::Publisher,
            "MS" => Self::Subscription,
            "SS" => Self::Service,
            "SC" => Self::Client,
            _ => return None,
        })
    }
}

/// The node an entity belongs to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NodeIdentity {
    pub domain_id: u32,
    /// The zenoh session id as zenoh prints it (lowercase hex).
    pub zid: String,
    /// The node's entity id, unique within the session.
    pub node_id: u64,
    /// Security enclave, `/` by default.
    pub enclave: String,
    /// Node namespace, `/` or e.g. `/robot1`.
    pub namespace: String,
    pub name: String,
}

/// The topic of a publisher or subscription.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicIdentity {
    /// Fully qualified topic name, e.g. `/camera/color/image_raw`.
    pub topic: String,
    /// DDS type name, e.g. `sensor_msgs::msg::dds_::Image_`.
    pub dds_type: String,
    /// `RIHS01_...`.
    pub type_hash: String,
    pub qos: QosProfile,
}

/// One liveliness token: a node, or an entity of a node with its topic.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LivelinessToken {
    pub node: NodeIdentity,
    /// Entity id within the session (equal to `node.node_id` for a node token).
    pub entity_id: u64,
    pub kind: EndpointKind,
    /// `None` exactly for nodes.
    pub topic: Option<TopicIdentity>,
}

impl LivelinessToken {
    /// The token announcing `node` itself.
    pub fn node(node: NodeIdentity) -> Self {
        let entity_id = node.node_id;
        Self { node, entity_id, kind: EndpointKind::Node, topic: None }
    }

    /// The token announcing a publisher or subscription of `node` on `topic`.
    pub fn endpoint(
        node: NodeIdentity,
        entity_id: u64,
        kind: EndpointKind,
        topic: TopicIdentity,
    ) -> Self {
        Self { node, entity_id, kind, topic: Some(topic) }
    }

    /// The key expression to declare the token on.
    pub fn to_keyexpr(&self) -> Result<String, NameError> {
        let node = &self.node;
        if node.zid.is_empty() || !node.zid.bytes().all(|b| b.is_ascii_hexdigit()) {
            return Err(NameError::InvalidName {
                what: "zenoh id",
                name: node.zid.clone(),
                reason: "must be hexadecimal",
            });
        }
        validate_namespace(&node.enclave)?;
        validate_namespace(&node.namespace)?;
        validate_node_name(&node.name)?;
        let mut key = format!(
            "{ADMIN_SPACE}/{}/{}/{}/{}/{}/{}/{}/{}",
            node.domain_id,
            node.zid,
            node.node_id,
            self.entity_id,
            self.kind.code(),
            mangle(&node.enclave),
            mangle(&node.namespace),
            mangle(&node.name),
        );
        match (&self.topic, self.kind) {
            (None, EndpointKind::Node) => {}
            (Some(topic), kind) if kind != EndpointKind::Node => {
                validate_topic(&topic.topic)?;
                if !topic.topic.starts_with('/') {
                    return Err(NameError::InvalidName {
                        what: "topic",
                        name: topic.topic.clone(),
                        reason: "must be fully qualified in a token",
                    });
                }
                key.push_str(&format!(
                    "/{}/{}/{}/{}",
                    mangle(&topic.topic),
                    mangle(&topic.dds_type),
                    mangle(&topic.type_hash),
                    topic.qos.to_keyexpr()
                ));
            }
            _ => {
                return Err(NameError::InvalidName {
                    what: "liveliness token",
                    name: key,
                    reason: "a node has no topic and every other entity has one",
                });
            }
        }
        Ok(key)
    }

    /// Parses a token key expression as rmw_zenoh's `Entity::make` does.
    pub fn parse(token: &str) -> Result<Self, ParseError> {
        let fail =
            |reason: &str| ParseError::Token { token: token.to_owned(), reason: reason.to_owned() };
        let parts: Vec<&str> = token.split('/').collect();
        if parts.len() < 9 {
            return Err(fail("fewer than 9 parts"));
        }
        if parts.iter().any(|p| p.is_empty()) {
            return Err(fail("empty part"));
        }
        if parts[0] != ADMIN_SPACE {
            return Err(fail("not under @ros2_lv"));
        }
        let domain_id = parts[1].parse().map_err(|_| fail("domain id is not a number"))?;
        let node_id = parts[3].parse().map_err(|_| fail("node id is not a number"))?;
        let entity_id = parts[4].parse().map_err(|_| fail("entity id is not a number"))?;
        let kind = EndpointKind::from_code(parts[5]).ok_or_else(|| fail("unknown entity kind"))?;
        let node = NodeIdentity {
            domain_id,
            zid: parts[2].to_owned(),
            node_id,
            enclave: demangle(parts[6]),
            namespace: demangle(parts[7]),
            name: demangle(parts[8]),
        };
        let topic = if kind == EndpointKind::Node {
            if parts.len() != 9 {
                return Err(fail("a node token has exactly 9 parts"));
            }
            None
        } else {
            // A 14th part (buffer backends, newer releases) is optional and ignored.
            if parts.len() < 13 || parts.len() > 14 {
                return Err(fail("an entity token has 13 parts"));
            }
            if parts.len() == 14 && !parts[13].starts_with("backends:") {
                return Err(fail("unexpected 14th part"));
            }
            let qos = QosProfile::from_keyexpr(parts[12]).ok_or_else(|| fail("invalid QoS"))?;
            Some(TopicIdentity {
                topic: demangle(parts[9]),
                dds_type: demangle(parts[10]),
                type_hash: demangle(parts[11]),
                qos,
            })
        };
        Ok(Self { node, entity_id, kind, topic })
    }
}

/// A GID for the entity of `token_keyexpr`: the first 16 bytes of its SHA-256. rmw_zenoh
/// hashes the same key with XXH3-128; peers only compare GIDs for equality, so any
/// stable, distinct value serves.
pub fn gid_for(token_keyexpr: &str) -> [u8; GID_LEN] {
    let digest = Sha256::digest(token_keyexpr.as_bytes());
    let mut gid = [0u8; GID_LEN];
    gid.copy_from_slice(&digest[..GID_LEN]);
    gid
}

/// `/` -> `%` (`mangle_name`).
pub fn mangle(name: &str) -> String {
    name.replace('/', "%")
}

/// `%` -> `/` (`demangle_name`).
pub fn demangle(name: &str) -> String {
    name.replace('%', "/")
}
