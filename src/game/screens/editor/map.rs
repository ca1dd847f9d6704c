//! The editor's map: the track from above, and what the mouse does on it (pick, drag, turn,
//! scroll, double-click).

use super::super::super::intent::Intent;
use super::super::super::screen::EditorView;
use super::{ERROR, WARNING};
use crate::track::edit::{EditOp, Item, item_center, item_heading};
use crate::track::{Bounds, GatePass, ObstacleShape, Track};
use egui::{Color32, Pos2, Rect, Sense, Stroke, pos2, vec2};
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

/// A point's ground-plane part.
fn xy(v: [f32; 3]) -> Vec2 {
    Vec2::new(v[0], v[1])
}

/// The unit vector of a heading, degrees CCW from +x.
fn dir(heading_deg: f32) -> Vec2 {
    let h = heading_deg.to_radians();
    Vec2::new(h.cos(), h.sin())
}

/// An item's centre on the ground plane and its height, m.
fn place(t: &Track, item: Item) -> Option<(Vec2, f32)> {
    item_center(t, item).map(|c| (xy(c), c[2]))
}

fn heading_of(t: &Track, item: Item) -> f32 {
    item_heading(t, item).unwrap_or(0.0)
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
pub(super) fn map(ui: &mut egui::Ui, ed: &EditorView, out: &mut Vec<Intent>) {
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
