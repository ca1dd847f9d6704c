//! The window shell: winit events, the wgpu surface, egui, input devices and the screens.
//! A frame is a short story: read input → advance the attempt → draw the scene → draw the UI
//! → present (→ screenshot).

use super::records::{self, AttemptEnd, BestLap};
use super::session::{Driver, Session, Stage};
use super::ui::{self, MenuState, UiOut};
use super::watch::TrackWatcher;
use crate::airframe::Airframe;
use crate::control::{Command, FlightMode, GazeAction, Sticks};
use crate::files::DataDir;
use crate::gaze::source::{CameraRequest, list_cameras};
use crate::gaze::{
    Calibration, CalibrationStep, EyeFeed, EyeLink, EyeMessage, EyePilot, Features, GazeError,
    GazeSourceSpec, Profile, Thumbnail,
};
use crate::input::{GamepadEvent, Gamepads, KeyboardSticks, UiAction};
use crate::pilot::PilotKind;
use crate::pilot::{GazeBot, GazeBotParams, ReplayPilot, StickBot, StickBotParams};
use crate::race::{RaceEvent, Replay};
use crate::render::{
    Camera, CameraKind, Frame, GpuContext, Image, OffscreenTarget, RenderError, RenderTargets,
    Renderer, save_png,
};
use crate::run::RunConfig;
use crate::scene::DronePose;
use crate::settings::Settings;
use crate::sim::SimConfig;
use crate::study::questionnaire::{TlxAnswers, UeqAnswers};
use crate::study::{Answers, Interface, Study, StudyConfig};
use crate::track::Track;
use glam::{UVec2, Vec3};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant, SystemTime};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Fullscreen, Window, WindowId};

/// How `gazerace play` starts.
#[derive(Debug, Clone)]
pub struct PlayOptions {
    /// A track to offer (and start on) besides those in `tracks_dir`.
    pub track: Option<PathBuf>,
    /// The folder whose `.ron` files the menu lists.
    pub tracks_dir: PathBuf,
    /// Start racing at once with this input (no menu).
    pub input: Option<PilotKind>,
    /// Exit after this many completed laps (scripted runs); the race is that many laps.
    pub exit_after_laps: Option<u32>,
    /// Exit after this much wall time (scripted runs of the menu or a human race).
    pub exit_after_s: Option<f64>,
    /// Write a screenshot (scene and UI) here when a scripted run ends.
    pub screenshot: Option<PathBuf>,
    /// Keep settings and recordings here instead of the per-user folders.
    pub data_dir: Option<PathBuf>,
    /// Start fullscreen.
    pub fullscreen: bool,
    /// Game time per wall time (1 = real time).
    pub time_scale: f64,
    /// Override the settings' camera.
    pub camera: Option<CameraKind>,
    /// Override the settings' flight mode.
    pub mode: Option<FlightMode>,
    /// Override the settings' pilot name.
    pub pilot_name: Option<String>,
    /// Override the settings' frame cap (0 = none) and turn vsync off.
    pub max_fps: Option<u32>,
    /// Seed of the first attempt (then +1 per attempt).
    pub seed: u64,
    /// Eye input from files instead of the camera: images, a folder, or a recorded sample
    /// stream (`.json`).
    pub gaze_input: Option<PathBuf>,
    /// Camera index for eye input.
    pub camera_index: u32,
    /// The calibration profile for eye input (default: the pilot's, in the data folder).
    pub profile: Option<PathBuf>,
    /// Inference engine for eye input.
    pub engine: crate::gaze::EngineChoice,
    /// Open the eye calibration screen at start.
    pub calibrate: bool,
    /// Run a study: its folder and the participant's id.
    pub study: Option<(PathBuf, String)>,
}

impl Default for PlayOptions {
    fn default() -> Self {
        Self {
            track: None,
            tracks_dir: PathBuf::from("tracks"),
            input: None,
            exit_after_laps: None,
            exit_after_s: None,
            screenshot: None,
            data_dir: None,
            fullscreen: false,
            time_scale: 1.0,
            camera: None,
            mode: None,
            pilot_name: None,
            max_fps: None,
            seed: 1,
            gaze_input: None,
            camera_index: 0,
            profile: None,
            engine: crate::gaze::EngineChoice::Auto,
            calibrate: false,
            study: None,
        }
    }
}

/// Errors that stop the game.
#[derive(Debug, thiserror::Error)]
pub enum GameError {
    /// No window could be opened.
    #[error("cannot open a window: {0}")]
    Window(String),
    /// The GPU could not be set up.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// A scripted run did not do what was asked.
    #[error("{0}")]
    Script(String),
}

/// Opens the window and runs the game until it is closed (or a scripted run ends).
pub fn play(opts: PlayOptions) -> Result<(), GameError> {
    let event_loop = EventLoop::new().map_err(|e| GameError::Window(e.to_string()))?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut app = App::new(opts);
    event_loop
        .run_app(&mut app)
        .map_err(|e| GameError::Window(e.to_string()))?;
    app.exit.unwrap_or(Ok(()))
}

/// A track the menu offers: its file and, once loaded, the track or why it failed.
pub(super) struct TrackEntry {
    pub path: PathBuf,
    pub loaded: Result<Track, String>,
}

/// An attempt on screen.
pub(super) struct RaceView {
    pub session: Session,
    pub track_path: PathBuf,
    pub input: PilotKind,
    /// The attempt folder this is a replay of, if it is one.
    pub replay_of: Option<PathBuf>,
    pub ghost: Vec<Vec3>,
    pub camera: CameraKind,
    pub paused: bool,
    pub started: SystemTime,
    /// Where the attempt was recorded, once it was.
    pub saved: Option<PathBuf>,
    pub best: Vec<BestLap>,
    /// In a study: what this attempt is (a counted flight or practice) with which interface.
    pub study: Option<(StudyAttempt, Interface)>,
}

/// What a study attempt counts as.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum StudyAttempt {
    /// Familiarisation: its duration counts towards the practice time.
    Practice,
    /// One of the recorded flights.
    Flight,
}

