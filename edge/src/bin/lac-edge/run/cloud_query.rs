//! Keyframe queries to `lac/cloud/reason/{id}`: a zenoh `get` carrying the encoded
//! keyframe, with a timeout, run as a background task so frames keep flowing; the
//! replies are sorted by the node's [`ReplyCollector`] and the outcome goes back as an
//! event.

use std::sync::mpsc::Sender;
use std::time::{Duration, Instant};

use lac_edge::node::{QueryOutcome, ReplyCollector};
use tracing::debug;

use super::events::Event;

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
    /// Queries with the encoded keyframe `seq` in the background.
    pub fn launch(&self, seq: u64, payload: Vec<u8>) {
        let (session, key, timeout, events) =
            (self.session.clone(), self.key.clone(), self.timeout, self.events.clone());
        self.runtime.spawn(async move {
            let sent = Instant::now();
            let outcome = ask(&session, &key, payload, timeout).await;
            let round_trip = sent.elapsed();
            debug!(seq, ?outcome, ?round_trip, "keyframe query ended");
            let _ = events.send(Event::Query { seq, outcome, round_trip });
        });
    }
}

/// One `get`, its replies handed to a [`ReplyCollector`] until it decides.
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
    let mut collector = ReplyCollector::new();
    while let Ok(reply) = replies.recv_async().await {
        let decided = match reply.result() {
            Ok(sample) => collector.on_reply(Ok(&sample.payload().to_bytes())),
            Err(err) => collector.on_reply(Err(&err.payload().to_bytes())),
        };
        if let Some(outcome) = decided {
            return outcome;
        }
    }
    collector.finish(started.elapsed(), timeout)
}
