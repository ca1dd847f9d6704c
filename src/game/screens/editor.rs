//! The track editor: the track from above on the left — drag a gate, an obstacle or the start
//! pad on the ground plane, turn it by its handle, scroll to raise or lower it, double-click
//! the ground for a new gate — and on the right the selected item's numbers, the start pad,
//! the arena and the wind, the order (reorder, flip, repeat, reverse), the live `track check`
//! (shown on the offending item too), undo / redo, save, "fly it now" and close. Every change
//! goes out as an [`Intent::Edit`] with a [`EditOp`], the same ops the tests script.

use super::super::intent::Intent;
use super::super::screen::EditorView;
use super::GameView;
use crate::track::edit::{EditOp, Item};
use crate::track::{Bounds, GatePass, ObstacleShape, Track, WindSpec};
use egui::{Color32, Pos2, Rect, RichText, Sense, Stroke, pos2, vec2};
use glam::Vec2;

/// Distance within which a click picks an item, m.
const PICK_M: f32 = 1.0;
/// Distance of a selected item's turn handle from its centre, m.
const HANDLE_M: f32 = 2.0;
/// Height change per scroll notch (about 50 points of scroll), m.
const SCROLL_STEP_M: f32 = 0.1;

const GATE: Color32 = Color32::from_rgb(240, 140, 40);
const OBSTACLE: Color32 = Color32::from_rgb(150, 150, 160);
const PATH: Color32 = Color32::from_rgb(60, 210, 230);
const ERROR: Color32 = Color32::from_rgb(240, 70, 60);
const WARNING: Color32 = Color32::from_rgb(240, 190, 60);
const SELECTED: Color32 = Color32::from_rgb(255, 214, 0);

/// What a drag on the map does.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Drag {
    /// Moves the item on the ground plane, keeping where it was grabbed (the offset from its
    /// centre to the pointer, m).
    Move(Item, Vec2),
    /// Turns the item toward the pointer.
    Turn(Item),
}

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
                    egui::ScrollArea::vertical().show(ui, |ui| panel(ui, game, ed, out));
                });
            egui::CentralPanel::default()
                .frame(egui::Frame::NONE.fill(Color32::from_rgb(28, 34, 30)))
                .show(ui, |ui| map(ui, ed, out));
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

/// World ↔ screen for the map: the arena fitted into the rectangle, north up.
struct MapView {
    rect: Rect,
    lo: Vec2,
    scale: f32,
    offset: egui::Vec2,
}

impl MapView {
    fn fit(rect: Rect, b: &Bounds) -> Self {
        let lo = Vec2::new(b.min[0], b.min[1]) - Vec2::splat(2.0);
        let hi = Vec2::new(b.max[0], b.max[1]) + Vec2::splat(2.0);
        let size = (hi - lo).max(Vec2::splat(1.0));
        let scale = (rect.width() / size.x).min(rect.height() / size.y);
        let offset = vec2(
            (rect.width() - size.x * scale) / 2.0,
            (rect.height() - size.y * scale) / 2.0,
        );
        Self {
            rect,
            lo,
            scale,
            offset,
        }
    }
    fn screen(&self, p: Vec2) -> Pos2 {
        pos2(
            self.rect.left() + self.offset.x + (p.x - self.lo.x) * self.scale,
            self.rect.bottom() - self.offset.y - (p.y - self.lo.y) * self.scale,
        )
    }
    fn world(&self, q: Pos2) -> Vec2 {
        Vec2::new(
            (q.x - self.rect.left() - self.offset.x) / self.scale + self.lo.x,
            (self.rect.bottom() - self.offset.y - q.y) / self.scale + self.lo.y,
        )
    }
}

fn xy(v: [f32; 3]) -> Vec2 {
    Vec2::new(v[0], v[1])
}

fn dir(heading_deg: f32) -> Vec2 {
    let h = heading_deg.to_radians();
    Vec2::new(h.cos(), h.sin())
}

