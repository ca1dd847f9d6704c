//! Which screen is on, as a value that owns that screen's state: the menu, the eye calibration,
//! an attempt (its countdown, flight, pause and results told apart by the session's stage and
//! the paused flag), or the study screen. [`Screens`] is the small state machine that switches
//! between them and keeps what a screen wants back when it returns (the menu's open panels,
//! the calibration's redo pick). No egui here: the views in `screens` draw these.

use super::records::BestLap;
use super::session::{Session, Stage};
use super::study_run::StudyAttempt;
use crate::control::{GazeAction, Sticks};
use crate::gaze::{Calibration, CalibrationStep, Features, Profile};
use crate::input::LiveControls;
use crate::pilot::PilotKind;
use crate::render::CameraKind;
use crate::study::Interface;
use crate::track::Track;
use crate::track::edit::{Item, TrackEditor};
use glam::Vec3;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// The screen on show, with its state.
pub enum Screen {
    /// The main menu.
    Menu(MenuState),
    /// The eye calibration (over the menu's backdrop).
    Calibration(Box<CalibrationView>),
    /// An attempt: countdown, flight, paused, results.
    Race(Box<RaceView>),
    /// The study screen: what the participant does next, and the questionnaires.
    Study(StudyView),
    /// The track editor.
    Editor(Box<EditorView>),
}

impl Screen {
    /// The attempt on screen, if one is.
    pub fn race(&self) -> Option<&RaceView> {
        match self {
            Screen::Race(r) => Some(r),
            _ => None,
        }
    }

    /// The attempt on screen, to change it.
    pub fn race_mut(&mut self) -> Option<&mut RaceView> {
        match self {
            Screen::Race(r) => Some(r),
            _ => None,
        }
    }

    /// The editor on screen, to change it.
    pub fn editor_mut(&mut self) -> Option<&mut EditorView> {
        match self {
            Screen::Editor(e) => Some(e),
            _ => None,
        }
    }

    /// The calibration on screen, to feed it.
    pub fn calibration_mut(&mut self) -> Option<&mut CalibrationView> {
        match self {
            Screen::Calibration(c) => Some(c),
            _ => None,
        }
    }
}

/// The menu's own state: which of its panels are open.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MenuState {
    /// The key table is shown.
    pub show_controls: bool,
    /// The gamepad setup is shown.
    pub show_gamepad: bool,
}

/// The study screen's own state: the questionnaire answers being filled in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StudyView {
    /// NASA-TLX answers, 0..=20 per scale.
    pub tlx: [u8; 6],
    /// UEQ answers, 1..=7 per item.
    pub ueq: [u8; 26],
}

impl Default for StudyView {
    /// Every scale in its middle.
    fn default() -> Self {
        Self {
            tlx: [10; 6],
            ueq: [4; 26],
        }
    }
}

/// The track editor's state: the track being edited with its history, the selection, the
/// name it is saved under, and the live check of the track as it stands.
pub struct EditorView {
    /// The track and its undo / redo.
    pub editor: TrackEditor,
    /// The item picked, if any.
    pub selected: Option<Item>,
    /// The file name (stem) it is saved under in the tracks folder.
    pub save_name: String,
    /// What `track check` says about the track as it stands, and its shortest flyable path.
    pub check: EditorCheck,
    /// When the check last ran, s (the game's clock): during a drag at most a few times a
    /// second.
    pub checked_at_s: f64,
}

/// `track check` on the editor's track: problems (on their item where they have one) and the
/// shortest flyable path, for the track it was computed on.
#[derive(Debug, Clone, Default)]
pub struct EditorCheck {
    /// The track these results are for.
    pub of: Option<Track>,
    /// Each problem: its item, its text, and whether it is only a warning.
    pub problems: Vec<(Option<Item>, String, bool)>,
    /// The shortest flyable path (empty while there are errors), m.
    pub path: Vec<Vec3>,
}

impl EditorCheck {
    /// True when the check found errors (not only warnings).
    pub fn has_errors(&self) -> bool {
        self.problems.iter().any(|(_, _, warning)| !warning)
    }
}

impl EditorView {
    /// An editor on `editor`, saved under `save_name`.
    pub fn new(editor: TrackEditor, save_name: String) -> Self {
        Self {
            editor,
            selected: None,
            save_name,
            check: EditorCheck::default(),
            checked_at_s: f64::NEG_INFINITY,
        }
    }

