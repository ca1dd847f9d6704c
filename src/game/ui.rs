//! The egui screens: the main menu, the race HUD, the pause menu and the results. They read
//! the app and say what the pilot asked for in a [`UiOut`]; the app acts on it after the frame.

use super::app::App;
use super::records;
use super::session::Stage;
use crate::control::{FlightMode, FlightPhase, GazeAction};
use crate::gaze::CalibrationStep;
use crate::input::{AxisMap, KEY_HELP};
use crate::pilot::PilotKind;
use crate::race::LapMetrics;
use crate::render::CameraKind;
use crate::scene::GateLook;
use crate::sim::{CrashReason, Solid};
use crate::study::questionnaire::{TLX_SCALES, UEQ_ITEMS};
use crate::study::{Interface, NextStep};
use crate::track::Track;
use egui::{Align2, Color32, FontId, Pos2, RichText, Stroke, Vec2};
use glam::Vec3;
use std::path::PathBuf;

/// UI state kept between frames.
#[derive(Default)]
pub struct MenuState {
    show_controls: bool,
    show_gamepad: bool,
    camera_texture: Option<egui::TextureHandle>,
    redo: Option<GazeAction>,
}

impl std::fmt::Debug for MenuState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MenuState").finish_non_exhaustive()
    }
}

/// Uploads a new camera picture, if there is one, and returns the texture to show.
fn camera_texture(ctx: &egui::Context, app: &mut App) -> Option<(egui::TextureId, Vec2)> {
    if let Some((t, fresh)) = app.eye.thumbnail.as_mut()
        && *fresh
    {
        *fresh = false;
        let image = egui::ColorImage::from_rgba_unmultiplied(
            [t.width as usize, t.height as usize],
            &t.rgba,
        );
        match app.menu.camera_texture.as_mut() {
            Some(h) => h.set(image, egui::TextureOptions::LINEAR),
            None => {
                app.menu.camera_texture =
                    Some(ctx.load_texture("camera", image, egui::TextureOptions::LINEAR))
            }
        }
    }
    let h = app.menu.camera_texture.as_ref()?;
    let size = h.size_vec2();
    Some((h.id(), size))
}

/// What the pilot asked for this frame.
#[derive(Debug, Default)]
pub struct UiOut {
    pub select_track: Option<usize>,
    pub start: Option<PilotKind>,
    pub watch: Option<PathBuf>,
    pub next_attempt: bool,
    pub menu: bool,
    pub resume: bool,
    pub quit: bool,
    pub settings_changed: bool,
    /// Open the calibration screen (`Some(action)`: redo that action only).
    pub calibrate: Option<Option<GazeAction>>,
    pub save_calibration: bool,
    pub close_calibration: bool,
    pub study_attempt: Option<(super::app::StudyAttempt, Interface)>,
    pub submit_answers: Option<Interface>,
    pub practice_done: Option<Interface>,
    pub study_report: bool,
}

// Nearly opaque: egui blends in linear light on the sRGB surface, so a lighter alpha washes out.
const PANEL: Color32 = Color32::from_rgba_premultiplied(8, 10, 14, 238);

fn panel() -> egui::Frame {
    egui::Frame::new()
        .fill(PANEL)
        .inner_margin(10.0)
        .corner_radius(6.0)
}

/// A crash in words.
pub fn crash_text(r: &CrashReason) -> String {
    match r {
        CrashReason::Impact { speed_mps, with } => {
            format!("hit {} at {speed_mps:.1} m/s", solid_text(*with))
        }
        CrashReason::OutOfBounds => "left the arena".into(),
        CrashReason::Flipped => "flipped over".into(),
    }
}

/// A solid in words.
pub fn solid_text(s: Solid) -> String {
    match s {
        Solid::Ground => "the ground".into(),
        Solid::GateFrame(i) => format!("a gate frame (gate {})", i + 1),
        Solid::GatePost(i) => format!("a gate post (gate {})", i + 1),
        Solid::Obstacle(i) => format!("obstacle {}", i + 1),
    }
}

