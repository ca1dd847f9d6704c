//! The landmark pipeline of MediaPipe Iris: detect the face (when it is not tracked, and once
//! a second to place the crop afresh), crop it square and rotated, run the 468-point face
//! mesh, crop each eye, run the iris model (the subject's left eye mirrored), and map every
//! point back to frame pixels. The next frame's face crop comes from this frame's landmarks.
//! With an engine that offers it (LiteRT's, by default), MediaPipe's single face mesh with
//! attention gives the mesh and the right eye in one pass instead ([`super::attention`]).

use super::GazeError;
use super::crop::{RgbFrame, Roi, rotation_from, square_roi};
use super::detect::{Detection, anchors, decode};
use super::engine::{Engine, Model};
use glam::Vec2;
use std::time::Instant;

/// Face-mesh indices of the subject's right eye corners (outer, inner), as MediaPipe Iris
/// crops it (not mirrored).
pub const RIGHT_EYE_CORNERS: [usize; 2] = [33, 133];
/// Face-mesh indices of the subject's left eye corners (inner, outer); this eye is mirrored.
pub const LEFT_EYE_CORNERS: [usize; 2] = [362, 263];
/// Face crop: the box (detection or landmarks) scaled by this, square.
const FACE_SCALE: f32 = 1.5;
/// Eye crop: the corners' box scaled by this, square.
const EYE_SCALE: f32 = 2.3;
/// Below this face-flag score the face is lost.
pub const MIN_PRESENCE: f32 = 0.5;

/// Which landmark models gave a face's points. Their landmarks differ (the single model's
/// mesh is its own network's, and its eye is refined from the mesh's feature map rather than
/// a crop of the image), so a profile is calibrated with one and read with the same one
/// ([`super::Profile::landmarks`]), and the classifier's pose compensation is fitted per
/// model ([`crate::tuning::ClassifierTuning::fit`]).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum LandmarkModel {
    /// MediaPipe Iris: the 468-point face mesh, then the iris model on a 64 px crop of the eye
    /// (every engine; what profiles made before December 24 were calibrated with).
    #[default]
    FaceMeshAndIris,
    /// MediaPipe's single face mesh with attention: mesh and eyes in one pass (LiteRT only,
    /// [`super::attention`]).
    FaceMeshWithAttention,
}

impl LandmarkModel {
    /// Both, the face mesh and iris models first.
    pub const ALL: [LandmarkModel; 2] = [
        LandmarkModel::FaceMeshAndIris,
        LandmarkModel::FaceMeshWithAttention,
    ];

    /// The single model when `one_model`, else the face mesh and iris models.
    fn of(one_model: bool) -> Self {
        if one_model {
            LandmarkModel::FaceMeshWithAttention
        } else {
            LandmarkModel::FaceMeshAndIris
        }
    }

    /// The name used in files and messages (`face-mesh-and-iris`, `face-mesh-with-attention`).
    pub fn name(self) -> &'static str {
        match self {
            LandmarkModel::FaceMeshAndIris => "face-mesh-and-iris",
            LandmarkModel::FaceMeshWithAttention => "face-mesh-with-attention",
        }
    }
}

/// One eye's landmarks, px.
#[derive(Debug, Clone, PartialEq)]
pub struct Eye {
    /// Iris centre.
    pub iris_center: Vec2,
    /// Iris contour: 4 points around the centre.
    pub iris_contour: [Vec2; 4],
    /// The iris model's 71 eye-region points (eyelids, then brow), px.
    pub region: Vec<Vec2>,
    /// The crop the iris model saw.
    pub roi: Roi,
}

/// A face found in a frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Face {
    /// Face-flag confidence, 0..1.
    pub presence: f32,
    /// The 468 face-mesh landmarks, px (z in px too, relative depth).
    pub landmarks: Vec<glam::Vec3>,
    /// The subject's right eye (the paper's eye; on the image's left in an unmirrored frame).
    pub right_eye: Eye,
    /// The subject's left eye, when the tracker runs both (the paper needs only the right).
    pub left_eye: Option<Eye>,
    /// The face crop used.
    pub roi: Roi,
    /// The detection, when the detector ran this frame.
    pub detection: Option<Detection>,
    /// The models that gave the mesh and the right eye.
    pub model: LandmarkModel,
}

impl Face {
    /// Landmark `i` in the image plane, px.
    pub fn point(&self, i: usize) -> Vec2 {
        self.landmarks[i].truncate()
    }
}

