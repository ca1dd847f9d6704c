//! Track editing as values: [`EditOp`] is one change a person makes (place a gate, drag it,
//! turn it, reorder the passes…), [`TrackEditor`] applies it with undo and redo, knows whether
//! the track has changed since it was saved, and saves it as a readable, commented RON file
//! that loads back identical ([`super::write`]). The game's editor screen turns mouse and eye gestures into these
//! ops; tests script them directly.
//!
//! Pure: no egui, no clock. Saving is the only I/O, and never replaces a file unless asked.

use super::{
    Bounds, DEFAULT_GATE_DEPTH_M, DEFAULT_GATE_FRAME_M, DEFAULT_GATE_OPENING_M, Gate, GatePass,
    Obstacle, ObstacleShape, StartPose, Track, TrackProblem, WindSpec,
};
use std::path::{Path, PathBuf};

/// Height a new gate's centre is placed at, m above the ground.
pub const NEW_GATE_HEIGHT_M: f32 = 1.5;
/// Positions are kept to this step, m (so that saved files stay readable).
pub const SNAP_M: f32 = 0.05;
/// Headings are kept to this step, degrees.
pub const SNAP_DEG: f32 = 1.0;
/// The most undo steps kept.
const UNDO_DEPTH: usize = 200;

/// Something on the track a person can pick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Item {
    /// A gate, by index in `gates`.
    Gate(usize),
    /// An obstacle, by index in `obstacles`.
    Obstacle(usize),
    /// The start pad.
    Start,
}

/// One change to the track.
#[derive(Debug, Clone, PartialEq)]
pub enum EditOp {
    /// A new gate on the ground plane at (x, y) m, [`NEW_GATE_HEIGHT_M`] up, facing
    /// `heading_deg`; it is added to the end of the order (forward).
    AddGate {
        /// Where, m.
        at: [f32; 2],
        /// Its heading, degrees.
        heading_deg: f32,
    },
    /// A new obstacle standing on the ground at (x, y) m.
    AddObstacle {
        /// Where, m.
        at: [f32; 2],
        /// Its shape.
        shape: ObstacleShape,
    },
    /// Moves an item's centre to `to`, m (the start pad stays on the ground: its z is kept).
    Move {
        /// What.
        item: Item,
        /// Where, m.
        to: [f32; 3],
    },
    /// Turns an item to `heading_deg`, degrees CCW from +x.
    Rotate {
        /// What.
        item: Item,
        /// The new heading, degrees.
        heading_deg: f32,
    },
    /// Sets a gate's opening (width = height), m.
    ResizeGate {
        /// Gate index.
        gate: usize,
        /// The opening, m.
        opening_m: f32,
    },
    /// Sets an obstacle's shape (and so its size).
    ResizeObstacle {
        /// Obstacle index.
        obstacle: usize,
        /// The new shape.
        shape: ObstacleShape,
    },
    /// Removes a gate (and its passes in the order) or an obstacle; the start pad stays.
    Delete(Item),
    /// Sets the arena.
    SetBounds(Bounds),
    /// Sets the wind (`None`: calm).
    SetWind(Option<WindSpec>),
    /// Renames the track.
    Rename(String),
    /// Moves the pass at `from` in the order to `to`.
    OrderMove {
        /// Index in the order.
        from: usize,
        /// Index it ends at.
        to: usize,
    },
    /// Flips one pass between Forward and Reverse.
    OrderFlip(usize),
    /// Adds a pass through this gate at the end of the order (a gate may be flown more than
    /// once).
    OrderAppend(usize),
    /// Removes the pass at this index of the order.
    OrderRemove(usize),
    /// The whole course the other way round: the order reversed and every pass flipped.
    OrderReverseAll,
}

/// Why an op or a save was refused (nothing changed).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EditError {
    /// The op names an item or pass that is not there.
    #[error("no such {0}")]
    NoSuchItem(String),
    /// A number is not finite.
    #[error("{0} must be a number")]
    NotANumber(&'static str),
    /// The file exists and replacing it was not asked for.
    #[error("{} exists: replace it?", .0.display())]
    Exists(PathBuf),
    /// The name cannot be a file name.
    #[error("\"{0}\" cannot name a track file (letters, digits, - and _ only)")]
    BadName(String),
    /// Writing the file failed.
    #[error("{}: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        message: String,
    },
}