/// Draws the frame's UI.
pub fn draw(ui: &mut egui::Ui, app: &mut App, out: &mut UiOut) {
    let ctx = ui.ctx().clone();
    let texture = camera_texture(&ctx, app);
    if app.eye.calibration.is_some() && app.race.is_none() {
        calibration(&ctx, app, out, texture);
    } else if let Some(r) = app.race.as_ref() {
        let (paused, stage, eye) = (
            r.paused,
            r.session.stage().clone(),
            r.input == PilotKind::Eye,
        );
        hud(&ctx, app);
        if eye {
            eye_hud(&ctx, app, texture);
        }
        match stage {
            Stage::Finished | Stage::Crashed(_) => results(&ctx, app, out),
            _ if paused => pause(&ctx, out),
            _ => {}
        }
    } else if app.study.is_some() {
        study(&ctx, app, out);
    } else {
        menu(&ctx, app, out);
    }
    toasts(&ctx, app);
}

fn toasts(ctx: &egui::Context, app: &App) {
    if let Some(b) = &app.banner {
        egui::Area::new(egui::Id::unique("banner"))
            .anchor(Align2::CENTER_BOTTOM, [0.0, -12.0])
            .show(ctx, |ui| {
                egui::Frame::new()
                    .fill(Color32::from_rgba_premultiplied(120, 20, 20, 230))
                    .inner_margin(8.0)
                    .corner_radius(4.0)
                    .show(ui, |ui| {
                        ui.label(RichText::new(b).color(Color32::WHITE).monospace())
                    });
            });
    }
    if app.toasts.is_empty() {
        return;
    }
    egui::Area::new(egui::Id::unique("toasts"))
        .anchor(Align2::CENTER_TOP, [0.0, 12.0])
        .show(ctx, |ui| {
            ui.style_mut().wrap_mode = Some(egui::TextWrapMode::Extend);
            panel().show(ui, |ui| {
                for (t, _) in &app.toasts {
                    ui.label(RichText::new(t).size(16.0).color(Color32::WHITE));
                }
            });
        });
}

