//! The gaze thread: frames from a camera, image files, a recorded sample stream or a source the
//! caller makes (the virtual pilot) go through one [`GazePipeline`] on a thread of their own,
//! and each comes back to the caller as an [`EyeMessage`] stamped with its frame's capture
//! instant. The caller can prompt the source ([`EyeLink::prompt`]: what the person is asked to
//! do, which only the virtual pilot acts on). A camera or images that will not
//! open, or a camera that stops, is reported as a typed [`LinkProblem`] and retried every 2 s;
//! a recorded stream that will not load is reported once and the link gives up on it (its
//! thread ends). [`EyeLink::start`] waits for the engine to load and draining never blocks,
//! but dropping the link does: its `Drop` joins the thread, which can take up to about 2 s.

use super::pipeline::{GazePipeline, GazeSample};
use super::source::{
    CameraRequest, CameraSource, FileSource, FrameSource, StreamSample, TimedFrame, load_stream,
};
use super::{
    EngineChoice, FaceTracker, Features, GazeError, LandmarkModel, ModelSet, Profile, Reading,
    RgbFrame, mean_brightness, open_engine, overlay,
};
use crate::control::GazeAction;
use crate::tuning::Tuning;
use std::path::PathBuf;
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Where the gaze thread reads from.
#[derive(Debug, Clone)]
pub enum GazeSourceSpec {
    /// A webcam.
    Camera(CameraRequest),
    /// An image or a folder of images, played looping.
    Images {
        /// The image or the folder.
        path: PathBuf,
        /// The frame rate they are played at, frames/s.
        fps: f64,
    },
    /// A recorded sample stream (features only), played once in real time.
    Stream(PathBuf),
    /// A source the caller makes (the virtual pilot, which this module cannot name), opened
    /// on the gaze thread and paced at its frame rate.
    Custom(CustomSource),
}

/// A frame source made on the gaze thread by a function the caller gives.
#[derive(Clone)]
pub struct CustomSource {
    /// What it is, for messages.
    pub label: String,
    /// The rate its frames are played at, frames/s.
    pub fps: f64,
    /// Opens it (again, after an error or its end).
    pub open: std::sync::Arc<dyn Fn() -> Result<Box<dyn FrameSource>, GazeError> + Send + Sync>,
}

impl std::fmt::Debug for CustomSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CustomSource")
            .field("label", &self.label)
            .field("fps", &self.fps)
            .finish_non_exhaustive()
    }
}

impl GazeSourceSpec {
    /// `.json` → a sample stream, anything else → images at 30 frames/s.
    pub fn from_path(path: PathBuf) -> Self {
        if path.extension().is_some_and(|x| x == "json") {
            Self::Stream(path)
        } else {
            Self::Images { path, fps: 30.0 }
        }
    }
}

/// A small RGBA picture of the camera view with the landmarks drawn on it.
#[derive(Debug, Clone)]
pub struct Thumbnail {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
    /// RGBA bytes, row by row.
    pub rgba: Vec<u8>,
}

impl Thumbnail {
    /// Frames between thumbnails.
    pub const EVERY: u64 = 3;
    /// Largest thumbnail width, px.
    pub const WIDTH: u32 = 240;

    /// `frame` scaled down (nearest pixel) to at most [`Thumbnail::WIDTH`] wide.
    pub fn of(frame: &RgbFrame) -> Self {
        let scale = (frame.width as f32 / Self::WIDTH as f32).max(1.0);
        let (w, h) = (
            (frame.width as f32 / scale) as u32,
            (frame.height as f32 / scale) as u32,
        );
        let mut rgba = Vec::with_capacity((w * h * 4) as usize);
        for y in 0..h {
            for x in 0..w {
                let (sx, sy) = ((x as f32 * scale) as u32, (y as f32 * scale) as u32);
                let i = ((sy.min(frame.height - 1) * frame.width + sx.min(frame.width - 1)) * 3)
                    as usize;
                rgba.extend_from_slice(&[frame.data[i], frame.data[i + 1], frame.data[i + 2], 255]);
            }
        }
        Self {
            width: w,
            height: h,
            rgba,
        }
    }

