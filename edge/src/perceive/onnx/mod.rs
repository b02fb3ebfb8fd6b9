//! Perception backends on ONNX Runtime: the process-wide runtime, the model manifest,
//! Grounding DINO, EdgeSAM with its mask upsampling, and the `onnx-grounded` segmenter
//! that chains them and merges the masks per label.

pub mod edge_sam;
pub mod grounded;
pub mod grounding_dino;
pub mod label_masks;
pub mod manifest;
pub mod mask_upsample;
pub mod runtime;

pub use grounded::{GroundedConfig, GroundedOutput, GroundedSegmenter};
pub use runtime::{ExecutionProvider, OnnxError, RuntimeConfig};
