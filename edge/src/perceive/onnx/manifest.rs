//! The model manifest (`models.toml` next to the `.onnx` files): file names, input and
//! output names and image sizes of the grounded pipeline's models. Every field has the
//! public export's value as default, so a directory without a manifest works too.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// File name of the manifest inside a model directory.
pub const MANIFEST_FILE: &str = "models.toml";

/// Everything the `onnx-grounded` backend needs to know about its models.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GroundedManifest {
    pub grounding_dino: DinoManifest,
    pub edge_sam: SamManifest,
}

/// Grounding DINO exported with image + BERT text inputs -> `logits`, `boxes`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DinoManifest {
    pub model: PathBuf,
    pub tokenizer: PathBuf,
    pub inputs: DinoInputs,
    pub outputs: DinoOutputs,
    /// Token axis of `logits` (the text encoder's maximum length).
    pub max_text_len: usize,
    /// Resize so the shorter side has this many pixels ...
    pub shorter_side: usize,
    /// ... unless the longer side would exceed this.
    pub max_side: usize,
    /// Fixed `[height, width]` for models exported with a static image size (overrides
    /// the shorter-side rule; the image is stretched).
    pub fixed_size: Option<[usize; 2]>,
    pub mean: [f32; 3],
    pub std: [f32; 3],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DinoInputs {
    pub image: String,
    pub input_ids: String,
    pub attention_mask: String,
    pub position_ids: String,
    pub token_type_ids: String,
    pub text_token_mask: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DinoOutputs {
    pub logits: String,
    pub boxes: String,
}

/// EdgeSAM exported as an image encoder and a prompt decoder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SamManifest {
    pub encoder: PathBuf,
    pub decoder: PathBuf,
    pub inputs: SamInputs,
    pub outputs: SamOutputs,
    /// Side of the square encoder input (longest side resized to it, then padded).
    pub image_size: usize,
    pub mean: [f32; 3],
    pub std: [f32; 3],
    /// Mask logits above this are inside.
    pub mask_threshold: f32,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SamInputs {
    pub image: String,
    pub image_embeddings: String,
    pub point_coords: String,
    pub point_labels: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SamOutputs {
    pub image_embeddings: String,
    pub scores: String,
    pub masks: String,
}

impl Default for DinoManifest {
    fn default() -> Self {
        DinoManifest {
            model: "grounding_dino.onnx".into(),
            tokenizer: "tokenizer.json".into(),
            inputs: DinoInputs::default(),
            outputs: DinoOutputs::default(),
            max_text_len: 256,
            shorter_side: 800,
            max_side: 1333,
            fixed_size: None,
            mean: [0.485, 0.456, 0.406],
            std: [0.229, 0.224, 0.225],
        }
    }
}

impl Default for DinoInputs {
    fn default() -> Self {
        DinoInputs {
            image: "img".into(),
            input_ids: "input_ids".into(),
            attention_mask: "attention_mask".into(),
            position_ids: "position_ids".into(),
            token_type_ids: "token_type_ids".into(),
            text_token_mask: "text_token_mask".into(),
        }
    }
}

impl Default for DinoOutputs {
    fn default() -> Self {
        DinoOutputs { logits: "logits".into(), boxes: "boxes".into() }
    }
}

impl Default for SamManifest {
    fn default() -> Self {
        SamManifest {
            encoder: "edge_sam_3x_encoder.onnx".into(),
            decoder: "edge_sam_3x_decoder.onnx".into(),
            inputs: SamInputs::default(),
            outputs: SamOutputs::default(),
            image_size: 1024,
            mean: [123.675, 116.28, 103.53],
            std: [58.395, 57.12, 57.375],
            mask_threshold: 0.0,
        }
    }
}

impl Default for SamInputs {
    fn default() -> Self {
        SamInputs {
            image: "image".into(),
            image_embeddings: "image_embeddings".into(),
            point_coords: "point_coords".into(),
            point_labels: "point_labels".into(),
        }
    }
}

impl Default for SamOutputs {
    fn default() -> Self {
        SamOutputs {
            image_embeddings: "image_embeddings".into(),
            scores: "scores".into(),
            masks: "masks".into(),
        }
    }
}

/// Why a manifest could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    #[error("model directory `{0}` not found")]
    MissingDir(PathBuf),
    #[error("manifest `{path}`: {reason}")]
    Invalid { path: PathBuf, reason: String },
}

impl GroundedManifest {
    /// Parses manifest text and checks its numbers.
    pub fn parse(text: &str, path: &Path) -> Result<Self, ManifestError> {
        let invalid = |reason: String| ManifestError::Invalid { path: path.to_path_buf(), reason };
        let m: GroundedManifest = toml::from_str(text).map_err(|e| invalid(e.to_string()))?;
        let d = &m.grounding_dino;
        if d.max_text_len == 0 || d.max_text_len > 4096 {
            return Err(invalid(format!(
                "grounding_dino.max_text_len {} not in 1..=4096",
                d.max_text_len
            )));
        }
        if d.shorter_side < 32 || d.max_side < d.shorter_side || d.max_side > 4096 {
            return Err(invalid(format!(
                "grounding_dino sizes: need 32 <= shorter_side ({}) <= max_side ({}) <= 4096",
                d.shorter_side, d.max_side
            )));
        }
        if let Some([h, w]) = d.fixed_size
            && (!(32..=4096).contains(&h) || !(32..=4096).contains(&w))
        {
            return Err(invalid(format!("grounding_dino.fixed_size [{h}, {w}] not in 32..=4096")));
        }
        let s = &m.edge_sam;
        if !(64..=4096).contains(&s.image_size) {
            return Err(invalid(format!("edge_sam.image_size {} not in 64..=4096", s.image_size)));
        }
        for (name, std) in [("grounding_dino.std", d.std), ("edge_sam.std", s.std)] {
            if std.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(invalid(format!("{name} must be positive")));
            }
        }
        if !s.mask_threshold.is_finite() {
            return Err(invalid("edge_sam.mask_threshold must be finite".into()));
        }
        Ok(m)
    }

    /// Reads `dir/models.toml` (defaults when absent) and makes file paths absolute
    /// under `dir`.
    pub fn load(dir: &Path) -> Result<Self, ManifestError> {
        if !dir.is_dir() {
            return Err(ManifestError::MissingDir(dir.to_path_buf()));
        }
        let path = dir.join(MANIFEST_FILE);
        let mut m = match std::fs::read_to_string(&path) {
            Ok(text) => Self::parse(&text, &path)?,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => GroundedManifest::default(),
            Err(e) => return Err(ManifestError::Invalid { path, reason: e.to_string() }),
        };
        for file in [
            &mut m.grounding_dino.model,
            &mut m.grounding_dino.tokenizer,
            &mut m.edge_sam.encoder,
            &mut m.edge_sam.decoder,
        ] {
            *file = dir.join(&*file);
        }
        Ok(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_manifest_is_the_public_export() {
        let m = GroundedManifest::parse("", Path::new("m.toml")).unwrap();
        assert_eq!(m, GroundedManifest::default());
        assert_eq!(m.grounding_dino.inputs.image, "img");
        assert_eq!(m.edge_sam.outputs.masks, "masks");
    }

    #[test]
    fn fields_override_defaults() {
        let m = GroundedManifest::parse(
            "[grounding_dino]\nmodel = \"gd.onnx\"\nfixed_size = [800, 1200]\n[grounding_dino.outputs]\nlogits = \"pred_logits\"\n",
            Path::new("m.toml"),
        )
        .unwrap();
        assert_eq!(m.grounding_dino.model, PathBuf::from("gd.onnx"));
        assert_eq!(m.grounding_dino.fixed_size, Some([800, 1200]));
        assert_eq!(m.grounding_dino.outputs.logits, "pred_logits");
        assert_eq!(m.grounding_dino.outputs.boxes, "boxes");
    }

    #[test]
    fn bad_values_name_the_field() {
        let err = GroundedManifest::parse("[edge_sam]\nimage_size = 3\n", Path::new("m.toml"))
            .unwrap_err();
        assert!(err.to_string().contains("edge_sam.image_size"), "{err}");
        let err = GroundedManifest::parse("[grounding_dino]\nmodle = \"x\"\n", Path::new("m.toml"))
            .unwrap_err();
        assert!(err.to_string().contains("modle"), "{err}");
    }

    proptest::proptest! {
        #[test]
        fn parsing_arbitrary_text_never_panics(text in ".{0,200}") {
            let _ = GroundedManifest::parse(&text, Path::new("m.toml"));
        }
    }
}