    /// True when the check is of an older version of the track.
    pub fn check_is_stale(&self) -> bool {
        self.check.of.as_ref() != Some(self.editor.track())
    }
}

/// The in-game calibration: the procedure, its result and the redo pick.
pub struct CalibrationView {
    /// The procedure.
    pub cal: Calibration,
    /// Its time origin, s (the game's wall clock).
    pub started_s: f64,
    /// The result, once done (shown with its quality report until saved).
    pub result: Option<Profile>,
    /// Showing the live recognised action with the saved profile.
    pub test_mode: bool,
    /// The gaze link reads with the result already (for the eyes to work the report).
    pub previewed: bool,
    /// The action the redo button calibrates again, once picked.
    pub redo: Option<GazeAction>,
}

impl CalibrationView {
    /// The procedure `cal` starting at `started_s`, the redo pick as it was left.
    pub fn new(cal: Calibration, started_s: f64, redo: Option<GazeAction>) -> Self {
        Self {
            cal,
            started_s,
            result: None,
            test_mode: false,
            previewed: false,
            redo,
        }
    }

    /// Where the procedure is at `now_s`.
    pub fn step(&self, now_s: f64) -> CalibrationStep {
        self.cal.step(now_s - self.started_s)
    }

    /// Feeds one frame's features seen at `now_s`; when the last action is captured the
    /// result is `user`'s profile. Frames after that are ignored.
    pub fn feed(&mut self, now_s: f64, features: Option<&Features>, user: &str) {
        if self.result.is_none()
            && self.cal.feed(now_s - self.started_s, features) == CalibrationStep::Done
        {
            self.result = self.cal.profile(user);
        }
    }
}

/// An attempt on screen.
pub struct RaceView {
    /// The attempt.
    pub session: Session,
    /// Its track's file.
    pub track_path: PathBuf,
    /// Who flies it, as it was started (a replay: `Replay(<attempt>/replay.json)`).
    pub pilot: PilotKind,
    /// The person's sticks and arm press, for a keyboard or gamepad pilot.
    pub controls: Option<LiveControls>,
    /// The arm button was pressed since the last frame.
    pub arm_pressed: bool,
    /// The pilot's best lap on this track, to fly against (positions, m).
    pub ghost: Vec<Vec3>,
    /// The camera on show.
    pub camera: CameraKind,
    /// The pause menu is open (the sim waits).
    pub paused: bool,
    /// When the attempt started (wall clock).
    pub started: SystemTime,
    /// Where the attempt was recorded, once it was.
    pub saved: Option<PathBuf>,
    /// The attempt's folder, made when it started (none for a replay, or when it could not be
    /// made: the attempt is then saved in a new folder at its end). It is saved there.
    pub folder: Option<PathBuf>,
    /// The journal in that folder, written as the attempt flies (none once a write failed:
    /// the attempt is still saved at its end).
    pub journal: Option<crate::race::Journal>,
    /// The pilot's best laps on this track, refreshed when the attempt ends.
    pub best: Vec<BestLap>,
    /// In a study: what this attempt is (a counted flight or practice) with which interface.
    pub study: Option<(StudyAttempt, Interface)>,
}

impl RaceView {
    /// True once the attempt finished or crashed (the results are on show).
    pub fn over(&self) -> bool {
        matches!(self.session.stage(), Stage::Finished | Stage::Crashed(_))
    }

    /// The attempt folder this is a replay of, if it is one.
    pub fn replay_of(&self) -> Option<&Path> {
        match &self.pilot {
            PilotKind::Replay(file) => file.parent(),
            _ => None,
        }
    }

    /// The folder whose replay the results offer: this attempt's recording, or the one this
    /// replays.
    pub fn watchable(&self) -> Option<PathBuf> {
        self.saved
            .clone()
            .or_else(|| self.replay_of().map(Path::to_owned))
    }

    /// Takes the arm press of this frame: `true` only while racing (a press during the
    /// countdown or after the end does nothing).
    pub fn take_arm_press(&mut self) -> bool {
        std::mem::take(&mut self.arm_pressed) && self.session.is_racing()
    }

    /// Gives this frame's sticks and arm press to a keyboard or gamepad pilot.
    pub fn hand_over(&mut self, sticks: Sticks) {
        let arm = self.take_arm_press();
        if let Some(c) = &self.controls {
            c.set_sticks(sticks);
            if arm {
                c.press_arm();
            }
        }
    }
}

