//! The `openai` backend: the paper's two VLM stages against any OpenAI-compatible
//! endpoint — the hazard reasoner (image + previous hazards -> reasoning and hazardous
//! objects), then the emotion evaluator (reasoning + objects + image -> anxiety 1..3) —
//! with one re-ask carrying the parse error when an answer is unusable.

use crate::metrics::Metrics;
use crate::reason::backend::{BackendFailure, BoxFuture, ReasonError, Reasoner};
use crate::reason::compose::side_by_side;
use crate::reason::parse::{Evaluation, ParseError, ReasonerAnswer, parse_reasoner};
use crate::reason::prompts::{PromptFiles, Prompts, evaluator_schema, reasoner_schema};
use crate::reason::stages::{
    EVALUATOR, REASONER, StageOutcome, needs_evaluator, read_evaluator, report_from_stages,
};
use crate::vlm::{ChatRequest, ResponseFormatMode, Role, VlmClient};
use lac_shared::{HazardReport, KeyframeRequest};
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::time::Instant;

/// Model and sampling of one stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StageSettings {
    pub model: String,
    pub temperature: f64,
    pub max_tokens: u32,
    pub response_format: ResponseFormatMode,
}

impl StageSettings {
    fn with_model(model: &str, max_tokens: u32) -> Self {
        Self {
            model: model.into(),
            temperature: 0.1,
            max_tokens,
            response_format: ResponseFormatMode::JsonSchema,
        }
    }
}

impl Default for StageSettings {
    fn default() -> Self {
        Self::with_model("gpt-4o-2024-11-20", 1024)
    }
}

/// What image the evaluator sees.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EvaluatorInput {
    /// The keyframe the reasoner saw.
    #[default]
    Keyframe,
    /// The keyframe and the robot's newest image side by side.
    SideBySide,
}

/// `[reasoning.openai]` settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OpenAiSettings {
    pub reasoner: StageSettings,
    pub evaluator: StageSettings,
    pub evaluator_input: EvaluatorInput,
    /// Re-asks after an unusable answer, per stage.
    pub repair_attempts: u32,
    /// JPEG quality of side-by-side images.
    pub side_by_side_quality: u8,
    pub prompts: PromptFiles,
}

impl Default for OpenAiSettings {
    fn default() -> Self {
        Self {
            reasoner: StageSettings::with_model("gpt-4o-2024-11-20", 1024),
            evaluator: StageSettings::with_model("gpt-4o-mini", 512),
            evaluator_input: EvaluatorInput::Keyframe,
            repair_attempts: 1,
            side_by_side_quality: 85,
            prompts: PromptFiles::default(),
        }
    }
}

/// Where the evaluator gets a robot's newest image in side-by-side mode.
pub trait CurrentImage: Send + Sync {
    fn current_jpeg(&self, robot_id: &str) -> Option<Arc<Vec<u8>>>;
}

/// The two-stage VLM backend.
pub struct OpenAiReasoner {
    client: Arc<VlmClient>,
    prompts: Prompts,
    settings: OpenAiSettings,
    metrics: Arc<Metrics>,
    current: Option<Arc<dyn CurrentImage>>,
}

impl OpenAiReasoner {
    pub fn new(
        client: Arc<VlmClient>,
        prompts: Prompts,
        settings: OpenAiSettings,
        metrics: Arc<Metrics>,
    ) -> Self {
        Self { client, prompts, settings, metrics, current: None }
    }

    /// Supplies robots' newest images for [`EvaluatorInput::SideBySide`].
    pub fn with_current_images(mut self, current: Arc<dyn CurrentImage>) -> Self {
        self.current = Some(current);
        self
    }

    fn request(
        &self,
        stage: &StageSettings,
        system: &str,
        user: String,
        image: String,
    ) -> ChatRequest {
        ChatRequest {
            model: stage.model.clone(),
            system: system.into(),
            user_text: user,
            image_data_url: Some(image),
            follow_up: Vec::new(),
            format: stage.response_format,
            schema_name: String::new(),
            schema: serde_json::Value::Null,
            temperature: stage.temperature,
            max_tokens: stage.max_tokens,
        }
    }

