//! Gates, timing and lap metrics (the paper's Table I), plus recording.
//!
//! Pure: fed one step at a time with the drone's path segment and the sim's outcome.

pub mod journal;
mod record;

pub use journal::{JOURNAL_FILE, Journal, read_journal};
pub use record::{
    REPLAY_FORMAT_VERSION, RecordError, Replay, ReplayMismatch, TrajectoryHasher, TrajectorySample,
    read_trajectory_positions, write_trajectory_csv,
};

use crate::sim::{CrashReason, Solid, StepOutcome};
use crate::track::Track;
use glam::Vec3;
use serde::{Deserialize, Serialize};

/// Result of testing one path segment against one gate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneCrossing {
    /// +1 when crossed along the gate heading, −1 against it.
    pub sign: f32,
    /// Where the segment meets the gate plane, m.
    pub point: Vec3,
    /// True when that point lies inside the opening.
    pub inside_opening: bool,
}

/// Geometry of a gate as the race needs it.
#[derive(Debug, Clone, Copy)]
pub struct GatePlane {
    /// Centre of the opening, m.
    pub center: Vec3,
    /// Unit normal (forward travel direction).
    pub normal: Vec3,
    /// Unit lateral axis.
    pub lateral: Vec3,
    /// Half of the opening, m.
    pub half_opening_m: f32,
}

impl GatePlane {
    /// The crossing of the segment `p0 → p1` with this gate's plane, if the segment crosses it
    /// within the outer frame's reach (crossings far outside the gate are ignored).
    ///
    /// The front side is `normal · (p − centre) ≥ 0`; a segment ending exactly on the plane
    /// crosses it, one starting exactly on it does not (so no crossing is counted twice).
    pub fn crossing(&self, p0: Vec3, p1: Vec3) -> Option<PlaneCrossing> {
        let d0 = self.normal.dot(p0 - self.center);
        let d1 = self.normal.dot(p1 - self.center);
        if (d0 < 0.0) == (d1 < 0.0) {
            return None;
        }
        let t = d0 / (d0 - d1);
        let point = p0 + (p1 - p0) * t;
        let rel = point - self.center;
        let (u, v) = (self.lateral.dot(rel), rel.z);
        let reach = self.half_opening_m * 2.0;
        if u.abs() > reach || v.abs() > reach {
            return None;
        }
        Some(PlaneCrossing {
            sign: if d1 >= 0.0 { 1.0 } else { -1.0 },
            point,
            inside_opening: u.abs() <= self.half_opening_m && v.abs() <= self.half_opening_m,
        })
    }
}

/// Something that happened in the race.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum RaceEvent {
    /// The lap timer started (take-off).
    Started {
        /// Sim time, s.
        t_s: f64,
    },
    /// A gate passed in order.
    GatePassed {
        /// Lap, 1-based.
        lap: u32,
        /// Index into the track's order.
        order_index: usize,
        /// Gate id.
        gate: String,
        /// Sim time, s.
        t_s: f64,
    },
    /// A gate of the order skipped because a later one was passed.
    GateMissed {
        /// Lap, 1-based.
        lap: u32,
        /// Index into the track's order.
        order_index: usize,
        /// Gate id.
        gate: String,
        /// Sim time, s.
        t_s: f64,
    },
    /// A gate crossed in a valid direction but not ahead in the order (not counted).
    WrongOrder {
        /// Gate id.
        gate: String,
        /// Sim time, s.
        t_s: f64,
    },
    /// A gate crossed against every direction the order asks of it (not counted).
    ReversePass {
        /// Gate id.
        gate: String,
        /// Sim time, s.
        t_s: f64,
    },
    /// The drone touched something.
    Collision {
        /// What it touched.
        with: Solid,
        /// Sim time, s.
        t_s: f64,
    },
    /// The run ended in a crash.
    Crashed {
        /// Why.
        reason: CrashReason,
        /// Sim time, s.
        t_s: f64,
    },
    /// A lap was completed.
    LapCompleted {
        /// Lap, 1-based.
        lap: u32,
        /// Lap time, s.
        time_s: f64,
    },
}

