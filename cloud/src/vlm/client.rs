//! The OpenAI-compatible HTTP client: `POST {base_url}/chat/completions` with connect
//! and total timeouts, bounded concurrency, a response size limit, and retries on
//! 429/5xx/timeouts with jittered exponential backoff that honours `Retry-After`.

use crate::metrics::Metrics;
use crate::seconds::{duration_s, millis_s};
use crate::vlm::key::ApiKey;
use crate::vlm::request::{AnswerError, ChatAnswer, ChatRequest, parse_answer};
use crate::vlm::retry::{RetryPolicy, parse_retry_after, parse_retry_after_ms};
use rand::SeedableRng;
use rand::rngs::SmallRng;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant, SystemTime};
use tokio::sync::Semaphore;

/// Endpoint and transport settings (`[vlm]` in the config file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VlmSettings {
    /// Base URL including the API version, e.g. `https://api.openai.com/v1`,
    /// `http://localhost:8000/v1` (vLLM), `http://localhost:11434/v1` (Ollama),
    /// `http://localhost:8080/v1` (llama.cpp server).
    pub base_url: String,
    /// Environment variable holding the API key.
    pub api_key_env: String,
    /// File holding the API key (wins over the environment variable).
    pub api_key_file: Option<PathBuf>,
    /// Limit for opening the connection, seconds.
    pub connect_timeout_s: f64,
    /// Limit for one attempt, from sending the request to the last byte of the answer, seconds.
    pub request_timeout_s: f64,
    /// VLM requests in flight at once, over all robots.
    pub max_concurrent_requests: usize,
    /// Largest accepted response body.
    pub max_response_bytes: usize,
    pub retry: RetryPolicy,
}

impl Default for VlmSettings {
    fn default() -> Self {
        Self {
            base_url: "https://api.openai.com/v1".into(),
            api_key_env: "OPENAI_API_KEY".into(),
            api_key_file: None,
            connect_timeout_s: 5.0,
            request_timeout_s: 60.0,
            max_concurrent_requests: 64,
            max_response_bytes: 2 << 20,
            retry: RetryPolicy::default(),
        }
    }
}

/// Why a chat completion failed. Never contains the API key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VlmError {
    #[error("invalid VLM settings: {0}")]
    Settings(String),
    #[error("VLM answered HTTP {status}: {body}")]
    Status { status: u16, body: String, retry_after: Option<Duration> },
    #[error("VLM request timed out after {after_ms} ms")]
    Timeout { after_ms: u64 },
    #[error("cannot connect to the VLM: {0}")]
    Connect(String),
    #[error("VLM transport error: {0}")]
    Transport(String),
    #[error("VLM response exceeds {limit} bytes")]
    TooLarge { limit: usize },
    #[error("unusable VLM response: {0}")]
    Answer(#[from] AnswerError),
    #[error("VLM asked to retry after {asked_ms} ms, longer than allowed")]
    RetryAfterTooLong { asked_ms: u128 },
    #[error("VLM failed {attempts} attempts, last: {last}")]
    GaveUp { attempts: u32, last: Box<VlmError> },
}

impl VlmError {
    fn retryable(&self) -> bool {
        match self {
            Self::Status { status, .. } => *status == 408 || *status == 429 || *status >= 500,
            Self::Timeout { .. } | Self::Connect(_) | Self::Transport(_) => true,
            _ => false,
        }
    }

    /// Short label for metrics.
    pub fn kind(&self) -> String {
        match self {
            Self::Settings(_) => "settings".into(),
            Self::Status { status, .. } => format!("http_{status}"),
            Self::Timeout { .. } => "timeout".into(),
            Self::Connect(_) => "connect".into(),
            Self::Transport(_) => "transport".into(),
            Self::TooLarge { .. } => "too_large".into(),
            Self::Answer(_) => "bad_answer".into(),
            Self::RetryAfterTooLong { .. } => "retry_after_too_long".into(),
            Self::GaveUp { last, .. } => last.kind(),
        }
    }
}

/// A successful completion and how it went.
#[derive(Debug, Clone, PartialEq)]
pub struct ChatOutcome {
    pub answer: ChatAnswer,
    pub attempts: u32,
    /// Wall time of the whole call, retries and backoff included.
    pub elapsed: Duration,
}

/// OpenAI-compatible chat-completion client shared by all robots.
pub struct VlmClient {
    http: reqwest::Client,
    endpoint: String,
    key: Option<ApiKey>,
    settings: VlmSettings,
    permits: Arc<Semaphore>,
    metrics: Arc<Metrics>,
    rng: Mutex<SmallRng>,
}

impl std::fmt::Debug for VlmClient {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VlmClient")
            .field("endpoint", &self.endpoint)
            .field("key", &self.key)
            .finish()
    }
}

/// Makes rustls use the ring crypto provider (once per process).
/// ring is used rather than aws-lc-rs to keep the build free of a C toolchain step; it
/// lacks post-quantum key exchange, which rustls flags as deprecated.
#[allow(deprecated)]
fn install_crypto_provider() {
    // Fails only when a provider is already installed, which is what we want anyway.
    let _ = rustls::crypto::ring::default_provider().install_default();
}

