//! Shared guidance for the bots: the planned racing line ([`crate::plan`]), where along it a bot
//! is, and the point and speed to aim at.

use super::Observation;
use crate::airframe::Airframe;
use crate::plan::{PlanOptions, PlannedPass, RacingLine, plan};
use crate::track::Track;
use glam::Vec3;

/// Largest distance from a gate's axis at which the final approach (alignment first) holds, m.
const LINE_UP_M: f32 = 3.0;
/// Distance before a gate from which the bots face along the gate, m.
const LOOK_AT_GATE_M: f32 = 5.0;
/// Distance before a gate within which a drone well off its axis backs away first, m.
const BACK_OFF_WITHIN_M: f32 = 0.9;
/// "Well off the axis": this fraction of half the opening.
const BACK_OFF_FRACTION: f32 = 0.6;
/// Speed of that backing away, m/s.
const BACK_OFF_MPS: f32 = 0.5;
/// Slowest the line's speed limit asks for, m/s (a crawl, never a stop).
const MIN_LINE_SPEED_MPS: f32 = 0.8;
/// How far ahead along the line a pilot looks to choose a heading, m.
pub const LOOK_AHEAD_M: f32 = 5.0;
/// Distance past a gate the bots keep flying straight, m.
const FOLLOW_THROUGH_M: f32 = 0.8;

/// The racing line a bot flies, with the airframe limits the guidance respects.
#[derive(Debug, Clone)]
pub struct Route {
    /// The plan.
    pub line: RacingLine,
    brake_mps2: f32,
    max_climb_mps: f32,
    max_descent_mps: f32,
}

impl Route {
    /// The racing line of a checked track for an airframe, planned with `opts` (each bot has
    /// its own: [`PlanOptions::racing`], [`PlanOptions::gaze_bot`]). A track the planner finds
    /// problems with still gets a line (straight where no way was found); the run then ends as
    /// stuck or crashed, with a stated outcome.
    pub fn new(track: &Track, airframe: &Airframe, opts: &PlanOptions) -> Self {
        let c = &airframe.controller;
        Self {
            line: plan(track, airframe, opts),
            brake_mps2: c.brake_accel_mps2,
            max_climb_mps: c.max_climb_mps,
            max_descent_mps: c.max_descent_mps,
        }
    }
}

/// Where along the racing line a bot is: the pass it flies toward, whether a lap is behind it,
/// and its arc length on that pass's path. Each bot keeps one and hands it to
/// [`Guidance::compute`] every decision.
#[derive(Debug, Clone, Copy, Default)]
pub struct Progress {
    pass: Option<usize>,
    later_lap: bool,
    s_m: f32,
    /// On the final approach of this pass since the last decision (it holds until the gate is
    /// passed, the drone ends up beside it or strays from its axis).
    lined_up: bool,
}

/// Where a bot should go now.
#[derive(Debug, Clone, Copy)]
pub struct Guidance {
    /// The point to fly toward at and around a gate, m (on the way, where [`Guidance::line`]
    /// is followed instead, the line a metre ahead).
    pub aim: Vec3,
    /// The pass being flown.
    pub pass: PlannedPass,
    /// Signed distance of the drone along the pass's travel direction from the crossing, m
    /// (negative before the gate).
    pub along_m: f32,
    /// Offset of the drone from the gate's axis through the crossing point, m.
    pub off_axis: Vec3,
    /// True in the last metres before the gate, where alignment matters.
    pub final_approach: bool,
    /// Fastest speed the line allows here: the turns ahead and the climb or descent rate, m/s.
    pub speed_limit_mps: f32,
    /// Distance along the line to the start of the straight run before the gate, m (0 once
    /// there).
    pub to_entry_m: f32,
    /// From the drone to the line [`LOOK_AHEAD_M`] ahead, m: where a pilot looks.
    pub look: Vec3,
    /// On the way between gates: the nearest point of the line (m) and its direction there
    /// (unit), which [`Guidance::desired_velocity`] follows; `None` at and around a gate.
    pub line: Option<(Vec3, Vec3)>,
}

impl Guidance {
    /// A velocity to fly, m/s: along the line (or toward the aim, around a gate) at up to
    /// `cruise_mps` and the line's speed limit, slowing to `approach_mps` at the start of the
    /// gate's straight run; on the final approach along the gate axis at `approach_mps` while
    /// closing any offset from the axis (damped by the drone's `velocity` across it). The speed
    /// along the axis falls linearly with the offset, to `min_fraction` of `approach_mps` at
    /// `align_tolerance_m`.
    pub fn desired_velocity(
        &self,
        position: Vec3,
        velocity: Vec3,
        cruise_mps: f32,
        approach_mps: f32,
        brake_mps2: f32,
        align_tolerance_m: f32,
        min_fraction: f32,
    ) -> Vec3 {
        if self.final_approach {
            // Slow down while off the axis: alignment first, speed second; close to the
            // plane and well off the axis, back away from the frame while correcting.
            let off = self.off_axis.length();
            let along_speed = if self.along_m > -BACK_OFF_WITHIN_M
                && off > BACK_OFF_FRACTION * self.pass.half_opening_m
            {
                -BACK_OFF_MPS
            } else {
                approach_mps * (1.0 - off / align_tolerance_m).clamp(min_fraction, 1.0)
            };
            // PD on the offset: the velocity across the axis damps the correction.
            let v_across = velocity - self.pass.travel * velocity.dot(self.pass.travel);
            let correction = (-self.off_axis * 1.5 - v_across * 0.8).clamp_length_max(1.5);
            return self.pass.travel * along_speed + correction;
        }
        // Brake early enough to arrive at the straight run at approach speed; the
        // position-hold shaper lags, so plan with part of its braking acceleration.
        let plan_brake = 0.5 * brake_mps2;
        let speed = cruise_mps
            .min(self.speed_limit_mps.max(MIN_LINE_SPEED_MPS))
            .min((approach_mps * approach_mps + 2.0 * plan_brake * self.to_entry_m).sqrt());
        match self.line {
            // Along the line, steering back onto it (damped by the velocity across it).
            Some((here, tangent)) => {
                let off = position - here;
                let cross = off - tangent * off.dot(tangent);
                let v_across = velocity - tangent * velocity.dot(tangent);
                let correction = (-cross * 1.2 - v_across * 0.6).clamp_length_max(2.0);
                tangent * speed + correction
            }
            None => (self.aim - position).normalize_or_zero() * speed,
        }
    }