/// One lap's metrics: the paper's Table I per lap, plus what went wrong.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct LapMetrics {
    /// Lap number, 1-based.
    pub lap: u32,
    /// Lap time, s (lap 1 from take-off; later laps from the previous lap's end).
    pub time_s: f64,
    /// Length of the flown path, m.
    pub path_length_m: f64,
    /// Path length over lap time, m/s.
    pub avg_speed_mps: f64,
    /// Highest speed, m/s.
    pub max_speed_mps: f64,
    /// Gates of the order passed.
    pub gates_passed: u32,
    /// Gates of the order skipped.
    pub gates_missed: u32,
    /// Wrong-order crossings.
    pub wrong_order: u32,
    /// Reverse crossings.
    pub reverse_passes: u32,
    /// Collisions that began during the lap.
    pub collisions: u32,
    /// True if the run crashed during this lap.
    pub crashed: bool,
    /// True if every entry of the order was passed or missed (the lap ended normally).
    pub completed: bool,
}

/// The race: progress through the order, the lap timer and the metrics.
#[derive(Debug, Clone)]
pub struct Race {
    planes: Vec<GatePlane>,
    ids: Vec<String>,
    order: Vec<(usize, f32)>,
    laps_target: u32,
    next: usize,
    lap: LapMetrics,
    lap_start_s: f64,
    started: bool,
    finished: bool,
    laps: Vec<LapMetrics>,
    events: Vec<RaceEvent>,
    last_collision: Option<(Solid, f64)>,
}

/// Contacts with the same solid closer together than this count as one collision, s.
pub const COLLISION_DEBOUNCE_S: f64 = 1.0;

impl Race {
    /// A race of `laps` laps on a checked track.
    pub fn new(track: &Track, laps: u32) -> Self {
        let planes = track
            .gates
            .iter()
            .map(|g| GatePlane {
                center: g.center(),
                normal: g.normal(),
                lateral: g.lateral(),
                half_opening_m: g.opening_m / 2.0,
            })
            .collect();
        Self {
            planes,
            ids: track.gates.iter().map(|g| g.id.clone()).collect(),
            order: track.resolved_order(),
            laps_target: laps.max(1),
            next: 0,
            lap: LapMetrics {
                lap: 1,
                ..Default::default()
            },
            lap_start_s: 0.0,
            started: false,
            finished: false,
            laps: Vec::new(),
            events: Vec::new(),
            last_collision: None,
        }
    }

    /// Starts the lap timer (normally at take-off). Idempotent.
    pub fn start(&mut self, t_s: f64) {
        if !self.started {
            self.started = true;
            self.lap_start_s = t_s;
            self.events.push(RaceEvent::Started { t_s });
        }
    }

    /// Feeds one step: the centre of mass moved from `p0` to `p1`, ending at time `t_s` with
    /// speed `speed_mps`; `outcome` is what the sim reported for that step.
    pub fn update(&mut self, t_s: f64, p0: Vec3, p1: Vec3, speed_mps: f32, outcome: &StepOutcome) {
        if !self.started || self.finished {
            return;
        }
        self.lap.path_length_m += (p1 - p0).length() as f64;
        self.lap.max_speed_mps = self.lap.max_speed_mps.max(speed_mps as f64);
        if let Some(with) = outcome.collision {
            // Sliding along a frame makes and breaks contact many times: one impact per solid
            // per debounce window.
            let repeat = self
                .last_collision
                .is_some_and(|(w, t)| w == with && t_s - t < COLLISION_DEBOUNCE_S);
            if !repeat {
                self.lap.collisions += 1;
                self.events.push(RaceEvent::Collision { with, t_s });
            }
            self.last_collision = Some((with, t_s));
        }
        for gi in 0..self.planes.len() {
            if let Some(c) = self.planes[gi].crossing(p0, p1) {
                if c.inside_opening {
                    self.on_crossing(gi, c.sign, t_s);
                }
            }
        }
        if let Some(reason) = outcome.crash {
            self.lap.crashed = true;
            self.events.push(RaceEvent::Crashed { reason, t_s });
            self.close_lap(t_s, false);
            self.finished = true;
        }
    }

