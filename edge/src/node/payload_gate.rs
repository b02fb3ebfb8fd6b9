//! The first check on an rgbd payload, made where it arrives: one over the payload limit
//! never takes the latest-frame slot from a good frame.

use lac_shared::Limits;

/// Admits rgbd payloads up to the payload limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PayloadGate {
    max_bytes: usize,
}

impl PayloadGate {
    pub fn new(limits: &Limits) -> Self {
        Self { max_bytes: limits.max_payload_bytes }
    }

    /// Whether a payload of `bytes` bytes may go on to decoding; when not, report it with
    /// [`super::Input::PayloadOversized`].
    pub fn admits(&self, bytes: usize) -> bool {
        bytes <= self.max_bytes
    }

    pub fn max_bytes(&self) -> usize {
        self.max_bytes
    }
}
