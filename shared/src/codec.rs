//! Encoding and decoding of wire messages. Binary messages (frame, keyframe, cost map,
//! command) travel in an envelope: `LAC\0`, format version (u16 little-endian), kind (u8),
//! then a postcard body. JSON messages carry a top-level `"format_version"` (optional on
//! input). Every decoder checks the payload size against [`Limits`] before parsing and
//! validates the result, so it returns a typed [`WireError`] instead of panicking.

use crate::cmd::VelocityCommand;
use crate::costmap::CostMapMsg;
use crate::error::WireError;
use crate::frame::RgbdFrame;
use crate::keyframe::KeyframeRequest;
use crate::limits::Limits;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// The four bytes every binary envelope starts with.
pub const MAGIC: [u8; 4] = *b"LAC\0";
/// The wire format version this build writes and accepts.
pub const FORMAT_VERSION: u16 = 1;
/// Bytes before the postcard body: magic, version, kind.
pub const ENVELOPE_HEADER_LEN: usize = 7;

/// The kind byte of a binary envelope.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum MessageKind {
    RgbdFrame = 1,
    KeyframeRequest = 2,
    CostMap = 3,
    VelocityCommand = 4,
}

impl MessageKind {
    pub const ALL: [MessageKind; 4] = [
        MessageKind::RgbdFrame,
        MessageKind::KeyframeRequest,
        MessageKind::CostMap,
        MessageKind::VelocityCommand,
    ];

    /// The kind for an envelope's kind byte.
    pub fn from_byte(byte: u8) -> Result<Self, WireError> {
        MessageKind::ALL
            .into_iter()
            .find(|kind| *kind as u8 == byte)
            .ok_or(WireError::UnknownKind(byte))
    }

    /// A readable name, used in errors.
    pub fn name(self) -> &'static str {
        match self {
            MessageKind::RgbdFrame => "rgbd frame",
            MessageKind::KeyframeRequest => "keyframe request",
            MessageKind::CostMap => "cost map",
            MessageKind::VelocityCommand => "velocity command",
        }
    }
}

/// A message sent as a binary envelope.
pub trait BinaryMessage: Serialize + DeserializeOwned {
    const KIND: MessageKind;
    /// Validation applied after decoding (and available to senders).
    fn check(&self, limits: &Limits) -> Result<(), WireError>;
}

/// A message sent as JSON.
pub trait JsonMessage: Serialize + DeserializeOwned {
    /// A readable name, used in errors.
    const NAME: &'static str;
    /// Validation applied after decoding (and available to senders).
    fn check(&self, limits: &Limits) -> Result<(), WireError>;
}

impl BinaryMessage for RgbdFrame {
    const KIND: MessageKind = MessageKind::RgbdFrame;
    fn check(&self, limits: &Limits) -> Result<(), WireError> {
        self.validate(limits)
    }
}

impl BinaryMessage for KeyframeRequest {
    const KIND: MessageKind = MessageKind::KeyframeRequest;
    fn check(&self, limits: &Limits) -> Result<(), WireError> {
        self.validate(limits)
    }
}

impl BinaryMessage for CostMapMsg {
    const KIND: MessageKind = MessageKind::CostMap;
    fn check(&self, limits: &Limits) -> Result<(), WireError> {
        self.validate(limits)
    }
}

impl BinaryMessage for VelocityCommand {
    const KIND: MessageKind = MessageKind::VelocityCommand;
    fn check(&self, _limits: &Limits) -> Result<(), WireError> {
        self.validate()
    }
}

/// Postcard output straight into a `Vec` that already holds the envelope header.
struct VecFlavor(Vec<u8>);

impl postcard::ser_flavors::Flavor for VecFlavor {
    type Output = Vec<u8>;
    fn try_extend(&mut self, data: &[u8]) -> postcard::Result<()> {
        self.0.extend_from_slice(data);
        Ok(())
    }
    fn try_push(&mut self, data: u8) -> postcard::Result<()> {
        self.0.push(data);
        Ok(())
    }
    fn finalize(self) -> postcard::Result<Vec<u8>> {
        Ok(self.0)
    }
}