/// Wall time of each stage for one frame, ms (`None` for a stage that did not run).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct StageTimes {
    /// Face detection.
    pub detect_ms: Option<f64>,
    /// Face mesh (crop and model; with the single face mesh with attention, the eyes too).
    pub landmarks_ms: Option<f64>,
    /// The iris model(s) (crops and runs).
    pub iris_ms: Option<f64>,
    /// The whole frame.
    pub total_ms: f64,
}

/// Tracks one face across frames.
pub struct FaceTracker {
    engine: Box<dyn Engine>,
    anchors: Vec<Vec2>,
    /// Each model's input, kept apart so that no frame re-zeroes a buffer another model
    /// shrank (indexed by `Model as usize`).
    inputs: [Vec<f32>; Model::ALL.len()],
    outputs: Vec<Vec<f32>>,
    tracked: Option<Roi>,
    /// Frames tracked since the detector last placed the crop.
    tracked_frames: u32,
    both_eyes: bool,
    /// Runs MediaPipe's face mesh with attention (mesh and right eye in one pass) instead of
    /// the face mesh then the iris model: by default when the engine offers it
    /// ([`Engine::offers_face_with_irises`]; LiteRT's `with_one_model`), or as
    /// [`FaceTracker::use_model`] says.
    one_model: bool,
}

/// Frames the tracker follows the face from its own landmarks before the detector places the
/// crop afresh (once a second at 30 frames/s): a crop that slid off the face while the face
/// mesh still reports one — after a sudden jump of the head, say — is corrected within a
/// second instead of never. About one detector run (≈ 1 ms) per second.
pub const REDETECT_EVERY_FRAMES: u32 = 30;

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

impl FaceTracker {
    /// A tracker running its models on `engine`.
    pub fn new(engine: Box<dyn Engine>) -> Self {
        Self {
            one_model: engine.offers_face_with_irises(),
            engine,
            anchors: anchors(),
            inputs: Default::default(),
            outputs: Vec::new(),
            tracked: None,
            tracked_frames: 0,
            both_eyes: false,
        }
    }

    /// Runs the iris model on both eyes instead of only the subject's right one (twice the
    /// iris cost; the features use the right eye only). With the single face mesh with
    /// attention, the right eye comes from that model and the left from the iris model.
    pub fn with_both_eyes(mut self, on: bool) -> Self {
        self.both_eyes = on;
        self
    }

    /// The landmark models the next frame runs.
    pub fn model(&self) -> LandmarkModel {
        LandmarkModel::of(self.one_model)
    }

    /// The landmark models this engine runs best: the single model when it offers it.
    pub fn preferred_model(&self) -> LandmarkModel {
        LandmarkModel::of(self.engine.offers_face_with_irises())
    }

    /// Whether this engine can run `model` (every engine runs the face mesh and iris models).
    pub fn can_run(&self, model: LandmarkModel) -> bool {
        model == LandmarkModel::FaceMeshAndIris || self.engine.offers_face_with_irises()
    }

    /// Runs `model` from the next frame on (a profile is read with the models it was
    /// calibrated with); an error, and no change, when the engine cannot run it.
    pub fn use_model(&mut self, model: LandmarkModel) -> Result<(), GazeError> {
        if !self.can_run(model) {
            return Err(GazeError::LandmarkModel {
                wanted: model,
                engine: self.engine.describe(),
            });
        }
        self.one_model = model == LandmarkModel::FaceMeshWithAttention;
        Ok(())
    }

    /// The engine in use, one line.
    pub fn engine(&self) -> String {
        self.engine.describe()
    }

    /// Forgets the tracked face: the next frame runs the detector.
    pub fn reset(&mut self) {
        self.tracked = None;
    }

    /// True when the next frame will reuse this frame's landmarks instead of detecting.
    pub fn is_tracking(&self) -> bool {
        self.tracked.is_some()
    }

    /// Runs the detector on a frame: faces, best first, px.
    pub fn detect(&mut self, frame: &RgbFrame) -> Result<Vec<Detection>, GazeError> {
        // The detector sees the frame letterboxed into a square (MediaPipe's FIT).
        let side = frame.width.max(frame.height) as f32;
        let center = Vec2::new(frame.width as f32, frame.height as f32) / 2.0;
        let roi = Roi {
            center,
            side,
            rotation: 0.0,
        };
        let input = &mut self.inputs[Model::FaceDetector as usize];
        roi.sample(frame, 128, -1.0, 1.0, false, input);
        self.engine
            .run(Model::FaceDetector, input, &mut self.outputs)?;
        let (regressors, scores) = two_outputs(Model::FaceDetector, &self.outputs)?;
        let origin = center - Vec2::splat(side / 2.0);
        Ok(decode(&self.anchors, regressors, scores)
            .into_iter()
            .map(|d| d.to_frame(origin, side))
            .collect())
    }