/// A study being run in the game for one participant.
pub(super) struct StudyRun {
    /// The study folder.
    pub study: Study,
    /// The participant flying.
    pub participant: String,
    /// The questionnaire being filled in.
    pub tlx: [u8; 6],
    /// UEQ answers being filled in.
    pub ueq: [u8; 26],
    /// Where the report went, once written.
    pub report: Option<PathBuf>,
}

impl StudyRun {
    /// The participant's record.
    pub fn record(&self) -> Option<&crate::study::Participant> {
        self.study
            .participants
            .iter()
            .find(|p| p.id == self.participant)
    }
}

struct Gfx {
    window: Arc<Window>,
    gpu: GpuContext,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    renderer: Renderer,
    targets: RenderTargets,
    egui_ctx: egui::Context,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
}

pub(super) struct App {
    opts: PlayOptions,
    pub data: DataDir,
    pub settings: Settings,
    pub airframe: Airframe,
    pub tracks: Vec<TrackEntry>,
    pub selected: usize,
    pub menu: MenuState,
    pub race: Option<Box<RaceView>>,
    gfx: Option<Gfx>,
    keyboard: KeyboardSticks,
    pub gamepads: Gamepads,
    watcher: Option<TrackWatcher>,
    last_frame: Instant,
    pub fps: f64,
    /// Short messages, newest last, with when they appeared.
    pub toasts: Vec<(String, Instant)>,
    /// A persistent problem to show (broken track edit, settings file).
    pub banner: Option<String>,
    exit: Option<Result<(), GameError>>,
    seed: u64,
    screenshot_done: bool,
    opened: Instant,
    /// The track file changed during an attempt: reload when it ends.
    reload_pending: bool,
    /// Eye input: the gaze link, its state and the calibration screen.
    pub eye: EyeSide,
    /// A study run for one participant, when `--study` was given.
    pub study: Option<StudyRun>,
}

/// Everything about eye input the app keeps.
pub(super) struct EyeSide {
    /// The gaze thread, once started.
    pub link: Option<EyeLink>,
    /// Why it could not start, if so.
    pub error: Option<String>,
    /// The pilot's profile, when calibrated.
    pub profile: Option<Profile>,
    /// What the eye pilot of this attempt reads (messages, the safety pilot) and reports
    /// (its state, the latencies).
    pub feed: EyeFeed,
    /// The newest message (for the HUD and the calibration screen).
    pub last: Option<EyeMessage>,
    /// The newest camera picture, and whether it changed since it was uploaded.
    pub thumbnail: Option<(Thumbnail, bool)>,
    /// The calibration screen, when open.
    pub calibration: Option<CalibrationView>,
    /// The gamepad's arm button was pressed this frame (safety pilot).
    pub pad_arm: bool,
    /// Cameras found at start.
    pub cameras: Vec<(u32, String)>,
}

/// The in-game calibration.
pub(super) struct CalibrationView {
    /// The procedure.
    pub cal: Calibration,
    /// Time origin, s (wall, app clock).
    pub started_s: f64,
    /// The result, once done (shown with its quality report until saved).
    pub result: Option<Profile>,
    /// Showing the live recognised action with the new profile.
    pub test_mode: bool,
    /// The latest features seen.
    pub features: Option<Features>,
}

impl App {
    fn new(opts: PlayOptions) -> Self {
        let data = opts
            .data_dir
            .as_deref()
            .map(DataDir::at)
            .unwrap_or_else(DataDir::for_user);
        let (mut settings, problem) = Settings::load_or_default(&data.settings_file);
        let banner = problem.map(|e| format!("{e} — using default settings"));
        if let Some(b) = &banner {
            eprintln!("{b}");
        }
        if let Some(n) = &opts.pilot_name {
            settings.pilot_name = n.clone();
        }
        if let Some(m) = opts.mode {
            settings.flight_mode = m;
        }
        if let Some(c) = opts.camera {
            settings.camera = c;
        }
        if let Some(f) = opts.max_fps {
            settings.max_fps = f;
            settings.vsync = false;
        }
        if let Some(n) = opts.exit_after_laps {
            settings.laps = n.max(1);
        }
        let airframe = Airframe::default_iris();
        let tracks = list_tracks(&opts.tracks_dir, opts.track.as_deref(), &airframe);
        let want = opts.track.clone().or_else(|| settings.last_track.clone());
        let selected = want
            .and_then(|w| tracks.iter().position(|t| same_file(&t.path, &w)))
            .or_else(|| {
                tracks
                    .iter()
                    .position(|t| t.path.file_stem().is_some_and(|s| s == "gazerace"))
            })
            .unwrap_or(0);
        let seed = opts.seed;
        let watcher = tracks.get(selected).map(|t| TrackWatcher::new(&t.path));
        let study = opts.study.as_ref().and_then(|(dir, id)| {
            let config = StudyConfig {
                track: tracks
                    .get(selected)
                    .map(|t| t.path.clone())
                    .unwrap_or_default(),
                ..StudyConfig::default()
            };
            match Study::create(dir, config).and_then(|mut s| {
                s.participant(id)?;
                Ok(s)
            }) {
                Ok(study) => Some(StudyRun {
                    study,
                    participant: id.clone(),
                    tlx: [10; 6],
                    ueq: [4; 26],
                    report: None,
                }),
                Err(e) => {
                    eprintln!("gazerace: study {}: {e}", dir.display());
                    None
                }
            }
        });
        let profile_path = opts
            .profile
            .clone()
            .unwrap_or_else(|| data.profile_file(&settings.pilot_name));
        let profile = match Profile::load(&profile_path) {
            Ok(p) => Some(p),
            Err(GazeError::Io { .. }) => None,
            Err(e) => {
                eprintln!("gazerace: {e}");
                None
            }
        };
        let eye = EyeSide {
            link: None,
            error: None,
            profile,
            feed: EyeFeed::new(),
            last: None,
            thumbnail: None,
            calibration: None,
            pad_arm: false,
            cameras: if opts.gaze_input.is_some() {
                Vec::new()
            } else {
                list_cameras().unwrap_or_default()
            },
        };
        Self {
            opts,
            data,
            settings,
            airframe,
            tracks,
            selected,
            menu: MenuState::default(),
            race: None,
            gfx: None,
            keyboard: KeyboardSticks::default(),
            gamepads: Gamepads::open(),
            watcher,
            last_frame: Instant::now(),
            fps: 0.0,
            toasts: Vec::new(),
            banner,
            exit: None,
            seed,
            screenshot_done: false,
            opened: Instant::now(),
            reload_pending: false,
            eye,
            study,
        }
    }

