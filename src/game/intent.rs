//! What a person can ask the game for, as values: the screens return them, the keyboard and
//! the gamepad's buttons map onto them, and `App::apply` is the one place that acts on them.
//! An intent that does not fit the screen on show (camera on the menu, say) does nothing.

use super::study_run::StudyAttempt;
use crate::control::GazeAction;
use crate::input::UiAction;
use crate::pilot::PilotKind;
use crate::settings::Settings;
use crate::study::Interface;
use crate::track::edit::{EditOp, Item};
use std::path::PathBuf;

/// One thing a person asked for.
#[derive(Debug, Clone, PartialEq)]
pub enum Intent {
    /// Show this track (an index into the menu's list) and race on it next.
    SelectTrack(usize),
    /// Race the selected track with this live pilot (the menu's Race button).
    StartRace(PilotKind),
    /// Watch the replay of the attempt recorded in this folder.
    Watch(PathBuf),
    /// Record the attempt on screen and start the next one with the same pilot (the pause
    /// menu's and the results' buttons).
    NextAttempt,
    /// Record the attempt on screen and go back to the menu (or the study screen).
    BackToMenu,
    /// Leave the pause menu.
    Resume,
    /// Esc / P, the pad's pause button: pause or resume a race; on the results, back to the
    /// menu.
    TogglePause,
    /// Space, the pad's arm button: arm + take off, or land + disarm (counts while racing and
    /// not paused; for the eyes it is the safety pilot's button).
    ToggleArm,
    /// C, the pad's camera button: the next camera (FPV → chase → top), kept in the settings.
    NextCamera,
    /// R, the pad's restart button: like [`Intent::NextAttempt`] while an attempt is on screen.
    Restart,
    /// Record any attempt on screen and close the game.
    Quit,
    /// Replace the settings with these and save them (the menu's controls, the gamepad setup).
    EditSettings(Box<Settings>),
    /// The pilot's name as typed so far: used at once, saved with the next settings edit (the
    /// name field saves when it loses focus, through [`Intent::EditSettings`]).
    TypePilotName(String),
    /// Open the eye calibration: every action, or only `redo` into the existing profile.
    OpenCalibration {
        /// The one action to calibrate again, if not all.
        redo: Option<GazeAction>,
    },
    /// Save the finished calibration as the pilot's profile and switch to its test mode.
    SaveCalibration,
    /// Close the calibration screen.
    CloseCalibration,
    /// Pick the action the calibration screen's redo button calibrates again.
    SetRedo(Option<GazeAction>),
    /// Show or hide the menu's key table.
    ToggleControls,
    /// Show or hide the menu's gamepad setup.
    ToggleGamepadSetup,
    /// Start a study attempt: practice or a counted flight with this interface.
    StudyAttempt(StudyAttempt, Interface),
    /// Set one questionnaire answer on the study screen.
    SetAnswer {
        /// Which question.
        question: Question,
        /// The answer: 0..=20 on a NASA-TLX scale, 1..=7 on a UEQ item.
        value: u8,
    },
    /// Submit the questionnaires about this interface for the participant.
    SubmitAnswers(Interface),
    /// Mark practice with this interface as done (the experimenter's call).
    PracticeDone(Interface),
    /// Write the study's report into its folder.
    WriteStudyReport,
    /// Ask first: show `question` with No (focused) and Yes; Yes applies `then`. For whatever
    /// ends or overwrites something (quitting, replacing a profile, throwing a calibration
    /// away, submitting answers), so that it is never one eye action away.
    Ask {
        /// The question, e.g. "Replace your eye profile?".
        question: String,
        /// What Yes does.
        then: Box<Intent>,
    },
    /// The answer to the question on show: Yes applies its intent, No drops it.
    Answer(bool),
    /// The eyes' "back" (far-left held): no to a question, resume from the pause menu, the
    /// menu from the results, close the calibration.
    NavBack,
    /// Open the track editor on a new track, or on the selected track (`edit_selected`).
    OpenEditor {
        /// Edit the menu's selected track rather than start a new one.
        edit_selected: bool,
    },
    /// One change to the track in the editor.
    Edit(EditOp),
    /// The editor's mouse let go: the next move is a new undo step.
    EditorDragEnd,
    /// Pick an item in the editor (`None`: nothing).
    EditorSelect(Option<Item>),
    /// Undo the editor's last step.
    EditorUndo,
    /// Redo the editor's last undone step.
    EditorRedo,
    /// The file name (stem) the editor saves under, as typed.
    EditorSaveName(String),
    /// Save the editor's track as `tracks/NAME.ron`; an existing other file is replaced only
    /// with `replace` (the editor asks first).
    EditorSave {
        /// Replace a file that is there.
        replace: bool,
    },
    /// Race the editor's track as it stands (unsaved), then come back to the editor.
    EditorFly,
    /// Leave the editor (asking first when there are unsaved changes, unless `discard`).
    CloseEditor {
        /// Throw unsaved changes away without asking.
        discard: bool,
    },
}

impl Intent {
    /// `then`, after `question` is answered Yes.
    pub fn ask(question: impl Into<String>, then: Intent) -> Intent {
        Intent::Ask {
            question: question.into(),
            then: Box::new(then),
        }
    }
}

/// A question on show, asked by [`Intent::Ask`].
#[derive(Debug, Clone, PartialEq)]
pub struct Confirm {
    /// The question.
    pub question: String,
    /// What Yes does.
    pub then: Intent,
}

/// A question of the study's forms.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Question {
    /// A NASA-TLX scale, by its index in [`crate::study::questionnaire::TLX_SCALES`].
    Tlx(usize),
    /// A UEQ item, by its index in [`crate::study::questionnaire::UEQ_ITEMS`].
    Ueq(usize),
}

impl From<UiAction> for Intent {
    /// A key's or a gamepad button's intent: the two devices ask for the same things.
    fn from(a: UiAction) -> Self {
        match a {
            UiAction::ToggleArm => Intent::ToggleArm,
            UiAction::Pause => Intent::TogglePause,
            UiAction::Reset => Intent::Restart,
            UiAction::NextCamera => Intent::NextCamera,
        }
    }
}
