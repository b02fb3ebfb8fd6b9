//! Why a keyframe query ended without a usable report, and which counter each reason
//! feeds; the one place a query failure is counted, whoever noticed it first.

use super::counter::Counter;

/// How a keyframe query failed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum QueryFailure {
    /// No reply within the query timeout (the core's own deadline or the transport's).
    Timeout,
    /// No cloud served the query key.
    Unanswered,
    /// Only error replies came; the first one's text.
    ErrorReply(String),
    /// The query could not be sent.
    SendFailed(String),
    /// The keyframe could not be encoded for sending.
    EncodeFailed(String),
    /// The reply was not a usable report (counted as a rejected report already).
    ReportRejected(String),
    /// The reply was a report for another keyframe; this query got no answer.
    OtherKeyframe,
}

impl QueryFailure {
    /// The counter this failure adds to (besides `reason_failures`), when the query it
    /// ends is the one in flight.
    pub fn counter(&self) -> Option<Counter> {
        match self {
            QueryFailure::Timeout => Some(Counter::ReasonTimeouts),
            QueryFailure::Unanswered => Some(Counter::ReasonUnanswered),
            QueryFailure::ErrorReply(_) | QueryFailure::SendFailed(_) => {
                Some(Counter::ReasonErrors)
            }
            QueryFailure::EncodeFailed(_)
            | QueryFailure::ReportRejected(_)
            | QueryFailure::OtherKeyframe => None,
        }
    }

    /// The reason as logged.
    pub fn reason(&self) -> String {
        match self {
            QueryFailure::Timeout => "timeout".into(),
            QueryFailure::Unanswered => "no cloud answered".into(),
            QueryFailure::ErrorReply(text) => format!("cloud error: {text}"),
            QueryFailure::SendFailed(text) => format!("query failed: {text}"),
            QueryFailure::EncodeFailed(text) => text.clone(),
            QueryFailure::ReportRejected(text) => text.clone(),
            QueryFailure::OtherKeyframe => "reply for another keyframe".into(),
        }
    }
}
