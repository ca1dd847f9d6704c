//! A model of an eye-control user: only the ten discrete actions, chosen at a bounded rate,
//! applied after a reaction delay, and sometimes misrecognised. It decides with a feel for the
//! drone ([`Feel`]): a copy of how the drone answers the sticks that flew, played forward to
//! where the drone will be, and head, when a decision is felt.

use super::feel::{Feel, Targets};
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
    /// What the bot's feel for the drone is a copy of ([`Feel`]); the pilot builders narrow
    /// it to the drone flown ([`Feel::within`]).
    pub feel: Feel,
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
            feel: Feel::PositionHold,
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

/// Time step of the bot's prediction of the drone's response, s.
const PREDICT_STEP_S: f32 = 0.02;
/// Longest hold the prediction plays to find where the drone comes to rest, s.
const REST_HORIZON_S: f32 = 4.0;

/// Time constant with which the felt position target settles on a drone held still, s.
const SETTLE_TIME_CONSTANT_S: f32 = 0.5;
/// Longest forward flight [`GazeBot::clear_through`] plays toward the gate's plane, s.
const CROSSING_HORIZON_S: f32 = 2.5;
/// Share of the room between the airframe and the frame the predicted path may use on its
/// way through a gate.
const CLEAR_SHARE: f32 = 0.9;
/// How far before a gate's plane [`GazeBot::clear_through`] asks the path to be inside the
/// opening, m (the frame's depth and the airframe's radius, with a margin).
const CHECK_BEFORE_PLANE_M: f32 = 1.0;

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
    /// Position hold's targets, kept from the sticks flown ([`Self::feel`]).
    felt: Targets,
    /// Sim time of the last command, s, and the sticks flown from then on (its own, or those
    /// [`Self::flown`] was told).
    last_command: Option<(f64, crate::control::Sticks)>,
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
            // Replaced by the first observation (the drone is on the ground then).
            felt: Targets {
                p: glam::Vec3::ZERO,
                v: glam::Vec3::ZERO,
                a: glam::Vec3::ZERO,
                yaw: 0.0,
            },
            last_command: None,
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
        let (p_effect, rest, yaw_effect) = self.predict(obs.t_s, None);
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
        let yaw_err = wrap_angle(want_heading - yaw_effect);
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
            return self.line_up(&g, s, obs.t_s, yaw);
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

    /// Where the drone will be when a decision made at `t_s` takes effect and where it would
    /// come to rest if it then held (center), m, and its heading then, rad (see
    /// [`Self::at_effect`]). With `pulse`, that action is performed for one decision period
    /// from then on before the drone holds: what a short glance would do.
    fn predict(&self, t_s: f64, pulse: Option<GazeAction>) -> (glam::Vec3, glam::Vec3, f32) {
        let mut m = self.at_effect(t_s);
        let (at_effect, yaw) = (m.p, m.yaw);
        if let Some(a) = pulse {
            self.advance(&mut m, a, 1.0 / self.params.decision_rate_hz.max(0.1));
        }
        // Then holding until the drone has (nearly) stopped.
        let mut held_s = 0.0;
        while held_s < REST_HORIZON_S && (m.v.length() > 0.05 || m.a.length() > 0.2) {
            self.advance(&mut m, GazeAction::Center, PREDICT_STEP_S);
            held_s += PREDICT_STEP_S;
        }
        (at_effect, m.p, wrap_angle(yaw))
    }

    /// Position hold's targets when a decision made at `t_s` takes effect: the actions
    /// already decided are played forward from the targets as felt now ([`Self::advance`]).
    /// Without the response's lag every correction overshoots, and without the heading's
    /// share every turn.
    fn at_effect(&self, t_s: f64) -> Targets {
        let lag = self.params.controller_latency_s as f64;
        let effect_s = t_s + self.params.reaction_delay_s as f64 + lag;
        let mut m = self.felt;
        let mut from = t_s;
        let mut action = self.current;
        // The action performed last is not felt until the controller's latency has passed:
        // the one before it flies until then.
        let felt_s = self.current_since_s + lag;
        if felt_s > t_s {
            let until = felt_s.min(effect_s);
            self.advance(&mut m, self.previous, (until - from) as f32);
            from = until;
        }
        for &(at, next) in &self.pending {
            let at = (at + lag).min(effect_s);
            self.advance(&mut m, action, (at - from) as f32);
            from = at;
            action = next;
        }
        self.advance(&mut m, action, (effect_s - from) as f32);
        m
    }

    /// Plays `action` for `duration_s` through position hold's response
    /// ([`crate::control::shape_velocity_response`], the controller's own shaping) and its
    /// yaw rate.
    fn advance(&self, m: &mut Targets, action: GazeAction, duration_s: f32) {
        let sticks = self.params.magnitudes.sticks(action);
        let mut left = duration_s.max(0.0);
        while left > 1e-6 {
            let dt = left.min(PREDICT_STEP_S);
            left -= dt;
            m.answer(self.params.feel, &self.controller, &sticks, dt);
        }
    }

    /// Tells the bot which sticks fly from `t_s` on when something else turns its decisions
    /// into commands (the eye pipeline reads them from a face, and misreads or lags): its
    /// feel for the drone then follows what flew, not what it meant, as a person sees the
    /// recognised action on the screen. Call it after [`Pilot::command`] in the same step.
    pub fn flown(&mut self, t_s: f64, sticks: crate::control::Sticks) {
        self.last_command = Some((t_s, sticks));
    }

    /// Brings the felt targets up to `obs`: the sticks last returned were flown since the
    /// last command; on the ground, taking off or landing the targets rest where the drone
    /// is, and held still they settle on it; like the controller's, they stay within its
    /// leashes of the drone. For any other [`Feel`] position and velocity are the drone's
    /// own, seen.
    fn feel(&mut self, obs: &Observation) {
        let s = obs.state;
        match (obs.phase, self.last_command) {
            (FlightPhase::Flying, Some((t, sticks))) => {
                let dt = (obs.t_s - t) as f32;
                if dt > 0.0 {
                    let mut m = self.felt;
                    m.answer(self.params.feel, &self.controller, &sticks, dt);
                    // Held still, the drone shows where its target is: the feel drifts there
                    // (after a take-off, or a target the controller drew back to the drone).
                    if m.v.length() < 0.05 && m.a.length() < 0.1 {
                        m.p += (s.position - m.p) * (dt / SETTLE_TIME_CONSTANT_S).min(1.0);
                    }
                    self.felt = m;
                }
            }
            _ => self.felt = Targets::at_rest(s),
        }
        if self.params.feel != Feel::PositionHold {
            // No copy of this drone's targets: from where it is and how it moves, seen.
            self.felt.p = s.position;
            self.felt.v = s.velocity;
        }
        let lead = self.felt.p - s.position;
        if lead.length() > self.controller.leash_m {
            self.felt.p = s.position + lead.normalize() * self.controller.leash_m;
        }
        let yaw_err = wrap_angle(self.felt.yaw - s.yaw());
        if yaw_err.abs() > crate::control::YAW_LEASH_RAD {
            self.felt.yaw = wrap_angle(s.yaw() + crate::control::YAW_LEASH_RAD * yaw_err.signum());
        }
    }

    /// True when going forward from the decision's effect on would carry the drone through
    /// the gate's plane clear of the frame: the predicted path's largest offset from the axis
    /// over the last [`CHECK_BEFORE_PLANE_M`] before the plane stays inside the opening less
    /// the airframe's radius (with a margin).
    /// Resting on the axis is not enough while the drone still drifts across it.
    /// Forward is flown along the axis here: a heading a little off is corrected on the way.
    fn clear_through(&self, g: &Guidance, t_s: f64) -> bool {
        let clear = (g.pass.half_opening_m - self.radius_m) * CLEAR_SHARE;
        let mut m = self.at_effect(t_s);
        m.yaw = g.pass.travel.y.atan2(g.pass.travel.x);
        let mut flown_s = 0.0;
        loop {
            let rel = m.p - g.pass.crossing;
            let along = rel.dot(g.pass.travel);
            let off = rel - g.pass.travel * along;
            let side = off.dot(g.pass.lateral);
            let up = off.z;
            if along > -CHECK_BEFORE_PLANE_M && (side.abs() > clear || up.abs() > clear) {
                return false;
            }
            if along >= 0.0 || flown_s >= CROSSING_HORIZON_S {
                return true;
            }
            self.advance(&mut m, GazeAction::Wide, PREDICT_STEP_S);
            flown_s += PREDICT_STEP_S;
        }
    }

    /// On the final approach, like a person: height first, then the side, each only while
    /// the drone would come to rest outside the tolerance and a glance that way would bring
    /// it to rest nearer the axis (a correction smaller than a glance's is left alone, not
    /// overshot to the other side and back); forward once lined up, as fast as the room
    /// after the gate allows.
    fn line_up(
        &self,
        g: &Guidance,
        s: &crate::control::DroneState,
        t_s: f64,
        yaw: f32,
    ) -> GazeAction {
        let tol = ((g.pass.half_opening_m - self.radius_m) * LINE_UP_TOLERANCE).max(0.1);
        let to_body = glam::Quat::from_rotation_z(yaw).inverse();
        let e = to_body * g.off_axis;
        let after_glance = |a: GazeAction| {
            let (_, rest, _) = self.predict(t_s, Some(a));
            let off = rest - g.pass.crossing;
            to_body * (off - g.pass.travel * off.dot(g.pass.travel))
        };
        if e.z.abs() > tol {
            let a = if e.z > 0.0 {
                GazeAction::Down
            } else {
                GazeAction::Up
            };
            if after_glance(a).z.abs() < e.z.abs() {
                return a;
            }
        }
        if e.y.abs() > tol {
            let a = if e.y > 0.0 {
                GazeAction::Right
            } else {
                GazeAction::Left
            };
            if after_glance(a).y.abs() < e.y.abs() {
                return a;
            }
        }
        if self.too_fast_for_the_exit(g, s.velocity) || !self.clear_through(g, t_s) {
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
        self.feel(obs);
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
        let lag = self.params.controller_latency_s as f64;
        let flown = if obs.t_s < self.current_since_s + lag {
            self.previous
        } else {
            self.current
        };
        self.last_command = Some((obs.t_s, self.params.magnitudes.sticks(flown)));
        self.mapper.command(Some(self.current))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::DroneState;
    use crate::sim::{Sim, SimConfig};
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
            b.felt = Targets::at_rest(&hover);
            b.previous = GazeAction::Center;
            b.current = GazeAction::Wide;
            b.current_since_s = 1.0;
            (b.predict(1.05, None).0.x, b)
        };
        let (prompt, b) = forward_since(bot(0.0));
        let (lagged, _) = forward_since(bot(0.2));
        // Without lag the drone is asked forward from now on for the reaction delay (0.3 s);
        // with a known 0.2 s lag it hovers another 0.15 s, then goes forward for 0.35 s.
        let played = |hold_s: f32, forward_s: f32| {
            let mut m = Targets::at_rest(&hover);
            b.advance(&mut m, GazeAction::Center, hold_s);
            b.advance(&mut m, GazeAction::Wide, forward_s);
            m.p.x
        };
        assert!(prompt > 0.01, "{prompt}");
        assert!(
            lagged > prompt,
            "{lagged} vs {prompt}: a longer horizon goes further"
        );
        assert!((prompt - played(0.0, 0.3)).abs() < 1e-4, "{prompt}");
        assert!((lagged - played(0.15, 0.35)).abs() < 1e-4, "{lagged}");
    }

    /// Flies `action` for `hold_s` after a hover, in the real sim with the bot feeling every
    /// step; returns where the bot predicts the drone comes to rest if it holds from then on,
    /// and where it does, m.
    fn rest_after(action: GazeAction, hold_s: f32) -> (Vec3, Vec3) {
        let airframe = Airframe::default_iris();
        let text = std::fs::read_to_string("tracks/gazerace.ron").unwrap();
        let track =
            crate::track::Track::from_ron_str(&text, std::path::Path::new("g.ron"), 0.5).unwrap();
        let params = GazeBotParams {
            reaction_delay_s: 0.0,
            ..GazeBotParams::default()
        };
        let mut b = GazeBot::new(&track, &airframe, params.clone(), 1);
        let mut sim = Sim::new(&track, &airframe, SimConfig::default());
        let mut mapper = ActionMapper::new(params.magnitudes);
        let fly = |sim: &mut Sim, b: &mut GazeBot, cmd: Command, seconds: f32| {
            for _ in 0..(seconds / sim.dt_s()).round().max(1.0) as usize {
                let obs = Observation {
                    step: sim.step_index(),
                    t_s: sim.time_s(),
                    state: sim.state(),
                    phase: sim.phase(),
                    next_order_index: Some(0),
                    lap: 1,
                    track: &track,
                };
                b.feel(&obs);
                b.flown(obs.t_s, cmd.sticks);
                sim.step(&cmd);
            }
        };
        fly(&mut sim, &mut b, Command::toggle(), 0.0);
        fly(&mut sim, &mut b, Command::HOLD, 6.0);
        fly(&mut sim, &mut b, mapper.command(Some(action)), hold_s);
        b.current = GazeAction::Center;
        b.previous = GazeAction::Center;
        b.current_since_s = -1.0;
        let (_, predicted, _) = b.predict(sim.time_s(), None);
        fly(&mut sim, &mut b, Command::HOLD, 5.0);
        (predicted, sim.state().position)
    }

    #[test]
    fn the_felt_response_predicts_where_a_glance_comes_to_rest() {
        // A short glance moves the drone once its targets have, before it visibly does; a
        // long one carries it on at speed. Both come to rest where the bot expects.
        for (action, hold_s) in [
            (GazeAction::Left, 0.2),
            (GazeAction::Left, 0.4),
            (GazeAction::Right, 1.5),
            (GazeAction::Wide, 1.0),
            (GazeAction::Up, 0.6),
        ] {
            let (predicted, actual) = rest_after(action, hold_s);
            // Within 6 cm and 4 % of the way flown (from the hover over the start pad).
            let flown_m = actual.truncate().length() + (actual.z - 1.5).abs();
            assert!(
                (predicted - actual).length() < 0.06 + 0.04 * flown_m,
                "{action:?} for {hold_s} s: predicted rest {predicted}, came to rest at {actual}"
            );
        }
    }
}
