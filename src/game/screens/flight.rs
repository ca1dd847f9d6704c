//! The race HUD: lap, gates, speed, altitude, mode, phase, input, sticks and eye action with
//! the arrow to the next gate (top left); camera, frame rate and the study's progress (top
//! right); the countdown and the take-off hint (centre); and, when the eyes fly, the eye panel
//! (bottom right: camera picture, action, confidence, failsafe state, engine, latency).

use super::super::eye_input::EyeState;
use super::super::screen::RaceView;
use super::super::session::Stage;
use super::super::study_run::StudyAttempt;
use super::GameView;
use super::widgets::{fmt_time, panel};
use crate::control::{FlightMode, FlightPhase};
use crate::pilot::PilotKind;
use crate::scene::GateLook;
use egui::{Align2, Color32, FontId, Pos2, RichText, Stroke, Vec2};
use glam::Vec3;

/// Draws the HUD of the attempt on screen.
pub fn view(ctx: &egui::Context, game: &GameView, race: &RaceView) {
    left_panel(ctx, race);
    right_panel(ctx, game, race);
    centre_message(ctx, race);
}

fn left_panel(ctx: &egui::Context, race: &RaceView) {
    let run = race.session.run();
    let sim = run.sim();
    let state = sim.state();
    let track = run.track();
    let r = run.race();
    let lap_t = if r.started() && !r.finished() {
        sim.time_s() - r.lap_start_s()
    } else {
        r.laps().last().map(|l| l.time_s).unwrap_or(0.0)
    };
    let n = track.order.len();
    let passed = race
        .session
        .gate_looks()
        .iter()
        .filter(|l| **l == GateLook::Passed)
        .count();
    egui::Area::new(egui::Id::unique("hud"))
        .anchor(Align2::LEFT_TOP, [12.0, 12.0])
        .show(ctx, |ui| {
            ui.style_mut().wrap_mode = Some(egui::TextWrapMode::Extend);
            panel().show(ui, |ui| {
                let title = if race.replay_of().is_some() {
                    "REPLAY"
                } else {
                    "LAP"
                };
                ui.label(
                    RichText::new(format!(
                        "{title} {}/{}  {}",
                        r.current_lap().min(run.config().laps),
                        run.config().laps,
                        fmt_time(lap_t)
                    ))
                    .size(26.0)
                    .monospace()
                    .strong()
                    .color(Color32::WHITE),
                );
                ui.label(
                    RichText::new(format!(
                        "gates {}/{n}",
                        r.next_order_index().max(passed).min(n)
                    ))
                    .size(20.0)
                    .color(Color32::from_rgb(255, 220, 40)),
                );
                let speed = state.velocity.length();
                let line = |ui: &mut egui::Ui, k: &str, v: String| {
                    ui.horizontal(|ui| {
                        ui.label(RichText::new(k).color(Color32::GRAY).monospace());
                        ui.label(
                            RichText::new(v)
                                .color(Color32::WHITE)
                                .monospace()
                                .size(16.0),
                        );
                    });
                };
                line(ui, "speed   ", format!("{speed:5.2} m/s"));
                line(ui, "altitude", format!("{:5.2} m", state.height_m));
                line(
                    ui,
                    "mode    ",
                    match run.config().sim.flight_mode {
                        FlightMode::PositionHold => "position hold".into(),
                        FlightMode::Angle => "angle".into(),
                        FlightMode::Acro => "acro".into(),
                    },
                );
                line(ui, "phase   ", race.session.phase().name().into());
                line(ui, "input   ", race.pilot.name().into());
                let c = race.session.last_command();
                line(
                    ui,
                    "sticks  ",
                    format!(
                        "T{:+.2} Y{:+.2} P{:+.2} R{:+.2}",
                        c.sticks.throttle, c.sticks.yaw, c.sticks.pitch, c.sticks.roll
                    ),
                );
                line(
                    ui,
                    "eye     ",
                    c.action
                        .map(|a| a.name().to_string())
                        .unwrap_or_else(|| "—".into()),
                );
                if let Some(g) = r.next_gate() {
                    next_gate_arrow(ui, state.position, state.yaw(), track.gates[g].center());
                }
            });
        });
}

fn right_panel(ctx: &egui::Context, game: &GameView, race: &RaceView) {
    egui::Area::new(egui::Id::unique("hud-right"))
        .anchor(Align2::RIGHT_TOP, [-12.0, 12.0])
        .show(ctx, |ui| {
            ui.style_mut().wrap_mode = Some(egui::TextWrapMode::Extend);
            panel().show(ui, |ui| {
                ui.label(
                    RichText::new(format!(
                        "{} camera  ·  {:.0} fps",
                        race.camera.label(),
                        game.fps
                    ))
                    .color(Color32::WHITE),
                );
                if let Some(label) = study_label(game, race) {
                    ui.label(RichText::new(label).color(Color32::from_rgb(255, 220, 40)));
                }
                if let Some(status) = race.session.autopilot_status() {
                    let color = if race.session.autopilot_lost().is_some() {
                        Color32::from_rgb(255, 120, 90)
                    } else {
                        Color32::from_rgb(150, 210, 255)
                    };
                    ui.label(RichText::new(status).color(color));
                }
                ui.label(
                    RichText::new("C camera · Esc pause · R restart")
                        .color(Color32::GRAY)
                        .small(),
                );
            });
        });
}

