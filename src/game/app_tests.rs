//! [`App::apply`] and the screen it leads to, without a window: intents in, screens and
//! recordings out.

use super::app::App;
use super::intent::Intent;
use super::options::PlayOptions;
use super::records;
use super::screen::Screen;
use super::session::Stage;
use crate::control::{FlightPhase, GazeAction};
use crate::files::DataDir;
use crate::gaze::calibrate::{ActionStats, PROFILE_VERSION};
use crate::gaze::{Features, Profile};
use crate::pilot::PilotKind;
use std::path::PathBuf;

fn app(name: &str) -> (App, PathBuf) {
    let dir = std::env::temp_dir().join(format!("gazerace-app-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let opts = PlayOptions {
        track: Some("tracks/gazerace.ron".into()),
        data_dir: Some(dir.clone()),
        // Files instead of a camera: no camera is looked for.
        gaze_input: Some(dir.join("no-such-stream.json")),
        ..PlayOptions::default()
    };
    (App::new(opts), dir)
}

fn stage(app: &App) -> Option<Stage> {
    app.screen().race().map(|r| r.session.stage().clone())
}

fn toasts(app: &App) -> Vec<String> {
    app.notices.toasts().map(str::to_owned).collect()
}

#[test]
fn a_race_pauses_resumes_and_goes_home_recorded_with_the_menu_as_it_was_left() {
    let (mut app, dir) = app("race");
    assert!(matches!(app.screen(), Screen::Menu(m) if !m.show_controls));
    app.apply(Intent::ToggleControls);
    app.apply(Intent::NextCamera); // no race: nothing
    app.apply(Intent::StartRace(PilotKind::StickBot));
    assert!(matches!(stage(&app), Some(Stage::Countdown { .. })));
    for _ in 0..4 {
        app.update(1.0);
    }
    assert_eq!(stage(&app), Some(Stage::Racing));
    for _ in 0..40 {
        app.update(0.05);
    }
    let steps = |app: &App| app.screen().race().map(|r| r.session.steps()).unwrap();
    let flown = steps(&app);
    assert!(flown > 0);
    app.apply(Intent::TogglePause);
    app.update(0.5);
    assert_eq!(steps(&app), flown, "paused: the sim waits");
    app.apply(Intent::Resume);
    app.update(0.05);
    assert!(steps(&app) > flown);
    let camera = app.screen().race().unwrap().camera;
    app.apply(Intent::NextCamera);
    assert_eq!(app.settings().camera, camera.next(), "kept in the settings");

    app.apply(Intent::BackToMenu);
    assert!(
        matches!(app.screen(), Screen::Menu(m) if m.show_controls),
        "as left"
    );
    let attempts = records::attempts(&DataDir::at(&dir), "GazeRace");
    assert_eq!(attempts.len(), 1);
    assert_eq!(attempts[0].1.end, records::AttemptEnd::Abandoned);
    assert_eq!(attempts[0].1.input, "stick-bot");
}

#[test]
fn an_arm_press_counts_while_racing_only() {
    let (mut app, _) = app("arm");
    app.apply(Intent::StartRace(PilotKind::Keyboard));
    app.apply(Intent::ToggleArm); // during the countdown: ignored
    for _ in 0..4 {
        app.update(1.0);
    }
    app.update(0.1);
    let phase = |app: &App| app.screen().race().map(|r| r.session.phase()).unwrap();
    assert_eq!(
        phase(&app),
        FlightPhase::Disarmed,
        "the countdown's press did nothing"
    );
    app.apply(Intent::TogglePause);
    app.apply(Intent::ToggleArm); // paused: ignored
    app.apply(Intent::TogglePause);
    app.update(0.1);
    assert_eq!(phase(&app), FlightPhase::Disarmed);
    app.apply(Intent::ToggleArm);
    app.update(0.1);
    assert_eq!(phase(&app), FlightPhase::TakingOff);
}

#[test]
fn what_cannot_start_says_why_and_stays_home() {
    let (mut app, dir) = app("refused");
    app.apply(Intent::StartRace(PilotKind::Eye));
    assert!(matches!(app.screen(), Screen::Menu(_)));
    assert!(
        toasts(&app)
            .iter()
            .any(|t| t.starts_with("calibrate first"))
    );
    app.apply(Intent::Watch(dir.join("no-such-attempt")));
    assert!(matches!(app.screen(), Screen::Menu(_)));
    assert!(toasts(&app).iter().any(|t| t.starts_with("cannot replay")));
    app.apply(Intent::StartRace(PilotKind::Replay("x.json".into())));
    assert!(
        toasts(&app)
            .iter()
            .any(|t| t == "a replay is watched from the recordings")
    );
}

#[test]
fn a_finished_attempt_is_recorded_once_and_its_replay_watched() {
    let (mut app, dir) = app("replay");
    app.apply(Intent::StartRace(PilotKind::StickBot));
    let mut frames = 0;
    while !app.screen().race().is_some_and(|r| r.over()) && frames < 2000 {
        app.update(0.25);
        frames += 1;
    }
    let saved = app.screen().race().and_then(|r| r.saved.clone());
    let saved = saved.expect("recorded when it finished");
    app.apply(Intent::Watch(saved.clone()));
    let race = app.screen().race().expect("watching");
    assert_eq!(race.pilot, PilotKind::Replay(saved.join("replay.json")));
    assert_eq!(race.replay_of(), Some(saved.as_path()));
    app.apply(Intent::Quit);
    assert!(app.exit_requested());
    assert_eq!(
        records::attempts(&DataDir::at(&dir), "GazeRace").len(),
        1,
        "the finished attempt once, the replay never"
    );
}

#[test]
fn settings_edits_are_saved_and_a_typed_name_is_not_until_the_field_lets_go() {
    let (mut app, dir) = app("settings");
    let file = DataDir::at(&dir).settings_file;
    app.apply(Intent::TypePilotName("Ana".into()));
    assert_eq!(app.settings().pilot_name, "Ana");
    assert!(!file.exists());
    let mut s = app.settings().clone();
    s.laps = 3;
    app.apply(Intent::EditSettings(Box::new(s.clone())));
    assert!(app.take_settings_change());
    let (back, _) = crate::settings::Settings::load_or_default(&file);
    assert_eq!(back, s);
}

/// A profile of `actions` (all of them: a full calibration; fewer: a redo).
fn profile(actions: &[GazeAction]) -> Profile {
    Profile {
        landmarks: Default::default(),
        version: PROFILE_VERSION,
        user: "test".into(),
        features: Features::CLASSIFIER_NAMES.map(str::to_owned).to_vec(),
        actions: actions
            .iter()
            .enumerate()
            .map(|(i, &action)| ActionStats {
                action,
                mean: [i as f32 * 0.1, 0.0, 0.3, 0.5],
                sd: [0.02; 4],
                frames: 30,
                eye: None,
            })
            .collect(),
        neutral_head_rad: [0.0; 3],
        face_scale_px: 100.0,
    }
}

#[test]
fn a_redo_needs_a_profile_to_go_into_and_is_never_saved_without_one() {
    let (mut app, dir) = app("redo");
    app.apply(Intent::OpenCalibration {
        redo: Some(GazeAction::Left),
    });
    assert!(matches!(app.screen(), Screen::Menu(_)), "refused");
    assert!(
        toasts(&app)
            .iter()
            .any(|t| t.starts_with("a redo goes into"))
    );

    app.apply(Intent::OpenCalibration { redo: None });
    let view = app.screens.current_mut().calibration_mut().expect("open");
    view.result = Some(profile(&[GazeAction::Left]));
    app.apply(Intent::SaveCalibration);
    let file = DataDir::at(&dir).profile_file("pilot");
    assert!(!file.exists(), "a partial calibration is not saved alone");
    assert!(!app.eye.status().calibrated);
    assert!(matches!(app.screen(), Screen::Calibration(c) if !c.test_mode));

    let view = app.screens.current_mut().calibration_mut().unwrap();
    view.result = Some(profile(&GazeAction::ALL));
    app.apply(Intent::SaveCalibration);
    assert!(file.is_file() && app.eye.status().calibrated);
    assert!(matches!(app.screen(), Screen::Calibration(c) if c.test_mode));
}

#[test]
fn a_renamed_pilot_flies_their_own_profile() {
    let (mut app, dir) = app("rename");
    let data = DataDir::at(&dir);
    profile(&GazeAction::ALL)
        .save(&data.profile_file("Ana"))
        .unwrap();
    assert!(!app.eye.status().calibrated, "`pilot` has none");
    app.apply(Intent::TypePilotName("Ana".into()));
    assert!(app.eye.status().calibrated, "Ana's");
    let mut s = app.settings().clone();
    s.pilot_name = "Bob".into();
    app.apply(Intent::EditSettings(Box::new(s)));
    assert!(!app.eye.status().calibrated, "Bob has none");
    app.apply(Intent::StartRace(PilotKind::Eye));
    assert!(
        toasts(&app)
            .iter()
            .any(|t| t.starts_with("calibrate first"))
    );
}

#[test]
fn a_replay_of_another_airframe_says_so_and_only_live_inputs_are_kept() {
    let (mut app, dir) = app("mismatch");
    app.opts.input = Some(PilotKind::EyeBot);
    app.begin();
    assert_eq!(app.settings().input, PilotKind::Keyboard, "not kept");
    assert!(toasts(&app).iter().any(|t| t.contains("bench")));

    app.apply(Intent::StartRace(PilotKind::StickBot));
    for _ in 0..5 {
        app.update(1.0);
    }
    app.apply(Intent::BackToMenu);
    let (attempt, _) = records::attempts(&DataDir::at(&dir), "GazeRace")
        .into_iter()
        .next()
        .expect("recorded");
    let replay = attempt.join("replay.json");
    let text = std::fs::read_to_string(&replay).unwrap();
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap();
    json["airframe_hash"] = "0000000000000001".into();
    std::fs::write(&replay, json.to_string()).unwrap();
    app.apply(Intent::Watch(attempt));
    assert!(matches!(app.screen(), Screen::Menu(_)));
    assert!(
        toasts(&app)
            .iter()
            .any(|t| t == "this replay was flown with another airframe"),
        "{:?}",
        toasts(&app)
    );
}

#[test]
fn a_question_comes_before_what_it_guards_and_the_eyes_back_answers_no() {
    let (mut app, dir) = app("question");
    // Quit asks first; No (or the eyes' back) leaves the game running.
    app.apply(Intent::ask("Quit GazeRace?", Intent::Quit));
    assert_eq!(app.nav_screen(), Some(super::nav::NavScreen::Question));
    app.apply(Intent::Answer(false));
    assert!(!app.exit_requested());
    assert_eq!(app.nav_screen(), Some(super::nav::NavScreen::Menu));
    app.apply(Intent::ask("Quit GazeRace?", Intent::Quit));
    app.apply(Intent::NavBack);
    assert!(!app.exit_requested() && app.confirm.is_none());
    // Yes does it.
    app.apply(Intent::ask("Quit GazeRace?", Intent::Quit));
    app.apply(Intent::Answer(true));
    assert!(app.exit_requested());
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn the_eyes_back_leaves_the_results_for_the_menu_and_the_pause_for_the_race() {
    let (mut app, dir) = app("navback");
    app.apply(Intent::StartRace(PilotKind::StickBot));
    for _ in 0..4 {
        app.update(1.0);
    }
    app.apply(Intent::TogglePause);
    assert_eq!(app.nav_screen(), Some(super::nav::NavScreen::Paused));
    app.apply(Intent::NavBack);
    assert!(app.screen().race().is_some_and(|r| !r.paused));
    assert_eq!(app.nav_screen(), None, "flying: no ring");
    // Fly the lap out: the results, then back to the menu.
    for _ in 0..2000 {
        app.update(0.1);
        if app.screen().race().is_some_and(|r| r.over()) {
            break;
        }
    }
    assert_eq!(app.nav_screen(), Some(super::nav::NavScreen::Results));
    app.apply(Intent::NavBack);
    assert!(matches!(app.screen(), Screen::Menu(_)));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn the_editor_saves_into_the_tracks_folder_asks_before_replacing_or_losing_and_flies_a_trial() {
    use crate::track::edit::{EditOp, Item};
    let dir = std::env::temp_dir().join(format!("gazerace-app-{}-editor", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let tracks = dir.join("tracks");
    std::fs::create_dir_all(&tracks).unwrap();
    std::fs::copy("tracks/gazerace.ron", tracks.join("gazerace.ron")).unwrap();
    let mut app = App::new(PlayOptions {
        tracks_dir: tracks.clone(),
        data_dir: Some(dir.join("data")),
        gaze_input: Some(dir.join("no-such-stream.json")),
        ..PlayOptions::default()
    });
    app.settings.input = PilotKind::StickBot;
    app.apply(Intent::OpenEditor {
        edit_selected: false,
    });
    fn editor(app: &mut App) -> Option<&mut super::screen::EditorView> {
        app.screens.current_mut().editor_mut()
    }
    assert!(editor(&mut app).is_some());
    app.apply(Intent::Edit(EditOp::AddGate {
        at: [22.0, 5.0],
        heading_deg: 60.0,
    }));
    app.apply(Intent::Edit(EditOp::Move {
        item: Item::Gate(2),
        to: [22.0, 6.0, 2.0],
    }));
    app.apply(Intent::EditorDragEnd);
    app.update(0.01); // the live check
    let view = editor(&mut app).unwrap();
    assert_eq!(view.editor.track().gates.len(), 3);
    assert!(!view.check_is_stale());
    assert!(!view.check.has_errors(), "{:?}", view.check.problems);
    assert!(view.check.path.len() > 2, "the shortest path is drawn");
    // Leaving with unsaved changes asks first.
    app.apply(Intent::CloseEditor { discard: false });
    assert!(app.confirm.is_some());
    app.apply(Intent::Answer(false));
    assert!(editor(&mut app).is_some());
    // Saving under the name of another file asks first, and No leaves that file alone.
    app.apply(Intent::EditorSaveName("gazerace".into()));
    app.apply(Intent::EditorSave { replace: false });
    assert!(app.confirm.is_some(), "asks before replacing gazerace.ron");
    app.apply(Intent::Answer(false));
    let original = std::fs::read_to_string("tracks/gazerace.ron").unwrap();
    assert_eq!(
        std::fs::read_to_string(tracks.join("gazerace.ron")).unwrap(),
        original
    );
    app.apply(Intent::EditorSaveName("my-loop".into()));
    app.apply(Intent::EditorSave { replace: false });
    let saved = tracks.join("my-loop.ron");
    assert!(saved.is_file());
    assert!(!editor(&mut app).unwrap().editor.is_dirty());
    // The menu offers it, selected.
    assert_eq!(app.tracks.selected_path(), Some(saved.as_path()));
    // Fly it now: a race on the track as it stands, then back in the editor.
    app.apply(Intent::Edit(EditOp::Rename("my loop, changed".into())));
    app.update(0.01);
    app.apply(Intent::EditorFly);
    let race = app.screen().race().expect("a trial race");
    assert_eq!(
        race.session.run().track().name,
        "my loop, changed (editor trial)"
    );
    for _ in 0..4000 {
        app.update(0.1);
        if app.screen().race().is_some_and(|r| r.over()) {
            break;
        }
    }
    assert!(app.screen().race().is_some_and(|r| r.over()));
    app.apply(Intent::BackToMenu);
    let view = editor(&mut app).expect("back in the editor");
    assert!(view.editor.is_dirty(), "the unsaved change is still there");
    app.apply(Intent::CloseEditor { discard: false });
    app.apply(Intent::Answer(true));
    assert!(matches!(app.screen(), Screen::Menu(_)));
    let _ = std::fs::remove_dir_all(dir);
}
