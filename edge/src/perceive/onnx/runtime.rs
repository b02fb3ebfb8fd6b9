//! ONNX Runtime for the perception backends: loads the library once per process (from
//! the configured path or `ORT_DYLIB_PATH`), creates sessions with the configured
//! execution providers and thread counts, and checks each model's signature at start-up.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use ort::environment::Environment;
use ort::session::{Session, SessionOutputs};
use ort::value::{TensorElementType, ValueType};
use serde::{Deserialize, Serialize};

/// Where inference runs, in order of preference; the CPU is always the last resort.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ExecutionProvider {
    Cpu,
    Cuda,
    #[serde(rename = "tensorrt")]
    TensorRt,
}

/// How the ONNX backends use ONNX Runtime.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RuntimeConfig {
    /// `libonnxruntime.so`; when unset, `ORT_DYLIB_PATH`.
    pub library: Option<PathBuf>,
    pub execution_providers: Vec<ExecutionProvider>,
    /// Threads inside one operator; 0 lets ONNX Runtime choose (one per core).
    pub intra_op_threads: usize,
    /// GPU index for CUDA / TensorRT.
    pub device_id: i32,
}

impl Default for RuntimeConfig {
    fn default() -> Self {
        RuntimeConfig {
            library: None,
            execution_providers: vec![ExecutionProvider::Cpu],
            intra_op_threads: 0,
            device_id: 0,
        }
    }
}

/// Why a model could not be loaded or run.
#[derive(Debug, thiserror::Error)]
pub enum OnnxError {
    #[error(
        "ONNX Runtime library not configured: set ORT_DYLIB_PATH (or runtime.library) to \
         libonnxruntime.so, e.g. from the pinned onnxruntime wheel via `scripts/setup-python.sh` \
         and `source scripts/env.sh`"
    )]
    LibraryNotConfigured,
    #[error("ONNX Runtime library `{path}` could not be loaded: {reason}")]
    Library { path: PathBuf, reason: String },
    #[error("{what} `{path}` not found")]
    MissingFile { what: String, path: PathBuf },
    #[error("{what} `{path}` could not be loaded: {reason}")]
    Load { what: String, path: PathBuf, reason: String },
    #[error("{what} `{path}`: {reason}")]
    Signature { what: String, path: PathBuf, reason: String },
    #[error("execution provider `{provider:?}` is not available: {reason}")]
    Provider { provider: ExecutionProvider, reason: String },
    #[error("{what}: inference failed: {reason}")]
    Run { what: String, reason: String },
    #[error("{what}: unexpected output `{name}`: {reason}")]
    Output { what: String, name: String, reason: String },
}

static ENVIRONMENT: Mutex<Option<Environment>> = Mutex::new(None);

/// The process's ONNX Runtime environment, created on first use. Only one can exist per
/// process, so the library path of the first call wins.
pub fn environment(config: &RuntimeConfig) -> Result<Environment, OnnxError> {
    let mut slot = ENVIRONMENT.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some(env) = slot.as_ref() {
        return Ok(env.clone());
    }
    let path = match &config.library {
        Some(path) => path.clone(),
        None => match std::env::var_os("ORT_DYLIB_PATH") {
            Some(path) if !path.is_empty() => PathBuf::from(path),
            _ => return Err(OnnxError::LibraryNotConfigured),
        },
    };
    if !path.is_file() {
        return Err(OnnxError::Library { path, reason: "no such file".into() });
    }
    let builder = ort::init_from(&path)
        .map_err(|e| OnnxError::Library { path: path.clone(), reason: e.to_string() })?;
    let env = builder
        .with_name("lac-edge")
        .build()
        .map_err(|e| OnnxError::Library { path: path.clone(), reason: e.to_string() })?;
    tracing::info!(library = %path.display(), "ONNX Runtime loaded");
    *slot = Some(env.clone());
    Ok(env)
}

/// Expected element type and shape of one model input or output (`None` = any size).
#[derive(Debug, Clone, PartialEq)]
pub struct TensorSpec {
    pub name: String,
    pub element: TensorElementType,
    pub dims: Vec<Option<i64>>,
}

impl TensorSpec {
    pub fn new(name: &str, element: TensorElementType, dims: &[Option<i64>]) -> Self {
        TensorSpec { name: name.to_string(), element, dims: dims.to_vec() }
    }

    /// `img: f32 [1, 3, ?, ?]`.
    pub fn describe(&self) -> String {
        let dims: Vec<String> = self
            .dims
            .iter()
            .map(|d| d.map_or_else(|| "?".to_string(), |d| d.to_string()))
            .collect();
        format!("`{}`: {} [{}]", self.name, element_name(self.element), dims.join(", "))
    }
}

