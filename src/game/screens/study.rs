//! The study screen: who is flying, the order and progress per interface, and the
//! participant's next step (practice, a counted flight, the NASA-TLX and UEQ questionnaires,
//! or the report).

use super::super::intent::{Intent, Question};
use super::super::screen::StudyView;
use super::super::study_run::StudyAttempt;
use super::GameView;
use super::widgets::{nav_button, panel};
use crate::study::questionnaire::{TLX_SCALES, UEQ_ITEMS};
use crate::study::{Interface, NextStep};
use egui::{Align2, RichText};

/// Draws the study screen (nothing outside a study).
pub fn view(ctx: &egui::Context, game: &GameView, form: &StudyView, out: &mut Vec<Intent>) {
    let Some(run) = game.study else {
        return;
    };
    let cfg = &run.study.config;
    let Some(p) = run.record() else {
        return;
    };
    let step = p.next_step(cfg);
    egui::Window::new("Study")
        .anchor(Align2::CENTER_CENTER, [0.0, 0.0])
        .collapsible(false)
        .resizable(false)
        .frame(panel())
        .show(ctx, |ui| {
            ui.heading(RichText::new(format!("{} — participant {}", cfg.name, p.id)).strong());
            ui.label(format!(
                "order: {} then {}; {} flights each, best {} kept",
                p.order[0].label(),
                p.order[1].label(),
                cfg.flights_per_interface,
                cfg.keep_best
            ));
            for iface in p.order {
                let fam = p.familiarised(iface);
                ui.label(format!(
                    "{}: practice {:.0}/{:.0} min, flights {}/{}, questionnaires {}",
                    iface.label(),
                    fam / 60.0,
                    cfg.familiarisation_s / 60.0,
                    p.flights_with(iface).len(),
                    cfg.flights_per_interface,
                    if p.answers_for(iface).is_some() {
                        "done"
                    } else {
                        "to do"
                    }
                ));
            }
            ui.separator();
            match step {
                NextStep::Familiarise(iface) => {
                    ui.label(
                        RichText::new(format!(
                            "Practice with the {}",
                            iface.label().to_lowercase()
                        ))
                        .size(20.0),
                    );
                    if iface == Interface::Eye && !game.eye.calibrated {
                        ui.label("calibrate first:");
                        if nav_button(ui, game, "Calibrate eyes", true) {
                            out.push(Intent::OpenCalibration { redo: None });
                        }
                    }
                    ui.horizontal(|ui| {
                        if nav_button(ui, game, "Practice flight", game.eye.calibrated) {
                            out.push(Intent::StudyAttempt(StudyAttempt::Practice, iface));
                        }
                        if nav_button(ui, game, "Practice is done", false) {
                            out.push(Intent::ask(
                                format!(
                                    "Practice with the {} is done? It cannot be undone.",
                                    iface.label().to_lowercase()
                                ),
                                Intent::PracticeDone(iface),
                            ));
                        }
                    });
                }
                NextStep::Fly(iface, k) => {
                    let redo = p
                        .interrupted
                        .iter()
                        .rev()
                        .find(|f| f.interface == iface && f.index == k);
                    ui.label(
                        RichText::new(format!(
                            "Flight {k} of {} with the {}{}",
                            cfg.flights_per_interface,
                            iface.label().to_lowercase(),
                            if redo.is_some() { " (again)" } else { "" }
                        ))
                        .size(20.0),
                    );
                    if let Some(f) = redo {
                        ui.label(
                            RichText::new(format!(
                                "this flight was interrupted after {:.0} s (kept in {}): it is flown again and only the redo counts",
                                f.flown_s,
                                f.recording.display()
                            ))
                            .color(egui::Color32::from_rgb(230, 150, 90)),
                        );
                    }
                    if nav_button(ui, game, RichText::new("Fly").strong().size(18.0), true) {
                        out.push(Intent::StudyAttempt(StudyAttempt::Flight, iface));
                    }
                }
                NextStep::Questionnaires(iface) => questionnaires(ui, game, form, iface, out),
                NextStep::Done => {
                    ui.label(RichText::new("All done — thank you!").size(20.0));
                    if nav_button(ui, game, "Write the report", true) {
                        out.push(Intent::WriteStudyReport);
                    }
                    if let Some(r) = &run.report {
                        ui.label(format!("report: {}", r.display()));
                    }
                }
            }
            if nav_button(ui, game, "Quit", false) {
                out.push(Intent::ask("Quit the study for now?", Intent::Quit));
            }
        });
}

/// The NASA-TLX sliders and the UEQ scales about `iface`, and Submit.
fn questionnaires(
    ui: &mut egui::Ui,
    game: &GameView,
    form: &StudyView,
    iface: Interface,
    out: &mut Vec<Intent>,
) {
    ui.label(RichText::new(format!("About the {}", iface.label().to_lowercase())).size(20.0));
    egui::ScrollArea::vertical()
        .max_height(420.0)
        .show(ui, |ui| {
            ui.label(RichText::new("NASA-TLX: how much…").strong());
            for (k, name) in TLX_SCALES.iter().enumerate() {
                let ends = if k == 3 {
                    "perfect … failure"
                } else {
                    "very low … very high"
                };
                ui.horizontal(|ui| {
                    ui.label(format!("{name:>16}"));
                    let mut v = form.tlx[k];
                    // − and + for the eyes (the slider needs a pointer).
                    if nav_button(ui, game, "−", k == 0) {
                        v = v.saturating_sub(1);
                    }
                    ui.add(egui::Slider::new(&mut v, 0..=20).show_value(false));
                    if nav_button(ui, game, "+", false) {
                        v = (v + 1).min(20);
                    }
                    if v != form.tlx[k] {
                        out.push(Intent::SetAnswer {
                            question: Question::Tlx(k),
                            value: v,
                        });
                    }
                    ui.label(RichText::new(format!("{} ({ends})", v as u32 * 5)).weak());
                });
            }
            ui.separator();
            ui.label(RichText::new("UEQ: pick the point between each pair that fits").strong());
            egui::Grid::new("ueq").num_columns(9).show(ui, |ui| {
                for (i, (left, right)) in UEQ_ITEMS.iter().enumerate() {
                    ui.label(*left);
                    for v in 1..=7u8 {
                        let r = ui.radio(form.ueq[i] == v, "");
                        if game.nav.item(ui, &r, false, false) && form.ueq[i] != v {
                            out.push(Intent::SetAnswer {
                                question: Question::Ueq(i),
                                value: v,
                            });
                        }
                    }
                    ui.label(*right);
                    ui.end_row();
                }
            });
        });
    if nav_button(ui, game, RichText::new("Submit").strong(), false) {
        out.push(Intent::ask(
            "Submit these answers? They cannot be changed after.",
            Intent::SubmitAnswers(iface),
        ));
    }
}