/// An item's centre on the ground plane and its height, m.
fn place(t: &Track, item: Item) -> Option<(Vec2, f32)> {
    Some(match item {
        Item::Gate(i) => {
            let g = t.gates.get(i)?;
            (xy(g.center), g.center[2])
        }
        Item::Obstacle(i) => {
            let o = t.obstacles.get(i)?;
            (xy(o.center), o.center[2])
        }
        Item::Start => (xy(t.start.position), t.start.position[2]),
    })
}

fn heading_of(t: &Track, item: Item) -> f32 {
    match item {
        Item::Gate(i) => t.gates.get(i).map_or(0.0, |g| g.heading_deg),
        Item::Obstacle(i) => t.obstacles.get(i).map_or(0.0, |o| o.heading_deg),
        Item::Start => t.start.heading_deg,
    }
}

/// The item under `p` (world), nearest first: a gate's frame line, an obstacle's footprint,
/// the start pad.
fn pick(t: &Track, p: Vec2) -> Option<Item> {
    let mut best: Option<(f32, Item)> = None;
    let mut consider = |d: f32, item: Item| {
        if d <= PICK_M && best.is_none_or(|(b, _)| d < b) {
            best = Some((d, item));
        }
    };
    for (i, g) in t.gates.iter().enumerate() {
        let c = xy(g.center);
        let lat = dir(g.heading_deg + 90.0);
        let along = (p - c).dot(lat).clamp(-g.outer_half_m(), g.outer_half_m());
        consider((p - (c + lat * along)).length(), Item::Gate(i));
    }
    for (i, o) in t.obstacles.iter().enumerate() {
        let h = o.half_extents();
        let d = ((p - xy(o.center)).length() - h.x.max(h.y)).max(0.0);
        consider(d, Item::Obstacle(i));
    }
    consider((p - xy(t.start.position)).length(), Item::Start);
    best.map(|(_, i)| i)
}

/// The map: drawing, picking, dragging, turning, scrolling.
fn map(ui: &mut egui::Ui, ed: &EditorView, out: &mut Vec<Intent>) {
    let t = ed.editor.track();
    let (resp, painter) = ui.allocate_painter(ui.available_size(), Sense::click_and_drag());
    let m = MapView::fit(resp.rect, &t.bounds);
    draw_map(&painter, &m, ed);

    let drag_id = egui::Id::unique("editor-drag");
    let pointer = resp.interact_pointer_pos().or(resp.hover_pos());
    if resp.drag_started()
        && let Some(q) = resp.interact_pointer_pos()
    {
        let p = m.world(q);
        let on_handle = ed.selected.and_then(|item| {
            let (c, _) = place(t, item)?;
            let handle = c + dir(heading_of(t, item)) * HANDLE_M;
            ((p - handle).length() < 0.6).then_some(item)
        });
        let drag = match (on_handle, pick(t, p)) {
            (Some(item), _) => Some(Drag::Turn(item)),
            (None, Some(item)) => {
                out.push(Intent::EditorSelect(Some(item)));
                let grab = place(t, item).map_or(Vec2::ZERO, |(c, _)| p - c);
                Some(Drag::Move(item, grab))
            }
            (None, None) => None,
        };
        ui.ctx().data_mut(|d| d.insert_temp(drag_id, drag));
    }
    let drag: Option<Drag> = ui.ctx().data(|d| d.get_temp(drag_id)).flatten();
    if resp.dragged()
        && let (Some(drag), Some(q)) = (drag, pointer)
    {
        let p = m.world(q);
        match drag {
            Drag::Move(item, grab) => {
                if let Some((_, z)) = place(t, item) {
                    let c = p - grab;
                    out.push(Intent::Edit(EditOp::Move {
                        item,
                        to: [c.x, c.y, z],
                    }));
                }
            }
            Drag::Turn(item) => {
                if let Some((c, _)) = place(t, item) {
                    let d = p - c;
                    out.push(Intent::Edit(EditOp::Rotate {
                        item,
                        heading_deg: d.y.atan2(d.x).to_degrees(),
                    }));
                }
            }
        }
    }
    if resp.drag_stopped() {
        ui.ctx()
            .data_mut(|d| d.insert_temp::<Option<Drag>>(drag_id, None));
        out.push(Intent::EditorDragEnd);
    }
    if resp.double_clicked()
        && let Some(q) = resp.interact_pointer_pos()
        && pick(t, m.world(q)).is_none()
    {
        let p = m.world(q);
        out.push(Intent::Edit(EditOp::AddGate {
            at: [p.x, p.y],
            heading_deg: 0.0,
        }));
    } else if resp.clicked()
        && let Some(q) = resp.interact_pointer_pos()
    {
        out.push(Intent::EditorSelect(pick(t, m.world(q))));
    }
    // Scroll over the map: the selected gate or obstacle up or down.
    if resp.hovered()
        && let Some(item @ (Item::Gate(_) | Item::Obstacle(_))) = ed.selected
        && let Some((c, z)) = place(t, item)
    {
        // Each wheel event is one notch (the smoothed scroll would spread one over frames).
        let notches: f32 = ui.input(|i| {
            i.events
                .iter()
                .filter_map(|e| match e {
                    egui::Event::MouseWheel { delta, .. } if delta.y != 0.0 => {
                        Some(delta.y.signum())
                    }
                    _ => None,
                })
                .sum()
        });
        if notches != 0.0 {
            out.push(Intent::Edit(EditOp::Move {
                item,
                to: [c.x, c.y, z + notches * SCROLL_STEP_M],
            }));
            out.push(Intent::EditorDragEnd);
        }
    }
    painter.text(
        resp.rect.left_bottom() + vec2(8.0, -8.0),
        egui::Align2::LEFT_BOTTOM,
        "drag: move · handle: turn · scroll: up / down · double-click: new gate · Del · Ctrl+Z / Ctrl+Y",
        egui::FontId::proportional(13.0),
        Color32::from_gray(170),
    );
}

