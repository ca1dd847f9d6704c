//! Eye input in the game: the game's end of the gaze link and the owner of the pilot's profile.
//! It starts the link, drains its messages into the HUD's status and the calibration, loads the
//! profile (again when the pilot changes) and saves a calibration into it, and makes the eyes a
//! [`Pilot`] for an attempt. (The calibration screen and its state use the gaze side's
//! calibration types directly.)
//!
//! The eye pilot ([`EyePilot`]) reads an [`EyeFeed`] the window fills once per frame (the
//! link's messages, the gamepad as safety pilot) and asks the failsafes for every sim step's
//! command, on sim time. Every number comes from the settings' [`Tuning`].

use super::problem::EyeProblem;
use crate::control::{GazeAction, Sticks};
pub use crate::gaze::EyeState;
use crate::gaze::source::{CameraRequest, FrameSource, list_cameras};
use crate::gaze::{
    Calibration, CustomSource, EngineChoice, EyeFeed, EyeLink, EyeMessage, EyePilot, Features,
    GazeError, GazeSourceSpec, Profile, Prompter, Thumbnail,
};
use crate::pilot::Pilot;
use crate::tuning::Tuning;
use crate::virtual_pilot::VIRTUAL_FPS;
use crate::virtual_pilot::source::VirtualSource;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Where eye input comes from (the command line's choices).
#[derive(Debug, Clone)]
pub struct EyeSource {
    /// Images, a folder or a recorded sample stream instead of the camera.
    pub files: Option<PathBuf>,
    /// The virtual pilot (this person seed) instead of the camera: they perform what the
    /// calibration asks, and in flight what a gaze bot decides.
    pub virtual_seed: Option<u64>,
    /// The camera's index otherwise.
    pub camera_index: u32,
    /// The inference engine.
    pub engine: EngineChoice,
}

/// The eye side of the game: the gaze link, the pilot's profile, the latest message and
/// picture, and the feed of the attempt flown with the eyes.
pub struct EyeInput {
    source: EyeSource,
    link: Option<EyeLink>,
    error: Option<EyeProblem>,
    profile: Option<Profile>,
    feed: EyeFeed,
    last: Option<EyeMessage>,
    picture: Option<(Thumbnail, bool)>,
    brightness: Option<f32>,
    cameras: Vec<(u32, String)>,
    /// The last prompt sent to the link's source.
    prompted: Option<GazeAction>,
}

/// What came out of the link since the last frame, for the game to act on.
#[derive(Debug, Default)]
pub struct Drained {
    /// New link problems, in words (each once, until the link recovers).
    pub problems: Vec<String>,
    /// Each message's features, oldest first, for the calibration.
    pub features: Vec<Option<Features>>,
}

/// What the screens show about eye input, as plain data.
#[derive(Debug, Clone, Copy)]
pub struct EyeStatus<'a> {
    /// Why the link could not start, if it could not.
    pub error: Option<&'a EyeProblem>,
    /// The first camera found at start (index, name).
    pub first_camera: Option<&'a (u32, String)>,
    /// The link is running.
    pub running: bool,
    /// The pilot has a profile.
    pub calibrated: bool,
    /// The link's source and engine, described.
    pub link: Option<(&'a str, &'a str)>,
    /// A message arrived.
    pub heard: bool,
    /// The latest message's features (`None`: no face, or none yet).
    pub features: Option<Features>,
    /// The latest message's filtered action (`None`: no face, no profile, or none yet).
    pub action: Option<GazeAction>,
    /// The latest message's own reading's confidence, 0 without one.
    pub confidence: f32,
    /// The camera picture's mean brightness (0..255), once there is a picture.
    pub mean_brightness: Option<f32>,
    /// Why the eyes fly or not (the failsafes).
    pub state: EyeState,
    /// Capture → command latency of this attempt, ms: (p50, p95), once measured.
    pub latency_ms: Option<(f64, f64)>,
}