/// A track being edited, with its undo and redo history.
#[derive(Debug, Clone)]
pub struct TrackEditor {
    track: Track,
    undo: Vec<Track>,
    redo: Vec<Track>,
    /// The track as last saved or loaded (`None`: never saved).
    saved: Option<Track>,
    /// The file it was loaded from or last saved to.
    path: Option<PathBuf>,
    /// What the last op changed, when it was a continuous edit (a drag of the mouse or of a
    /// number): the next such op on the same thing merges into the same undo step.
    dragging: Option<Merge>,
}

/// What a continuous edit changes: consecutive ops with the same key are one undo step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Merge {
    Move(Item),
    Rotate(Item),
    Resize(Item),
    Bounds,
    Wind,
}

fn merge_key(op: &EditOp) -> Option<Merge> {
    Some(match op {
        EditOp::Move { item, .. } => Merge::Move(*item),
        EditOp::Rotate { item, .. } => Merge::Rotate(*item),
        EditOp::ResizeGate { gate, .. } => Merge::Resize(Item::Gate(*gate)),
        EditOp::ResizeObstacle { obstacle, .. } => Merge::Resize(Item::Obstacle(*obstacle)),
        EditOp::SetBounds(_) => Merge::Bounds,
        EditOp::SetWind(_) => Merge::Wind,
        _ => return None,
    })
}

impl TrackEditor {
    /// A new, unsaved track: a 40 × 30 m arena, the start pad at the origin facing +x, and
    /// two gates ahead of it (a track needs at least one gate and one pass to be flown).
    pub fn new_track(name: &str) -> Self {
        let track = Track {
            name: name.to_owned(),
            description: "Made in the GazeRace editor".into(),
            bounds: Bounds {
                min: [-10.0, -15.0, 0.0],
                max: [30.0, 15.0, 8.0],
            },
            start: StartPose {
                position: [0.0, 0.0, 0.0],
                heading_deg: 0.0,
            },
            gates: vec![
                new_gate("g1", [6.0, 0.0], 0.0),
                new_gate("g2", [14.0, 0.0], 0.0),
            ],
            order: vec![
                GatePass::Forward("g1".into()),
                GatePass::Forward("g2".into()),
            ],
            obstacles: Vec::new(),
            wind: None,
        };
        Self {
            track,
            undo: Vec::new(),
            redo: Vec::new(),
            saved: None,
            path: None,
            dragging: None,
        }
    }

    /// Edits `track`, loaded from `path`.
    pub fn open(track: Track, path: &Path) -> Self {
        Self {
            saved: Some(track.clone()),
            track,
            undo: Vec::new(),
            redo: Vec::new(),
            path: Some(path.to_owned()),
            dragging: None,
        }
    }

    /// The track as it stands.
    pub fn track(&self) -> &Track {
        &self.track
    }

    /// The file it came from or was last saved to.
    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// True when the track differs from the file (or was never saved).
    pub fn is_dirty(&self) -> bool {
        self.saved.as_ref() != Some(&self.track)
    }

    /// True when there is something to undo / redo.
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    /// True when there is something to redo.
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    /// Applies `op` as one undo step. Consecutive continuous edits of the same thing (moves
    /// of one item, turns of it, its size, the arena, the wind: a drag) merge into one step
    /// until [`TrackEditor::end_drag`] or another kind of op. Positions snap to [`SNAP_M`] and
    /// headings to [`SNAP_DEG`]. Refused ops change nothing.
    pub fn apply(&mut self, op: EditOp) -> Result<(), EditError> {
        let mut next = self.track.clone();
        let drag_item = merge_key(&op);
        edit(&mut next, op)?;
        if next == self.track {
            return Ok(());
        }
        let merge = drag_item.is_some() && drag_item == self.dragging;
        if !merge {
            self.undo.push(std::mem::replace(&mut self.track, next));
            if self.undo.len() > UNDO_DEPTH {
                self.undo.remove(0);
            }
        } else {
            self.track = next;
        }
        self.redo.clear();
        self.dragging = drag_item;
        Ok(())
    }

    /// Ends a drag: the next move starts a new undo step.
    pub fn end_drag(&mut self) {
        self.dragging = None;
    }

    /// True while a drag goes on (a continuous edit not yet ended).
    pub fn is_dragging(&self) -> bool {
        self.dragging.is_some()
    }