/// The envelope header for `kind` at [`FORMAT_VERSION`].
pub fn envelope_header(kind: MessageKind) -> [u8; ENVELOPE_HEADER_LEN] {
    let [v0, v1] = FORMAT_VERSION.to_le_bytes();
    let [m0, m1, m2, m3] = MAGIC;
    [m0, m1, m2, m3, v0, v1, kind as u8]
}

/// Encodes a message as an envelope. Does not validate: call [`BinaryMessage::check`]
/// first where a sender wants to catch its own mistakes.
pub fn encode<M: BinaryMessage>(message: &M) -> Result<Vec<u8>, WireError> {
    let mut out = Vec::with_capacity(ENVELOPE_HEADER_LEN + 64);
    out.extend_from_slice(&envelope_header(M::KIND));
    postcard::serialize_with_flavor(message, VecFlavor(out))
        .map_err(|e| WireError::Encode { what: M::KIND.name(), reason: e.to_string() })
}

/// Checks the payload size, magic and version, and returns the kind and the body.
pub fn open_envelope<'a>(
    bytes: &'a [u8],
    limits: &Limits,
) -> Result<(MessageKind, &'a [u8]), WireError> {
    if bytes.len() > limits.max_payload_bytes {
        return Err(WireError::TooLarge {
            what: "payload",
            size: bytes.len(),
            limit: limits.max_payload_bytes,
        });
    }
    if bytes.len() < ENVELOPE_HEADER_LEN {
        if !MAGIC.starts_with(&bytes[..bytes.len().min(MAGIC.len())]) {
            return Err(WireError::BadMagic { found: bytes[..bytes.len().min(4)].to_vec() });
        }
        return Err(WireError::Truncated {
            what: "envelope",
            detail: format!("{} bytes, the header needs {ENVELOPE_HEADER_LEN}", bytes.len()),
        });
    }
    let (header, body) = bytes.split_at(ENVELOPE_HEADER_LEN);
    if header[..4] != MAGIC {
        return Err(WireError::BadMagic { found: header[..4].to_vec() });
    }
    let version = u16::from_le_bytes([header[4], header[5]]);
    if version != FORMAT_VERSION {
        return Err(WireError::UnsupportedVersion {
            found: u64::from(version),
            supported: FORMAT_VERSION,
        });
    }
    Ok((MessageKind::from_byte(header[6])?, body))
}

/// The kind of an envelope, without decoding its body.
pub fn peek_kind(bytes: &[u8], limits: &Limits) -> Result<MessageKind, WireError> {
    open_envelope(bytes, limits).map(|(kind, _)| kind)
}

/// Decodes and validates an envelope holding an `M`.
pub fn decode<M: BinaryMessage>(bytes: &[u8], limits: &Limits) -> Result<M, WireError> {
    let (kind, body) = open_envelope(bytes, limits)?;
    if kind != M::KIND {
        return Err(WireError::WrongKind { expected: M::KIND.name(), found: kind.name().into() });
    }
    let message = decode_body::<M>(body)?;
    message.check(limits)?;
    Ok(message)
}

fn decode_body<M: BinaryMessage>(body: &[u8]) -> Result<M, WireError> {
    let what = M::KIND.name();
    let (message, rest) = postcard::take_from_bytes::<M>(body).map_err(|e| body_error(what, e))?;
    if !rest.is_empty() {
        return Err(WireError::TrailingBytes { what, count: rest.len() });
    }
    Ok(message)
}

