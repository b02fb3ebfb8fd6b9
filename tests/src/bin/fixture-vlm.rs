//! A fixture OpenAI-compatible VLM server for the compose and process tests: answers LaC's
//! hazard reasoner and emotion evaluator requests with canned replies read from a file,
//! after a configurable latency, and counts the requests it served by kind.
//!
//! ```text
//! fixture-vlm --listen 0.0.0.0:8080 --replies deploy/compose/vlm-replies.json --latency-ms 500
//! ```
//!
//! The replies file holds one answer per stage, each either a JSON object (sent as the
//! message content, serialised) or a string (sent verbatim):
//! `{"reasoner": {"description": ..., "hazardous_objects": [...]}, "evaluator": {"evaluations": [...]}}`.

use anyhow::Context;
use axum::Router;
use axum::body::Bytes;
use axum::extract::State;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use clap::Parser;
use lac_shared::process::ShutdownSignals;
use serde_json::{Value, json};
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

#[derive(Parser)]
#[command(about = "OpenAI-compatible fixture VLM answering LaC's reasoner and evaluator")]
struct Args {
    /// Address to listen on.
    #[arg(long, default_value = "127.0.0.1:8080", env = "FIXTURE_VLM_LISTEN")]
    listen: SocketAddr,
    /// JSON file with the `reasoner` and `evaluator` answers.
    #[arg(long, env = "FIXTURE_VLM_REPLIES")]
    replies: PathBuf,
    /// Delay before each answer, in milliseconds.
    #[arg(long, default_value_t = 500, env = "FIXTURE_VLM_LATENCY_MS")]
    latency_ms: u64,
    /// Requests for this model are evaluator requests when neither the response format
    /// nor the system prompt tells the stage.
    #[arg(long, default_value = "gpt-4o-mini")]
    evaluator_model: String,
}

/// Which LaC stage a chat request comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stage {
    Reasoner,
    Evaluator,
}

/// The canned message contents, one per stage.
struct Replies {
    reasoner: String,
    evaluator: String,
}

impl Replies {
    fn load(path: &std::path::Path) -> anyhow::Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read replies file {}", path.display()))?;
        let value: Value = serde_json::from_str(&text)
            .with_context(|| format!("replies file {} is not JSON", path.display()))?;
        let content = |stage: &str| -> anyhow::Result<String> {
            match value.get(stage) {
                Some(Value::String(text)) => Ok(text.clone()),
                Some(answer @ Value::Object(_)) => Ok(answer.to_string()),
                Some(_) => {
                    anyhow::bail!("`{stage}` in {} must be an object or a string", path.display())
                }
                None => anyhow::bail!("replies file {} has no `{stage}` answer", path.display()),
            }
        };
        Ok(Self { reasoner: content("reasoner")?, evaluator: content("evaluator")? })
    }
}

#[derive(Default)]
struct Counters {
    reasoner: AtomicU64,
    evaluator: AtomicU64,
    rejected: AtomicU64,
}

struct Shared {
    replies: Replies,
    latency: Duration,
    evaluator_model: String,
    counters: Counters,
}

/// The text of a message's `content`, whether a string or a list of parts.
fn message_text(message: &Value) -> String {
    match &message["content"] {
        Value::String(text) => text.clone(),
        Value::Array(parts) => {
            parts.iter().filter_map(|part| part["text"].as_str()).collect::<Vec<_>>().join("\n")
        }
        _ => String::new(),
    }
}

/// Tells the stage by the JSON schema's name, then the system prompt, then the model.
fn stage_of(body: &Value, evaluator_model: &str) -> Stage {
    match body["response_format"]["json_schema"]["name"].as_str() {
        Some("anxiety_scores") => return Stage::Evaluator,
        Some("hazard_reasoning") => return Stage::Reasoner,
        _ => {}
    }
    let system = body["messages"]
        .as_array()
        .and_then(|messages| messages.iter().find(|m| m["role"] == "system"))
        .map(message_text)
        .unwrap_or_default()
        .to_lowercase();
    if system.contains("\"evaluations\"") || system.contains("anxious") {
        return Stage::Evaluator;
    }
    if system.contains("hazard reasoner") || system.contains("hazardous_objects") {
        return Stage::Reasoner;
    }
    if body["model"].as_str() == Some(evaluator_model) { Stage::Evaluator } else { Stage::Reasoner }
}

