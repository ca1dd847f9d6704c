//! The editor's side panel: the track's name and file, undo / redo, save, fly it now, close;
//! new items; the selected item's numbers; the start pad, the arena and the wind; the order;
//! and the live check.

use super::super::super::intent::Intent;
use super::super::super::screen::EditorView;
use super::super::GameView;
use super::{ERROR, WARNING};
use crate::track::edit::{EditOp, Item, item_heading};
use crate::track::{GatePass, ObstacleShape, Track, WindSpec};
use egui::{Color32, RichText};

/// Numbers of a point, m, as three drag fields; true when changed.
fn xyz(ui: &mut egui::Ui, v: &mut [f32; 3], z: bool) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        for (k, name) in ["x", "y", "z"].iter().enumerate() {
            if k == 2 && !z {
                continue;
            }
            ui.label(*name);
            changed |= ui
                .add(egui::DragValue::new(&mut v[k]).speed(0.05).suffix(" m"))
                .changed();
        }
    });
    changed
}

/// The side panel: the track, the selection, the start, the arena and wind, the order, the
/// check, and the buttons.
pub(super) fn panel(ui: &mut egui::Ui, game: &GameView, ed: &EditorView, out: &mut Vec<Intent>) {
    let t = ed.editor.track();
    ui.heading("Track editor");
    let mut name = t.name.clone();
    ui.horizontal(|ui| {
        ui.label("name");
        if ui.text_edit_singleline(&mut name).changed() {
            out.push(Intent::Edit(EditOp::Rename(name.clone())));
        }
    });
    let mut file = ed.save_name.clone();
    ui.horizontal(|ui| {
        ui.label("file");
        if ui
            .add(egui::TextEdit::singleline(&mut file).desired_width(160.0))
            .changed()
        {
            out.push(Intent::EditorSaveName(file.clone()));
        }
        ui.label(RichText::new(".ron in the tracks folder").weak());
    });
    ui.horizontal(|ui| {
        if ui
            .add_enabled(ed.editor.can_undo(), egui::Button::new("Undo"))
            .clicked()
        {
            out.push(Intent::EditorUndo);
        }
        if ui
            .add_enabled(ed.editor.can_redo(), egui::Button::new("Redo"))
            .clicked()
        {
            out.push(Intent::EditorRedo);
        }
        let dirty = ed.editor.is_dirty();
        if ui.button(if dirty { "Save *" } else { "Save" }).clicked() {
            out.push(Intent::EditorSave { replace: false });
        }
        let flyable = !ed.check_is_stale() && !ed.check.has_errors();
        if ui
            .add_enabled(
                flyable,
                egui::Button::new(RichText::new("Fly it now").strong()),
            )
            .on_hover_text(format!("race it as it stands with {}", game.settings.input))
            .clicked()
        {
            out.push(Intent::EditorFly);
        }
        // The editor is made for a mouse; the eyes get its Close (and far-left).
        let close = ui.button("Close");
        if game.nav.item(ui, &close, true, false) {
            out.push(Intent::CloseEditor { discard: false });
        }
    });
    ui.horizontal(|ui| {
        let here = [
            (t.bounds.min[0] + t.bounds.max[0]) / 2.0,
            (t.bounds.min[1] + t.bounds.max[1]) / 2.0,
        ];
        if ui.button("+ gate").clicked() {
            out.push(Intent::Edit(EditOp::AddGate {
                at: here,
                heading_deg: 0.0,
            }));
        }
        if ui.button("+ pillar").clicked() {
            out.push(Intent::Edit(EditOp::AddObstacle {
                at: here,
                shape: ObstacleShape::Pillar {
                    radius_m: 0.8,
                    height_m: 5.0,
                },
            }));
        }
        if ui.button("+ box").clicked() {
            out.push(Intent::Edit(EditOp::AddObstacle {
                at: here,
                shape: ObstacleShape::Box {
                    size_m: [2.0, 2.0, 2.0],
                },
            }));
        }
    });
    ui.separator();
    selection(ui, t, ed.selected, out);
    ui.separator();
    ui.collapsing("Start pad, arena, wind", |ui| {
        let mut p = t.start.position;
        ui.label("start pad");
        if xyz(ui, &mut p, false) {
            out.push(Intent::Edit(EditOp::Move {
                item: Item::Start,
                to: p,
            }));
        }
        let mut h = t.start.heading_deg;
        if ui
            .add(egui::DragValue::new(&mut h).speed(1.0).suffix("°"))
            .changed()
        {
            out.push(Intent::Edit(EditOp::Rotate {
                item: Item::Start,
                heading_deg: h,
            }));
        }
        let mut b = t.bounds;
        ui.label("arena: lowest corner (z = ground), highest corner");
        let a = xyz(ui, &mut b.min, true);
        let c = xyz(ui, &mut b.max, true);
        if a || c {
            out.push(Intent::Edit(EditOp::SetBounds(b)));
        }
        let mut windy = t.wind.is_some();
        if ui.checkbox(&mut windy, "wind").changed() {
            out.push(Intent::Edit(EditOp::SetWind(windy.then_some(WindSpec {
                mean_mps: [1.0, 0.0, 0.0],
                gust_sd_mps: 0.3,
                gust_time_s: 2.0,
            }))));
        }
        if let Some(mut w) = t.wind {
            let mut changed = false;
            ui.horizontal(|ui| {
                ui.label("mean");
                for k in 0..2 {
                    changed |= ui
                        .add(
                            egui::DragValue::new(&mut w.mean_mps[k])
                                .speed(0.1)
                                .suffix(" m/s"),
                        )
                        .changed();
                }
                ui.label("gusts sd");
                changed |= ui
                    .add(
                        egui::DragValue::new(&mut w.gust_sd_mps)
                            .speed(0.05)
                            .clamp_existing_to_range(false)
                            .range(0.0..=20.0)
                            .suffix(" m/s"),
                    )
                    .changed();
            });
            if changed {
                out.push(Intent::Edit(EditOp::SetWind(Some(w))));
            }
        }
    });
    ui.separator();
    order(ui, t, out);
    ui.separator();
    check(ui, ed);
}