    /// Finds the face in `frame`: from the last frame's landmarks when tracking, else from the
    /// detector. `Ok(None)` is "no face" (the tracker then detects on the next frame).
    pub fn process(&mut self, frame: &RgbFrame) -> Result<(Option<Face>, StageTimes), GazeError> {
        let start = Instant::now();
        let mut times = StageTimes::default();
        let mut face = None;
        // At most two tries: the tracked crop, then a fresh detection if the face was lost.
        for attempt in 0..2 {
            let tracked = self.tracked.take();
            let recheck = self.tracked_frames >= REDETECT_EVERY_FRAMES;
            let (roi, detection) = match tracked {
                Some(roi) if attempt == 0 && !recheck => {
                    self.tracked_frames += 1;
                    (roi, None)
                }
                _ => {
                    let t = Instant::now();
                    let found = self.detect(frame)?;
                    times.detect_ms = Some(ms(t));
                    self.tracked_frames = 0;
                    match (found.first().copied(), tracked) {
                        (Some(d), _) => {
                            let rotation = rotation_from(d.keypoints[0], d.keypoints[1]);
                            (square_roi(d.center, d.size, rotation, FACE_SCALE), Some(d))
                        }
                        // A re-check that finds nothing keeps following the landmarks.
                        (None, Some(roi)) if attempt == 0 => (roi, None),
                        (None, _) => break,
                    }
                }
            };
            let t = Instant::now();
            let one = if self.one_model {
                self.mesh_with_eye(frame, &roi)?
            } else {
                None
            };
            let (mesh, eye) = match one {
                Some(Some((presence, landmarks, eye))) => (Some((presence, landmarks)), Some(eye)),
                Some(None) => (None, None),
                None => (self.mesh(frame, &roi)?, None),
            };
            times.landmarks_ms = Some(ms(t));
            let Some((presence, landmarks)) = mesh else {
                if detection.is_some() {
                    break; // a fresh detection that the mesh rejects: no face
                }
                continue;
            };
            let t = Instant::now();
            let model = LandmarkModel::of(eye.is_some());
            let right_eye = match eye {
                Some(eye) => eye,
                None => self.eye(frame, &landmarks, RIGHT_EYE_CORNERS, false)?,
            };
            let left_eye = if self.both_eyes {
                Some(self.eye(frame, &landmarks, LEFT_EYE_CORNERS, true)?)
            } else {
                None
            };
            times.iris_ms =
                (model == LandmarkModel::FaceMeshAndIris || left_eye.is_some()).then(|| ms(t));
            self.tracked = next_roi(frame, &landmarks);
            face = Some(Face {
                presence,
                landmarks,
                right_eye,
                left_eye,
                roi,
                detection,
                model,
            });
            break;
        }
        times.total_ms = ms(start);
        Ok((face, times))
    }

    /// The face mesh in `roi`, or `None` when the face flag says there is no face.
    fn mesh(
        &mut self,
        frame: &RgbFrame,
        roi: &Roi,
    ) -> Result<Option<(f32, Vec<glam::Vec3>)>, GazeError> {
        let input = &mut self.inputs[Model::FaceLandmarks as usize];
        roi.sample(frame, 192, 0.0, 1.0, false, input);
        self.engine
            .run(Model::FaceLandmarks, input, &mut self.outputs)?;
        let (points, flag) = two_outputs(Model::FaceLandmarks, &self.outputs)?;
        let presence = presence(flag);
        if presence < MIN_PRESENCE || points.len() < 468 * 3 {
            return Ok(None);
        }
        Ok(Some((presence, mesh_points(points, roi))))
    }

