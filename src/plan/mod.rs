//! The racing line: a collision-free path through every gate of the order, planned once per
//! track and airframe, and flown by both bots.
//!
//! How it is made, for each pass of the order:
//! 1. **Crossings.** Where to cross each gate: the points that make the straight-line path
//!    shortest ([`crate::track::best_crossings`]), inset from the frame.
//! 2. **Runs.** A straight run along the gate's travel direction before it (to line up) and
//!    after it (to leave), shortened where the arena or a solid is in the way.
//! 3. **Legs.** From the previous pass's exit (or the take-off point) to this pass's entry:
//!    the straight line when it keeps `clearance_m` from every solid ([`Solids`]: gates
//!    closed, posts, obstacles) and stays inside the arena; else an A* search on a coarse grid
//!    of free space, shortened into a few straight segments checked against the exact solids
//!    (the first and last hop, to and from the nearest free cell, may sit a few centimetres
//!    inside the clearance).
//! 4. **Corners.** Each vertex gets the fastest speed its turn can be flown at, from the
//!    largest arc that fits between its neighbours and the allowed lateral acceleration.
//!
//! Deterministic (no clock, no randomness, fixed tie-breaking) and pure. Problems found on
//! the way (a blocked take-off, an unreachable gate, a shortened run, a tight turn) come back
//! as [`TrackProblem`]s naming the gate and what is in the way.

pub mod generate;
mod grid;
mod polyline;
mod solids;

pub use generate::{GenerateError, GenerateOptions, Generated, generate};
pub use polyline::Polyline;
use polyline::{first_direction, set_corners};
pub use solids::{SolidRef, Solids};

use crate::airframe::Airframe;
use crate::control::takeoff_headroom_needed_m;
use crate::track::{Track, TrackProblem, best_crossings};
use glam::Vec3;

/// How cautiously to plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanOptions {
    /// Distance every leg keeps from every solid, m (the airframe radius plus a margin).
    pub clearance_m: f32,
    /// Distance kept from the arena's walls and ceiling, m.
    pub wall_margin_m: f32,
    /// Lowest height above the ground for legs, m.
    pub floor_m: f32,
    /// Distance the crossing point keeps inside a gate's opening, m (at least the radius).
    pub crossing_inset_m: f32,
    /// Straight run wanted before each gate to line up, m; never less than half the frame
    /// depth plus `clearance_m`.
    pub approach_run_m: f32,
    /// Straight run wanted after each gate, m (same floor).
    pub exit_run_m: f32,
    /// Height above the start at which the first leg begins (the controller's take-off
    /// height; 0 to start at the pad), m.
    pub takeoff_height_m: f32,
    /// Lateral acceleration allowed in turns, m/s².
    pub lateral_accel_mps2: f32,
    /// Turns slower than this are reported as [`TrackProblem::TightTurn`], m/s.
    pub tight_turn_mps: f32,
    /// Cell size of the search grid, m (coarser in very large arenas).
    pub cell_m: f32,
}

impl PlanOptions {
    /// What the stick bot flies: a margin around every solid, room to line up before each
    /// gate.
    pub fn racing(airframe: &Airframe) -> Self {
        let r = airframe.span_m() / 2.0;
        let c = &airframe.controller;
        Self {
            clearance_m: r + 0.3,
            wall_margin_m: r + 0.3,
            floor_m: 0.6,
            crossing_inset_m: r + 0.2,
            approach_run_m: 3.0,
            exit_run_m: 1.2,
            takeoff_height_m: c.takeoff_height_m,
            lateral_accel_mps2: 0.5 * c.max_accel_mps2,
            tight_turn_mps: 1.0,
            cell_m: 0.3,
        }
    }

    /// What the gaze bot flies: a wider margin around solids (it drifts while it yaws in place
    /// and overshoots by a reaction delay) and 3 m of room after each gate (about what it needs
    /// to stop from its top speed); where a gate leaves less, it goes through slower.
    pub fn gaze_bot(airframe: &Airframe) -> Self {
        Self {
            clearance_m: airframe.span_m() / 2.0 + 0.6,
            exit_run_m: 3.0,
            ..Self::racing(airframe)
        }
    }