/// A camera picture to show: RGBA, `size` = [width, height] px.
#[derive(Debug, Clone, Copy)]
pub struct Picture<'a> {
    /// Width and height, px.
    pub size: [usize; 2],
    /// RGBA bytes, row by row.
    pub rgba: &'a [u8],
}

impl EyeInput {
    /// Eye input from `source` with the profile in `profile_path` (none if it is missing; one
    /// that does not load is reported and ignored). Lists the cameras unless files are given.
    pub fn new(source: EyeSource, profile_path: &Path) -> Self {
        let (profile, problem) = read_profile(profile_path);
        if let Some(e) = problem {
            eprintln!("gazerace: {e}");
        }
        let cameras = if source.files.is_some() || source.virtual_seed.is_some() {
            Vec::new()
        } else {
            list_cameras().unwrap_or_default()
        };
        Self {
            source,
            link: None,
            error: None,
            profile,
            feed: EyeFeed::new(),
            last: None,
            picture: None,
            brightness: None,
            cameras,
            prompted: None,
        }
    }

    /// Makes the profile in `path` the pilot's from now on (another pilot's, after a rename):
    /// none if it is missing or does not load, and the link reads with it. Returns why a
    /// profile that is there did not load.
    pub fn reload_profile(&mut self, path: &Path) -> Option<GazeError> {
        let (profile, problem) = read_profile(path);
        if let Some(l) = &self.link {
            l.set_profile(profile.clone());
        }
        self.profile = profile;
        problem
    }

    /// Starts the gaze thread (with `tuning`'s classifier and filter) if it is not running;
    /// why when it cannot.
    pub fn ensure_link(&mut self, tuning: Tuning) -> Result<(), EyeProblem> {
        if self.link.is_some() {
            return Ok(());
        }
        let spec = match (&self.source.files, self.source.virtual_seed) {
            (_, Some(seed)) => GazeSourceSpec::Custom(CustomSource {
                label: format!("virtual pilot {seed}"),
                fps: VIRTUAL_FPS,
                open: Arc::new(move || {
                    VirtualSource::new(seed, None)
                        .map(|s| Box::new(s) as Box<dyn FrameSource>)
                        .map_err(|e| GazeError::Engine(format!("virtual pilot: {e}")))
                }),
            }),
            (Some(p), None) => GazeSourceSpec::from_path(p.clone()),
            (None, None) => GazeSourceSpec::Camera(CameraRequest {
                index: self.source.camera_index,
                ..CameraRequest::default()
            }),
        };
        match EyeLink::start(spec, self.profile.clone(), self.source.engine, tuning) {
            Ok(l) => {
                eprintln!("gazerace: eye input from {} on {}", l.source, l.engine);
                self.link = Some(l);
                self.error = None;
                Ok(())
            }
            Err(e) => {
                let problem = EyeProblem::Unavailable(Arc::new(e));
                self.error = Some(problem.clone());
                Err(problem)
            }
        }
    }

    /// The eyes as the pilot of a new attempt, with `tuning`'s failsafes and action
    /// magnitudes and fresh latency figures; why when they cannot fly (no profile, no link).
    pub fn pilot(&mut self, tuning: Tuning) -> Result<Box<dyn Pilot>, EyeProblem> {
        let Some(profile) = self.profile.clone() else {
            return Err(EyeProblem::NoProfile);
        };
        self.ensure_link(tuning)?;
        self.check_landmarks(&profile)?;
        if let Some(l) = &self.link {
            l.set_profile(Some(profile));
        }
        self.feed = EyeFeed::new();
        Ok(Box::new(EyePilot::new(
            self.feed.clone(),
            tuning.failsafe,
            tuning.actions,
        )))
    }

    /// Why `profile` cannot be read on the link's engine, if it cannot (its landmark models
    /// are not among those the engine runs).
    fn check_landmarks(&self, profile: &Profile) -> Result<(), EyeProblem> {
        match &self.link {
            Some(l) if !l.landmarks.contains(&profile.landmarks) => {
                Err(EyeProblem::Landmarks(Arc::new(GazeError::LandmarkModel {
                    wanted: profile.landmarks,
                    engine: l.engine.clone(),
                })))
            }
            _ => Ok(()),
        }
    }

