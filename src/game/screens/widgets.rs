//! Pieces the screens share: the panel frame, the toasts and the banner, the laps table, the
//! trajectory plot, the gaze gauges, and the words for times, crashes, solids, race events and
//! best laps.

use super::super::intent::{Confirm, Intent};
use super::super::notices::Notices;
use super::super::records::BestLap;
use super::GameView;
use crate::gaze::Features;
use crate::race::{LapMetrics, RaceEvent};
use crate::sim::{CrashReason, Solid};
use crate::track::Track;
use egui::{Align2, Color32, FontId, Pos2, RichText, Stroke, Vec2};
use glam::Vec3;

// Nearly opaque: egui blends in linear light on the sRGB surface, so a lighter alpha washes out.
const PANEL: Color32 = Color32::from_rgba_premultiplied(8, 10, 14, 238);

/// The dark, rounded frame every panel and window is drawn in.
pub fn panel() -> egui::Frame {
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

/// The toast for a race event a pilot wants to hear about (`None` for the rest).
pub fn event_text(e: &RaceEvent, track: &Track) -> Option<String> {
    let n = track.order.len();
    Some(match e {
        RaceEvent::GatePassed {
            order_index, t_s, ..
        } => format!("gate {}/{n}  {t_s:.2} s", order_index + 1),
        RaceEvent::GateMissed { order_index, .. } => format!("missed gate {}", order_index + 1),
        RaceEvent::WrongOrder { gate, .. } => format!("gate {gate}: wrong order, not counted"),
        RaceEvent::ReversePass { gate, .. } => format!("gate {gate}: wrong way, not counted"),
        RaceEvent::Collision { with, .. } => format!("hit {}", solid_text(*with)),
        RaceEvent::LapCompleted { lap, time_s } => format!("lap {lap}: {time_s:.2} s"),
        RaceEvent::Started { .. } | RaceEvent::Crashed { .. } => return None,
    })
}

/// A time as `mm:ss.ss` (negative times read as 0).
pub fn fmt_time(t: f64) -> String {
    let t = t.max(0.0);
    format!("{:02}:{:05.2}", (t / 60.0) as u32, t % 60.0)
}

/// One line of a best-laps list.
pub fn best_lap_line(rank: usize, b: &BestLap) -> String {
    format!("{rank}. {:.2} s  ({}, {})", b.time_s, b.input, b.when_utc)
}

/// The banner (bottom centre) and the toasts (top centre), over every screen.
pub fn notices(ctx: &egui::Context, notices: &Notices) {
    if let Some(b) = &notices.banner {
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
    if notices.no_toasts() {
        return;
    }
    egui::Area::new(egui::Id::unique("toasts"))
        .anchor(Align2::CENTER_TOP, [0.0, 12.0])
        .show(ctx, |ui| {
            ui.style_mut().wrap_mode = Some(egui::TextWrapMode::Extend);
            panel().show(ui, |ui| {
                for t in notices.toasts() {
                    ui.label(RichText::new(t).size(16.0).color(Color32::WHITE));
                }
            });
        });
}

/// The per-lap metrics (Table I's columns), unfinished laps marked.
pub fn laps_table(ui: &mut egui::Ui, laps: &[LapMetrics]) {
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
pub fn trajectory_plot(ui: &mut egui::Ui, track: &Track, trail: &[Vec3], ghost: &[Vec3]) {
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

/// The four classifier features as bars (eq. (1)'s ratio, vertical, openness, brow).
pub fn gauges(ui: &mut egui::Ui, f: &Features) {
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

/// A button the eyes can reach: drawn, registered with the focus ring, true when clicked or
/// activated by the eyes. `default`: focused when the screen opens.
pub fn nav_button(
    ui: &mut egui::Ui,
    game: &GameView,
    text: impl Into<egui::WidgetText>,
    default: bool,
) -> bool {
    let resp = ui.button(text);
    game.nav.item(ui, &resp, default, false)
}

/// The question on show over any screen: No (focused) and Yes (never by dwell: a held raise or
/// a click). The ring covers only these two while it is up.
pub fn question(ctx: &egui::Context, game: &GameView, c: &Confirm, out: &mut Vec<Intent>) {
    game.nav.only_what_follows();
    egui::Modal::new(egui::Id::unique("question"))
        .frame(panel())
        .show(ctx, |ui| {
            ui.heading(RichText::new(&c.question).strong());
            ui.add_space(8.0);
            ui.horizontal(|ui| {
                let no = ui.button(RichText::new("No").size(18.0));
                if game.nav.item(ui, &no, true, false) {
                    out.push(Intent::Answer(false));
                }
                ui.add_space(24.0);
                let yes = ui.button(RichText::new("Yes").size(18.0));
                if game.nav.item(ui, &yes, false, true) {
                    out.push(Intent::Answer(true));
                }
            });
            if game.nav.enabled {
                ui.label(
                    RichText::new("look right for Yes; hold far-left for No")
                        .weak()
                        .small(),
                );
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_and_crashes_read_as_before() {
        assert_eq!(fmt_time(75.256), "01:15.26");
        assert_eq!(fmt_time(-1.0), "00:00.00");
        let r = CrashReason::Impact {
            speed_mps: 4.26,
            with: Solid::GatePost(2),
        };
        assert_eq!(crash_text(&r), "hit a gate post (gate 3) at 4.3 m/s");
        assert_eq!(crash_text(&CrashReason::OutOfBounds), "left the arena");
    }
}