    /// Undoes the last step; false when there is none.
    pub fn undo(&mut self) -> bool {
        self.dragging = None;
        match self.undo.pop() {
            Some(t) => {
                self.redo.push(std::mem::replace(&mut self.track, t));
                true
            }
            None => false,
        }
    }

    /// Redoes the last undone step; false when there is none.
    pub fn redo(&mut self) -> bool {
        self.dragging = None;
        match self.redo.pop() {
            Some(t) => {
                self.undo.push(std::mem::replace(&mut self.track, t));
                true
            }
            None => false,
        }
    }

    /// Where `name` is saved in `dir`: `dir/NAME.ron`. The name is the file's stem: letters,
    /// digits, `-` and `_`.
    pub fn file_for(dir: &Path, name: &str) -> Result<PathBuf, EditError> {
        let ok = !name.is_empty()
            && name.len() <= 64
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
        if !ok {
            return Err(EditError::BadName(name.to_owned()));
        }
        Ok(dir.join(format!("{name}.ron")))
    }

    /// Writes the track to `path` as commented RON ([`super::write::to_commented_ron`]), through a temporary
    /// file and a rename. A file that is there is replaced only with `replace`, or when it is
    /// the file this track was opened from or last saved to.
    pub fn save(&mut self, path: &Path, replace: bool) -> Result<(), EditError> {
        let own = self.path.as_deref() == Some(path);
        if path.exists() && !replace && !own {
            return Err(EditError::Exists(path.to_owned()));
        }
        let io = |e: std::io::Error| EditError::Io {
            path: path.to_owned(),
            message: e.to_string(),
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let tmp = path.with_extension("ron.saving");
        std::fs::write(&tmp, super::write::to_commented_ron(&self.track)).map_err(io)?;
        std::fs::rename(&tmp, path).map_err(io)?;
        self.saved = Some(self.track.clone());
        self.path = Some(path.to_owned());
        Ok(())
    }
}

/// A gate with the default sizes.
fn new_gate(id: &str, at: [f32; 2], heading_deg: f32) -> Gate {
    Gate {
        id: id.to_owned(),
        center: [at[0], at[1], NEW_GATE_HEIGHT_M],
        heading_deg,
        opening_m: DEFAULT_GATE_OPENING_M,
        frame_m: DEFAULT_GATE_FRAME_M,
        depth_m: DEFAULT_GATE_DEPTH_M,
    }
}

fn snap(v: f32, step: f32) -> f32 {
    let s = (v / step).round() * step;
    // Print as the short decimal it is (0.35, not 0.35000002).
    format!("{s:.3}").parse().unwrap_or(s)
}

fn snap3(v: [f32; 3]) -> [f32; 3] {
    v.map(|x| snap(x, SNAP_M))
}

fn heading(h: f32) -> f32 {
    let h = h.rem_euclid(360.0);
    let h = if h > 180.0 { h - 360.0 } else { h };
    snap(h, SNAP_DEG)
}

fn finite(v: &[f32], what: &'static str) -> Result<(), EditError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(EditError::NotANumber(what))
    }
}

/// The first id `gN` not taken.
fn free_gate_id(t: &Track) -> String {
    (1..)
        .map(|n| format!("g{n}"))
        .find(|id| t.gate_index(id).is_none())
        .expect("an id is free")
}

