//! Sorting the replies of one keyframe query into its [`QueryOutcome`]: the first
//! successful reply wins, error replies count only when nothing else comes, and the
//! transport's own timeout reply counts as no reply.

use std::time::Duration;

use super::input::QueryOutcome;

/// Payload of the error reply zenoh itself delivers when a query times out (locally or
/// at a router on the way).
pub const TRANSPORT_TIMEOUT_PAYLOAD: &[u8] = b"Timeout";

/// Collects the replies of one query.
#[derive(Debug, Default)]
pub struct ReplyCollector {
    first_error: Option<String>,
    timed_out: bool,
}

impl ReplyCollector {
    pub fn new() -> Self {
        Self::default()
    }

    /// One reply: `Ok(payload)` for a successful one, `Err(payload)` for an error reply.
    /// Returns the outcome once it is decided (a successful reply ends the query).
    pub fn on_reply(&mut self, reply: Result<&[u8], &[u8]>) -> Option<QueryOutcome> {
        match reply {
            Ok(payload) => Some(QueryOutcome::Reply(payload.to_vec())),
            Err(payload) if payload == TRANSPORT_TIMEOUT_PAYLOAD => {
                self.timed_out = true;
                None
            }
            Err(payload) => {
                if self.first_error.is_none() {
                    self.first_error = Some(String::from_utf8_lossy(payload).into_owned());
                }
                None
            }
        }
    }

    /// The outcome when the replies ended without a successful one, `elapsed` after the
    /// query was sent with `timeout`.
    pub fn finish(self, elapsed: Duration, timeout: Duration) -> QueryOutcome {
        match self.first_error {
            Some(text) => QueryOutcome::ErrorReply(text),
            None => QueryOutcome::NoReply { timed_out: self.timed_out || elapsed >= timeout },
        }
    }
}
