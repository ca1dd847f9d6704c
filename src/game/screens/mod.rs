//! The egui views, one file per screen. Every view is a function of what it may read — the
//! game as a [`GameView`] and its screen's state — that pushes what the person asked for as
//! [`Intent`]s; none changes the game. Widgets that need somewhere to write (sliders, text
//! fields, radio buttons) edit a local copy and push an intent with the new value when it
//! differs.
//!
//! - [`menu`] (with [`gamepad_setup`]) — track, input, settings, recordings.
//! - [`calibration`] — the eye calibration: target dot, preview, gauges, hints, quality report.
//! - [`flight`] — the race HUD and the eye panel, the countdown and the take-off hint.
//! - [`paused`] and [`results`] — over a race.
//! - [`study`] — the study screen and its questionnaires.
//! - [`widgets`] — what they share.

pub mod calibration;
pub mod editor;
pub mod flight;
pub mod gamepad_setup;
pub mod menu;
pub mod paused;
pub mod results;
pub mod study;
pub mod widgets;

use super::eye_input::EyeStatus;
use super::intent::{Confirm, Intent};
use super::nav::NavFrame;
use super::notices::Notices;
use super::screen::Screen;
use super::study_run::StudyRun;
use super::tracks::Tracks;
use crate::control::Sticks;
use crate::files::DataDir;
use crate::pilot::PilotKind;
use crate::settings::Settings;

/// The game as the screens see it: read-only, for one frame.
pub struct GameView<'a> {
    /// The focus ring the eyes move (off without the eye input): every button a person may
    /// need goes through [`NavFrame::item`].
    pub nav: &'a NavFrame,
    /// The yes / no question on show, drawn over the screen.
    pub confirm: Option<&'a Confirm>,
    /// The settings.
    pub settings: &'a Settings,
    /// The tracks and the selection.
    pub tracks: &'a Tracks,
    /// The data folders (recordings, profiles).
    pub data: &'a DataDir,
    /// Frames per second, smoothed.
    pub fps: f64,
    /// The game's wall clock, s since it opened (the calibration's clock).
    pub now_s: f64,
    /// The gamepad.
    pub pad: PadStatus<'a>,
    /// Eye input.
    pub eye: EyeStatus<'a>,
    /// The study run, in a study.
    pub study: Option<&'a StudyRun>,
    /// Toasts and the banner.
    pub notices: &'a Notices,
    /// The camera picture uploaded for this frame, and its size in px.
    pub picture: Option<(egui::TextureId, egui::Vec2)>,
}

/// What the screens show about the gamepad.
#[derive(Debug, Clone)]
pub struct PadStatus<'a> {
    /// The active pad's name, when one is connected.
    pub name: Option<String>,
    /// Why gamepads are unavailable, when they are.
    pub unavailable: Option<&'a str>,
    /// The active pad's sticks through the mapping, when one is connected.
    pub sticks: Option<Sticks>,
}

/// Draws the screen on show (and the notices over it) and pushes what the person asked for.
pub fn show(ctx: &egui::Context, game: &GameView, screen: &Screen, out: &mut Vec<Intent>) {
    match screen {
        Screen::Menu(menu) => menu::view(ctx, game, menu, out),
        Screen::Calibration(cal) => calibration::view(ctx, game, cal, out),
        Screen::Race(race) => {
            flight::view(ctx, game, race);
            if race.pilot == PilotKind::Eye {
                flight::eye_panel(ctx, game);
            }
            if race.over() {
                results::view(ctx, game, race, out);
            } else if race.paused {
                paused::view(ctx, game, out);
            }
        }
        Screen::Study(form) => study::view(ctx, game, form, out),
        Screen::Editor(ed) => editor::view(ctx, game, ed, out),
    }
    if let Some(c) = game.confirm {
        widgets::question(ctx, game, c, out);
    }
    widgets::notices(ctx, game.notices);
}