    /// Wall seconds since the game opened (the clock of the eye failsafes and calibration).
    pub fn opened_s(&self) -> f64 {
        self.opened.elapsed().as_secs_f64()
    }

    pub fn toast(&mut self, msg: impl Into<String>) {
        let msg = msg.into();
        if self.opts.exit_after_laps.is_some() || self.opts.exit_after_s.is_some() {
            eprintln!("gazerace: {msg}"); // scripted runs have nobody watching the screen
        }
        self.toasts.push((msg, Instant::now()));
        if self.toasts.len() > 5 {
            self.toasts.remove(0);
        }
    }

    /// The selected track, if it loaded.
    pub fn track(&self) -> Option<&Track> {
        self.tracks
            .get(self.selected)
            .and_then(|t| t.loaded.as_ref().ok())
    }

    fn start_gfx(&mut self, event_loop: &ActiveEventLoop) -> Result<(), GameError> {
        let mut attrs = Window::default_attributes()
            .with_title("GazeRace")
            .with_inner_size(winit::dpi::LogicalSize::new(1280.0, 720.0))
            .with_min_inner_size(winit::dpi::LogicalSize::new(320.0, 240.0));
        if self.opts.fullscreen {
            attrs = attrs.with_fullscreen(Some(Fullscreen::Borderless(None)));
        }
        let window = Arc::new(
            event_loop
                .create_window(attrs)
                .map_err(|e| GameError::Window(e.to_string()))?,
        );
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_with_display_handle_from_env(
                Box::new(event_loop.owned_display_handle()),
            ));
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| GameError::Window(format!("no surface for the window: {e}")))?;
        let gpu = pollster::block_on(GpuContext::with_instance(instance, Some(&surface)))?;
        let caps = surface.get_capabilities(&gpu.adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| GameError::Window("the surface offers no format".into()))?;
        let size = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: present_mode(&self.settings),
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
            color_space: wgpu::SurfaceColorSpace::default(),
        };
        surface.configure(&gpu.device, &config);
        let track = self.track().cloned().unwrap_or_else(placeholder_track);
        let samples = gpu.msaa_samples(format);
        let renderer = Renderer::new(&gpu, format, samples, &track, &self.airframe)?;
        let targets = RenderTargets::new(
            &gpu.device,
            &renderer,
            UVec2::new(config.width, config.height),
        );
        let egui_ctx = egui::Context::default();
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.device.limits().max_texture_dimension_2d as usize),
        );
        let egui_renderer =
            egui_wgpu::Renderer::new(&gpu.device, format, egui_wgpu::RendererOptions::default());
        eprintln!("gazerace: rendering on {}", gpu.describe());
        self.gfx = Some(Gfx {
            window,
            gpu,
            surface,
            config,
            renderer,
            targets,
            egui_ctx,
            egui_state,
            egui_renderer,
        });
        if self.opts.calibrate {
            self.open_calibration(None);
        } else if let Some(input) = self.opts.input.clone() {
            self.settings.input = input.clone();
            self.start_race(input, None);
        }
        Ok(())
    }

    /// Starts an attempt on the selected track: live with `input`, or the replay of the
    /// attempt recorded in `replay_of`.
    pub fn start_race(&mut self, input: PilotKind, replay_of: Option<PathBuf>) {
        let Some(track) = self.track().cloned() else {
            self.toast("this track did not load; pick another");
            return;
        };
        let track_path = self.tracks[self.selected].path.clone();
        let mut cfg = RunConfig {
            sim: SimConfig {
                flight_mode: self.settings.flight_mode,
                seed: self.seed,
                ..SimConfig::default()
            },
            laps: self.settings.laps.max(1),
            ..RunConfig::default()
        };
        let driver = match (&replay_of, &input) {
            (Some(dir), _) => match Replay::load(&dir.join("replay.json")) {
                Ok(r) if r.check_flyable_on(&track, &self.airframe).is_ok() => {
                    cfg = RunConfig::of_replay(&r);
                    Driver::Pilot(Box::new(ReplayPilot::new(&r)))
                }
                Ok(_) => {
                    self.toast("that recording was flown on an earlier version of this track");
                    return;
                }
                Err(e) => {
                    self.toast(format!("cannot replay: {e}"));
                    return;
                }
            },
            (None, PilotKind::StickBot) => Driver::Pilot(Box::new(StickBot::new(
                &track,
                &self.airframe,
                StickBotParams::default(),
                self.seed,
            ))),
            (None, PilotKind::GazeBot) => Driver::Pilot(Box::new(GazeBot::new(
                &track,
                &self.airframe,
                GazeBotParams::default(),
                self.seed,
            ))),
            (None, PilotKind::Eye) => {
                let Some(profile) = self.eye.profile.clone() else {
                    self.toast("calibrate first: eye control needs your profile");
                    return;
                };
                if !self.ensure_eye_link() {
                    return;
                }
                if let Some(l) = &self.eye.link {
                    l.set_profile(Some(profile));
                }
                self.eye.feed = EyeFeed::new();
                Driver::Pilot(Box::new(EyePilot::new(
                    self.eye.feed.clone(),
                    self.settings.tuning.failsafe,
                    self.settings.tuning.actions,
                )))
            }
            (None, PilotKind::Keyboard | PilotKind::Gamepad) => Driver::Human,
            (None, PilotKind::EyeBot) => {
                self.toast("the eye bot flies in the bench (bench --pilot eye-bot)");
                return;
            }
            (None, PilotKind::Replay(_)) => {
                self.toast("a replay is watched from the recordings");
                return;
            }
        };
        self.seed += 1;
        let best = records::best_laps(&self.data, &track.name, &self.settings.pilot_name, 5);
        let ghost = if self.settings.show_ghost {
            best.first().map(records::lap_positions).unwrap_or_default()
        } else {
            Vec::new()
        };
        let countdown =
            !input.is_bot() || replay_of.is_some() || self.opts.exit_after_laps.is_none();
        let session = Session::new(
            &track,
            &self.airframe,
            cfg,
            driver,
            &self.settings.pilot_name,
            countdown,
        );
        self.settings.last_track = Some(track_path.clone());
        self.watcher = Some(TrackWatcher::new(&track_path));
        self.race = Some(Box::new(RaceView {
            session,
            track_path,
            input,
            replay_of,
            ghost,
            camera: self.settings.camera,
            paused: false,
            started: SystemTime::now(),
            saved: None,
            best,
            study: None,
        }));
    }

    /// The input a study interface is flown with: the eyes, or the gamepad (the keyboard when
    /// no gamepad is connected).
    pub fn study_input(&self, iface: Interface) -> PilotKind {
        match iface {
            Interface::Eye => PilotKind::Eye,
            Interface::RemoteController if self.gamepads.active_name().is_some() => {
                PilotKind::Gamepad
            }
            Interface::RemoteController => PilotKind::Keyboard,
        }
    }

    /// Starts a study attempt with `iface`: practice or a counted flight (one lap).
    pub fn start_study_attempt(&mut self, kind: StudyAttempt, iface: Interface) {
        let input = self.study_input(iface);
        let laps = self.settings.laps;
        self.settings.laps = 1;
        self.start_race(input, None);
        self.settings.laps = laps;
        if let Some(r) = self.race.as_mut() {
            r.study = Some((kind, iface));
        }
    }

    /// Submits the questionnaires about `iface` for the study's participant.
    pub fn submit_questionnaires(&mut self, iface: Interface) {
        let Some(run) = self.study.as_mut() else {
            return;
        };
        let answers = Answers {
            interface: iface,
            tlx: TlxAnswers(run.tlx),
            ueq: UeqAnswers(run.ueq),
        };
        let id = run.participant.clone();
        match run.study.add_answers(&id, answers) {
            Ok(()) => {
                run.tlx = [10; 6];
                run.ueq = [4; 26];
                self.toast("answers saved");
            }
            Err(e) => self.banner = Some(e.to_string()),
        }
    }

    /// Marks practice with `iface` as done (the experimenter's call).
    pub fn finish_practice(&mut self, iface: Interface) {
        let Some(run) = self.study.as_mut() else {
            return;
        };
        let id = run.participant.clone();
        let need = run.study.config.familiarisation_s;
        if let Err(e) = run.study.add_familiarisation(&id, iface, need) {
            self.banner = Some(e.to_string());
        }
    }

    /// Writes the study's report into its folder.
    pub fn write_study_report(&mut self) {
        let Some(run) = self.study.as_mut() else {
            return;
        };
        let out = run.study.dir.join("report");
        match crate::study::report(&run.study, &out) {
            Ok(_) => {
                run.report = Some(out.clone());
                self.toast(format!("report written to {}", out.display()));
            }
            Err(e) => self.banner = Some(e.to_string()),
        }
    }

    /// Starts the gaze thread if it is not running; false (with a message) when it cannot.
    pub fn ensure_eye_link(&mut self) -> bool {
        if self.eye.link.is_some() {
            return true;
        }
        let spec = match &self.opts.gaze_input {
            Some(p) => GazeSourceSpec::from_path(p.clone()),
            None => GazeSourceSpec::Camera(CameraRequest {
                index: self.opts.camera_index,
                ..CameraRequest::default()
            }),
        };
        let (profile, tuning) = (self.eye.profile.clone(), self.settings.tuning);
        match EyeLink::start(spec, profile, self.opts.engine, tuning) {
            Ok(l) => {
                eprintln!("gazerace: eye input from {} on {}", l.source, l.engine);
                self.eye.link = Some(l);
                self.eye.error = None;
                true
            }
            Err(e) => {
                let msg = format!("eye input unavailable: {e}");
                self.toast(msg.clone());
                self.eye.error = Some(msg);
                false
            }
        }
    }

    /// Opens the calibration screen (`redo`: just that action, into the existing profile).
    pub fn open_calibration(&mut self, redo: Option<GazeAction>) {
        if !self.ensure_eye_link() {
            return;
        }
        if let Some(l) = &self.eye.link {
            l.set_profile(None);
        }
        let cal = Calibration::of(redo, self.settings.tuning.calibration);
        self.eye.calibration = Some(CalibrationView {
            cal,
            started_s: self.opened.elapsed().as_secs_f64(),
            result: None,
            test_mode: false,
            features: None,
        });
    }

    /// Saves a finished calibration as the pilot's profile (merging a redone action).
    pub fn save_calibration(&mut self) {
        let Some(fresh) = self.eye.calibration.as_ref().and_then(|v| v.result.clone()) else {
            return;
        };
        let profile = match self.eye.profile.clone() {
            Some(mut p) => {
                p.merge(fresh);
                p
            }
            None => fresh,
        };
        let path = self
            .opts
            .profile
            .clone()
            .unwrap_or_else(|| self.data.profile_file(&self.settings.pilot_name));
        match profile.save(&path) {
            Ok(()) => self.toast(format!("profile saved: {}", path.display())),
            Err(e) => self.banner = Some(e.to_string()),
        }
        if let Some(l) = &self.eye.link {
            l.set_profile(Some(profile.clone()));
        }
        self.eye.profile = Some(profile);
        if let Some(view) = self.eye.calibration.as_mut() {
            view.test_mode = true;
        }
    }

    fn on_eye_messages(&mut self) {
        let Some(link) = &self.eye.link else { return };
        let now = self.opened.elapsed().as_secs_f64();
        for m in link.drain() {
            if let Some(e) = &m.error {
                if self.eye.last.as_ref().and_then(|l| l.error.as_ref()) != Some(e) {
                    self.toast(e.to_string());
                }
            }
            self.eye.feed.push(&m);
            if let Some(view) = self.eye.calibration.as_mut()
                && view.result.is_none()
                && m.error.is_none()
            {
                view.features = m.features;
                if view.cal.feed(now - view.started_s, m.features.as_ref()) == CalibrationStep::Done
                {
                    view.result = view.cal.profile(&self.settings.pilot_name);
                }
            }
            if let Some(t) = &m.thumbnail {
                self.eye.thumbnail = Some((t.clone(), true));
            }
            self.eye.last = Some(m);
        }
    }

    /// Records the attempt on screen (once), as it stands: for a finished or crashed one.
    fn record(&mut self, end: AttemptEnd) {
        let Some(race) = self.race.as_ref() else {
            return;
        };
        if race.saved.is_some() {
            return;
        }
        let outcome = race.session.outcome();
        let (path, input, started, replay) = (
            race.track_path.clone(),
            race.input.clone(),
            race.started,
            race.replay_of.is_some(),
        );
        let saved = self.save_outcome(&path, input, started, replay, end, &outcome);
        if let Some(r) = self.race.as_mut() {
            r.saved = saved;
        }
    }

    /// Writes an attempt's folder; replays and attempts that never stepped are not recorded.
    fn save_outcome(
        &mut self,
        track_path: &Path,
        input: PilotKind,
        started: SystemTime,
        is_replay: bool,
        end: AttemptEnd,
        outcome: &crate::run::RunOutcome,
    ) -> Option<PathBuf> {
        if is_replay || outcome.steps == 0 {
            return None;
        }
        let latency = self.eye.feed.latency();
        let latency = (input == PilotKind::Eye && !latency.is_empty()).then(|| latency.to_json());
        let saved = records::save_attempt(
            &self.data,
            outcome,
            records::AttemptInfo {
                track_file: track_path,
                pilot: &self.settings.pilot_name,
                input: input.name(),
                started,
                end,
                latency_ms: latency,
            },
        );
        match saved {
            Ok(dir) => {
                eprintln!("gazerace: attempt recorded in {}", dir.display());
                Some(dir)
            }
            Err(e) => {
                let msg = format!("could not record the attempt: {e}");
                eprintln!("{msg}");
                self.banner = Some(msg);
                None
            }
        }
    }

    /// Leaves the attempt on screen, recording it if it was not (an unfinished lap is kept as
    /// not completed), then shows the menu.
    pub fn leave_race(&mut self) {
        if let Some(race) = self.race.take() {
            let RaceView {
                session,
                track_path,
                input,
                started,
                replay_of,
                saved,
                study,
                ..
            } = *race;
            let end = match session.stage() {
                Stage::Finished => AttemptEnd::Finished,
                Stage::Crashed(_) => AttemptEnd::Crashed,
                _ => AttemptEnd::Abandoned,
            };
            let outcome = session.finish();
            if saved.is_none() {
                self.save_outcome(
                    &track_path,
                    input,
                    started,
                    replay_of.is_some(),
                    end,
                    &outcome,
                );
            }
            if let (Some((kind, iface)), Some(run)) = (study, self.study.as_mut()) {
                let id = run.participant.clone();
                let result = match kind {
                    StudyAttempt::Flight => run.study.add_flight(&id, iface, &outcome).map(|_| ()),
                    StudyAttempt::Practice => {
                        let secs = started.elapsed().map(|d| d.as_secs_f64()).unwrap_or(0.0);
                        run.study.add_familiarisation(&id, iface, secs)
                    }
                };
                if let Err(e) = result {
                    self.banner = Some(format!("study not updated: {e}"));
                }
            }
        }
        self.apply_pending_reload();
        self.save_settings();
    }

    /// Records the attempt and starts the next one with the same input.
    pub fn next_attempt(&mut self) {
        let Some(race) = self.race.as_ref() else {
            return;
        };
        if race.study.is_some() {
            // In a study the study screen says what comes next.
            self.leave_race();
            return;
        }
        let (input, replay) = (race.input.clone(), race.replay_of.clone());
        self.leave_race();
        self.start_race(input, replay);
    }

    fn save_settings(&mut self) {
        if self.opts.data_dir.is_none() && self.opts.exit_after_laps.is_some() {
            return; // a scripted run leaves the user's settings alone
        }
        if let Err(e) = self.settings.save(&self.data.settings_file) {
            self.banner = Some(format!("settings not saved: {e}"));
        }
    }

    /// Installs a track version that changed on disk while an attempt was flying.
    fn apply_pending_reload(&mut self) {
        if !std::mem::take(&mut self.reload_pending) {
            return;
        }
        if let Some(p) = self.watcher.as_ref().map(|w| w.path().to_owned()) {
            self.reload_track(&p);
        }
    }

    fn reload_track(&mut self, path: &Path) {
        match Track::load(path, self.airframe.span_m()) {
            Ok(track) => self.install_track(path, track),
            Err(e) => self.banner = Some(format!("{e}\n(keeping the last good version)")),
        }
    }

    fn install_track(&mut self, path: &Path, track: Track) {
        if let Some(entry) = self.tracks.iter_mut().find(|t| same_file(&t.path, path)) {
            entry.loaded = Ok(track.clone());
        }
        if let Some(g) = self.gfx.as_mut()
            && let Err(e) = g.renderer.set_track(&g.gpu, &track)
        {
            self.banner = Some(e.to_string());
            return;
        }
        self.banner = None;
        self.toast(format!("track reloaded: {}", path.display()));
        // An attempt that has not started yet restarts on the new version.
        if let Some(race) = self.race.as_ref()
            && matches!(race.session.stage(), Stage::Countdown { .. })
        {
            let (input, replay) = (race.input.clone(), race.replay_of.clone());
            self.race = None;
            self.start_race(input, replay);
        }
    }

    fn poll_track_file(&mut self) {
        let span = self.airframe.span_m();
        let Some(w) = self.watcher.as_mut() else {
            return;
        };
        let path = w.path().to_owned();
        match w.poll(span) {
            None => {}
            Some(Err(e)) => {
                self.banner = Some(format!("{e}\n(keeping the last good version)"));
            }
            Some(Ok(track)) => {
                let racing = self.race.as_ref().is_some_and(|r| {
                    matches!(r.session.stage(), Stage::Racing) && r.replay_of.is_none()
                });
                if racing {
                    self.reload_pending = true;
                    self.toast("the track file changed: it reloads when this attempt ends");
                } else {
                    self.install_track(&path, track);
                }
            }
        }
    }

    fn on_action(&mut self, a: UiAction) {
        match a {
            UiAction::ToggleArm => {
                if let Some(r) = self.race.as_mut()
                    && !r.paused
                {
                    if r.input == PilotKind::Eye {
                        self.eye.pad_arm = true; // the safety pilot's button, through the failsafe
                    } else {
                        r.session.toggle_arm();
                    }
                }
            }
            UiAction::Pause => match self.race.as_mut() {
                Some(r) if matches!(r.session.stage(), Stage::Finished | Stage::Crashed(_)) => {
                    self.leave_race()
                }
                Some(r) => r.paused = !r.paused,
                None => {}
            },
            UiAction::Reset => {
                if self.race.is_some() {
                    self.next_attempt();
                }
            }
            UiAction::NextCamera => {
                if let Some(r) = self.race.as_mut() {
                    r.camera = r.camera.next();
                    self.settings.camera = r.camera;
                }
            }
        }
    }

    fn on_key(&mut self, code: KeyCode, pressed: bool, repeat: bool, window: &Window) {
        self.keyboard.key(code, pressed);
        if !pressed || repeat {
            return;
        }
        let action = match code {
            KeyCode::Space => Some(UiAction::ToggleArm),
            KeyCode::Escape | KeyCode::KeyP => Some(UiAction::Pause),
            KeyCode::KeyR => Some(UiAction::Reset),
            KeyCode::KeyC => Some(UiAction::NextCamera),
            KeyCode::F11 => {
                let full = window.fullscreen().is_some();
                window.set_fullscreen((!full).then_some(Fullscreen::Borderless(None)));
                None
            }
            _ => None,
        };
        if let Some(a) = action
            && (self.race.is_some() || a == UiAction::Pause)
        {
            self.on_action(a);
        }
    }

    /// One frame's simulation: input, then the attempt.
    fn update(&mut self, dt_s: f64) {
        for ev in self.gamepads.poll(&self.settings.gamepad) {
            match ev {
                GamepadEvent::Connected(n) => self.toast(format!("gamepad connected: {n}")),
                GamepadEvent::Disconnected(n) => {
                    self.toast(format!("gamepad disconnected: {n}: holding position"))
                }
                GamepadEvent::Action(a) => self.on_action(a),
            }
        }
        self.poll_track_file();
        self.on_eye_messages();
        let keyboard = self.keyboard.update(dt_s as f32, &self.settings.keyboard);
        let pad_arm = std::mem::take(&mut self.eye.pad_arm);
        let Some(race) = self.race.as_mut() else {
            return;
        };
        if race.paused {
            return;
        }
        let cmd = match &race.input {
            PilotKind::Keyboard => Command {
                sticks: keyboard,
                ..Command::HOLD
            },
            // A pad that disappears centres the sticks: position hold.
            PilotKind::Gamepad => Command {
                sticks: self
                    .gamepads
                    .sticks(&self.settings.gamepad)
                    .unwrap_or(Sticks::CENTER),
                ..Command::HOLD
            },
            // The eye pilot flies, with its failsafes; a gamepad can take over as safety pilot
            // (an arm press counts while racing, as a human's does).
            PilotKind::Eye => {
                let pad = self.gamepads.sticks(&self.settings.gamepad);
                let racing = *race.session.stage() == Stage::Racing;
                self.eye.feed.set_safety_pilot(pad, pad_arm && racing);
                Command::HOLD
            }
            _ => Command::HOLD,
        };
        let before = race.session.stage().clone();
        let events = race
            .session
            .advance_command(dt_s * self.opts.time_scale, cmd);
        let after = race.session.stage().clone();
        let track = race.session.run().track().clone();
        for e in &events {
            if let Some(msg) = describe_event(e, &track) {
                self.toast(msg);
            }
        }
        if before != after {
            match after {
                Stage::Finished => self.record(AttemptEnd::Finished),
                Stage::Crashed(reason) => {
                    self.toast(format!("crashed: {}", ui::crash_text(&reason)));
                    self.record(AttemptEnd::Crashed);
                }
                _ => {}
            }
            if let Some(r) = self.race.as_mut() {
                r.best = records::best_laps(&self.data, &track.name, &self.settings.pilot_name, 5);
            }
        }
    }

    /// Whether a scripted run is over, and how.
    fn script_result(&self) -> Option<Result<(), GameError>> {
        if self
            .opts
            .exit_after_s
            .is_some_and(|s| self.opened.elapsed().as_secs_f64() >= s)
        {
            return Some(Ok(()));
        }
        let n = self.opts.exit_after_laps?;
        let race = self.race.as_ref()?;
        match race.session.stage() {
            Stage::Finished if race.session.laps_done() >= n as usize => Some(Ok(())),
            Stage::Finished => Some(Err(GameError::Script(format!(
                "the race ended with {} of {n} laps completed",
                race.session.laps_done()
            )))),
            Stage::Crashed(r) => Some(Err(GameError::Script(format!(
                "crashed: {}",
                ui::crash_text(r)
            )))),
            _ => None,
        }
    }

    fn frame(&mut self, event_loop: &ActiveEventLoop) {
        let now = Instant::now();
        let dt = now.duration_since(self.last_frame).as_secs_f64();
        self.last_frame = now;
        if dt > 0.0 {
            self.fps = if self.fps == 0.0 {
                1.0 / dt
            } else {
                self.fps * 0.95 + 0.05 / dt
            };
        }
        self.update(dt);
        self.toasts
            .retain(|(_, t)| t.elapsed() < Duration::from_secs(4));
        let script = self.script_result();
        let shoot = script.is_some() && self.opts.screenshot.is_some() && !self.screenshot_done;
        let Some(mut gfx) = self.gfx.take() else {
            return;
        };
        let result = self.draw(&mut gfx, shoot);
        self.gfx = Some(gfx);
        if let Err(e) = result {
            self.exit = Some(Err(e));
            event_loop.exit();
            return;
        }
        if let Some(r) = script {
            self.leave_race();
            if let Err(e) = &r {
                eprintln!("gazerace: {e}");
            }
            self.exit = Some(r);
            event_loop.exit();
            return;
        }
        if self.settings.max_fps > 0 && !self.settings.vsync {
            let frame = Duration::from_secs_f64(1.0 / self.settings.max_fps as f64);
            if let Some(left) = frame.checked_sub(now.elapsed()) {
                std::thread::sleep(left);
            }
        }
    }

    fn draw(&mut self, gfx: &mut Gfx, screenshot: bool) -> Result<(), GameError> {
        let size = UVec2::new(gfx.config.width, gfx.config.height);
        // No surface texture (minimised, resized under us): skip this frame.
        let texture = match gfx.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                gfx.surface.configure(&gfx.gpu.device, &gfx.config);
                return Ok(());
            }
            _ => return Ok(()),
        };
        // The scene: the attempt on screen, else the selected track from above behind the menu.
        let track = self
            .race
            .as_ref()
            .map(|r| r.session.run().track().clone())
            .or_else(|| self.track().cloned());
        let mut ok_track = true;
        if let Some(race) = self.race.as_ref() {
            let state = race.session.interpolated_state();
            let camera = Camera::new(
                race.camera,
                &state,
                race.session.run().track(),
                &self.settings.camera_settings,
                size,
            );
            let drone = (race.camera != CameraKind::Fpv).then_some(DronePose {
                position: state.position,
                attitude: state.attitude,
                rotor_angles_rad: race.session.rotor_angles_rad(),
            });
            let frame = Frame {
                camera: &camera,
                drone,
                gates: race.session.gate_looks(),
                trail: race.session.trail(),
                ghost: &race.ghost,
            };
            gfx.renderer.prepare(&gfx.gpu.queue, &frame);
        } else if let Some(track) = &track {
            let state = crate::run::film::start_moment(track, &self.airframe).state;
            let camera = Camera::new(
                CameraKind::Top,
                &state,
                track,
                &self.settings.camera_settings,
                size,
            );
            let frame = Frame {
                camera: &camera,
                drone: None,
                gates: &[],
                trail: &[],
                ghost: &[],
            };
            gfx.renderer.prepare(&gfx.gpu.queue, &frame);
        } else {
            ok_track = false;
        }

        // The UI.
        let raw = gfx.egui_state.take_egui_input(&gfx.window);
        let mut out = UiOut::default();
        let mut full = gfx.egui_ctx.run_ui(raw, |ui| ui::draw(ui, self, &mut out));
        gfx.egui_state
            .handle_platform_output(&gfx.window, std::mem::take(&mut full.platform_output));
        let jobs = gfx
            .egui_ctx
            .tessellate(std::mem::take(&mut full.shapes), full.pixels_per_point);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [size.x, size.y],
            pixels_per_point: full.pixels_per_point,
        };
        for (id, deltas) in full.textures_delta.set.drain() {
            for d in &deltas {
                gfx.egui_renderer
                    .update_texture(&gfx.gpu.device, &gfx.gpu.queue, id, d);
            }
        }

        let view = texture
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = gfx
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        if ok_track {
            gfx.renderer.encode(&mut encoder, &gfx.targets, &view);
        } else {
            clear(&mut encoder, &view);
        }
        let extra = gfx.egui_renderer.update_buffers(
            &gfx.gpu.device,
            &gfx.gpu.queue,
            &mut encoder,
            &jobs,
            &screen,
        );
        egui_pass(&gfx.egui_renderer, &mut encoder, &view, &jobs, &screen);
        gfx.gpu
            .queue
            .submit(extra.into_iter().chain([encoder.finish()]));
        gfx.window.pre_present_notify();
        gfx.gpu.queue.present(texture);

        let shot = if screenshot && ok_track {
            self.screenshot(gfx, size, &jobs, &screen)
        } else {
            Ok(())
        };
        for id in full.textures_delta.free.drain() {
            gfx.egui_renderer.free_texture(&id);
        }
        self.apply_ui(out);
        shot
    }

    /// Draws this frame (scene and UI) once more into a texture and writes it as PNG.
    fn screenshot(
        &mut self,
        gfx: &Gfx,
        size: UVec2,
        jobs: &[egui::ClippedPrimitive],
        screen: &egui_wgpu::ScreenDescriptor,
    ) -> Result<(), GameError> {
        let path = self.opts.screenshot.clone().expect("asked for");
        let mut target = OffscreenTarget::new(&gfx.gpu, &gfx.renderer, size)?;
        let mut image = Image::default();
        target.render_prepared(
            &gfx.gpu,
            &gfx.renderer,
            Some(&mut image),
            |encoder, view| {
                egui_pass(&gfx.egui_renderer, encoder, view, jobs, screen);
            },
        )?;
        save_png(&path, &image)?;
        eprintln!("gazerace: screenshot written to {}", path.display());
        self.screenshot_done = true;
        Ok(())
    }

    fn apply_ui(&mut self, out: UiOut) {
        if let Some(i) = out.select_track {
            self.selected = i;
            if let Some(g) = self.gfx.as_mut()
                && let Some(t) = self.tracks.get(i).and_then(|t| t.loaded.as_ref().ok())
            {
                let _ = g.renderer.set_track(&g.gpu, t);
                self.watcher = Some(TrackWatcher::new(&self.tracks[i].path));
            }
        }
        if let Some(input) = out.start {
            self.save_settings();
            self.start_race(input, None);
        }
        if let Some(dir) = out.watch {
            let input = self
                .race
                .as_ref()
                .map(|r| r.input.clone())
                .unwrap_or_else(|| self.settings.input.clone());
            if self.race.is_some() {
                self.leave_race();
            }
            self.start_race(input, Some(dir));
        }
        if out.next_attempt {
            self.next_attempt();
        }
        if out.menu {
            self.leave_race();
        }
        if out.resume
            && let Some(r) = self.race.as_mut()
        {
            r.paused = false;
        }
        if let Some((kind, iface)) = out.study_attempt {
            self.start_study_attempt(kind, iface);
        }
        if let Some(iface) = out.submit_answers {
            self.submit_questionnaires(iface);
        }
        if let Some(iface) = out.practice_done {
            self.finish_practice(iface);
        }
        if out.study_report {
            self.write_study_report();
        }
        if let Some(redo) = out.calibrate {
            self.open_calibration(redo);
        }
        if out.save_calibration {
            self.save_calibration();
        }
        if out.close_calibration {
            self.eye.calibration = None;
        }
        if out.quit {
            self.leave_race();
            self.exit = Some(Ok(()));
        }
        if out.settings_changed {
            self.save_settings();
            if let Some(g) = self.gfx.as_mut() {
                g.config.present_mode = present_mode(&self.settings);
                g.surface.configure(&g.gpu.device, &g.config);
            }
        }
    }
}

