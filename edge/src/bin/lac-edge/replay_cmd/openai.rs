//! `--base-url`: keyframes asked of an OpenAI-compatible endpoint directly, through the
//! cloud's own `openai` backend (its two VLM stages, built-in prompts, client, retries),
//! without a running cloud.

use std::sync::Arc;

use anyhow::Context;
use lac_cloud::metrics::Metrics;
use lac_cloud::reason::prompts::Prompts;
use lac_cloud::reason::{OpenAiReasoner, OpenAiSettings, Reasoner};
use lac_cloud::vlm::{ApiKey, VlmClient, VlmSettings};
use lac_shared::{HazardReport, KeyframeRequest};

use super::live_answers::LiveReasoner;

/// Where and how to ask.
#[derive(Debug, Clone)]
pub struct OpenAiOptions {
    pub base_url: String,
    /// Both stages' model; `None` keeps the cloud's defaults.
    pub model: Option<String>,
    pub api_key_env: String,
    /// Limit for one VLM request, seconds.
    pub request_timeout_s: f64,
}

/// The cloud's `openai` backend on a runtime of its own.
pub struct OpenAiDirect {
    runtime: tokio::runtime::Runtime,
    reasoner: OpenAiReasoner,
}

impl OpenAiDirect {
    pub fn new(options: &OpenAiOptions) -> anyhow::Result<Self> {
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .context("cannot start the HTTP runtime")?;
        let settings = VlmSettings {
            base_url: options.base_url.clone(),
            api_key_env: options.api_key_env.clone(),
            request_timeout_s: options.request_timeout_s,
            ..VlmSettings::default()
        };
        let key = ApiKey::load(None, &options.api_key_env)
            .with_context(|| format!("cannot read the API key from ${}", options.api_key_env))?;
        let metrics = Arc::new(Metrics::new());
        let client = VlmClient::new(settings, key, metrics.clone())
            .with_context(|| format!("--base-url {}", options.base_url))?;
        let mut stages = OpenAiSettings::default();
        if let Some(model) = &options.model {
            stages.reasoner.model = model.clone();
            stages.evaluator.model = model.clone();
        }
        let reasoner = OpenAiReasoner::new(Arc::new(client), Prompts::default(), stages, metrics);
        tracing::info!(base_url = %options.base_url, model = ?options.model, "asking the VLM");
        Ok(Self { runtime, reasoner })
    }
}

impl LiveReasoner for OpenAiDirect {
    fn ask(&mut self, request: &KeyframeRequest) -> Result<HazardReport, String> {
        self.runtime.block_on(self.reasoner.reason(request)).map_err(|e| e.to_string())
    }
}
