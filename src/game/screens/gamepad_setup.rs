//! The menu's gamepad setup: Mode 1 / Mode 2 layouts, each stick's axis, inversion, deadzone,
//! expo and rate, the four remappable buttons, and the live sticks through the mapping. It
//! edits the menu's copy of the settings; the menu pushes the change.

use crate::control::Sticks;
use crate::input::{AxisMap, GamepadSettings, PadAxis, PadButton};

/// Draws the setup over `g` (a copy to edit) with the pad's live sticks, if one is connected.
pub fn view(ui: &mut egui::Ui, g: &mut GamepadSettings, live: Option<Sticks>) {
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
}