/// The selected item's numbers and its Delete.
fn selection(ui: &mut egui::Ui, t: &Track, selected: Option<Item>, out: &mut Vec<Intent>) {
    let Some(item) = selected else {
        ui.label(RichText::new("click an item on the map to pick it").weak());
        return;
    };
    let (title, mut center) = match item {
        Item::Gate(i) => (format!("gate {}", t.gates[i].id), t.gates[i].center),
        Item::Obstacle(i) => (t.obstacles[i].name.clone(), t.obstacles[i].center),
        Item::Start => ("start pad".into(), t.start.position),
    };
    ui.label(RichText::new(title).strong());
    if xyz(ui, &mut center, item != Item::Start) {
        out.push(Intent::Edit(EditOp::Move { item, to: center }));
    }
    let mut h = item_heading(t, item).unwrap_or(0.0);
    ui.horizontal(|ui| {
        ui.label("heading");
        if ui
            .add(egui::DragValue::new(&mut h).speed(1.0).suffix("°"))
            .changed()
        {
            out.push(Intent::Edit(EditOp::Rotate {
                item,
                heading_deg: h,
            }));
        }
    });
    match item {
        Item::Gate(i) => {
            let mut o = t.gates[i].opening_m;
            ui.horizontal(|ui| {
                ui.label("opening");
                if ui
                    .add(length_field(&mut o, 0.5..=5.0).suffix(" m"))
                    .changed()
                {
                    out.push(Intent::Edit(EditOp::ResizeGate {
                        gate: i,
                        opening_m: o,
                    }));
                }
                if ui.button("fly it again (add a pass)").clicked() {
                    out.push(Intent::Edit(EditOp::OrderAppend(i)));
                }
            });
        }
        Item::Obstacle(i) => {
            let mut shape = t.obstacles[i].shape;
            let changed = ui
                .horizontal(|ui| match &mut shape {
                    ObstacleShape::Pillar { radius_m, height_m } => {
                        ui.add(length_field(radius_m, 0.1..=10.0).prefix("r "))
                            .changed()
                            | ui.add(length_field(height_m, 0.1..=30.0).prefix("h "))
                                .changed()
                    }
                    ObstacleShape::Box { size_m } => {
                        let mut c = false;
                        for (k, n) in ["x ", "y ", "z "].iter().enumerate() {
                            c |= ui
                                .add(length_field(&mut size_m[k], 0.1..=30.0).prefix(*n))
                                .changed();
                        }
                        c
                    }
                })
                .inner;
            if changed {
                out.push(Intent::Edit(EditOp::ResizeObstacle { obstacle: i, shape }));
            }
        }
        Item::Start => {}
    }
    if item != Item::Start && ui.button("Delete").clicked() {
        out.push(Intent::Edit(EditOp::Delete(item)));
    }
}

