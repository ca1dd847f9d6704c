//! The actor: turns an intended eye action into what a person's eyes, lids, brows and head do
//! over time — saccades between fixations, fixational jitter, spontaneous blinks, slow head
//! sway with the eyes counter-rotating to stay on the screen — with each person's own ranges
//! drawn from a seed. Driven by time only (no clock): the same seed and the same intents at the
//! same times give the same expressions.

use super::face::Expression;
use crate::control::GazeAction;
use crate::rng::Rng;
use glam::Vec2;

/// One person's way of performing the actions (all drawn from a seed by [`Person::draw`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Person {
    /// Eye yaw for `left` / `right`, deg.
    pub near_deg: f32,
    /// Eye yaw for `far-left` / `far-right`, deg.
    pub far_deg: f32,
    /// Eye pitch for `up`, deg.
    pub up_deg: f32,
    /// Eye pitch for `down`, deg.
    pub down_deg: f32,
    /// Upper-lid aperture for `wide` (neutral 1).
    pub wide_lid: f32,
    /// Upper-lid aperture for `squint`.
    pub squint_lid: f32,
    /// Brow lift for `raise`, eye widths.
    pub raise_lift: f32,
    /// Standard deviation of fixational jitter, deg.
    pub jitter_deg: f32,
    /// Amplitude of slow head sway, deg.
    pub sway_deg: f32,
    /// Mean time between spontaneous blinks, s (each interval is drawn within ±50 %).
    pub blink_every_s: f32,
    /// Blink duration, s.
    pub blink_s: f32,
    /// The head's resting pose: yaw, pitch, roll, deg.
    pub rest_head_deg: [f32; 3],
    /// Distance to the camera, m.
    pub distance_m: f32,
}

impl Person {
    /// A person drawn from `seed`, in ranges that give human eq. (1) values: near actions
    /// 15–20°, far 35–40°, up/down 20–30°, wide ≥ 1.6, squint ≤ 0.6, raise 0.1–0.3 eye widths.
    pub fn draw(seed: u64) -> Self {
        let mut r = Rng::fork(seed, "virtual person");
        Self {
            near_deg: r.range(15.0, 20.0),
            far_deg: r.range(35.0, 40.0),
            up_deg: r.range(20.0, 30.0),
            down_deg: r.range(20.0, 30.0),
            wide_lid: r.range(1.6, 1.9),
            squint_lid: r.range(0.4, 0.6),
            raise_lift: r.range(0.1, 0.3),
            jitter_deg: r.range(0.2, 1.0),
            sway_deg: r.range(0.5, 3.0),
            blink_every_s: r.range(2.0, 6.0),
            blink_s: r.range(0.1, 0.3),
            rest_head_deg: [r.range(-3.0, 3.0), r.range(-3.0, 3.0), r.range(-2.0, 2.0)],
            distance_m: r.range(0.4, 0.6),
        }
    }

    /// Where the eyes look (right, up, deg, relative to the screen's centre) and the lids and
    /// brows for `a`.
    pub fn target(&self, a: GazeAction) -> Target {
        let (right, up) = match a {
            GazeAction::Left => (-self.near_deg, 0.0),
            GazeAction::Right => (self.near_deg, 0.0),
            GazeAction::FarLeft => (-self.far_deg, 0.0),
            GazeAction::FarRight => (self.far_deg, 0.0),
            GazeAction::Up => (0.0, self.up_deg),
            GazeAction::Down => (0.0, -self.down_deg),
            _ => (0.0, 0.0),
        };
        let (upper_lid, lower_lid, brow_lift) = match a {
            GazeAction::Wide => (self.wide_lid, 1.05, 0.04),
            GazeAction::Squint => (self.squint_lid, 0.75, 0.0),
            GazeAction::Raise => (1.15, 1.0, self.raise_lift),
            _ => (1.0, 1.0, 0.0),
        };
        Target {
            gaze_deg: Vec2::new(right, up),
            upper_lid,
            lower_lid,
            brow_lift,
        }
    }
}

/// What an action asks of the face: gaze on the screen and the lids and brows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// Gaze direction relative to the screen's centre (right, up), deg.
    pub gaze_deg: Vec2,
    /// Upper-lid aperture.
    pub upper_lid: f32,
    /// Lower-lid aperture.
    pub lower_lid: f32,
    /// Brow lift, eye widths.
    pub brow_lift: f32,
}