    /// The tightest line the airframe fits through: clearance of one radius, runs just
    /// through the frame, from the pad itself. Its length is what `track check` reports.
    pub fn tightest(airframe: &Airframe) -> Self {
        let r = airframe.span_m() / 2.0;
        Self {
            clearance_m: r,
            wall_margin_m: r,
            floor_m: 0.0,
            crossing_inset_m: r,
            approach_run_m: 0.0,
            exit_run_m: 0.0,
            takeoff_height_m: 0.0,
            cell_m: 0.2,
            ..Self::racing(airframe)
        }
    }
}

/// One pass of the order as planned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannedPass {
    /// Index of the gate in `track.gates`.
    pub gate: usize,
    /// Where the line crosses the gate plane, m.
    pub crossing: Vec3,
    /// Required travel direction (unit, world).
    pub travel: Vec3,
    /// The gate's lateral axis (unit, world).
    pub lateral: Vec3,
    /// Half of the gate's opening, m.
    pub half_opening_m: f32,
    /// Straight run before the crossing, m.
    pub approach_run_m: f32,
    /// Straight run after the crossing, m.
    pub exit_run_m: f32,
}

impl PlannedPass {
    /// Start of the straight run before the gate, m.
    pub fn entry(&self) -> Vec3 {
        self.crossing - self.travel * self.approach_run_m
    }
    /// End of the straight run after the gate, m.
    pub fn exit(&self) -> Vec3 {
        self.crossing + self.travel * self.exit_run_m
    }
}

/// The plan of a whole track.
#[derive(Debug, Clone, PartialEq)]
pub struct RacingLine {
    /// Where the first leg starts (above the start pad), m.
    pub takeoff: Vec3,
    /// One per entry of the order.
    pub passes: Vec<PlannedPass>,
    /// `paths[k]`: the way into pass `k` on the first lap, from the previous pass's exit (the
    /// take-off point for `k = 0`) through the entry, the crossing and the exit.
    pub paths: Vec<Polyline>,
    /// The way into pass 0 on later laps, from the last pass's exit.
    pub loop_path: Polyline,
    /// Arc length of the entry (start of the straight run) on each path, m; the loop path's
    /// is `loop_entry_s_m`.
    pub entry_s_m: Vec<f32>,
    /// Arc length of the entry on the loop path, m.
    pub loop_entry_s_m: f32,
    /// What the planner found wrong (errors and warnings, see [`TrackProblem::is_warning`]).
    pub problems: Vec<TrackProblem>,
}

impl RacingLine {
    /// The path into pass `k` on the first lap (`later_lap` false) or a later one, with the
    /// arc length of its entry.
    pub fn path(&self, k: usize, later_lap: bool) -> (&Polyline, f32) {
        if k == 0 && later_lap {
            (&self.loop_path, self.loop_entry_s_m)
        } else {
            (&self.paths[k], self.entry_s_m[k])
        }
    }

    /// Length from the take-off point through the last pass's exit, m.
    pub fn length_m(&self) -> f32 {
        self.paths.iter().map(Polyline::length_m).sum()
    }

    /// Length of one more lap: from the last pass's exit back through every pass, m.
    pub fn loop_length_m(&self) -> f32 {
        self.length_m() - self.paths.first().map_or(0.0, Polyline::length_m)
            + self.loop_path.length_m()
    }
}

