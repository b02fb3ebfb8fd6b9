//! The perception error profile: every error parameter of the simulated VLM, segmenter,
//! depth camera and odometry, read from TOML (unknown keys rejected) and checked with the
//! offending parameter named. `perfect` (no errors) and `realistic` are built in.

use serde::{Deserialize, Serialize};
use std::path::Path;

/// How the modelled VLM latency is drawn around `RunConfig::vlm_latency_s`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LatencyModel {
    /// Uniform in `vlm_latency_s ± vlm_jitter_s`.
    #[default]
    Uniform,
    /// Log-normal with median `vlm_latency_s` and `latency_log_sigma` (a long right tail).
    Lognormal,
}

/// Errors of the simulated VLM (the scene oracle's answers).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VlmErrorParams {
    /// Probability that a hazard in view is left out of a keyframe's answer.
    pub miss_rate: f64,
    /// Probability per keyframe that one harmless object in view is named a hazard.
    pub false_hazard_rate: f64,
    /// Probability that a hazard's anxiety is one level off (kept within 1..3).
    pub anxiety_off_by_one_rate: f64,
    /// Probability that a hazard is named by one of its synonyms instead of its label.
    pub paraphrase_rate: f64,
    /// Probability that an answer's JSON is fenced or wrapped in prose.
    pub wrapped_answer_rate: f64,
    pub latency: LatencyModel,
    /// Standard deviation of the log latency (log-normal model).
    pub latency_log_sigma: f64,
}

/// Errors of the simulated segmenter (the label image the edge segments from).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MaskErrorParams {
    /// Probability that a frame's segmentation finds nothing.
    pub frame_miss_rate: f64,
    /// Largest boundary error in pixels: each instance's mask is eroded or dilated by a
    /// uniform draw from -k..=k per frame.
    pub mask_boundary_px: u32,
    /// Probability per frame of one false-positive blob carrying an instance in view.
    pub false_blob_rate: f64,
    pub false_blob_radius_px: u32,
    /// Probability per instance and frame that the segmenter names it by its head noun
    /// ("door" for "closed door") instead of the label the reasoner uses.
    pub label_mismatch_rate: f64,
}

/// Errors of the simulated depth camera.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DepthErrorParams {
    /// Depth noise standard deviation `noise_base_m + noise_quadratic_per_m * z^2`.
    pub noise_base_m: f64,
    pub noise_quadratic_per_m: f64,
    /// Probability that a pixel has no depth return.
    pub hole_rate: f64,
}

/// Drift of the pose the edge is given (odometry without loop closure).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OdometryParams {
    /// Standard deviation of the run's distance scale error (fraction of distance).
    pub scale_error_std: f64,
    /// Standard deviation of the run's heading drift per metre travelled (rad/m).
    pub heading_drift_std_rad_per_m: f64,
}

/// A full perception error profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PerceptionProfile {
    pub name: String,
    pub vlm: VlmErrorParams,
    pub segmentation: MaskErrorParams,
    pub depth: DepthErrorParams,
    pub odometry: OdometryParams,
}

/// A profile that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ProfileError {
    #[error("cannot read perception profile {path}: {source}")]
    Read { path: String, source: std::io::Error },
    #[error("perception profile {path} is not valid: {message}")]
    Toml { path: String, message: String },
    #[error("perception parameter {parameter}: {reason}")]
    Invalid { parameter: String, reason: String },
    #[error("unknown perception parameter {0:?}")]
    UnknownParameter(String),
}

impl Default for VlmErrorParams {
    fn default() -> Self {
        Self {
            miss_rate: 0.0,
            false_hazard_rate: 0.0,
            anxiety_off_by_one_rate: 0.0,
            paraphrase_rate: 0.0,
            wrapped_answer_rate: 0.0,
            latency: LatencyModel::Uniform,
            latency_log_sigma: 0.0,
        }
    }
}

impl Default for MaskErrorParams {
    fn default() -> Self {
        Self {
            frame_miss_rate: 0.0,
            mask_boundary_px: 0,
            false_blob_rate: 0.0,
            false_blob_radius_px: 6,
            label_mismatch_rate: 0.0,
        }
    }
}