fn menu(ctx: &egui::Context, app: &mut App, out: &mut UiOut) {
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
            egui::Grid::new("menu")
                .num_columns(2)
                .spacing([16.0, 8.0])
                .show(ui, |ui| {
                    ui.label("Track");
                    let current = app
                        .tracks
                        .get(app.selected)
                        .map(|t| track_label(&t.path, t.loaded.as_ref().ok()))
                        .unwrap_or_else(|| "no tracks found".into());
                    egui::ComboBox::from_id_salt("track")
                        .selected_text(current)
                        .width(260.0)
                        .show_ui(ui, |ui| {
                            for (i, t) in app.tracks.iter().enumerate() {
                                let label = track_label(&t.path, t.loaded.as_ref().ok());
                                if ui.selectable_label(i == app.selected, label).clicked() {
                                    out.select_track = Some(i);
                                }
                            }
                        });
                    ui.end_row();
                    if let Some(Err(e)) = app.tracks.get(app.selected).map(|t| &t.loaded) {
                        ui.label("");
                        ui.label(RichText::new(e).color(Color32::LIGHT_RED).monospace());
                        ui.end_row();
                    }

                    ui.label("Input");
                    ui.vertical(|ui| {
                        let pad = app.gamepads.active_name();
                        for kind in PilotKind::MENU {
                            let (enabled, note) = match kind {
                                PilotKind::Keyboard => {
                                    (true, "Mode 2 on W/A/S/D and the arrows".to_string())
                                }
                                PilotKind::Gamepad => match &pad {
                                    Some(n) => (true, n.clone()),
                                    None => (
                                        true,
                                        app.gamepads.unavailable.clone().unwrap_or_else(|| {
                                            "no gamepad connected: plug one in".into()
                                        }),
                                    ),
                                },
                                PilotKind::Eye => {
                                    let source = match (&app.eye.error, app.eye.cameras.first()) {
                                        (Some(e), _) => e.clone(),
                                        (None, Some((i, n))) => format!("camera {i}: {n}"),
                                        (None, None) if app.eye.link.is_some() => {
                                            "eye input running".into()
                                        }
                                        (None, None) => {
                                            "no camera found (or give --gaze-input)".into()
                                        }
                                    };
                                    let cal = if app.eye.profile.is_some() {
                                        "calibrated"
                                    } else {
                                        "not calibrated yet"
                                    };
                                    (true, format!("{source}; {cal}"))
                                }
                                PilotKind::StickBot => {
                                    (true, "watch the simulated gamepad pilot".into())
                                }
                                PilotKind::GazeBot => {
                                    (true, "watch the simulated eye-control pilot".into())
                                }
                                PilotKind::Replay(_) | PilotKind::EyeBot => continue,
                            };
                            ui.horizontal(|ui| {
                                let r = ui.add_enabled(
                                    enabled,
                                    egui::RadioButton::new(app.settings.input == kind, kind.name()),
                                );
                                if r.clicked() {
                                    app.settings.input = kind;
                                    out.settings_changed = true;
                                }
                                ui.label(RichText::new(note).weak());
                            });
                        }
                    });
                    ui.end_row();

                    ui.label("Flight mode");
                    ui.horizontal(|ui| {
                        let m = &mut app.settings.flight_mode;
                        out.settings_changed |= ui
                            .radio_value(m, FlightMode::PositionHold, "position hold (the paper's)")
                            .changed();
                        out.settings_changed |=
                            ui.radio_value(m, FlightMode::Angle, "angle").changed();
                    });
                    ui.end_row();

                    ui.label("Camera");
                    ui.horizontal(|ui| {
                        for c in [CameraKind::Fpv, CameraKind::Chase, CameraKind::Top] {
                            out.settings_changed |= ui
                                .radio_value(&mut app.settings.camera, c, c.label())
                                .changed();
                        }
                    });
                    ui.end_row();

                    ui.label("FPV camera");
                    ui.horizontal(|ui| {
                        let cs = &mut app.settings.camera_settings;
                        out.settings_changed |= ui
                            .add(
                                egui::Slider::new(&mut cs.fpv_uptilt_deg, 0.0..=50.0)
                                    .text("up-tilt °"),
                            )
                            .changed();
                        out.settings_changed |= ui
                            .add(egui::Slider::new(&mut cs.fpv_fov_deg, 60.0..=150.0).text("FOV °"))
                            .changed();
                    });
                    ui.end_row();

                    ui.label("Laps");
                    out.settings_changed |= ui
                        .add(egui::Slider::new(&mut app.settings.laps, 1..=10))
                        .changed();
                    ui.end_row();

                    ui.label("Pilot");
                    out.settings_changed |= ui
                        .text_edit_singleline(&mut app.settings.pilot_name)
                        .lost_focus();
                    ui.end_row();

                    ui.label("Display");
                    ui.horizontal(|ui| {
                        out.settings_changed |=
                            ui.checkbox(&mut app.settings.vsync, "vsync").changed();
                        out.settings_changed |= ui
                            .checkbox(&mut app.settings.show_ghost, "ghost of my best lap")
                            .changed();
                        ui.label(RichText::new(format!("{:.0} frames/s", app.fps)).weak());
                    });
                    ui.end_row();
                });
            ui.separator();
            ui.horizontal(|ui| {
                let can = app.track().is_some()
                    && (app.settings.input != PilotKind::Eye || app.eye.profile.is_some());
                if ui
                    .add_enabled(
                        can,
                        egui::Button::new(RichText::new("Race").size(20.0).strong()),
                    )
                    .clicked()
                {
                    out.start = Some(app.settings.input.clone());
                }
                if ui.button("Calibrate eyes").clicked() {
                    out.calibrate = Some(None);
                }
                ui.toggle_value(&mut app.menu.show_controls, "Controls");
                ui.toggle_value(&mut app.menu.show_gamepad, "Gamepad setup");
                if ui.button("Quit").clicked() {
                    out.quit = true;
                }
            });
            if app.menu.show_controls {
                controls(ui);
            }
            if app.menu.show_gamepad {
                out.settings_changed |= gamepad_setup(ui, app);
            }
            if let Some(track) = app.track().cloned() {
                ui.separator();
                recordings(ui, app, &track, out);
            }
            ui.label(
                RichText::new(format!("recordings: {}", app.data.recordings.display()))
                    .weak()
                    .small(),
            );
        });
}

fn track_label(path: &std::path::Path, track: Option<&Track>) -> String {
    match track {
        Some(t) => format!("{} ({})", t.name, path.display()),
        None => format!("{} (broken)", path.display()),
    }
}