/// Everything `track check` reports about flying a track: the stick bot's plan's problems
/// ([`PlanOptions::racing`]), then the errors only the gaze bot's wider plan
/// ([`PlanOptions::gaze_bot`]) meets, marked `gaze bot: `.
pub fn bot_problems(track: &Track, airframe: &Airframe) -> Vec<(&'static str, TrackProblem)> {
    let racing = plan(track, airframe, &PlanOptions::racing(airframe)).problems;
    let seen: Vec<String> = racing.iter().map(|p| p.to_string()).collect();
    let gaze = plan(track, airframe, &PlanOptions::gaze_bot(airframe)).problems;
    let mut out: Vec<(&'static str, TrackProblem)> = racing.into_iter().map(|p| ("", p)).collect();
    out.extend(
        gaze.into_iter()
            .filter(|p| !p.is_warning() && !seen.contains(&p.to_string()))
            .map(|p| ("gaze bot: ", p)),
    );
    out
}

/// Plans the racing line of a checked track for an airframe.
pub fn plan(track: &Track, airframe: &Airframe, opts: &PlanOptions) -> RacingLine {
    Planner::new(track, opts).plan(airframe)
}

struct Planner<'a> {
    track: &'a Track,
    opts: &'a PlanOptions,
    solids: Solids,
    lo: Vec3,
    hi: Vec3,
    grid: Option<grid::Grid>,
    problems: Vec<TrackProblem>,
}

impl<'a> Planner<'a> {
    fn new(track: &'a Track, opts: &'a PlanOptions) -> Self {
        let b = &track.bounds;
        let m = opts.wall_margin_m;
        let lo = Vec3::new(b.min[0] + m, b.min[1] + m, b.min[2] + opts.floor_m);
        let hi = Vec3::from(b.max) - Vec3::splat(m);
        Self {
            track,
            opts,
            solids: Solids::of(track),
            lo,
            hi: hi.max(lo),
            grid: None,
            problems: Vec::new(),
        }
    }

    fn inside(&self, p: Vec3) -> bool {
        p.cmpge(self.lo - 1e-4).all() && p.cmple(self.hi + 1e-4).all()
    }

    fn gate_id(&self, pass: &PlannedPass) -> String {
        self.track.gates[pass.gate].id.clone()
    }

    fn plan(mut self, airframe: &Airframe) -> RacingLine {
        let t = self.track;
        let start = t.start_position();
        // From the drone's centre as it stands on the pad, as the controller measures it.
        let on_pad = start + Vec3::Z * airframe.body_size_m[2] / 2.0;
        let (headroom_m, by) = self.solids.headroom_m(on_pad);
        let needed_m = takeoff_headroom_needed_m(&airframe.controller);
        if headroom_m < needed_m {
            self.problems.push(TrackProblem::TakeoffBlocked {
                headroom_m,
                needed_m,
                by: by.map_or_else(|| "something".into(), |s| s.describe(t)),
            });
        }
        let takeoff = start + Vec3::Z * self.opts.takeoff_height_m;
        let crossings = best_crossings(t, self.opts.crossing_inset_m);
        let passes: Vec<PlannedPass> = t
            .resolved_order()
            .into_iter()
            .zip(crossings)
            .enumerate()
            .map(|(k, ((gi, sign), crossing))| self.runs(k, gi, sign, crossing))
            .collect();
        let mut paths = Vec::with_capacity(passes.len());
        let mut entry_s_m = Vec::with_capacity(passes.len());
        let mut from = (takeoff, "the take-off".to_string());
        for (k, pass) in passes.iter().enumerate() {
            let (path, entry_s) = self.path_into(k, pass, from.0, &from.1, false);
            paths.push(path);
            entry_s_m.push(entry_s);
            from = (pass.exit(), format!("gate \"{}\"", self.gate_id(pass)));
        }
        let (loop_path, loop_entry_s_m) = match passes.first() {
            Some(first) => self.path_into(0, first, from.0, &from.1, true),
            None => (Polyline::new(vec![takeoff]), 0.0),
        };
        let mut line = RacingLine {
            takeoff,
            passes,
            paths,
            loop_path,
            entry_s_m,
            loop_entry_s_m,
            problems: Vec::new(),
        };
        self.corners(&mut line);
        line.problems = self.problems;
        line
    }