/// Time constant of lid and brow movements, s.
const LID_TAU_S: f32 = 0.06;
/// Correlation time of fixational jitter, s.
const JITTER_TAU_S: f32 = 0.25;

/// A person performing intents over time.
#[derive(Debug, Clone)]
pub struct Actor {
    /// Who.
    pub person: Person,
    rng: Rng,
    t_s: f64,
    gaze_deg: Vec2,
    saccade: Option<Saccade>,
    target: Target,
    lids: Vec2,
    brow: f32,
    jitter_deg: Vec2,
    next_blink_s: f64,
    blink_started_s: Option<f64>,
    sway_phase: [f32; 3],
}

/// A saccade in flight: from, to, start time and duration.
#[derive(Debug, Clone, Copy)]
struct Saccade {
    from: Vec2,
    to: Vec2,
    start_s: f64,
    duration_s: f64,
}

impl Actor {
    /// `person` at rest, looking at the screen's centre, at time 0.
    pub fn new(person: Person, seed: u64) -> Self {
        let mut rng = Rng::fork(seed, "virtual actor");
        let next_blink_s = (person.blink_every_s * rng.range(0.5, 1.5)) as f64;
        let sway_phase = [
            rng.range(0.0, 6.3),
            rng.range(0.0, 6.3),
            rng.range(0.0, 6.3),
        ];
        let target = person.target(GazeAction::Center);
        Self {
            person,
            rng,
            t_s: 0.0,
            gaze_deg: Vec2::ZERO,
            saccade: None,
            target,
            lids: Vec2::ONE,
            brow: 0.0,
            jitter_deg: Vec2::ZERO,
            next_blink_s,
            blink_started_s: None,
            sway_phase,
        }
    }

    /// The expression at `t_s` (not before the previous call's time) while the person means
    /// `intent`.
    pub fn express(&mut self, t_s: f64, intent: GazeAction) -> Expression {
        let dt = (t_s - self.t_s).max(0.0) as f32;
        self.t_s = t_s.max(self.t_s);
        let target = self.person.target(intent);
        if target.gaze_deg != self.target.gaze_deg {
            let amplitude = (target.gaze_deg - self.gaze_deg).length();
            // The main sequence: about 21 ms + 2.2 ms per degree, within 30–60 ms here.
            let duration_s = (0.021 + 0.0022 * amplitude as f64).clamp(0.03, 0.06);
            self.saccade = Some(Saccade {
                from: self.gaze_deg,
                to: target.gaze_deg,
                start_s: t_s,
                duration_s,
            });
        }
        self.target = target;
        if let Some(s) = self.saccade {
            let u = ((t_s - s.start_s) / s.duration_s).clamp(0.0, 1.0) as f32;
            let smooth = u * u * (3.0 - 2.0 * u);
            self.gaze_deg = s.from.lerp(s.to, smooth);
            if u >= 1.0 {
                self.saccade = None;
            }
        }
        // Lids and brows settle exponentially.
        let k = 1.0 - (-dt / LID_TAU_S).exp();
        self.lids += (Vec2::new(target.upper_lid, target.lower_lid) - self.lids) * k;
        self.brow += (target.brow_lift - self.brow) * k;
        // Fixational jitter: an Ornstein–Uhlenbeck drift with the person's spread.
        let a = (-dt / JITTER_TAU_S).exp();
        let sd = self.person.jitter_deg * (1.0 - a * a).sqrt();
        self.jitter_deg =
            self.jitter_deg * a + Vec2::new(self.rng.normal(), self.rng.normal()) * sd;
        // Spontaneous blinks.
        let mut upper = self.lids.x;
        if self.blink_started_s.is_none() && t_s >= self.next_blink_s {
            self.blink_started_s = Some(t_s);
        }
        if let Some(b) = self.blink_started_s {
            let u = ((t_s - b) / self.person.blink_s as f64) as f32;
            if u >= 1.0 {
                self.blink_started_s = None;
                self.next_blink_s =
                    t_s + (self.person.blink_every_s * self.rng.range(0.5, 1.5)) as f64;
            } else {
                // Closes in the first third, opens over the rest.
                let closed = if u < 0.33 { u / 0.33 } else { (1.0 - u) / 0.67 };
                upper *= 1.0 - closed.clamp(0.0, 1.0);
            }
        }
        let head = self.head_deg(t_s);
        let gaze = self.gaze_deg + self.jitter_deg;
        Expression {
            // The eyes counter-rotate against the head to keep looking at the screen.
            gaze_right_deg: gaze.x - head[0],
            gaze_up_deg: gaze.y - head[1],
            upper_lid: upper,
            lower_lid: self.lids.y,
            brow_lift: self.brow,
            head_yaw_deg: head[0],
            head_pitch_deg: head[1],
            head_roll_deg: head[2],
            distance_m: self.person.distance_m,
            offset_m: Vec2::new(head[0] * 0.001, -head[1] * 0.001),
        }
    }

