//! CDR encoding and decoding of ROS 2 messages with the `cdr` crate: little-endian with
//! the 4-byte encapsulation header `00 01 00 00` as ROS 2 writes it; big-endian
//! (`00 00 ..`) is accepted on decode. Decoding is bounded by the payload size.

use super::cdr_bounds::{ByteOrder, checked_length};
use super::error::CdrError;
use super::msgs::RosMessage;
use super::schema::embedded_schema;

/// Length of the encapsulation header.
pub const ENCAPSULATION_HEADER_LEN: usize = 4;

/// Trailing bytes tolerated after the message: DDS pads payloads to a multiple of four.
const MAX_TRAILING_PADDING: usize = 3;

/// Serialises `msg` as little-endian CDR with the encapsulation header.
pub fn encode<T: RosMessage>(msg: &T) -> Result<Vec<u8>, CdrError> {
    cdr::serialize::<_, _, cdr::CdrLe>(msg, cdr::Infinite)
        .map_err(|e| CdrError::new(T::TYPE_NAME, format!("cannot encode: {e}")))
}

/// Decodes a CDR payload (encapsulation header first) as `T`. Lengths are checked
/// against the bytes present before any allocation; more than 3 trailing bytes after
/// the message are an error.
pub fn decode<T: RosMessage>(bytes: &[u8]) -> Result<T, CdrError> {
    let fail = |reason: String| CdrError::new(T::TYPE_NAME, reason);
    let header = bytes.get(..ENCAPSULATION_HEADER_LEN).ok_or_else(|| {
        fail(format!("{} bytes is shorter than the 4-byte encapsulation header", bytes.len()))
    })?;
    let order = match (header[0], header[1]) {
        (0, 1) => ByteOrder::Little,
        (0, 0) => ByteOrder::Big,
        (a, b) => {
            return Err(fail(format!(
                "encapsulation {a:02x} {b:02x} is not plain CDR (expected 00 01 or 00 00)"
            )));
        }
    };
    let body = &bytes[ENCAPSULATION_HEADER_LEN..];
    let schema = embedded_schema().map_err(|e| fail(e.to_string()))?;
    let spec = schema.get(T::TYPE_NAME).map_err(|e| fail(e.to_string()))?;
    let used = checked_length(schema, spec, body, order).map_err(&fail)?;
    let trailing = body.len() - used;
    if trailing > MAX_TRAILING_PADDING {
        return Err(fail(format!("{trailing} bytes after the end of the message")));
    }
    cdr::deserialize_from::<_, T, _>(bytes, cdr::Bounded(bytes.len() as u64))
        .map_err(|e| fail(format!("cannot decode: {e}")))
}