    /// The link's prompter when the eyes are the virtual pilot's (who does what they are
    /// asked); `None` for a camera or files, or before the link runs.
    pub fn virtual_prompter(&self) -> Option<Prompter> {
        self.source.virtual_seed?;
        self.link.as_ref().map(EyeLink::prompter)
    }

    /// Tells the person in front of the camera what the calibration asks now (the virtual
    /// pilot does it; a camera ignores it). Sent when it changes.
    pub fn prompt(&mut self, action: GazeAction) {
        if self.prompted != Some(action)
            && let Some(l) = &self.link
        {
            l.prompt(action);
            self.prompted = Some(action);
        }
    }

    /// Starts a calibration of every action, or only `redo` (into the pilot's profile), timed
    /// by `tuning`'s calibration part: the link reads features without a profile meanwhile.
    /// Why when it cannot: a redo with no profile to go into, a link that cannot start.
    pub fn calibration(
        &mut self,
        redo: Option<GazeAction>,
        tuning: Tuning,
    ) -> Result<Calibration, EyeProblem> {
        if redo.is_some() && self.profile.is_none() {
            return Err(EyeProblem::NothingToRedo);
        }
        self.ensure_link(tuning)?;
        let redoing = redo.and(self.profile.as_ref());
        if let Some(p) = redoing {
            self.check_landmarks(p)?;
        }
        if let Some(l) = &self.link {
            l.set_profile(None);
            l.use_landmarks(redoing.map(|p| p.landmarks));
        }
        self.prompted = None; // a pilot may have prompted the source since
        Ok(Calibration::of(redo, tuning.calibration).against(&tuning.classifier, redoing))
    }

    /// Makes a finished calibration the pilot's profile (a redone action goes into the
    /// existing profile), gives it to the link and saves it in `path`. A calibration of some
    /// actions only, with no profile to go into, is refused
    /// ([`EyeProblem::NothingToRedo`]: nothing changes), and so is one that cannot fly
    /// ([`EyeProblem::Unusable`], [`Profile::check`]); on a failed save
    /// ([`EyeProblem::Save`]) the profile is in use all the same.
    pub fn save_profile(&mut self, fresh: Profile, path: &Path) -> Result<(), EyeProblem> {
        let profile = match self.profile.clone() {
            Some(mut p) => {
                p.merge(fresh);
                p
            }
            None if fresh.actions.len() < GazeAction::ALL.len() => {
                return Err(EyeProblem::NothingToRedo);
            }
            None => fresh,
        };
        profile.check().map_err(EyeProblem::Unusable)?;
        let saved = profile
            .save(path)
            .map_err(|e| EyeProblem::Save(Arc::new(e)));
        if let Some(l) = &self.link {
            l.set_profile(Some(profile.clone()));
        }
        self.profile = Some(profile);
        saved
    }

    /// Lets the link read with a calibration's fresh result before it is saved (merged into
    /// the profile for a redo), so that the eyes can work the report's buttons.
    /// Returns false when the result cannot classify (then the link reads without it).
    pub fn preview_profile(&self, fresh: &Profile) -> bool {
        let candidate = match self.profile.clone() {
            Some(mut p) => {
                p.merge(fresh.clone());
                p
            }
            None => fresh.clone(),
        };
        let usable = candidate.check().is_ok();
        if let Some(l) = &self.link
            && usable
        {
            l.set_profile(Some(candidate));
        }
        usable
    }

    /// The calibration closed: the link reads with the pilot's profile again (none if there
    /// is none).
    pub fn end_calibration(&self) {
        if let Some(l) = &self.link {
            l.set_profile(self.profile.clone());
        }
    }