fn body_error(what: &'static str, error: postcard::Error) -> WireError {
    use postcard::Error as E;
    let reason = match error {
        E::DeserializeUnexpectedEnd => {
            return WireError::Truncated { what, detail: "the body ends early".into() };
        }
        E::DeserializeBadVarint => "bad varint (integer or length)",
        E::DeserializeBadBool => "bad boolean byte",
        E::DeserializeBadChar | E::DeserializeBadUtf8 => "a string is not valid UTF-8",
        E::DeserializeBadOption => "bad option tag",
        E::DeserializeBadEnum => "bad enum discriminant",
        E::SerdeDeCustom => {
            "invalid value (an unknown enum variant, or a packed array whose byte count is not a multiple of its element size)"
        }
        other => return WireError::Malformed { what, reason: other.to_string() },
    };
    WireError::Malformed { what, reason: reason.into() }
}

/// Any binary message, for receivers that take several kinds (recorders, bridges).
#[derive(Debug, Clone, PartialEq)]
pub enum AnyBinary {
    RgbdFrame(Box<RgbdFrame>),
    KeyframeRequest(Box<KeyframeRequest>),
    CostMap(Box<CostMapMsg>),
    VelocityCommand(VelocityCommand),
}

/// Decodes and validates an envelope of any kind.
pub fn decode_any(bytes: &[u8], limits: &Limits) -> Result<AnyBinary, WireError> {
    let (kind, _) = open_envelope(bytes, limits)?;
    Ok(match kind {
        MessageKind::RgbdFrame => AnyBinary::RgbdFrame(Box::new(decode(bytes, limits)?)),
        MessageKind::KeyframeRequest => {
            AnyBinary::KeyframeRequest(Box::new(decode(bytes, limits)?))
        }
        MessageKind::CostMap => AnyBinary::CostMap(Box::new(decode(bytes, limits)?)),
        MessageKind::VelocityCommand => AnyBinary::VelocityCommand(decode(bytes, limits)?),
    })
}

#[derive(Serialize)]
struct Versioned<'a, T: Serialize> {
    format_version: u16,
    #[serde(flatten)]
    body: &'a T,
}

#[derive(Deserialize)]
struct VersionProbe {
    #[serde(default)]
    format_version: Option<u64>,
}

/// Serialises `message` as compact JSON with `"format_version"` as its first key.
pub(crate) fn to_versioned_json<T: Serialize>(message: &T) -> Result<Vec<u8>, serde_json::Error> {
    serde_json::to_vec(&Versioned { format_version: FORMAT_VERSION, body: message })
}

/// Checks the optional `"format_version"` of a JSON document; `Ok(Some(v))` if it is
/// present and unsupported, `Err` if the document is not a JSON object.
pub(crate) fn unsupported_json_version(bytes: &[u8]) -> Result<Option<u64>, serde_json::Error> {
    let probe: VersionProbe = serde_json::from_slice(bytes)?;
    Ok(probe.format_version.filter(|v| *v != u64::from(FORMAT_VERSION)))
}

/// Encodes a JSON message with its format version. The message is validated first with
/// [`Limits::unbounded`]: JSON cannot carry NaN or infinities (they would arrive as `null`,
/// and an optional field would silently become absent), so such mistakes fail here.
pub fn encode_json<M: JsonMessage>(message: &M) -> Result<Vec<u8>, WireError> {
    message.check(&Limits::unbounded())?;
    to_versioned_json(message)
        .map_err(|e| WireError::Encode { what: M::NAME, reason: e.to_string() })
}

/// Decodes and validates a JSON message: size first, then the format version (absent
/// means the current one), then the body.
pub fn decode_json<M: JsonMessage>(bytes: &[u8], limits: &Limits) -> Result<M, WireError> {
    if bytes.len() > limits.max_json_bytes {
        return Err(WireError::TooLarge {
            what: M::NAME,
            size: bytes.len(),
            limit: limits.max_json_bytes,
        });
    }
    let json_error =
        |e: serde_json::Error| WireError::Json { what: M::NAME, reason: e.to_string() };
    if let Some(found) = unsupported_json_version(bytes).map_err(json_error)? {
        return Err(WireError::UnsupportedVersion { found, supported: FORMAT_VERSION });
    }
    let message: M = serde_json::from_slice(bytes).map_err(json_error)?;
    message.check(limits)?;
    Ok(message)
}