    /// The mesh and the right eye from the single face mesh with attention: `Ok(None)` when
    /// the engine cannot run it, `Ok(Some(None))` when the face flag says there is no face.
    #[allow(clippy::type_complexity)]
    fn mesh_with_eye(
        &mut self,
        frame: &RgbFrame,
        roi: &Roi,
    ) -> Result<Option<Option<(f32, Vec<glam::Vec3>, Eye)>>, GazeError> {
        let input = &mut self.inputs[Model::FaceLandmarks as usize];
        roi.sample(frame, 192, 0.0, 1.0, false, input);
        let Some(run) = self.engine.run_face_with_irises(input, &mut self.outputs) else {
            return Ok(None);
        };
        run?;
        let short = || GazeError::Model {
            model: super::attention::FILE_NAME,
            message: format!(
                "outputs of {:?} values",
                self.outputs.iter().map(Vec::len).collect::<Vec<_>>()
            ),
        };
        let [points, flag, region, iris] = self.outputs.as_slice() else {
            return Err(short());
        };
        if points.len() < 468 * 3 || region.len() < 71 * 2 || iris.len() < 5 * 2 {
            return Err(short());
        }
        let presence = presence(flag);
        if presence < MIN_PRESENCE {
            return Ok(Some(None));
        }
        let to_frame = |p: &[f32]| roi.to_frame(Vec2::new(p[0], p[1]) / 192.0);
        let landmarks = mesh_points(points, roi);
        let iris: Vec<Vec2> = iris.chunks_exact(2).take(5).map(to_frame).collect();
        let eye = Eye {
            iris_center: iris[0],
            iris_contour: [iris[1], iris[2], iris[3], iris[4]],
            region: region.chunks_exact(2).take(71).map(to_frame).collect(),
            // The crop the iris model would have seen, for drawing (this model crops features).
            roi: eye_roi(&landmarks, RIGHT_EYE_CORNERS),
        };
        Ok(Some(Some((presence, landmarks, eye))))
    }

    fn eye(
        &mut self,
        frame: &RgbFrame,
        lm: &[glam::Vec3],
        corners: [usize; 2],
        mirror: bool,
    ) -> Result<Eye, GazeError> {
        let roi = eye_roi(lm, corners);
        let input = &mut self.inputs[Model::Iris as usize];
        roi.sample(frame, 64, 0.0, 1.0, mirror, input);
        self.engine.run(Model::Iris, input, &mut self.outputs)?;
        let (region, iris) = two_outputs(Model::Iris, &self.outputs)?;
        let map = |p: &[f32]| {
            let u = if mirror { 64.0 - p[0] } else { p[0] };
            roi.to_frame(Vec2::new(u, p[1]) / 64.0)
        };
        let iris: Vec<Vec2> = iris.chunks_exact(3).map(map).collect();
        if iris.len() < 5 {
            return Err(GazeError::Model {
                model: Model::Iris.file_name(),
                message: "iris output too short".into(),
            });
        }
        Ok(Eye {
            iris_center: iris[0],
            iris_contour: [iris[1], iris[2], iris[3], iris[4]],
            region: region.chunks_exact(3).map(map).collect(),
            roi,
        })
    }
}

/// The face flag's probability, from its logit (no flag: no face).
fn presence(flag: &[f32]) -> f32 {
    1.0 / (1.0 + (-flag.first().copied().unwrap_or(-100.0)).exp())
}

/// The 468 mesh points of a face model's output (x, y, z in the 192 px crop's pixels) in frame
/// pixels (z scaled alike).
fn mesh_points(points: &[f32], roi: &Roi) -> Vec<glam::Vec3> {
    points
        .chunks_exact(3)
        .take(468)
        .map(|p| {
            let xy = roi.to_frame(Vec2::new(p[0], p[1]) / 192.0);
            xy.extend(p[2] / 192.0 * roi.side)
        })
        .collect()
}

/// The iris model's crop of an eye: the box of its two corners, square, scaled, turned by
/// the line through them.
fn eye_roi(lm: &[glam::Vec3], corners: [usize; 2]) -> Roi {
    let (a, b) = (lm[corners[0]].truncate(), lm[corners[1]].truncate());
    square_roi((a + b) / 2.0, (b - a).abs(), rotation_from(a, b), EYE_SCALE)
}

/// A model's two outputs, or an error naming the model when it gave another number.
fn two_outputs(model: Model, outputs: &[Vec<f32>]) -> Result<(&[f32], &[f32]), GazeError> {
    match outputs {
        [a, b] => Ok((a, b)),
        _ => Err(GazeError::Model {
            model: model.file_name(),
            message: format!("expected 2 outputs, got {}", outputs.len()),
        }),
    }
}

/// The face crop for the next frame, from this frame's landmarks (their box, turned by the eye
/// line 33 → 263, scaled 1.5); `None` when the face has drifted out of the frame.
fn next_roi(frame: &RgbFrame, lm: &[glam::Vec3]) -> Option<Roi> {
    let (mut lo, mut hi) = (Vec2::splat(f32::MAX), Vec2::splat(f32::MIN));
    for p in lm {
        lo = lo.min(p.truncate());
        hi = hi.max(p.truncate());
    }
    let center = (lo + hi) / 2.0;
    let inside = center.x >= 0.0
        && center.y >= 0.0
        && center.x < frame.width as f32
        && center.y < frame.height as f32;
    inside.then(|| {
        square_roi(
            center,
            hi - lo,
            rotation_from(lm[33].truncate(), lm[263].truncate()),
            FACE_SCALE,
        )
    })
}