    /// Takes the link's messages since the last frame: they go to the eye pilot's feed (which
    /// stamps them with sim time on its next step) and become the latest status; returns the
    /// new problems and the features for a calibration.
    pub fn drain(&mut self) -> Drained {
        let mut out = Drained::default();
        let Some(link) = &self.link else {
            return out;
        };
        for m in link.drain() {
            if let Some(e) = &m.error {
                if self.last.as_ref().and_then(|l| l.error.as_ref()) != Some(e) {
                    out.problems.push(e.to_string());
                }
            } else {
                out.features.push(m.features);
            }
            self.feed.push(&m);
            if let Some(t) = &m.thumbnail {
                self.brightness = Some(t.mean_brightness());
                self.picture = Some((t.clone(), true));
            }
            self.last = Some(m);
        }
        out
    }

    /// This frame's safety pilot for the eye pilot: the gamepad's sticks (if one is connected)
    /// and whether its arm button was pressed.
    pub fn set_safety_pilot(&self, pad: Option<Sticks>, arm_pressed: bool) {
        self.feed.set_safety_pilot(pad, arm_pressed);
    }

    /// The camera picture, when it changed since the last call.
    pub fn take_new_picture(&mut self) -> Option<Picture<'_>> {
        let (t, fresh) = self.picture.as_mut()?;
        if !std::mem::take(fresh) {
            return None;
        }
        Some(Picture {
            size: [t.width as usize, t.height as usize],
            rgba: &t.rgba,
        })
    }

    /// Capture → command latency measured so far, and its pipeline share (capture → result).
    pub fn latency(&self) -> (crate::gaze::Latency, crate::gaze::Latency) {
        (self.feed.latency(), self.feed.pipeline_latency())
    }

    /// Steps of the attempt flown with the eyes take the messages sent by their own instant
    /// (the session's [`crate::gaze::StepClock`]).
    pub fn set_step_clock(&self, clock: crate::gaze::StepClock) {
        self.feed.set_step_clock(clock);
    }

    /// Capture → the frame whose sim batch applied the message, ms.
    pub fn frame_latency(&self) -> crate::gaze::Latency {
        self.feed.frame_latency()
    }

    /// The latency figures of the attempt flown with the eyes, for its recording (`None`
    /// before any was measured).
    pub fn latency_json(&self) -> Option<serde_json::Value> {
        let l = self.feed.latency();
        (!l.is_empty()).then(|| {
            let mut j = l.to_json();
            j["pipeline"] = self.feed.pipeline_latency().to_json();
            j["to_frame"] = self.feed.frame_latency().to_json();
            j
        })
    }

    /// The latest message's filtered action (`None`: no face, no profile, or none yet): what
    /// the focus ring reads each frame, without the rest of [`EyeInput::status`].
    pub fn action(&self) -> Option<GazeAction> {
        self.last.as_ref().and_then(|m| m.action)
    }

    /// What the screens show.
    pub fn status(&self) -> EyeStatus<'_> {
        let l = self.feed.latency();
        EyeStatus {
            error: self.error.as_ref(),
            first_camera: self.cameras.first(),
            running: self.link.is_some(),
            calibrated: self.profile.is_some(),
            link: self
                .link
                .as_ref()
                .map(|l| (l.source.as_str(), l.engine.as_str())),
            heard: self.last.is_some(),
            features: self.last.as_ref().and_then(|m| m.features),
            action: self.action(),
            confidence: self
                .last
                .as_ref()
                .and_then(|m| m.raw)
                .map(|r| r.confidence)
                .unwrap_or(0.0),
            mean_brightness: self.brightness,
            state: self.feed.state(),
            latency_ms: l.percentile(0.5).zip(l.percentile(0.95)),
        }
    }
}

/// The profile in `path`: none when there is no file to read (not a problem), none and why when
/// one is there but does not load.
fn read_profile(path: &Path) -> (Option<Profile>, Option<GazeError>) {
    match Profile::load(path) {
        Ok(p) => (Some(p), None),
        Err(GazeError::Io { .. }) => (None, None),
        Err(e) => (None, Some(e)),
    }
}
