//! The game's state, with no window: options, data folders, settings, airframe, tracks, the
//! screen on show, the input devices, the eye side, the notices and the study run.
//! [`App::apply`] is the one place that changes it in response to a person (an [`Intent`]);
//! [`App::update`] (in `update.rs`) runs a frame's input and the attempt. The window shell
//! (`shell`) draws what [`App::scene`] and [`App::view`] give it, and takes the
//! renderer's new track from [`App::take_scene_track`].

use super::eye_input::{EyeInput, EyeSource};
use super::intent::{Confirm, Intent, Question};
use super::nav::{FocusNav, NavFrame};
use super::notices::Notices;
use super::options::{GameError, PlayOptions};
use super::screen::{RaceView, Screen, Screens};
use super::screens::{GameView, PadStatus};
use super::study_run::StudyRun;
use super::tracks::{self, Tracks};
use crate::airframe::Airframe;
use crate::files::DataDir;
use crate::input::{Gamepads, KeyboardSticks};
use crate::pilot::PilotKind;
use crate::scene::Moment;
use crate::settings::{Settings, SettingsError};
use crate::track::Track;
use std::path::{Path, PathBuf};
use std::time::Instant;
use winit::keyboard::KeyCode;

/// What the scene shows this frame.
pub enum Scene<'a> {
    /// The attempt on screen.
    Race(&'a RaceView),
    /// The selected track from above, behind the other screens: the track and its start
    /// moment (which places the camera; the drone is not drawn).
    Backdrop(&'a Track, &'a Moment),
    /// Nothing to draw: the selected track did not load.
    Nothing,
}

/// The game.
pub struct App {
    /// How the game was started.
    pub(super) opts: PlayOptions,
    /// Where settings, recordings and profiles live.
    pub(super) data: DataDir,
    /// The settings in use (saved on every edit).
    pub(super) settings: Settings,
    /// The airframe every attempt flies.
    pub(super) airframe: Airframe,
    /// The menu's tracks, the selection, the watched file and the backdrop.
    pub(super) tracks: Tracks,
    /// The screen on show, with its state.
    pub(super) screens: Screens,
    /// The gamepads.
    pub(super) gamepads: Gamepads,
    /// The keys held and the ramped sticks they give.
    pub(super) keyboard: KeyboardSticks,
    /// Eye input: the gaze link, the profile, the eye pilot's feed.
    pub(super) eye: EyeInput,
    /// Toasts and the banner.
    pub(super) notices: Notices,
    /// The study run, with `--study`.
    pub(super) study: Option<StudyRun>,
    /// The seed of the next attempt.
    pub(super) seed: u64,
    /// The track the renderer should switch to, until the shell takes it.
    pub(super) scene_track: Option<Track>,
    /// The focus ring the eyes move over the screens (with the eye input).
    pub(super) nav: FocusNav,
    /// The yes / no question on show, if one is.
    pub(super) confirm: Option<Confirm>,
    /// The editor's track raced unsaved, with the editor waiting for it.
    pub(super) trial: Option<super::editor_flow::Trial>,
    opened: Instant,
    settings_changed: bool,
    exit: Option<Result<(), GameError>>,
}

impl App {
    /// The game as `opts` say: settings loaded (and overridden by the options), tracks
    /// listed, devices opened, the study and the eye profile found. Opens no window.
    pub fn new(opts: PlayOptions) -> Self {
        let data = opts
            .data_dir
            .as_deref()
            .map(DataDir::at)
            .unwrap_or_else(DataDir::for_user);
        let (mut settings, problem) = Settings::load_or_default(&data.settings_file);
        let banner = problem.map(|e| match e {
            // The rest of the file is in use.
            SettingsError::Input { .. } | SettingsError::Clamped { .. } => e.to_string(),
            e => format!("{e} — using default settings"),
        });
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
        let want = opts.track.clone().or_else(|| settings.last_track.clone());
        let tracks = Tracks::load(
            &opts.tracks_dir,
            opts.track.as_deref(),
            want.as_deref(),
            &airframe,
        );
        let study = opts.study.as_ref().and_then(|(dir, id)| {
            let track = tracks
                .selected_path()
                .map(Path::to_owned)
                .unwrap_or_default();
            StudyRun::open(dir, id, track)
                .map_err(|e| eprintln!("gazerace: study {}: {e}", dir.display()))
                .ok()
        });
        let profile_path = profile_path(&opts, &data, &settings.pilot_name);
        let eye = EyeInput::new(
            EyeSource {
                files: opts.gaze_input.clone(),
                virtual_seed: opts.gaze_virtual,
                camera_index: opts.camera_index,
                engine: opts.engine,
            },
            &profile_path,
        );
        let scripted = opts.exit_after_laps.is_some() || opts.exit_after_s.is_some();
        let recovered = super::records::recover_interrupted(&data, &airframe);
        for line in &recovered {
            eprintln!("gazerace: {line}");
        }
        let mut notices = Notices::new(scripted, banner);
        for line in recovered {
            notices.toast(line);
        }
        Self {
            seed: opts.seed,
            data,
            settings,
            airframe,
            tracks,
            screens: Screens::new(study.is_some()),
            gamepads: Gamepads::open(),
            eye,
            notices,
            study,
            keyboard: KeyboardSticks::default(),
            opened: Instant::now(),
            scene_track: None,
            nav: FocusNav::default(),
            confirm: None,
            trial: None,
            settings_changed: false,
            exit: None,
            opts,
        }
    }