fn controls(ui: &mut egui::Ui) {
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

fn gamepad_setup(ui: &mut egui::Ui, app: &mut App) -> bool {
    let mut changed = false;
    let g = &mut app.settings.gamepad;
    ui.horizontal(|ui| {
        ui.label("Layout:");
        if ui.button("Mode 2").clicked() {
            g.axes = AxisMap::mode2();
            changed = true;
        }
        if ui.button("Mode 1").clicked() {
            g.axes = AxisMap::mode1();
            changed = true;
        }
    });
    egui::Grid::new("axes").num_columns(6).show(ui, |ui| {
        for (name, b) in [
            ("throttle", &mut g.axes.throttle),
            ("yaw", &mut g.axes.yaw),
            ("pitch", &mut g.axes.pitch),
            ("roll", &mut g.axes.roll),
        ] {
            ui.label(name);
            egui::ComboBox::from_id_salt(name)
                .selected_text(format!("{:?}", b.axis))
                .show_ui(ui, |ui| {
                    for a in crate::input::PadAxis::ALL {
                        changed |= ui
                            .selectable_value(&mut b.axis, a, format!("{a:?}"))
                            .changed();
                    }
                });
            changed |= ui.checkbox(&mut b.invert, "invert").changed();
            changed |= ui
                .add(egui::Slider::new(&mut b.shaping.deadzone, 0.0..=0.3).text("deadzone"))
                .changed();
            changed |= ui
                .add(egui::Slider::new(&mut b.shaping.expo, 0.0..=1.0).text("expo"))
                .changed();
            changed |= ui
                .add(egui::Slider::new(&mut b.shaping.rate, 0.2..=1.0).text("rate"))
                .changed();
            ui.end_row();
        }
    });
    egui::Grid::new("buttons").num_columns(2).show(ui, |ui| {
        let b = &mut app.settings.gamepad.buttons;
        for (name, slot) in [
            ("arm / take off", &mut b.arm),
            ("pause", &mut b.pause),
            ("restart", &mut b.reset),
            ("camera", &mut b.camera),
        ] {
            ui.label(name);
            egui::ComboBox::from_id_salt(name)
                .selected_text(format!("{slot:?}"))
                .show_ui(ui, |ui| {
                    for pb in crate::input::PadButton::ALL {
                        changed |= ui.selectable_value(slot, pb, format!("{pb:?}")).changed();
                    }
                });
            ui.end_row();
        }
    });
    if let Some(s) = app.gamepads.sticks(&app.settings.gamepad) {
        ui.label(format!(
            "live: throttle {:+.2}  yaw {:+.2}  pitch {:+.2}  roll {:+.2}",
            s.throttle, s.yaw, s.pitch, s.roll
        ));
    }
    changed
}

fn recordings(ui: &mut egui::Ui, app: &App, track: &Track, out: &mut UiOut) {
    let best = records::best_laps(&app.data, &track.name, &app.settings.pilot_name, 5);
    ui.label(
        RichText::new(format!(
            "Best laps of {} on {}",
            app.settings.pilot_name, track.name
        ))
        .strong(),
    );
    if best.is_empty() {
        ui.label(RichText::new("none yet").weak());
    }
    for (i, b) in best.iter().enumerate() {
        ui.horizontal(|ui| {
            ui.label(best_lap_line(i + 1, b));
            if ui.small_button("watch").clicked() {
                out.watch = Some(b.dir.clone());
            }
        });
    }
    let recent = records::attempts(&app.data, &track.name);
    if !recent.is_empty() {
        ui.collapsing(
            format!("All attempts on this track ({})", recent.len()),
            |ui| {
                egui::ScrollArea::vertical()
                    .max_height(160.0)
                    .show(ui, |ui| {
                        for (dir, r) in recent.iter().take(50) {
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
                                if ui.small_button("watch").clicked() {
                                    out.watch = Some(dir.clone());
                                }
                            });
                        }
                    });
            },
        );
    }
}

fn fmt_time(t: f64) -> String {
    let t = t.max(0.0);
    format!("{:02}:{:05.2}", (t / 60.0) as u32, t % 60.0)
}

