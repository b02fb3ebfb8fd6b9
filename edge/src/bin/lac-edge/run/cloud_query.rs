//! Keyframe queries to `lac/cloud/reason/{id}`: a zenoh `get` carrying the encoded
//! keyframe, with a timeout, run as a background task so frames keep flowing; the outcome
//! goes back to the core loop as an event.

use std::sync::mpsc::Sender;
use std::time::{Duration, Instant};

use lac_shared::KeyframeRequest;
use tracing::debug;

use super::events::{Event, QueryOutcome};

/// Starts keyframe queries on the runtime.
#[derive(Clone)]
pub struct QueryLauncher {
    pub session: zenoh::Session,
    pub runtime: tokio::runtime::Handle,
    pub key: String,
    pub timeout: Duration,
    pub events: Sender<Event>,
}

impl QueryLauncher {
    /// Encodes `keyframe` and queries in the background; an encoding error is returned
    /// at once (nothing was sent).
    pub fn launch(&self, keyframe: &KeyframeRequest) -> Result<usize, String> {
        let payload = keyframe.encode().map_err(|e| format!("cannot encode the keyframe: {e}"))?;
        let bytes = payload.len();
        let (session, key, timeout, events) =
            (self.session.clone(), self.key.clone(), self.timeout, self.events.clone());
        let seq = keyframe.seq;
        self.runtime.spawn(async move {
            let sent = Instant::now();
            let outcome = ask(&session, &key, payload, timeout).await;
            let round_trip = sent.elapsed();
            debug!(seq, ?outcome, ?round_trip, "keyframe query ended");
            let _ = events.send(Event::Query { seq, outcome, round_trip });
        });
        Ok(bytes)
    }
}

/// Payload of the error reply zenoh itself delivers when a query times out (locally or
/// at a router on the way).
const ZENOH_TIMEOUT: &[u8] = b"Timeout";

/// One `get`: the first successful reply wins; error replies are kept only when nothing
/// else comes; zenoh's own timeout reply counts as no reply.
pub async fn ask(
    session: &zenoh::Session,
    key: &str,
    payload: Vec<u8>,
    timeout: Duration,
) -> QueryOutcome {
    let started = Instant::now();
    let replies = match session.get(key).payload(payload).timeout(timeout).await {
        Ok(replies) => replies,
        Err(e) => return QueryOutcome::Failed(e.to_string()),
    };
    let mut first_error = None;
    let mut timed_out = false;
    while let Ok(reply) = replies.recv_async().await {
        match reply.result() {
            Ok(sample) => return QueryOutcome::Reply(sample.payload().to_bytes().into_owned()),
            Err(err) => {
                let bytes = err.payload().to_bytes();
                if *bytes == *ZENOH_TIMEOUT {
                    timed_out = true;
                } else if first_error.is_none() {
                    first_error = Some(String::from_utf8_lossy(&bytes).into_owned());
                }
            }
        }
    }
    match first_error {
        Some(text) => QueryOutcome::ErrorReply(text),
        None => QueryOutcome::NoReply { timed_out: timed_out || started.elapsed() >= timeout },
    }
}
