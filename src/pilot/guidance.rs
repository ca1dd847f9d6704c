//! Shared guidance for the bots: a racing line through the gates and the point to aim at.

use super::Observation;
use crate::track::{PathOptions, Track, shortest_path};
use glam::Vec3;

/// Distance before a gate at which the bots line up with its normal, m.
const LINE_UP_M: f32 = 3.0;
/// Distance before a gate from which the bots face along the gate, m.
const LOOK_AT_GATE_M: f32 = 5.0;
/// Distance past a gate the bots keep flying straight, m.
const FOLLOW_THROUGH_M: f32 = 0.8;

/// One pass of the racing line.
#[derive(Debug, Clone, Copy)]
pub struct RoutePass {
    /// Where to cross the gate plane, m.
    pub crossing: Vec3,
    /// Required travel direction (unit).
    pub travel: Vec3,
    /// The gate's lateral axis (unit).
    pub lateral: Vec3,
    /// Half of the opening, m.
    pub half_opening_m: f32,
}

/// The racing line: one crossing point per entry of the order.
#[derive(Debug, Clone)]
pub struct Route {
    /// Passes in order.
    pub passes: Vec<RoutePass>,
}

impl Route {
    /// The racing line of a checked track, from its shortest path, for an airframe radius (m).
    pub fn new(track: &Track, airframe_radius_m: f32) -> Self {
        // Aim a little inside the shortest line so small errors stay inside the opening.
        let sp = shortest_path(
            track,
            PathOptions {
                airframe_radius_m: airframe_radius_m + 0.2,
            },
        );
        let passes = track
            .resolved_order()
            .into_iter()
            .zip(sp.crossings)
            .map(|((gi, sign), crossing)| {
                let g = &track.gates[gi];
                RoutePass {
                    crossing,
                    travel: g.normal() * sign,
                    lateral: g.lateral(),
                    half_opening_m: g.opening_m / 2.0,
                }
            })
            .collect();
        Self { passes }
    }
}

/// Where a bot should go now.
#[derive(Debug, Clone, Copy)]
pub struct Guidance {
    /// The point to fly toward, m.
    pub aim: Vec3,
    /// The pass being flown.
    pub pass: RoutePass,
    /// Signed distance of the drone along the pass's travel direction from the crossing, m
    /// (negative before the gate).
    pub along_m: f32,
    /// Offset of the drone from the gate's axis through the crossing point, m.
    pub off_axis: Vec3,
    /// True in the last metres before the gate, where alignment matters.
    pub final_approach: bool,
}

impl Guidance {
    /// A velocity to fly, m/s: toward the aim at up to `cruise_mps`, slowing to `approach_mps`
    /// near the line-up point; on the final approach along the gate axis at `approach_mps` while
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
            // Slow down while off the axis: alignment first, speed second.
            let off = self.off_axis.length();
            let along_speed =
                approach_mps * (1.0 - off / align_tolerance_m).clamp(min_fraction, 1.0);
            // PD on the offset: the velocity across the axis damps the correction.
            let v_across = velocity - self.pass.travel * velocity.dot(self.pass.travel);
            let correction = (-self.off_axis * 1.5 - v_across * 0.8).clamp_length_max(1.5);
            return self.pass.travel * along_speed + correction;
        }
        // Brake early enough to arrive at the line-up distance at approach speed; the
        // position-hold shaper lags, so plan with part of its braking acceleration.
        let to_aim = self.aim - position;
        let to_line_up = (self.pass.crossing - position).length() - LINE_UP_M;
        let plan_brake = 0.5 * brake_mps2;
        let speed = cruise_mps
            .min((approach_mps * approach_mps + 2.0 * plan_brake * to_line_up.max(0.0)).sqrt());
        to_aim.normalize_or_zero() * speed
    }

    /// Heading to hold, rad: along the gate in its last metres, or when the wanted velocity
    /// `v_des` is slower than `min_speed_mps` horizontally; else along `v_des`.
    pub fn wanted_heading(&self, v_des: Vec3, min_speed_mps: f32) -> f32 {
        if self.along_m > -LOOK_AT_GATE_M || v_des.truncate().length() < min_speed_mps {
            self.pass.travel.y.atan2(self.pass.travel.x)
        } else {
            v_des.y.atan2(v_des.x)
        }
    }

    /// Guidance for the observation, or `None` once the race is over.
    pub fn compute(route: &Route, obs: &Observation) -> Option<Guidance> {
        let pass = *route.passes.get(obs.next_order_index?)?;
        let p = obs.state.position;
        let rel = p - pass.crossing;
        let along = rel.dot(pass.travel);
        let off_line = rel - pass.travel * along;
        let aim = if along > -0.3
            && along < FOLLOW_THROUGH_M
            && off_line.length() < pass.half_opening_m
        {
            // In the gate: keep going straight through.
            pass.crossing + pass.travel * (along + FOLLOW_THROUGH_M + 0.5)
        } else if along >= -0.3 {
            // On the wrong side: go round the frame, beside the gate and a little before it;
            // once before the plane the branches below line up again.
            let side = if rel.dot(pass.lateral) >= 0.0 {
                1.0
            } else {
                -1.0
            };
            pass.crossing - pass.travel * 0.5 + pass.lateral * side * (pass.half_opening_m + 1.5)
        } else if along < -LINE_UP_M {
            // Far: head for a point on the gate axis just inside the line-up distance.
            pass.crossing - pass.travel * (LINE_UP_M - 0.5)
        } else {
            // Final approach: a point on the gate axis ahead of the drone.
            pass.crossing + pass.travel * (along + 1.5).min(FOLLOW_THROUGH_M)
        };
        let final_approach =
            (-LINE_UP_M..FOLLOW_THROUGH_M).contains(&along) && off_line.length() < LINE_UP_M;
        Some(Guidance {
            aim,
            pass,
            along_m: along,
            off_axis: off_line,
            final_approach,
        })
    }
}