impl VlmClient {
    pub fn new(
        settings: VlmSettings,
        key: Option<ApiKey>,
        metrics: Arc<Metrics>,
    ) -> Result<Self, VlmError> {
        install_crypto_provider();
        let base = settings.base_url.trim_end_matches('/');
        if !(base.starts_with("http://") || base.starts_with("https://")) {
            return Err(VlmError::Settings(format!("base_url `{base}` is not an http(s) URL")));
        }
        if settings.max_concurrent_requests == 0 || settings.retry.max_attempts == 0 {
            return Err(VlmError::Settings(
                "max_concurrent_requests and retry.max_attempts must be >= 1".into(),
            ));
        }
        let http = reqwest::Client::builder()
            .connect_timeout(duration_s(settings.connect_timeout_s))
            .timeout(duration_s(settings.request_timeout_s))
            .pool_idle_timeout(Duration::from_secs(90))
            .user_agent(concat!("lac-cloud/", env!("CARGO_PKG_VERSION")))
            .build()
            .map_err(|e| VlmError::Settings(e.to_string()))?;
        let seed = SystemTime::now()
            .duration_since(SystemTime::UNIX_EPOCH)
            .map(|d| d.as_nanos() as u64)
            .unwrap_or(0);
        Ok(Self {
            http,
            endpoint: format!("{base}/chat/completions"),
            key,
            permits: Arc::new(Semaphore::new(settings.max_concurrent_requests)),
            settings,
            metrics,
            rng: Mutex::new(SmallRng::seed_from_u64(seed)),
        })
    }

    /// The URL requests go to.
    pub fn endpoint(&self) -> &str {
        &self.endpoint
    }

    /// Sends `request`, retrying what is worth retrying.
    pub async fn chat(&self, request: &ChatRequest) -> Result<ChatOutcome, VlmError> {
        let started = Instant::now();
        let body = bytes_of(request);
        let policy = &self.settings.retry;
        let mut attempt = 0u32;
        loop {
            attempt += 1;
            let result = {
                // The semaphore is never closed, so acquiring cannot fail.
                let _permit = self.permits.acquire().await;
                self.metrics.vlm_in_flight.inc();
                let result = self.attempt(reqwest::Body::from(body.clone()), &request.model).await;
                self.metrics.vlm_in_flight.dec();
                result
            };
            let failure = match result {
                Ok(answer) => {
                    self.metrics.attempt("ok");
                    return Ok(ChatOutcome {
                        answer,
                        attempts: attempt,
                        elapsed: started.elapsed(),
                    });
                }
                Err(failure) => failure,
            };
            self.metrics.attempt(&failure.kind());
            let give_up = |failure: VlmError| {
                if attempt == 1 {
                    failure
                } else {
                    VlmError::GaveUp { attempts: attempt, last: Box::new(failure) }
                }
            };
            if !failure.retryable() || attempt >= policy.max_attempts {
                return Err(give_up(failure));
            }
            let retry_after = match &failure {
                VlmError::Status { retry_after, .. } => *retry_after,
                _ => None,
            };
            if let Some(asked) = retry_after.filter(|asked| !policy.accepts_retry_after(*asked)) {
                return Err(give_up(VlmError::RetryAfterTooLong { asked_ms: asked.as_millis() }));
            }
            let delay = {
                let mut rng = self.rng.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
                policy.delay(attempt - 1, retry_after, &mut *rng)
            };
            self.metrics.retry(&failure.kind());
            tracing::warn!(endpoint = %self.endpoint, attempt, delay_ms = delay.as_millis() as u64, error = %failure, "VLM request failed, retrying");
            tokio::time::sleep(delay).await;
        }
    }

    async fn attempt(
        &self,
        body: reqwest::Body,
        requested_model: &str,
    ) -> Result<ChatAnswer, VlmError> {
        let mut builder = self
            .http
            .post(&self.endpoint)
            .header(reqwest::header::CONTENT_TYPE, "application/json")
            .body(body);
        if let Some(key) = &self.key {
            builder = builder.bearer_auth(key.expose());
        }
        let mut response = builder.send().await.map_err(|e| self.transport_error(e))?;
        let limit = self.settings.max_response_bytes;
        if response.content_length().is_some_and(|len| len > limit as u64) {
            return Err(VlmError::TooLarge { limit });
        }
        let status = response.status();
        let retry_after = retry_after_of(response.headers());
        let mut bytes = Vec::new();
        while let Some(chunk) = response.chunk().await.map_err(|e| self.transport_error(e))? {
            if bytes.len() + chunk.len() > limit {
                return Err(VlmError::TooLarge { limit });
            }
            bytes.extend_from_slice(&chunk);
        }
        if !status.is_success() {
            let text = String::from_utf8_lossy(&bytes);
            return Err(VlmError::Status {
                status: status.as_u16(),
                body: text.chars().take(300).collect(),
                retry_after,
            });
        }
        Ok(parse_answer(&bytes, requested_model)?)
    }

    fn transport_error(&self, error: reqwest::Error) -> VlmError {
        // reqwest errors name the URL, never headers, so the key cannot appear here.
        if error.is_timeout() {
            VlmError::Timeout { after_ms: millis_s(self.settings.request_timeout_s) }
        } else if error.is_connect() {
            VlmError::Connect(error_chain(&error))
        } else {
            VlmError::Transport(error_chain(&error))
        }
    }
}

fn bytes_of(request: &ChatRequest) -> bytes::Bytes {
    // Serialising a serde_json::Value cannot fail.
    bytes::Bytes::from(serde_json::to_vec(&request.body()).unwrap_or_default())
}

fn retry_after_of(headers: &reqwest::header::HeaderMap) -> Option<Duration> {
    let header = |name: &str| headers.get(name).and_then(|v| v.to_str().ok());
    header("retry-after-ms")
        .and_then(parse_retry_after_ms)
        .or_else(|| header("retry-after").and_then(|v| parse_retry_after(v, SystemTime::now())))
}

fn error_chain(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        text.push_str(": ");
        text.push_str(&cause.to_string());
        source = cause.source();
    }
    text
}