    /// Mean brightness of the picture, 0..255 (for the "too dark" set-up hint).
    pub fn mean_brightness(&self) -> f32 {
        mean_brightness(&self.rgba, 4)
    }
}

/// Why the link has no reading for the moment. It keeps trying in every case but a recorded
/// stream that would not load. Displayed as the message, with what the link does about it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LinkProblem {
    /// The source would not open (no camera, permission, a missing file); `retrying`: the
    /// link tries again every 2 s.
    Open {
        /// What went wrong.
        message: String,
        /// Whether the link tries again.
        retrying: bool,
    },
    /// The source failed while reading (a camera unplugged): the link reopens it.
    Frame {
        /// What went wrong.
        message: String,
    },
    /// A frame could not be processed (an inference error); the next frame is tried.
    Pipeline {
        /// What went wrong.
        message: String,
    },
    /// A profile (or a calibration's landmark models) the engine cannot run: the link reads
    /// features but no actions until it is given one it can (the drone holds, then lands).
    Profile {
        /// What went wrong.
        message: String,
    },
}

impl LinkProblem {
    /// What went wrong, without what the link does about it.
    pub fn message(&self) -> &str {
        match self {
            LinkProblem::Open { message, .. }
            | LinkProblem::Frame { message }
            | LinkProblem::Pipeline { message }
            | LinkProblem::Profile { message } => message,
        }
    }
}

impl std::fmt::Display for LinkProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.message())?;
        match self {
            LinkProblem::Open { retrying: true, .. } => f.write_str(" — retrying"),
            LinkProblem::Frame { .. } => f.write_str(" — reconnecting"),
            _ => Ok(()),
        }
    }
}

impl std::error::Error for LinkProblem {}

/// What the gaze thread reports for each frame (or problem).
#[derive(Debug, Clone)]
pub struct EyeMessage {
    /// When the frame was captured (read, for files; played, for a recorded stream); for a
    /// problem, when it was seen.
    pub captured: Instant,
    /// When the gaze thread had the frame's result and sent it (`sent − captured` is the
    /// pipeline's share of the latency; the rest is the wait for the game's next step).
    pub sent: Instant,
    /// The frame's capture time on its source's clock, s (what the filter was timed by).
    pub t_s: f64,
    /// The frame's features, `None` when there is no face.
    pub features: Option<Features>,
    /// The filtered action (with a profile), `None` when there is no face or no profile.
    pub action: Option<GazeAction>,
    /// The frame's own reading before filtering (with a profile, a face and open eyes).
    pub raw: Option<Reading>,
    /// True while the eyes are closed (with a profile).
    pub eyes_closed: bool,
    /// The camera view with the landmarks drawn on it, every [`Thumbnail::EVERY`] frames.
    pub thumbnail: Option<Thumbnail>,
    /// A source or pipeline problem (this message then carries no reading).
    pub error: Option<LinkProblem>,
    /// Landmarks + iris + classify time of this frame, ms.
    pub process_ms: f64,
}

impl EyeMessage {
    fn of(sample: &GazeSample, captured: Instant, thumbnail: Option<Thumbnail>) -> Self {
        Self {
            captured,
            sent: Instant::now(),
            t_s: sample.t_s,
            features: sample.features,
            action: sample.action,
            raw: sample.raw,
            eyes_closed: sample.eyes_closed,
            thumbnail,
            error: None,
            process_ms: sample.times.total_ms + sample.classify_ms,
        }
    }

    fn problem(problem: LinkProblem) -> Self {
        let now = Instant::now();
        Self {
            captured: now,
            sent: now,
            t_s: f64::NAN,
            features: None,
            action: None,
            raw: None,
            eyes_closed: false,
            thumbnail: None,
            error: Some(problem),
            process_ms: 0.0,
        }
    }
}

