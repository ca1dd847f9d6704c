//! Hands-free operation's flow: which screen the focus ring is on, the eye action fed to it
//! each frame, the frame's ring handed to the screens and back, and the eyes' "back" on each
//! screen. The ring itself is [`super::nav`].

use super::app::{App, UNSAVED_CALIBRATION};
use super::intent::Intent;
use super::nav::{NavFrame, NavScreen};
use super::screen::Screen;
use crate::pilot::PilotKind;

impl App {
    /// True when the eyes work the screens: the eye input is chosen.
    pub fn hands_free(&self) -> bool {
        self.settings.input == PilotKind::Eye
    }

    /// Starts the gaze link for the menus (a toast says why when it cannot).
    pub(super) fn start_eye_menus(&mut self) {
        if let Err(e) = self.eye.ensure_link(self.settings.tuning) {
            self.toast(format!("eye input: {e}"));
        }
    }

    /// Which screen the focus ring is on (`None`: no ring, e.g. while flying or capturing).
    pub fn nav_screen(&self) -> Option<NavScreen> {
        if self.confirm.is_some() {
            return Some(NavScreen::Question);
        }
        match self.screens.current() {
            Screen::Menu(_) => Some(NavScreen::Menu),
            Screen::Calibration(c) if c.result.is_some() => Some(if c.test_mode {
                NavScreen::CalibrationTest
            } else {
                NavScreen::CalibrationReport
            }),
            Screen::Calibration(_) => None,
            Screen::Race(r) if r.over() => Some(NavScreen::Results),
            Screen::Race(r) if r.paused => Some(NavScreen::Paused),
            Screen::Race(_) => None,
            Screen::Study(_) => Some(NavScreen::Study),
            Screen::Editor(_) => Some(NavScreen::Editor),
        }
    }

    /// Feeds the focus ring this frame's eye action (with the eye input), and goes back when
    /// the eyes asked.
    pub(super) fn feed_nav(&mut self) {
        let screen = if self.hands_free() {
            self.nav_screen()
        } else {
            None
        };
        let action = self.eye.action();
        self.nav
            .feed(self.now_s(), screen, action, &self.settings.hands_free);
        if self.nav.take_request().cancel {
            self.apply(Intent::NavBack);
        }
    }

    /// This frame's focus ring for the screens (hand it back with [`App::end_nav_frame`]).
    pub fn nav_frame(&mut self) -> NavFrame {
        let on = self.hands_free();
        self.nav.frame(on)
    }

    /// Takes back the frame's ring with the items the screens drew.
    pub fn end_nav_frame(&mut self, frame: NavFrame) {
        self.nav.end_frame(frame);
    }

    /// The eyes' "back": no to a question, resume from the pause menu, the menu from the
    /// results, close the calibration (asking first when its result is not saved), close the
    /// menu's open panels.
    pub(super) fn nav_back(&mut self) {
        if self.confirm.take().is_some() {
            return;
        }
        match self.screens.current_mut() {
            Screen::Race(r) if r.over() => {
                self.leave_race();
                self.end_trial();
            }
            Screen::Race(r) if r.paused => r.paused = false,
            Screen::Race(_) => {}
            Screen::Calibration(c) => {
                let next = if c.result.is_some() && !c.test_mode {
                    Intent::ask(UNSAVED_CALIBRATION, Intent::CloseCalibration)
                } else {
                    Intent::CloseCalibration
                };
                self.apply(next);
            }
            Screen::Menu(m) => *m = Default::default(),
            Screen::Editor(_) => self.apply(Intent::CloseEditor { discard: false }),
            Screen::Study(_) => {}
        }
    }
}
