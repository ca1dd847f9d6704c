//! The virtual webcam: a person (an [`Actor`] with a face) in front of a camera, filmed at a
//! fixed frame rate on a clock it is given. Each frame comes with its ground truth: what the
//! person meant, whether they were blinking, where the irises are.

use super::actor::{Actor, Person};
use super::face::{Expression, FaceError, FaceRig};
use super::raster::{Look, Truth, Webcam, render_with};
use super::sensor::Sensor;
use crate::control::GazeAction;
use crate::gaze::RgbFrame;
use crate::gaze::source::TimedFrame;
use crate::rng::Rng;

/// The default virtual camera's frame rate, frames/s.
pub const VIRTUAL_FPS: f64 = 30.0;

/// One filmed frame and what it shows.
#[derive(Debug, Clone)]
pub struct VirtualFrame {
    /// The picture.
    pub frame: RgbFrame,
    /// Capture time, s (the clock the camera was given).
    pub t_s: f64,
    /// The action the person meant.
    pub intent: GazeAction,
    /// True while the person was blinking.
    pub blinking: bool,
    /// Where the irises and eye corners are.
    pub truth: Truth,
    /// What the face did: eye rotation, lids, brow, head pose, distance.
    pub expression: Expression,
}

impl VirtualFrame {
    /// The frame as a source would hand it to the pipeline: stamped with its capture time and
    /// now as its wall instant.
    pub fn timed(self) -> TimedFrame {
        TimedFrame {
            frame: self.frame,
            t_s: self.t_s,
            captured: std::time::Instant::now(),
        }
    }
}

/// A person in front of a webcam.
#[derive(Debug, Clone)]
pub struct VirtualCamera {
    rig: FaceRig,
    actor: Actor,
    /// The camera.
    pub webcam: Webcam,
    /// Light and sensor.
    pub look: Look,
    noise: Rng,
    sensor: Sensor,
}

impl VirtualCamera {
    /// Person `seed` (their face, ranges and habits all drawn from it) with the astronaut's
    /// face, a 640×480 60° webcam and the default room.
    pub fn new(seed: u64) -> Result<Self, FaceError> {
        Ok(Self::with(FaceRig::astronaut()?, Person::draw(seed), seed))
    }

    /// `person` wearing `rig`'s face; `seed` drives their jitter, blinks and the sensor noise.
    pub fn with(rig: FaceRig, person: Person, seed: u64) -> Self {
        Self {
            rig,
            actor: Actor::new(person, seed),
            webcam: Webcam::default(),
            look: Look::default(),
            noise: Rng::fork(seed, "virtual camera noise"),
            sensor: Sensor::default(),
        }
    }

    /// The person.
    pub fn person(&self) -> &Person {
        &self.actor.person
    }

    /// Changes the person's resting head pose (yaw, pitch, roll, deg) and distance (m), for
    /// labelled test sets with nuisance.
    pub fn set_pose(&mut self, rest_head_deg: [f32; 3], distance_m: f32) {
        self.actor.person.rest_head_deg = rest_head_deg;
        self.actor.person.distance_m = distance_m;
    }

    /// Hands a filmed frame back once it has been read: the next one is written into its
    /// pixels (see [`Sensor::recycle`]).
    pub fn recycle(&mut self, frame: RgbFrame) {
        self.sensor.recycle(frame);
    }

    /// Films the frame at `t_s` (not before the previous one's) while the person means
    /// `intent`.
    pub fn capture(&mut self, t_s: f64, intent: GazeAction) -> VirtualFrame {
        let e = self.actor.express(t_s, intent);
        let blinking = self.actor.blinking();
        let (frame, truth) = render_with(
            &self.rig,
            &e,
            &self.webcam,
            &self.look,
            &mut self.noise,
            &mut self.sensor,
        );
        VirtualFrame {
            frame,
            t_s,
            intent,
            blinking,
            truth,
            expression: e,
        }
    }
}