#[derive(Debug)]
enum Control {
    Profile(Option<Box<Profile>>),
    Landmarks(Option<LandmarkModel>),
    Prompt(GazeAction),
}

/// How long the link waits before opening a source again.
const RETRY: Duration = Duration::from_secs(2);
/// How long [`EyeLink::start`] waits for the thread's engine to load.
const READY_TIMEOUT: Duration = Duration::from_secs(120);

/// The caller's end of the gaze thread.
pub struct EyeLink {
    rx: Option<mpsc::Receiver<EyeMessage>>,
    thread: Option<std::thread::JoinHandle<()>>,
    control: mpsc::Sender<Control>,
    /// The engine in use (or, for a recorded stream, that none runs).
    pub engine: String,
    /// The source, described.
    pub source: String,
    /// The landmark models the engine can run (a profile of others reads no actions).
    pub landmarks: Vec<LandmarkModel>,
}

impl EyeLink {
    /// Starts the gaze thread on `spec`, reading actions with `profile` (none: features only,
    /// for calibration) and the classifier and filter of `tuning`. Returns once the engine is
    /// loaded (an error if it cannot be); the source opens on the thread. A profile of
    /// landmark models the engine cannot run is not read (features only), and the first
    /// message says why ([`LinkProblem::Profile`]).
    pub fn start(
        spec: GazeSourceSpec,
        profile: Option<Profile>,
        engine: EngineChoice,
        tuning: Tuning,
    ) -> Result<Self, GazeError> {
        let (tx, rx) = mpsc::sync_channel(8);
        let (control, control_rx) = mpsc::channel();
        let (ready_tx, ready_rx) = mpsc::channel();
        let label = match &spec {
            GazeSourceSpec::Camera(r) => format!("camera {}", r.index),
            GazeSourceSpec::Images { path, .. } | GazeSourceSpec::Stream(path) => {
                path.display().to_string()
            }
            GazeSourceSpec::Custom(c) => c.label.clone(),
        };
        let thread = std::thread::Builder::new()
            .name("gaze".into())
            .spawn(move || {
                let runs = |p: &GazePipeline| {
                    LandmarkModel::ALL
                        .into_iter()
                        .filter(|m| p.can_run(*m))
                        .collect::<Vec<_>>()
                };
                let (pipeline, profile_problem) = if let GazeSourceSpec::Stream(_) = spec {
                    let pipe = GazePipeline::recorded(profile, &tuning);
                    let _ = ready_tx.send(Ok((
                        "recorded features (no inference)".to_string(),
                        runs(&pipe),
                    )));
                    (pipe, None)
                } else {
                    let opened = open_engine(engine, &ModelSet::builtin()).and_then(|(e, note)| {
                        let d = e.describe();
                        Ok((
                            GazePipeline::new(FaceTracker::new(e), None, &tuning)?,
                            d,
                            note,
                        ))
                    });
                    match opened {
                        Ok((mut pipe, d, note)) => {
                            let d = match note {
                                Some(n) => format!("{d} — {n}"),
                                None => d,
                            };
                            let _ = ready_tx.send(Ok((d, runs(&pipe))));
                            // A profile the engine cannot run: features only, and said so.
                            let problem = pipe.set_profile(profile).err();
                            (pipe, problem)
                        }
                        Err(e) => {
                            let _ = ready_tx.send(Err(e));
                            return;
                        }
                    }
                };
                let mut thread = GazeThread {
                    pipeline,
                    tx,
                    control: control_rx,
                    prompt: None,
                };
                if let Some(e) = profile_problem {
                    thread.send(EyeMessage::problem(LinkProblem::Profile {
                        message: e.to_string(),
                    }));
                }
                match spec {
                    GazeSourceSpec::Stream(path) => thread.play_stream(&path),
                    GazeSourceSpec::Camera(req) => thread
                        .run_frames(|| CameraSource::open(req).map(|c| Box::new(c) as _), None),
                    GazeSourceSpec::Images { path, fps } => thread.run_frames(
                        || FileSource::open(&path, fps, 1).map(|s| Box::new(s.looping(true)) as _),
                        Some(fps),
                    ),
                    GazeSourceSpec::Custom(c) => thread.run_frames(|| (c.open)(), Some(c.fps)),
                }
            })
            .map_err(GazeError::ThreadSpawn)?;
        let (engine, landmarks) = ready_rx
            .recv_timeout(READY_TIMEOUT)
            .map_err(|_| GazeError::ThreadNotReady)??;
        Ok(Self {
            rx: Some(rx),
            thread: Some(thread),
            control,
            engine,
            source: label,
            landmarks,
        })
    }