/// The order: one row per pass with up, down, flip and remove; reverse the whole course.
fn order(ui: &mut egui::Ui, t: &Track, out: &mut Vec<Intent>) {
    ui.horizontal(|ui| {
        ui.label(RichText::new("Order").strong());
        if ui.button("Reverse the course").clicked() {
            out.push(Intent::Edit(EditOp::OrderReverseAll));
        }
    });
    let n = t.order.len();
    for (k, p) in t.order.iter().enumerate() {
        ui.horizontal(|ui| {
            let (id, way) = match p {
                GatePass::Forward(id) => (id, "forward"),
                GatePass::Reverse(id) => (id, "reverse"),
            };
            ui.label(format!("{:>2}. {id} {way}", k + 1));
            if ui
                .add_enabled(k > 0, egui::Button::new("up").small())
                .clicked()
            {
                out.push(Intent::Edit(EditOp::OrderMove { from: k, to: k - 1 }));
            }
            if ui
                .add_enabled(k + 1 < n, egui::Button::new("down").small())
                .clicked()
            {
                out.push(Intent::Edit(EditOp::OrderMove { from: k, to: k + 1 }));
            }
            if ui.small_button("flip").clicked() {
                out.push(Intent::Edit(EditOp::OrderFlip(k)));
            }
            if ui.small_button("remove").clicked() {
                out.push(Intent::Edit(EditOp::OrderRemove(k)));
            }
        });
    }
}

/// The live check: errors, warnings, the shortest path's length.
fn check(ui: &mut egui::Ui, ed: &EditorView) {
    ui.label(RichText::new("Check").strong());
    if ed.check_is_stale() {
        ui.label(RichText::new("checking…").weak());
        return;
    }
    if ed.check.problems.is_empty() {
        ui.label(RichText::new("track check: ok").color(Color32::LIGHT_GREEN));
    }
    for (_, text, warning) in &ed.check.problems {
        ui.label(
            RichText::new(format!(
                "{}: {text}",
                if *warning { "warning" } else { "error" }
            ))
            .color(if *warning { WARNING } else { ERROR }),
        );
    }
    if ed.check.path.len() > 1 {
        let len: f32 = ed
            .check
            .path
            .windows(2)
            .map(|w| (w[1] - w[0]).length())
            .sum();
        ui.label(format!("shortest flyable path (drawn in blue): {len:.1} m"));
    }
}

/// A length field, m: 5 cm per pixel dragged, kept within `range` when dragged or typed, a
/// value already outside it shown as it is (the track check reports it).
fn length_field(value: &mut f32, range: std::ops::RangeInclusive<f32>) -> egui::DragValue<'_> {
    egui::DragValue::new(value)
        .speed(0.05)
        .clamp_existing_to_range(false)
        .range(range)
}
