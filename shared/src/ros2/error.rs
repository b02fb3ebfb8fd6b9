//! Errors of the ROS 2 message layer: CDR payloads that do not decode, message
//! definitions that do not parse, and names that are not valid ROS 2 or zenoh names.

use thiserror::Error;

/// A CDR payload that could not be encoded or decoded as a given message type.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{type_name}: {reason}")]
pub struct CdrError {
    /// ROS 2 type name, e.g. `sensor_msgs/msg/Image`.
    pub type_name: String,
    /// What went wrong, naming the field and byte offset where known.
    pub reason: String,
}

impl CdrError {
    pub(crate) fn new(type_name: &str, reason: impl Into<String>) -> Self {
        Self { type_name: type_name.to_owned(), reason: reason.into() }
    }
}

/// A `.msg` definition that could not be parsed or resolved.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{type_name} line {line}: {reason}")]
pub struct DefinitionError {
    /// Type whose definition failed.
    pub type_name: String,
    /// 1-based line number in the definition (0 when not tied to a line).
    pub line: usize,
    /// What is wrong.
    pub reason: String,
}

/// A topic, namespace, node name or type name that cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum NameError {
    /// Not a valid ROS 2 name (topic, namespace or node name).
    #[error("invalid ROS 2 {what} {name:?}: {reason}")]
    InvalidName { what: &'static str, name: String, reason: &'static str },
    /// Not a `package/msg/Type` name.
    #[error("invalid ROS 2 type name {0:?}: expected `package/msg/Type`")]
    InvalidTypeName(String),
    /// No embedded definition for this type.
    #[error("no message definition for {0}")]
    UnknownType(String),
    /// A definition failed to parse.
    #[error(transparent)]
    Definition(#[from] DefinitionError),
}

/// A liveliness token or attachment received from a peer that does not parse.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum ParseError {
    /// A liveliness token key expression that is not rmw_zenoh's format.
    #[error("liveliness token {token:?}: {reason}")]
    Token { token: String, reason: String },
    /// An rmw_zenoh sample attachment with the wrong layout.
    #[error("rmw_zenoh attachment: {0}")]
    Attachment(String),
}
