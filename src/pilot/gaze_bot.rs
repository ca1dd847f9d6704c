//! A model of an eye-control user: only the ten discrete actions, chosen at a bounded rate,
//! applied after a reaction delay, and sometimes misrecognised.

use super::{Guidance, Observation, Pilot, Progress, Route};
use crate::airframe::{Airframe, ControllerParams};
use crate::control::wrap_angle;
use crate::control::{ActionMagnitudes, ActionMapper, Command, Confusion, FlightPhase, GazeAction};
use crate::plan::PlanOptions;
use crate::rng::Rng;
use std::collections::VecDeque;

/// Tunable behaviour of the gaze bot.
#[derive(Debug, Clone, PartialEq)]
pub struct GazeBotParams {
    /// Decisions per second (a person changes gaze action a few times a second).
    pub decision_rate_hz: f32,
    /// Delay from seeing to the action taking effect, s.
    pub reaction_delay_s: f32,
    /// Probability that an emitted action is replaced by another (never by `raise`); used
    /// when no measured `confusion` is given.
    pub misclassification_rate: f32,
    /// Measured misreadings (from `gazerace gaze eval`): each decision is read as the matrix
    /// says, instead of at `misclassification_rate`.
    pub confusion: Option<std::sync::Arc<Confusion>>,
    /// Stick magnitudes per action.
    pub magnitudes: ActionMagnitudes,
    /// Time the pilot knows its controller takes from performing an action to the drone
    /// feeling it, s, on top of the reaction delay; its predictions allow for it, as a person
    /// learns their controller's lag. 0 for the statistical bot (its misreadings come without
    /// delay); the eye bot sets the gaze filter's latency.
    pub controller_latency_s: f32,
}

impl Default for GazeBotParams {
    fn default() -> Self {
        Self {
            decision_rate_hz: 5.0,
            reaction_delay_s: 0.3,
            misclassification_rate: 0.05,
            confusion: None,
            magnitudes: ActionMagnitudes::default(),
            controller_latency_s: 0.0,
        }
    }
}

/// Heading error that starts a yaw correction on the way, rad; the correction stops at a third
/// of it.
const YAW_START_RAD: f32 = 0.5;
/// Heading error that starts (and, with no hysteresis, stops) a yaw correction once lined up,
/// rad.
const YAW_START_LINED_UP_RAD: f32 = 0.1;
/// Approach speed in the last metres before a gate, m/s.
const APPROACH_SPEED_MPS: f32 = 2.0;
/// Weight of vertical velocity errors against horizontal ones when choosing an action.
const VERTICAL_WEIGHT: f32 = 3.0;
/// Share of the room between the airframe and the frame a lined-up drone may be off the
/// gate's axis (where it would come to rest).
const LINE_UP_TOLERANCE: f32 = 0.6;
/// Wanted speed below which the bot holds (center), m/s.
const HOLD_BELOW_MPS: f32 = 0.25;

/// The gaze bot. Deterministic for a given seed.
pub struct GazeBot {
    params: GazeBotParams,
    route: Route,
    progress: Progress,
    rng: Rng,
    mapper: ActionMapper,
    next_decision_s: f64,
    pending: VecDeque<(f64, GazeAction)>,
    current: GazeAction,
    /// The action performed before `current`, and when `current` began, s: until the
    /// controller's latency has passed, the drone still feels the one before.
    previous: GazeAction,
    current_since_s: f64,
    controller: ControllerParams,
    radius_m: f32,
}

impl GazeBot {
    /// A gaze bot for this track and airframe.
    pub fn new(
        track: &crate::track::Track,
        airframe: &Airframe,
        params: GazeBotParams,
        seed: u64,
    ) -> Self {
        Self {
            mapper: ActionMapper::new(params.magnitudes),
            params,
            route: Route::new(track, airframe, &PlanOptions::gaze_bot(airframe)),
            progress: Progress::default(),
            rng: Rng::fork(seed, "gaze-bot"),
            next_decision_s: 0.0,
            pending: VecDeque::new(),
            current: GazeAction::Center,
            previous: GazeAction::Center,
            current_since_s: 0.0,
            controller: airframe.controller.clone(),
            radius_m: airframe.span_m() / 2.0,
        }
    }

