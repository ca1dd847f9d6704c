//! The main menu: track, input, flight mode, camera, laps, pilot and display settings; Race,
//! Calibrate eyes, the key table, the gamepad setup, Quit; the pilot's best laps and every
//! attempt on the track, each with a watch button.

use super::super::intent::Intent;
use super::super::records;
use super::super::screen::MenuState;
use super::widgets::{best_lap_line, nav_button, panel};
use super::{GameView, gamepad_setup};
use crate::control::FlightMode;
use crate::input::{EyeConfirm, KEY_HELP};
use crate::pilot::PilotKind;
use crate::render::CameraKind;
use crate::settings::Settings;
use crate::track::Track;
use egui::{Align2, Color32, RichText};

/// Draws the menu.
pub fn view(ctx: &egui::Context, game: &GameView, state: &MenuState, out: &mut Vec<Intent>) {
    egui::Window::new("GazeRace")
        .anchor(Align2::CENTER_CENTER, [0.0, 0.0])
        .title_bar(false)
        .collapsible(false)
        .resizable(false)
        .frame(panel())
        .show(ctx, |ui| {
            ui.heading(RichText::new("GazeRace").size(30.0).strong());
            ui.label("Race seven gates with your eyes — or a gamepad, or the keyboard.");
            ui.separator();
            let mut edit = game.settings.clone();
            let mut commit = false;
            egui::Grid::new("menu")
                .num_columns(2)
                .spacing([16.0, 8.0])
                .show(ui, |ui| {
                    track_row(ui, game, out);
                    ui.label("Input");
                    ui.vertical(|ui| input_choices(ui, game, &mut edit));
                    ui.end_row();
                    commit |= settings_rows(ui, game, &mut edit);
                });
            ui.separator();
            ui.horizontal(|ui| {
                let can = game.tracks.selected().is_some()
                    && (game.settings.input != PilotKind::Eye || game.eye.calibrated);
                let race = ui.add_enabled(
                    can,
                    egui::Button::new(RichText::new("Race").size(20.0).strong()),
                );
                if game.nav.item(ui, &race, true, false) {
                    out.push(Intent::StartRace(game.settings.input.clone()));
                }
                if nav_button(ui, game, "Calibrate eyes", false) {
                    out.push(Intent::OpenCalibration { redo: None });
                }
                let r = ui.selectable_label(state.show_controls, "Controls");
                if game.nav.item(ui, &r, false, false) {
                    out.push(Intent::ToggleControls);
                }
                let r = ui.selectable_label(state.show_gamepad, "Gamepad setup");
                if game.nav.item(ui, &r, false, false) {
                    out.push(Intent::ToggleGamepadSetup);
                }
                if nav_button(ui, game, "New track", false) {
                    out.push(Intent::OpenEditor {
                        edit_selected: false,
                    });
                }
                if game.tracks.selected().is_some() && nav_button(ui, game, "Edit track", false) {
                    out.push(Intent::OpenEditor {
                        edit_selected: true,
                    });
                }
                if nav_button(ui, game, "Quit", false) {
                    out.push(Intent::ask("Quit GazeRace?", Intent::Quit));
                }
            });
            if game.nav.enabled {
                ui.label(
                    RichText::new(match game.settings.hands_free.confirm {
                        EyeConfirm::Raise => "eyes: look up / down / left / right to move the ring, hold raise to choose, hold far-left to go back",
                        EyeConfirm::Dwell => "eyes: look up / down / left / right to move the ring, rest on an item to choose, hold far-left to go back",
                    })
                    .weak(),
                );
            }
            if state.show_controls {
                controls(ui);
            }
            if state.show_gamepad {
                gamepad_setup::view(ui, &mut edit.gamepad, &mut edit.acro, game.pad.sticks);
            }
            edited(game.settings, edit, commit, out);
            if let Some(track) = game.tracks.selected() {
                ui.separator();
                recordings(ui, game, track, out);
            }
            ui.label(
                RichText::new(format!("recordings: {}", game.data.recordings.display()))
                    .weak()
                    .small(),
            );
        });
}

/// Pushes what the widgets changed in `edit`: the settings (saved) when anything but the name
/// changed or the name field let go (`commit`), else the name as typed so far.
fn edited(current: &Settings, edit: Settings, commit: bool, out: &mut Vec<Intent>) {
    let renamed = edit.pilot_name != current.pilot_name;
    let same_but_name = Settings {
        pilot_name: current.pilot_name.clone(),
        ..edit.clone()
    } == *current;
    if commit || !same_but_name {
        out.push(Intent::EditSettings(Box::new(edit)));
    } else if renamed {
        out.push(Intent::TypePilotName(edit.pilot_name));
    }
}

