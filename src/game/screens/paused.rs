//! The pause menu over a race: Resume, Restart, Back to menu, and the key table.

use super::super::intent::Intent;
use super::menu::controls;
use super::widgets::panel;
use egui::Align2;

/// Draws the pause menu.
pub fn view(ctx: &egui::Context, out: &mut Vec<Intent>) {
    egui::Window::new("Paused")
        .anchor(Align2::CENTER_CENTER, [0.0, 0.0])
        .collapsible(false)
        .resizable(false)
        .frame(panel())
        .show(ctx, |ui| {
            ui.heading("Paused");
            if ui.button("Resume (Esc)").clicked() {
                out.push(Intent::Resume);
            }
            if ui.button("Restart (R)").clicked() {
                out.push(Intent::NextAttempt);
            }
            if ui.button("Back to menu").clicked() {
                out.push(Intent::BackToMenu);
            }
            ui.separator();
            controls(ui);
        });
}