    /// Sends `request`, parses the answer, and re-asks with the error when it is unusable.
    async fn ask<T>(
        &self,
        stage: &'static str,
        mut request: ChatRequest,
        parse: impl Fn(&str) -> Result<T, ParseError>,
    ) -> Result<(T, String), ReasonError> {
        let mut attempts = 0;
        loop {
            attempts += 1;
            let outcome = self
                .client
                .chat(&request)
                .await
                .map_err(|error| ReasonError::Vlm { stage, error: BackendFailure::new(error) })?;
            let content = outcome.answer.content;
            match parse(&content) {
                Ok(value) => return Ok((value, outcome.answer.model)),
                Err(error) => {
                    self.metrics.parse_failure(stage);
                    tracing::warn!(stage, attempts, %error, "unusable VLM answer");
                    if attempts > self.settings.repair_attempts {
                        return Err(ReasonError::Parse { stage, attempts, error });
                    }
                    self.metrics.repair(stage);
                    let shown: String = content.chars().take(8_000).collect();
                    request.follow_up.push((Role::Assistant, shown));
                    request.follow_up.push((
                        Role::User,
                        format!(
                            "Your previous answer could not be used: {error}. Answer again with \
                             only the JSON object, in exactly the format described."
                        ),
                    ));
                }
            }
        }
    }

    async fn run(&self, keyframe: &KeyframeRequest) -> Result<HazardReport, ReasonError> {
        let image = ChatRequest::jpeg_data_url(&keyframe.jpeg);
        let previous: Vec<String> =
            keyframe.previous_labels.iter().map(|l| lac_shared::normalize_label(l)).collect();
        let mut request = self.request(
            &self.settings.reasoner,
            &self.prompts.reasoner_system,
            self.prompts.reasoner_user(&previous),
            image.clone(),
        );
        request.schema_name = "hazard_reasoning".into();
        request.schema = reasoner_schema();
        let started = Instant::now();
        let (answer, reasoner_model): (ReasonerAnswer, String) =
            self.ask(REASONER, request, parse_reasoner).await?;
        let reasoner_time = started.elapsed();
        self.metrics.stage(REASONER, reasoner_time);
        let mut evaluation = None;
        if needs_evaluator(&answer) {
            let (evaluator_image, side) = self.evaluator_image(keyframe, image)?;
            let mut request = self.request(
                &self.settings.evaluator,
                &self.prompts.evaluator_system,
                self.prompts.evaluator_user(
                    &answer.hazard_reasoning,
                    &answer.hazardous_objects,
                    side,
                ),
                evaluator_image,
            );
            request.schema_name = "anxiety_scores".into();
            request.schema = evaluator_schema();
            let started = Instant::now();
            let hazardous = answer.hazardous_objects.clone();
            let (scores, evaluator_model): (Vec<Evaluation>, String) =
                self.ask(EVALUATOR, request, |text| read_evaluator(&hazardous, text)).await?;
            let evaluator_time = started.elapsed();
            self.metrics.stage(EVALUATOR, evaluator_time);
            evaluation = Some(StageOutcome {
                value: scores,
                model: evaluator_model,
                latency_ms: evaluator_time.as_secs_f64() * 1e3,
            });
        }
        let reasoner = StageOutcome {
            value: answer,
            model: reasoner_model,
            latency_ms: reasoner_time.as_secs_f64() * 1e3,
        };
        report_from_stages(keyframe, self.source(), reasoner, evaluation)
    }

    /// The evaluator's image (data URL) and whether it is side by side.
    fn evaluator_image(
        &self,
        keyframe: &KeyframeRequest,
        keyframe_url: String,
    ) -> Result<(String, bool), ReasonError> {
        if self.settings.evaluator_input == EvaluatorInput::Keyframe {
            return Ok((keyframe_url, false));
        }
        let current = self.current.as_ref().and_then(|c| c.current_jpeg(&keyframe.robot_id));
        let current = current.as_deref().map(Vec::as_slice).unwrap_or(&keyframe.jpeg);
        let joined = side_by_side(&keyframe.jpeg, current, self.settings.side_by_side_quality)
            .map_err(ReasonError::Image)?;
        Ok((ChatRequest::jpeg_data_url(&joined), true))
    }
}

impl Reasoner for OpenAiReasoner {
    fn source(&self) -> &str {
        "openai"
    }

    fn reason<'a>(
        &'a self,
        keyframe: &'a KeyframeRequest,
    ) -> BoxFuture<'a, Result<HazardReport, ReasonError>> {
        Box::pin(self.run(keyframe))
    }
}
