//! The calibration screen's flow: opening it (every action, or one to redo into the existing
//! profile; timed by `settings.tuning.calibration`) with the gaze link reading features only,
//! and saving its result as the pilot's profile before its test mode.

use super::app::App;
use super::screen::{CalibrationView, Screen};
use crate::control::GazeAction;

impl App {
    /// Opens the calibration screen (`redo`: just that action, into the existing profile).
    pub(super) fn open_calibration(&mut self, redo: Option<GazeAction>) {
        if self.screens.current().race().is_some() {
            return; // an attempt on screen ends first
        }
        match self.eye.calibration(redo, self.settings.tuning) {
            Ok(cal) => {
                let view = CalibrationView::new(cal, self.now_s(), self.screens.parked_redo());
                self.screens.show(Screen::Calibration(Box::new(view)));
            }
            Err(msg) => self.toast(msg),
        }
    }

    /// Saves a finished calibration as the pilot's profile and switches to its test mode.
    pub(super) fn save_calibration(&mut self) {
        let Some(view) = self.screens.current_mut().calibration_mut() else {
            return;
        };
        let Some(fresh) = view.result.clone() else {
            return;
        };
        view.test_mode = true;
        let path = self
            .opts
            .profile
            .clone()
            .unwrap_or_else(|| self.data.profile_file(&self.settings.pilot_name));
        match self.eye.save_profile(fresh, &path) {
            Ok(()) => self.toast(format!("profile saved: {}", path.display())),
            Err(e) => self.show_problem(e),
        }
    }
}