    /// Every message since the last call, oldest first (never blocks).
    pub fn drain(&self) -> Vec<EyeMessage> {
        self.rx
            .as_ref()
            .map(|rx| rx.try_iter().collect())
            .unwrap_or_default()
    }

    /// Switches the profile the thread reads actions with (`None`: features only), and the
    /// landmark models to the profile's; the filter starts afresh from the next frame. A
    /// profile the engine cannot run comes back as [`LinkProblem::Profile`].
    pub fn set_profile(&self, profile: Option<Profile>) {
        let _ = self.control.send(Control::Profile(profile.map(Box::new)));
    }

    /// Runs `model`'s landmarks from the next frame, or (`None`) the engine's best: for a
    /// calibration ([`GazePipeline::use_landmarks`]). One the engine cannot run comes back as
    /// [`LinkProblem::Profile`].
    pub fn use_landmarks(&self, model: Option<LandmarkModel>) {
        let _ = self.control.send(Control::Landmarks(model));
    }

    /// Tells the source what the person is asked to do now ([`FrameSource::prompt`]: a
    /// camera ignores it, the virtual pilot does it).
    pub fn prompt(&self, action: GazeAction) {
        self.prompter().prompt(action);
    }

    /// A handle that prompts the source from elsewhere (a pilot that decides what the
    /// virtual person does).
    pub fn prompter(&self) -> Prompter {
        Prompter(self.control.clone())
    }
}

/// Prompts a link's source ([`EyeLink::prompter`]); does nothing once the link is gone.
#[derive(Debug, Clone)]
pub struct Prompter(mpsc::Sender<Control>);

impl Prompter {
    /// Tells the source what the person is asked to do now.
    pub fn prompt(&self, action: GazeAction) {
        let _ = self.0.send(Control::Prompt(action));
    }
}