    /// Heading to hold, rad: along the gate in its last metres, or when the wanted velocity
    /// `v_des` is slower than `min_speed_mps` horizontally; else toward the line a few metres
    /// ahead (steadier than `v_des` where the line bends).
    pub fn wanted_heading(&self, v_des: Vec3, min_speed_mps: f32) -> f32 {
        if self.along_m > -LOOK_AT_GATE_M || v_des.truncate().length() < min_speed_mps {
            self.pass.travel.y.atan2(self.pass.travel.x)
        } else if self.look.truncate().length() > 0.5 {
            self.look.y.atan2(self.look.x)
        } else {
            v_des.y.atan2(v_des.x)
        }
    }

    /// Guidance for the observation, or `None` once the race is over; moves `progress` along
    /// the line.
    pub fn compute(route: &Route, progress: &mut Progress, obs: &Observation) -> Option<Guidance> {
        let k = obs.next_order_index?;
        let pass = *route.line.passes.get(k)?;
        let later_lap = obs.lap > 1;
        if progress.pass != Some(k) || progress.later_lap != later_lap {
            progress.later_lap = later_lap;
            progress.pass = Some(k);
            progress.s_m = 0.0;
            progress.lined_up = false;
        }
        let (path, entry_s) = route.line.path(k, progress.later_lap);
        let p = obs.state.position;
        progress.s_m = path.nearest_s(p, progress.s_m - 1.0, progress.s_m + 3.0);
        let rel = p - pass.crossing;
        let along = rel.dot(pass.travel);
        let off_line = rel - pass.travel * along;
        let off = off_line.length();
        let in_gate = along > -0.3 && along < FOLLOW_THROUGH_M && off < pass.half_opening_m;
        // Past the plane without passing, or clearly beside the frame at it.
        let beside =
            !in_gate && (along > 0.0 || (along >= -0.3 && off >= pass.half_opening_m + 0.8));
        let final_approach = !in_gate
            && !beside
            && off < LINE_UP_M
            && (progress.lined_up || progress.s_m >= entry_s - 0.5);
        progress.lined_up = final_approach;
        let aim = if in_gate {
            // In the gate: keep going straight through.
            pass.crossing + pass.travel * (along + FOLLOW_THROUGH_M + 0.5)
        } else if beside {
            // Beside or past the gate without passing it: go round the frame, beside the gate
            // and a little before it, then take the straight run again.
            progress.s_m = progress.s_m.min(entry_s);
            let side = if rel.dot(pass.lateral) >= 0.0 {
                1.0
            } else {
                -1.0
            };
            pass.crossing - pass.travel * 0.5 + pass.lateral * side * (pass.half_opening_m + 1.5)
        } else if final_approach {
            // Final approach: a point on the gate axis ahead of the drone.
            pass.crossing + pass.travel * (along + 1.5).min(FOLLOW_THROUGH_M)
        } else {
            // On the way the velocity follows `line`; the aim is the line a metre ahead.
            path.at(progress.s_m + 1.0)
        };
        let on_way = !in_gate && !beside && !final_approach;
        let line = on_way.then(|| {
            let here = path.at(progress.s_m);
            let tangent = (path.at(progress.s_m + 0.5) - here)
                .try_normalize()
                .unwrap_or(pass.travel);
            (here, tangent)
        });
        let dir = match line {
            Some((_, t)) => t,
            None => (aim - p).normalize_or_zero(),
        };
        let climb_limit = if dir.z > 1e-3 {
            route.max_climb_mps / dir.z
        } else if dir.z < -1e-3 {
            route.max_descent_mps / -dir.z
        } else {
            f32::INFINITY
        };
        Some(Guidance {
            aim,
            pass,
            along_m: along,
            off_axis: off_line,
            final_approach,
            speed_limit_mps: path
                .speed_limit_mps(progress.s_m, 0.5 * route.brake_mps2)
                .min(climb_limit),
            to_entry_m: (entry_s - progress.s_m).max(0.0),
            look: path.at(progress.s_m + LOOK_AHEAD_M) - p,
            line,
        })
    }
}
