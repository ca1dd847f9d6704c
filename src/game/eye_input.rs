//! Eye input in the game, the one file that talks to the gaze side: starting the gaze link,
//! draining its messages into the HUD's status and the calibration, the pilot's profile
//! (loading, saving a calibration), and the eyes as a [`Pilot`] for an attempt.
//!
//! The eye pilot ([`EyePilot`]) reads an [`EyeFeed`] the window fills once per frame (the
//! link's messages, the gamepad as safety pilot) and asks the failsafes for every sim step's
//! command, on sim time. Every number comes from the settings' [`Tuning`].

use crate::control::{GazeAction, Sticks};
pub use crate::gaze::EyeState;
use crate::gaze::source::{CameraRequest, list_cameras};
use crate::gaze::{
    Calibration, EngineChoice, EyeFeed, EyeLink, EyeMessage, EyePilot, Features, GazeError,
    GazeSourceSpec, Profile, Thumbnail,
};
use crate::pilot::Pilot;
use crate::tuning::Tuning;
use std::path::{Path, PathBuf};

/// Where eye input comes from (the command line's choices).
#[derive(Debug, Clone)]
pub struct EyeSource {
    /// Images, a folder or a recorded sample stream instead of the camera.
    pub files: Option<PathBuf>,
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
    error: Option<String>,
    profile: Option<Profile>,
    feed: EyeFeed,
    last: Option<EyeMessage>,
    picture: Option<(Thumbnail, bool)>,
    brightness: Option<f32>,
    cameras: Vec<(u32, String)>,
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
    pub error: Option<&'a str>,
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
        let profile = match Profile::load(profile_path) {
            Ok(p) => Some(p),
            Err(GazeError::Io { .. }) => None,
            Err(e) => {
                eprintln!("gazerace: {e}");
                None
            }
        };
        let cameras = if source.files.is_some() {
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
        }
    }

    /// Starts the gaze thread (with `tuning`'s classifier and filter) if it is not running;
    /// the reason in words when it cannot.
    pub fn ensure_link(&mut self, tuning: Tuning) -> Result<(), String> {
        if self.link.is_some() {
            return Ok(());
        }
        let spec = match &self.source.files {
            Some(p) => GazeSourceSpec::from_path(p.clone()),
            None => GazeSourceSpec::Camera(CameraRequest {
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
                let msg = format!("eye input unavailable: {e}");
                self.error = Some(msg.clone());
                Err(msg)
            }
        }
    }

    /// The eyes as the pilot of a new attempt, with `tuning`'s failsafes and action
    /// magnitudes and fresh latency figures; the reason in words when they cannot fly (no
    /// profile, no link).
    pub fn pilot(&mut self, tuning: Tuning) -> Result<Box<dyn Pilot>, String> {
        let Some(profile) = self.profile.clone() else {
            return Err("calibrate first: eye control needs your profile".into());
        };
        self.ensure_link(tuning)?;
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

    /// Starts a calibration of every action, or only `redo`, timed by `tuning`'s calibration
    /// part: the link reads features without a profile meanwhile. The reason in words when the
    /// link cannot start.
    pub fn calibration(
        &mut self,
        redo: Option<GazeAction>,
        tuning: Tuning,
    ) -> Result<Calibration, String> {
        self.ensure_link(tuning)?;
        if let Some(l) = &self.link {
            l.set_profile(None);
        }
        Ok(Calibration::of(redo, tuning.calibration))
    }

    /// Makes a finished calibration the pilot's profile (a redone action goes into the
    /// existing profile), gives it to the link and saves it in `path`; the save's error in
    /// words, the profile is in use either way.
    pub fn save_profile(&mut self, fresh: Profile, path: &Path) -> Result<(), String> {
        let profile = match self.profile.clone() {
            Some(mut p) => {
                p.merge(fresh);
                p
            }
            None => fresh,
        };
        let saved = profile.save(path).map_err(|e| e.to_string());
        if let Some(l) = &self.link {
            l.set_profile(Some(profile.clone()));
        }
        self.profile = Some(profile);
        saved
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

    /// The latency figures of the attempt flown with the eyes, for its recording (`None`
    /// before any was measured).
    pub fn latency_json(&self) -> Option<serde_json::Value> {
        let l = self.feed.latency();
        (!l.is_empty()).then(|| l.to_json())
    }

    /// What the screens show.
    pub fn status(&self) -> EyeStatus<'_> {
        let l = self.feed.latency();
        EyeStatus {
            error: self.error.as_deref(),
            first_camera: self.cameras.first(),
            running: self.link.is_some(),
            calibrated: self.profile.is_some(),
            link: self
                .link
                .as_ref()
                .map(|l| (l.source.as_str(), l.engine.as_str())),
            heard: self.last.is_some(),
            features: self.last.as_ref().and_then(|m| m.features),
            action: self.last.as_ref().and_then(|m| m.action),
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
