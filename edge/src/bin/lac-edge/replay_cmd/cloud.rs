//! `--cloud`: keyframes asked of a running `lac-cloud` over zenoh exactly as the live
//! edge asks them (the encoded keyframe as a `get` on `{prefix}/cloud/reason/{id}`,
//! replies sorted by the node's reply collector, the configured query timeout).

use std::time::Duration;

use anyhow::Context;
use lac_edge::core::QueryFailure;
use lac_edge::node::QueryOutcome;
use lac_shared::{HazardReport, KeyframeRequest};

use super::live_answers::LiveReasoner;
use crate::run::cloud_query::ask;
use crate::run::config::RunConfig;

/// A zenoh session asking the cloud on the replaying robot's reason key.
pub struct CloudReasoner {
    runtime: tokio::runtime::Runtime,
    session: zenoh::Session,
    key: String,
    timeout: Duration,
}

impl CloudReasoner {
    /// Opens the session `config.zenoh` describes.
    pub fn connect(config: &RunConfig) -> anyhow::Result<Self> {
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .context("cannot start the zenoh runtime")?;
        let session = runtime
            .block_on(lac_shared::process::open_session(&config.zenoh))
            .context("cannot open the zenoh session for --cloud")?;
        let keys = config.keys()?;
        let key = keys.reason(&config.robot_id()?);
        let timeout = Duration::from_secs_f64(config.edge.cloud.query_timeout_s);
        let seen = runtime.block_on(wait_for_cloud(&session, &keys.health_cloud_wildcard()));
        if seen {
            tracing::info!(%key, ?timeout, connect = ?config.zenoh.connect, "asking the cloud");
        } else {
            tracing::warn!(%key, connect = ?config.zenoh.connect,
                "no cloud seen within {CLOUD_WAIT:?}; asking anyway");
        }
        Ok(Self { runtime, session, key, timeout })
    }
}

/// How long the replay waits for a cloud's liveliness token before its first keyframe.
const CLOUD_WAIT: Duration = Duration::from_secs(15);

/// Whether a cloud's liveliness token appears on `wildcard` within [`CLOUD_WAIT`].
async fn wait_for_cloud(session: &zenoh::Session, wildcard: &str) -> bool {
    let deadline = tokio::time::Instant::now() + CLOUD_WAIT;
    while tokio::time::Instant::now() < deadline {
        if let Ok(replies) = session.liveliness().get(wildcard).await
            && replies.recv_async().await.is_ok()
        {
            return true;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    false
}

impl LiveReasoner for CloudReasoner {
    fn ask(&mut self, request: &KeyframeRequest) -> Result<HazardReport, String> {
        let payload = request.encode().map_err(|e| {
            QueryFailure::EncodeFailed(format!("cannot encode the keyframe: {e}")).reason()
        })?;
        let outcome = self.runtime.block_on(ask(&self.session, &self.key, payload, self.timeout));
        let failure = match outcome {
            QueryOutcome::Reply(bytes) => {
                return HazardReport::from_json(&bytes)
                    .map_err(|e| QueryFailure::ReportRejected(e.to_string()).reason());
            }
            QueryOutcome::ErrorReply(text) => QueryFailure::ErrorReply(text),
            QueryOutcome::NoReply { timed_out: true } => QueryFailure::Timeout,
            QueryOutcome::NoReply { timed_out: false } => QueryFailure::Unanswered,
            QueryOutcome::Failed(text) => QueryFailure::SendFailed(text),
        };
        Err(failure.reason())
    }
}
