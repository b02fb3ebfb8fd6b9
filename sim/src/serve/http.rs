//! The HTTP face of `lac-sim serve` (axum): health, the run state, cost-map arrivals over
//! a wall-clock window, the last edge status and hazards, and pause/resume of the world.

use std::sync::Arc;
use std::time::Instant;

use axum::Json;
use axum::Router;
use axum::extract::{Query, State};
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use serde::{Deserialize, Serialize};
use tracing::info;

use super::state::{SharedState, lock};

/// The routes, over the shared state.
pub fn router(state: Arc<SharedState>) -> Router {
    Router::new()
        .route("/healthz", get(|| async { "ok" }))
        .route("/status", get(status))
        .route("/costmaps", get(costmaps))
        .route("/edge/status", get(edge_status))
        .route("/edge/hazards", get(edge_hazards))
        .route("/pause", post(pause))
        .route("/resume", post(resume))
        .with_state(state)
}

async fn status(State(state): State<Arc<SharedState>>) -> Response {
    Json(state.status()).into_response()
}

/// `/costmaps?since_s=X&until_s=Y`: wall seconds since serve start.
#[derive(Debug, Deserialize)]
struct Window {
    #[serde(default)]
    since_s: Option<f64>,
    #[serde(default)]
    until_s: Option<f64>,
}

async fn costmaps(State(state): State<Arc<SharedState>>, Query(w): Query<Window>) -> Response {
    let since = w.since_s.unwrap_or(f64::NEG_INFINITY);
    if since.is_nan() || w.until_s.is_some_and(f64::is_nan) {
        return (StatusCode::BAD_REQUEST, "since_s and until_s must be numbers").into_response();
    }
    let mut window = lock(&state.observed).costmaps_between(since, w.until_s);
    if !window.since_s.is_finite() {
        window.since_s = 0.0;
    }
    Json(window).into_response()
}

fn last_json(value: Option<serde_json::Value>, what: &'static str) -> Response {
    match value {
        Some(v) => Json(v).into_response(),
        None => (StatusCode::NOT_FOUND, format!("no {what} received yet")).into_response(),
    }
}

async fn edge_status(State(state): State<Arc<SharedState>>) -> Response {
    let value = lock(&state.observed).edge_status().cloned();
    last_json(value, "edge status")
}

async fn edge_hazards(State(state): State<Arc<SharedState>>) -> Response {
    let value = lock(&state.observed).hazards().cloned();
    last_json(value, "hazards message")
}

/// Reply of `/pause` and `/resume`.
#[derive(Debug, Serialize)]
struct PauseReply {
    paused: bool,
    /// Whether this request changed the state.
    changed: bool,
    sim_time_s: f64,
}

fn set_paused(state: &SharedState, paused: bool) -> Response {
    let now = Instant::now();
    let mut clock = lock(&state.clock);
    let changed = if paused { clock.pause(now) } else { clock.resume(now) };
    let sim_time_s = clock.sim_at(now);
    drop(clock);
    if changed {
        info!(paused, sim_time_s, "world {}", if paused { "paused" } else { "resumed" });
    }
    Json(PauseReply { paused, changed, sim_time_s }).into_response()
}

async fn pause(State(state): State<Arc<SharedState>>) -> Response {
    set_paused(&state, true)
}

async fn resume(State(state): State<Arc<SharedState>>) -> Response {
    set_paused(&state, false)
}