/// Inherent `encode`/`decode` for binary messages, so callers need no trait import.
macro_rules! binary_methods {
    ($($t:ty),*) => {$(
        impl $t {
            /// Encodes as a binary envelope (see [`crate::codec::encode`]).
            pub fn encode(&self) -> Result<Vec<u8>, WireError> {
                encode(self)
            }
            /// Decodes and validates a binary envelope (see [`crate::codec::decode`]).
            pub fn decode(bytes: &[u8], limits: &Limits) -> Result<Self, WireError> {
                decode(bytes, limits)
            }
        }
    )*};
}

binary_methods!(RgbdFrame, KeyframeRequest, CostMapMsg, VelocityCommand);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn envelope_layout() {
        let cmd = VelocityCommand { stamp: 1.0, linear_x: 0.5, linear_y: 0.0, angular_z: -0.25 };
        let bytes = cmd.encode().unwrap();
        assert_eq!(&bytes[..4], b"LAC\0");
        assert_eq!(u16::from_le_bytes([bytes[4], bytes[5]]), FORMAT_VERSION);
        assert_eq!(bytes[6], 4);
        // postcard stores f64 as 8 little-endian bytes.
        assert_eq!(bytes.len(), ENVELOPE_HEADER_LEN + 4 * 8);
        assert_eq!(&bytes[7..15], &1.0f64.to_le_bytes());
        assert_eq!(VelocityCommand::decode(&bytes, &Limits::default()), Ok(cmd));
    }

    #[test]
    fn envelope_errors() {
        let limits = Limits::default();
        let good = VelocityCommand::stop(2.0).encode().unwrap();
        let mut bad = good.clone();
        bad[0] = b'X';
        assert!(matches!(peek_kind(&bad, &limits), Err(WireError::BadMagic { .. })));
        let mut bad = good.clone();
        bad[4] = 9;
        assert_eq!(
            peek_kind(&bad, &limits),
            Err(WireError::UnsupportedVersion { found: 9, supported: FORMAT_VERSION })
        );
        let mut bad = good.clone();
        bad[6] = 77;
        assert_eq!(peek_kind(&bad, &limits), Err(WireError::UnknownKind(77)));
        assert!(matches!(
            CostMapMsg::decode(&good, &limits),
            Err(WireError::WrongKind { expected: "cost map", .. })
        ));
        assert!(matches!(
            VelocityCommand::decode(&good[..10], &limits),
            Err(WireError::Truncated { .. })
        ));
        assert!(matches!(
            VelocityCommand::decode(&good[..5], &limits),
            Err(WireError::Truncated { what: "envelope", .. })
        ));
        assert!(matches!(
            VelocityCommand::decode(b"PNG", &limits),
            Err(WireError::BadMagic { .. })
        ));
        let mut long = good.clone();
        long.push(0);
        assert_eq!(
            VelocityCommand::decode(&long, &limits),
            Err(WireError::TrailingBytes { what: "velocity command", count: 1 })
        );
        let tiny = Limits { max_payload_bytes: good.len() - 1, ..Limits::default() };
        assert!(matches!(
            VelocityCommand::decode(&good, &tiny),
            Err(WireError::TooLarge { what: "payload", .. })
        ));
    }

    #[test]
    fn decoded_messages_are_validated() {
        let cmd = VelocityCommand { stamp: 0.0, linear_x: f64::NAN, linear_y: 0.0, angular_z: 0.0 };
        let bytes = cmd.encode().unwrap();
        let err = VelocityCommand::decode(&bytes, &Limits::default()).unwrap_err();
        assert_eq!(err.field(), Some("linear_x"));
    }

    #[test]
    fn decode_any_dispatches_on_kind() {
        let cmd = VelocityCommand::stop(3.0);
        let bytes = cmd.encode().unwrap();
        assert_eq!(decode_any(&bytes, &Limits::default()), Ok(AnyBinary::VelocityCommand(cmd)));
    }
}