/// Which study flight of how many this is, or the practice time against the study's.
fn study_label(game: &GameView, race: &RaceView) -> Option<String> {
    let ((kind, iface), run) = (race.study?, game.study?);
    Some(match kind {
        StudyAttempt::Flight => {
            let n = run
                .record()
                .map(|p| p.flights_with(iface).len() + 1)
                .unwrap_or(1);
            format!(
                "study: {} flight {n} of {}",
                iface.label(),
                run.study.config.flights_per_interface
            )
        }
        StudyAttempt::Practice => {
            let before = run.record().map(|p| p.familiarised(iface)).unwrap_or(0.0);
            let now = before
                + race
                    .started
                    .elapsed()
                    .map(|d| d.as_secs_f64())
                    .unwrap_or(0.0);
            let mmss = |t: f64| format!("{}:{:02}", (t / 60.0) as u32, (t % 60.0) as u32);
            format!(
                "study: practice {} of {}",
                mmss(now),
                mmss(run.study.config.familiarisation_s)
            )
        }
    })
}

/// The countdown's number, or the take-off hint for a person on the ground before the lap.
fn centre_message(ctx: &egui::Context, race: &RaceView) {
    let msg = match race.session.stage() {
        Stage::Countdown { left_s } => Some((format!("{}", left_s.ceil().max(1.0) as u32), 96.0)),
        Stage::Racing
            if race.pilot.is_human()
                && race.session.phase() == FlightPhase::Disarmed
                && !race.session.run().race().started() =>
        {
            Some((
                if race.pilot == PilotKind::Eye {
                    "raise your brows to take off".into()
                } else {
                    "press Space / A to take off".into()
                },
                30.0,
            ))
        }
        _ => None,
    };
    if let Some((text, size)) = msg {
        let rect = ctx.content_rect();
        let painter = ctx.layer_painter(egui::LayerId::new(
            egui::Order::Foreground,
            egui::Id::unique("centre"),
        ));
        painter.text(
            rect.center(),
            Align2::CENTER_CENTER,
            text,
            FontId::proportional(size),
            Color32::WHITE,
        );
    }
}

/// An arrow to the next gate, relative to the drone's heading (up = straight ahead), with its
/// distance and height difference.
fn next_gate_arrow(ui: &mut egui::Ui, pos: Vec3, yaw: f32, gate: Vec3) {
    let d = gate - pos;
    let bearing = d.y.atan2(d.x) - yaw; // CCW from ahead
    let (size, _) = ui.allocate_exact_size(Vec2::new(190.0, 64.0), egui::Sense::hover());
    let painter = ui.painter();
    let c = Pos2::new(size.left() + 32.0, size.center().y);
    painter.circle_stroke(c, 28.0, Stroke::new(1.5, Color32::GRAY));
    // Screen up is ahead; a CCW bearing (left) points left.
    let dir = Vec2::new(-bearing.sin(), -bearing.cos());
    let tip = c + dir * 24.0;
    let side = Vec2::new(-dir.y, dir.x);
    let yellow = Stroke::new(4.0, Color32::from_rgb(255, 220, 40));
    painter.line_segment([c - dir * 16.0, tip], yellow);
    painter.line_segment([tip, tip - dir * 10.0 + side * 8.0], yellow);
    painter.line_segment([tip, tip - dir * 10.0 - side * 8.0], yellow);
    painter.text(
        Pos2::new(size.left() + 70.0, size.center().y),
        Align2::LEFT_CENTER,
        format!(
            "next gate\n{:.1} m, {:+.1} m up",
            d.truncate().length(),
            d.z
        ),
        FontId::monospace(14.0),
        Color32::WHITE,
    );
}

/// The eye panel: camera picture, recognised action and confidence, why the eyes fly or not,
/// the engine, and the capture → command latency.
pub fn eye_panel(ctx: &egui::Context, game: &GameView) {
    let eye = &game.eye;
    egui::Area::new(egui::Id::unique("eye-hud"))
        .anchor(Align2::RIGHT_BOTTOM, [-12.0, -12.0])
        .show(ctx, |ui| {
            ui.style_mut().wrap_mode = Some(egui::TextWrapMode::Extend);
            panel().show(ui, |ui| {
                if let Some((id, size)) = game.picture {
                    ui.image((id, size * 0.75));
                }
                let (action, conf) = if eye.heard {
                    (
                        eye.action.map(|a| a.name()).unwrap_or("no face"),
                        eye.confidence,
                    )
                } else {
                    ("—", 0.0)
                };
                ui.label(
                    RichText::new(format!("eye: {action}"))
                        .size(22.0)
                        .strong()
                        .color(Color32::WHITE),
                );
                ui.add(
                    egui::ProgressBar::new(conf)
                        .desired_width(180.0)
                        .text(format!("confidence {conf:.2}")),
                );
                let (state, color) = match eye.state {
                    EyeState::Flying => ("eye control", Color32::LIGHT_GREEN),
                    EyeState::NoFace => ("no face: holding", Color32::from_rgb(255, 190, 90)),
                    EyeState::Landing => ("no face: landing", Color32::LIGHT_RED),
                    EyeState::SafetyPilot => {
                        ("SAFETY PILOT (gamepad)", Color32::from_rgb(120, 200, 255))
                    }
                };
                ui.label(RichText::new(state).color(color).strong());
                if let Some((_, engine)) = eye.link {
                    ui.label(RichText::new(engine).weak().small());
                }
                if let Some((p50, p95)) = eye.latency_ms {
                    ui.label(
                        RichText::new(format!("latency p50 {p50:.1} ms · p95 {p95:.1} ms"))
                            .monospace()
                            .color(Color32::GRAY),
                    );
                }
            });
        });
}
