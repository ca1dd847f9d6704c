//! Measuring the gaze pipeline on virtual pilots: each person calibrates the way the
//! calibration screen asks (the paper's Algorithm 1: settle, then capture, per action), then
//! performs a labelled test set — every action held, in a seeded order, with transitions and
//! spontaneous blinks, frontal and with the head turned, tilted and moved within ±10° and
//! 35–70 cm, under varied light and noise. Every frame's raw reading and filtered action are
//! scored against what the person meant.

use super::camera::{VIRTUAL_FPS, VirtualCamera};
use super::face::{Expression, FaceError};
use super::raster::Look;
use crate::control::{Confusion, GazeAction};
use crate::gaze::{
    Calibration, CalibrationStep, EngineChoice, FaceTracker, Features, GazeError, ModelSet,
    Profile, Rejection, open_engine,
    pipeline::{GazePipeline, GazeSample},
};
use crate::rng::Rng;
use crate::tuning::{CalibrationTuning, Tuning};
use serde::Serialize;

/// Films one virtual frame and runs it through the pipeline: the sample, and what the face did.
fn process(
    pipe: &mut GazePipeline,
    camera: &mut VirtualCamera,
    t_s: f64,
    intent: GazeAction,
) -> Result<(GazeSample, Expression), GazeError> {
    let frame = camera.capture(t_s, intent);
    let e = frame.expression;
    let frame = frame.timed();
    let sample = pipe.process(&frame);
    camera.recycle(frame.frame);
    Ok((sample?, e))
}

/// Counts unmeant `raise` onsets in a stream of filtered actions: each would toggle arming.
/// An onset during a raise the person meant, or within [`RAISE_GRACE_S`] after it (the filter
/// confirming a held raise just as it ends), is meant: it is the toggle they asked for.
#[derive(Debug, Clone, Copy, Default)]
pub struct RaiseOnsets {
    last: Option<GazeAction>,
    /// When the person last meant `raise`, s.
    meant_s: Option<f64>,
}

/// How long after a meant raise ends a raise onset still counts as that raise, s: about the
/// filter's window (a held raise is confirmed after the raise hold, once the vote has
/// turned).
pub const RAISE_GRACE_S: f64 = 0.3;

impl RaiseOnsets {
    /// Feeds the filtered action of the frame at `t_s` while the person meant `intent`; true
    /// on an unmeant onset.
    pub fn unmeant(&mut self, t_s: f64, filtered: Option<GazeAction>, intent: GazeAction) -> bool {
        if intent == GazeAction::Raise {
            self.meant_s = Some(t_s);
        }
        let onset = filtered == Some(GazeAction::Raise) && self.last != Some(GazeAction::Raise);
        self.last = filtered;
        onset && self.meant_s.is_none_or(|m| t_s - m > RAISE_GRACE_S)
    }
}

/// Person `seed` in front of the virtual camera, calibrated through a pipeline of their own on
/// `engine`: the camera, the pipeline (reading with the new profile) and the camera time the
/// calibration ended at.
pub fn calibrated_person(
    seed: u64,
    tuning: &Tuning,
    engine: EngineChoice,
) -> Result<(VirtualCamera, GazePipeline, f64), EvalError> {
    calibrated_person_into(seed, tuning, engine, &mut Vec::new())
}

/// [`calibrated_person`], recording the calibration's frames in `frames`.
fn calibrated_person_into(
    seed: u64,
    tuning: &Tuning,
    engine: EngineChoice,
    frames: &mut Vec<FrameRecord>,
) -> Result<(VirtualCamera, GazePipeline, f64), EvalError> {
    let (engine, _) = open_engine(engine, &ModelSet::builtin())?;
    let mut pipe = GazePipeline::new(FaceTracker::new(engine), None, tuning)?;
    let mut camera = VirtualCamera::new(seed)?;
    let user = format!("virtual-{seed}");
    let (profile, end_s) = calibrate_into(
        &mut camera,
        &mut pipe,
        tuning.calibration,
        &user,
        0.0,
        frames,
    )?;
    pipe.set_profile(Some(profile))?;
    Ok((camera, pipe, end_s))
}

/// Calibrates the person in `camera` from `t0_s` on, as the calibration screen asks: the
/// frames go through `pipe` (its profile is ignored: features only) and feed
/// [`Calibration`]. Returns the profile and the time the calibration ended.
pub fn calibrate(
    camera: &mut VirtualCamera,
    pipe: &mut GazePipeline,
    tuning: CalibrationTuning,
    user: &str,
    t0_s: f64,
) -> Result<(Profile, f64), GazeError> {
    calibrate_into(camera, pipe, tuning, user, t0_s, &mut Vec::new())
}