impl Drop for EyeLink {
    /// Closes the channel and waits for the thread to notice, so no inference is running when
    /// the program exits. This blocks: the thread stops at its next frame or once a retry's
    /// wait (2 s) or a camera's frame timeout (2 s) is over; a camera still opening, up to 10 s.
    fn drop(&mut self) {
        self.rx.take();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The thread's side: the pipeline, where its messages go, and the caller's requests.
struct GazeThread {
    pipeline: GazePipeline,
    tx: mpsc::SyncSender<EyeMessage>,
    control: mpsc::Receiver<Control>,
    /// The latest prompt, given to the source (again when it is opened again).
    prompt: Option<GazeAction>,
}

impl GazeThread {
    /// Sends a message (dropped when the caller is behind); false once the caller is gone.
    fn send(&self, m: EyeMessage) -> bool {
        match self.tx.try_send(m) {
            Ok(()) | Err(mpsc::TrySendError::Full(_)) => true,
            Err(mpsc::TrySendError::Disconnected(_)) => false,
        }
    }

    /// Applies the caller's requests; true when a new prompt came. A profile or landmark
    /// models the engine cannot run are reported ([`LinkProblem::Profile`]).
    fn apply(&mut self) -> bool {
        let mut prompted = false;
        while let Ok(c) = self.control.try_recv() {
            let applied = match c {
                Control::Profile(p) => self.pipeline.set_profile(p.map(|p| *p)),
                Control::Landmarks(m) => self.pipeline.use_landmarks(m),
                Control::Prompt(a) => {
                    self.prompt = Some(a);
                    prompted = true;
                    Ok(())
                }
            };
            if let Err(e) = applied {
                self.send(EyeMessage::problem(LinkProblem::Profile {
                    message: e.to_string(),
                }));
            }
        }
        prompted
    }

    /// Plays a recorded stream in real time: each sample is due at its `t_s` after the start.
    fn play_stream(&mut self, path: &std::path::Path) {
        let samples: Vec<StreamSample> = match load_stream(path) {
            Ok(s) => s,
            Err(e) => {
                self.send(EyeMessage::problem(LinkProblem::Open {
                    message: e.to_string(),
                    retrying: false,
                }));
                return;
            }
        };
        let start = Instant::now();
        for s in samples {
            // Streams are checked on load (0 ≤ t_s ≤ a week); never panic on one that was not.
            let due = start
                + Duration::try_from_secs_f64(s.t_s.max(0.0)).unwrap_or(Duration::from_secs(0));
            if let Some(wait) = due.checked_duration_since(Instant::now()) {
                std::thread::sleep(wait);
            }
            self.apply();
            let captured = Instant::now();
            let sample = self.pipeline.process_features(s.t_s, s.features);
            if !self.send(EyeMessage::of(&sample, captured, None)) {
                return;
            }
        }
    }

    /// Runs frames from the source `open` makes, reopening it after an error; files (`fps`
    /// given) are paced at their frame rate, not as fast as inference goes.
    fn run_frames(
        &mut self,
        open: impl Fn() -> Result<Box<dyn FrameSource>, GazeError>,
        fps: Option<f64>,
    ) {
        let mut source: Option<Box<dyn FrameSource>> = None;
        let mut n = 0u64;
        loop {
            let prompted = self.apply();
            if let (true, Some(src), Some(a)) = (prompted, source.as_mut(), self.prompt) {
                src.prompt(a);
            }
            let Some(src) = source.as_mut() else {
                match open() {
                    Ok(mut s) => {
                        // A new source, a new clock: the filter starts again.
                        self.pipeline.restart();
                        if let Some(a) = self.prompt {
                            s.prompt(a);
                        }
                        source = Some(s);
                    }
                    Err(e) => {
                        // Hold and try again: the message keeps the pilot informed.
                        let p = LinkProblem::Open {
                            message: e.to_string(),
                            retrying: true,
                        };
                        if !self.send(EyeMessage::problem(p)) {
                            return;
                        }
                        std::thread::sleep(RETRY);
                    }
                }
                continue;
            };
            let frame = match src.next_frame() {
                Some(Ok(f)) => f,
                Some(Err(e)) => {
                    source = None;
                    let p = LinkProblem::Frame {
                        message: e.to_string(),
                    };
                    if !self.send(EyeMessage::problem(p)) {
                        return;
                    }
                    continue;
                }
                None => {
                    source = None; // the source ended: open it again
                    continue;
                }
            };
            n += 1;
            if !self.frame(&frame, n.is_multiple_of(Thumbnail::EVERY)) {
                return;
            }
            if let Some(fps) = fps {
                let due = frame.captured + Duration::from_secs_f64(1.0 / fps.max(1.0));
                if let Some(wait) = due.checked_duration_since(Instant::now()) {
                    std::thread::sleep(wait);
                }
            }
        }
    }

    /// One frame through the pipeline, reported; false once the caller is gone.
    fn frame(&mut self, frame: &TimedFrame, with_thumbnail: bool) -> bool {
        let sample = match self.pipeline.process(frame) {
            Ok(s) => s,
            Err(e) => {
                return self.send(EyeMessage::problem(LinkProblem::Pipeline {
                    message: e.to_string(),
                }));
            }
        };
        let thumb = with_thumbnail.then(|| {
            let mut f = frame.frame.clone();
            overlay::draw(&mut f, sample.face.as_ref(), sample.features.as_ref());
            Thumbnail::of(&f)
        });
        self.send(EyeMessage::of(&sample, frame.captured, thumb))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn problems_read_as_before_and_compare_as_values() {
        let open = LinkProblem::Open {
            message: "no camera found".into(),
            retrying: true,
        };
        assert_eq!(open.to_string(), "no camera found — retrying");
        let stream = LinkProblem::Open {
            message: "s.json: line 1".into(),
            retrying: false,
        };
        assert_eq!(stream.to_string(), "s.json: line 1");
        let frame = LinkProblem::Frame {
            message: "camera disconnected: x".into(),
        };
        assert_eq!(frame.to_string(), "camera disconnected: x — reconnecting");
        assert_ne!(open, stream);
        assert_eq!(open.clone(), open);
    }

    /// Starts a link on the stream file `name` holding `text`, and waits for `n` messages.
    fn play(name: &str, text: &str, n: usize) -> (EyeLink, Vec<EyeMessage>) {
        let dir = std::env::temp_dir().join(format!("gazerace-link-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(name), text).unwrap();
        let spec = GazeSourceSpec::from_path(dir.join(name));
        let link = EyeLink::start(spec, None, EngineChoice::Auto, Tuning::default()).unwrap();
        let (mut got, until) = (Vec::new(), Instant::now() + Duration::from_secs(5));
        while got.len() < n && Instant::now() < until {
            got.extend(link.drain());
            std::thread::sleep(Duration::from_millis(5));
        }
        (link, got)
    }

    #[test]
    fn a_recorded_stream_plays_through_the_pipeline_and_a_broken_one_says_so() {
        let samples = r#"[{"t_s": 0.0, "features": null}, {"t_s": 0.02, "features": null}]"#;
        let (link, got) = play("stream.json", samples, 2);
        assert_eq!(link.engine, "recorded features (no inference)");
        assert_eq!(got.len(), 2);
        assert_eq!(got[1].t_s, 0.02, "stamped with the recording's time");
        assert!(
            got.iter()
                .all(|m| m.error.is_none() && m.features.is_none())
        );
        let (_, got) = play("broken.json", "[{", 1);
        assert!(matches!(got[0].error, Some(LinkProblem::Open { retrying, .. }) if !retrying));
    }

    #[test]
    fn a_profile_the_engine_cannot_run_starts_the_link_reading_features_and_says_why() {
        let profile = Profile {
            version: super::super::calibrate::PROFILE_VERSION,
            user: "u".into(),
            features: Vec::new(),
            actions: Vec::new(),
            neutral_head_rad: [0.0; 3],
            face_scale_px: 100.0,
            landmarks: LandmarkModel::FaceMeshWithAttention,
        };
        let spec = GazeSourceSpec::from_path("tests/data/astronaut.png".into());
        let link = EyeLink::start(spec, Some(profile), EngineChoice::Tract, Tuning::default())
            .expect("the link starts all the same");
        assert_eq!(link.landmarks, vec![LandmarkModel::FaceMeshAndIris]);
        let (mut got, until) = (Vec::new(), Instant::now() + Duration::from_secs(30));
        while got.len() < 2 && Instant::now() < until {
            got.extend(link.drain());
            std::thread::sleep(Duration::from_millis(5));
        }
        assert!(!got.is_empty(), "no message in 30 s");
        let Some(LinkProblem::Profile { message }) = &got[0].error else {
            panic!("first message: {:?}", got[0].error);
        };
        assert!(message.contains("face-mesh-with-attention"), "{message}");
        assert!(
            got[1..]
                .iter()
                .all(|m| m.features.is_some() && m.action.is_none()),
            "features, no actions"
        );
    }
}
