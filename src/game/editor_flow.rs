//! The track editor's flow: opening it on a new or the selected track, applying its intents
//! (edits, undo and redo, selection), the live `track check` of the track as it stands,
//! saving it into the tracks folder (asking before replacing another file), flying it unsaved
//! ("fly it now") and coming back to it after the race, and leaving it (asking before
//! unsaved changes are thrown away).

use super::app::App;
use super::intent::Intent;
use super::screen::{EditorCheck, EditorView, Screen};
use crate::plan::{bot_problems, shortest_path};
use crate::track::edit::{EditError, TrackEditor, problem_item};
use crate::track::{Track, check_track};
use std::path::PathBuf;

/// During a drag the check runs at most this often, s (the planners take a few ms each).
const CHECK_DURING_DRAG_S: f64 = 0.25;

/// The editor's track being raced unsaved, and the editor waiting for it.
pub(super) struct Trial {
    /// The track as it stood.
    pub track: Track,
    /// Where its recordings say it came from.
    pub path: PathBuf,
    /// The editor, back on screen when the race is left.
    pub editor: Box<EditorView>,
}

impl App {
    /// Opens the editor: on the menu's selected track (when it loaded), or on a new one.
    pub(super) fn open_editor(&mut self, edit_selected: bool) {
        if !matches!(self.screens.current(), Screen::Menu(_)) {
            return;
        }
        let selected = self
            .tracks
            .selected()
            .cloned()
            .zip(self.tracks.selected_path().map(|p| p.to_owned()));
        let view = match (edit_selected, selected) {
            (true, Some((track, path))) => {
                let name = path
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "track".into());
                EditorView::new(TrackEditor::open(track, &path), name)
            }
            (true, None) => {
                self.toast("the selected track did not load: fix its file, or make a new one");
                return;
            }
            (false, _) => {
                let name = (1..)
                    .map(|n| format!("track-{n}"))
                    .find(|n| !self.opts.tracks_dir.join(format!("{n}.ron")).exists())
                    .expect("a free name");
                EditorView::new(TrackEditor::new_track(&name), name)
            }
        };
        self.screens.show(Screen::Editor(Box::new(view)));
    }

    /// Acts on an editor intent (others are not passed here).
    pub(super) fn editor_intent(&mut self, intent: Intent) {
        if let Intent::CloseEditor { discard } = intent {
            return self.close_editor(discard);
        }
        if let Intent::EditorFly = intent {
            return self.fly_editor_track();
        }
        if let Intent::EditorSave { replace } = intent {
            return self.save_editor_track(replace);
        }
        let Some(view) = self.screens.current_mut().editor_mut() else {
            return;
        };
        let refused = match intent {
            Intent::Edit(op) => view.editor.apply(op).err(),
            Intent::EditorDragEnd => {
                view.editor.end_drag();
                None
            }
            Intent::EditorSelect(item) => {
                view.editor.end_drag();
                view.selected = item;
                None
            }
            Intent::EditorUndo => {
                view.editor.undo();
                None
            }
            Intent::EditorRedo => {
                view.editor.redo();
                None
            }
            Intent::EditorSaveName(name) => {
                view.save_name = name;
                None
            }
            _ => None,
        };
        // A selection past the end (after a delete or an undo) picks nothing.
        let t = view.editor.track();
        view.selected = view
            .selected
            .filter(|&i| crate::track::edit::item_center(t, i).is_some());
        if let Some(e) = refused {
            self.toast(e.to_string());
        }
    }

    /// Runs `track check` (and the planner's shortest path) on the editor's track when it
    /// changed since the last check.
    pub(super) fn refresh_editor_check(&mut self) {
        let span = self.airframe.span_m();
        let now = self.now_s();
        let Some(view) = self.screens.current_mut().editor_mut() else {
            return;
        };
        if !view.check_is_stale()
            || (view.editor.is_dragging() && now - view.checked_at_s < CHECK_DURING_DRAG_S)
        {
            return;
        }
        view.check = check_of(view.editor.track(), &self.airframe, span);
        view.checked_at_s = now;
    }

    /// Saves the editor's track as `tracks/NAME.ron`, asking before it replaces another file;
    /// the menu offers (and selects) it from then on, and the file's hot reload keeps working.
    fn save_editor_track(&mut self, replace: bool) {
        let dir = self.opts.tracks_dir.clone();
        let span = self.airframe.span_m();
        let Some(view) = self.screens.current_mut().editor_mut() else {
            return;
        };
        let structural = check_track(view.editor.track(), span);
        if let Some(p) = structural.first() {
            let msg = format!("not saved: it would not load ({p})");
            return self.toast(msg);
        }
        let errors = view.check.problems.iter().filter(|p| !p.2).count();
        let path = match TrackEditor::file_for(&dir, &view.save_name) {
            Ok(p) => p,
            Err(e) => return self.toast(e.to_string()),
        };
        match view.editor.save(&path, replace) {
            Ok(()) => {
                let track = view.editor.track().clone();
                let i = self.tracks.saved(&path, track.clone(), &self.airframe);
                if let Some(t) = self.tracks.select(i, &self.airframe) {
                    self.scene_track = Some(t);
                }
                self.toast(if errors == 0 {
                    format!("saved: {}", path.display())
                } else {
                    format!(
                        "saved: {} — with {errors} error(s) the bots cannot fly it yet",
                        path.display()
                    )
                });
            }
            Err(EditError::Exists(p)) => self.apply(Intent::ask(
                format!("{} exists. Replace it?", p.display()),
                Intent::EditorSave { replace: true },
            )),
            Err(e) => self.show_problem(format!("not saved: {e}")),
        }
    }

    /// Races the editor's track as it stands with the chosen input, then comes back to the
    /// editor when the race is left.
    fn fly_editor_track(&mut self) {
        let Some(view) = self.screens.current_mut().editor_mut() else {
            return;
        };
        if view.check_is_stale() || view.check.has_errors() {
            return self.toast("fix the errors first: the bots' check must pass to fly it");
        }
        // Recorded under a name of its own: its laps are not the saved track's.
        let mut track = view.editor.track().clone();
        track.name = format!("{} (editor trial)", track.name);
        let path = view
            .editor
            .path()
            .map(|p| p.to_owned())
            .unwrap_or_else(|| PathBuf::from(format!("{} (unsaved)", view.save_name)));
        let Screen::Editor(editor) = self.screens.home() else {
            return;
        };
        self.trial = Some(Trial {
            track: track.clone(),
            path,
            editor,
        });
        self.scene_track = Some(track);
        let kind = self.settings.input.clone();
        self.start_race(kind); // back to the editor if it could not start: the toast says why
    }

    /// Writes an editor's unsaved changes next to the recordings when the game closes with
    /// the editor open (or waiting for a trial race): nothing made is lost. Returns the file.
    pub(super) fn keep_unsaved_track(&mut self) -> Option<PathBuf> {
        let view = match (self.screens.current_mut().editor_mut(), &self.trial) {
            (Some(v), _) => v,
            (None, Some(t)) => &*t.editor,
            (None, None) => return None,
        };
        if !view.editor.is_dirty() {
            return None;
        }
        let dir = self
            .data
            .recordings
            .parent()
            .map(|d| d.join("unsaved-tracks"))
            .unwrap_or_else(|| PathBuf::from("unsaved-tracks"));
        let stamp = crate::files::utc_stamp(std::time::SystemTime::now()).replace([' ', ':'], "-");
        let path = dir.join(format!("{}-{stamp}.ron", view.save_name));
        let mut copy = view.editor.clone();
        match copy.save(&path, false) {
            Ok(()) => {
                eprintln!(
                    "gazerace: the editor's unsaved track is kept in {}",
                    path.display()
                );
                Some(path)
            }
            Err(e) => {
                eprintln!("gazerace: the editor's unsaved track could not be kept: {e}");
                None
            }
        }
    }

    /// Back to the editor after a trial race (if one was flown).
    pub(super) fn end_trial(&mut self) {
        if let Some(t) = self.trial.take() {
            self.screens.show(Screen::Editor(t.editor));
            self.scene_track = self.tracks.selected().cloned();
        }
    }

    /// Leaves the editor for the menu, asking first when there are unsaved changes.
    fn close_editor(&mut self, discard: bool) {
        let Some(view) = self.screens.current_mut().editor_mut() else {
            return;
        };
        if view.editor.is_dirty() && !discard {
            return self.apply(Intent::ask(
                "Leave the editor? The changes since the last save are lost.",
                Intent::CloseEditor { discard: true },
            ));
        }
        self.screens.home();
    }
}

/// `track check` of `track`: the structure first; when it is sound, the bots' planner (errors
/// and warnings) and the shortest flyable path.
pub(super) fn check_of(
    track: &Track,
    airframe: &crate::airframe::Airframe,
    span: f32,
) -> EditorCheck {
    let mut check = EditorCheck {
        of: Some(track.clone()),
        ..EditorCheck::default()
    };
    let structural = check_track(track, span);
    if !structural.is_empty() {
        check.problems = structural
            .iter()
            .map(|p| (problem_item(p, track), p.to_string(), p.is_warning()))
            .collect();
        return check;
    }
    check.problems = bot_problems(track, airframe)
        .into_iter()
        .map(|(who, p)| (problem_item(&p, track), format!("{who}{p}"), p.is_warning()))
        .collect();
    if !check.has_errors() {
        let sp = shortest_path(track, airframe);
        check.path = sp
            .line
            .paths
            .iter()
            .flat_map(|p| p.points.iter().copied())
            .collect();
    }
    check
}
