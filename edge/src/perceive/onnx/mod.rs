//! Perception backends on ONNX Runtime: the process-wide runtime, the model manifest,
//! Grounding DINO, EdgeSAM, and the `onnx-grounded` segmenter that chains them.

pub mod edge_sam;
pub mod grounded;
pub mod grounding_dino;
pub mod manifest;
pub mod runtime;

pub use grounded::{GroundedConfig, GroundedOutput, GroundedSegmenter};
pub use runtime::{ExecutionProvider, OnnxError, RuntimeConfig};
