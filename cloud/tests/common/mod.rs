//! Test support: a scripted OpenAI-compatible server on 127.0.0.1 that records what it
//! was sent, and small helpers (JPEG images, keyframes, free ports).

#![allow(dead_code)]

use axum::Router;
use axum::body::Bytes;
use axum::extract::State;
use axum::http::{HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::post;
use lac_shared::KeyframeRequest;
use serde_json::{Value, json};
use std::collections::VecDeque;
use std::net::SocketAddr;
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// One scripted answer of the fixture.
#[derive(Debug, Clone)]
pub enum Scripted {
    /// 200 with a chat completion whose message content is this text.
    Content(String),
    /// An HTTP error status with an optional `Retry-After` header.
    Status { code: u16, retry_after: Option<String> },
    /// The content, after a delay.
    Slow(Duration, String),
    /// 200 with a body of this many bytes.
    Oversized(usize),
}

/// A request the fixture received.
#[derive(Debug, Clone)]
pub struct Recorded {
    pub headers: HeaderMap,
    pub body: Value,
    pub at: std::time::Instant,
}

impl Recorded {
    pub fn model(&self) -> &str {
        self.body["model"].as_str().unwrap_or("")
    }
    pub fn system(&self) -> &str {
        self.body["messages"][0]["content"].as_str().unwrap_or("")
    }
    pub fn user_text(&self) -> &str {
        self.body["messages"][1]["content"][0]["text"].as_str().unwrap_or("")
    }
    pub fn image_url(&self) -> &str {
        self.body["messages"][1]["content"][1]["image_url"]["url"].as_str().unwrap_or("")
    }
}

#[derive(Default)]
struct Shared {
    script: Mutex<VecDeque<Scripted>>,
    received: Mutex<Vec<Recorded>>,
}

/// The running fixture server.
pub struct Fixture {
    pub addr: SocketAddr,
    shared: Arc<Shared>,
}

pub fn completion(model: &str, content: &str) -> Value {
    json!({
        "id": "chatcmpl-fixture", "object": "chat.completion", "model": model,
        "choices": [{ "index": 0, "message": { "role": "assistant", "content": content }, "finish_reason": "stop" }]
    })
}

async fn chat(State(shared): State<Arc<Shared>>, headers: HeaderMap, body: Bytes) -> Response {
    let body: Value = serde_json::from_slice(&body).unwrap_or(Value::Null);
    let model = body["model"].as_str().unwrap_or("").to_string();
    shared.received.lock().unwrap().push(Recorded { headers, body, at: std::time::Instant::now() });
    let next = shared.script.lock().unwrap().pop_front();
    match next {
        None => (StatusCode::IM_A_TEAPOT, "fixture script exhausted").into_response(),
        Some(Scripted::Content(text)) => axum::Json(completion(&model, &text)).into_response(),
        Some(Scripted::Slow(delay, text)) => {
            tokio::time::sleep(delay).await;
            axum::Json(completion(&model, &text)).into_response()
        }
        Some(Scripted::Status { code, retry_after }) => {
            let mut response =
                (StatusCode::from_u16(code).unwrap(), r#"{"error":{"message":"scripted"}}"#)
                    .into_response();
            if let Some(value) = retry_after {
                response.headers_mut().insert("retry-after", value.parse().unwrap());
            }
            response
        }
        Some(Scripted::Oversized(n)) => {
            let filler = "x".repeat(n);
            axum::Json(completion(&model, &filler)).into_response()
        }
    }
}

impl Fixture {
    pub async fn start(script: Vec<Scripted>) -> Self {
        let shared = Arc::new(Shared {
            script: Mutex::new(script.into()),
            received: Mutex::new(Vec::new()),
        });
        let app =
            Router::new().route("/v1/chat/completions", post(chat)).with_state(shared.clone());
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let addr = listener.local_addr().unwrap();
        tokio::spawn(async move { axum::serve(listener, app).await.unwrap() });
        Self { addr, shared }
    }

    pub fn base_url(&self) -> String {
        format!("http://{}/v1", self.addr)
    }

    pub fn received(&self) -> Vec<Recorded> {
        self.shared.received.lock().unwrap().clone()
    }
}

/// A JPEG of one colour.
pub fn jpeg(width: u32, height: u32, rgb: [u8; 3]) -> Vec<u8> {
    let img = image::RgbImage::from_pixel(width, height, image::Rgb(rgb));
    let mut out = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, 90).encode_image(&img).unwrap();
    out
}

pub fn keyframe(robot: &str, seq: u64, jpeg: Vec<u8>, previous: &[&str]) -> KeyframeRequest {
    KeyframeRequest {
        robot_id: robot.into(),
        seq,
        stamp: seq as f64 * 0.25,
        jpeg,
        previous_labels: previous.iter().map(|s| s.to_string()).collect(),
        annotations: Vec::new(),
        sign_texts: Vec::new(),
    }
}

pub const REASONER_OK: &str = r#"{"description":"A corridor with a door.","object_list":["closed door","wall"],"hazard_reasoning":"The closed door may swing open into the corridor.","hazardous_objects":["closed door","Wet floor sign"]}"#;
pub const EVALUATOR_OK: &str = r#"{"evaluations":[{"label":"closed door","anxiety_reasoning":"It may open into me.","anxiety_score":2},{"label":"wet floor sign","anxiety_reasoning":"I may slip.","anxiety_score":"3"}]}"#;

/// A cloud config for tests: zenoh peer listening on `zenoh_port` (multicast off),
/// HTTP on a free loopback port, the report log in `dir`.
pub fn cloud_config(zenoh_port: u16, dir: &std::path::Path) -> lac_cloud::config::CloudConfig {
    let mut config = lac_cloud::config::CloudConfig {
        zenoh: lac_tests::loopback_peer(Some(zenoh_port), &[]),
        ..Default::default()
    };
    config.http.listen = "127.0.0.1:0".parse().unwrap();
    config.store.dir = dir.join("reports");
    config.service.cloud_id = "test-cloud".into();
    config.service.shutdown_grace_s = 5.0;
    config
}

/// A zenoh peer that connects to the cloud at `zenoh_port` (multicast off).
pub async fn edge_session(zenoh_port: u16) -> zenoh::Session {
    lac_shared::process::open_session(&lac_tests::loopback_peer(None, &[zenoh_port])).await.unwrap()
}

/// Waits until the cloud's liveliness token is visible from `session`.
pub async fn wait_for_cloud(session: &zenoh::Session) {
    let keys = lac_shared::KeySpace::default();
    for _ in 0..100 {
        let replies = session.liveliness().get(keys.health_cloud_wildcard()).await.unwrap();
        if replies.recv_async().await.is_ok() {
            return;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    panic!("the cloud's liveliness token never appeared");
}

/// Queries `lac/cloud/reason/{robot}`; `Ok(Some(report))`, `Err(error payload)`, or
/// `Ok(None)` when no reply came (cloud unavailable).
pub async fn query_reason(
    session: &zenoh::Session,
    keyframe: &KeyframeRequest,
    timeout: Duration,
) -> Result<Option<lac_shared::HazardReport>, String> {
    let keys = lac_shared::KeySpace::default();
    let key = keys.reason(&lac_shared::RobotId::new(keyframe.robot_id.clone()).unwrap());
    query_raw(session, &key, keyframe.encode().unwrap(), timeout).await
}

pub async fn query_raw(
    session: &zenoh::Session,
    key: &str,
    payload: Vec<u8>,
    timeout: Duration,
) -> Result<Option<lac_shared::HazardReport>, String> {
    let replies = session.get(key).payload(payload).timeout(timeout).await.unwrap();
    match replies.recv_async().await {
        Err(_) => Ok(None),
        Ok(reply) => match reply.result() {
            Ok(sample) => {
                Ok(Some(lac_shared::HazardReport::from_json(&sample.payload().to_bytes()).unwrap()))
            }
            Err(error) => Err(String::from_utf8_lossy(&error.payload().to_bytes()).into_owned()),
        },
    }
}
