//! The typed error every wire decoder and validator returns.
//! Each variant names the message, field or envelope part that was wrong, so a rejected
//! frame can be logged and counted without guessing.

/// Why a wire message could not be encoded, decoded or accepted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WireError {
    /// The payload is larger than [`crate::Limits`] allows; checked before parsing.
    #[error("{what} is {size} bytes, limit {limit}")]
    TooLarge { what: &'static str, size: usize, limit: usize },
    /// The payload ends before the envelope header or the body is complete.
    #[error("{what} is truncated: {detail}")]
    Truncated { what: &'static str, detail: String },
    /// The first four bytes are not `LAC\0`.
    #[error("bad magic {found:02x?}, expected \"LAC\\0\"")]
    BadMagic { found: Vec<u8> },
    /// The envelope or JSON document carries a format version this build does not speak.
    #[error("unsupported format version {found}, this build speaks {supported}")]
    UnsupportedVersion { found: u64, supported: u16 },
    /// The envelope holds another message kind than the decoder expects.
    #[error("wrong message kind: expected {expected}, found {found}")]
    WrongKind { expected: &'static str, found: String },
    /// The envelope's kind byte is not a known message kind.
    #[error("unknown message kind byte {0}")]
    UnknownKind(u8),
    /// The postcard body is malformed (bad varint, bad UTF-8, unknown enum variant ...).
    #[error("{what} body is malformed: {reason}")]
    Malformed { what: &'static str, reason: String },
    /// Bytes follow a complete body.
    #[error("{what} has {count} trailing bytes after the body")]
    TrailingBytes { what: &'static str, count: usize },
    /// A JSON message is not valid JSON or does not have the expected shape.
    #[error("{what} is not valid JSON: {reason}")]
    Json { what: &'static str, reason: String },
    /// An array's length does not match the shape its header declares.
    #[error("{field}: expected {expected} {unit} ({shape}), got {got}")]
    ShapeMismatch { field: String, expected: u64, got: u64, unit: &'static str, shape: String },
    /// A number is outside its allowed range.
    #[error("{field} = {value} is out of range: {reason}")]
    OutOfRange { field: String, value: String, reason: String },
    /// A floating-point value is NaN or infinite where a finite value is required.
    #[error("{field} = {value} is not finite")]
    NonFinite { field: String, value: f64 },
    /// A string or list is longer than [`crate::Limits`] allows.
    #[error("{field} has length {len}, limit {limit}")]
    TooLong { field: String, len: usize, limit: usize },
    /// A field's content is invalid for another reason (bad id, missing JPEG marker ...).
    #[error("{field} is invalid: {reason}")]
    Invalid { field: String, reason: String },
    /// A hazard report embedded in a message failed its own validation.
    #[error("{field}: {source}")]
    Report { field: String, source: ReportError },
    /// Serialisation failed (only for messages that cannot be represented).
    #[error("cannot encode {what}: {reason}")]
    Encode { what: &'static str, reason: String },
}

impl WireError {
    pub(crate) fn out_of_range(
        field: impl Into<String>,
        value: impl ToString,
        reason: impl Into<String>,
    ) -> Self {
        WireError::OutOfRange {
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    /// Wraps a hazard report's error found at `prefix` (`""` for a top-level report); the
    /// resulting error's field is the full path, e.g. `report.hazards[0].anxiety`.
    pub fn from_report(prefix: &str, source: ReportError) -> Self {
        let field = match (&source, prefix) {
            (ReportError::Field { field, .. }, "") => field.clone(),
            (ReportError::Field { field, .. }, prefix) => format!("{prefix}.{field}"),
            (_, "") => "report".to_string(),
            (_, prefix) => prefix.to_string(),
        };
        WireError::Report { field, source }
    }

    pub(crate) fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        WireError::Invalid { field: field.into(), reason: reason.into() }
    }

    /// The field the error names, if it is about one field of a message.
    pub fn field(&self) -> Option<&str> {
        match self {
            WireError::ShapeMismatch { field, .. }
            | WireError::OutOfRange { field, .. }
            | WireError::NonFinite { field, .. }
            | WireError::TooLong { field, .. }
            | WireError::Invalid { field, .. }
            | WireError::Report { field, .. } => Some(field),
            _ => None,
        }
    }
}

/// Why a hazard report was rejected; names the offending field.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum ReportError {
    #[error("hazard report is {size} bytes, limit {limit}")]
    TooLarge { size: usize, limit: usize },
    #[error("hazard report is not valid JSON: {0}")]
    Json(String),
    #[error("hazard report field `{field}` is invalid: {reason}")]
    Field { field: String, reason: String },
}
