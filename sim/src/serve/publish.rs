//! Periodic and event-driven publications of `lac-sim serve`: the route goal each time
//! the edge's liveliness token appears (so a restarted edge gets it again), and the run
//! state as JSON on `{prefix}/sim/{id}/status`.

use std::sync::Arc;
use std::time::Duration;

use lac_shared::Goal;
use tokio::sync::mpsc::UnboundedReceiver;
use tracing::{info, warn};

use super::state::{Counters, SharedState};

/// Publishes `goal` on `key` once per appearance of the edge's token.
pub async fn publish_goals(
    session: zenoh::Session,
    key: String,
    goal: Goal,
    enabled: bool,
    mut edge_appeared: UnboundedReceiver<()>,
    shared: Arc<SharedState>,
) {
    let payload = match goal.to_json() {
        Ok(p) => p,
        Err(e) => {
            warn!(error = %e, "the route goal cannot be encoded; no goal will be published");
            return;
        }
    };
    while edge_appeared.recv().await.is_some() {
        if !enabled {
            info!("edge appeared; goal publishing is off (--no-goal)");
            continue;
        }
        match session.put(&key, payload.clone()).await {
            Ok(()) => {
                Counters::bump(&shared.counters.goals_published);
                shared.recording.goal(goal);
                info!(%key, x = goal.x, y = goal.y, "goal published");
            }
            Err(e) => warn!(%key, error = %e, "cannot publish the goal"),
        }
    }
}

/// Publishes the run state on `key` every `period` until aborted.
pub async fn publish_status(
    session: zenoh::Session,
    key: String,
    period: Duration,
    shared: Arc<SharedState>,
) {
    let mut ticks = tokio::time::interval(period);
    ticks.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    loop {
        ticks.tick().await;
        let json = match serde_json::to_vec(&shared.status()) {
            Ok(j) => j,
            Err(e) => {
                warn!(error = %e, "cannot encode the run state");
                continue;
            }
        };
        if let Err(e) = session.put(&key, json).await
            && let Some(suppressed) = shared.warn_allowed("status_publish")
        {
            warn!(%key, suppressed, error = %e, "cannot publish the run state");
        }
    }
}
