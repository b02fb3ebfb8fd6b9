//! The attachment rmw_zenoh puts on every published sample (AttachmentData in
//! attachment_helpers.cpp), in zenoh-ext serialization: the sequence number as a
//! little-endian `int64`, the source timestamp (nanoseconds since the Unix epoch) as a
//! little-endian `int64`, then the 16-byte source GID as a zenoh-ext sequence (LEB128
//! length 16, then the bytes): 33 bytes in all.

use crate::ros2::error::ParseError;

/// Bytes of an encoded attachment.
pub const ATTACHMENT_LEN: usize = 8 + 8 + 1 + GID_LEN;
/// Bytes of a GID (`RMW_GID_STORAGE_SIZE`).
pub const GID_LEN: usize = 16;

/// Sequence number, source timestamp and publisher GID of one sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Attachment {
    /// Per publisher, starting at 1.
    pub sequence_number: i64,
    /// Nanoseconds since the Unix epoch when the sample was published.
    pub source_timestamp: i64,
    /// The publisher's GID.
    pub source_gid: [u8; GID_LEN],
}

impl Attachment {
    /// The 33 bytes rmw_zenoh reads.
    pub fn encode(&self) -> [u8; ATTACHMENT_LEN] {
        let mut out = [0u8; ATTACHMENT_LEN];
        out[..8].copy_from_slice(&self.sequence_number.to_le_bytes());
        out[8..16].copy_from_slice(&self.source_timestamp.to_le_bytes());
        out[16] = GID_LEN as u8;
        out[17..].copy_from_slice(&self.source_gid);
        out
    }

    /// Parses an attachment received with a sample.
    pub fn decode(bytes: &[u8]) -> Result<Self, ParseError> {
        let fail = |reason: String| ParseError::Attachment(reason);
        if bytes.len() != ATTACHMENT_LEN {
            return Err(fail(format!("expected {ATTACHMENT_LEN} bytes, got {}", bytes.len())));
        }
        if bytes[16] != GID_LEN as u8 {
            return Err(fail(format!("source_gid length {} is not {GID_LEN}", bytes[16])));
        }
        let int = |range: std::ops::Range<usize>| {
            let mut raw = [0u8; 8];
            raw.copy_from_slice(&bytes[range]);
            i64::from_le_bytes(raw)
        };
        let mut source_gid = [0u8; GID_LEN];
        source_gid.copy_from_slice(&bytes[17..]);
        Ok(Self { sequence_number: int(0..8), source_timestamp: int(8..16), source_gid })
    }
}
