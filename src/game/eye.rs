//! Eye control in the game: the gaze thread (camera or file → landmarks → features → filtered
//! action, each stamped with its frame's capture instant), and the failsafes that turn its
//! output into commands a drone can safely fly: a lost face holds at once and lands after a
//! while, a camera error holds and reconnects, a stale link holds, and a gamepad can take over
//! at any moment.

use crate::control::{ActionMagnitudes, ActionMapper, Command, FlightPhase, GazeAction, Sticks};
use crate::gaze::source::{
    CameraRequest, CameraSource, FileSource, FrameSource, StreamSample, load_stream,
};
use crate::gaze::{
    ActionFilter, Classifier, EngineChoice, FaceTracker, Features, FilterConfig, GazeError,
    ModelSet, Profile, RgbFrame, open_engine, overlay,
};
use std::path::PathBuf;
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Where the gaze thread reads from.
#[derive(Debug, Clone)]
pub enum GazeSourceSpec {
    /// A webcam.
    Camera(CameraRequest),
    /// An image or a folder of images, played at a frame rate.
    Images(PathBuf, f64),
    /// A recorded sample stream (features only), played in real time.
    Stream(PathBuf),
}

impl GazeSourceSpec {
    /// `.json` → a sample stream, anything else → images at 30 frames/s.
    pub fn from_path(path: PathBuf) -> Self {
        if path.extension().is_some_and(|x| x == "json") {
            Self::Stream(path)
        } else {
            Self::Images(path, 30.0)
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
    /// RGBA bytes.
    pub rgba: Vec<u8>,
}

/// What the gaze thread reports per frame.
#[derive(Debug, Clone)]
pub struct EyeMessage {
    /// When the frame was captured (read, for files).
    pub captured: Instant,
    /// The frame's features, `None` when there is no face.
    pub features: Option<Features>,
    /// The filtered action (with a profile), `None` when there is no face or no profile.
    pub action: Option<GazeAction>,
    /// The frame's own reading and its confidence.
    pub raw: Option<(GazeAction, f32)>,
    /// The camera view, every few frames.
    pub thumbnail: Option<Thumbnail>,
    /// A source or pipeline problem (the link keeps trying).
    pub error: Option<String>,
    /// Landmarks + iris + classify time of this frame, ms.
    pub process_ms: f64,
}

enum Control {
    Profile(Option<Box<Profile>>),
}

/// The game's end of the gaze thread.
pub struct EyeLink {
    rx: Option<mpsc::Receiver<EyeMessage>>,
    thread: Option<std::thread::JoinHandle<()>>,
    control: mpsc::Sender<Control>,
    /// The engine in use (or why none).
    pub engine: String,
    /// The source, described.
    pub source: String,
}

/// Frames between thumbnails.
const THUMB_EVERY: u64 = 3;
/// Thumbnail width, px.
const THUMB_WIDTH: u32 = 240;

fn thumbnail(frame: &RgbFrame) -> Thumbnail {
    let scale = (frame.width as f32 / THUMB_WIDTH as f32).max(1.0);
    let (w, h) = (
        (frame.width as f32 / scale) as u32,
        (frame.height as f32 / scale) as u32,
    );
    let mut rgba = Vec::with_capacity((w * h * 4) as usize);
    for y in 0..h {
        for x in 0..w {
            let (sx, sy) = ((x as f32 * scale) as u32, (y as f32 * scale) as u32);
            let i =
                ((sy.min(frame.height - 1) * frame.width + sx.min(frame.width - 1)) * 3) as usize;
            rgba.extend_from_slice(&[frame.data[i], frame.data[i + 1], frame.data[i + 2], 255]);
        }
    }
    Thumbnail {
        width: w,
        height: h,
        rgba,
    }
}

impl EyeLink {
    /// Starts the gaze thread on `spec` with `profile` (none: features only, for calibration).
    pub fn start(
        spec: GazeSourceSpec,
        profile: Option<Profile>,
        engine: EngineChoice,
    ) -> Result<Self, GazeError> {
        let (tx, rx) = mpsc::sync_channel(8);
        let (control, control_rx) = mpsc::channel();
        let (ready_tx, ready_rx) = mpsc::channel();
        let label = match &spec {
            GazeSourceSpec::Camera(r) => format!("camera {}", r.index),
            GazeSourceSpec::Images(p, _) | GazeSourceSpec::Stream(p) => p.display().to_string(),
        };
        let thread = std::thread::Builder::new()
            .name("gaze".into())
            .spawn(move || {
                let mut classifier = profile.map(Classifier::new);
                let mut filter = ActionFilter::new(FilterConfig::default());
                let stream = matches!(spec, GazeSourceSpec::Stream(_));
                let mut tracker = if stream {
                    let _ = ready_tx.send(Ok("recorded features (no inference)".to_string()));
                    None
                } else {
                    match open_engine(engine, &ModelSet::builtin()) {
                        Ok((e, note)) => {
                            let d = e.describe();
                            let _ = ready_tx.send(Ok(match note {
                                Some(n) => format!("{d} — {n}"),
                                None => d,
                            }));
                            Some(FaceTracker::new(e))
                        }
                        Err(e) => {
                            let _ = ready_tx.send(Err(e));
                            return;
                        }
                    }
                };
                let send = |m: EyeMessage| match tx.try_send(m) {
                    Ok(()) | Err(mpsc::TrySendError::Full(_)) => true,
                    Err(mpsc::TrySendError::Disconnected(_)) => false,
                };
                let apply = |classifier: &mut Option<Classifier>, filter: &mut ActionFilter| {
                    while let Ok(c) = control_rx.try_recv() {
                        match c {
                            Control::Profile(p) => {
                                *classifier = p.map(|p| Classifier::new(*p));
                                *filter = ActionFilter::new(FilterConfig::default());
                            }
                        }
                    }
                };
                let start = Instant::now();
                if let GazeSourceSpec::Stream(path) = &spec {
                    let samples: Vec<StreamSample> = match load_stream(path) {
                        Ok(s) => s,
                        Err(e) => {
                            send(error_message(e.to_string()));
                            return;
                        }
                    };
                    for s in samples {
                        let due = start + Duration::from_secs_f64(s.t_s.max(0.0));
                        if let Some(wait) = due.checked_duration_since(Instant::now()) {
                            std::thread::sleep(wait);
                        }
                        apply(&mut classifier, &mut filter);
                        let captured = Instant::now();
                        let t = captured.duration_since(start).as_secs_f64();
                        let out = classifier
                            .as_ref()
                            .map(|c| filter.update(t, s.features.as_ref(), c));
                        let msg = EyeMessage {
                            captured,
                            features: s.features,
                            action: out.and_then(|o| o.action),
                            raw: out.and_then(|o| o.raw).map(|r| (r.action, r.confidence)),
                            thumbnail: None,
                            error: None,
                            process_ms: captured.elapsed().as_secs_f64() * 1e3,
                        };
                        if !send(msg) {
                            return;
                        }
                    }
                    return;
                }
                let tracker = tracker.as_mut().expect("not a stream");
                let mut source: Option<Box<dyn FrameSource>> = None;
                let mut n = 0u64;
                loop {
                    apply(&mut classifier, &mut filter);
                    if source.is_none() {
                        let opened: Result<Box<dyn FrameSource>, GazeError> = match &spec {
                            GazeSourceSpec::Camera(r) => {
                                CameraSource::open(*r).map(|c| Box::new(c) as _)
                            }
                            GazeSourceSpec::Images(p, fps) => {
                                FileSource::open(p, *fps, 1).map(|c| Box::new(c) as _)
                            }
                            GazeSourceSpec::Stream(_) => unreachable!(),
                        };
                        match opened {
                            Ok(s) => source = Some(s),
                            Err(e) => {
                                // Hold and try again: the message keeps the pilot informed.
                                if !send(error_message(format!("{e} — retrying"))) {
                                    return;
                                }
                                std::thread::sleep(Duration::from_secs(2));
                                continue;
                            }
                        }
                    }
                    let Some(item) = source.as_mut().and_then(|s| s.next_frame()) else {
                        source = None; // the files ended: play them again
                        continue;
                    };
                    let frame = match item {
                        Ok(f) => f,
                        Err(e) => {
                            source = None;
                            if !send(error_message(format!("{e} — reconnecting"))) {
                                return;
                            }
                            continue;
                        }
                    };
                    let captured = Instant::now();
                    let t = captured.duration_since(start).as_secs_f64();
                    let (face, _) = match tracker.process(&frame.frame) {
                        Ok(r) => r,
                        Err(e) => {
                            send(error_message(e.to_string()));
                            continue;
                        }
                    };
                    let features = face.as_ref().map(Features::of);
                    let out = classifier
                        .as_ref()
                        .map(|c| filter.update(t, features.as_ref(), c));
                    let process_ms = captured.elapsed().as_secs_f64() * 1e3;
                    n += 1;
                    let thumb = n.is_multiple_of(THUMB_EVERY).then(|| {
                        let mut f = frame.frame.clone();
                        overlay::draw(&mut f, face.as_ref(), features.as_ref());
                        thumbnail(&f)
                    });
                    let msg = EyeMessage {
                        captured,
                        features,
                        action: out.and_then(|o| o.action),
                        raw: out.and_then(|o| o.raw).map(|r| (r.action, r.confidence)),
                        thumbnail: thumb,
                        error: None,
                        process_ms,
                    };
                    if !send(msg) {
                        return;
                    }
                    // Files play at their frame rate, not as fast as inference goes.
                    if let GazeSourceSpec::Images(_, fps) = &spec {
                        let due = captured + Duration::from_secs_f64(1.0 / fps.max(1.0));
                        if let Some(wait) = due.checked_duration_since(Instant::now()) {
                            std::thread::sleep(wait);
                        }
                    }
                }
            })
            .map_err(|e| GazeError::Engine(e.to_string()))?;
        let engine = ready_rx
            .recv_timeout(Duration::from_secs(120))
            .map_err(|_| GazeError::Engine("the gaze thread did not start".into()))??;
        Ok(Self {
            rx: Some(rx),
            thread: Some(thread),
            control,
            engine,
            source: label,
        })
    }

    /// Every message since the last call, oldest first.
    pub fn drain(&self) -> Vec<EyeMessage> {
        self.rx
            .as_ref()
            .map(|rx| rx.try_iter().collect())
            .unwrap_or_default()
    }

    /// Switches the profile the thread reads actions with.
    pub fn set_profile(&self, profile: Option<Profile>) {
        let _ = self.control.send(Control::Profile(profile.map(Box::new)));
    }
}

impl Drop for EyeLink {
    /// Closes the channel and waits for the thread to notice (it stops at its next frame), so
    /// no inference is running when the program exits.
    fn drop(&mut self) {
        self.rx.take();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn error_message(e: String) -> EyeMessage {
    EyeMessage {
        captured: Instant::now(),
        features: None,
        action: None,
        raw: None,
        thumbnail: None,
        error: Some(e),
        process_ms: 0.0,
    }
}

/// Failsafe settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FailsafeConfig {
    /// No face (or no fresh message) for this long → land, s.
    pub land_after_s: f64,
    /// A message older than this counts as none (the link stalled), s.
    pub stale_after_s: f64,
    /// A gamepad stick beyond this deflection takes over.
    pub takeover_deflection: f32,
    /// The gamepad keeps control this long after its sticks centre, s.
    pub takeover_hold_s: f64,
}

impl Default for FailsafeConfig {
    fn default() -> Self {
        Self {
            land_after_s: 3.0,
            stale_after_s: 0.5,
            takeover_deflection: 0.2,
            takeover_hold_s: 2.0,
        }
    }
}

/// Why the eye is not flying the drone right now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EyeState {
    /// The eye action flies.
    Flying,
    /// No face: holding position.
    NoFace,
    /// No face for long: landing.
    Landing,
    /// The gamepad has control.
    SafetyPilot,
}

/// From eye messages (and a safety pilot's sticks) to commands, with the failsafes. Pure:
/// driven by game time.
#[derive(Debug, Clone)]
pub struct EyeControl {
    cfg: FailsafeConfig,
    mapper: ActionMapper,
    action: Option<GazeAction>,
    last_message_s: Option<f64>,
    no_face_since: Option<f64>,
    landed_for_no_face: bool,
    takeover_until: Option<f64>,
    state: EyeState,
}

impl EyeControl {
    /// Control with the given failsafes and action magnitudes.
    pub fn new(cfg: FailsafeConfig, magnitudes: ActionMagnitudes) -> Self {
        Self {
            cfg,
            mapper: ActionMapper::new(magnitudes),
            action: None,
            last_message_s: None,
            no_face_since: None,
            landed_for_no_face: false,
            takeover_until: None,
            state: EyeState::NoFace,
        }
    }

    /// A message arrived at game time `t_s` carrying `action` (`None` = no face).
    pub fn message(&mut self, t_s: f64, action: Option<GazeAction>) {
        self.last_message_s = Some(t_s);
        self.action = action;
        if action.is_some() {
            self.no_face_since = None;
            self.landed_for_no_face = false;
        } else {
            self.no_face_since.get_or_insert(t_s);
        }
    }

    /// The command for game time `t_s`, given the drone's phase and a gamepad's sticks (if one
    /// is connected) and whether its arm button was pressed.
    pub fn command(
        &mut self,
        t_s: f64,
        phase: FlightPhase,
        pad: Option<Sticks>,
        pad_arm: bool,
    ) -> Command {
        // A safety pilot on the gamepad overrides everything while deflecting, and a while after.
        if let Some(s) = pad {
            let d = self.cfg.takeover_deflection;
            if s.roll.abs() > d
                || s.pitch.abs() > d
                || s.yaw.abs() > d
                || s.throttle.abs() > d
                || pad_arm
            {
                self.takeover_until = Some(t_s + self.cfg.takeover_hold_s);
            }
            if self.takeover_until.is_some_and(|u| t_s < u) {
                self.state = EyeState::SafetyPilot;
                self.mapper.command(None);
                return Command {
                    sticks: s,
                    toggle_arm: pad_arm,
                    action: None,
                };
            }
        }
        let stale = self
            .last_message_s
            .is_none_or(|m| t_s - m > self.cfg.stale_after_s);
        if stale {
            self.no_face_since.get_or_insert(t_s);
        }
        let face = !stale && self.action.is_some();
        if face {
            self.state = EyeState::Flying;
            return self.mapper.command(self.action);
        }
        self.mapper.command(None);
        let lost_for = self.no_face_since.map(|s| t_s - s).unwrap_or(0.0);
        let airborne = matches!(phase, FlightPhase::TakingOff | FlightPhase::Flying);
        if lost_for >= self.cfg.land_after_s && airborne && !self.landed_for_no_face {
            self.landed_for_no_face = true;
            self.state = EyeState::Landing;
            return Command::toggle();
        }
        self.state = if self.landed_for_no_face {
            EyeState::Landing
        } else {
            EyeState::NoFace
        };
        Command::HOLD
    }

    /// Why the eye is or is not flying.
    pub fn state(&self) -> EyeState {
        self.state
    }

    /// The current eye action.
    pub fn action(&self) -> Option<GazeAction> {
        self.action
    }
}

/// Capture → command latencies, ms, with percentiles.
#[derive(Debug, Clone, Default)]
pub struct Latency {
    samples: Vec<f64>,
}

impl Latency {
    /// Records one latency, ms.
    pub fn push(&mut self, ms: f64) {
        self.samples.push(ms);
    }

    /// The `p`-th percentile (0..1) of the samples, ms.
    pub fn percentile(&self, p: f64) -> Option<f64> {
        let mut v = self.samples.clone();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        Some(v[((v.len() - 1) as f64 * p).round() as usize])
    }

    /// Samples so far.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// True with no samples.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// `{ "n", "p50", "p95", "max" }` for the recording.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "n": self.samples.len(),
            "p50": self.percentile(0.5),
            "p95": self.percentile(0.95),
            "max": self.percentile(1.0),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctl() -> EyeControl {
        EyeControl::new(FailsafeConfig::default(), ActionMagnitudes::default())
    }

    #[test]
    fn a_lost_face_holds_at_once_and_lands_later_once() {
        let mut c = ctl();
        c.message(0.0, Some(GazeAction::Wide));
        let fly = c.command(0.01, FlightPhase::Flying, None, false);
        assert!(fly.sticks.pitch > 0.0);
        c.message(0.1, None);
        assert_eq!(
            c.command(0.11, FlightPhase::Flying, None, false),
            Command::HOLD
        );
        assert_eq!(c.state(), EyeState::NoFace);
        let mut toggles = 0;
        let mut t = 0.1;
        while t < 6.0 {
            c.message(t, None);
            toggles += c.command(t, FlightPhase::Flying, None, false).toggle_arm as u32;
            t += 0.05;
        }
        assert_eq!(toggles, 1, "lands once");
        assert_eq!(c.state(), EyeState::Landing);
        // The face comes back: the eye flies again.
        c.message(6.1, Some(GazeAction::Center));
        assert!(!c.command(6.1, FlightPhase::Landing, None, false).toggle_arm);
        assert_eq!(c.state(), EyeState::Flying);
    }

    #[test]
    fn a_stalled_link_holds_and_the_gamepad_takes_over() {
        let mut c = ctl();
        c.message(0.0, Some(GazeAction::FarLeft));
        assert!(c.command(0.1, FlightPhase::Flying, None, false).sticks.yaw < 0.0);
        assert_eq!(
            c.command(1.0, FlightPhase::Flying, None, false),
            Command::HOLD,
            "no message for 1 s"
        );
        c.message(1.0, Some(GazeAction::FarLeft));
        let pad = Sticks {
            pitch: -0.8,
            ..Sticks::CENTER
        };
        let cmd = c.command(1.01, FlightPhase::Flying, Some(pad), false);
        assert_eq!(cmd.sticks, pad);
        assert_eq!(c.state(), EyeState::SafetyPilot);
        c.message(1.5, Some(GazeAction::FarLeft));
        assert_eq!(
            c.command(1.5, FlightPhase::Flying, Some(Sticks::CENTER), false)
                .sticks,
            Sticks::CENTER,
            "still the pad's"
        );
        c.message(3.2, Some(GazeAction::FarLeft));
        assert!(
            c.command(3.2, FlightPhase::Flying, Some(Sticks::CENTER), false)
                .sticks
                .yaw
                < 0.0,
            "back to the eye"
        );
    }

    #[test]
    fn raise_toggles_once_per_onset() {
        let mut c = ctl();
        let mut toggles = 0;
        for k in 0..20 {
            c.message(k as f64 * 0.05, Some(GazeAction::Raise));
            toggles += c
                .command(k as f64 * 0.05, FlightPhase::Disarmed, None, false)
                .toggle_arm as u32;
        }
        assert_eq!(toggles, 1);
    }
}