/// [`calibrate`], recording every frame it films in `frames`.
fn calibrate_into(
    camera: &mut VirtualCamera,
    pipe: &mut GazePipeline,
    tuning: CalibrationTuning,
    user: &str,
    t0_s: f64,
    frames: &mut Vec<FrameRecord>,
) -> Result<(Profile, f64), GazeError> {
    // Features only, on the engine's best landmark models.
    pipe.set_profile(None)?;
    pipe.use_landmarks(None)?;
    let mut cal = Calibration::of(None, tuning).against(pipe.classifier_tuning(), None);
    let dt = 1.0 / VIRTUAL_FPS;
    let mut t = t0_s;
    // At most twice the time the procedure needs, in case faces are lost.
    let limit = t0_s
        + 2.0
            * GazeAction::ALL.len() as f64
            * (tuning.settle_s + tuning.frames_per_action as f64 * dt)
        + 10.0;
    while let Some(intent) = cal.step(t - t0_s).action() {
        let (s, expression) = process(pipe, camera, t, intent)?;
        frames.push(FrameRecord::of(
            0,
            Phase::Calibration,
            t,
            intent,
            expression,
            camera,
            &s,
        ));
        if cal.feed(t - t0_s, s.features.as_ref()) == CalibrationStep::Done {
            break;
        }
        t += dt;
        if t > limit {
            return Err(GazeError::Engine(format!(
                "virtual calibration of {user} did not finish: the face was not tracked"
            )));
        }
    }
    let profile = cal
        .profile(user)
        .ok_or_else(|| GazeError::Engine("the calibration gave no profile".into()))?;
    Ok((profile, t + dt))
}

/// Nuisance of one block of the test set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Nuisance {
    /// Resting head yaw, pitch, roll, deg.
    pub head_deg: [f32; 3],
    /// Distance to the camera, m.
    pub distance_m: f32,
    /// Diffuse light strength.
    pub light: f32,
    /// Sensor noise, 8-bit levels.
    pub noise_sd: f32,
}

impl Nuisance {
    /// The person's own frontal pose in the default room ([`Look::default`]'s light and noise).
    pub fn frontal(distance_m: f32) -> Self {
        let room = Look::default();
        Self {
            head_deg: [0.0; 3],
            distance_m,
            light: room.light,
            noise_sd: room.noise_sd,
        }
    }

    /// A pose within ±10°, 35–70 cm, and light and noise drawn from `rng`.
    pub fn draw(rng: &mut Rng) -> Self {
        Self {
            head_deg: [
                rng.range(-10.0, 10.0),
                rng.range(-10.0, 10.0),
                rng.range(-10.0, 10.0),
            ],
            distance_m: rng.range(0.35, 0.7),
            light: rng.range(0.5, 1.0),
            noise_sd: rng.range(1.0, 5.0),
        }
    }

    /// True for the frontal pose.
    pub fn is_frontal(&self) -> bool {
        self.head_deg == [0.0; 3]
    }
}

/// One block of the test set: every action held once, in a seeded order, under one nuisance.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Block {
    /// The pose, light and noise.
    pub nuisance: Nuisance,
    /// Actions in order, each held for `hold_s`.
    pub actions: Vec<GazeAction>,
    /// How long each action is held, s.
    pub hold_s: f64,
}

/// The test set of one person: `frontal` frontal blocks then `posed` blocks with nuisance.
pub fn test_set(seed: u64, distance_m: f32, frontal: usize, posed: usize) -> Vec<Block> {
    let mut rng = Rng::fork(seed, "virtual test set");
    (0..frontal + posed)
        .map(|b| {
            let mut actions = GazeAction::ALL.to_vec();
            for i in (1..actions.len()).rev() {
                actions.swap(i, rng.below(i as u32 + 1) as usize);
            }
            Block {
                nuisance: if b < frontal {
                    Nuisance::frontal(distance_m)
                } else {
                    Nuisance::draw(&mut rng)
                },
                actions,
                hold_s: 1.2,
            }
        })
        .collect()
}

/// Time after an intent changes during which the filtered action is not scored, s: the
/// saccade, the filter taking over (0.4 of its window) and a margin (`raise` must be held longer before it counts).
const SETTLE_S: f64 = 0.35;
const RAISE_SETTLE_S: f64 = 0.9;

/// Scores of one group of frames.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Scores {
    /// Frames scored.
    pub frames: u64,
    /// Each frame's own reading against the intent (eyes-closed and no-face frames count as
    /// no reading).
    pub raw: Confusion,
    /// The filtered action against the intent, on held frames (0.35 s after the intent
    /// changed; 0.9 s for `raise`).
    pub filtered: Confusion,
    /// Frames whose raw reading was `raise` although it was not meant.
    pub raw_false_raises: u64,
    /// Filtered `raise` onsets that were not meant: each would toggle arming.
    pub filtered_false_raises: u64,
}

