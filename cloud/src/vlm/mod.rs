//! The OpenAI-compatible VLM client used by the `openai` reasoning backend: request
//! building, the HTTP client with retries and limits, and API-key handling.

pub mod client;
pub mod key;
pub mod request;
pub mod retry;

pub use client::{ChatOutcome, VlmClient, VlmError, VlmSettings};
pub use key::ApiKey;
pub use request::{ChatAnswer, ChatRequest, ResponseFormatMode, Role};
pub use retry::RetryPolicy;
