//! Chooses the perception backends named by the configuration's `segmenter` key: one
//! name, or several joined by `+` (e.g. `onnx-grounded+text-signs`), composed so their
//! masks merge by the highest anxiety.

use anyhow::{Context, bail};
use lac_edge::perceive::onnx::{GroundedConfig, GroundedSegmenter};
use lac_edge::perceive::text_signs::{SignReader, SignReaderConfig};
use lac_edge::perceive::{CompositeSegmenter, LabelImageSegmenter, Segmenter};

/// Backend names `lac-edge run` can build.
pub const KNOWN_SEGMENTERS: &[&str] = &["label-image", "onnx-grounded", "text-signs"];

/// Whether every `+`-separated part of `spec` is a known backend.
pub fn is_known(spec: &str) -> bool {
    spec.split('+').all(|p| KNOWN_SEGMENTERS.contains(&p.trim()))
}

fn build_one(
    name: &str,
    grounded: &GroundedConfig,
    signs: &SignReaderConfig,
) -> anyhow::Result<Box<dyn Segmenter>> {
    match name {
        "label-image" => Ok(Box::new(LabelImageSegmenter::new())),
        "onnx-grounded" => Ok(Box::new(
            GroundedSegmenter::new(grounded.clone())
                .context("starting the onnx-grounded backend")?,
        )),
        "text-signs" => {
            Ok(Box::new(SignReader::new(signs.clone()).context("starting the text-signs backend")?))
        }
        other => bail!(
            "unknown segmenter backend {other:?}; `lac-edge run` knows: {} (join with +)",
            KNOWN_SEGMENTERS.join(", ")
        ),
    }
}

/// Builds the backend(s) of `spec`; models are loaded once here, at start-up.
pub fn build(
    spec: &str,
    grounded: &GroundedConfig,
    signs: &SignReaderConfig,
) -> anyhow::Result<Box<dyn Segmenter>> {
    let parts: Vec<&str> = spec.split('+').map(str::trim).collect();
    if parts.len() == 1 {
        return build_one(parts[0], grounded, signs);
    }
    let backends =
        parts.iter().map(|p| build_one(p, grounded, signs)).collect::<anyhow::Result<Vec<_>>>()?;
    Ok(Box::new(CompositeSegmenter::new(backends)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn label_image_builds_and_unknown_names_are_listed() {
        let (g, s) = (GroundedConfig::default(), SignReaderConfig::default());
        assert_eq!(build("label-image", &g, &s).unwrap().name(), "label-image");
        let err = build("onnx-nothing", &g, &s).err().unwrap().to_string();
        assert!(err.contains("onnx-nothing") && err.contains("label-image"), "{err}");
        assert!(is_known("onnx-grounded+text-signs"));
        assert!(!is_known("label-image+sam"));
    }

    #[test]
    fn onnx_backends_without_models_fail_at_start_naming_the_problem() {
        let g = GroundedConfig { models: "/nonexistent/grounded".into(), ..Default::default() };
        let s = SignReaderConfig { models: "/nonexistent/ppocr".into(), ..Default::default() };
        let err = format!("{:#}", build("onnx-grounded", &g, &s).err().unwrap());
        assert!(err.contains("onnx-grounded"), "{err}");
        let err = format!("{:#}", build("label-image+text-signs", &g, &s).err().unwrap());
        assert!(err.contains("text-signs"), "{err}");
    }
}
