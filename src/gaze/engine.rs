//! Neural-network inference behind one small seam, with three engines: LiteRT (MediaPipe's own
//! runtime, loaded at run time — the fast path, running the original `.tflite` files; see
//! [`super::litert`]), ONNX Runtime (`ort`, loaded at run time) and `tract` (pure Rust — works
//! on a fresh machine with nothing installed). The last two run the same three ONNX files.

use super::GazeError;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The three MediaPipe models, in pipeline order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Model {
    /// BlazeFace short range: 128×128 RGB in −1..1 → 896 boxes and scores.
    FaceDetector,
    /// Face mesh: 192×192 RGB in 0..1 → 468 landmarks and a face flag.
    FaceLandmarks,
    /// Iris: 64×64 RGB of a left eye in 0..1 → 71 contour points and 5 iris points.
    Iris,
}

impl Model {
    /// Every model, in the order the engines keep them.
    pub const ALL: [Model; 3] = [Model::FaceDetector, Model::FaceLandmarks, Model::Iris];

    /// Input side, px.
    pub fn input_size(self) -> usize {
        match self {
            Model::FaceDetector => 128,
            Model::FaceLandmarks => 192,
            Model::Iris => 64,
        }
    }

    /// Flattened length of each output, in the order [`Engine::run`] writes them.
    pub fn output_lens(self) -> &'static [usize] {
        match self {
            Model::FaceDetector => &[896 * 16, 896],
            Model::FaceLandmarks => &[468 * 3, 1],
            Model::Iris => &[71 * 3, 5 * 3],
        }
    }

    /// The original TFLite file's name under `assets/models/` (LiteRT runs it).
    pub fn tflite_name(self) -> &'static str {
        match self {
            Model::FaceDetector => "face_detection_short_range.tflite",
            Model::FaceLandmarks => "face_landmark.tflite",
            Model::Iris => "iris_landmark.tflite",
        }
    }

    /// The ONNX file's name under `assets/models/` (ONNX Runtime and tract run it).
    pub fn file_name(self) -> &'static str {
        match self {
            Model::FaceDetector => "face_detection_short_range.onnx",
            Model::FaceLandmarks => "face_landmark.onnx",
            Model::Iris => "iris_landmark.onnx",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// The model files' bytes: the ONNX conversions and the original TFLite files.
#[derive(Clone)]
pub struct ModelSet {
    bytes: [std::borrow::Cow<'static, [u8]>; 3],
    tflite: [std::borrow::Cow<'static, [u8]>; 3],
}

impl ModelSet {
    /// The models built into the program (from `assets/models/`).
    pub fn builtin() -> Self {
        Self {
            bytes: [
                include_bytes!("../../assets/models/face_detection_short_range.onnx")
                    .as_slice()
                    .into(),
                include_bytes!("../../assets/models/face_landmark.onnx")
                    .as_slice()
                    .into(),
                include_bytes!("../../assets/models/iris_landmark.onnx")
                    .as_slice()
                    .into(),
            ],
            tflite: [
                include_bytes!("../../assets/models/face_detection_short_range.tflite")
                    .as_slice()
                    .into(),
                include_bytes!("../../assets/models/face_landmark.tflite")
                    .as_slice()
                    .into(),
                include_bytes!("../../assets/models/iris_landmark.tflite")
                    .as_slice()
                    .into(),
            ],
        }
    }

    /// The models read from a folder holding the six files (three `.onnx`, three `.tflite`).
    pub fn from_dir(dir: &Path) -> Result<Self, GazeError> {
        let read = |name: &str| {
            let path = dir.join(name);
            std::fs::read(&path)
                .map(std::borrow::Cow::Owned)
                .map_err(|source| GazeError::Io { path, source })
        };
        Ok(Self {
            bytes: [
                read(Model::FaceDetector.file_name())?,
                read(Model::FaceLandmarks.file_name())?,
                read(Model::Iris.file_name())?,
            ],
            tflite: [
                read(Model::FaceDetector.tflite_name())?,
                read(Model::FaceLandmarks.tflite_name())?,
                read(Model::Iris.tflite_name())?,
            ],
        })
    }

    fn get(&self, m: Model) -> &[u8] {
        &self.bytes[m.index()]
    }

    /// The original TFLite file of `m`.
    pub fn tflite(&self, m: Model) -> &[u8] {
        &self.tflite[m.index()]
    }
}

/// Which engine to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EngineChoice {
    /// The fastest engine whose library is found: LiteRT with the single face mesh with
    /// attention (LiteRT with the face mesh and iris models if that model cannot be set up),
    /// then ONNX Runtime, else tract. A profile calibrated on the two models is still read
    /// with them ([`super::FaceTracker::use_model`]).
    #[default]
    Auto,
    /// LiteRT with the face mesh and iris models (an error if the library is missing).
    Litert,
    /// LiteRT with MediaPipe's single face mesh with attention instead of the face mesh and
    /// iris models (mesh and eyes in one pass; `litert-one`).
    LitertOneModel,
    /// ONNX Runtime only (an error if the library is missing).
    Ort,
    /// tract only.
    Tract,
}

/// An engine name that is not one of [`EngineChoice`]'s.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown engine `{0}` (auto, litert, litert-one, ort, tract)")]
pub struct UnknownEngine(pub String);

impl std::str::FromStr for EngineChoice {
    type Err = UnknownEngine;
    fn from_str(s: &str) -> Result<Self, UnknownEngine> {
        match s {
            "auto" => Ok(Self::Auto),
            "litert" => Ok(Self::Litert),
            "litert-one" => Ok(Self::LitertOneModel),
            "ort" => Ok(Self::Ort),
            "tract" => Ok(Self::Tract),
            _ => Err(UnknownEngine(s.to_owned())),
        }
    }
}

/// Runs the models. One instance per thread; `run` reuses the caller's output buffers.
pub trait Engine: Send {
    /// `ort (ONNX Runtime 1.x at PATH)` or `tract`.
    fn describe(&self) -> String;
    /// Runs `model` on one NHWC image (`input.len()` = side² × 3) and writes each output,
    /// flattened, into `outputs` (resized to the model's output count).
    fn run(
        &mut self,
        model: Model,
        input: &[f32],
        outputs: &mut Vec<Vec<f32>>,
    ) -> Result<(), GazeError>;

    /// Runs MediaPipe's face mesh with attention ([`super::attention`]) on one 192 × 192 face
    /// crop (NHWC, 0..1), when this engine can: `outputs` gets the mesh (468 × x, y, z), the
    /// face flag (before the sigmoid), the subject's right eye (71 × x, y) and its iris (5 ×
    /// x, y), in the crop's pixels. `None` when it cannot (ONNX Runtime and tract: the model's
    /// custom operations exist here as LiteRT kernels only); the two models then run instead.
    fn run_face_with_irises(
        &mut self,
        _input: &[f32],
        _outputs: &mut Vec<Vec<f32>>,
    ) -> Option<Result<(), GazeError>> {
        None
    }

    /// Whether [`Engine::run_face_with_irises`] runs (false: it returns `None`).
    fn offers_face_with_irises(&self) -> bool {
        false
    }
}

/// Opens an engine for `models`. `Auto` tries LiteRT with the single model, then LiteRT with
/// the two models, then ONNX Runtime, and falls back to tract, saying in the returned note
/// which were passed over and why.
pub fn open_engine(
    choice: EngineChoice,
    models: &ModelSet,
) -> Result<(Box<dyn Engine>, Option<String>), GazeError> {
    use super::litert::LiteRtEngine;
    match choice {
        EngineChoice::Tract => Ok((Box::new(TractEngine::new(models)?), None)),
        EngineChoice::Ort => Ok((Box::new(OrtEngine::new(models)?), None)),
        EngineChoice::Litert => Ok((Box::new(LiteRtEngine::new(models)?), None)),
        EngineChoice::LitertOneModel => {
            Ok((Box::new(LiteRtEngine::new(models)?.with_one_model()?), None))
        }
        EngineChoice::Auto => {
            let litert = match LiteRtEngine::new(models) {
                Ok(mut e) => {
                    let note = e.add_one_model().err().map(|why| {
                        format!(
                            "the single face mesh with attention not used ({why}); \
                             running LiteRT with the face mesh and iris models"
                        )
                    });
                    return Ok((Box::new(e), note));
                }
                Err(why) => why,
            };
            match OrtEngine::new(models) {
                Ok(e) => Ok((
                    Box::new(e),
                    Some(format!("LiteRT not used ({litert}); running ONNX Runtime")),
                )),
                Err(why) => Ok((
                    Box::new(TractEngine::new(models)?),
                    Some(format!(
                        "LiteRT not used ({litert}); ONNX Runtime not used ({why}); running tract"
                    )),
                )),
            }
        }
    }
}

/// Where ONNX Runtime's shared library is looked for, in order: `ORT_DYLIB_PATH`, then the
/// `onnxruntime` Python wheel (`pip install onnxruntime`) in the active virtual environment,
/// the user's site-packages and the system's.
pub fn find_onnxruntime() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("ORT_DYLIB_PATH").filter(|p| !p.is_empty()) {
        return Some(PathBuf::from(p));
    }
    find_in_site_packages("onnxruntime/capi", "libonnxruntime.so")
}

/// The newest file whose name starts with `prefix` in folder `package` of a Python
/// site-packages: the active virtual environment's, then the user's, then the system's
/// (newest Python first).
pub(crate) fn find_in_site_packages(package: &str, prefix: &str) -> Option<PathBuf> {
    let mut roots: Vec<PathBuf> = Vec::new();
    if let Some(v) = std::env::var_os("VIRTUAL_ENV") {
        roots.push(PathBuf::from(v).join("lib"));
    }
    if let Some(h) = std::env::var_os("HOME") {
        roots.push(PathBuf::from(h).join(".local/lib"));
    }
    roots.extend(["/usr/local/lib", "/usr/lib"].map(PathBuf::from));
    for root in roots {
        let Ok(entries) = std::fs::read_dir(&root) else {
            continue;
        };
        let mut pythons: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with("python3"))
            })
            .collect();
        pythons.sort();
        for py in pythons.iter().rev() {
            for site in ["site-packages", "dist-packages"] {
                let dir = py.join(site).join(package);
                if let Ok(files) = std::fs::read_dir(&dir) {
                    let mut libs: Vec<PathBuf> = files
                        .filter_map(|e| e.ok().map(|e| e.path()))
                        .filter(|p| {
                            p.file_name()
                                .is_some_and(|n| n.to_string_lossy().starts_with(prefix))
                        })
                        .collect();
                    libs.sort();
                    if let Some(l) = libs.pop() {
                        return Some(l);
                    }
                }
            }
        }
    }
    None
}

