//! The one interface every reasoning backend implements: a keyframe in, a hazard report
//! out. Async for the service; [`SyncReasoner`] lets an in-process simulator call the
//! backends that need no I/O (scene oracle, replay) directly with its virtual clock.

use crate::parse::ParseError;
use lac_shared::{HazardReport, KeyframeRequest};
use std::error::Error;
use std::fmt;
use std::future::Future;
use std::pin::Pin;
use std::sync::Arc;

/// A boxed, sendable future (what `dyn Reasoner` returns).
pub type BoxFuture<'a, T> = Pin<Box<dyn Future<Output = T> + Send + 'a>>;

/// The model endpoint's own error (the cloud's `VlmError`), kept whole so callers that
/// know its type can [`downcast_ref`](Self::downcast_ref) it. Equal when the messages are.
#[derive(Debug, Clone)]
pub struct BackendFailure(Arc<dyn Error + Send + Sync>);

impl BackendFailure {
    pub fn new(error: impl Error + Send + Sync + 'static) -> Self {
        Self(Arc::new(error))
    }

    /// The endpoint's error as its own type, when it is a `T`.
    pub fn downcast_ref<T: Error + 'static>(&self) -> Option<&T> {
        self.0.downcast_ref::<T>()
    }
}

impl fmt::Display for BackendFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

impl PartialEq for BackendFailure {
    fn eq(&self, other: &Self) -> bool {
        self.0.to_string() == other.0.to_string()
    }
}

/// Why a keyframe got no report.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReasonError {
    #[error("{stage}: {error}")]
    Vlm { stage: &'static str, error: BackendFailure },
    #[error("{stage} answer unusable after {attempts} attempt(s): {error}")]
    Parse { stage: &'static str, attempts: u32, error: ParseError },
    #[error("keyframe image: {0}")]
    Image(String),
    #[error("replay has no report for robot `{robot_id}` keyframe {seq}")]
    NoReplay { robot_id: String, seq: u64 },
    #[error("produced an invalid report: {0}")]
    InvalidReport(String),
    #[error(
        "keyframe {seq} was replaced by the newer keyframe {by_seq} before it was reasoned about"
    )]
    Superseded { seq: u64, by_seq: u64 },
    #[error(
        "the cloud is reasoning for its maximum of {max_robots} robots at once (service.max_robots); robot `{robot_id}` is refused"
    )]
    TooManyRobots { robot_id: String, max_robots: usize },
    #[error("the reasoning backend failed unexpectedly: {0}")]
    Internal(String),
    #[error("the cloud is shutting down")]
    ShuttingDown,
}

impl ReasonError {
    /// Short label for metrics and logs.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Vlm { .. } => "vlm",
            Self::Parse { .. } => "parse",
            Self::Image(_) => "image",
            Self::NoReplay { .. } => "no_replay",
            Self::InvalidReport(_) => "invalid_report",
            Self::Superseded { .. } => "superseded",
            Self::TooManyRobots { .. } => "too_many_robots",
            Self::Internal(_) => "internal",
            Self::ShuttingDown => "shutting_down",
        }
    }
}

/// A hazard-reasoning backend.
pub trait Reasoner: Send + Sync {
    /// Name written into reports' `source` (`openai`, `scene-oracle`, `replay`).
    fn source(&self) -> &str;

    /// Reasons about one keyframe.
    fn reason<'a>(
        &'a self,
        keyframe: &'a KeyframeRequest,
    ) -> BoxFuture<'a, Result<HazardReport, ReasonError>>;
}

/// A backend that answers without I/O or waiting, for callers with their own clock.
pub trait SyncReasoner {
    /// Reasons about one keyframe now.
    fn reason_now(&self, keyframe: &KeyframeRequest) -> Result<HazardReport, ReasonError>;
}

/// Validates a finished report, turning a violation into [`ReasonError::InvalidReport`].
pub fn checked(report: HazardReport) -> Result<HazardReport, ReasonError> {
    report.validate().map_err(|e| ReasonError::InvalidReport(e.to_string()))?;
    Ok(report)
}