fn element_name(element: TensorElementType) -> &'static str {
    match element {
        TensorElementType::Float32 => "f32",
        TensorElementType::Float16 => "f16",
        TensorElementType::Float64 => "f64",
        TensorElementType::Int64 => "i64",
        TensorElementType::Int32 => "i32",
        TensorElementType::Uint8 => "u8",
        TensorElementType::Bool => "bool",
        _ => "other",
    }
}

fn describe_value(name: &str, ty: &ValueType) -> String {
    match ty {
        ValueType::Tensor { ty, shape, .. } => {
            let dims: Vec<String> = shape
                .iter()
                .map(|d| if *d < 0 { "?".to_string() } else { d.to_string() })
                .collect();
            format!("`{name}`: {} [{}]", element_name(*ty), dims.join(", "))
        }
        other => format!("`{name}`: {other:?}"),
    }
}

/// One loaded model: a session created once and reused for every frame.
pub struct OnnxModel {
    session: Session,
    what: String,
    path: PathBuf,
}

impl std::fmt::Debug for OnnxModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OnnxModel").field("what", &self.what).field("path", &self.path).finish()
    }
}

impl OnnxModel {
    /// Loads `path` (described as `what` in errors, e.g. "Grounding DINO model") and
    /// checks that it has the `inputs` and `outputs` the pipeline feeds and reads.
    pub fn load(
        what: &str,
        path: &Path,
        inputs: &[TensorSpec],
        outputs: &[TensorSpec],
        config: &RuntimeConfig,
    ) -> Result<Self, OnnxError> {
        if !path.is_file() {
            return Err(OnnxError::MissingFile {
                what: what.to_string(),
                path: path.to_path_buf(),
            });
        }
        let env = environment(config)?;
        let load_err = |reason: String| OnnxError::Load {
            what: what.to_string(),
            path: path.to_path_buf(),
            reason,
        };
        let mut builder = Session::builder(&env).map_err(|e| load_err(e.to_string()))?;
        builder = builder
            .with_execution_providers(providers(config)?)
            .map_err(|e| load_err(e.to_string()))?;
        if config.intra_op_threads > 0 {
            builder = builder
                .with_intra_threads(config.intra_op_threads)
                .map_err(|e| load_err(e.to_string()))?;
        }
        builder = builder.with_inter_threads(1).map_err(|e| load_err(e.to_string()))?;
        let session = builder.commit_from_file(path).map_err(|e| load_err(e.to_string()))?;
        let model = OnnxModel { session, what: what.to_string(), path: path.to_path_buf() };
        model.check("input", inputs, model.session.inputs())?;
        model.check("output", outputs, model.session.outputs())?;
        Ok(model)
    }

    fn check(
        &self,
        kind: &str,
        expected: &[TensorSpec],
        actual: &[ort::value::Outlet],
    ) -> Result<(), OnnxError> {
        let listing = || {
            actual
                .iter()
                .map(|o| describe_value(o.name(), o.dtype()))
                .collect::<Vec<_>>()
                .join(", ")
        };
        for spec in expected {
            let fail = |problem: &str| OnnxError::Signature {
                what: self.what.clone(),
                path: self.path.clone(),
                reason: format!(
                    "expected {kind} {} ({problem}); the model's {kind}s are: {}",
                    spec.describe(),
                    listing()
                ),
            };
            let Some(outlet) = actual.iter().find(|o| o.name() == spec.name) else {
                return Err(fail("missing"));
            };
            let ValueType::Tensor { ty, shape, .. } = outlet.dtype() else {
                return Err(fail("not a tensor"));
            };
            if *ty != spec.element {
                return Err(fail(&format!("element type is {}", element_name(*ty))));
            }
            if shape.len() != spec.dims.len() {
                return Err(fail(&format!("rank is {}", shape.len())));
            }
            for (axis, (got, want)) in shape.iter().zip(&spec.dims).enumerate() {
                if let Some(want) = want
                    && *got >= 0
                    && got != want
                {
                    return Err(fail(&format!("axis {axis} is {got}")));
                }
            }
        }
        Ok(())
    }

    /// A string stored in the model's metadata (e.g. PP-OCR's `character` list).
    pub fn metadata(&self, key: &str) -> Option<String> {
        self.session.metadata().ok()?.custom(key)
    }

