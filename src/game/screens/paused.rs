//! The pause menu over a race: Resume, Restart, Back to menu, and the key table.

use super::super::intent::Intent;
use super::GameView;
use super::menu::controls;
use super::widgets::{nav_button, panel};
use egui::Align2;

/// Draws the pause menu.
pub fn view(ctx: &egui::Context, game: &GameView, out: &mut Vec<Intent>) {
    egui::Window::new("Paused")
        .anchor(Align2::CENTER_CENTER, [0.0, 0.0])
        .collapsible(false)
        .resizable(false)
        .frame(panel())
        .show(ctx, |ui| {
            ui.heading("Paused");
            if nav_button(ui, game, "Resume (Esc)", true) {
                out.push(Intent::Resume);
            }
            if nav_button(ui, game, "Restart (R)", false) {
                out.push(Intent::NextAttempt);
            }
            if nav_button(ui, game, "Back to menu", false) {
                out.push(Intent::BackToMenu);
            }
            ui.separator();
            controls(ui);
        });
}
