//! Hazard reasoning that needs no HTTP client: the backend traits every reasoner
//! implements, the prompts and the parsing of model answers, the simulator's scene
//! oracle with its hazard knowledge table, the replay backend, and keyframe composition.
//! `lac-cloud` adds the OpenAI-compatible backend on top; `lac-sim` uses the oracle.

pub mod backend;
pub mod compose;
pub mod knowledge;
pub mod oracle;
pub mod oracle_answer;
pub mod parse;
pub mod prompts;
pub mod reach_knowledge;
pub mod record;
pub mod replay;
pub mod stages;

pub use backend::{BackendFailure, BoxFuture, ReasonError, Reasoner, SyncReasoner};
pub use oracle::{KnowledgeTable, ModelledLatency, OracleSettings, SceneOracle};
pub use record::LogRecord;
pub use replay::{ReplayMode, ReplayReasoner, ReplaySettings};