    /// True while a blink is under way (for labelling frames).
    pub fn blinking(&self) -> bool {
        self.blink_started_s.is_some()
    }

    /// The head's pose at `t_s`: the resting pose plus slow sway (periods of 4–11 s), deg.
    fn head_deg(&self, t_s: f64) -> [f32; 3] {
        let t = t_s as f32;
        let s = self.person.sway_deg;
        let r = self.person.rest_head_deg;
        let p = self.sway_phase;
        [
            r[0] + s * (0.7 * (t * 0.57 + p[0]).sin() + 0.3 * (t * 1.31 + p[1]).sin()),
            r[1] + s * 0.6 * (t * 0.83 + p[1]).sin(),
            r[2] + s * 0.4 * (t * 0.71 + p[2]).sin(),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saccades_take_30_to_60_ms_and_land_on_target() {
        let p = Person {
            jitter_deg: 0.0,
            sway_deg: 0.0,
            rest_head_deg: [0.0; 3],
            blink_every_s: 1e6,
            ..Person::draw(3)
        };
        let mut a = Actor::new(p, 3);
        a.express(0.0, GazeAction::Center);
        let mut t = 0.0;
        let mut arrived = None;
        while t < 0.2 {
            t += 0.002;
            let e = a.express(1.0 + t, GazeAction::FarRight);
            if arrived.is_none() && (e.gaze_right_deg - p.far_deg).abs() < 0.01 {
                arrived = Some(t);
            }
        }
        // The saccade starts with the first frame that asks for it (t = 0.002).
        let took = arrived.expect("reached the target") - 0.002;
        assert!((0.03..=0.0605).contains(&took), "{took}");
    }

    #[test]
    fn blinks_come_every_few_seconds_and_last_100_to_300_ms() {
        let p = Person::draw(11);
        let mut a = Actor::new(p, 11);
        let (mut blinks, mut closed_frames, mut was) = (0, 0, false);
        let dt = 1.0 / 120.0;
        for k in 0..(60.0 / dt) as usize {
            let e = a.express(k as f64 * dt, GazeAction::Center);
            let now = a.blinking();
            if now && !was {
                blinks += 1;
            }
            if e.upper_lid < 0.3 {
                closed_frames += 1;
            }
            was = now;
        }
        let expected = 60.0 / p.blink_every_s;
        assert!(
            (blinks as f32) > expected * 0.6 && (blinks as f32) < expected * 1.6,
            "{blinks} blinks, about {expected} expected"
        );
        let per_blink_s = closed_frames as f32 * dt as f32 / blinks.max(1) as f32;
        assert!(
            per_blink_s < p.blink_s,
            "{per_blink_s} s mostly closed per blink"
        );
    }

    #[test]
    fn people_differ_and_stay_in_their_ranges() {
        let a = Person::draw(1);
        let b = Person::draw(2);
        assert_ne!(a, b);
        for s in 0..50 {
            let p = Person::draw(s);
            assert!((15.0..=20.0).contains(&p.near_deg) && (35.0..=40.0).contains(&p.far_deg));
            assert!(p.wide_lid >= 1.6 && p.squint_lid <= 0.6);
            assert!((0.1..=0.3).contains(&p.raise_lift));
        }
    }

    #[test]
    fn the_eyes_counter_rotate_when_the_head_sways() {
        let p = Person {
            jitter_deg: 0.0,
            sway_deg: 3.0,
            blink_every_s: 1e6,
            ..Person::draw(5)
        };
        let mut a = Actor::new(p, 5);
        for k in 0..100 {
            let e = a.express(k as f64 * 0.1, GazeAction::Center);
            assert!((e.gaze_right_deg + e.head_yaw_deg).abs() < 1e-4);
        }
    }
}