    /// The pass with the longest runs (up to the wanted ones) that stay in the arena and clear
    /// of every solid but its own gate.
    fn runs(&mut self, k: usize, gate: usize, sign: f32, crossing: Vec3) -> PlannedPass {
        let g = &self.track.gates[gate];
        let travel = g.normal() * sign;
        // Never shorter than what clears the gate's own frame (and a centimetre), so each leg
        // starts and ends clear of it.
        let floor = g.depth_m / 2.0 + self.opts.clearance_m.max(self.opts.crossing_inset_m) + 0.01;
        let mut pass = PlannedPass {
            gate,
            crossing,
            travel,
            lateral: g.lateral(),
            half_opening_m: g.opening_m / 2.0,
            approach_run_m: floor,
            exit_run_m: floor,
        };
        for (side, dir, wanted) in [
            ("approach", -1.0, self.opts.approach_run_m),
            ("exit", 1.0, self.opts.exit_run_m),
        ] {
            let wanted = wanted.max(floor);
            let mut run = floor;
            let mut limit = None;
            for f in [1.0, 0.75, 0.5, 0.3, 0.0] {
                let r = floor + (wanted - floor) * f;
                let end = crossing + travel * dir * r;
                let blocked = if !self.inside(end) {
                    Some("the arena bounds".to_string())
                } else {
                    self.solids
                        .on_segment(crossing, end, self.opts.clearance_m, Some(gate))
                        .map(|s| s.describe(self.track))
                };
                match blocked {
                    None => {
                        run = r;
                        break;
                    }
                    Some(b) => {
                        limit.get_or_insert(b);
                    }
                }
            }
            if run < wanted - 1e-3 {
                self.problems.push(TrackProblem::ShortRun {
                    order_index: k,
                    gate: g.id.clone(),
                    side,
                    run_m: run,
                    wanted_m: wanted,
                    limited_by: limit.unwrap_or_else(|| "the arena bounds".into()),
                });
            }
            if dir < 0.0 {
                pass.approach_run_m = run;
            } else {
                pass.exit_run_m = run;
            }
        }
        pass
    }

    /// The path into pass `k` from `from` (named `from_name`), and the arc length of its entry.
    fn path_into(
        &mut self,
        k: usize,
        pass: &PlannedPass,
        from: Vec3,
        from_name: &str,
        next_lap: bool,
    ) -> (Polyline, f32) {
        let mut points = self.leg(from, pass.entry()).unwrap_or_else(|blocked_by| {
            self.problems.push(TrackProblem::GateUnreachable {
                order_index: k,
                gate: self.gate_id(pass),
                from: from_name.to_owned(),
                blocked_by,
                next_lap,
            });
            vec![from, pass.entry()]
        });
        points.dedup_by(|a, b| a.distance_squared(*b) < 1e-8);
        let entry_index = points.len() - 1;
        points.extend([pass.crossing, pass.exit()]);
        let line = Polyline::new(points);
        let entry_s = line.s_m[entry_index];
        (line, entry_s)
    }

    fn segment_free(&self, a: Vec3, b: Vec3) -> bool {
        self.inside(a)
            && self.inside(b)
            && self
                .solids
                .on_segment(a, b, self.opts.clearance_m, None)
                .is_none()
    }

    /// A collision-free polyline from `a` to `b`, or what blocks the straight line between them.
    fn leg(&mut self, a: Vec3, b: Vec3) -> Result<Vec<Vec3>, String> {
        if self.segment_free(a, b) {
            return Ok(vec![a, b]);
        }
        let blocked_by = self
            .solids
            .on_segment(a, b, self.opts.clearance_m, None)
            .map_or_else(
                || "the arena bounds".to_string(),
                |s| s.describe(self.track),
            );
        let grid = self.grid.get_or_insert_with(|| {
            grid::Grid::build(
                &self.solids,
                self.lo,
                self.hi,
                self.opts.clearance_m,
                self.opts.cell_m,
            )
        });
        let cells = grid.search(a, b).ok_or(blocked_by)?;
        let mut raw = Vec::with_capacity(cells.len() + 2);
        raw.push(a);
        raw.extend(cells);
        raw.push(b);
        Ok(self.shorten(&raw))
    }