    /// Opens the first screen the options ask for: the calibration, or a race with the given
    /// pilot (else the menu, or the study screen, stays). Called once the window is up.
    /// With the eye input chosen (and no race asked for), the eyes work the menus from the
    /// first frame: the gaze link starts, and with no profile yet the calibration opens.
    pub fn begin(&mut self) {
        if self.opts.calibrate {
            self.open_calibration(None);
        } else if let Some(selected) = self.opts.edit {
            self.open_editor(selected);
        } else if let Some(kind) = self.opts.input.clone() {
            if Settings::keeps_input(&kind) {
                self.settings.input = kind.clone();
            }
            self.start_live_race(kind);
        } else if self.hands_free() {
            self.start_eye_menus();
            if !self.eye.status().calibrated && self.study.is_none() {
                self.open_calibration(None);
            }
        }
    }

    /// Wall seconds since the game opened: the clock of the calibration and of
    /// `--exit-after-seconds` (the eye failsafes run on sim time, in the eye pilot).
    pub fn now_s(&self) -> f64 {
        self.opened.elapsed().as_secs_f64()
    }

    /// Shows a short message.
    pub fn toast(&mut self, msg: impl Into<String>) {
        self.notices.toast(msg);
    }

    /// The settings in use.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The options the game was started with.
    pub fn options(&self) -> &PlayOptions {
        &self.opts
    }

    /// The airframe every attempt flies.
    pub fn airframe(&self) -> &Airframe {
        &self.airframe
    }

    /// Drops the toasts that have been up long enough.
    pub fn expire_notices(&mut self) {
        self.notices.expire();
    }

    /// The screen on show.
    pub fn screen(&self) -> &Screen {
        self.screens.current()
    }

