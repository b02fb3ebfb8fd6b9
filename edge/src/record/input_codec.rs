//! The exact binary encoding of the `/lac/edge_input` channel: every input the edge core
//! received, as postcard bytes of [`RecordedInput`], a twin of [`ReplayInput`] whose
//! report has no skipped fields (postcard cannot carry `skip_serializing_if`).

use lac_shared::{Goal, Hazard, HazardReport, RgbdFrame};
use serde::{Deserialize, Serialize};

use crate::core::replay_input::ReplayInput;

/// Largest `/lac/edge_input` message decoded (a 4K RGB-D frame with labels fits).
pub const MAX_INPUT_BYTES: usize = 256 << 20;

/// Name of the `/lac/edge_input` schema.
pub const EDGE_INPUT_SCHEMA_NAME: &str = "lac_edge/EdgeInput";
/// Schema encoding of `/lac/edge_input`: the schema data is a description, not a parser.
pub const EDGE_INPUT_SCHEMA_ENCODING: &str = "lac-postcard";
/// Message encoding of `/lac/edge_input`.
pub const EDGE_INPUT_MESSAGE_ENCODING: &str = "postcard";
/// Version of [`RecordedInput`]'s layout, in the recording's `lac_recording` metadata.
pub const EDGE_INPUT_FORMAT_VERSION: u32 = 1;

/// The schema data of `/lac/edge_input`: the layout in words, for anyone opening the file.
pub const EDGE_INPUT_SCHEMA_TEXT: &str = "\
postcard (https://postcard.jamesmunns.com) of the Rust enum lac_edge::record::RecordedInput, layout version 1:
  0 Frame { t: f64, frame: lac_shared::RgbdFrame }
  1 Report { t: f64, report: RecordedReport }
  2 Goal { t: f64, goal: lac_shared::Goal }
  3 KeyframeFailed { t: f64, seq: u64, reason: String }
t is the edge core's time (seconds) for the call; messages are in the order the core received them.
";

/// Why an `/lac/edge_input` message did not decode.
#[derive(Debug, thiserror::Error)]
pub enum InputDecodeError {
    #[error("edge input of {len} bytes exceeds the {max}-byte limit")]
    TooLarge { len: usize, max: usize },
    #[error("edge input does not decode as postcard RecordedInput: {0}")]
    Postcard(#[from] postcard::Error),
    #[error("edge input has {0} trailing bytes after the value")]
    Trailing(usize),
    #[error("edge input time {0} is not finite")]
    BadTime(f64),
}

/// A hazard as recorded: [`Hazard`] with every field always present.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordedHazard {
    pub label: String,
    pub anxiety: u8,
    pub reasoning: String,
    pub reach_m: Option<f32>,
}

/// A hazard report as recorded: [`HazardReport`] with every field always present.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordedReport {
    pub robot_id: String,
    pub keyframe_seq: u64,
    pub stamp: f64,
    pub description: String,
    pub object_list: Vec<String>,
    pub hazard_reasoning: String,
    pub hazards: Vec<RecordedHazard>,
    pub source: String,
    pub models: Vec<(String, String)>,
    pub latency_ms: Vec<(String, f64)>,
}

/// One edge-core input as recorded on `/lac/edge_input`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum RecordedInput {
    Frame { t: f64, frame: Box<RgbdFrame> },
    Report { t: f64, report: Box<RecordedReport> },
    Goal { t: f64, goal: Goal },
    KeyframeFailed { t: f64, seq: u64, reason: String },
}

impl From<HazardReport> for RecordedReport {
    fn from(r: HazardReport) -> Self {
        let HazardReport {
            robot_id,
            keyframe_seq,
            stamp,
            description,
            object_list,
            hazard_reasoning,
            hazards,
            source,
            models,
            latency_ms,
        } = r;
        Self {
            robot_id,
            keyframe_seq,
            stamp,
            description,
            object_list,
            hazard_reasoning,
            hazards: hazards
                .into_iter()
                .map(|Hazard { label, anxiety, reasoning, reach_m }| RecordedHazard {
                    label,
                    anxiety,
                    reasoning,
                    reach_m,
                })
                .collect(),
            source,
            models: models.into_iter().collect(),
            latency_ms: latency_ms.into_iter().collect(),
        }
    }
}

impl From<RecordedReport> for HazardReport {
    fn from(r: RecordedReport) -> Self {
        let RecordedReport {
            robot_id,
            keyframe_seq,
            stamp,
            description,
            object_list,
            hazard_reasoning,
            hazards,
            source,
            models,
            latency_ms,
        } = r;
        Self {
            robot_id,
            keyframe_seq,
            stamp,
            description,
            object_list,
            hazard_reasoning,
            hazards: hazards
                .into_iter()
                .map(|RecordedHazard { label, anxiety, reasoning, reach_m }| Hazard {
                    label,
                    anxiety,
                    reasoning,
                    reach_m,
                })
                .collect(),
            source,
            models: models.into_iter().collect(),
            latency_ms: latency_ms.into_iter().collect(),
        }
    }
}

impl From<ReplayInput> for RecordedInput {
    fn from(input: ReplayInput) -> Self {
        match input {
            ReplayInput::Frame { t, frame } => Self::Frame { t, frame },
            ReplayInput::Report { t, report } => {
                Self::Report { t, report: Box::new(RecordedReport::from(*report)) }
            }
            ReplayInput::Goal { t, goal } => Self::Goal { t, goal },
            ReplayInput::KeyframeFailed { t, seq, reason } => {
                Self::KeyframeFailed { t, seq, reason }
            }
        }
    }
}

impl From<RecordedInput> for ReplayInput {
    fn from(input: RecordedInput) -> Self {
        match input {
            RecordedInput::Frame { t, frame } => Self::Frame { t, frame },
            RecordedInput::Report { t, report } => {
                Self::Report { t, report: Box::new(HazardReport::from(*report)) }
            }
            RecordedInput::Goal { t, goal } => Self::Goal { t, goal },
            RecordedInput::KeyframeFailed { t, seq, reason } => {
                Self::KeyframeFailed { t, seq, reason }
            }
        }
    }
}

impl RecordedInput {
    /// The core's time of the input.
    pub fn time(&self) -> f64 {
        match self {
            Self::Frame { t, .. }
            | Self::Report { t, .. }
            | Self::Goal { t, .. }
            | Self::KeyframeFailed { t, .. } => *t,
        }
    }
}

/// Postcard bytes of one input.
pub fn encode_input(input: &RecordedInput) -> Result<Vec<u8>, postcard::Error> {
    postcard::to_stdvec(input)
}

/// One input from its postcard bytes: size-bounded, the whole buffer consumed, the time
/// finite. The frame's contents are not validated here (the core validates every frame).
pub fn decode_input(bytes: &[u8]) -> Result<ReplayInput, InputDecodeError> {
    if bytes.len() > MAX_INPUT_BYTES {
        return Err(InputDecodeError::TooLarge { len: bytes.len(), max: MAX_INPUT_BYTES });
    }
    let (input, rest): (RecordedInput, &[u8]) = postcard::take_from_bytes(bytes)?;
    if !rest.is_empty() {
        return Err(InputDecodeError::Trailing(rest.len()));
    }
    let t = input.time();
    if !t.is_finite() {
        return Err(InputDecodeError::BadTime(t));
    }
    Ok(input.into())
}