/// ONNX Runtime allows one environment per process.
static ORT_ENV: OnceLock<Result<(ort::environment::Environment, PathBuf), String>> =
    OnceLock::new();

fn ort_env() -> Result<&'static (ort::environment::Environment, PathBuf), String> {
    ORT_ENV
        .get_or_init(|| {
            let path = find_onnxruntime().ok_or(
                "no ONNX Runtime library found (set ORT_DYLIB_PATH or `pip install onnxruntime`)"
                    .to_string(),
            )?;
            let builder = ort::init_from(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            let env = builder
                .with_name("gazerace")
                .build()
                .map_err(|e| format!("{}: {e}", path.display()))?;
            Ok((env, path))
        })
        .as_ref()
        .map_err(Clone::clone)
}

/// ONNX Runtime sessions, one per model, single-threaded (two threads were not faster on
/// two cores, and the game needs the other one).
pub struct OrtEngine {
    sessions: Vec<ort::session::Session>,
    library: PathBuf,
}

impl OrtEngine {
    /// Loads ONNX Runtime (see [`find_onnxruntime`]) and the models.
    pub fn new(models: &ModelSet) -> Result<Self, GazeError> {
        let (env, library) = ort_env().map_err(GazeError::Engine)?;
        let mut sessions = Vec::new();
        for m in Model::ALL {
            let err = |e: String| GazeError::Model {
                model: m.file_name(),
                message: e,
            };
            let session = ort::session::Session::builder(env)
                .map_err(|e| err(e.to_string()))?
                .with_intra_threads(1)
                .map_err(|e| err(e.to_string()))?
                .with_inter_threads(1)
                .map_err(|e| err(e.to_string()))?
                .commit_from_memory(models.get(m))
                .map_err(|e| err(e.to_string()))?;
            sessions.push(session);
        }
        Ok(Self {
            sessions,
            library: library.clone(),
        })
    }
}

