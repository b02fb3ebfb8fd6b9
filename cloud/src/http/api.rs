//! Routes and handlers of the HTTP API. Every error is a JSON body
//! `{"error": "..."}` with a 4xx/5xx status that says what was wrong.

use crate::http::{auth, costmap_image, dashboard};
use crate::metrics::Metrics;
use crate::reason::ReasonError;
use crate::schedule::Scheduler;
use crate::state::{FleetState, LinkState};
use crate::store::{LogRecord, ReportLog, now_unix_ms};
use axum::body::Bytes;
use axum::extract::{DefaultBodyLimit, Path, Query, Request, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::middleware::{self, Next};
use axum::response::{Html, IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use lac_shared::{Hazard, KeyframeRequest, Limits};
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::collections::BTreeMap;
use std::sync::Arc;

/// Everything the handlers share.
pub struct AppState {
    pub store: Arc<ReportLog>,
    pub fleet: Arc<FleetState>,
    pub scheduler: Arc<Scheduler>,
    pub metrics: Arc<Metrics>,
    pub limits: Limits,
    /// Required bearer token, if any. Never logged or served.
    pub token: Option<String>,
    pub max_history: usize,
}

fn error(status: StatusCode, message: impl Into<String>) -> Response {
    (status, Json(json!({ "error": message.into() }))).into_response()
}

fn no_store(mut response: Response) -> Response {
    response.headers_mut().insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    response
}

/// The router; `max_body_bytes` bounds request bodies.
pub fn router(state: Arc<AppState>, max_body_bytes: usize) -> Router {
    let protected = Router::new()
        .route("/", get(page))
        .route("/metrics", get(metrics))
        .route("/api/v1/robots", get(robots))
        .route("/api/v1/robots/{id}/reports", get(reports))
        .route("/api/v1/robots/{id}/reports/latest", get(latest_report))
        .route("/api/v1/robots/{id}/keyframe/latest.jpg", get(latest_keyframe))
        .route("/api/v1/robots/{id}/costmap", get(costmap_info))
        .route("/api/v1/robots/{id}/costmap.png", get(costmap_png))
        .route("/api/v1/reason", post(reason))
        .route_layer(middleware::from_fn_with_state(state.clone(), require_token));
    Router::new()
        .route("/healthz", get(healthz))
        .merge(protected)
        .fallback(|| async { error(StatusCode::NOT_FOUND, "no such route") })
        .layer(DefaultBodyLimit::max(max_body_bytes))
        .with_state(state)
}

async fn require_token(
    State(state): State<Arc<AppState>>,
    request: Request,
    next: Next,
) -> Response {
    match &state.token {
        Some(token) if !auth::authorized(token, request.headers(), request.uri()) => {
            error(StatusCode::UNAUTHORIZED, "missing or wrong bearer token")
        }
        _ => next.run(request).await,
    }
}

async fn healthz(State(state): State<Arc<AppState>>) -> Response {
    Json(json!({
        "status": "ok",
        "backend": state.scheduler.source(),
        "busy_robots": state.scheduler.busy_robots(),
    }))
    .into_response()
}

async fn page() -> Response {
    no_store(Html(dashboard::PAGE).into_response())
}

async fn metrics(State(state): State<Arc<AppState>>) -> Response {
    let mut response = state.metrics.encode().into_response();
    response.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/openmetrics-text; version=1.0.0; charset=utf-8"),
    );
    response
}

/// One robot in `GET /api/v1/robots`.
#[derive(Debug, Serialize)]
struct RobotEntry {
    robot_id: String,
    link: Option<LinkState>,
    edge_alive: Option<bool>,
    last_seen_unix_ms: Option<u64>,
    queries: u64,
    records: usize,
    failures: usize,
    last_record_unix_ms: Option<u64>,
    latest_keyframe_seq: Option<u64>,
    latest_report_seq: Option<u64>,
    latest_hazards: Vec<Hazard>,
    has_keyframe: bool,
    has_costmap: bool,
    last_error: Option<String>,
    edge_cloud_link: Option<lac_shared::CloudLink>,
}

async fn robots(State(state): State<Arc<AppState>>) -> Response {
    let now = now_unix_ms();
    let mut entries: BTreeMap<String, RobotEntry> = BTreeMap::new();
    let blank = |id: &str| RobotEntry {
        robot_id: id.to_string(),
        link: None,
        edge_alive: None,
        last_seen_unix_ms: None,
        queries: 0,
        records: 0,
        failures: 0,
        last_record_unix_ms: None,
        latest_keyframe_seq: None,
        latest_report_seq: None,
        latest_hazards: Vec::new(),
        has_keyframe: false,
        has_costmap: false,
        last_error: None,
        edge_cloud_link: None,
    };
    for summary in state.store.robots() {
        let entry =
            entries.entry(summary.robot_id.clone()).or_insert_with(|| blank(&summary.robot_id));
        entry.records = summary.records;
        entry.failures = summary.failures;
        entry.last_record_unix_ms = Some(summary.last_time_unix_ms);
        if let Some(report) = state.store.latest_report(&summary.robot_id).and_then(|r| r.report) {
            entry.latest_report_seq = Some(report.keyframe_seq);
            entry.latest_hazards = report.hazards;
        }
    }
    for id in state.fleet.robot_ids() {
        let Some(view) = state.fleet.view(&id, now) else { continue };
        let entry = entries.entry(id.clone()).or_insert_with(|| blank(&id));
        entry.link = Some(view.link);
        entry.edge_alive = view.edge_alive;
        entry.last_seen_unix_ms = Some(view.last_seen_unix_ms);
        entry.queries = view.queries;
        entry.latest_keyframe_seq = view.latest_keyframe_seq;
        entry.has_keyframe = view.has_keyframe;
        entry.has_costmap = view.has_costmap;
        entry.last_error = view.last_error;
        entry.edge_cloud_link = view.status.map(|s| s.cloud_link);
    }
    let robots: Vec<RobotEntry> = entries.into_values().collect();
    no_store(Json(json!({ "now_unix_ms": now, "robots": robots })).into_response())
}

#[derive(Debug, Deserialize)]
struct HistoryQuery {
    /// Unix time in seconds (fractions allowed).
    since: Option<f64>,
    limit: Option<usize>,
}

fn checked_id(id: &str) -> Result<(), Response> {
    lac_shared::keys::validate_id(id)
        .map_err(|e| error(StatusCode::BAD_REQUEST, format!("robot id: {e}")))
}

async fn reports(
    State(state): State<Arc<AppState>>,
    Path(id): Path<String>,
    query: Result<Query<HistoryQuery>, axum::extract::rejection::QueryRejection>,
) -> Response {
    if let Err(response) = checked_id(&id) {
        return response;
    }
    let Query(query) = match query {
        Ok(q) => q,
        Err(e) => return error(StatusCode::BAD_REQUEST, format!("query: {e}")),
    };
    let since_ms = match query.since {
        None => 0,
        Some(s) if s.is_finite() && s >= 0.0 => (s * 1000.0) as u64,
        Some(s) => {
            return error(
                StatusCode::BAD_REQUEST,
                format!("since={s} is not a Unix time in seconds"),
            );
        }
    };
    let limit = query.limit.unwrap_or(100).min(state.max_history);
    let store = state.store.clone();
    let found = tokio::task::spawn_blocking(move || store.query(&id, since_ms, limit)).await;
    match found {
        Ok(Ok(records)) => no_store(Json(json!({ "records": records })).into_response()),
        Ok(Err(e)) => error(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()),
        Err(e) => error(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()),
    }
}

async fn latest_report(State(state): State<Arc<AppState>>, Path(id): Path<String>) -> Response {
    if let Err(response) = checked_id(&id) {
        return response;
    }
    match state.store.latest_report(&id) {
        Some(record) => no_store(Json::<LogRecord>(record).into_response()),
        None => error(StatusCode::NOT_FOUND, format!("no report for robot `{id}`")),
    }
}

async fn latest_keyframe(State(state): State<Arc<AppState>>, Path(id): Path<String>) -> Response {
    if let Err(response) = checked_id(&id) {
        return response;
    }
    let Some(keyframe) = state.fleet.keyframe(&id) else {
        return error(StatusCode::NOT_FOUND, format!("no keyframe from robot `{id}` yet"));
    };
    let mut response = no_store((*keyframe.jpeg).clone().into_response());
    let headers = response.headers_mut();
    headers.insert(header::CONTENT_TYPE, HeaderValue::from_static("image/jpeg"));
    if let Ok(seq) = HeaderValue::from_str(&keyframe.seq.to_string()) {
        headers.insert("x-keyframe-seq", seq);
    }
    response
}

async fn costmap_info(State(state): State<Arc<AppState>>, Path(id): Path<String>) -> Response {
    if let Err(response) = checked_id(&id) {
        return response;
    }
    let Some(received) = state.fleet.costmap(&id) else {
        return error(StatusCode::NOT_FOUND, format!("no cost map from robot `{id}` yet"));
    };
    let m = &received.map;
    no_store(
        Json(json!({
            "robot_id": m.robot_id, "stamp": m.stamp, "width": m.width, "height": m.height,
            "resolution": m.resolution, "origin_x": m.origin_x, "origin_y": m.origin_y,
            "robot_pose": m.robot_pose, "received_unix_ms": received.received_unix_ms,
        }))
        .into_response(),
    )
}

async fn costmap_png(State(state): State<Arc<AppState>>, Path(id): Path<String>) -> Response {
    if let Err(response) = checked_id(&id) {
        return response;
    }
    let Some(received) = state.fleet.costmap(&id) else {
        return error(StatusCode::NOT_FOUND, format!("no cost map from robot `{id}` yet"));
    };
    let rendered =
        tokio::task::spawn_blocking(move || costmap_image::render_png(&received.map)).await;
    match rendered {
        Ok(Some(png)) => {
            let mut response = no_store(png.into_response());
            response
                .headers_mut()
                .insert(header::CONTENT_TYPE, HeaderValue::from_static("image/png"));
            response
        }
        _ => error(StatusCode::INTERNAL_SERVER_ERROR, "cannot draw the cost map"),
    }
}

#[derive(Debug, Deserialize)]
struct ReasonQuery {
    robot_id: Option<String>,
    seq: Option<u64>,
    stamp: Option<f64>,
    /// Previous hazardous objects, comma separated.
    prev: Option<String>,
}

async fn reason(
    State(state): State<Arc<AppState>>,
    query: Result<Query<ReasonQuery>, axum::extract::rejection::QueryRejection>,
    headers: HeaderMap,
    body: Result<Bytes, axum::extract::rejection::BytesRejection>,
) -> Response {
    let Query(query) = match query {
        Ok(q) => q,
        Err(e) => return error(StatusCode::BAD_REQUEST, format!("query: {e}")),
    };
    let body = match body {
        Ok(b) => b,
        Err(e) => return error(e.status(), format!("body: {}", e.body_text())),
    };
    let content_type =
        headers.get(header::CONTENT_TYPE).and_then(|v| v.to_str().ok()).unwrap_or("");
    if !(content_type.is_empty()
        || content_type.starts_with("image/jpeg")
        || content_type.starts_with("application/octet-stream"))
    {
        return error(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            format!("body must be image/jpeg, not {content_type}"),
        );
    }
    if body.is_empty() {
        return error(StatusCode::BAD_REQUEST, "body is empty; send the keyframe JPEG");
    }
    let now = now_unix_ms();
    let keyframe = KeyframeRequest {
        robot_id: query.robot_id.unwrap_or_else(|| "http-client".into()),
        seq: query.seq.unwrap_or(now),
        stamp: query.stamp.unwrap_or(now as f64 / 1000.0),
        jpeg: body.to_vec(),
        previous_labels: query
            .prev
            .map(|p| {
                p.split(',').map(str::trim).filter(|l| !l.is_empty()).map(str::to_owned).collect()
            })
            .unwrap_or_default(),
        annotations: Vec::new(),
        sign_texts: Vec::new(),
    };
    if let Err(e) = keyframe.validate(&state.limits) {
        state.metrics.rejected("http_invalid");
        return error(StatusCode::BAD_REQUEST, e.to_string());
    }
    if let Err(refused) = state.fleet.keyframe_received(&keyframe, now) {
        state.metrics.rejected("http_too_many_robots");
        return error(StatusCode::SERVICE_UNAVAILABLE, refused.to_string());
    }
    match state.scheduler.submit(keyframe).await {
        Ok(report) => no_store(Json(report).into_response()),
        Err(e) => {
            let status = match &e {
                ReasonError::Superseded { .. } => StatusCode::CONFLICT,
                ReasonError::ShuttingDown | ReasonError::TooManyRobots { .. } => {
                    StatusCode::SERVICE_UNAVAILABLE
                }
                ReasonError::Image(_) => StatusCode::UNPROCESSABLE_ENTITY,
                ReasonError::NoReplay { .. } => StatusCode::NOT_FOUND,
                _ => StatusCode::BAD_GATEWAY,
            };
            error(status, e.to_string())
        }
    }
}
