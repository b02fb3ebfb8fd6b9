//! The edge's local HTTP endpoint (axum) for healthchecks, dashboards and tests:
//! `/healthz`, `/status`, `/hazards` and `/metrics`, all served from the core loop's
//! last status publish, so a request never waits on or slows the frame loop.

use std::net::SocketAddr;
use std::time::Duration;

use anyhow::Context;
use axum::Router;
use axum::extract::State;
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use tokio::sync::oneshot;
use tokio::task::JoinHandle;
use tracing::{info, warn};

use super::metrics;
use super::status_feed::StatusReader;

#[derive(Clone)]
struct AppState {
    reader: StatusReader,
    unhealthy_after: Duration,
}

impl AppState {
    fn core_alive(&self) -> bool {
        self.reader.heartbeat_age().is_some_and(|age| age <= self.unhealthy_after)
    }
}

/// A running HTTP server; [`HttpServer::stop`] ends it.
pub struct HttpServer {
    shutdown: oneshot::Sender<()>,
    task: JoinHandle<()>,
}

impl HttpServer {
    /// Binds `listen` and serves in the background on the current tokio runtime.
    pub async fn start(
        listen: SocketAddr,
        reader: StatusReader,
        unhealthy_after: Duration,
    ) -> anyhow::Result<Self> {
        let listener = tokio::net::TcpListener::bind(listen)
            .await
            .with_context(|| format!("cannot listen for HTTP on {listen}"))?;
        let local_addr = listener.local_addr().context("no local address")?;
        let app = router(AppState { reader, unhealthy_after });
        let (shutdown, stop) = oneshot::channel::<()>();
        let task = tokio::spawn(async move {
            let served = axum::serve(listener, app).with_graceful_shutdown(async {
                let _ = stop.await;
            });
            if let Err(e) = served.await {
                warn!(error = %e, "HTTP server failed");
            }
        });
        info!(%local_addr, "HTTP endpoint listening");
        Ok(Self { shutdown, task })
    }

    /// Stops accepting connections and waits (bounded) for open requests to finish.
    pub async fn stop(self) {
        let _ = self.shutdown.send(());
        if tokio::time::timeout(Duration::from_secs(5), self.task).await.is_err() {
            warn!("HTTP server did not stop in time");
        }
    }
}

fn router(state: AppState) -> Router {
    Router::new()
        .route("/healthz", get(healthz))
        .route("/status", get(status))
        .route("/hazards", get(hazards))
        .route("/metrics", get(metrics_page))
        .with_state(state)
}

fn text(code: StatusCode, body: String) -> Response {
    (code, [(header::CONTENT_TYPE, "text/plain; charset=utf-8")], body).into_response()
}

async fn healthz(State(state): State<AppState>) -> Response {
    match state.reader.heartbeat_age() {
        Some(age) if age <= state.unhealthy_after => text(StatusCode::OK, "ok\n".into()),
        Some(age) => text(
            StatusCode::SERVICE_UNAVAILABLE,
            format!("core loop stalled: last tick {:.1} s ago\n", age.as_secs_f64()),
        ),
        None => text(StatusCode::SERVICE_UNAVAILABLE, "core loop stopped\n".into()),
    }
}

fn json_or_unavailable(body: Option<axum::body::Bytes>) -> Response {
    match body {
        Some(bytes) => ([(header::CONTENT_TYPE, "application/json")], bytes).into_response(),
        None => text(StatusCode::SERVICE_UNAVAILABLE, "no status published yet\n".into()),
    }
}

async fn status(State(state): State<AppState>) -> Response {
    json_or_unavailable(state.reader.latest().map(|p| p.status_json.clone()))
}

async fn hazards(State(state): State<AppState>) -> Response {
    json_or_unavailable(state.reader.latest().map(|p| p.hazards_json.clone()))
}

async fn metrics_page(State(state): State<AppState>) -> Response {
    let latest = state.reader.latest();
    let body = metrics::render(latest.as_ref().map(|p| &p.status), state.core_alive());
    ([(header::CONTENT_TYPE, metrics::CONTENT_TYPE)], body).into_response()
}
