//! Chooses the perception backend named by the configuration's `segmenter` key.

use anyhow::bail;
use lac_edge::perceive::{LabelImageSegmenter, Segmenter};

/// Backend names `lac-edge run` can build.
pub const KNOWN_SEGMENTERS: &[&str] = &["label-image"];

/// Builds the backend called `name`; unknown names fail with the list of known ones.
pub fn build(name: &str) -> anyhow::Result<Box<dyn Segmenter>> {
    match name {
        "label-image" => Ok(Box::new(LabelImageSegmenter::new())),
        other => bail!(
            "unknown segmenter backend {other:?}; `lac-edge run` knows: {}",
            KNOWN_SEGMENTERS.join(", ")
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_known_name_builds_and_reports_its_name() {
        for name in KNOWN_SEGMENTERS {
            assert_eq!(build(name).unwrap().name(), *name);
        }
        let err = build("onnx-nothing").err().unwrap().to_string();
        assert!(err.contains("onnx-nothing") && err.contains("label-image"), "{err}");
    }
}
