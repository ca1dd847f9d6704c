//! A model of an eye-control user: only the ten discrete actions, chosen at a bounded rate,
//! applied after a reaction delay, and sometimes misrecognised.

use super::{Guidance, Observation, Pilot, Route};
use crate::airframe::Airframe;
use crate::control::wrap_angle;
use crate::control::{ActionMagnitudes, ActionMapper, Command, FlightPhase, GazeAction};
use crate::rng::Rng;
use std::collections::VecDeque;

/// Tunable behaviour of the gaze bot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GazeBotParams {
    /// Decisions per second (a person changes gaze action a few times a second).
    pub decision_rate_hz: f32,
    /// Delay from seeing to the action taking effect, s.
    pub reaction_delay_s: f32,
    /// Probability that an emitted action is replaced by another (never by `raise`).
    pub misclassification_rate: f32,
    /// Stick magnitudes per action.
    pub magnitudes: ActionMagnitudes,
}

impl Default for GazeBotParams {
    fn default() -> Self {
        Self {
            decision_rate_hz: 5.0,
            reaction_delay_s: 0.3,
            misclassification_rate: 0.05,
            magnitudes: ActionMagnitudes::default(),
        }
    }
}

/// Heading error that starts a yaw correction, rad; the correction stops at a third of it.
const YAW_START_RAD: f32 = 0.35;
/// Height error that starts a climb/descent, m.
const HEIGHT_START_M: f32 = 0.3;
/// Lateral error (final approach) that starts a roll correction, m.
const LATERAL_START_M: f32 = 0.25;

/// The gaze bot. Deterministic for a given seed.
pub struct GazeBot {
    params: GazeBotParams,
    route: Route,
    rng: Rng,
    mapper: ActionMapper,
    next_decision_s: f64,
    pending: VecDeque<(f64, GazeAction)>,
    current: GazeAction,
    correcting: Option<GazeAction>,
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
            params,
            route: Route::new(track, airframe.span_m() / 2.0),
            rng: Rng::fork(seed, "gaze-bot"),
            mapper: ActionMapper::new(params.magnitudes),
            next_decision_s: 0.0,
            pending: VecDeque::new(),
            current: GazeAction::Center,
            correcting: None,
        }
    }

    fn decide(&mut self, obs: &Observation) -> GazeAction {
        match (obs.phase, obs.next_order_index) {
            (FlightPhase::Disarmed, Some(_)) => return GazeAction::Raise,
            (FlightPhase::Flying, None) => return GazeAction::Raise,
            (FlightPhase::Flying, Some(_)) => {}
            _ => return GazeAction::Center,
        }
        let Some(g) = Guidance::compute(&self.route, obs) else {
            return GazeAction::Center;
        };
        let s = obs.state;
        let rel = g.aim - s.position;
        let horiz = glam::Vec2::new(rel.x, rel.y);
        let want_heading = if g.final_approach || horiz.length() < 1.0 {
            g.pass.travel.y.atan2(g.pass.travel.x)
        } else {
            horiz.y.atan2(horiz.x)
        };
        let yaw_err = wrap_angle(want_heading - s.yaw());
        let dz = if g.final_approach {
            g.pass.crossing.z - s.position.z
        } else {
            rel.z
        };
        let lateral = (s.position - g.pass.crossing).dot(g.pass.lateral);
        let keep = |a: GazeAction, c: Option<GazeAction>| c == Some(a);
        // Hysteresis: a correction in progress continues until its error is a third of the start.
        let yaw_action = if yaw_err > 0.0 {
            GazeAction::FarLeft
        } else {
            GazeAction::FarRight
        };
        let yaw_thr = if keep(yaw_action, self.correcting) {
            YAW_START_RAD / 3.0
        } else {
            YAW_START_RAD
        };
        let z_action = if dz > 0.0 {
            GazeAction::Up
        } else {
            GazeAction::Down
        };
        let z_thr = if keep(z_action, self.correcting) {
            HEIGHT_START_M / 3.0
        } else {
            HEIGHT_START_M
        };
        let lat_action = if lateral > 0.0 {
            GazeAction::Right
        } else {
            GazeAction::Left
        };
        let lat_thr = if keep(lat_action, self.correcting) {
            LATERAL_START_M / 3.0
        } else {
            LATERAL_START_M
        };
        let in_gate = g.along_m > -0.4;
        let choice = if in_gate {
            None
        } else if yaw_err.abs() > yaw_thr {
            Some(yaw_action)
        } else if dz.abs() > z_thr {
            Some(z_action)
        } else if g.final_approach && lateral.abs() > lat_thr {
            Some(lat_action)
        } else {
            None
        };
        self.correcting = choice;
        choice.unwrap_or(GazeAction::Wide)
    }
}

impl Pilot for GazeBot {
    fn name(&self) -> &str {
        "gaze-bot"
    }

    fn command(&mut self, obs: &Observation) -> Command {
        if obs.t_s >= self.next_decision_s {
            self.next_decision_s = obs.t_s + 1.0 / self.params.decision_rate_hz as f64;
            let mut a = self.decide(obs);
            if a != GazeAction::Raise && self.rng.chance(self.params.misclassification_rate) {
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
            self.current = a;
            self.pending.pop_front();
        }
        self.mapper.command(Some(self.current))
    }
}