fn track_row(ui: &mut egui::Ui, game: &GameView, out: &mut Vec<Intent>) {
    let tracks = game.tracks.entries();
    let selected = game.tracks.selected_index();
    ui.label("Track");
    let current = tracks
        .get(selected)
        .map(|t| track_label(&t.path, t.loaded.as_ref().ok()))
        .unwrap_or_else(|| "no tracks found".into());
    ui.horizontal(|ui| {
        // < > step through the tracks: what the eyes use (the list needs a pointer).
        let n = tracks.len();
        if n > 1 && nav_button(ui, game, " < ", false) {
            out.push(Intent::SelectTrack((selected + n - 1) % n));
        }
        egui::ComboBox::from_id_salt("track")
            .selected_text(current)
            .width(260.0)
            .show_ui(ui, |ui| {
                for (i, t) in tracks.iter().enumerate() {
                    let label = track_label(&t.path, t.loaded.as_ref().ok());
                    if ui.selectable_label(i == selected, label).clicked() {
                        out.push(Intent::SelectTrack(i));
                    }
                }
            });
        if n > 1 && nav_button(ui, game, " > ", false) {
            out.push(Intent::SelectTrack((selected + 1) % n));
        }
    });
    ui.end_row();
    if let Some(Err(e)) = tracks.get(selected).map(|t| &t.loaded) {
        ui.label("");
        ui.label(
            RichText::new(e.to_string())
                .color(Color32::LIGHT_RED)
                .monospace(),
        );
        ui.end_row();
    }
}

/// The live pilots to choose from, each with a note on its device.
fn input_choices(ui: &mut egui::Ui, game: &GameView, edit: &mut Settings) {
    for kind in PilotKind::MENU {
        let note = match kind {
            PilotKind::Keyboard => "Mode 2 on W/A/S/D and the arrows".to_string(),
            PilotKind::Gamepad => match &game.pad.name {
                Some(n) => n.clone(),
                None => game
                    .pad
                    .unavailable
                    .map(str::to_owned)
                    .unwrap_or_else(|| "no gamepad connected: plug one in".into()),
            },
            PilotKind::Eye => {
                let eye = &game.eye;
                let source = match (eye.error, eye.first_camera) {
                    (Some(e), _) => e.to_string(),
                    (None, Some((i, n))) => format!("camera {i}: {n}"),
                    (None, None) if eye.running => "eye input running".into(),
                    (None, None) => "no camera found (or give --gaze-input)".into(),
                };
                let cal = if eye.calibrated {
                    "calibrated"
                } else {
                    "not calibrated yet"
                };
                format!("{source}; {cal}")
            }
            PilotKind::StickBot => "watch the simulated gamepad pilot".into(),
            PilotKind::GazeBot => "watch the simulated eye-control pilot".into(),
            PilotKind::Replay(_) | PilotKind::EyeBot => continue,
        };
        ui.horizontal(|ui| {
            let chosen = edit.input == kind;
            if ui.radio(chosen, kind.name()).clicked() {
                edit.input = kind;
            }
            ui.label(RichText::new(note).weak());
        });
    }
}

/// Flight mode, camera, FPV camera, laps, pilot and display; true when the name field let go.
fn settings_rows(ui: &mut egui::Ui, game: &GameView, edit: &mut Settings) -> bool {
    ui.label("Flight mode");
    ui.horizontal(|ui| {
        for (m, label) in [
            (FlightMode::PositionHold, "position hold (the paper's)"),
            (FlightMode::Angle, "angle"),
            (FlightMode::Acro, "acro (rates: gamepad setup)"),
        ] {
            nav_radio(ui, game, &mut edit.flight_mode, m, label);
        }
    });
    ui.end_row();

    ui.label("Camera");
    ui.horizontal(|ui| {
        for c in [CameraKind::Fpv, CameraKind::Chase, CameraKind::Top] {
            nav_radio(ui, game, &mut edit.camera, c, c.label());
        }
    });
    ui.end_row();

    ui.label("Eye menus");
    ui.horizontal(|ui| {
        let hf = &mut edit.hands_free;
        nav_radio(
            ui,
            game,
            &mut hf.confirm,
            EyeConfirm::Raise,
            "confirm: hold raise",
        );
        nav_radio(
            ui,
            game,
            &mut hf.confirm,
            EyeConfirm::Dwell,
            format!("confirm: dwell {:.1} s", hf.dwell_s),
        );
        if hf.confirm == EyeConfirm::Dwell {
            ui.add(
                egui::Slider::new(&mut hf.dwell_s, 0.5..=4.0)
                    .clamping(egui::SliderClamping::Edits)
                    .text("s"),
            );
        }
    });
    ui.end_row();

    ui.label("FPV camera");
    ui.horizontal(|ui| {
        let cs = &mut edit.camera_settings;
        ui.add(egui::Slider::new(&mut cs.fpv_uptilt_deg, 0.0..=50.0).text("up-tilt °"));
        ui.add(egui::Slider::new(&mut cs.fpv_fov_deg, 60.0..=150.0).text("FOV °"));
    });
    ui.end_row();

    ui.label("Laps");
    ui.horizontal(|ui| {
        if nav_button(ui, game, "−", false) {
            edit.laps = edit.laps.saturating_sub(1).max(1);
        }
        ui.add(egui::Slider::new(&mut edit.laps, 1..=10));
        if nav_button(ui, game, "+", false) {
            edit.laps = (edit.laps + 1).min(10);
        }
    });
    ui.end_row();

    ui.label("Pilot");
    let name_done = ui.text_edit_singleline(&mut edit.pilot_name).lost_focus();
    ui.end_row();

    ui.label("Display");
    ui.horizontal(|ui| {
        ui.checkbox(&mut edit.vsync, "vsync");
        ui.checkbox(&mut edit.show_ghost, "ghost of my best lap");
        ui.label(RichText::new(format!("{:.0} frames/s", game.fps)).weak());
    });
    ui.end_row();
    name_done
}

