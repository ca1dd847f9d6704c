//! The calibration screen's flow: opening it (every action, or one to redo into the existing
//! profile; timed by `settings.tuning.calibration`) with the gaze link reading features only,
//! and saving its result as the pilot's profile before its test mode. A redo needs a profile
//! to go into: without one it is neither opened nor saved.

use super::app::App;
use super::problem::EyeProblem;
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
            Err(e) => self.toast(e.to_string()),
        }
    }

    /// Saves a finished calibration as the pilot's profile and switches to its test mode. A
    /// redo with no profile to go into is not saved (a toast says why) and the screen stays.
    pub(super) fn save_calibration(&mut self) {
        let Some(fresh) = self
            .screens
            .current_mut()
            .calibration_mut()
            .and_then(|v| v.result.clone())
        else {
            return;
        };
        let path = self.profile_path();
        let saved = self.eye.save_profile(fresh, &path);
        let in_use = !matches!(
            saved,
            Err(EyeProblem::NothingToRedo | EyeProblem::Unusable(_))
        );
        if let Some(view) = self.screens.current_mut().calibration_mut()
            && in_use
        {
            view.test_mode = true;
        }
        match saved {
            Ok(()) => self.toast(format!("profile saved: {}", path.display())),
            Err(e @ EyeProblem::NothingToRedo) => self.toast(e.to_string()),
            Err(e) => self.show_problem(e.to_string()),
        }
    }
}