    fn on_crossing(&mut self, gi: usize, sign: f32, t_s: f64) {
        if self.finished {
            return;
        }
        let gate = self.ids[gi].clone();
        let ahead = self.order[self.next..]
            .iter()
            .position(|&(g, s)| g == gi && s == sign);
        match ahead {
            Some(k) => {
                let j = self.next + k;
                for skipped in self.next..j {
                    self.lap.gates_missed += 1;
                    let id = self.ids[self.order[skipped].0].clone();
                    self.events.push(RaceEvent::GateMissed {
                        lap: self.lap.lap,
                        order_index: skipped,
                        gate: id,
                        t_s,
                    });
                }
                self.lap.gates_passed += 1;
                self.events.push(RaceEvent::GatePassed {
                    lap: self.lap.lap,
                    order_index: j,
                    gate,
                    t_s,
                });
                self.next = j + 1;
                if self.next == self.order.len() {
                    self.close_lap(t_s, true);
                }
            }
            None => {
                if self.order.iter().any(|&(g, s)| g == gi && s == sign) {
                    self.lap.wrong_order += 1;
                    self.events.push(RaceEvent::WrongOrder { gate, t_s });
                } else {
                    self.lap.reverse_passes += 1;
                    self.events.push(RaceEvent::ReversePass { gate, t_s });
                }
            }
        }
    }

    fn close_lap(&mut self, t_s: f64, completed: bool) {
        let mut lap = std::mem::take(&mut self.lap);
        lap.time_s = t_s - self.lap_start_s;
        lap.avg_speed_mps = if lap.time_s > 0.0 {
            lap.path_length_m / lap.time_s
        } else {
            0.0
        };
        lap.completed = completed;
        if completed {
            self.events.push(RaceEvent::LapCompleted {
                lap: lap.lap,
                time_s: lap.time_s,
            });
        }
        let number = lap.lap;
        self.laps.push(lap);
        self.lap = LapMetrics {
            lap: number + 1,
            ..Default::default()
        };
        self.lap_start_s = t_s;
        self.next = 0;
        if number >= self.laps_target {
            self.finished = true;
        }
    }

    /// Ends the race now (time limit, pilot gave up): the lap in progress is recorded as
    /// not completed. Idempotent.
    pub fn abandon(&mut self, t_s: f64) {
        if self.started && !self.finished {
            self.close_lap(t_s, false);
            self.finished = true;
        }
    }

    /// True once the timer runs.
    pub fn started(&self) -> bool {
        self.started
    }
    /// True once all laps are done, the run crashed or it was abandoned.
    pub fn finished(&self) -> bool {
        self.finished
    }
    /// Index into the order of the next gate to pass (this lap).
    pub fn next_order_index(&self) -> usize {
        self.next
    }
    /// Gate index of the next gate to pass, if the race is still on.
    pub fn next_gate(&self) -> Option<usize> {
        if self.finished {
            None
        } else {
            self.order.get(self.next).map(|&(g, _)| g)
        }
    }
    /// The lap in progress, 1-based.
    pub fn current_lap(&self) -> u32 {
        self.lap.lap
    }
    /// Metrics of the lap in progress (time and averages not yet final).
    pub fn lap_in_progress(&self) -> &LapMetrics {
        &self.lap
    }
    /// Time the current lap started, s.
    pub fn lap_start_s(&self) -> f64 {
        self.lap_start_s
    }
    /// Closed laps, in order.
    pub fn laps(&self) -> &[LapMetrics] {
        &self.laps
    }
    /// Everything that happened, in order.
    pub fn events(&self) -> &[RaceEvent] {
        &self.events
    }
}