impl Default for DepthErrorParams {
    fn default() -> Self {
        Self { noise_base_m: 0.0, noise_quadratic_per_m: 0.0, hole_rate: 0.0 }
    }
}

impl Default for OdometryParams {
    fn default() -> Self {
        Self { scale_error_std: 0.0, heading_drift_std_rad_per_m: 0.0 }
    }
}

impl Default for PerceptionProfile {
    fn default() -> Self {
        Self::perfect()
    }
}

/// Names of the built-in profiles.
pub const NAMED_PROFILES: [&str; 2] = ["perfect", "realistic"];

impl PerceptionProfile {
    /// No perception errors: exact labels, masks, depth and pose.
    pub fn perfect() -> Self {
        Self {
            name: "perfect".into(),
            vlm: VlmErrorParams::default(),
            segmentation: MaskErrorParams::default(),
            depth: DepthErrorParams::default(),
            odometry: OdometryParams::default(),
        }
    }

    /// Errors at the rates published for current models and sensors (docs/perception.md
    /// gives each value's source).
    pub fn realistic() -> Self {
        Self {
            name: "realistic".into(),
            vlm: VlmErrorParams {
                miss_rate: 0.15,
                false_hazard_rate: 0.10,
                anxiety_off_by_one_rate: 0.20,
                paraphrase_rate: 0.30,
                wrapped_answer_rate: 0.50,
                latency: LatencyModel::Lognormal,
                latency_log_sigma: 0.35,
            },
            segmentation: MaskErrorParams {
                frame_miss_rate: 0.10,
                mask_boundary_px: 2,
                false_blob_rate: 0.05,
                false_blob_radius_px: 6,
                label_mismatch_rate: 0.10,
            },
            depth: DepthErrorParams {
                noise_base_m: 0.0012,
                noise_quadratic_per_m: 0.0019,
                hole_rate: 0.03,
            },
            odometry: OdometryParams { scale_error_std: 0.02, heading_drift_std_rad_per_m: 0.0017 },
        }
    }

    /// A built-in profile by name.
    pub fn named(name: &str) -> Option<Self> {
        match name {
            "perfect" => Some(Self::perfect()),
            "realistic" => Some(Self::realistic()),
            _ => None,
        }
    }

    /// Parses and checks a profile file's text; `path` names it in errors. A file may set
    /// only some parameters: the rest are `perfect`'s.
    pub fn parse(text: &str, path: &str) -> Result<Self, ProfileError> {
        let toml_error =
            |e: toml::de::Error| ProfileError::Toml { path: path.into(), message: e.to_string() };
        let table: toml::Table = toml::from_str(text).map_err(toml_error)?;
        let names_itself = table.contains_key("name");
        let mut profile: Self = table.try_into().map_err(toml_error)?;
        if !names_itself {
            let stem = Path::new(path).file_stem().and_then(|s| s.to_str()).unwrap_or(path);
            profile.name = stem.to_string();
        }
        profile.validate()?;
        Ok(profile)
    }

    /// A built-in profile name or a TOML file.
    pub fn from_arg(arg: &str) -> Result<Self, ProfileError> {
        if let Some(profile) = Self::named(arg.trim()) {
            return Ok(profile);
        }
        let text = std::fs::read_to_string(arg)
            .map_err(|source| ProfileError::Read { path: arg.into(), source })?;
        Self::parse(&text, arg)
    }

    /// Checks every parameter's range, naming the first one outside it.
    pub fn validate(&self) -> Result<(), ProfileError> {
        for (name, value) in self.parameters() {
            let (lo, hi) = parameter_range(name);
            if !(value.is_finite() && value >= lo && value <= hi) {
                return Err(ProfileError::Invalid {
                    parameter: name.into(),
                    reason: format!("must lie in [{lo}, {hi}], got {value}"),
                });
            }
        }
        Ok(())
    }