    fn decide(&mut self, obs: &Observation) -> GazeAction {
        match (obs.phase, obs.next_order_index) {
            (FlightPhase::Disarmed, Some(_)) => return GazeAction::Raise,
            (FlightPhase::Flying, None) => return GazeAction::Raise,
            (FlightPhase::Flying, Some(_)) => {}
            _ => return GazeAction::Center,
        }
        let Some(mut g) = Guidance::compute(&self.route, &mut self.progress, obs) else {
            return GazeAction::Center;
        };
        // Decide for where the drone will be when this decision takes effect, with the
        // actions already decided but not yet felt; on the final approach, for where it would
        // then come to rest across the gate's axis. A person anticipates like this, or
        // overshoots every correction by the reaction delay.
        let s = obs.state;
        let (p_effect, rest) = self.predict(s, obs.t_s);
        if g.final_approach {
            let off = rest - g.pass.crossing;
            g.off_axis = off - g.pass.travel * off.dot(g.pass.travel);
        }
        let top = self.action_velocity(GazeAction::Wide).x;
        let v_des = g.desired_velocity(
            p_effect,
            s.velocity,
            top,
            APPROACH_SPEED_MPS,
            self.controller.brake_accel_mps2,
            0.6,
            0.15,
        );
        let want_heading = g.wanted_heading(v_des, 0.3);
        let yaw = s.yaw();
        let yaw_err = wrap_angle(want_heading - yaw);
        let yaw_action = if yaw_err > 0.0 {
            GazeAction::FarLeft
        } else {
            GazeAction::FarRight
        };
        // Yawing stops the drone: turn only for large errors on the way, and finely once
        // lined up (the side corrections are in the body frame).
        let start = if g.final_approach {
            YAW_START_LINED_UP_RAD
        } else {
            YAW_START_RAD
        };
        let yaw_thr = if self.current == yaw_action && !g.final_approach {
            start / 3.0
        } else {
            start
        };
        if yaw_err.abs() > yaw_thr && g.along_m < -0.5 {
            return yaw_action;
        }
        if g.final_approach {
            return self.line_up(&g, yaw, s.velocity);
        }
        // The action that moves most along the wanted velocity (height errors weigh more: the
        // openings are small and climbing is slow); the current action is favoured a little.
        // Small wants hold (center): a person nudges with short glances, not with half-actions.
        let body = glam::Quat::from_rotation_z(yaw);
        let mut want = body.inverse() * v_des;
        want.z *= VERTICAL_WEIGHT;
        let score = |a: GazeAction| {
            let dir = self.action_velocity(a).normalize_or_zero();
            let s = want.dot(dir);
            if a == self.current { s * 1.15 } else { s }
        };
        let best = MOVES
            .into_iter()
            .max_by(|a, b| score(*a).total_cmp(&score(*b)))
            .unwrap_or(GazeAction::Center);
        if score(best) < HOLD_BELOW_MPS {
            GazeAction::Center
        } else {
            best
        }
    }

    /// Where the drone will be when a decision made at `t_s` takes effect, and where it would
    /// come to rest if it then held (center), m: the actions already decided are played
    /// forward, each moving the velocity toward what it asks for at the controller's
    /// acceleration limits.
    fn predict(&self, s: &crate::control::DroneState, t_s: f64) -> (glam::Vec3, glam::Vec3) {
        let c = &self.controller;
        let body = glam::Quat::from_rotation_z(s.yaw());
        let lag = self.params.controller_latency_s as f64;
        let effect_s = t_s + self.params.reaction_delay_s as f64 + lag;
        let (mut p, mut v) = (s.position, s.velocity);
        let mut step = |action: GazeAction, from_s: f64, to_s: f64| {
            let dt = (to_s - from_s).max(0.0) as f32;
            if dt <= 0.0 {
                return;
            }
            let dv = body * self.action_velocity(action) - v;
            let dv_h = dv.truncate().clamp_length_max(c.max_accel_mps2 * dt);
            let dv_z =
                dv.z.clamp(-c.max_accel_z_mps2 * dt, c.max_accel_z_mps2 * dt);
            let v_next = v + dv_h.extend(dv_z);
            p += (v + v_next) * 0.5 * dt;
            v = v_next;
        };
        let mut from = t_s;
        let mut action = self.current;
        // The action performed last is not felt until the controller's latency has passed:
        // the one before it flies until then.
        let felt_s = self.current_since_s + lag;
        if felt_s > t_s {
            let until = felt_s.min(effect_s);
            step(self.previous, from, until);
            from = until;
        }
        for &(at, next) in &self.pending {
            let at = (at + lag).min(effect_s);
            step(action, from, at);
            from = at;
            action = next;
        }
        step(action, from, effect_s);
        let h = v.truncate();
        let stop = (h * h.length() / (2.0 * c.brake_accel_mps2))
            .extend(v.z * v.z.abs() / (2.0 * c.max_accel_z_mps2));
        (p, p + stop)
    }

    /// On the final approach, like a person: height first, then the side, each only while
    /// the drone would come to rest outside the tolerance; forward once lined up, as fast as
    /// the room after the gate allows.
    fn line_up(&self, g: &Guidance, yaw: f32, velocity: glam::Vec3) -> GazeAction {
        let tol = ((g.pass.half_opening_m - self.radius_m) * LINE_UP_TOLERANCE).max(0.1);
        let e = glam::Quat::from_rotation_z(yaw).inverse() * g.off_axis;
        if e.z.abs() > tol {
            if e.z > 0.0 {
                GazeAction::Down
            } else {
                GazeAction::Up
            }
        } else if e.y.abs() > tol {
            if e.y > 0.0 {
                GazeAction::Right
            } else {
                GazeAction::Left
            }
        } else if self.too_fast_for_the_exit(g, velocity) {
            GazeAction::Center
        } else {
            GazeAction::Wide
        }
    }