fn present_mode(s: &Settings) -> wgpu::PresentMode {
    if s.vsync {
        wgpu::PresentMode::AutoVsync
    } else {
        wgpu::PresentMode::AutoNoVsync
    }
}

fn clear(encoder: &mut wgpu::CommandEncoder, view: &wgpu::TextureView) {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("clear"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(wgpu::Color {
                    r: 0.05,
                    g: 0.06,
                    b: 0.08,
                    a: 1.0,
                }),
                store: wgpu::StoreOp::Store,
            },
        })],
        ..Default::default()
    });
}

fn egui_pass(
    renderer: &egui_wgpu::Renderer,
    encoder: &mut wgpu::CommandEncoder,
    view: &wgpu::TextureView,
    jobs: &[egui::ClippedPrimitive],
    screen: &egui_wgpu::ScreenDescriptor,
) {
    let mut pass = encoder
        .begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("egui"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                },
            })],
            ..Default::default()
        })
        .forget_lifetime();
    renderer.render(&mut pass, jobs, screen);
}

/// A message for the race events a pilot wants to hear about.
fn describe_event(e: &RaceEvent, track: &Track) -> Option<String> {
    let n = track.order.len();
    Some(match e {
        RaceEvent::GatePassed {
            order_index, t_s, ..
        } => format!("gate {}/{n}  {t_s:.2} s", order_index + 1),
        RaceEvent::GateMissed { order_index, .. } => format!("missed gate {}", order_index + 1),
        RaceEvent::WrongOrder { gate, .. } => format!("gate {gate}: wrong order, not counted"),
        RaceEvent::ReversePass { gate, .. } => format!("gate {gate}: wrong way, not counted"),
        RaceEvent::Collision { with, .. } => format!("hit {}", ui::solid_text(*with)),
        RaceEvent::LapCompleted { lap, time_s } => format!("lap {lap}: {time_s:.2} s"),
        RaceEvent::Started { .. } | RaceEvent::Crashed { .. } => return None,
    })
}