fn edit(t: &mut Track, op: EditOp) -> Result<(), EditError> {
    let gate = |t: &Track, i: usize| {
        if i < t.gates.len() {
            Ok(())
        } else {
            Err(EditError::NoSuchItem(format!("gate {i}")))
        }
    };
    let obstacle = |t: &Track, i: usize| {
        if i < t.obstacles.len() {
            Ok(())
        } else {
            Err(EditError::NoSuchItem(format!("obstacle {i}")))
        }
    };
    let pass = |t: &Track, i: usize| {
        if i < t.order.len() {
            Ok(())
        } else {
            Err(EditError::NoSuchItem(format!("pass {i} of the order")))
        }
    };
    match op {
        EditOp::AddGate { at, heading_deg } => {
            finite(&at, "the gate's position")?;
            finite(&[heading_deg], "the gate's heading")?;
            let id = free_gate_id(t);
            let mut g = new_gate(
                &id,
                [snap(at[0], SNAP_M), snap(at[1], SNAP_M)],
                heading(heading_deg),
            );
            g.center[2] = snap(t.bounds.ground_z() + NEW_GATE_HEIGHT_M, SNAP_M);
            t.gates.push(g);
            t.order.push(GatePass::Forward(id));
        }
        EditOp::AddObstacle { at, shape } => {
            finite(&at, "the obstacle's position")?;
            match shape {
                ObstacleShape::Box { size_m } => finite(&size_m, "the obstacle's size")?,
                ObstacleShape::Pillar { radius_m, height_m } => {
                    finite(&[radius_m, height_m], "the obstacle's size")?
                }
            }
            let half_h = match shape {
                ObstacleShape::Box { size_m } => size_m[2] / 2.0,
                ObstacleShape::Pillar { height_m, .. } => height_m / 2.0,
            };
            let name = (1..)
                .map(|n| format!("obstacle {n}"))
                .find(|n| t.obstacles.iter().all(|o| &o.name != n))
                .expect("a name is free");
            t.obstacles.push(Obstacle {
                name,
                center: snap3([at[0], at[1], t.bounds.ground_z() + half_h]),
                heading_deg: 0.0,
                shape,
            });
        }
        EditOp::Move { item, to } => {
            finite(&to, "the position")?;
            let to = snap3(to);
            match item {
                Item::Gate(i) => {
                    gate(t, i)?;
                    t.gates[i].center = to;
                }
                Item::Obstacle(i) => {
                    obstacle(t, i)?;
                    t.obstacles[i].center = to;
                }
                Item::Start => {
                    let z = t.start.position[2];
                    t.start.position = [to[0], to[1], z];
                }
            }
        }
        EditOp::Rotate { item, heading_deg } => {
            finite(&[heading_deg], "the heading")?;
            let h = heading(heading_deg);
            match item {
                Item::Gate(i) => {
                    gate(t, i)?;
                    t.gates[i].heading_deg = h;
                }
                Item::Obstacle(i) => {
                    obstacle(t, i)?;
                    t.obstacles[i].heading_deg = h;
                }
                Item::Start => t.start.heading_deg = h,
            }
        }
        EditOp::ResizeGate { gate: i, opening_m } => {
            gate(t, i)?;
            finite(&[opening_m], "the opening")?;
            t.gates[i].opening_m = snap(opening_m, SNAP_M);
        }
        EditOp::ResizeObstacle { obstacle: i, shape } => {
            obstacle(t, i)?;
            let shape = match shape {
                ObstacleShape::Box { size_m } => {
                    finite(&size_m, "the size")?;
                    ObstacleShape::Box {
                        size_m: snap3(size_m),
                    }
                }
                ObstacleShape::Pillar { radius_m, height_m } => {
                    finite(&[radius_m, height_m], "the size")?;
                    ObstacleShape::Pillar {
                        radius_m: snap(radius_m, SNAP_M),
                        height_m: snap(height_m, SNAP_M),
                    }
                }
            };
            let o = &mut t.obstacles[i];
            // It keeps standing on the ground.
            let old_half = o.half_extents().z;
            o.shape = shape;
            o.center[2] = snap(o.center[2] - old_half + o.half_extents().z, SNAP_M);
        }
        EditOp::Delete(item) => match item {
            Item::Gate(i) => {
                gate(t, i)?;
                let g = t.gates.remove(i);
                t.order.retain(|p| p.gate_id() != g.id);
            }
            Item::Obstacle(i) => {
                obstacle(t, i)?;
                t.obstacles.remove(i);
            }
            Item::Start => return Err(EditError::NoSuchItem("start pad to delete".into())),
        },
        EditOp::SetBounds(b) => {
            finite(&b.min, "the arena")?;
            finite(&b.max, "the arena")?;
            t.bounds = Bounds {
                min: snap3(b.min),
                max: snap3(b.max),
            };
        }
        EditOp::SetWind(w) => {
            if let Some(w) = &w {
                finite(&w.mean_mps, "the wind")?;
                finite(&[w.gust_sd_mps, w.gust_time_s], "the gusts")?;
            }
            t.wind = w;
        }
        EditOp::Rename(name) => t.name = name,
        EditOp::OrderMove { from, to } => {
            pass(t, from)?;
            let to = to.min(t.order.len() - 1);
            let p = t.order.remove(from);
            t.order.insert(to, p);
        }
        EditOp::OrderFlip(i) => {
            pass(t, i)?;
            t.order[i] = flipped(&t.order[i]);
        }
        EditOp::OrderAppend(i) => {
            gate(t, i)?;
            t.order.push(GatePass::Forward(t.gates[i].id.clone()));
        }
        EditOp::OrderRemove(i) => {
            pass(t, i)?;
            t.order.remove(i);
        }
        EditOp::OrderReverseAll => {
            t.order.reverse();
            t.order = t.order.iter().map(flipped).collect();
        }
    }
    Ok(())
}

