//! Types every LaC process agrees on: the wire messages exchanged over zenoh, their
//! codecs and size limits, the key expressions, and configuration shared by edge,
//! cloud and simulator. Nothing here performs I/O beyond encoding and decoding.

pub mod report;

pub use report::{Hazard, HazardReport, ReportError};