    /// Greedy string pulling: from each kept point, the farthest point reached by a free
    /// straight line before the first blocked one.
    fn shorten(&self, raw: &[Vec3]) -> Vec<Vec3> {
        let mut out = vec![raw[0]];
        let mut i = 0;
        while i + 1 < raw.len() {
            let mut j = i + 1;
            while j + 1 < raw.len() && self.segment_free(raw[i], raw[j + 1]) {
                j += 1;
            }
            out.push(raw[j]);
            i = j;
        }
        out
    }

    /// Sets every vertex's corner speed (including the turn from one path into the next at a
    /// pass's exit) and reports the tight turns.
    fn corners(&mut self, line: &mut RacingLine) {
        let a = self.opts.lateral_accel_mps2;
        let n = line.paths.len();
        for k in 0..n {
            // The direction the line leaves pass k's exit in: the next path's first segment.
            let next = if k + 1 < n {
                &line.paths[k + 1]
            } else {
                &line.loop_path
            };
            let after = first_direction(next);
            set_corners(&mut line.paths[k], a, after);
        }
        // After the loop path comes pass 1's path, or the loop path again with a single pass.
        let after = line
            .paths
            .get(1)
            .and_then(first_direction)
            .or_else(|| first_direction(&line.loop_path));
        set_corners(&mut line.loop_path, a, after);
        // The start of each path is the previous one's exit: the same turn.
        for k in 1..n {
            let prev_end = *line.paths[k - 1]
                .corner_mps
                .last()
                .unwrap_or(&f32::INFINITY);
            line.paths[k].corner_mps[0] = prev_end;
        }
        if let Some(last) = line.paths.last() {
            line.loop_path.corner_mps[0] = *last.corner_mps.last().unwrap_or(&f32::INFINITY);
        }
        for (k, path) in line.paths.iter().enumerate() {
            // Interior vertices and the exit (whose turn leads into the next path).
            let next = line.paths.get(k + 1).unwrap_or(&line.loop_path);
            let n = path.points.len();
            let worst = (1..n)
                .map(|i| (path.corner_mps[i], i))
                .min_by(|x, y| x.0.total_cmp(&y.0));
            if let Some((speed, i)) = worst
                && speed < self.opts.tight_turn_mps
            {
                let d0 = (path.points[i] - path.points[i - 1]).normalize_or_zero();
                let d1 = if i + 1 < n {
                    (path.points[i + 1] - path.points[i]).normalize_or_zero()
                } else {
                    first_direction(next).unwrap_or(d0)
                };
                self.problems.push(TrackProblem::TightTurn {
                    order_index: k,
                    gate: self.gate_id(&line.passes[k]),
                    turn_deg: d0.dot(d1).clamp(-1.0, 1.0).acos().to_degrees(),
                    speed_mps: speed,
                });
            }
        }
    }
}

/// The shortest flyable path `track check` reports: the [`PlanOptions::tightest`] plan.
#[derive(Debug, Clone)]
pub struct ShortestPath {
    /// Length from the start pad through the last pass, m.
    pub length_m: f32,
    /// Length of one more lap, m.
    pub loop_length_m: f32,
    /// The plan it was measured on.
    pub line: RacingLine,
}

/// The tightest collision-free line through the order (see [`PlanOptions::tightest`]).
///
/// What it bounds: every lap through the openings that keeps one airframe radius from every
/// solid is at least about this long (the legs are searched on a 0.2 m grid and then pulled
/// straight, so the figure can exceed the true geometric minimum by a little; it ignores the
/// airframe's speed and turn limits, so real laps are longer).
pub fn shortest_path(track: &Track, airframe: &Airframe) -> ShortestPath {
    let line = plan(track, airframe, &PlanOptions::tightest(airframe));
    ShortestPath {
        length_m: line.length_m(),
        loop_length_m: line.loop_length_m(),
        line,
    }
}