fn flipped(p: &GatePass) -> GatePass {
    match p {
        GatePass::Forward(id) => GatePass::Reverse(id.clone()),
        GatePass::Reverse(id) => GatePass::Forward(id.clone()),
    }
}

/// Where an item's centre is, m (`None`: no such item).
pub fn item_center(t: &Track, item: Item) -> Option<[f32; 3]> {
    Some(match item {
        Item::Gate(i) => t.gates.get(i)?.center,
        Item::Obstacle(i) => t.obstacles.get(i)?.center,
        Item::Start => t.start.position,
    })
}

/// Which way an item faces, degrees CCW from +x (`None`: no such item).
pub fn item_heading(t: &Track, item: Item) -> Option<f32> {
    Some(match item {
        Item::Gate(i) => t.gates.get(i)?.heading_deg,
        Item::Obstacle(i) => t.obstacles.get(i)?.heading_deg,
        Item::Start => t.start.heading_deg,
    })
}

/// The item a problem is about, to show it there (`None`: the whole track).
pub fn problem_item(p: &TrackProblem, t: &Track) -> Option<Item> {
    let gate = |id: &str| t.gate_index(id).map(Item::Gate);
    let obstacle = |name: &str| {
        t.obstacles
            .iter()
            .position(|o| o.name == name)
            .or_else(|| name.strip_prefix('#').and_then(|i| i.parse::<usize>().ok()))
            .map(Item::Obstacle)
    };
    match p {
        TrackProblem::DuplicateGateId(id) | TrackProblem::GateOutOfBounds(id) => gate(id),
        TrackProblem::UnknownGate { .. } | TrackProblem::EmptyOrder | TrackProblem::NoGates => None,
        TrackProblem::OpeningTooSmall { gate: g, .. } => gate(g),
        TrackProblem::GatesOverlap(a, _) => gate(a),
        TrackProblem::ObstacleOverlapsGate {
            obstacle: o,
            gate: g,
        } => obstacle(o).or_else(|| gate(g)),
        TrackProblem::StartOutOfBounds
        | TrackProblem::StartInsideGate(_)
        | TrackProblem::StartInsideObstacle(_)
        | TrackProblem::TakeoffBlocked { .. } => Some(Item::Start),
        TrackProblem::BadNumber(_) => None,
        TrackProblem::GateUnreachable { gate: g, .. }
        | TrackProblem::ShortRun { gate: g, .. }
        | TrackProblem::TightTurn { gate: g, .. } => gate(g),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn span() -> f32 {
        crate::airframe::Airframe::default_iris().span_m()
    }

    #[test]
    fn ops_undo_and_redo_round_trip_and_a_drag_is_one_step() {
        let mut e = TrackEditor::new_track("t");
        let start = e.track().clone();
        e.apply(EditOp::AddGate {
            at: [20.0, 5.0],
            heading_deg: 45.0,
        })
        .unwrap();
        assert_eq!(e.track().gates.len(), 3);
        assert_eq!(
            e.track().order.last(),
            Some(&GatePass::Forward("g3".into()))
        );
        // A drag: many moves, one undo step.
        for k in 0..20 {
            e.apply(EditOp::Move {
                item: Item::Gate(2),
                to: [20.0 + k as f32 * 0.1, 5.0, 2.0],
            })
            .unwrap();
        }
        e.end_drag();
        assert_eq!(e.track().gates[2].center, [21.9, 5.0, 2.0]);
        let after = e.track().clone();
        assert!(e.undo());
        assert_eq!(e.track().gates[2].center, [20.0, 5.0, 1.5]);
        assert!(e.undo());
        assert_eq!(e.track(), &start);
        assert!(!e.undo());
        assert!(e.redo() && e.redo());
        assert_eq!(e.track(), &after);
        assert!(!e.redo());
        // A new op clears the redo.
        e.undo();
        e.apply(EditOp::OrderReverseAll).unwrap();
        assert!(!e.can_redo());
    }

    #[test]
    fn the_order_can_be_reordered_flipped_repeated_and_reversed() {
        let mut e = TrackEditor::new_track("t");
        e.apply(EditOp::OrderAppend(0)).unwrap();
        e.apply(EditOp::OrderFlip(2)).unwrap();
        assert_eq!(
            e.track().order,
            vec![
                GatePass::Forward("g1".into()),
                GatePass::Forward("g2".into()),
                GatePass::Reverse("g1".into())
            ]
        );
        e.apply(EditOp::OrderMove { from: 2, to: 0 }).unwrap();
        assert_eq!(e.track().order[0], GatePass::Reverse("g1".into()));
        e.apply(EditOp::OrderReverseAll).unwrap();
        assert_eq!(
            e.track().order,
            vec![
                GatePass::Reverse("g2".into()),
                GatePass::Reverse("g1".into()),
                GatePass::Forward("g1".into())
            ]
        );
        e.apply(EditOp::OrderRemove(1)).unwrap();
        assert_eq!(e.track().order.len(), 2);
        // Deleting a gate takes its passes with it.
        e.apply(EditOp::Delete(Item::Gate(0))).unwrap();
        assert_eq!(e.track().order, vec![GatePass::Reverse("g2".into())]);
        // Refused ops change nothing.
        let before = e.track().clone();
        assert!(e.apply(EditOp::OrderFlip(9)).is_err());
        assert!(
            e.apply(EditOp::Move {
                item: Item::Gate(0),
                to: [f32::NAN, 0.0, 0.0]
            })
            .is_err()
        );
        assert!(e.apply(EditOp::Delete(Item::Start)).is_err());
        assert_eq!(e.track(), &before);
    }

    #[test]
    fn saved_text_is_commented_and_loads_back_identical_and_no_file_is_replaced_unasked() {
        let dir = std::env::temp_dir().join(format!("gazerace-edit-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut e = TrackEditor::new_track("Loop");
        e.apply(EditOp::AddGate {
            at: [22.0, 8.0],
            heading_deg: 90.0,
        })
        .unwrap();
        e.apply(EditOp::AddObstacle {
            at: [10.0, 6.0],
            shape: ObstacleShape::Pillar {
                radius_m: 0.8,
                height_m: 5.0,
            },
        })
        .unwrap();
        e.apply(EditOp::Rotate {
            item: Item::Gate(1),
            heading_deg: 372.4,
        })
        .unwrap();
        e.apply(EditOp::SetWind(Some(WindSpec {
            mean_mps: [1.0, -0.5, 0.0],
            gust_sd_mps: 0.3,
            gust_time_s: 2.0,
        })))
        .unwrap();
        e.apply(EditOp::OrderFlip(0)).unwrap();
        assert_eq!(e.track().gates[1].heading_deg, 12.0);
        let path = TrackEditor::file_for(&dir, "loop").unwrap();
        assert!(TrackEditor::file_for(&dir, "../x").is_err());
        e.save(&path, false).unwrap();
        assert!(!e.is_dirty());
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("// Loop"), "{text}");
        assert!(text.contains("m on,") && text.contains("Reverse(\"g1\")"));
        let back = Track::from_ron_str(&text, &path, span()).unwrap();
        assert_eq!(&back, e.track());
        assert_eq!(back.content_hash(), e.track().content_hash());
        // Another editor may not replace it without being asked; its own file it may.
        let mut other = TrackEditor::new_track("Other");
        assert_eq!(
            other.save(&path, false),
            Err(EditError::Exists(path.clone()))
        );
        assert_eq!(std::fs::read_to_string(&path).unwrap(), text);
        other.save(&path, true).unwrap();
        // A name with a line break stays in its comment line and loads back.
        e.apply(EditOp::Rename("Loop\n2".into())).unwrap();
        assert!(e.is_dirty());
        e.save(&path, false).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            &Track::from_ron_str(&text, &path, span()).unwrap(),
            e.track()
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn problems_point_at_their_item() {
        let mut e = TrackEditor::new_track("t");
        // A gate out of the arena and one on top of the other.
        e.apply(EditOp::Move {
            item: Item::Gate(1),
            to: [50.0, 0.0, 1.5],
        })
        .unwrap();
        let problems = super::super::check_track(e.track(), span());
        let items: Vec<Option<Item>> = problems
            .iter()
            .map(|p| problem_item(p, e.track()))
            .collect();
        assert!(items.contains(&Some(Item::Gate(1))), "{problems:?}");
    }
}