    /// What the scene shows this frame.
    pub fn scene(&self) -> Scene<'_> {
        match (self.screens.current(), self.tracks.backdrop()) {
            (Screen::Race(race), _) => Scene::Race(race),
            (_, Some((track, moment))) => Scene::Backdrop(track, moment),
            (_, None) => Scene::Nothing,
        }
    }

    /// The track the renderer starts with: the selected one, or a placeholder.
    pub fn first_scene_track(&self) -> Track {
        self.tracks
            .selected()
            .cloned()
            .unwrap_or_else(tracks::placeholder_track)
    }

    /// The track the renderer should switch to, once (after a selection or a reload).
    pub fn take_scene_track(&mut self) -> Option<Track> {
        self.scene_track.take()
    }

    /// True once after the settings changed (the surface may present differently).
    pub fn take_settings_change(&mut self) -> bool {
        std::mem::take(&mut self.settings_changed)
    }

    /// The game as the screens see it this frame, with this frame's focus ring.
    pub fn view<'a>(
        &'a self,
        fps: f64,
        picture: Option<(egui::TextureId, egui::Vec2)>,
        nav: &'a NavFrame,
    ) -> GameView<'a> {
        GameView {
            nav,
            confirm: self.confirm.as_ref(),
            settings: &self.settings,
            tracks: &self.tracks,
            data: &self.data,
            fps,
            now_s: self.now_s(),
            pad: PadStatus {
                name: self.gamepads.active_name(),
                unavailable: self.gamepads.unavailable.as_deref(),
                sticks: self.gamepads.sticks(&self.settings.gamepad),
            },
            eye: self.eye.status(),
            study: self.study.as_ref(),
            notices: &self.notices,
            picture,
        }
    }

    /// The eye side (for the shell's picture upload).
    pub fn eye_mut(&mut self) -> &mut EyeInput {
        &mut self.eye
    }

    /// Shows a lasting problem.
    pub fn show_problem(&mut self, msg: impl Into<String>) {
        self.notices.banner = Some(msg.into());
    }

    /// A stick key went down or up.
    pub fn key(&mut self, code: KeyCode, pressed: bool) {
        self.keyboard.key(code, pressed);
    }

    /// Every key is up (the window lost focus).
    pub fn release_keys(&mut self) {
        self.keyboard.release_all();
    }

    /// Whether the game should close.
    pub fn exit_requested(&self) -> bool {
        self.exit.is_some()
    }

    /// Closes the game with `result`, unless it is already closing.
    pub fn stop(&mut self, result: Result<(), GameError>) {
        self.exit.get_or_insert(result);
    }

    /// Leaves the attempt on screen (recording it) and closes the game with `result`, unless
    /// it is already closing.
    pub fn close(&mut self, result: Result<(), GameError>) {
        self.leave_race();
        self.keep_unsaved_track();
        self.stop(result);
    }

    /// `; eye latency capture → command p50 … p95 … ms (capture → result p50 … p95 …) over N
    /// commands` once the eyes flew (for the line a scripted run prints at its end).
    pub fn eye_latency_summary(&self) -> Option<String> {
        let (l, pipeline) = self.eye.latency();
        let frame = self.eye.frame_latency();
        Some(format!(
            "; eye latency capture → command p50 {:.1} ms, p95 {:.1} ms (of which capture → result p50 {:.1}, p95 {:.1}); capture → its frame p50 {:.1}, p95 {:.1} ms; over {} commands",
            l.percentile(0.5)?,
            l.percentile(0.95)?,
            pipeline.percentile(0.5)?,
            pipeline.percentile(0.95)?,
            frame.percentile(0.5)?,
            frame.percentile(0.95)?,
            l.len()
        ))
    }

    /// How the game ended (`Ok` when nothing stopped it).
    pub fn into_result(self) -> Result<(), GameError> {
        self.exit.unwrap_or(Ok(()))
    }

    /// Acts on what a person asked for. An intent that does not fit the screen on show does
    /// nothing.
    pub fn apply(&mut self, intent: Intent) {
        match intent {
            Intent::SelectTrack(i) => {
                if let Some(t) = self.tracks.select(i, &self.airframe) {
                    self.scene_track = Some(t);
                }
            }
            Intent::StartRace(kind) => {
                self.save_settings();
                self.start_live_race(kind);
            }
            Intent::Watch(dir) => {
                if self.screens.current().race().is_some() {
                    self.leave_race();
                }
                self.start_race(PilotKind::Replay(dir.join("replay.json")));
            }
            Intent::NextAttempt | Intent::Restart => self.next_attempt(),
            Intent::BackToMenu => {
                self.leave_race();
                self.end_trial();
            }
            Intent::Resume => {
                if let Some(r) = self.screens.current_mut().race_mut() {
                    r.paused = false;
                }
            }
            Intent::TogglePause => match self.screens.current_mut().race_mut() {
                Some(r) if r.over() => {
                    self.leave_race();
                    self.end_trial();
                }
                Some(r) => r.paused = !r.paused,
                None => {}
            },
            Intent::ToggleArm => {
                if let Some(r) = self.screens.current_mut().race_mut()
                    && !r.paused
                {
                    r.arm_pressed = true;
                }
            }
            Intent::NextCamera => {
                if let Some(r) = self.screens.current_mut().race_mut() {
                    r.camera = r.camera.next();
                    self.settings.camera = r.camera;
                }
            }
            Intent::Quit => self.close(Ok(())),
            Intent::Ask { question, then } => {
                self.confirm = Some(Confirm {
                    question,
                    then: *then,
                });
            }
            Intent::Answer(yes) => {
                if let Some(c) = self.confirm.take()
                    && yes
                {
                    self.apply(c.then);
                }
            }
            Intent::NavBack => self.nav_back(),
            Intent::OpenEditor { edit_selected } => self.open_editor(edit_selected),
            i @ (Intent::Edit(_)
            | Intent::EditorDragEnd
            | Intent::EditorSelect(_)
            | Intent::EditorUndo
            | Intent::EditorRedo
            | Intent::EditorSaveName(_)
            | Intent::EditorSave { .. }
            | Intent::EditorFly
            | Intent::CloseEditor { .. }) => self.editor_intent(i),
            Intent::EditSettings(s) => {
                let renamed = s.pilot_name != self.settings.pilot_name;
                let to_eyes = s.input == PilotKind::Eye && self.settings.input != PilotKind::Eye;
                self.settings = *s;
                if renamed {
                    self.reload_profile();
                }
                if to_eyes {
                    self.start_eye_menus();
                }
                self.save_settings();
                self.settings_changed = true;
            }
            Intent::TypePilotName(name) => {
                if name != self.settings.pilot_name {
                    self.settings.pilot_name = name;
                    self.reload_profile();
                }
            }
            Intent::OpenCalibration { redo } => self.open_calibration(redo),
            Intent::SaveCalibration => self.save_calibration(),
            Intent::CloseCalibration => {
                if matches!(self.screens.current(), Screen::Calibration(_)) {
                    self.eye.end_calibration();
                    self.screens.home();
                }
            }
            Intent::SetRedo(a) => {
                if let Some(c) = self.screens.current_mut().calibration_mut() {
                    c.redo = a;
                }
            }
            Intent::ToggleControls | Intent::ToggleGamepadSetup => {
                if let Screen::Menu(m) = self.screens.current_mut() {
                    let flag = match intent {
                        Intent::ToggleControls => &mut m.show_controls,
                        _ => &mut m.show_gamepad,
                    };
                    *flag = !*flag;
                }
            }
            Intent::SetAnswer { question, value } => {
                if let Screen::Study(form) = self.screens.current_mut() {
                    match question {
                        Question::Tlx(k) if k < form.tlx.len() => form.tlx[k] = value,
                        Question::Ueq(i) if i < form.ueq.len() => form.ueq[i] = value,
                        _ => {}
                    }
                }
            }
            Intent::StudyAttempt(kind, iface) => self.start_study_attempt(kind, iface),
            Intent::SubmitAnswers(iface) => self.submit_answers(iface),
            Intent::PracticeDone(iface) => {
                if let Some(Err(e)) = self.study.as_mut().map(|r| r.finish_practice(iface)) {
                    self.show_problem(e.to_string());
                }
            }
            Intent::WriteStudyReport => match self.study.as_mut().map(StudyRun::write_report) {
                Some(Ok(out)) => self.toast(format!("report written to {}", out.display())),
                Some(Err(e)) => self.show_problem(e.to_string()),
                None => {}
            },
        }
    }

    /// The file of the pilot's eye profile: `--profile`, else the pilot's in the data folder.
    pub(super) fn profile_path(&self) -> PathBuf {
        profile_path(&self.opts, &self.data, &self.settings.pilot_name)
    }

    /// Loads the profile of the pilot now named (after a rename: the eyes fly, and a
    /// calibration merges into, that pilot's profile, not the previous one's). A `--profile`
    /// file stays in use whatever the name.
    fn reload_profile(&mut self) {
        if self.opts.profile.is_some() {
            return;
        }
        let path = self.profile_path();
        if let Some(e) = self.eye.reload_profile(&path) {
            self.toast(format!("eye profile not loaded: {e}"));
        }
    }

    /// Saves the settings, except in a scripted run on the user's own folders.
    pub(super) fn save_settings(&mut self) {
        if self.opts.data_dir.is_none() && self.opts.exit_after_laps.is_some() {
            return; // a scripted run leaves the user's settings alone
        }
        if let Err(e) = self.settings.save(&self.data.settings_file) {
            self.show_problem(format!("settings not saved: {e}"));
        }
    }

    /// Submits the study screen's questionnaires about `iface`; a fresh form after.
    fn submit_answers(&mut self, iface: crate::study::Interface) {
        let (Some(run), Screen::Study(form)) = (self.study.as_mut(), self.screens.current_mut())
        else {
            return;
        };
        match run.submit(iface, form.tlx, form.ueq) {
            Ok(()) => {
                *form = Default::default();
                self.toast("answers saved");
            }
            Err(e) => self.show_problem(e.to_string()),
        }
    }
}

/// The question before a calibration is closed unsaved.
pub(super) const UNSAVED_CALIBRATION: &str = "Close without saving? This calibration is lost.";

/// The eye profile's file for `pilot`: `--profile`, else the pilot's in the data folder.
fn profile_path(opts: &PlayOptions, data: &DataDir, pilot: &str) -> PathBuf {
    opts.profile
        .clone()
        .unwrap_or_else(|| data.profile_file(pilot))
}