/// A radio button the eyes can reach: activating it picks `value`.
fn nav_radio<T: PartialEq>(
    ui: &mut egui::Ui,
    game: &GameView,
    current: &mut T,
    value: T,
    label: impl Into<egui::WidgetText>,
) {
    let resp = ui.radio(*current == value, label);
    if game.nav.item(ui, &resp, false, false) {
        *current = value;
    }
}

fn track_label(path: &std::path::Path, track: Option<&Track>) -> String {
    match track {
        Some(t) => format!("{} ({})", t.name, path.display()),
        None => format!("{} (broken)", path.display()),
    }
}

/// The key table and the gamepad's defaults (the menu's Controls panel, the pause menu).
pub fn controls(ui: &mut egui::Ui) {
    egui::Grid::new("keys").num_columns(2).show(ui, |ui| {
        for (k, what) in KEY_HELP {
            ui.label(RichText::new(k).monospace().strong());
            ui.label(what);
            ui.end_row();
        }
        ui.label(RichText::new("Gamepad").strong());
        ui.label("Mode 2: left stick throttle + yaw, right stick pitch + roll; A arm, Start pause, Back restart, Y camera");
        ui.end_row();
    });
}

fn recordings(ui: &mut egui::Ui, game: &GameView, track: &Track, out: &mut Vec<Intent>) {
    let pilot = &game.settings.pilot_name;
    let best = records::best_laps(game.data, &track.name, pilot, 5);
    ui.label(RichText::new(format!("Best laps of {pilot} on {}", track.name)).strong());
    if best.is_empty() {
        ui.label(RichText::new("none yet").weak());
    }
    for (i, b) in best.iter().enumerate() {
        ui.horizontal(|ui| {
            ui.label(best_lap_line(i + 1, b));
            match records::replay_problem(&b.dir.join("replay.json")) {
                None => {
                    let watch = ui.small_button("watch");
                    if game.nav.item(ui, &watch, false, false) {
                        out.push(Intent::Watch(b.dir.clone()));
                    }
                }
                Some(why) => {
                    ui.label(RichText::new("replay unreadable").weak())
                        .on_hover_text(why);
                }
            }
        });
    }
    let listing = records::listing(game.data, &track.name);
    let recent = &listing.attempts;
    if !recent.is_empty() {
        ui.collapsing(
            format!("All attempts on this track ({})", recent.len()),
            |ui| {
                egui::ScrollArea::vertical()
                    .max_height(160.0)
                    .show(ui, |ui| {
                        for (dir, r, problem) in recent.iter().take(50) {
                            ui.horizontal(|ui| {
                                let t = r
                                    .laps
                                    .first()
                                    .map(|l| format!("{:.2} s", l.time_s))
                                    .unwrap_or_else(|| "—".into());
                                ui.label(format!(
                                    "{}  {}  {}  {:?}  {t}",
                                    r.started_utc, r.pilot, r.input, r.end
                                ));
                                match problem {
                                    None => {
                                        if ui.small_button("watch").clicked() {
                                            out.push(Intent::Watch(dir.clone()));
                                        }
                                    }
                                    // A replay that does not load is not offered to watch.
                                    Some(why) => {
                                        ui.label(
                                            RichText::new("replay unreadable")
                                                .color(Color32::from_rgb(230, 150, 90)),
                                        )
                                        .on_hover_text(why);
                                    }
                                }
                            });
                        }
                    });
            },
        );
    }
    if !listing.broken.is_empty() {
        ui.collapsing(
            RichText::new(format!(
                "{} recording folder(s) could not be read",
                listing.broken.len()
            ))
            .color(Color32::from_rgb(230, 150, 90)),
            |ui| {
                for (dir, why) in &listing.broken {
                    ui.label(format!("{}: {why}", dir.display()));
                }
            },
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_typed_name_is_used_at_once_and_saved_when_the_field_lets_go() {
        let now = Settings::default();
        let mut out = Vec::new();
        let typed = Settings {
            pilot_name: "An".into(),
            ..now.clone()
        };
        edited(&now, typed.clone(), false, &mut out);
        assert_eq!(out, [Intent::TypePilotName("An".into())]);
        out.clear();
        edited(&typed, typed.clone(), true, &mut out);
        assert_eq!(out, [Intent::EditSettings(Box::new(typed.clone()))]);
        out.clear();
        edited(&now, now.clone(), false, &mut out);
        assert!(out.is_empty(), "nothing changed");
        let laps = Settings {
            laps: 3,
            ..now.clone()
        };
        edited(&now, laps.clone(), false, &mut out);
        assert_eq!(out, [Intent::EditSettings(Box::new(laps))]);
    }
}
