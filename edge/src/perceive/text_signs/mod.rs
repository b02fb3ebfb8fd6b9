//! The sign reader: PP-OCR text detection and recognition (the models shipped in the
//! `rapidocr-onnxruntime` wheel) on ONNX Runtime, and the `text-signs` segmenter that
//! masks signs carrying hazard words (read through OCR's merged words and look-alike
//! characters) or naming current hazard labels.

pub mod ctc;
pub mod det;
pub mod geometry;
pub mod phrases;
pub mod rec;
pub mod signs;

pub use signs::{SignReader, SignReaderConfig, SignText};
