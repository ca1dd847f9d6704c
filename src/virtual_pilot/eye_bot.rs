//! The eye bot: the gaze bot's decisions performed by a virtual person's face, filmed at the
//! camera's rate in sim time, read by the real gaze pipeline, and only the pipeline's filtered
//! action flies the drone — eye control flown closed loop. Sim time only: the same seed gives
//! the same frames, readings and trajectory.

use super::camera::{VIRTUAL_FPS, VirtualCamera};
use super::eval::{EvalError, calibrate};
use crate::airframe::Airframe;
use crate::control::{ActionMapper, Command, Confusion, GazeAction};
use crate::gaze::source::TimedFrame;
use crate::gaze::{EngineChoice, FaceTracker, ModelSet, open_engine, pipeline::GazePipeline};
use crate::pilot::{GazeBot, GazeBotParams, Observation, Pilot};
use crate::track::Track;
use crate::tuning::Tuning;
use serde::Serialize;
use std::collections::VecDeque;
use std::time::Instant;

/// Settings of the eye bot.
#[derive(Debug, Clone, PartialEq)]
pub struct EyeBotParams {
    /// The decisions (its misclassification is not used: the pipeline misreads, or not).
    pub bot: GazeBotParams,
    /// Camera frame rate, frames/s.
    pub fps: f64,
    /// Time from a frame's capture to its action reaching the sim, s: the pipeline's
    /// processing time, fixed so that runs stay deterministic (see `bench --gaze` for the
    /// figure measured on a machine).
    pub latency_s: f64,
    /// Classifier, filter and calibration settings.
    pub tuning: Tuning,
    /// The inference engine.
    pub engine: EngineChoice,
}

impl Default for EyeBotParams {
    fn default() -> Self {
        Self {
            bot: GazeBotParams {
                misclassification_rate: 0.0,
                ..GazeBotParams::default()
            },
            fps: VIRTUAL_FPS,
            latency_s: 0.008,
            tuning: Tuning::default(),
            engine: EngineChoice::Auto,
        }
    }
}

/// What the eye bot saw and read, for the bench's JSON.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct EyeBotLog {
    /// Frames filmed during the run.
    pub frames: u64,
    /// Per frame: sim time (s), intended, raw and filtered action (`None`: no reading).
    pub per_frame: Vec<(f64, GazeAction, Option<GazeAction>, Option<GazeAction>)>,
    /// Intended against raw per-frame reading.
    pub raw: Confusion,
    /// Intended against filtered action.
    pub filtered: Confusion,
    /// Filtered `raise` onsets that were not meant.
    pub false_raises: u64,
    /// Intent change → the filtered action first equal to it, s.
    pub decision_latency_s: Vec<f64>,
}

/// The closed-loop eye pilot.
pub struct EyeBot {
    bot: GazeBot,
    camera: VirtualCamera,
    pipe: GazePipeline,
    mapper: ActionMapper,
    frame_dt_s: f64,
    latency_s: f64,
    /// Camera time of sim time 0 (the calibration came first), s.
    clock_offset_s: f64,
    next_frame_s: f64,
    due: VecDeque<(f64, Option<GazeAction>)>,
    flying: Option<GazeAction>,
    intent: GazeAction,
    intent_since_s: Option<f64>,
    last_filtered: Option<GazeAction>,
    log: EyeBotLog,
}

impl EyeBot {
    /// An eye bot for `track`: person `seed` calibrates in front of the virtual camera first,
    /// then flies with that profile.
    pub fn new(
        track: &Track,
        airframe: &Airframe,
        params: &EyeBotParams,
        seed: u64,
    ) -> Result<Self, EvalError> {
        let (engine, _) = open_engine(params.engine, &ModelSet::builtin())?;
        let mut pipe = GazePipeline::new(FaceTracker::new(engine), None, &params.tuning);
        let mut camera = VirtualCamera::new(seed)?;
        let user = format!("virtual-{seed}");
        let (profile, end_s) = calibrate(
            &mut camera,
            &mut pipe,
            params.tuning.calibration,
            &user,
            0.0,
        )?;
        pipe.set_profile(Some(profile));
        Ok(Self {
            bot: GazeBot::new(track, airframe, params.bot.clone(), seed),
            camera,
            pipe,
            mapper: ActionMapper::new(params.tuning.actions),
            frame_dt_s: 1.0 / params.fps.max(1.0),
            latency_s: params.latency_s.max(0.0),
            clock_offset_s: end_s + 1.0,
            next_frame_s: 0.0,
            due: VecDeque::new(),
            flying: None,
            intent: GazeAction::Center,
            intent_since_s: None,
            last_filtered: None,
            log: EyeBotLog::default(),
        })
    }

    /// What it saw and read so far.
    pub fn log(&self) -> &EyeBotLog {
        &self.log
    }

    fn film(&mut self, t_s: f64) {
        let vf = self.camera.capture(self.clock_offset_s + t_s, self.intent);
        let frame = TimedFrame {
            frame: vf.frame,
            t_s: self.clock_offset_s + t_s,
            captured: Instant::now(),
        };
        // A frame the pipeline cannot process reads as no face: the drone holds.
        let (raw, filtered) = match self.pipe.process(&frame) {
            Ok(s) => (
                if s.eyes_closed {
                    None
                } else {
                    s.raw.map(|r| r.action)
                },
                s.action,
            ),
            Err(_) => (None, None),
        };
        let log = &mut self.log;
        log.frames += 1;
        log.per_frame.push((t_s, self.intent, raw, filtered));
        log.raw.add(self.intent, raw);
        log.filtered.add(self.intent, filtered);
        if filtered == Some(GazeAction::Raise)
            && self.last_filtered != Some(GazeAction::Raise)
            && self.intent != GazeAction::Raise
        {
            log.false_raises += 1;
        }
        if let Some(since) = self.intent_since_s
            && filtered == Some(self.intent)
        {
            log.decision_latency_s.push(t_s - since);
            self.intent_since_s = None;
        }
        self.last_filtered = filtered;
        self.due.push_back((t_s + self.latency_s, filtered));
    }
}

impl Pilot for EyeBot {
    fn name(&self) -> &str {
        "eye-bot"
    }

    fn command(&mut self, obs: &Observation) -> Command {
        let intent = self.bot.command(obs).action.unwrap_or(GazeAction::Center);
        if intent != self.intent {
            self.intent = intent;
            self.intent_since_s = Some(obs.t_s);
        }
        while obs.t_s >= self.next_frame_s {
            let t = self.next_frame_s;
            self.film(t);
            self.next_frame_s += self.frame_dt_s;
        }
        while let Some(&(t, a)) = self.due.front() {
            if t > obs.t_s {
                break;
            }
            self.flying = a;
            self.due.pop_front();
        }
        self.mapper.command(self.flying)
    }
}
