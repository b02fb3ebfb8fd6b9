//! Hazard reasoning: the `openai` backend (the paper's two VLM stages over the
//! [`crate::vlm`] client) here, and everything that needs no HTTP client — prompts,
//! parsing, the `scene-oracle` and `replay` backends, the backend traits — from `lac-reason`.

pub mod openai;

pub use lac_reason::{backend, compose, oracle, parse, prompts, replay, stages};

pub use lac_reason::{BackendFailure, BoxFuture, ReasonError, Reasoner, SyncReasoner};
pub use lac_reason::{KnowledgeTable, ModelledLatency, OracleSettings, SceneOracle};
pub use lac_reason::{ReplayMode, ReplayReasoner, ReplaySettings};
pub use openai::{CurrentImage, EvaluatorInput, OpenAiReasoner, OpenAiSettings, StageSettings};
