//! A model of a gamepad pilot: continuous sticks, a racing line, a little hand noise.

use super::{Guidance, Observation, Pilot, Progress, Route};
use crate::airframe::Airframe;
use crate::control::wrap_angle;
use crate::control::{Command, FlightPhase, Sticks};
use crate::plan::PlanOptions;
use crate::rng::Rng;
use glam::Vec3;

/// Tunable behaviour of the stick bot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StickBotParams {
    /// Speed between gates, m/s (the paper's gamepad pilots peaked at 6.5 m/s).
    pub cruise_speed_mps: f32,
    /// Speed in the last metres before a gate, m/s (2.5: at 3.0 the bot brushed a frame on
    /// one lap in four of `sweeps/targets.ron`, at 2.5 one in sixteen, for 3 % on the lap).
    pub approach_speed_mps: f32,
    /// Standard deviation of the hand noise on each stick (fraction of full stick).
    pub stick_noise: f32,
}

impl Default for StickBotParams {
    fn default() -> Self {
        Self {
            cruise_speed_mps: 6.0,
            approach_speed_mps: 2.5,
            stick_noise: 0.03,
        }
    }
}

/// The stick bot. Deterministic for a given seed.
pub struct StickBot {
    params: StickBotParams,
    route: Route,
    progress: Progress,
    max_speed_mps: f32,
    max_climb_mps: f32,
    max_descent_mps: f32,
    max_yaw_rate: f32,
    brake_accel_mps2: f32,
    rng: Rng,
    noise: Sticks,
    last_toggle_s: f64,
}

impl StickBot {
    /// A stick bot for this track and airframe; `seed` varies its noise and speed a little.
    pub fn new(
        track: &crate::track::Track,
        airframe: &Airframe,
        params: StickBotParams,
        seed: u64,
    ) -> Self {
        let mut rng = Rng::fork(seed, "stick-bot");
        let mut params = params;
        params.cruise_speed_mps *= rng.range(0.9, 1.1);
        let c = &airframe.controller;
        Self {
            params,
            route: Route::new(track, airframe, &PlanOptions::racing(airframe)),
            progress: Progress::default(),
            max_speed_mps: c.max_speed_mps,
            max_climb_mps: c.max_climb_mps,
            max_descent_mps: c.max_descent_mps,
            max_yaw_rate: c.max_yaw_rate_dps.to_radians(),
            brake_accel_mps2: c.brake_accel_mps2,
            rng,
            noise: Sticks::CENTER,
            last_toggle_s: f64::NEG_INFINITY,
        }
    }

    fn toggle_once(&mut self, t_s: f64) -> Command {
        if t_s - self.last_toggle_s > 1.0 {
            self.last_toggle_s = t_s;
            Command::toggle()
        } else {
            Command::HOLD
        }
    }
}

impl Pilot for StickBot {
    fn name(&self) -> &str {
        "stick-bot"
    }

    fn command(&mut self, obs: &Observation) -> Command {
        match (obs.phase, obs.next_order_index) {
            (FlightPhase::Disarmed, Some(_)) => return self.toggle_once(obs.t_s),
            (FlightPhase::Flying, None) => return self.toggle_once(obs.t_s),
            (FlightPhase::Flying, Some(_)) => {}
            _ => return Command::HOLD,
        }
        let Some(g) = Guidance::compute(&self.route, &mut self.progress, obs) else {
            return Command::HOLD;
        };
        let s = obs.state;
        let yaw = s.yaw();
        let v_des = g.desired_velocity(
            s.position,
            s.velocity,
            self.params.cruise_speed_mps,
            self.params.approach_speed_mps,
            self.brake_accel_mps2,
            0.35,
            0.0,
        );
        let horiz = Vec3::new(v_des.x, v_des.y, 0.0);
        let want_heading = g.wanted_heading(v_des, 0.5);
        let heading_err = wrap_angle(want_heading - yaw);
        let fwd = Vec3::new(yaw.cos(), yaw.sin(), 0.0);
        let left = Vec3::new(-fwd.y, fwd.x, 0.0);
        let vz = v_des.z.clamp(-self.max_descent_mps, self.max_climb_mps);
        // Hand noise: a slowly wandering offset on each stick.
        let k = 0.02;
        let n = self.params.stick_noise;
        let wander = |v: f32, rng: &mut Rng| v * (1.0 - k) + rng.normal() * n * (2.0 * k).sqrt();
        self.noise = Sticks {
            roll: wander(self.noise.roll, &mut self.rng),
            pitch: wander(self.noise.pitch, &mut self.rng),
            yaw: wander(self.noise.yaw, &mut self.rng),
            throttle: wander(self.noise.throttle, &mut self.rng),
        };
        let sticks = Sticks {
            roll: -horiz.dot(left) / self.max_speed_mps + self.noise.roll,
            pitch: horiz.dot(fwd) / self.max_speed_mps + self.noise.pitch,
            yaw: (-heading_err * 2.5 / self.max_yaw_rate).clamp(-1.0, 1.0) + self.noise.yaw,
            throttle: if vz >= 0.0 {
                vz / self.max_climb_mps
            } else {
                vz / self.max_descent_mps
            } + self.noise.throttle,
        };
        Command {
            sticks: sticks.clamped(),
            ..Command::HOLD
        }
    }
}