impl Engine for OrtEngine {
    fn describe(&self) -> String {
        format!("ort (ONNX Runtime, {})", self.library.display())
    }

    fn run(
        &mut self,
        model: Model,
        input: &[f32],
        outputs: &mut Vec<Vec<f32>>,
    ) -> Result<(), GazeError> {
        let side = model.input_size();
        let err = |e: String| GazeError::Model {
            model: model.file_name(),
            message: e,
        };
        let tensor = ort::value::Tensor::from_array(([1usize, side, side, 3], input.to_vec()))
            .map_err(|e| err(e.to_string()))?;
        let session = &mut self.sessions[model.index()];
        let result = session
            .run(ort::inputs![tensor])
            .map_err(|e| err(e.to_string()))?;
        outputs.resize(result.len(), Vec::new());
        for (slot, (_, value)) in outputs.iter_mut().zip(result.iter()) {
            let (_, data) = value
                .try_extract_tensor::<f32>()
                .map_err(|e| err(e.to_string()))?;
            slot.clear();
            slot.extend_from_slice(data);
        }
        Ok(())
    }
}

/// tract plans, one per model, optimised for the fixed input shape.
pub struct TractEngine {
    plans: Vec<std::sync::Arc<tract_onnx::prelude::TypedRunnableModel>>,
}

