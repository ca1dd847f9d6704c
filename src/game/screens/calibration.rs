//! The eye calibration screen: the target dot for each gaze action (full screen, above the
//! panel), the camera preview with the gauges and set-up hints, the step being captured, then
//! the quality report with Save, the redo pick, Done, and the test mode's live action.

use super::super::app::UNSAVED_CALIBRATION;
use super::super::eye_input::EyeStatus;
use super::super::intent::Intent;
use super::super::screen::CalibrationView;
use super::GameView;
use super::widgets::{gauges, nav_button, panel};
use crate::control::GazeAction;
use crate::gaze::{CalibrationStep, instruction};
use egui::{Align2, Color32, RichText, Vec2};

/// Height kept free for the calibration panel at the bottom of the screen, px.
const CALIBRATION_PANEL_PX: f32 = 300.0;

/// Draws the calibration screen.
pub fn view(ctx: &egui::Context, game: &GameView, cal: &CalibrationView, out: &mut Vec<Intent>) {
    let step = cal.step(game.now_s);
    let done = cal.result.is_some();
    if let Some(action) = step.action()
        && !done
        && let Some(t) = target(action)
    {
        target_dot(ctx, t, matches!(step, CalibrationStep::Capture { .. }));
    }
    egui::Window::new("Eye calibration")
        .anchor(Align2::CENTER_BOTTOM, [0.0, -20.0])
        .collapsible(false)
        .resizable(false)
        .frame(panel())
        .show(ctx, |ui| {
            ui.horizontal(|ui| {
                if let Some((id, size)) = game.picture {
                    ui.image((id, size * (150.0 / size.y.max(1.0))));
                }
                ui.vertical(|ui| {
                    if let Some((source, engine)) = game.eye.link {
                        ui.label(RichText::new(format!("{source} · {engine}")).weak().small());
                    }
                    if let Some(f) = &game.eye.features {
                        gauges(ui, f);
                    }
                    for h in setup_hints(&game.eye) {
                        ui.label(RichText::new(h).color(Color32::from_rgb(255, 190, 90)));
                    }
                });
            });
            ui.separator();
            if done {
                report(ui, game, cal, out);
                return;
            }
            match step {
                CalibrationStep::Settle { action, left_s } => {
                    ui.heading(RichText::new(action.name()).size(26.0).strong());
                    ui.label(instruction(action));
                    ui.label(format!("get ready… {:.1} s", left_s.max(0.0)));
                }
                CalibrationStep::Capture { action, got, of } => {
                    ui.heading(RichText::new(action.name()).size(26.0).strong());
                    ui.label(format!("{} — hold it", instruction(action)));
                    ui.add(
                        egui::ProgressBar::new(got as f32 / of.max(1) as f32)
                            .desired_width(360.0)
                            .show_percentage(),
                    );
                }
                _ => {}
            }
            if ui.button("Cancel").clicked() {
                out.push(Intent::CloseCalibration);
            }
        });
}

/// The dot to look at, grey while settling and yellow while capturing, on a dark screen.
fn target_dot(ctx: &egui::Context, t: Vec2, capturing: bool) {
    let rect = ctx.content_rect();
    let painter = ctx.layer_painter(egui::LayerId::new(
        egui::Order::Background,
        egui::Id::unique("target"),
    ));
    painter.rect_filled(rect, 0.0, Color32::from_rgb(16, 18, 24));
    // The dots live above the calibration panel at the bottom.
    let mut area = rect;
    area.max.y = (rect.max.y - CALIBRATION_PANEL_PX).max(rect.min.y + rect.height() * 0.4);
    let p = area.center() + Vec2::new(t.x * area.width() * 0.45, t.y * area.height() * 0.42);
    painter.circle_filled(
        p,
        14.0,
        if capturing {
            Color32::from_rgb(255, 210, 40)
        } else {
            Color32::GRAY
        },
    );
    painter.circle_filled(p, 4.0, Color32::BLACK);
}

