//! The menu's gamepad setup: Mode 1 / Mode 2 layouts, each stick's axis, inversion, deadzone,
//! expo and rate, the four remappable buttons, the live sticks through the mapping, and acro
//! mode's rates (Betaflight actual rates per axis, air mode) drawn as curves. It edits the
//! menu's copy of the settings; the menu pushes the change.

use crate::control::{AcroRates, AxisRates, Sticks};
use crate::input::{AxisMap, GamepadSettings, PadAxis, PadButton};

/// Draws the setup over `g` and `acro` (copies to edit) with the pad's live sticks, if one is
/// connected.
pub fn view(
    ui: &mut egui::Ui,
    g: &mut GamepadSettings,
    acro: &mut AcroRates,
    live: Option<Sticks>,
) {
    ui.horizontal(|ui| {
        ui.label("Layout:");
        if ui.button("Mode 2").clicked() {
            g.axes = AxisMap::mode2();
        }
        if ui.button("Mode 1").clicked() {
            g.axes = AxisMap::mode1();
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
                    for a in PadAxis::ALL {
                        ui.selectable_value(&mut b.axis, a, format!("{a:?}"));
                    }
                });
            ui.checkbox(&mut b.invert, "invert");
            ui.add(egui::Slider::new(&mut b.shaping.deadzone, 0.0..=0.3).text("deadzone"));
            ui.add(egui::Slider::new(&mut b.shaping.expo, 0.0..=1.0).text("expo"));
            ui.add(egui::Slider::new(&mut b.shaping.rate, 0.2..=1.0).text("rate"));
            ui.end_row();
        }
    });
    egui::Grid::new("buttons").num_columns(2).show(ui, |ui| {
        let b = &mut g.buttons;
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
                    for pb in PadButton::ALL {
                        ui.selectable_value(slot, pb, format!("{pb:?}"));
                    }
                });
            ui.end_row();
        }
    });
    if let Some(s) = live {
        ui.label(format!(
            "live: throttle {:+.2}  yaw {:+.2}  pitch {:+.2}  roll {:+.2}",
            s.throttle, s.yaw, s.pitch, s.roll
        ));
    }
    acro_rates(ui, acro, live);
}

/// Colours of the roll, pitch and yaw curves.
const AXIS_COLOURS: [egui::Color32; 3] = [
    egui::Color32::from_rgb(230, 90, 80),
    egui::Color32::from_rgb(90, 180, 90),
    egui::Color32::from_rgb(90, 140, 230),
];

/// Acro mode's rates: three numbers per axis and air mode, with the curves (rate, deg/s,
/// against stick, 0..1) and the live stick on each.
fn acro_rates(ui: &mut egui::Ui, acro: &mut AcroRates, live: Option<Sticks>) {
    ui.separator();
    ui.label("Acro rates (Betaflight actual rates; used in acro mode)");
    egui::Grid::new("acro-rates").num_columns(5).show(ui, |ui| {
        for (i, (name, r)) in [
            ("roll", &mut acro.roll),
            ("pitch", &mut acro.pitch),
            ("yaw", &mut acro.yaw),
        ]
        .into_iter()
        .enumerate()
        {
            ui.colored_label(AXIS_COLOURS[i], name);
            ui.add(
                egui::Slider::new(&mut r.center_dps, 10.0..=500.0)
                    .clamping(egui::SliderClamping::Edits)
                    .text("centre deg/s")
                    .integer(),
            );
            ui.add(
                egui::Slider::new(&mut r.max_dps, 100.0..=2000.0)
                    .clamping(egui::SliderClamping::Edits)
                    .text("max deg/s")
                    .integer(),
            );
            ui.add(egui::Slider::new(&mut r.expo, 0.0..=1.0).text("expo"));
            if ui.button("default").clicked() {
                *r = AxisRates::BETAFLIGHT_DEFAULT;
            }
            ui.end_row();
        }
    });
    ui.checkbox(
        &mut acro.air_mode,
        "air mode (full control at zero throttle)",
    );
    let live = live.map(|s| [s.roll, s.pitch, s.yaw]);
    let (rect, _) = ui.allocate_exact_size(egui::vec2(320.0, 180.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_stroke(
        rect,
        2.0,
        egui::Stroke::new(1.0, egui::Color32::GRAY),
        egui::StrokeKind::Inside,
    );
    let axes = [acro.roll, acro.pitch, acro.yaw];
    let top_dps = axes
        .iter()
        .map(|r| r.rate_dps(1.0))
        .fold(200.0f32, f32::max);
    let at = |x: f32, rate: f32| {
        egui::pos2(
            rect.left() + x * rect.width(),
            rect.bottom() - rate / top_dps * rect.height(),
        )
    };
    for (i, r) in axes.iter().enumerate() {
        let points: Vec<egui::Pos2> = (0..=50)
            .map(|k| {
                let x = k as f32 / 50.0;
                at(x, r.rate_dps(x))
            })
            .collect();
        painter.add(egui::Shape::line(
            points,
            egui::Stroke::new(2.0, AXIS_COLOURS[i]),
        ));
        if let Some(l) = live {
            let x = l[i].abs().min(1.0);
            painter.circle_filled(at(x, r.rate_dps(x)), 4.0, AXIS_COLOURS[i]);
        }
    }
    painter.text(
        rect.left_top() + egui::vec2(4.0, 4.0),
        egui::Align2::LEFT_TOP,
        format!("{top_dps:.0} deg/s"),
        egui::FontId::proportional(11.0),
        egui::Color32::GRAY,
    );
    painter.text(
        rect.right_bottom() - egui::vec2(4.0, 4.0),
        egui::Align2::RIGHT_BOTTOM,
        "full stick",
        egui::FontId::proportional(11.0),
        egui::Color32::GRAY,
    );
    let a = &acro.roll;
    ui.label(format!(
        "roll: half stick {:.0} deg/s, full {:.0} deg/s",
        a.rate_dps(0.5),
        a.rate_dps(1.0)
    ));
}
