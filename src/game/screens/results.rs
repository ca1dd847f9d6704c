//! The results of a finished or crashed attempt: how it ended, the laps table, the trajectory
//! plot with the ghost, the best laps, where it was recorded, and Next attempt / Watch replay /
//! Menu.

use super::super::intent::Intent;
use super::super::screen::RaceView;
use super::super::session::Stage;
use super::GameView;
use super::widgets::{best_lap_line, crash_text, laps_table, nav_button, panel, trajectory_plot};
use egui::{Align2, RichText};

/// Draws the results of the attempt on screen, with Next attempt focused for the eyes.
pub fn view(ctx: &egui::Context, game: &GameView, race: &RaceView, out: &mut Vec<Intent>) {
    let run = race.session.run();
    let title = match race.session.stage() {
        Stage::Crashed(r) => format!("Crashed: {}", crash_text(r)),
        _ if race.replay_of().is_some() => "Replay finished".into(),
        _ => "Finished".into(),
    };
    egui::Window::new("Results")
        .anchor(Align2::CENTER_CENTER, [0.0, 40.0])
        .collapsible(false)
        .resizable(false)
        .frame(panel())
        .show(ctx, |ui| {
            ui.heading(RichText::new(title).strong());
            laps_table(ui, run.race().laps());
            trajectory_plot(ui, run.track(), race.session.trail(), &race.ghost);
            ui.label(RichText::new("Best laps").strong());
            for (i, b) in race.best.iter().enumerate() {
                ui.label(best_lap_line(i + 1, b));
            }
            if let Some(d) = &race.saved {
                ui.label(
                    RichText::new(format!("recorded in {}", d.display()))
                        .weak()
                        .small(),
                );
            }
            ui.horizontal(|ui| {
                if nav_button(ui, game, "Next attempt (R)", true) {
                    out.push(Intent::NextAttempt);
                }
                if let Some(d) = race.watchable()
                    && nav_button(ui, game, "Watch replay", false)
                {
                    out.push(Intent::Watch(d));
                }
                if nav_button(ui, game, "Menu (Esc)", false) {
                    out.push(Intent::BackToMenu);
                }
            });
        });
}
