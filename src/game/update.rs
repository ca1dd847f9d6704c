//! One frame of the game without a window: the gamepads (their buttons become intents), the
//! watched track file, the eye link's messages, then the people's controls handed to the
//! attempt's pilot and the attempt advanced; and whether a scripted run is over.

use super::app::App;
use super::intent::Intent;
use super::options::GameError;
use super::records::{self, AttemptEnd};
use super::screens::widgets::{crash_text, event_text};
use super::session::Stage;
use crate::control::{GazeAction, Sticks};
use crate::input::GamepadEvent;
use crate::pilot::PilotKind;

impl App {
    /// One frame's input and simulation: the gamepads (their buttons as intents), the track
    /// file, the eye link; then the people's controls go to the attempt's pilot and the
    /// attempt advances by `dt_s` of wall time (× the time scale) unless it is paused.
    pub fn update(&mut self, dt_s: f64) {
        for ev in self.gamepads.poll(&self.settings.gamepad) {
            match ev {
                GamepadEvent::Connected(n) => self.toast(format!("gamepad connected: {n}")),
                GamepadEvent::Disconnected(n) => {
                    self.toast(format!("gamepad disconnected: {n}: holding position"))
                }
                GamepadEvent::Action(a) => self.apply(Intent::from(a)),
            }
        }
        self.poll_track_file();
        self.drain_eye();
        self.feed_nav();
        self.refresh_editor_check();
        let keyboard = self.keyboard.update(dt_s as f32, &self.settings.keyboard);
        let pad = self.gamepads.sticks(&self.settings.gamepad);
        let Some(race) = self.screens.current_mut().race_mut() else {
            return;
        };
        match race.pilot {
            PilotKind::Keyboard => race.hand_over(keyboard),
            // A pad that disappears centres the sticks: position hold.
            PilotKind::Gamepad => race.hand_over(pad.unwrap_or(Sticks::CENTER)),
            // The eyes fly; a gamepad can take over as safety pilot.
            PilotKind::Eye => {
                let arm = race.take_arm_press();
                self.eye.set_safety_pilot(pad, arm);
            }
            _ => race.arm_pressed = false,
        }
        if race.paused {
            return;
        }
        let before = race.session.stage().clone();
        let scale = self.opts.time_scale;
        let events = race.session.advance_at(
            dt_s * scale,
            std::time::Instant::now(),
            1.0 / scale.max(1e-6),
        );
        // The flight on the disk: every half second of sim time, at once at a race event.
        let mut journal_problem = None;
        if let Some(journal) = race.journal.as_mut() {
            let run = race.session.run();
            if let Err(e) = journal.update(run.commands(), run.steps(), !events.is_empty()) {
                journal_problem = Some(format!(
                    "the journal stopped (the attempt is still saved at its end): {e}"
                ));
                race.journal = None;
            }
        }
        let track = race.session.run().track();
        let said: Vec<String> = events.iter().filter_map(|e| event_text(e, track)).collect();
        let after = race.session.stage().clone();
        let track_name = track.name.clone();
        for msg in said {
            self.toast(msg);
        }
        if let Some(m) = journal_problem {
            self.show_problem(m);
        }
        if before != after {
            match &after {
                Stage::Finished => self.record(AttemptEnd::Finished),
                Stage::Crashed(reason) => {
                    self.toast(format!("crashed: {}", crash_text(reason)));
                    self.record(AttemptEnd::Crashed);
                }
                _ => {}
            }
            let best = records::best_laps(&self.data, &track_name, &self.settings.pilot_name, 5);
            if let Some(r) = self.screens.current_mut().race_mut() {
                r.best = best;
            }
        }
    }

    /// Whether a scripted run (`--exit-after-seconds`, `--exit-after-laps`) is over, and how.
    pub fn script_result(&self) -> Option<Result<(), GameError>> {
        if self.opts.exit_after_s.is_some_and(|s| self.now_s() >= s) {
            return Some(Ok(()));
        }
        let n = self.opts.exit_after_laps?;
        let race = self.screens.current().race()?;
        match race.session.stage() {
            Stage::Finished if race.session.laps_done() >= n as usize => Some(Ok(())),
            Stage::Finished => Some(Err(GameError::Script(format!(
                "the race ended with {} of {n} laps completed",
                race.session.laps_done()
            )))),
            Stage::Crashed(r) => Some(Err(GameError::Script(format!(
                "crashed: {}",
                crash_text(r)
            )))),
            _ => None,
        }
    }

    /// The eye link's messages: problems as toasts, features into an open calibration.
    pub(super) fn drain_eye(&mut self) {
        let now = self.now_s();
        let drained = self.eye.drain();
        for p in drained.problems {
            self.toast(p);
        }
        let mut unusable = false;
        if let Some(view) = self.screens.current_mut().calibration_mut() {
            for f in &drained.features {
                view.feed(now, f.as_ref(), &self.settings.pilot_name);
            }
            // The person is asked for the action on show (the virtual pilot does it), and to
            // look at the centre once done.
            self.eye
                .prompt(view.step(now).action().unwrap_or(GazeAction::Center));
            // Once done, the eyes work the report with the fresh result.
            if let Some(fresh) = &view.result
                && !view.previewed
            {
                view.previewed = true;
                unusable = !self.eye.preview_profile(fresh);
            }
        }
        // A first calibration that cannot classify leaves the eyes nothing to choose with on
        // its report: for a person with only their eyes it starts again by itself.
        if unusable && self.hands_free() && !self.eye.status().calibrated {
            self.toast("this calibration cannot tell the actions apart: once more");
            self.open_calibration(None);
        }
    }
}