impl TractEngine {
    /// Parses and optimises the models.
    pub fn new(models: &ModelSet) -> Result<Self, GazeError> {
        use tract_onnx::prelude::*;
        let mut plans = Vec::new();
        for m in Model::ALL {
            let side = m.input_size();
            let err = |e: tract_onnx::prelude::TractError| GazeError::Model {
                model: m.file_name(),
                message: format!("{e:#}"),
            };
            let plan = tract_onnx::onnx()
                .model_for_read(&mut std::io::Cursor::new(models.get(m)))
                .and_then(|model| model.with_input_fact(0, f32::fact([1, side, side, 3]).into()))
                .and_then(|model| model.into_optimized())
                .and_then(|model| model.into_runnable())
                .map_err(err)?;
            plans.push(plan);
        }
        Ok(Self { plans })
    }
}

impl Engine for TractEngine {
    fn describe(&self) -> String {
        "tract (pure Rust)".into()
    }

    fn run(
        &mut self,
        model: Model,
        input: &[f32],
        outputs: &mut Vec<Vec<f32>>,
    ) -> Result<(), GazeError> {
        use tract_onnx::prelude::*;
        let side = model.input_size();
        let err = |e: tract_onnx::prelude::TractError| GazeError::Model {
            model: model.file_name(),
            message: format!("{e:#}"),
        };
        let tensor = Tensor::from_shape(&[1, side, side, 3], input).map_err(err)?;
        let result = self.plans[model.index()]
            .run(tvec!(tensor.into()))
            .map_err(err)?;
        outputs.resize(result.len(), Vec::new());
        for (slot, value) in outputs.iter_mut().zip(result.iter()) {
            let view = value.to_plain_array_view::<f32>().map_err(err)?;
            slot.clear();
            slot.extend(view.iter().copied());
        }
        Ok(())
    }
}