/// The finished calibration: the test mode's live action, which pairs separate badly, and
/// Save profile / the redo pick / Redo / Done. Redo is offered once there is a saved profile
/// for the redone action to go into (in test mode, or a profile from before): offered before
/// the first save, it would throw away the calibration just done.
fn report(ui: &mut egui::Ui, game: &GameView, cal: &CalibrationView, out: &mut Vec<Intent>) {
    let Some(p) = &cal.result else { return };
    if cal.test_mode {
        let live = game.eye.action.map(|a| a.name()).unwrap_or("no face");
        ui.heading(RichText::new(format!("test: {live}")).size(28.0).strong());
        ui.label("Try each action: the one recognised shows above. Then race, or redo an action.");
    } else {
        ui.heading("Calibration done");
    }
    let conf = p.confusable();
    if conf.is_empty() {
        ui.label(RichText::new("every pair of actions separates well").color(Color32::LIGHT_GREEN));
    }
    for c in conf.iter().take(5) {
        ui.label(
            RichText::new(format!(
                "{} and {} are hard to tell apart ({:.1} sd)",
                c.pair.0.name(),
                c.pair.1.name(),
                c.separation
            ))
            .color(Color32::from_rgb(255, 190, 90)),
        );
    }
    ui.horizontal(|ui| {
        if !cal.test_mode {
            // Never chosen by dwell: it writes the profile.
            let save = ui.button(RichText::new("Save profile").strong());
            if game.nav.item(ui, &save, true, true) {
                // A whole new calibration replaces the profile there is: ask first.
                out.push(
                    if game.eye.calibrated && p.actions.len() == GazeAction::ALL.len() {
                        Intent::ask(
                            "Replace your eye profile with this calibration?",
                            Intent::SaveCalibration,
                        )
                    } else {
                        Intent::SaveCalibration
                    },
                );
            }
        }
        if cal.test_mode || game.eye.calibrated {
            redo_pick(ui, game, cal, out);
        }
        let done = ui.button("Done");
        if game.nav.item(ui, &done, cal.test_mode, false) {
            out.push(if cal.test_mode {
                Intent::CloseCalibration
            } else {
                Intent::ask(UNSAVED_CALIBRATION, Intent::CloseCalibration)
            });
        }
    });
    if game.nav.enabled {
        ui.label(
            RichText::new(if cal.test_mode {
                "eyes: hold far-left for 3 s to leave the test"
            } else {
                "eyes: look left / right to move, hold raise to choose"
            })
            .weak(),
        );
    }
}

/// The redo pick and its Redo button.
fn redo_pick(ui: &mut egui::Ui, game: &GameView, cal: &CalibrationView, out: &mut Vec<Intent>) {
    let mut pick = cal.redo;
    // < > step through the actions: what the eyes use (the list needs a pointer).
    let n = GazeAction::ALL.len();
    let at = pick.and_then(|a| GazeAction::ALL.iter().position(|&b| b == a));
    if nav_button(ui, game, " < ", false) {
        pick = Some(GazeAction::ALL[at.map_or(n - 1, |i| (i + n - 1) % n)]);
    }
    egui::ComboBox::from_id_salt("redo")
        .selected_text(pick.map(|a| a.name()).unwrap_or("pick an action"))
        .show_ui(ui, |ui| {
            for a in GazeAction::ALL {
                ui.selectable_value(&mut pick, Some(a), a.name());
            }
        });
    if nav_button(ui, game, " > ", false) {
        pick = Some(GazeAction::ALL[at.map_or(0, |i| (i + 1) % n)]);
    }
    if pick != cal.redo {
        out.push(Intent::SetRedo(pick));
    }
    if let Some(a) = pick
        && nav_button(ui, game, format!("Redo {}", a.name()), false)
    {
        out.push(Intent::OpenCalibration { redo: Some(a) });
    }
}

/// Where the calibration target sits (-1..1 across and up), for the gaze actions.
fn target(a: GazeAction) -> Option<Vec2> {
    Some(match a {
        GazeAction::Center => Vec2::ZERO,
        GazeAction::Up => Vec2::new(0.0, -0.8),
        GazeAction::Down => Vec2::new(0.0, 0.8),
        GazeAction::Left => Vec2::new(-0.45, 0.0),
        GazeAction::Right => Vec2::new(0.45, 0.0),
        GazeAction::FarLeft => Vec2::new(-0.95, 0.0),
        GazeAction::FarRight => Vec2::new(0.95, 0.0),
        _ => return None,
    })
}

/// Hints about the set-up from the latest features and picture (waiting for the camera until
/// a first message arrives).
fn setup_hints(eye: &EyeStatus) -> Vec<&'static str> {
    if !eye.heard {
        return vec!["waiting for the camera…"];
    }
    crate::gaze::setup_hints(eye.features.as_ref(), eye.mean_brightness)
        .into_iter()
        .map(|h| h.text())
        .collect()
}