fn hud(ctx: &egui::Context, app: &App) {
    let race = app.race.as_ref().expect("a race is on");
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
                let title = if race.replay_of.is_some() {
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
                    match sim_mode(app) {
                        FlightMode::PositionHold => "position hold".into(),
                        FlightMode::Angle => "angle".into(),
                    },
                );
                line(ui, "phase   ", phase_text(race.session.phase()).into());
                line(ui, "input   ", race.input.name().into());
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
    egui::Area::new(egui::Id::unique("hud-right"))
        .anchor(Align2::RIGHT_TOP, [-12.0, 12.0])
        .show(ctx, |ui| {
            ui.style_mut().wrap_mode = Some(egui::TextWrapMode::Extend);
            panel().show(ui, |ui| {
                ui.label(
                    RichText::new(format!(
                        "{} camera  ·  {:.0} fps",
                        race.camera.label(),
                        app.fps
                    ))
                    .color(Color32::WHITE),
                );
                if let (Some((kind, iface)), Some(run)) = (race.study, app.study.as_ref()) {
                    let label = match kind {
                        super::app::StudyAttempt::Flight => {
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
                        super::app::StudyAttempt::Practice => {
                            let before = run.record().map(|p| p.familiarised(iface)).unwrap_or(0.0);
                            let now = before
                                + race
                                    .started
                                    .elapsed()
                                    .map(|d| d.as_secs_f64())
                                    .unwrap_or(0.0);
                            let mmss =
                                |t: f64| format!("{}:{:02}", (t / 60.0) as u32, (t % 60.0) as u32);
                            format!(
                                "study: practice {} of {}",
                                mmss(now),
                                mmss(run.study.config.familiarisation_s)
                            )
                        }
                    };
                    ui.label(RichText::new(label).color(Color32::from_rgb(255, 220, 40)));
                }
                ui.label(
                    RichText::new("C camera · Esc pause · R restart")
                        .color(Color32::GRAY)
                        .small(),
                );
            });
        });
    // Centre messages: countdown, take-off hint.
    let msg = match race.session.stage() {
        Stage::Countdown { left_s } => Some((format!("{}", left_s.ceil().max(1.0) as u32), 96.0)),
        Stage::Racing
            if (race.session.is_human() || race.input == PilotKind::Eye)
                && race.session.phase() == FlightPhase::Disarmed
                && !r.started() =>
        {
            Some(("press Space / A to take off".into(), 30.0))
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

fn sim_mode(app: &App) -> FlightMode {
    app.race
        .as_ref()
        .map(|r| r.session.run().config().sim.flight_mode)
        .unwrap_or_default()
}

fn phase_text(p: FlightPhase) -> &'static str {
    match p {
        FlightPhase::Disarmed => "disarmed",
        FlightPhase::TakingOff => "taking off",
        FlightPhase::Flying => "flying",
        FlightPhase::Landing => "landing",
        FlightPhase::Crashed => "crashed",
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
    painter.line_segment(
        [c - dir * 16.0, tip],
        Stroke::new(4.0, Color32::from_rgb(255, 220, 40)),
    );
    painter.line_segment(
        [tip, tip - dir * 10.0 + side * 8.0],
        Stroke::new(4.0, Color32::from_rgb(255, 220, 40)),
    );
    painter.line_segment(
        [tip, tip - dir * 10.0 - side * 8.0],
        Stroke::new(4.0, Color32::from_rgb(255, 220, 40)),
    );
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

fn pause(ctx: &egui::Context, out: &mut UiOut) {
    egui::Window::new("Paused")
        .anchor(Align2::CENTER_CENTER, [0.0, 0.0])
        .collapsible(false)
        .resizable(false)
        .frame(panel())
        .show(ctx, |ui| {
            ui.heading("Paused");
            if ui.button("Resume (Esc)").clicked() {
                out.resume = true;
            }
            if ui.button("Restart (R)").clicked() {
                out.next_attempt = true;
            }
            if ui.button("Back to menu").clicked() {
                out.menu = true;
            }
            ui.separator();
            controls(ui);
        });
}

fn results(ctx: &egui::Context, app: &App, out: &mut UiOut) {
    let race = app.race.as_ref().expect("a race is on");
    let run = race.session.run();
    let title = match race.session.stage() {
        Stage::Crashed(r) => format!("Crashed: {}", crash_text(r)),
        _ if race.replay_of.is_some() => "Replay finished".into(),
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
                if ui.button("Next attempt (R)").clicked() {
                    out.next_attempt = true;
                }
                if let Some(d) = race.saved.clone().or_else(|| race.replay_of.clone())
                    && ui.button("Watch replay").clicked()
                {
                    out.watch = Some(d);
                }
                if ui.button("Menu (Esc)").clicked() {
                    out.menu = true;
                }
            });
        });
}

fn laps_table(ui: &mut egui::Ui, laps: &[LapMetrics]) {
    egui::Grid::new("laps")
        .striped(true)
        .num_columns(8)
        .show(ui, |ui| {
            for h in [
                "lap", "time, s", "path, m", "avg, m/s", "max, m/s", "gates", "missed", "hits",
            ] {
                ui.label(RichText::new(h).strong());
            }
            ui.end_row();
            for l in laps {
                ui.label(format!(
                    "{}{}",
                    l.lap,
                    if l.completed { "" } else { " (unfinished)" }
                ));
                ui.label(format!("{:.2}", l.time_s));
                ui.label(format!("{:.1}", l.path_length_m));
                ui.label(format!("{:.2}", l.avg_speed_mps));
                ui.label(format!("{:.2}", l.max_speed_mps));
                ui.label(format!("{}", l.gates_passed));
                ui.label(format!("{}", l.gates_missed));
                ui.label(format!("{}", l.collisions));
                ui.end_row();
            }
        });
}

/// The paper's trajectory figure, small: arena, gates, this flight and the ghost, north up.
fn trajectory_plot(ui: &mut egui::Ui, track: &Track, trail: &[Vec3], ghost: &[Vec3]) {
    let (min, max) = (Vec3::from(track.bounds.min), Vec3::from(track.bounds.max));
    let extent = (max - min).truncate();
    let width = 420.0f32;
    let height = width * extent.y / extent.x.max(1e-3);
    let (rect, _) =
        ui.allocate_exact_size(Vec2::new(width, height.min(420.0)), egui::Sense::hover());
    let scale = (rect.width() / extent.x).min(rect.height() / extent.y);
    let to = |p: Vec3| {
        Pos2::new(
            rect.left() + (p.x - min.x) * scale,
            rect.bottom() - (p.y - min.y) * scale,
        )
    };
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 4.0, Color32::from_rgb(34, 48, 30));
    painter.rect_stroke(
        rect,
        4.0,
        Stroke::new(1.0, Color32::from_rgb(230, 110, 20)),
        egui::StrokeKind::Inside,
    );
    let line = |pts: &[Vec3], color: Color32| {
        let step = pts.len().div_ceil(1500).max(1);
        let v: Vec<Pos2> = pts.iter().step_by(step).map(|&p| to(p)).collect();
        if v.len() >= 2 {
            painter.add(egui::Shape::line(v, Stroke::new(1.5, color)));
        }
    };
    line(ghost, Color32::from_rgb(240, 80, 210));
    line(trail, Color32::from_rgb(40, 220, 255));
    for (k, pass) in track.order.iter().enumerate() {
        if let Some(g) = track.gate_index(pass.gate_id()) {
            let gate = &track.gates[g];
            let half = gate.lateral() * (gate.opening_m / 2.0);
            let (a, b) = (to(gate.center() - half), to(gate.center() + half));
            painter.line_segment([a, b], Stroke::new(3.0, Color32::from_rgb(255, 200, 40)));
            painter.text(
                b + Vec2::new(4.0, 0.0),
                Align2::LEFT_CENTER,
                format!("{}", k + 1),
                FontId::proportional(12.0),
                Color32::WHITE,
            );
        }
    }
    painter.circle_filled(
        to(track.start_position()),
        4.0,
        Color32::from_rgb(40, 220, 255),
    );
}

/// One line of a best-laps list.
fn best_lap_line(rank: usize, b: &super::records::BestLap) -> String {
    format!("{rank}. {:.2} s  ({}, {})", b.time_s, b.input, b.when_utc)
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

/// Hints about the set-up from the latest features and picture.
fn setup_hints(app: &App) -> Vec<&'static str> {
    let Some(m) = &app.eye.last else {
        return vec!["waiting for the camera…"];
    };
    let brightness = app.eye.thumbnail.as_ref().map(|(t, _)| t.mean_brightness());
    crate::gaze::setup_hints(m.features.as_ref(), brightness)
        .into_iter()
        .map(|h| h.text())
        .collect()
}

fn gauges(ui: &mut egui::Ui, app: &App) {
    let Some(f) = app.eye.last.as_ref().and_then(|m| m.features) else {
        return;
    };
    let bar = |ui: &mut egui::Ui, name: &str, v: f32, text: String| {
        ui.horizontal(|ui| {
            ui.label(RichText::new(format!("{name:>10}")).monospace());
            ui.add(
                egui::ProgressBar::new(v.clamp(0.0, 1.0))
                    .desired_width(180.0)
                    .text(text),
            );
        });
    };
    bar(
        ui,
        "R (eq. 1)",
        f.r_horizontal,
        format!("{:.3}", f.r_horizontal),
    );
    bar(
        ui,
        "vertical",
        f.vertical * 4.0 + 0.5,
        format!("{:+.3}", f.vertical),
    );
    bar(
        ui,
        "openness",
        f.openness * 2.0,
        format!("{:.3}", f.openness),
    );
    bar(ui, "brow", f.brow, format!("{:.3}", f.brow));
}

/// Height kept free for the calibration panel at the bottom of the screen, px.
const CALIBRATION_PANEL_PX: f32 = 300.0;

fn calibration(
    ctx: &egui::Context,
    app: &mut App,
    out: &mut UiOut,
    texture: Option<(egui::TextureId, Vec2)>,
) {
    let now = app.opened_s();
    // The target dot, full screen, for the gaze actions.
    let step = app
        .eye
        .calibration
        .as_ref()
        .map(|c| c.cal.step(now - c.started_s));
    let done = app
        .eye
        .calibration
        .as_ref()
        .is_some_and(|c| c.result.is_some());
    if let Some(CalibrationStep::Settle { action, .. } | CalibrationStep::Capture { action, .. }) =
        step
        && !done
        && let Some(t) = target(action)
    {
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
        let capturing = matches!(step, Some(CalibrationStep::Capture { .. }));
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
    egui::Window::new("Eye calibration")
        .anchor(Align2::CENTER_BOTTOM, [0.0, -20.0])
        .collapsible(false)
        .resizable(false)
        .frame(panel())
        .show(ctx, |ui| {
            ui.horizontal(|ui| {
                if let Some((id, size)) = texture {
                    ui.image((id, size * (150.0 / size.y.max(1.0))));
                }
                ui.vertical(|ui| {
                    if let Some(l) = &app.eye.link {
                        ui.label(RichText::new(format!("{} · {}", l.source, l.engine)).weak().small());
                    }
                    gauges(ui, app);
                    for h in setup_hints(app) {
                        ui.label(RichText::new(h).color(Color32::from_rgb(255, 190, 90)));
                    }
                });
            });
            ui.separator();
            let Some(view) = app.eye.calibration.as_ref() else { return };
            if let Some(p) = &view.result {
                if view.test_mode {
                    let live = app.eye.last.as_ref().and_then(|m| m.action).map(|a| a.name()).unwrap_or("no face");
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
                        RichText::new(format!("{} and {} are hard to tell apart ({:.1} sd)", c.pair.0.name(), c.pair.1.name(), c.separation))
                            .color(Color32::from_rgb(255, 190, 90)),
                    );
                }
                ui.horizontal(|ui| {
                    if !view.test_mode && ui.button(RichText::new("Save profile").strong()).clicked() {
                        out.save_calibration = true;
                    }
                    egui::ComboBox::from_id_salt("redo")
                        .selected_text(app.menu.redo.map(|a| a.name()).unwrap_or("pick an action"))
                        .show_ui(ui, |ui| {
                            for a in GazeAction::ALL {
                                ui.selectable_value(&mut app.menu.redo, Some(a), a.name());
                            }
                        });
                    if let Some(a) = app.menu.redo
                        && ui.button(format!("Redo {}", a.name())).clicked()
                    {
                        out.calibrate = Some(Some(a));
                    }
                    if ui.button("Done").clicked() {
                        out.close_calibration = true;
                    }
                });
                return;
            }
            match step {
                Some(CalibrationStep::Settle { action, left_s }) => {
                    ui.heading(RichText::new(action.name()).size(26.0).strong());
                    ui.label(crate::gaze::instruction(action));
                    ui.label(format!("get ready… {:.1} s", left_s.max(0.0)));
                }
                Some(CalibrationStep::Capture { action, got, of }) => {
                    ui.heading(RichText::new(action.name()).size(26.0).strong());
                    ui.label(format!("{} — hold it", crate::gaze::instruction(action)));
                    ui.add(egui::ProgressBar::new(got as f32 / of.max(1) as f32).desired_width(360.0).show_percentage());
                }
                _ => {}
            }
            if ui.button("Cancel").clicked() {
                out.close_calibration = true;
            }
        });
}

fn eye_hud(ctx: &egui::Context, app: &App, texture: Option<(egui::TextureId, Vec2)>) {
    use crate::gaze::EyeState;
    egui::Area::new(egui::Id::unique("eye-hud"))
        .anchor(Align2::RIGHT_BOTTOM, [-12.0, -12.0])
        .show(ctx, |ui| {
            ui.style_mut().wrap_mode = Some(egui::TextWrapMode::Extend);
            panel().show(ui, |ui| {
                if let Some((id, size)) = texture {
                    ui.image((id, size * 0.75));
                }
                let (action, conf) = app
                    .eye
                    .last
                    .as_ref()
                    .map(|m| {
                        (
                            m.action.map(|a| a.name()).unwrap_or("no face"),
                            m.raw.map(|r| r.confidence).unwrap_or(0.0),
                        )
                    })
                    .unwrap_or(("—", 0.0));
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
                let (state, color) = match app.eye.feed.state() {
                    EyeState::Flying => ("eye control", Color32::LIGHT_GREEN),
                    EyeState::NoFace => ("no face: holding", Color32::from_rgb(255, 190, 90)),
                    EyeState::Landing => ("no face: landing", Color32::LIGHT_RED),
                    EyeState::SafetyPilot => {
                        ("SAFETY PILOT (gamepad)", Color32::from_rgb(120, 200, 255))
                    }
                };
                ui.label(RichText::new(state).color(color).strong());
                if let Some(l) = &app.eye.link {
                    ui.label(RichText::new(&l.engine).weak().small());
                }
                let l = app.eye.feed.latency();
                if let (Some(p50), Some(p95)) = (l.percentile(0.5), l.percentile(0.95)) {
                    ui.label(
                        RichText::new(format!("latency p50 {p50:.1} ms · p95 {p95:.1} ms"))
                            .monospace()
                            .color(Color32::GRAY),
                    );
                }
            });
        });
}

/// The study screen: who is flying, what comes next, and the questionnaires.
fn study(ctx: &egui::Context, app: &mut App, out: &mut UiOut) {
    use super::app::StudyAttempt;
    let Some(run) = app.study.as_ref() else {
        return;
    };
    let cfg = run.study.config.clone();
    let Some(p) = run.record().cloned() else {
        return;
    };
    let step = p.next_step(&cfg);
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
                    if iface == Interface::Eye && app.eye.profile.is_none() {
                        ui.label("calibrate first:");
                        if ui.button("Calibrate eyes").clicked() {
                            out.calibrate = Some(None);
                        }
                    }
                    ui.horizontal(|ui| {
                        if ui.button("Practice flight").clicked() {
                            out.study_attempt = Some((StudyAttempt::Practice, iface));
                        }
                        if ui.button("Practice is done").clicked() {
                            out.practice_done = Some(iface);
                        }
                    });
                }
                NextStep::Fly(iface, k) => {
                    ui.label(
                        RichText::new(format!(
                            "Flight {k} of {} with the {}",
                            cfg.flights_per_interface,
                            iface.label().to_lowercase()
                        ))
                        .size(20.0),
                    );
                    if ui
                        .button(RichText::new("Fly").strong().size(18.0))
                        .clicked()
                    {
                        out.study_attempt = Some((StudyAttempt::Flight, iface));
                    }
                }
                NextStep::Questionnaires(iface) => questionnaires(ui, app, iface, out),
                NextStep::Done => {
                    ui.label(RichText::new("All done — thank you!").size(20.0));
                    if ui.button("Write the report").clicked() {
                        out.study_report = true;
                    }
                    if let Some(r) = app.study.as_ref().and_then(|s| s.report.clone()) {
                        ui.label(format!("report: {}", r.display()));
                    }
                }
            }
            if ui.button("Quit").clicked() {
                out.quit = true;
            }
        });
}

fn questionnaires(ui: &mut egui::Ui, app: &mut App, iface: Interface, out: &mut UiOut) {
    let Some(run) = app.study.as_mut() else {
        return;
    };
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
                    ui.add(egui::Slider::new(&mut run.tlx[k], 0..=20).show_value(false));
                    ui.label(RichText::new(format!("{} ({ends})", run.tlx[k] as u32 * 5)).weak());
                });
            }
            ui.separator();
            ui.label(RichText::new("UEQ: pick the point between each pair that fits").strong());
            egui::Grid::new("ueq").num_columns(9).show(ui, |ui| {
                for (i, (left, right)) in UEQ_ITEMS.iter().enumerate() {
                    ui.label(*left);
                    for v in 1..=7u8 {
                        ui.radio_value(&mut run.ueq[i], v, "");
                    }
                    ui.label(*right);
                    ui.end_row();
                }
            });
        });
    if ui.button(RichText::new("Submit").strong()).clicked() {
        out.submit_answers = Some(iface);
    }
}
