//! Hazard reasoning: the prompts, the parsing of model answers, and the backends that
//! turn a keyframe into a hazard report (`openai`, `scene-oracle`, `replay`).

pub mod backend;
pub mod compose;
pub mod openai;
pub mod oracle;
pub mod parse;
pub mod prompts;
pub mod replay;

pub use backend::{BoxFuture, ReasonError, Reasoner, SyncReasoner};
pub use openai::{CurrentImage, EvaluatorInput, OpenAiReasoner, OpenAiSettings, StageSettings};
pub use oracle::{KnowledgeTable, ModelledLatency, OracleSettings, SceneOracle};
pub use replay::{ReplayMode, ReplayReasoner, ReplaySettings};