fn completion(model: &str, content: &str, prompt_chars: usize) -> Value {
    let created = SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
    let prompt_tokens = (prompt_chars / 4) as u64;
    let completion_tokens = (content.len() / 4) as u64;
    json!({
        "id": format!("chatcmpl-fixture-{created}-{prompt_chars}"),
        "object": "chat.completion",
        "created": created,
        "model": model,
        "choices": [{
            "index": 0,
            "message": { "role": "assistant", "content": content },
            "finish_reason": "stop",
            "logprobs": null
        }],
        "usage": {
            "prompt_tokens": prompt_tokens,
            "completion_tokens": completion_tokens,
            "total_tokens": prompt_tokens + completion_tokens
        }
    })
}

fn error(status: StatusCode, message: &str) -> Response {
    let body = json!({ "error": { "message": message, "type": "invalid_request_error" } });
    (status, axum::Json(body)).into_response()
}

async fn chat(State(shared): State<Arc<Shared>>, body: Bytes) -> Response {
    let Ok(request) = serde_json::from_slice::<Value>(&body) else {
        shared.counters.rejected.fetch_add(1, Ordering::Relaxed);
        return error(StatusCode::BAD_REQUEST, "request body is not JSON");
    };
    if !request["messages"].is_array() {
        shared.counters.rejected.fetch_add(1, Ordering::Relaxed);
        return error(StatusCode::BAD_REQUEST, "`messages` must be a list");
    }
    let stage = stage_of(&request, &shared.evaluator_model);
    let (counter, content) = match stage {
        Stage::Reasoner => (&shared.counters.reasoner, &shared.replies.reasoner),
        Stage::Evaluator => (&shared.counters.evaluator, &shared.replies.evaluator),
    };
    counter.fetch_add(1, Ordering::Relaxed);
    tracing::info!(?stage, model = request["model"].as_str().unwrap_or(""), "chat completion");
    tokio::time::sleep(shared.latency).await;
    let model = request["model"].as_str().unwrap_or("fixture-vlm");
    axum::Json(completion(model, content, body.len())).into_response()
}

async fn models(State(shared): State<Arc<Shared>>) -> axum::Json<Value> {
    let entry =
        |id: &str| json!({ "id": id, "object": "model", "created": 0, "owned_by": "lac-fixture" });
    axum::Json(json!({
        "object": "list",
        "data": [entry("gpt-4o-2024-11-20"), entry(&shared.evaluator_model)]
    }))
}

async fn stats(State(shared): State<Arc<Shared>>) -> axum::Json<Value> {
    let reasoner = shared.counters.reasoner.load(Ordering::Relaxed);
    let evaluator = shared.counters.evaluator.load(Ordering::Relaxed);
    let rejected = shared.counters.rejected.load(Ordering::Relaxed);
    axum::Json(json!({
        "requests": { "reasoner": reasoner, "evaluator": evaluator, "rejected": rejected },
        "total": reasoner + evaluator + rejected,
        "latency_ms": shared.latency.as_millis() as u64
    }))
}

#[tokio::main]
async fn main() -> anyhow::Result<()> {
    lac_shared::process::init_logging("info");
    let mut signals = ShutdownSignals::new().context("cannot watch SIGTERM and SIGINT")?;
    let args = Args::parse();
    let shared = Arc::new(Shared {
        replies: Replies::load(&args.replies)?,
        latency: Duration::from_millis(args.latency_ms),
        evaluator_model: args.evaluator_model,
        counters: Counters::default(),
    });
    let app = Router::new()
        .route("/v1/chat/completions", post(chat))
        .route("/chat/completions", post(chat))
        .route("/v1/models", get(models))
        .route("/healthz", get(|| async { "ok\n" }))
        .route("/stats", get(stats))
        .with_state(shared);
    let listener = tokio::net::TcpListener::bind(args.listen)
        .await
        .with_context(|| format!("cannot listen on {}", args.listen))?;
    tracing::info!(listen = %listener.local_addr()?, "fixture VLM ready");
    let shutdown = async move {
        let signal = signals.next().await;
        tracing::info!(signal, "stopping");
    };
    axum::serve(listener, app).with_graceful_shutdown(shutdown).await?;
    Ok(())
}