fn draw_map(painter: &egui::Painter, m: &MapView, ed: &EditorView) {
    let t = ed.editor.track();
    let faint = Stroke::new(1.0, Color32::from_rgba_unmultiplied(255, 255, 255, 18));
    let (lo, hi) = (xy(t.bounds.min), xy(t.bounds.max));
    let mut x = (lo.x / 5.0).ceil() * 5.0;
    while x <= hi.x {
        painter.line_segment(
            [m.screen(Vec2::new(x, lo.y)), m.screen(Vec2::new(x, hi.y))],
            faint,
        );
        x += 5.0;
    }
    let mut y = (lo.y / 5.0).ceil() * 5.0;
    while y <= hi.y {
        painter.line_segment(
            [m.screen(Vec2::new(lo.x, y)), m.screen(Vec2::new(hi.x, y))],
            faint,
        );
        y += 5.0;
    }
    painter.rect_stroke(
        Rect::from_two_pos(m.screen(lo), m.screen(hi)),
        0.0,
        Stroke::new(2.0, Color32::from_gray(200)),
        egui::StrokeKind::Middle,
    );
    // The shortest flyable path.
    let line: Vec<Pos2> = ed
        .check
        .path
        .iter()
        .map(|p| m.screen(p.truncate()))
        .collect();
    if line.len() > 1 {
        painter.add(egui::Shape::line(line, Stroke::new(2.0, PATH)));
    }
    // Obstacles.
    for o in &t.obstacles {
        let c = m.screen(xy(o.center));
        match o.shape {
            ObstacleShape::Pillar { radius_m, .. } => {
                painter.circle(c, radius_m * m.scale, OBSTACLE, Stroke::NONE);
            }
            ObstacleShape::Box { size_m } => {
                let (f, l) = (dir(o.heading_deg), dir(o.heading_deg + 90.0));
                let (hx, hy) = (size_m[0] / 2.0, size_m[1] / 2.0);
                let w = xy(o.center);
                let corners = [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)]
                    .map(|(a, b)| m.screen(w + f * hx * a + l * hy * b));
                painter.add(egui::Shape::convex_polygon(
                    corners.to_vec(),
                    OBSTACLE,
                    Stroke::NONE,
                ));
            }
        }
    }
    // Gates: the frame seen from above, an arrow the way through, the order numbers.
    for g in &t.gates {
        let c = xy(g.center);
        let lat = dir(g.heading_deg + 90.0) * g.outer_half_m();
        let width = (g.frame_m * m.scale).max(3.0);
        painter.line_segment(
            [m.screen(c - lat), m.screen(c + lat)],
            Stroke::new(width, GATE),
        );
        painter.arrow(
            m.screen(c),
            m.screen(c + dir(g.heading_deg) * 1.2) - m.screen(c),
            Stroke::new(2.0, GATE),
        );
        let passes: Vec<String> = t
            .order
            .iter()
            .enumerate()
            .filter(|(_, p)| p.gate_id() == g.id)
            .map(|(k, p)| match p {
                GatePass::Forward(_) => format!("{}", k + 1),
                GatePass::Reverse(_) => format!("{}↺", k + 1),
            })
            .collect();
        painter.text(
            m.screen(c - dir(g.heading_deg) * 0.8) + vec2(0.0, -14.0),
            egui::Align2::CENTER_BOTTOM,
            format!("{} · {:.1} m · #{}", g.id, g.center[2], passes.join(",")),
            egui::FontId::proportional(13.0),
            Color32::WHITE,
        );
    }
    // The start pad: a triangle pointing its heading.
    let s = xy(t.start.position);
    let (f, l) = (dir(t.start.heading_deg), dir(t.start.heading_deg + 90.0));
    painter.add(egui::Shape::convex_polygon(
        vec![
            m.screen(s + f * 0.8),
            m.screen(s - f * 0.5 + l * 0.5),
            m.screen(s - f * 0.5 - l * 0.5),
        ],
        Color32::from_rgb(80, 200, 120),
        Stroke::NONE,
    ));
    // Problems on their item.
    for (item, _, warning) in &ed.check.problems {
        if let Some((c, _)) = item.and_then(|i| place(t, i)) {
            painter.circle_stroke(
                m.screen(c),
                1.6 * m.scale,
                Stroke::new(3.0, if *warning { WARNING } else { ERROR }),
            );
        }
    }
    // The selection and its turn handle.
    if let Some(item) = ed.selected
        && let Some((c, _)) = place(t, item)
    {
        painter.circle_stroke(m.screen(c), 1.2 * m.scale, Stroke::new(2.0, SELECTED));
        let h = c + dir(heading_of(t, item)) * HANDLE_M;
        painter.line_segment([m.screen(c), m.screen(h)], Stroke::new(1.5, SELECTED));
        painter.circle_filled(m.screen(h), 6.0, SELECTED);
    }
}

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
fn panel(ui: &mut egui::Ui, game: &GameView, ed: &EditorView, out: &mut Vec<Intent>) {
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
    let mut h = heading_of(t, item);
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
                    .add(
                        egui::DragValue::new(&mut o)
                            .speed(0.05)
                            .clamp_existing_to_range(false)
                            .range(0.5..=5.0)
                            .suffix(" m"),
                    )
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
                        ui.add(
                            egui::DragValue::new(radius_m)
                                .speed(0.05)
                                .clamp_existing_to_range(false)
                                .range(0.1..=10.0)
                                .prefix("r "),
                        )
                        .changed()
                            | ui.add(
                                egui::DragValue::new(height_m)
                                    .speed(0.05)
                                    .clamp_existing_to_range(false)
                                    .range(0.1..=30.0)
                                    .prefix("h "),
                            )
                            .changed()
                    }
                    ObstacleShape::Box { size_m } => {
                        let mut c = false;
                        for (k, n) in ["x ", "y ", "z "].iter().enumerate() {
                            c |= ui
                                .add(
                                    egui::DragValue::new(&mut size_m[k])
                                        .speed(0.05)
                                        .clamp_existing_to_range(false)
                                        .range(0.1..=30.0)
                                        .prefix(*n),
                                )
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