/// What screens leave behind to find again: the menu's panels and the calibration's redo pick.
#[derive(Debug, Clone, Copy, Default)]
struct Parked {
    menu: MenuState,
    redo: Option<GazeAction>,
}

/// The screen on show and what the others left behind.
pub struct Screens {
    current: Screen,
    parked: Parked,
    study: bool,
}

impl Screens {
    /// Starts at home: the study screen in a study, else the menu.
    pub fn new(study: bool) -> Self {
        let parked = Parked::default();
        Self {
            current: home(study, parked),
            parked,
            study,
        }
    }

    /// The screen on show.
    pub fn current(&self) -> &Screen {
        &self.current
    }

    /// The screen on show, to change its state.
    pub fn current_mut(&mut self) -> &mut Screen {
        &mut self.current
    }

    /// Shows `next`, keeping what the screen it replaces wants back; returns that screen.
    pub fn show(&mut self, next: Screen) -> Screen {
        let old = std::mem::replace(&mut self.current, next);
        match &old {
            Screen::Menu(m) => self.parked.menu = *m,
            Screen::Calibration(c) => self.parked.redo = c.redo,
            Screen::Race(_) | Screen::Study(_) | Screen::Editor(_) => {}
        }
        old
    }

    /// Goes home (the study screen in a study, else the menu as it was left); returns the
    /// screen it replaces.
    pub fn home(&mut self) -> Screen {
        let next = home(self.study, self.parked);
        self.show(next)
    }

    /// The redo pick the calibration had when it was last on show.
    pub fn parked_redo(&self) -> Option<GazeAction> {
        match &self.current {
            Screen::Calibration(c) => c.redo,
            _ => self.parked.redo,
        }
    }
}

fn home(study: bool, parked: Parked) -> Screen {
    if study {
        Screen::Study(StudyView::default())
    } else {
        Screen::Menu(parked.menu)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tuning::CalibrationTuning;

    #[test]
    fn the_menu_comes_back_as_it_was_left_and_a_study_goes_home_to_its_screen() {
        let mut s = Screens::new(false);
        let Screen::Menu(m) = s.current_mut() else {
            panic!("starts at the menu")
        };
        m.show_controls = true;
        let cal = CalibrationView::new(Calibration::standard(), 0.0, None);
        assert!(matches!(
            s.show(Screen::Calibration(Box::new(cal))),
            Screen::Menu(_)
        ));
        if let Some(c) = s.current_mut().calibration_mut() {
            c.redo = Some(GazeAction::Wide);
        }
        assert!(matches!(s.home(), Screen::Calibration(_)));
        let Screen::Menu(m) = s.current() else {
            panic!("home is the menu")
        };
        assert!(m.show_controls && !m.show_gamepad, "panels as left");
        assert_eq!(
            s.parked_redo(),
            Some(GazeAction::Wide),
            "the redo pick kept"
        );

        let mut study = Screens::new(true);
        assert!(matches!(study.current(), Screen::Study(_)));
        study.show(Screen::Menu(MenuState::default()));
        study.home();
        assert!(matches!(study.current(), Screen::Study(v) if *v == StudyView::default()));
    }

    #[test]
    fn a_calibration_is_done_after_its_last_capture_and_ignores_later_frames() {
        let f = Features {
            r_horizontal: 0.5,
            r_vertical: 0.5,
            horizontal: 0.5,
            vertical: 0.0,
            eye_gaze: None,
            openness: 0.3,
            brow: 0.5,
            head_yaw: 0.0,
            head_pitch: 0.0,
            head_roll: 0.0,
            face_scale_px: 100.0,
            landmarks: Default::default(),
        };
        let timing = CalibrationTuning {
            settle_s: 0.5,
            frames_per_action: 3,
        };
        let mut c = CalibrationView::new(
            Calibration::of(Some(GazeAction::Center), timing),
            10.0,
            None,
        );
        assert!(matches!(c.step(10.0), CalibrationStep::Settle { .. }));
        let mut t = 10.0;
        while c.result.is_none() && t < 20.0 {
            c.feed(t, Some(&f), "ana");
            t += 0.1;
        }
        let p = c.result.clone().expect("done");
        assert_eq!(p.user, "ana");
        c.feed(t, None, "bo");
        assert_eq!(c.result.as_ref().map(|p| p.user.as_str()), Some("ana"));
    }
}