    /// True when, at this speed along the gate, the drone could not stop within the straight
    /// room left before and after the gate (a person eases off when something stands right
    /// behind it).
    fn too_fast_for_the_exit(&self, g: &Guidance, velocity: glam::Vec3) -> bool {
        let v = velocity.dot(g.pass.travel).max(0.0);
        let delay_s = self.params.reaction_delay_s + self.params.controller_latency_s;
        let stop = v * delay_s + v * v / (2.0 * self.controller.brake_accel_mps2);
        stop > -g.along_m + g.pass.exit_run_m
    }

    /// Steady velocity an action holds, body frame (x forward, y left, z up), m/s.
    fn action_velocity(&self, a: GazeAction) -> glam::Vec3 {
        let st = self.params.magnitudes.sticks(a);
        let vz = self.controller.climb_rate_mps(st.throttle);
        glam::Vec3::new(
            st.pitch * self.controller.max_speed_mps,
            -st.roll * self.controller.max_speed_mps,
            vz,
        )
    }
}

/// The actions that move the drone without turning it.
const MOVES: [GazeAction; 6] = [
    GazeAction::Wide,
    GazeAction::Squint,
    GazeAction::Left,
    GazeAction::Right,
    GazeAction::Up,
    GazeAction::Down,
];

impl Pilot for GazeBot {
    fn name(&self) -> &str {
        "gaze-bot"
    }

    fn command(&mut self, obs: &Observation) -> Command {
        if obs.t_s >= self.next_decision_s {
            self.next_decision_s = obs.t_s + 1.0 / self.params.decision_rate_hz as f64;
            let mut a = self.decide(obs);
            if let Some(c) = &self.params.confusion {
                a = c.misread(a, &mut self.rng);
            } else if a != GazeAction::Raise && self.rng.chance(self.params.misclassification_rate)
            {
                let others: Vec<GazeAction> = GazeAction::ALL
                    .into_iter()
                    .filter(|&o| o != a && o != GazeAction::Raise)
                    .collect();
                a = others[self.rng.below(others.len() as u32) as usize];
            }
            self.pending
                .push_back((obs.t_s + self.params.reaction_delay_s as f64, a));
        }
        while let Some(&(t, a)) = self.pending.front() {
            if t > obs.t_s {
                break;
            }
            if a != self.current {
                self.previous = self.current;
                self.current = a;
                self.current_since_s = t;
            }
            self.pending.pop_front();
        }
        self.mapper.command(Some(self.current))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::DroneState;
    use glam::{Quat, Vec3};

    fn bot(lag_s: f32) -> GazeBot {
        let airframe = Airframe::default_iris();
        let text = std::fs::read_to_string("tracks/gazerace.ron").unwrap();
        let track = crate::track::Track::from_ron_str(
            &text,
            std::path::Path::new("gazerace.ron"),
            airframe.span_m(),
        )
        .unwrap();
        let params = GazeBotParams {
            controller_latency_s: lag_s,
            ..GazeBotParams::default()
        };
        GazeBot::new(&track, &airframe, params, 1)
    }

    #[test]
    fn a_known_controller_lag_is_allowed_for_in_the_prediction() {
        let hover = DroneState {
            position: Vec3::new(0.0, 0.0, 2.0),
            velocity: Vec3::ZERO,
            attitude: Quat::IDENTITY,
            body_rates: Vec3::ZERO,
            height_m: 2.0,
            on_ground: false,
        };
        // Forward was performed from t = 1 s on; the prediction is made at t = 1.05 s.
        let forward_since = |mut b: GazeBot| {
            b.previous = GazeAction::Center;
            b.current = GazeAction::Wide;
            b.current_since_s = 1.0;
            b.predict(&hover, 1.05).0.x
        };
        let prompt = forward_since(bot(0.0));
        let lagged = forward_since(bot(0.2));
        // Without lag the drone accelerates from now on for the reaction delay (0.3 s); with a
        // known 0.2 s lag it hovers another 0.15 s, then accelerates for 0.35 s.
        assert!(prompt > 0.05, "{prompt}");
        assert!(
            lagged > prompt,
            "{lagged} vs {prompt}: a longer horizon goes further"
        );
        let c = &Airframe::default_iris().controller;
        let accel_only = |t: f32| 0.5 * c.max_accel_mps2 * t * t;
        assert!((prompt - accel_only(0.3)).abs() < 0.02, "{prompt}");
        assert!((lagged - accel_only(0.35)).abs() < 0.02, "{lagged}");
    }
}
