//! The eye bot: the gaze bot's decisions performed by a virtual person's face, filmed at the
//! camera's rate in sim time, read by the real gaze pipeline, and only the pipeline's filtered
//! action flies the drone, through the same failsafes as in the game ([`EyeFailsafe`]: no
//! face holds, then lands) — eye control flown closed loop. Sim time only: the same seed and
//! the same inference engine give the same frames, readings and trajectory.

use super::camera::{VIRTUAL_FPS, VirtualCamera};
use super::eval::{EvalError, RaiseOnsets, calibrated_person};
use crate::airframe::Airframe;
use crate::control::{Command, Confusion, GazeAction};
use crate::gaze::{EngineChoice, EyeFailsafe, pipeline::GazePipeline};
use crate::pilot::{GazeBot, GazeBotParams, Observation, Pilot};
use crate::track::Track;
use crate::tuning::Tuning;
use serde::Serialize;
use std::collections::VecDeque;

/// Settings of the eye bot.
#[derive(Debug, Clone, PartialEq)]
pub struct EyeBotParams {
    /// The decisions (its misclassification is not used: the pipeline misreads, or not). Its
    /// reaction delay stands for the person's and comes on top of the pipeline's filter window;
    /// its `controller_latency_s` is set to [`anticipated_latency_s`] of these settings.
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
            latency_s: DEFAULT_PROCESSING_S,
            tuning: Tuning::default(),
            engine: EngineChoice::Auto,
        }
    }
}

impl EyeBotParams {
    /// These settings for a drone of `airframe` flown in `sim`: the person's feel for the
    /// drone narrowed to what flies ([`crate::pilot::Feel::within`]).
    pub fn flown_in(&self, airframe: &Airframe, sim: &crate::sim::SimConfig) -> Self {
        let mut p = self.clone();
        p.bot.feel = p.bot.feel.within(airframe, sim);
        p
    }
}

/// The pipeline's processing time the eye bot carries by default, s (ONNX Runtime's tracked
/// frame on this project's machines; `bench --gaze` measures it).
pub const DEFAULT_PROCESSING_S: f64 = 0.008;

/// The lag a person flying with their eyes learns to allow for, s: from performing an action
/// to the drone feeling it — the filter's vote (taken as half its window), a frame's wait
/// for the camera, and the pipeline's processing time. About 0.19 s by default, the
/// intent → flown action latency the bench measures (0.18–0.20 s p50; with
/// `window_s * vote_share` instead, 0.16 s, the eye bot's laps were 2 % slower).
pub fn anticipated_latency_s(tuning: &Tuning, fps: f64, processing_s: f64) -> f32 {
    (tuning.filter.window_s / 2.0 + 1.0 / fps.max(1.0) + processing_s.max(0.0)) as f32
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
    /// Frames the pipeline failed on (read as no face: the drone holds).
    pub pipeline_errors: u64,
    /// Intent change → the filtered action first equal to it, s.
    pub decision_latency_s: Vec<f64>,
}

/// The closed-loop eye pilot.
pub struct EyeBot {
    bot: GazeBot,
    camera: VirtualCamera,
    pipe: GazePipeline,
    failsafe: EyeFailsafe,
    frame_dt_s: f64,
    latency_s: f64,
    /// Camera time of sim time 0 (the calibration came first), s.
    clock_offset_s: f64,
    next_frame_s: f64,
    due: VecDeque<(f64, Option<GazeAction>)>,
    intent: GazeAction,
    intent_since_s: Option<f64>,
    onsets: RaiseOnsets,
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
        let (camera, pipe, end_s) = calibrated_person(seed, &params.tuning, params.engine)?;
        Ok(Self {
            bot: GazeBot::new(
                track,
                airframe,
                GazeBotParams {
                    controller_latency_s: anticipated_latency_s(
                        &params.tuning,
                        params.fps,
                        params.latency_s,
                    ),
                    ..params.bot.clone()
                },
                seed,
            ),
            camera,
            pipe,
            failsafe: EyeFailsafe::new(params.tuning.failsafe, params.tuning.actions),
            frame_dt_s: 1.0 / params.fps.max(1.0),
            latency_s: params.latency_s.max(0.0),
            clock_offset_s: end_s + 1.0,
            next_frame_s: 0.0,
            due: VecDeque::new(),
            intent: GazeAction::Center,
            intent_since_s: None,
            onsets: RaiseOnsets::default(),
            log: EyeBotLog::default(),
        })
    }

    /// What it saw and read so far.
    pub fn log(&self) -> &EyeBotLog {
        &self.log
    }

    fn film(&mut self, t_s: f64) {
        let frame = self
            .camera
            .capture(self.clock_offset_s + t_s, self.intent)
            .timed();
        // A frame the pipeline cannot process reads as no face (the drone holds), and counts.
        let (raw, filtered) = match self.pipe.process(&frame) {
            // No reading with the eyes closed: the sample has none then.
            Ok(s) => (s.raw.map(|r| r.action), s.action),
            Err(_) => {
                self.log.pipeline_errors += 1;
                (None, None)
            }
        };
        self.camera.recycle(frame.frame);
        let log = &mut self.log;
        log.frames += 1;
        log.per_frame.push((t_s, self.intent, raw, filtered));
        log.raw.add(self.intent, raw);
        log.filtered.add(self.intent, filtered);
        if self.onsets.unmeant(t_s, filtered, self.intent) {
            log.false_raises += 1;
        }
        if let Some(since) = self.intent_since_s
            && filtered == Some(self.intent)
        {
            log.decision_latency_s.push(t_s - since);
            self.intent_since_s = None;
        }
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
            self.failsafe.message(obs.t_s, a);
            self.due.pop_front();
        }
        let cmd = self.failsafe.command(obs.t_s, obs.phase, None, false);
        self.bot.flown(obs.t_s, cmd.sticks);
        cmd
    }
}