impl Scores {
    fn merge(&mut self, o: &Scores) {
        self.frames += o.frames;
        self.raw.merge(&o.raw);
        self.filtered.merge(&o.filtered);
        self.raw_false_raises += o.raw_false_raises;
        self.filtered_false_raises += o.filtered_false_raises;
    }
}

/// Where in an evaluation a frame was filmed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// The virtual calibration (its frames are not scored).
    Calibration,
    /// A frontal test block.
    Frontal,
    /// A test block with pose, distance, light and noise.
    Posed,
}

impl Phase {
    /// Lower-case name used in files.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Calibration => "calibration",
            Phase::Frontal => "frontal",
            Phase::Posed => "posed",
        }
    }
}

/// One frame of an evaluation (calibration frames included), with its ground truth: for analysing the classifier
/// frame by frame (`gaze eval --frames`).
#[derive(Debug, Clone, PartialEq)]
pub struct FrameRecord {
    /// The person (seed).
    pub person: u64,
    /// The block of the person's test set (0 during calibration).
    pub block: usize,
    /// Calibrating, or which kind of test block.
    pub phase: Phase,
    /// Capture time, s.
    pub t_s: f64,
    /// What the person meant.
    pub intent: GazeAction,
    /// What the face did (the truth the frame was rendered from).
    pub expression: Expression,
    /// Light strength and sensor noise (8-bit levels) of the block.
    pub light: f32,
    /// Sensor noise of the block, 8-bit levels.
    pub noise_sd: f32,
    /// The frame's features (`None`: no face).
    pub features: Option<Features>,
    /// The frame's reading: action, distance (sd) and why it was rejected, if it was.
    pub raw: Option<(GazeAction, f32, Option<Rejection>)>,
    /// True when the pipeline saw the eyes closed.
    pub eyes_closed: bool,
    /// The filtered action.
    pub filtered: Option<GazeAction>,
}

impl FrameRecord {
    /// The record of sample `s`, filmed by `camera` at `t_s` (its `person` is 0: the caller
    /// knows who performed).
    fn of(
        block: usize,
        phase: Phase,
        t_s: f64,
        intent: GazeAction,
        expression: Expression,
        camera: &VirtualCamera,
        s: &GazeSample,
    ) -> Self {
        Self {
            person: 0,
            block,
            phase,
            t_s,
            intent,
            expression,
            light: camera.look.light,
            noise_sd: camera.look.noise_sd,
            features: s.features,
            raw: s.raw.map(|r| (r.action, r.distance, r.rejected)),
            eyes_closed: s.eyes_closed,
            filtered: s.action,
        }
    }
}

/// What an evaluation measured.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Evaluation {
    /// Persons evaluated (seeds).
    pub persons: Vec<u64>,
    /// The frontal blocks.
    pub frontal: Scores,
    /// The blocks with head pose, distance, light and noise.
    pub posed: Scores,
    /// Every frame filmed (calibration and test), persons in order.
    pub frames: Vec<FrameRecord>,
}

impl Evaluation {
    /// Frontal and posed together.
    pub fn all(&self) -> Scores {
        let mut s = self.frontal.clone();
        s.merge(&self.posed);
        s
    }
}

/// What one person's test set measured: frontal scores, posed scores and every frame.
#[derive(Debug, Clone, Default)]
pub struct Performance {
    /// The frontal blocks.
    pub frontal: Scores,
    /// The blocks with nuisance.
    pub posed: Scores,
    /// Every frame filmed, calibration first if recorded (their `person` is 0: the caller
    /// knows who performed).
    pub frames: Vec<FrameRecord>,
}