fn placeholder_track() -> Track {
    Track::from_ron_str(
        r#"Track(name: "empty", bounds: (min: (-10.0, -10.0, 0.0), max: (10.0, 10.0, 6.0)),
           start: (position: (0.0, 0.0, 0.0)), gates: [(id: "a", center: (5.0, 0.0, 1.5))],
           order: [Forward("a")])"#,
        Path::new("placeholder"),
        0.5,
    )
    .expect("the placeholder track is valid")
}

fn same_file(a: &Path, b: &Path) -> bool {
    a == b || matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
}

/// Every `.ron` file in `dir` (sorted) plus `extra`, each loaded (or with its error).
fn list_tracks(dir: &Path, extra: Option<&Path>, airframe: &Airframe) -> Vec<TrackEntry> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "ron"))
                .collect()
        })
        .unwrap_or_default();
    paths.sort();
    if let Some(x) = extra
        && !paths.iter().any(|p| same_file(p, x))
    {
        paths.insert(0, x.to_owned());
    }
    paths
        .into_iter()
        .map(|path| TrackEntry {
            loaded: Track::load(&path, airframe.span_m()).map_err(|e| e.to_string()),
            path,
        })
        .collect()
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_none()
            && let Err(e) = self.start_gfx(event_loop)
        {
            eprintln!("gazerace: {e}");
            self.exit = Some(Err(e));
            event_loop.exit();
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(gfx) = self.gfx.as_mut() else { return };
        let consumed = gfx.egui_state.on_window_event(&gfx.window, &event).consumed;
        match event {
            WindowEvent::CloseRequested => {
                self.leave_race();
                event_loop.exit();
            }
            WindowEvent::Resized(size) => {
                gfx.config.width = size.width.max(1);
                gfx.config.height = size.height.max(1);
                gfx.surface.configure(&gfx.gpu.device, &gfx.config);
                gfx.targets = RenderTargets::new(
                    &gfx.gpu.device,
                    &gfx.renderer,
                    UVec2::new(gfx.config.width, gfx.config.height),
                );
            }
            WindowEvent::Focused(false) => self.keyboard.release_all(),
            WindowEvent::KeyboardInput { event, .. } => {
                if let PhysicalKey::Code(code) = event.physical_key {
                    let pressed = event.state == ElementState::Pressed;
                    // Text fields keep their keys; releases always reach the sticks.
                    if !consumed || !pressed {
                        let window = gfx.window.clone();
                        self.on_key(code, pressed, event.repeat, &window);
                    }
                }
            }
            WindowEvent::RedrawRequested => {
                self.frame(event_loop);
                if self.exit.is_some() {
                    event_loop.exit();
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(g) = &self.gfx {
            g.window.request_redraw();
        }
    }

    fn exiting(&mut self, _event_loop: &ActiveEventLoop) {
        self.leave_race();
    }
}
