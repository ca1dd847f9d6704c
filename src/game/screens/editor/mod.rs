//! The track editor: the track from above on the left — drag a gate, an obstacle or the start
//! pad on the ground plane, turn it by its handle, scroll to raise or lower it, double-click
//! the ground for a new gate — and on the right the selected item's numbers, the start pad,
//! the arena and the wind, the order (reorder, flip, repeat, reverse), the live `track check`
//! (shown on the offending item too), undo / redo, save, "fly it now" and close. Every change
//! goes out as an [`Intent::Edit`] with a [`EditOp`], the same ops the tests script.
//!
//! [`map`] draws the track from above and turns gestures into ops; [`panel`] is the side
//! panel's numbers, order, check and buttons.

mod map;
mod panel;

use super::super::intent::Intent;
use super::super::screen::EditorView;
use super::GameView;
use crate::track::edit::{EditOp, Item};
use egui::Color32;

/// An error of the check, on the map and in the list.
const ERROR: Color32 = Color32::from_rgb(240, 70, 60);
/// A warning of the check, on the map and in the list.
const WARNING: Color32 = Color32::from_rgb(240, 190, 60);

/// Draws the editor.
pub fn view(ctx: &egui::Context, game: &GameView, ed: &EditorView, out: &mut Vec<Intent>) {
    let screen = ctx.content_rect();
    egui::Area::new(egui::Id::unique("editor"))
        .fixed_pos(screen.min)
        .order(egui::Order::Background)
        .show(ctx, |ui| {
            ui.set_min_size(screen.size());
            ui.set_max_size(screen.size());
            egui::Panel::right("editor-panel")
                .min_size(380.0)
                .resizable(false)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| panel::panel(ui, game, ed, out));
                });
            egui::CentralPanel::default()
                .frame(egui::Frame::NONE.fill(Color32::from_rgb(28, 34, 30)))
                .show(ui, |ui| map::map(ui, ed, out));
        });
    if game.confirm.is_none() {
        keys(ctx, ed, out);
    }
    // A continuous edit ends when nothing is dragged and no number is being typed: the next
    // change is a new undo step.
    let busy = ctx.dragged_id().is_some() || ctx.memory(|m| m.focused().is_some());
    if !busy && ed.editor.is_dragging() {
        out.push(Intent::EditorDragEnd);
    }
}

/// Ctrl+Z / Ctrl+Y (or Ctrl+Shift+Z) and Delete, unless a text field has them.
fn keys(ctx: &egui::Context, ed: &EditorView, out: &mut Vec<Intent>) {
    if ctx.egui_wants_keyboard_input() {
        return;
    }
    ctx.input(|i| {
        let cmd = i.modifiers.command;
        if cmd && i.key_pressed(egui::Key::Z) && !i.modifiers.shift {
            out.push(Intent::EditorUndo);
        }
        if cmd
            && (i.key_pressed(egui::Key::Y) || (i.modifiers.shift && i.key_pressed(egui::Key::Z)))
        {
            out.push(Intent::EditorRedo);
        }
        if i.key_pressed(egui::Key::Delete)
            && let Some(item @ (Item::Gate(_) | Item::Obstacle(_))) = ed.selected
        {
            out.push(Intent::Edit(EditOp::Delete(item)));
        }
    });
}