    /// The description used in errors.
    pub fn what(&self) -> &str {
        &self.what
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Runs the model on named inputs.
    pub fn run<'s, 'i, 'v>(
        &'s mut self,
        inputs: Vec<(&'i str, ort::session::SessionInputValue<'v>)>,
    ) -> Result<SessionOutputs<'s>, OnnxError> {
        let what = self.what.clone();
        let inputs: Vec<(std::borrow::Cow<'i, str>, ort::session::SessionInputValue<'v>)> =
            inputs.into_iter().map(|(k, v)| (std::borrow::Cow::Borrowed(k), v)).collect();
        self.session.run(inputs).map_err(|e| OnnxError::Run { what, reason: e.to_string() })
    }

    /// A view of an input tensor for [`OnnxModel::run`].
    pub fn tensor<'v, T>(
        &self,
        name: &str,
        shape: &[usize],
        data: &'v [T],
    ) -> Result<ort::session::SessionInputValue<'v>, OnnxError>
    where
        T: ort::value::PrimitiveTensorElementType + std::fmt::Debug + Clone + 'static,
    {
        let tensor =
            ort::value::TensorRef::from_array_view((shape.to_vec(), data)).map_err(|e| {
                OnnxError::Run { what: self.what.clone(), reason: format!("input `{name}`: {e}") }
            })?;
        Ok(tensor.into())
    }
}

/// Copies a float output out of `outputs`, with its shape.
pub fn output_f32(
    what: &str,
    outputs: &SessionOutputs<'_>,
    name: &str,
) -> Result<(Vec<usize>, Vec<f32>), OnnxError> {
    let err = |reason: String| OnnxError::Output {
        what: what.to_string(),
        name: name.to_string(),
        reason,
    };
    let value = outputs.get(name).ok_or_else(|| err("missing".into()))?;
    let (shape, data) = value.try_extract_tensor::<f32>().map_err(|e| err(e.to_string()))?;
    let dims = shape
        .iter()
        .map(|d| usize::try_from(*d).map_err(|_| err(format!("negative dimension {d}"))))
        .collect::<Result<Vec<_>, _>>()?;
    Ok((dims, data.to_vec()))
}

fn providers(config: &RuntimeConfig) -> Result<Vec<ort::ep::ExecutionProviderDispatch>, OnnxError> {
    let mut list = Vec::new();
    for provider in &config.execution_providers {
        match provider {
            ExecutionProvider::Cpu => list.push(ort::ep::CPU::default().build()),
            ExecutionProvider::Cuda => list.push(cuda(config.device_id)?),
            ExecutionProvider::TensorRt => list.push(tensorrt(config.device_id)?),
        }
    }
    Ok(list)
}

#[cfg(feature = "cuda")]
fn cuda(device_id: i32) -> Result<ort::ep::ExecutionProviderDispatch, OnnxError> {
    Ok(ort::ep::CUDA::default().with_device_id(device_id).build())
}

#[cfg(not(feature = "cuda"))]
fn cuda(_device_id: i32) -> Result<ort::ep::ExecutionProviderDispatch, OnnxError> {
    Err(OnnxError::Provider {
        provider: ExecutionProvider::Cuda,
        reason: "lac-edge was built without the `cuda` feature".into(),
    })
}

#[cfg(feature = "tensorrt")]
fn tensorrt(device_id: i32) -> Result<ort::ep::ExecutionProviderDispatch, OnnxError> {
    Ok(ort::ep::TensorRT::default().with_device_id(device_id).build())
}

#[cfg(not(feature = "tensorrt"))]
fn tensorrt(_device_id: i32) -> Result<ort::ep::ExecutionProviderDispatch, OnnxError> {
    Err(OnnxError::Provider {
        provider: ExecutionProvider::TensorRt,
        reason: "lac-edge was built without the `tensorrt` feature".into(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn config_reads_provider_names() {
        let c: RuntimeConfig = toml::from_str(
            "execution_providers = [\"tensorrt\", \"cuda\", \"cpu\"]\nintra_op_threads = 2",
        )
        .unwrap();
        assert_eq!(
            c.execution_providers,
            vec![ExecutionProvider::TensorRt, ExecutionProvider::Cuda, ExecutionProvider::Cpu]
        );
        assert_eq!(c.intra_op_threads, 2);
        assert!(toml::from_str::<RuntimeConfig>("execution_providers = [\"tpu\"]").is_err());
    }

    #[test]
    fn spec_description_names_shape() {
        let s = TensorSpec::new("img", TensorElementType::Float32, &[Some(1), Some(3), None, None]);
        assert_eq!(s.describe(), "`img`: f32 [1, 3, ?, ?]");
    }
}