    /// Every numeric parameter as (dotted name, value), in a fixed order.
    pub fn parameters(&self) -> Vec<(&'static str, f64)> {
        let (v, s, d, o) = (&self.vlm, &self.segmentation, &self.depth, &self.odometry);
        vec![
            ("vlm.miss_rate", v.miss_rate),
            ("vlm.false_hazard_rate", v.false_hazard_rate),
            ("vlm.anxiety_off_by_one_rate", v.anxiety_off_by_one_rate),
            ("vlm.paraphrase_rate", v.paraphrase_rate),
            ("vlm.wrapped_answer_rate", v.wrapped_answer_rate),
            ("vlm.latency_log_sigma", v.latency_log_sigma),
            ("segmentation.frame_miss_rate", s.frame_miss_rate),
            ("segmentation.mask_boundary_px", f64::from(s.mask_boundary_px)),
            ("segmentation.false_blob_rate", s.false_blob_rate),
            ("segmentation.false_blob_radius_px", f64::from(s.false_blob_radius_px)),
            ("segmentation.label_mismatch_rate", s.label_mismatch_rate),
            ("depth.noise_base_m", d.noise_base_m),
            ("depth.noise_quadratic_per_m", d.noise_quadratic_per_m),
            ("depth.hole_rate", d.hole_rate),
            ("odometry.scale_error_std", o.scale_error_std),
            ("odometry.heading_drift_std_rad_per_m", o.heading_drift_std_rad_per_m),
        ]
    }

    /// Sets one parameter by its dotted name (a log-normal latency model when
    /// `vlm.latency_log_sigma` is set above 0), then checks the profile.
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), ProfileError> {
        let pixels = |value: f64| value.max(0.0).round().min(f64::from(u32::MAX)) as u32;
        let (v, s, d, o) =
            (&mut self.vlm, &mut self.segmentation, &mut self.depth, &mut self.odometry);
        match name {
            "vlm.miss_rate" => v.miss_rate = value,
            "vlm.false_hazard_rate" => v.false_hazard_rate = value,
            "vlm.anxiety_off_by_one_rate" => v.anxiety_off_by_one_rate = value,
            "vlm.paraphrase_rate" => v.paraphrase_rate = value,
            "vlm.wrapped_answer_rate" => v.wrapped_answer_rate = value,
            "vlm.latency_log_sigma" => {
                v.latency_log_sigma = value;
                v.latency =
                    if value > 0.0 { LatencyModel::Lognormal } else { LatencyModel::Uniform };
            }
            "segmentation.frame_miss_rate" => s.frame_miss_rate = value,
            "segmentation.mask_boundary_px" => s.mask_boundary_px = pixels(value),
            "segmentation.false_blob_rate" => s.false_blob_rate = value,
            "segmentation.false_blob_radius_px" => s.false_blob_radius_px = pixels(value),
            "segmentation.label_mismatch_rate" => s.label_mismatch_rate = value,
            "depth.noise_base_m" => d.noise_base_m = value,
            "depth.noise_quadratic_per_m" => d.noise_quadratic_per_m = value,
            "depth.hole_rate" => d.hole_rate = value,
            "odometry.scale_error_std" => o.scale_error_std = value,
            "odometry.heading_drift_std_rad_per_m" => o.heading_drift_std_rad_per_m = value,
            other => return Err(ProfileError::UnknownParameter(other.into())),
        }
        self.validate()
    }
}

/// The accepted range of a parameter.
pub fn parameter_range(name: &str) -> (f64, f64) {
    match name {
        "vlm.latency_log_sigma" => (0.0, 2.0),
        "segmentation.mask_boundary_px" => (0.0, 32.0),
        "segmentation.false_blob_radius_px" => (1.0, 64.0),
        "depth.noise_base_m" => (0.0, 0.5),
        "depth.noise_quadratic_per_m" => (0.0, 0.1),
        "odometry.scale_error_std" => (0.0, 0.5),
        "odometry.heading_drift_std_rad_per_m" => (0.0, 0.5),
        // Probabilities.
        _ => (0.0, 1.0),
    }
}