/// Performs `blocks` with the person in `camera` from `t0_s` on, reading with the pipeline's
/// profile, and scores every frame.
pub fn perform(
    camera: &mut VirtualCamera,
    pipe: &mut GazePipeline,
    blocks: &[Block],
    t0_s: f64,
) -> Result<Performance, GazeError> {
    let (mut frontal, mut posed) = (Scores::default(), Scores::default());
    let mut frames = Vec::new();
    let dt = 1.0 / VIRTUAL_FPS;
    let mut t = t0_s;
    let mut onsets = RaiseOnsets::default();
    let rest = camera.person().rest_head_deg;
    for (block, b) in blocks.iter().enumerate() {
        let n = b.nuisance;
        let head = [0, 1, 2].map(|k| rest[k] + n.head_deg[k]);
        camera.set_pose(head, n.distance_m);
        camera.look.light = n.light;
        camera.look.noise_sd = n.noise_sd;
        let (phase, scores) = if n.is_frontal() {
            (Phase::Frontal, &mut frontal)
        } else {
            (Phase::Posed, &mut posed)
        };
        for &intent in &b.actions {
            let start = t;
            while t < start + b.hold_s {
                let (s, expression) = process(pipe, camera, t, intent)?;
                frames.push(FrameRecord::of(
                    block, phase, t, intent, expression, camera, &s,
                ));
                scores.frames += 1;
                // What the pipeline itself read: no reading when it saw no face or closed eyes
                // (the sample has none then; a blink the pipeline missed counts as whatever it
                // read).
                let raw = s.raw.map(|r| r.action);
                scores.raw.add(intent, raw);
                if raw == Some(GazeAction::Raise) && intent != GazeAction::Raise {
                    scores.raw_false_raises += 1;
                }
                let settle = if intent == GazeAction::Raise {
                    RAISE_SETTLE_S
                } else {
                    SETTLE_S
                };
                if t - start >= settle {
                    scores.filtered.add(intent, s.action);
                }
                if onsets.unmeant(t, s.action, intent) {
                    scores.filtered_false_raises += 1;
                }
                t += dt;
            }
        }
    }
    Ok(Performance {
        frontal,
        posed,
        frames,
    })
}

/// What can stop an evaluation.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// The virtual face could not be built.
    #[error(transparent)]
    Face(#[from] FaceError),
    /// The gaze pipeline failed.
    #[error(transparent)]
    Gaze(#[from] GazeError),
}

/// How big an evaluation is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvalPlan {
    /// Frontal blocks per person (each: every action held once).
    pub frontal_blocks: usize,
    /// Blocks with pose, distance, light and noise per person.
    pub posed_blocks: usize,
}

impl Default for EvalPlan {
    /// 3 frontal and 6 posed blocks: about 3,900 frames per person at 30 frames/s.
    fn default() -> Self {
        Self {
            frontal_blocks: 3,
            posed_blocks: 6,
        }
    }
}

/// Calibrates and tests each person of `persons` (seeds) through the real pipeline on
/// `engine`, with `tuning`'s classifier, filter and calibration timing; persons run in
/// parallel on up to `threads` threads (one pipeline each), and the result does not depend on
/// how many.
pub fn evaluate(
    persons: &[u64],
    tuning: &Tuning,
    engine: EngineChoice,
    plan: EvalPlan,
    threads: usize,
) -> Result<Evaluation, EvalError> {
    let per_person = crate::parallel::map_in_order(
        persons,
        threads,
        |&seed| evaluate_person(seed, tuning, engine, plan),
        |_| {},
    );
    let mut out = Evaluation::default();
    for (seed, r) in persons.iter().zip(per_person) {
        let p = r?;
        out.frontal.merge(&p.frontal);
        out.posed.merge(&p.posed);
        out.frames.extend(
            p.frames
                .into_iter()
                .map(|f| FrameRecord { person: *seed, ..f }),
        );
        out.persons.push(*seed);
    }
    Ok(out)
}

/// One person: a pipeline of their own, the virtual calibration, then the test set.
fn evaluate_person(
    seed: u64,
    tuning: &Tuning,
    engine: EngineChoice,
    plan: EvalPlan,
) -> Result<Performance, EvalError> {
    let mut calibration_frames = Vec::new();
    let (mut camera, mut pipe, t) =
        calibrated_person_into(seed, tuning, engine, &mut calibration_frames)?;
    let blocks = test_set(
        seed,
        camera.person().distance_m,
        plan.frontal_blocks,
        plan.posed_blocks,
    );
    let mut p = perform(&mut camera, &mut pipe, &blocks, t + 1.0)?;
    calibration_frames.append(&mut p.frames);
    p.frames = calibration_frames;
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_raise_confirmed_just_after_it_ends_is_meant_and_one_long_after_is_not() {
        let (raise, left) = (Some(GazeAction::Raise), Some(GazeAction::Left));
        let mut o = RaiseOnsets::default();
        assert!(!o.unmeant(0.0, None, GazeAction::Raise));
        assert!(!o.unmeant(0.97, None, GazeAction::Raise));
        assert!(!o.unmeant(1.0, None, GazeAction::Left));
        assert!(!o.unmeant(1.0 + RAISE_GRACE_S / 2.0, raise, GazeAction::Left));
        assert!(!o.unmeant(2.0, left, GazeAction::Left));
        assert!(
            o.unmeant(3.0, raise, GazeAction::Left),
            "nobody meant this one"
        );
        let mut never = RaiseOnsets::default();
        assert!(never.unmeant(0.0, raise, GazeAction::Center));
    }
}
